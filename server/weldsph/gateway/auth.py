"""Roles: one instructor token for the service, one student token per session.

Tokens are random (secrets.token_urlsafe), stored only as SHA-256 digests, and compared with
hmac.compare_digest (constant time). The instructor may do everything; a student may steer and
control only the session whose token they hold; observing a session needs the instructor role.
"""

from __future__ import annotations

import dataclasses
import hashlib
import hmac
import secrets
import sys

INSTRUCTOR_KEY = "instructor_token_sha256"


def new_token() -> str:
    return secrets.token_urlsafe(24)


def digest(token: str) -> str:
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


def matches(token: str | None, stored_digest: str | None) -> bool:
    if not token or not stored_digest:
        return False
    return hmac.compare_digest(digest(token), stored_digest)


@dataclasses.dataclass(frozen=True)
class Principal:
    role: str                    # "instructor" | "student"
    session_id: str | None = None   # the student's own session

    @property
    def is_instructor(self) -> bool:
        return self.role == "instructor"

    def may_steer(self, session_id: str) -> bool:
        return self.is_instructor or self.session_id == session_id


def ensure_instructor_token(store, configured: str | None, out=None) -> str | None:
    """Store the configured token's digest, or generate one at first start and print it once.

    Returns the plain token when it was generated now (the only time it is ever known), else None.
    """
    if configured:
        store.set_meta(INSTRUCTOR_KEY, digest(configured))
        return None
    if store.get_meta(INSTRUCTOR_KEY):
        return None
    token = new_token()
    store.set_meta(INSTRUCTOR_KEY, digest(token))
    print(f"weldsph: generated the instructor token (shown once, stored hashed): {token}",
          file=out or sys.stdout, flush=True)
    return token


def identify(store, token: str | None, session_id: str | None = None) -> Principal | None:
    """Who holds `token`: the instructor, the student of `session_id`, or nobody."""
    if not token:
        return None
    if matches(token, store.get_meta(INSTRUCTOR_KEY)):
        return Principal("instructor")
    if session_id:
        row = store.get_session(session_id)
        if row and matches(token, row["token_hash"]):
            return Principal("student", session_id)
    # a student token of some other session: known, but it steers only its own
    row = store.session_by_token_hash(digest(token))
    if row is not None:
        return Principal("student", row["id"])
    return None
