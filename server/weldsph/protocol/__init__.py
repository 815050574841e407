"""weldsph wire protocol (proto/schema.json, proto/README.md): messages and the snapshot codec."""
from .errors import ERROR_CODES, ProtocolError
from .messages import (CLIENT_MAX_BYTES, MESSAGE_TYPES, SERVER_MAX_BYTES, SNAPSHOT_MAX_BYTES, VERSION,
                       Message, decode_message, encode_message)
from .snapshot import (Snapshot, SnapshotDecoder, SnapshotEncoder, dequantize_positions,
                       dequantize_temperature, phase_code, position_error_bound, quantize_positions,
                       quantize_temperature)

__all__ = [
    "ERROR_CODES", "ProtocolError", "CLIENT_MAX_BYTES", "MESSAGE_TYPES", "SERVER_MAX_BYTES",
    "SNAPSHOT_MAX_BYTES", "VERSION", "Message", "decode_message", "encode_message", "Snapshot",
    "SnapshotDecoder", "SnapshotEncoder", "dequantize_positions", "dequantize_temperature", "phase_code",
    "position_error_bound", "quantize_positions", "quantize_temperature",
]
