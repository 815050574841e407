// Times web/src/protocol's snapshot decoder on one stored frame (a key frame, or a key frame followed
// by delta frames): node web/tools/bench_decode.mjs FRAME.msgpack [DELTA.msgpack ...]
// Prints one JSON line: bytes, decompress_ms, total_ms (decode message + decompress + apply), best of
// several runs; delta_ms per delta when deltas are given. Called by `python -m weldsph.bench.codec`.
import { readFileSync } from 'node:fs';
import { performance } from 'node:perf_hooks';
import { SnapshotDecoder, decodeMessage, LIMITS } from '../src/protocol/index.js';
import { decompressSync, decompressAsync } from '../src/protocol/compress.js';

const [keyPath, ...deltaPaths] = process.argv.slice(2);
if (!keyPath) { console.error('usage: bench_decode.mjs KEY.msgpack [DELTA.msgpack ...]'); process.exit(2); }
const key = new Uint8Array(readFileSync(keyPath));
const deltas = deltaPaths.map((p) => new Uint8Array(readFileSync(p)));
const opts = { maxBytes: LIMITS.snapshot_max_bytes };
const header = decodeMessage(key, opts);
const async = header.codec === 'deflate';
const runs = 7;

let bestDecomp = Infinity, bestTotal = Infinity, bestDelta = Infinity, count = 0;
for (let r = 0; r < runs; r++) {
  let t0 = performance.now();
  if (async) await decompressAsync(header.codec, header.body, header.raw_size);
  else decompressSync(header.codec, header.body, header.raw_size);
  bestDecomp = Math.min(bestDecomp, performance.now() - t0);
  const dec = new SnapshotDecoder();
  t0 = performance.now();
  const snap = async ? await dec.applyAsync(key) : dec.apply(key);
  bestTotal = Math.min(bestTotal, performance.now() - t0);
  count = snap.count;
  if (deltas.length) {
    t0 = performance.now();
    for (const d of deltas) { if (async) await dec.applyAsync(d); else dec.apply(d); }
    bestDelta = Math.min(bestDelta, (performance.now() - t0) / deltas.length);
  }
}
const out = { bytes: key.length, particles: count, codec: header.codec, decompress_ms: bestDecomp, total_ms: bestTotal };
if (deltas.length) out.delta_ms = bestDelta;
console.log(JSON.stringify(out));
