"""Bounded load test: 30 sessions (tiny scenes, CPU backend), a student and an observer each,
for 30 s, gateway and worker as two processes. No error, bounded memory (RSS sampled), and the
frame rate each client saw, printed and written to test-artifacts/load.json."""

from __future__ import annotations

import asyncio
import json
import os
import statistics
import threading
import time

import httpx
import pytest
import websockets

from conftest import (INSTRUCTOR, REPO, make_settings, service_args, service_env, spawn, stop,
                      wait_for)

SESSIONS = int(os.environ.get("WELDSPH_LOAD_SESSIONS", 30))
SECONDS = float(os.environ.get("WELDSPH_LOAD_SECONDS", 30))
SMALL = {"kind": "fluid", "name": "load", "builder": "dam_break",
         "args": {"spacing": 0.05, "tank": [0.3, 0.15, 0.2], "column": [0.1, None, 0.1]}}
ADMIN = {"Authorization": f"Bearer {INSTRUCTOR}"}


def rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return 0.0


def cpu_s(pid: int) -> float:
    """User + system CPU seconds of a process so far."""
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


async def client(url: str, sid: str, role: str, token: str, stop_at: float, stats: dict):
    from weldsph.protocol import decode_message, encode_message
    from weldsph.protocol.messages import SNAPSHOT_MAX_BYTES
    frames, nbytes, errors, keys = 0, 0, [], 0
    first = last = None
    async with websockets.connect(f"{url}/ws/sessions/{sid}", max_size=None,
                                  compression=None) as ws:
        await ws.send(encode_message({"t": "hello", "role": role, "session": sid,
                                      "token": token}))
        seq = 0

        async def steer():
            nonlocal seq
            while time.monotonic() < stop_at:
                seq += 1
                x = 0.15 + 0.05 * ((seq % 60) / 60.0)
                await ws.send(encode_message({"t": "pose", "seq": seq, "t_client": time.monotonic(),
                                              "tip": [x, 0.07, 0.15], "axis": [0.0, 0.0, -1.0],
                                              "arc": True, "source": "mouse"}))
                await asyncio.sleep(1 / 20)

        steering = asyncio.create_task(steer()) if role == "student" else None
        try:
            while time.monotonic() < stop_at:
                try:
                    data = await asyncio.wait_for(ws.recv(), timeout=max(0.05, stop_at - time.monotonic()))
                except asyncio.TimeoutError:
                    break
                msg = decode_message(data, max_bytes=SNAPSHOT_MAX_BYTES, direction="s2c")
                if msg.type == "snap":
                    now = time.monotonic()
                    first = first or now
                    last = now
                    frames += 1
                    nbytes += len(data)
                    keys += bool(msg["key"])
                elif msg.type == "error":
                    errors.append(f"{msg['code']}: {msg['message']}")
        finally:
            if steering:
                steering.cancel()
    span = (last - first) if first and last and last > first else 0.0
    stats[(sid, role)] = {"session": sid, "role": role, "frames": frames, "key_frames": keys,
                          "bytes": nbytes, "fps": (frames - 1) / span if span else 0.0,
                          "errors": errors}


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_thirty_sessions_with_student_and_observer(tmp_path):
    s = make_settings(tmp_path, worker_capacity=SESSIONS + 2)
    env = {**service_env(s), "WELDSPH_SOLVER_THREADS": "1"}
    worker = spawn(["worker", *service_args(s), "--backend", "cpu"], tmp_path, "worker", env)
    gateway = spawn(["gateway", *service_args(s)], tmp_path, "gateway", env)
    samples = []
    try:
        http = httpx.Client(base_url=f"http://127.0.0.1:{s.port}", timeout=30.0)
        wait_for(lambda: _health(http) >= 1, 40, 0.2, what="gateway and worker")
        scen = http.post("/api/scenarios", json=SMALL, headers=ADMIN).json()["id"]
        sessions = []
        for i in range(SESSIONS):
            r = http.post("/api/sessions", json={"scenario": scen, "student": f"s{i}"},
                          headers=ADMIN)
            assert r.status_code == 201, r.text
            sessions.append(r.json())
        procs = {"gateway": gateway.pid, "worker": worker.pid}
        cpu0 = {k: cpu_s(p) for k, p in procs.items()} | {"tests": cpu_s(os.getpid())}
        wall0 = time.monotonic()
        stop_sampling = threading.Event()

        def sample():
            t0 = time.monotonic()
            while not stop_sampling.is_set():
                samples.append({"t": round(time.monotonic() - t0, 2),
                                **{k: round(rss_mb(p), 1) for k, p in procs.items()}})
                stop_sampling.wait(1.0)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        stats: dict = {}
        stop_at = time.monotonic() + SECONDS
        url = f"ws://127.0.0.1:{s.port}"

        async def all_clients():
            await asyncio.gather(*(
                c for sess in sessions for c in (
                    client(url, sess["id"], "student", sess["student_token"], stop_at, stats),
                    client(url, sess["id"], "observer", INSTRUCTOR, stop_at, stats))))
        asyncio.run(all_clients())
        stop_sampling.set()
        sampler.join(5)
        wall = time.monotonic() - wall0
        cores = {k: round((cpu_s(p) - cpu0[k]) / wall, 2) for k, p in procs.items()}
        cores["tests"] = round((cpu_s(os.getpid()) - cpu0["tests"]) / wall, 2)
        load = os.getloadavg()
        rows = http.get("/api/sessions", headers=ADMIN).json()
        http.close()
    finally:
        stop(gateway)
        stop(worker)

    live = [r for r in rows if r["id"] in {x["id"] for x in sessions}]
    rtf = [((r.get("metrics") or {}).get("rtf") or 0.0) for r in live]
    fps = [v["fps"] for v in stats.values()]
    third = [x for x in samples if x["t"] >= SECONDS / 3]
    report = {
        "sessions": SESSIONS, "seconds": SECONDS, "clients": len(stats),
        "fps": {"min": min(fps), "mean": statistics.mean(fps), "median": statistics.median(fps),
                "max": max(fps)},
        "fps_student_mean": statistics.mean(v["fps"] for v in stats.values() if v["role"] == "student"),
        "fps_observer_mean": statistics.mean(v["fps"] for v in stats.values() if v["role"] == "observer"),
        "bytes_per_s_per_client_mean": statistics.mean(v["bytes"] for v in stats.values()) / SECONDS,
        "rtf": {"min": min(rtf), "mean": statistics.mean(rtf), "max": max(rtf)},
        "cpu_cores_used": cores, "load_average": load,
        "rss_mb": samples, "per_client": sorted(stats.values(), key=lambda v: (v["session"], v["role"])),
    }
    out = REPO / "test-artifacts"
    out.mkdir(exist_ok=True)
    (out / "load.json").write_text(json.dumps(report, indent=1))
    print(f"\nload: {SESSIONS} sessions x (student + observer), {SECONDS:.0f} s: fps per client "
          f"min {report['fps']['min']:.1f} mean {report['fps']['mean']:.1f} max "
          f"{report['fps']['max']:.1f}; RTF mean {report['rtf']['mean']:.2f} "
          f"(min {report['rtf']['min']:.2f}); RSS gateway {samples[0]['gateway']}->"
          f"{samples[-1]['gateway']} MB, worker {samples[0]['worker']}->{samples[-1]['worker']} MB; "
          f"cores used {cores}, load average {load[0]:.1f}")
    errors = [e for v in stats.values() for e in v["errors"]]
    assert not errors, errors[:5]
    assert all(r["status"] in ("running", "paused") for r in live), [r["end_reason"] for r in live]
    assert len(stats) == 2 * SESSIONS
    assert min(fps) > 1.0 and report["fps"]["mean"] > 5.0
    # memory: after warm-up the footprint stays flat (no per-frame or per-client growth)
    for proc in ("gateway", "worker"):
        base, end = third[0][proc], max(x[proc] for x in third)
        assert end - base < max(60.0, 0.3 * base), (proc, base, end)


def _health(http: httpx.Client) -> int:
    try:
        return http.get("/api/health").json()["workers_alive"]
    except httpx.HTTPError:
        return 0
