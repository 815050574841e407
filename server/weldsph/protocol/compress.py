"""The general-purpose compressors of the snapshot body: zstd (default), deflate (zlib), raw."""
from __future__ import annotations

import threading
import zlib

import zstandard

from .errors import ProtocolError

CODECS = ("zstd", "deflate", "raw")
DEFAULT_LEVELS = {"zstd": 3, "deflate": 6, "raw": 0}

# zstd (de)compressor objects are not thread-safe (concurrent use corrupts memory), and session
# threads encode concurrently: each thread keeps its own, created on first use.
_local = threading.local()


def _zstd_compressor(level: int) -> zstandard.ZstdCompressor:
    cache = getattr(_local, "compressors", None)
    if cache is None:
        cache = _local.compressors = {}
    c = cache.get(level)
    if c is None:
        c = cache[level] = zstandard.ZstdCompressor(level=level, write_content_size=True)
    return c


def _zstd_decompressor() -> zstandard.ZstdDecompressor:
    d = getattr(_local, "decompressor", None)
    if d is None:
        d = _local.decompressor = zstandard.ZstdDecompressor()
    return d


def compress(data: bytes, codec: str, level: int | None = None) -> bytes:
    """Compress a snapshot body; safe to call from several threads at once."""
    if level is None:
        level = DEFAULT_LEVELS[codec]
    if codec == "zstd":
        return _zstd_compressor(level).compress(data)
    if codec == "deflate":
        return zlib.compress(data, level)
    if codec == "raw":
        return bytes(data)
    raise ValueError(f"unknown codec {codec!r} (one of {', '.join(CODECS)})")


def decompress(data: bytes, codec: str, raw_size: int) -> bytes:
    """Decompress exactly raw_size bytes; anything else (corrupt data, a bomb) is bad_snapshot."""
    try:
        if codec == "zstd":
            declared = zstandard.frame_content_size(data)
            if declared == -1:
                raise ProtocolError("bad_snapshot", "zstd frame without a content size (the protocol requires one)")
            if declared != raw_size:
                raise ProtocolError("bad_snapshot", f"zstd frame declares {declared} bytes, header says {raw_size}")
            out = _zstd_decompressor().decompress(data, max_output_size=raw_size)
        elif codec == "deflate":
            d = zlib.decompressobj()
            out = d.decompress(data, raw_size + 1)
            if not d.eof or d.unconsumed_tail:
                raise ProtocolError("bad_snapshot", "deflate body longer than raw_size or incomplete")
        elif codec == "raw":
            out = bytes(data)
        else:
            raise ProtocolError("bad_snapshot", f"unknown codec {codec!r}")
    except ProtocolError:
        raise
    except Exception as e:  # zstd.ZstdError, zlib.error: corrupt body
        raise ProtocolError("bad_snapshot", f"{codec} body does not decompress ({type(e).__name__}: {e})") from None
    if len(out) != raw_size:
        raise ProtocolError("bad_snapshot", f"body decompresses to {len(out)} bytes, header says {raw_size}")
    return out
