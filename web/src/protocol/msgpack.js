// Strict msgpack for the protocol: a parser that refuses everything the protocol does not use, with
// the same error codes as the Python side, and a canonical writer (smallest int forms, float64 for
// every float, str8 allowed, bin for bytes) whose bytes equal msgpack-python's packb(use_bin_type).
import { ProtocolError } from './errors.js';

const utf8 = new TextDecoder('utf-8', { fatal: true });
const utf8enc = new TextEncoder();
const HARD_DEPTH = 1024; // recursion guard; the schema's depth limit is checked after parsing

/**
 * Parses one value that must fill `bytes` exactly. Errors: truncated (ends inside a value),
 * malformed (invalid byte, extension type, non-string map key, invalid UTF-8, trailing bytes,
 * deeper than maxDepth). Like msgpack-python, key and depth problems are reported after the whole
 * value has been read, so a cut message is "truncated" first.
 */
export function unpack(bytes, maxDepth, maxBytes = bytes.byteLength) {
  // msgpack-python's limits from max_buffer_size: a declared array length above it, or a map
  // length above half of it, cannot fit and is reported as truncated (as the Python side does)
  const maxLen = Math.max(maxBytes, 16);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const end = bytes.byteLength;
  let pos = 0;
  let late = null; // deferred malformed reason

  const need = (k) => { if (pos + k > end) throw new ProtocolError('truncated', 'message ends inside a msgpack value'); };
  const u8 = () => { need(1); return bytes[pos++]; };
  const u16 = () => { need(2); const v = view.getUint16(pos); pos += 2; return v; };
  const u32 = () => { need(4); const v = view.getUint32(pos); pos += 4; return v; };
  const str = (len) => {
    need(len);
    let s;
    try { s = utf8.decode(bytes.subarray(pos, pos + len)); } catch { throw new ProtocolError('malformed', 'string is not valid UTF-8'); }
    pos += len;
    return s;
  };
  const bin = (len) => { need(len); const b = bytes.slice(pos, pos + len); pos += len; return b; };
  // Extension values: msgpack-python turns type -1 of 4, 8 or 12 bytes into a Timestamp (refused after
  // parsing); any other extension is refused at once.
  const ext = (len) => {
    need(1 + len);
    const type = view.getInt8(pos);
    pos += 1 + len;
    if (type === -1 && (len === 4 || len === 8 || len === 12)) { late ??= 'msgpack timestamps are not used by this protocol'; return null; }
    throw new ProtocolError('malformed', 'msgpack extension types are not used by this protocol');
  };

  const tooLong = () => new ProtocolError('truncated', 'a declared length runs past the end of the message');
  function array(len, depth) {
    if (len > maxLen) throw tooLong();
    const a = [];
    for (let i = 0; i < len; i++) a.push(value(depth + 1));
    return a;
  }
  function map(len, depth) {
    if (len > maxLen / 2) throw tooLong();
    const m = Object.create(null);
    for (let i = 0; i < len; i++) {
      const k = value(depth + 1);
      const v = value(depth + 1);
      // an array or map as key fails on insertion in Python (unhashable); other non-strings after parsing
      if (k !== null && typeof k === 'object' && !(k instanceof Uint8Array)) throw new ProtocolError('malformed', 'map key is an array or a map');
      if (typeof k !== 'string') late ??= 'map key is not a string';
      else m[k] = v;
    }
    return m;
  }
  function value(depth) {
    if (depth > HARD_DEPTH) throw new ProtocolError('malformed', 'nesting too deep');
    if (depth > maxDepth) late ??= `nesting deeper than ${maxDepth}`;
    const b = u8();
    if (b <= 0x7f) return b;
    if (b >= 0xe0) return b - 0x100;
    if (b <= 0x8f) return map(b & 0x0f, depth);
    if (b <= 0x9f) return array(b & 0x0f, depth);
    if (b <= 0xbf) return str(b & 0x1f);
    switch (b) {
      case 0xc0: return null;
      case 0xc2: return false;
      case 0xc3: return true;
      case 0xc4: return bin(u8());
      case 0xc5: return bin(u16());
      case 0xc6: return bin(u32());
      case 0xc7: return ext(u8());
      case 0xc8: return ext(u16());
      case 0xc9: return ext(u32());
      case 0xca: { need(4); const v = view.getFloat32(pos); pos += 4; return v; }
      case 0xcb: { need(8); const v = view.getFloat64(pos); pos += 8; return v; }
      case 0xcc: return u8();
      case 0xcd: return u16();
      case 0xce: return u32();
      case 0xcf: { const hi = u32(); const lo = u32(); return hi * 4294967296 + lo; }
      case 0xd0: { need(1); const v = view.getInt8(pos); pos += 1; return v; }
      case 0xd1: { need(2); const v = view.getInt16(pos); pos += 2; return v; }
      case 0xd2: { need(4); const v = view.getInt32(pos); pos += 4; return v; }
      case 0xd3: { need(8); const hi = view.getInt32(pos); const lo = view.getUint32(pos + 4); pos += 8; return hi * 4294967296 + lo; }
      case 0xd4: case 0xd5: case 0xd6: case 0xd7: case 0xd8: return ext(1 << (b - 0xd4));
      case 0xd9: return str(u8());
      case 0xda: return str(u16());
      case 0xdb: return str(u32());
      case 0xdc: return array(u16(), depth);
      case 0xdd: return array(u32(), depth);
      case 0xde: return map(u16(), depth);
      case 0xdf: return map(u32(), depth);
      default: throw new ProtocolError('malformed', `invalid msgpack byte 0x${b.toString(16)}`);
    }
  }

  if (end === 0) throw new ProtocolError('truncated', 'empty message');
  const out = value(0);
  if (pos !== end) throw new ProtocolError('malformed', `${end - pos} trailing bytes after the message`);
  if (late) throw new ProtocolError('malformed', late);
  return out;
}

