"""Byte planes and delta coding of the snapshot body (proto/README.md, "Snapshot body").

A uint16 column is sent as two planes, high bytes then low bytes; a uint32 column as four planes,
most significant first. Deltas are zigzag-coded so that small negative steps have zero high bytes.
"""
from __future__ import annotations

import numpy as np


def u16_planes(a: np.ndarray) -> bytes:
    """uint16 array -> high-byte plane + low-byte plane."""
    b = np.ascontiguousarray(a, dtype="<u2").view(np.uint8).reshape(-1, 2)
    return b[:, ::-1].T.tobytes()


def u16_from_planes(buf: memoryview | bytes, n: int) -> np.ndarray:
    b = np.frombuffer(buf, dtype=np.uint8, count=2 * n).reshape(2, n)
    return (b[0].astype(np.uint16) << 8) | b[1]


def u32_planes(a: np.ndarray) -> bytes:
    b = np.ascontiguousarray(a, dtype="<u4").view(np.uint8).reshape(-1, 4)
    return b[:, ::-1].T.tobytes()


def u32_from_planes(buf: memoryview | bytes, n: int) -> np.ndarray:
    b = np.frombuffer(buf, dtype=np.uint8, count=4 * n).reshape(4, n).astype(np.uint32)
    return (b[0] << 24) | (b[1] << 16) | (b[2] << 8) | b[3]


def zigzag16(d: np.ndarray) -> np.ndarray:
    """Signed 16-bit steps (any int array, taken modulo 2^16) -> zigzag uint16."""
    s = d.astype(np.int64).astype(np.uint16).view(np.int16).astype(np.int32)
    return ((s << 1) ^ (s >> 15)).astype(np.uint16)


def unzigzag16(z: np.ndarray) -> np.ndarray:
    """Zigzag uint16 -> the same steps as uint16 (two's complement), ready for wrapping sums."""
    z = z.astype(np.int32)
    return ((z >> 1) ^ -(z & 1)).astype(np.uint16)


def delta16(q: np.ndarray) -> np.ndarray:
    """Spatial delta along the particle order: q[i] - q[i-1] (q[-1] = 0), zigzagged."""
    q = q.astype(np.int32)
    return zigzag16(np.diff(q, prepend=0))


def undelta16(z: np.ndarray) -> np.ndarray:
    return np.cumsum(unzigzag16(z), dtype=np.uint16)


def temporal16(new: np.ndarray, old: np.ndarray) -> np.ndarray:
    """Change of one particle's value since the last frame, zigzagged."""
    return zigzag16(new.astype(np.int32) - old.astype(np.int32))


def untemporal16(z: np.ndarray, old: np.ndarray) -> np.ndarray:
    return (old.astype(np.uint16) + unzigzag16(z)).astype(np.uint16)


def delta_ids(ids: np.ndarray) -> np.ndarray:
    """Strictly increasing ids -> first id, then the gaps (uint32)."""
    ids = ids.astype(np.int64)
    return np.diff(ids, prepend=0).astype(np.uint32)


def undelta_ids(d: np.ndarray) -> np.ndarray | None:
    """Gaps -> ids; None when they are not strictly increasing uint32 values."""
    if d.size == 0:
        return d.astype(np.uint32)
    if d.size > 1 and not np.all(d[1:] > 0):
        return None
    ids = np.cumsum(d, dtype=np.uint64)
    if ids[-1] > 0xFFFFFFFF:
        return None
    return ids.astype(np.uint32)
