"""The one exception of the protocol layer."""
from __future__ import annotations

from .schema_data import SCHEMA

ERROR_CODES = tuple(SCHEMA["error_codes"])


class ProtocolError(ValueError):
    """A message or snapshot that cannot be accepted.

    ``code`` is one of ``ERROR_CODES`` (proto/schema.json "error_codes"); ``ref_t`` and ``ref_seq``
    name the offending message when they are known, so a server can answer with an error message.
    """

    def __init__(self, code: str, message: str, *, ref_t: str | None = None, ref_seq: int | None = None):
        if code not in SCHEMA["error_codes"]:
            raise ValueError(f"unknown protocol error code {code!r}")
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message
        self.ref_t = ref_t
        self.ref_seq = ref_seq

    def to_message(self) -> dict:
        """The 'error' message that reports this error to the peer."""
        msg = {"t": "error", "code": self.code, "message": self.message[:1000]}
        if self.ref_t is not None:
            msg["ref_t"] = self.ref_t[:32]
        if self.ref_seq is not None:
            msg["ref_seq"] = self.ref_seq
        return msg
