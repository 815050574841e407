"""A solver error ends only its own session, with a clear event; the others go on."""

from __future__ import annotations

import pytest
from websockets.exceptions import ConnectionClosed

from conftest import INSTRUCTOR, TINY, wait_for
from wsclient import WsClient

# a real solver failure: a sound speed far too low lets the density run away within ~0.2 s
BAD = {**TINY, "name": "runaway", "args": {**TINY["args"], "method": "wcsph", "sound_speed": 1e-3}}


def test_solver_error_ends_only_that_session(service):
    good = service.create_session(student="good")
    r = service.http.post("/api/scenarios", json=BAD, headers=service.admin)
    assert r.status_code == 201, r.text
    bad = service.create_session(r.json()["id"], student="bad")
    watch_good = WsClient(service.ws_url, good["id"], "observer", INSTRUCTOR)
    watch_bad = WsClient(service.ws_url, bad["id"], "student", bad["student_token"])
    # the student sees the end (state ended + error, or a refusal if it came too late), then
    # the gateway closes the stream
    seen = []
    with pytest.raises(ConnectionClosed):
        for _ in range(1000):
            seen.append(watch_bad.recv(timeout=10))
    errors = [m for m in seen if m.type == "error"]
    assert errors and errors[-1]["code"] == "unavailable"
    assert "solver_error" in errors[-1]["message"]
    row = wait_for(lambda: (lambda j: j if j["status"] == "ended" else None)(
        service.http.get(f"/api/sessions/{bad['id']}", headers=service.admin).json()), 10,
        what="bad session ended")
    assert row["end_reason"] == "solver_error" and "density" in row["end_message"]
    res = service.http.get(f"/api/sessions/{bad['id']}/results", headers=service.admin).json()
    assert res["summary"]["reason"] == "solver_error"
    # the good session streams on, and the worker takes new sessions
    n = watch_good.frames
    for _ in range(10):
        watch_good.recv_until("snap")
    assert watch_good.frames >= n + 10
    assert service.worker.sessions[good["id"]].is_alive()
    assert bad["id"] not in service.worker.sessions
    service.create_session(student="next")
    watch_good.close()
    watch_bad.close()


def test_unbuildable_scene_is_refused_at_creation(service):
    bad = {**TINY, "name": "no", "args": {**TINY["args"], "cfl": 10}}
    r = service.http.post("/api/scenarios", json=bad, headers=service.admin)
    assert r.status_code == 422 and "cfl" in r.text
    bad = {**TINY, "name": "no", "args": {"spacing": 0.05, "nonsense": 1}}
    r = service.http.post("/api/scenarios", json=bad, headers=service.admin)
    assert r.status_code == 422
