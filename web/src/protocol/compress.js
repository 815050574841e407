// Decompressors of the snapshot body: zstd through fzstd (synchronous), deflate (zlib format)
// through the platform's DecompressionStream (asynchronous: browsers have no synchronous inflate),
// raw. Every path yields exactly raw_size bytes or throws ProtocolError('bad_snapshot').
import { decompress as zstdDecompress } from 'fzstd';
import { ProtocolError } from './errors.js';

const badSnap = (msg) => new ProtocolError('bad_snapshot', msg);

/** Content size declared in a zstd frame header; -1 when absent (RFC 8878, 3.1.1.1). */
export function zstdContentSize(data) {
  if (data.length < 6 || data[0] !== 0x28 || data[1] !== 0xb5 || data[2] !== 0x2f || data[3] !== 0xfd) {
    throw badSnap('zstd body does not start with a zstd frame');
  }
  const fhd = data[4];
  const fcsFlag = fhd >> 6;
  const single = (fhd >> 5) & 1;
  const dictBytes = [0, 1, 2, 4][fhd & 3];
  const fcsBytes = [single ? 1 : 0, 2, 4, 8][fcsFlag];
  let p = 5 + (single ? 0 : 1) + dictBytes;
  if (fcsBytes === 0) return -1;
  if (p + fcsBytes > data.length) throw badSnap('zstd frame header is cut');
  let v = 0;
  for (let i = fcsBytes - 1; i >= 0; i--) v = v * 256 + data[p + i];
  return fcsBytes === 2 ? v + 256 : v;
}

export function decompressSync(codec, data, rawSize) {
  let out;
  if (codec === 'raw') out = data;
  else if (codec === 'zstd') {
    const declared = zstdContentSize(data);
    if (declared === -1) throw badSnap('zstd frame without a content size (the protocol requires one)');
    if (declared !== rawSize) throw badSnap(`zstd frame declares ${declared} bytes, header says ${rawSize}`);
    try {
      // no output buffer: fzstd is several times slower writing into a given one (measured), and
      // the declared size was checked above, so the output is bounded by raw_size
      out = zstdDecompress(data);
    } catch (err) {
      throw badSnap(`zstd body does not decompress (${err.message})`);
    }
  } else if (codec === 'deflate') {
    throw badSnap('deflate needs the asynchronous path (SnapshotDecoder.applyAsync)');
  } else throw badSnap(`unknown codec ${codec}`);
  if (out.length !== rawSize) throw badSnap(`body decompresses to ${out.length} bytes, header says ${rawSize}`);
  return out;
}

export async function decompressAsync(codec, data, rawSize) {
  if (codec !== 'deflate') return decompressSync(codec, data, rawSize);
  if (typeof DecompressionStream === 'undefined') throw badSnap('this platform has no DecompressionStream for deflate');
  const out = new Uint8Array(rawSize);
  let n = 0;
  try {
    const stream = new Blob([data]).stream().pipeThrough(new DecompressionStream('deflate'));
    const reader = stream.getReader();
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      if (n + value.length > rawSize) { await reader.cancel(); throw badSnap('deflate body longer than raw_size'); }
      out.set(value, n);
      n += value.length;
    }
  } catch (err) {
    if (err instanceof ProtocolError) throw err;
    throw badSnap(`deflate body does not decompress (${err.message})`);
  }
  if (n !== rawSize) throw badSnap(`body decompresses to ${n} bytes, header says ${rawSize}`);
  return out;
}
