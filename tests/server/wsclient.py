"""A small protocol client for the tests (the websockets library's sync client)."""

from __future__ import annotations

import time

from websockets.sync.client import connect

from weldsph.protocol import SnapshotDecoder, decode_message, encode_message
from weldsph.protocol.messages import SNAPSHOT_MAX_BYTES


class WsClient:
    def __init__(self, ws_url: str, session: str, role: str, token: str | None,
                 hello: bool = True):
        self.session = session
        self._cm = connect(f"{ws_url}/ws/sessions/{session}", max_size=None, compression=None,
                           open_timeout=10)
        self.ws = self._cm.__enter__()
        self.decoder = SnapshotDecoder()
        self.frames = 0
        self.keys = 0
        self.seq = 0
        if hello:
            msg = {"t": "hello", "role": role, "session": session}
            if token:
                msg["token"] = token
            self.send(msg)

    def send(self, msg: dict) -> None:
        self.ws.send(encode_message(msg))

    def send_raw(self, data) -> None:
        self.ws.send(data)

    def recv(self, timeout: float = 5.0):
        data = self.ws.recv(timeout=timeout)
        msg = decode_message(data, max_bytes=SNAPSHOT_MAX_BYTES)
        if msg.type == "snap":
            self.last = self.decoder.apply(msg)
            self.frames += 1
            self.keys += bool(msg["key"])
        return msg

    def recv_until(self, t: str, timeout: float = 10.0, **match):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            msg = self.recv(timeout=max(0.01, end - time.monotonic()))
            if msg.type == t and all(msg.get(k) == v for k, v in match.items()):
                return msg
        raise AssertionError(f"no {t} {match} within {timeout} s")

    def pose(self, tip, arc=True, axis=(0.0, 0.0, -1.0)):
        self.seq += 1
        self.send({"t": "pose", "seq": self.seq, "t_client": time.monotonic(), "tip": list(tip),
                   "axis": list(axis), "arc": arc, "source": "mouse"})

    def control(self, op: str, **kw):
        self.seq += 1
        self.send({"t": "control", "seq": self.seq, "op": op, **kw})
        return self.seq

    def close(self):
        try:
            self.ws.close()
        except Exception:
            pass
