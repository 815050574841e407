import { test } from 'node:test';
import assert from 'node:assert/strict';
import { SnapshotInterpolator, matchByIds } from '../../web/src/stream/interpolation.js';
import { ParticleLayers } from '../../web/src/stream/particle_layers.js';
import { Backoff, ConnectionState } from '../../web/src/net/backoff.js';

const frame = (t, ids, xs, temps) => ({
  t, count: ids.length, ids: Uint32Array.from(ids),
  positions: Float32Array.from(xs.flatMap((x) => [x, 0, 0])),
  temperature: Float32Array.from(temps ?? ids.map(() => 300)),
  phase: new Uint8Array(ids.length),
});

test('interpolates halfway between two snapshots at the playback time', () => {
  const it = new SnapshotInterpolator({ delayIntervals: 1.0 });
  it.meanInterval = 0.1;
  it.push(frame(0, [1, 2], [0, 1], [300, 1000]), 10.0);
  it.push(frame(0.1, [1, 2], [0.01, 1.02], [400, 1100]), 10.1);
  const s = it.sample(10.15); // playback 10.05 -> alpha 0.5
  assert.ok(Math.abs(s.alpha - 0.5) < 1e-9);
  assert.ok(Math.abs(s.positions[0] - 0.005) < 1e-7);
  assert.ok(Math.abs(s.positions[3] - 1.01) < 1e-6);
  assert.ok(Math.abs(s.temperature[1] - 1050) < 1e-3);
  assert.ok(Math.abs(s.t - 0.05) < 1e-9);
});

test('holds the newest snapshot instead of extrapolating; snaps on the first one', () => {
  const it = new SnapshotInterpolator({ delayIntervals: 1.0 });
  it.meanInterval = 0.1;
  it.push(frame(0, [1], [0]), 0);
  assert.equal(it.sample(5).positions[0], 0);
  it.push(frame(0.1, [1], [1]), 0.1);
  assert.equal(it.sample(99).positions[0], 1);
  assert.equal(it.sample(0.05).positions[0], 0, 'before the oldest pair: the oldest frame');
});

test('matches particles by id when order changes or particles are added/removed', () => {
  const a = frame(0, [5, 6, 7], [0, 1, 2]);
  const b = frame(0.1, [7, 8, 5], [2.2, 9, 0.2]);
  assert.deepEqual(Array.from(matchByIds(a, b)), [2, -1, 0]);
  assert.equal(matchByIds(a, frame(0, [5, 6, 7], [0, 0, 0])), null, 'identical ids: fast path');
  const it = new SnapshotInterpolator({ delayIntervals: 1.0 });
  it.meanInterval = 0.1;
  it.push(a, 0); it.push(b, 0.1);
  const s = it.sample(0.15);
  assert.ok(Math.abs(s.positions[0] - 2.1) < 1e-6, 'id 7 moved 2 -> 2.2');
  assert.equal(s.positions[3], 9, 'new particle 8 appears where first seen');
  assert.ok(Math.abs(s.positions[6] - 0.1) < 1e-6, 'id 5 moved 0 -> 0.2');
});

test('the interpolator owns its frames (decoder buffers may be reused)', () => {
  const it = new SnapshotInterpolator();
  const f = frame(0, [1], [0.5]);
  it.push(f, 0);
  f.positions[0] = 99;
  assert.equal(it.latest.positions[0], 0.5);
});

test('mean inter-arrival interval adapts and sets the playback delay', () => {
  const it = new SnapshotInterpolator({ delayIntervals: 1.5 });
  for (let i = 0; i < 100; i++) it.push(frame(i * 0.05, [1], [i]), i * 0.05);
  assert.ok(Math.abs(it.meanInterval - 0.05) < 1e-3);
  assert.ok(Math.abs(it.delay - 0.075) < 2e-3);
});

function plate(n, hotIndex = -1, T = 300) {
  const f = frame(0, [...Array(n).keys()], [...Array(n).keys()].map((i) => i * 0.001));
  if (hotIndex >= 0) f.temperature[hotIndex] = T;
  return f;
}

test('layers: quiet cold solid particles become static after the quiet period', () => {
  const L = new ParticleLayers({ quietSnapshots: 3, minRebuildInterval: 0 });
  for (let k = 0; k < 5; k++) L.update(plate(10, 9, 1500), k * 0.1);
  assert.equal(L.staticIndices.length, 9);
  assert.deepEqual(Array.from(L.dynamicIndices), [9], 'the hot particle stays dynamic');
});

test('layers: a static particle that moves leaves the static layer at once', () => {
  const L = new ParticleLayers({ quietSnapshots: 2, minRebuildInterval: 10 });
  L.lastRebuild = -100;
  for (let k = 0; k < 4; k++) L.update(plate(10), k * 0.1);
  L.rebuild(plate(10), 0.4);
  assert.equal(L.staticIndices.length, 10);
  const v = L.staticVersion;
  const moved = plate(10);
  moved.positions[3 * 4 + 2] += 0.001;
  L.update(moved, 0.5); // within minRebuildInterval, but urgent
  assert.ok(L.staticVersion > v);
  assert.ok(!Array.from(L.staticIndices).includes(4));
});

