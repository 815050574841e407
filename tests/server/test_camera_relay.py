"""The student's camera reaches that session's observers only (issue 5: follow the student's view)."""

from __future__ import annotations

import asyncio
import time

import msgpack
from conftest import INSTRUCTOR
from wsclient import WsClient

from weldsph.gateway.fanout import Client
from weldsph.protocol.messages import decode_message, encode_message


def _welcome(c: WsClient) -> None:
    assert c.recv().type == "welcome"
    assert c.recv().type == "state"


def _camera(t_client: float, x: float = 0.12) -> dict:
    return {"t": "camera", "t_client": t_client, "position": [x, -0.2, 0.18],
            "target": [0.0, 0.0, 0.01], "up": [0.0, 0.0, 1.0], "fov": 45.0}


def _cameras_within(c: WsClient, seconds: float) -> list:
    """Every camera message `c` receives in the next `seconds` (snapshots are read and skipped)."""
    got, end = [], time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        try:
            msg = c.recv(timeout=left)
        except TimeoutError:
            break
        if msg.type == "camera":
            got.append(msg)
    return got


def test_student_camera_reaches_own_observers_only(service):
    a = service.create_session(student="Ada")
    b = service.create_session(student="Bob")
    student = WsClient(service.ws_url, a["id"], "student", a["student_token"])
    watcher = WsClient(service.ws_url, a["id"], "observer", INSTRUCTOR)
    other = WsClient(service.ws_url, b["id"], "observer", INSTRUCTOR)
    for c in (student, watcher, other):
        _welcome(c)
    watcher.recv_until("snap")                         # the observer is registered at the hub
    other.recv_until("snap")

    student.send(_camera(3.5, x=0.25))
    cam = watcher.recv_until("camera")
    assert cam["t_client"] == 3.5 and cam["position"] == [0.25, -0.2, 0.18]
    assert cam["target"] == [0.0, 0.0, 0.01] and cam["up"] == [0.0, 0.0, 1.0] and cam["fov"] == 45.0
    assert _cameras_within(other, 0.8) == []           # another session's observer sees nothing
    assert _cameras_within(student, 0.3) == []         # not echoed to the sender

    watcher.send(_camera(4.0))                         # read-only: same refusal as steering
    err = watcher.recv_until("error")
    assert err["code"] == "forbidden" and err["ref_t"] == "camera"
    assert _cameras_within(student, 0.3) == [] and _cameras_within(other, 0.3) == []

    bad = _camera(5.0)
    bad["position"] = [float("nan"), 0.0, 0.1]         # refused by the codec, never relayed
    student.send_raw(msgpack.packb({"v": 1, **bad}))
    assert student.recv_until("error")["code"] == "bad_field"
    assert _cameras_within(watcher, 0.5) == []
    assert service.worker.sessions[a["id"]].running
    for c in (student, watcher, other):
        c.close()


def test_camera_burst_is_rate_limited_and_stays_in_order(service):
    s = service.create_session(student="Ada")
    student = WsClient(service.ws_url, s["id"], "student", s["student_token"])
    watcher = WsClient(service.ws_url, s["id"], "observer", INSTRUCTOR)
    _welcome(student)
    _welcome(watcher)
    watcher.recv_until("snap")
    for i in range(120):                               # far above 30/s
        student.send(_camera(float(i)))
    assert student.recv_until("error")["code"] == "rate_limited"
    got = [m["t_client"] for m in _cameras_within(watcher, 1.5)]
    assert 1 <= len(got) <= 40, len(got)               # one second's bucket (30) plus refill
    assert got == sorted(got) and len(set(got)) == len(got)


class _FakeWs:
    def __init__(self):
        self.sent: list[bytes] = []

    async def send_bytes(self, data: bytes) -> None:
        self.sent.append(data)


def test_slow_observer_gets_the_latest_camera_not_a_backlog():
    async def run():
        client, ws = Client("s", "observer"), _FakeWs()
        for i in range(5):                             # all before the pump gets to run
            client.offer_camera(encode_message(_camera(float(i))))
        pump = asyncio.create_task(client.pump(ws))
        await asyncio.sleep(0.05)
        pump.cancel()
        return ws.sent

    sent = asyncio.run(run())
    assert [decode_message(b)["t_client"] for b in sent] == [4.0]


def test_late_observer_starts_with_the_students_latest_camera():
    async def run():
        from weldsph.gateway.fanout import Hub

        async def no_key(_session_id):
            return None

        hub = Hub(no_key)
        student = Client("s", "student")
        hub.add(student)
        hub.relay_camera("s", encode_message(_camera(1.0)))
        hub.relay_camera("s", encode_message(_camera(2.0)))
        late, other = Client("s", "observer"), Client("t", "observer")
        hub.add(late)
        hub.add(other)
        latest = decode_message(late.camera)["t_client"] if late.camera else None
        hub.remove(student)
        hub.remove(late)
        return latest, other.camera, hub.last_camera.get("s")

    latest, other_session, after_all_left = asyncio.run(run())
    assert latest == 2.0                       # the newest view, without waiting for a change
    assert other_session is None               # never another session's camera
    assert after_all_left is None              # forgotten when the session's last client leaves