/** Growable byte sink for the canonical writer. */
export class Writer {
  constructor(size = 256) { this.buf = new Uint8Array(size); this.view = new DataView(this.buf.buffer); this.pos = 0; }
  reserve(k) {
    if (this.pos + k <= this.buf.length) return;
    let size = this.buf.length * 2;
    while (size < this.pos + k) size *= 2;
    const nb = new Uint8Array(size);
    nb.set(this.buf.subarray(0, this.pos));
    this.buf = nb;
    this.view = new DataView(nb.buffer);
  }
  byte(b) { this.reserve(1); this.buf[this.pos++] = b; }
  uint(v) {
    if (v < 0x80) this.byte(v);
    else if (v < 0x100) { this.reserve(2); this.buf[this.pos++] = 0xcc; this.buf[this.pos++] = v; }
    else if (v < 0x10000) { this.reserve(3); this.buf[this.pos++] = 0xcd; this.view.setUint16(this.pos, v); this.pos += 2; }
    else if (v < 0x100000000) { this.reserve(5); this.buf[this.pos++] = 0xce; this.view.setUint32(this.pos, v); this.pos += 4; }
    else throw new RangeError('uint beyond 32 bits is not used by this protocol');
  }
  float64(v) { this.reserve(9); this.buf[this.pos++] = 0xcb; this.view.setFloat64(this.pos, v); this.pos += 8; }
  bool(v) { this.byte(v ? 0xc3 : 0xc2); }
  str(s) {
    const b = utf8enc.encode(s);
    const n = b.length;
    if (n < 32) this.byte(0xa0 | n);
    else if (n < 0x100) { this.byte(0xd9); this.byte(n); }
    else if (n < 0x10000) { this.byte(0xda); this.reserve(2); this.view.setUint16(this.pos, n); this.pos += 2; }
    else { this.byte(0xdb); this.reserve(4); this.view.setUint32(this.pos, n); this.pos += 4; }
    this.raw(b);
  }
  bin(b) {
    const n = b.length;
    if (n < 0x100) { this.byte(0xc4); this.byte(n); }
    else if (n < 0x10000) { this.byte(0xc5); this.reserve(2); this.view.setUint16(this.pos, n); this.pos += 2; }
    else { this.byte(0xc6); this.reserve(4); this.view.setUint32(this.pos, n); this.pos += 4; }
    this.raw(b);
  }
  arrayHeader(n) {
    if (n < 16) this.byte(0x90 | n);
    else if (n < 0x10000) { this.byte(0xdc); this.reserve(2); this.view.setUint16(this.pos, n); this.pos += 2; }
    else { this.byte(0xdd); this.reserve(4); this.view.setUint32(this.pos, n); this.pos += 4; }
  }
  mapHeader(n) {
    if (n < 16) this.byte(0x80 | n);
    else if (n < 0x10000) { this.byte(0xde); this.reserve(2); this.view.setUint16(this.pos, n); this.pos += 2; }
    else { this.byte(0xdf); this.reserve(4); this.view.setUint32(this.pos, n); this.pos += 4; }
  }
  raw(b) { this.reserve(b.length); this.buf.set(b, this.pos); this.pos += b.length; }
  bytes() { return this.buf.slice(0, this.pos); }
}

export function utf8Length(s) { return utf8enc.encode(s).length; }