test('layers: heating is batched by the rebuild interval, not rebuilt every snapshot', () => {
  const L = new ParticleLayers({ quietSnapshots: 1, minRebuildInterval: 0.25 });
  L.update(plate(10), 0); L.update(plate(10), 0.01); L.rebuild(plate(10), 0.02);
  const v = L.staticVersion;
  L.update(plate(10, 3, 1200), 0.05); // hot now: wants dynamic, but rebuild waits
  assert.equal(L.staticVersion, v);
  L.update(plate(10, 3, 1200), 0.3);
  assert.equal(L.staticVersion, v + 1);
  assert.ok(Array.from(L.dynamicIndices).includes(3));
});

test('backoff grows exponentially to the cap with jitter, and resets', () => {
  const b = new Backoff({ initial: 0.5, max: 4, factor: 2, jitter: 0, random: () => 0.5 });
  assert.deepEqual([1, 2, 3, 4, 5, 6].map(() => b.next()), [0.5, 1, 2, 4, 4, 4]);
  b.reset();
  assert.equal(b.next(), 0.5);
  const j = new Backoff({ initial: 1, max: 1, jitter: 0.5, random: () => 0 });
  assert.equal(j.next(), 0.5, 'full jitter lower bound');
  assert.throws(() => new Backoff({ initial: 0 }), RangeError);
});

test('connection state says what happens, counts reconnects', () => {
  const s = new ConnectionState();
  assert.match(s.label(), /connecting/);
  s.opened();
  assert.equal(s.label(), 'connected');
  s.lost('network', 1.5);
  assert.match(s.label(), /connection lost \(network\) – reconnecting in 1\.5 s \(attempt 1\)/);
  s.lost('network', 3);
  assert.equal(s.attempt, 2);
  s.opened();
  assert.equal(s.reconnects, 1);
  assert.equal(s.attempt, 0);
  s.closed('session ended');
  assert.match(s.label(), /session ended/);
});

test('layers: a rebuild held back by the rate limit happens on poll() once due', () => {
  const L = new ParticleLayers({ quietSnapshots: 2, minRebuildInterval: 0.25 });
  const f = plate(10);
  L.update(f, 0); L.update(f, 0.01); L.update(f, 0.02); // quiet reached at 0.01, rebuild due at 0.25
  assert.equal(L.staticIndices.length, 0);
  assert.equal(L.poll(f, 0.1), false);
  assert.equal(L.poll(f, 0.3), true);
  assert.equal(L.staticIndices.length, 10);
  assert.equal(L.poll(f, 0.9), false, 'nothing pending');
});

test('layers: with the decoder\'s changed rows only those rows are examined', () => {
  const L = new ParticleLayers({ quietSnapshots: 2, minRebuildInterval: 0 });
  const f = plate(10);
  for (let k = 0; k < 4; k++) L.update(f, k);
  assert.equal(L.staticIndices.length, 10);
  const v = L.staticVersion;
  const g = plate(10);
  g.positions[3 * 6] += 0.001; // row 6 moved, but the decoder reports only row 2 as changed
  L.update(g, 5, Uint32Array.of(2));
  assert.equal(L.staticVersion, v, 'rows outside `changed` are not looked at');
  L.update(g, 6, Uint32Array.of(6));
  assert.ok(L.staticVersion > v && !Array.from(L.staticIndices).includes(6));
});

test('layers: appended particles (filler) keep the static cache of the others', () => {
  const L = new ParticleLayers({ quietSnapshots: 2, minRebuildInterval: 0 });
  for (let k = 0; k < 4; k++) L.update(plate(10), k);
  assert.equal(L.staticIndices.length, 10);
  L.update(plate(12), 5, Uint32Array.of(10, 11));
  assert.equal(L.count, 12);
  assert.equal(L.staticIndices.length, 10, 'old rows stay static');
  assert.deepEqual(Array.from(L.dynamicIndices), [10, 11]);
  for (let k = 6; k < 9; k++) L.update(plate(12), k, new Uint32Array(0));
  assert.equal(L.staticIndices.length, 12, 'new rows become static once quiet');
});

test('interpolator: appended ids interpolate the old rows and reuse buffers', () => {
  const it = new SnapshotInterpolator({ delayIntervals: 1.0, maxFrames: 2 });
  it.meanInterval = 0.1;
  it.push(frame(0, [1, 2], [0, 1]), 0);
  it.push(frame(0.1, [1, 2, 3], [1, 2, 5]), 0.1);
  const s = it.sample(0.15);
  assert.ok(Math.abs(s.positions[0] - 0.5) < 1e-6 && Math.abs(s.positions[3] - 1.5) < 1e-6);
  assert.equal(s.positions[6], 5);
  it.push(frame(0.2, [1, 2, 3], [2, 3, 6]), 0.2);
  const oldBuffer = it.frames[0].positions.buffer; // same size as the next frame
  it.push(frame(0.3, [1, 2, 3], [3, 4, 7]), 0.3);
  assert.equal(it.frames[1].positions.buffer, oldBuffer, 'the evicted frame\'s buffer is reused');
  assert.equal(it.frames[0].positions[0], 2, 'and the kept frame is intact');
});

test('interpolator: only the requested rows are computed', () => {
  const it = new SnapshotInterpolator({ delayIntervals: 1.0 });
  it.meanInterval = 0.1;
  it.push(frame(0, [1, 2, 3], [0, 0, 0]), 0);
  it.push(frame(0.1, [1, 2, 3], [1, 1, 1]), 0.1);
  const s = it.sample(0.15, Uint32Array.of(1));
  assert.ok(Math.abs(s.positions[3] - 0.5) < 1e-6);
  assert.equal(s.count, 3);
});
