// Smooth motion at display rate from snapshots at ~30 Hz: the view plays back a short, fixed
// delay behind the newest snapshot and blends linearly between the two snapshots around the
// playback time (by local arrival time, so a session running slower than real time still
// plays smoothly). Particles are matched by id, so filler particles appearing between two
// snapshots do not scramble the others; new particles appear where they first were seen.

/**
 * Copies one decoded snapshot (the decoder reuses its arrays) into an owned frame, reusing the
 * buffers of `recycled` (a frame that left the window) when they are large enough.
 */
export function ownedFrame(frame, receivedAt, recycled = null) {
  const n = frame.count ?? frame.temperature.length;
  const buf = (old, Type, len) => (old && old.buffer.byteLength >= len * Type.BYTES_PER_ELEMENT ? new Type(old.buffer, 0, len) : new Type(len));
  const r = recycled?.store;
  const store = {
    ids: frame.ids ? buf(r?.ids, Uint32Array, n) : null,
    positions: buf(r?.positions, Float32Array, 3 * n),
    temperature: buf(r?.temperature, Float32Array, n),
    phase: buf(r?.phase, Uint8Array, n),
  };
  if (store.ids) store.ids.set(frame.ids.subarray(0, n));
  store.positions.set(frame.positions.subarray(0, 3 * n));
  store.temperature.set(frame.temperature.subarray(0, n));
  if (frame.phase) store.phase.set(frame.phase.subarray(0, n)); else store.phase.fill(0);
  return { receivedAt, t: frame.t ?? frame.time ?? 0, count: n, ...store, store };
}

/** For each particle of b, its index in a (or -1); null when both carry identical id lists. */
export function matchByIds(a, b) {
  if (!a.ids || !b.ids) {
    if (a.count !== b.count) throw new Error('frames without ids must keep the particle count');
    return null;
  }
  if (b.count >= a.count) {
    let same = true;
    for (let i = 0; i < a.count; i++) if (a.ids[i] !== b.ids[i]) { same = false; break; }
    if (same && a.count === b.count) return null;
    if (same) { // particles appended (filler wire): the old ones keep their rows
      const map = new Int32Array(b.count).fill(-1);
      for (let i = 0; i < a.count; i++) map[i] = i;
      return map;
    }
  }
  const where = new Map();
  for (let i = 0; i < a.count; i++) where.set(a.ids[i], i);
  const map = new Int32Array(b.count);
  for (let j = 0; j < b.count; j++) map[j] = where.get(b.ids[j]) ?? -1;
  return map;
}

export class SnapshotInterpolator {
  constructor({ delayIntervals = 1.5, maxFrames = 4 } = {}) {
    this.delayIntervals = delayIntervals; // playback delay in mean inter-arrival intervals
    this.maxFrames = maxFrames;
    this.frames = [];
    this.meanInterval = 1 / 30;
    this.maps = new WeakMap(); // newer frame -> index map into its predecessor
    this.out = null;
  }

  /** Adds a decoded snapshot received at local time `now` (seconds). A key frame after a gap
   *  (reconnect) is pushed the same way; the first frame after reset() snaps. */
  push(frame, now) {
    const recycled = this.frames.length >= this.maxFrames ? this.frames[0] : null;
    const f = ownedFrame(frame, now, recycled);
    const last = this.frames[this.frames.length - 1];
    if (last) {
      const dt = now - last.receivedAt;
      if (dt > 0 && dt < 1) this.meanInterval += 0.1 * (dt - this.meanInterval);
      this.maps.set(f, matchByIds(last, f));
    }
    this.frames.push(f);
    while (this.frames.length > this.maxFrames) this.frames.shift();
    return f;
  }

  reset() {
    this.frames = [];
  }

  get latest() {
    return this.frames[this.frames.length - 1] ?? null;
  }

  get delay() {
    return this.delayIntervals * this.meanInterval;
  }

  /** Pair of frames and blend factor for playback at local time `now`. */
  bracket(now) {
    const fs = this.frames;
    if (fs.length === 0) return null;
    const tp = now - this.delay;
    for (let i = fs.length - 1; i > 0; i--) {
      const a = fs[i - 1], b = fs[i];
      if (tp >= a.receivedAt) {
        const span = b.receivedAt - a.receivedAt;
        const alpha = span > 0 ? Math.min(1, Math.max(0, (tp - a.receivedAt) / span)) : 1;
        return { a, b, alpha };
      }
    }
    return { a: fs[0], b: fs[0], alpha: 1 }; // playback time is before the oldest kept frame
  }

  /**
   * Interpolated state at `now`: {count, ids, positions, temperature, phase, t, alpha}.
   * `rows` (optional): only these rows are computed (the dynamic particles; static ones do not
   * move), the others hold stale values. The returned arrays are reused between calls.
   */
  sample(now, rows = null) {
    const br = this.bracket(now);
    if (!br) return null;
    const { a, b, alpha } = br;
    const n = b.count;
    if (!this.out || this.out.positions.length < 3 * n) {
      const cap = Math.max(n, 1024);
      this.out = { positions: new Float32Array(3 * cap), temperature: new Float32Array(cap) };
    }
    const P = this.out.positions, T = this.out.temperature;
    const map = a === b ? null : this.maps.get(b);
    const w = 1 - alpha;
    if (a === b || (map === undefined)) {
      P.set(b.positions); T.set(b.temperature);
    } else {
      const m = rows ? rows.length : n;
      for (let k = 0; k < m; k++) {
        const j = rows ? rows[k] : k;
        const i = map === null ? j : map[j];
        if (i < 0) {
          P[3 * j] = b.positions[3 * j]; P[3 * j + 1] = b.positions[3 * j + 1]; P[3 * j + 2] = b.positions[3 * j + 2];
          T[j] = b.temperature[j];
          continue;
        }
        P[3 * j] = w * a.positions[3 * i] + alpha * b.positions[3 * j];
        P[3 * j + 1] = w * a.positions[3 * i + 1] + alpha * b.positions[3 * j + 1];
        P[3 * j + 2] = w * a.positions[3 * i + 2] + alpha * b.positions[3 * j + 2];
        T[j] = w * a.temperature[i] + alpha * b.temperature[j];
      }
    }
    return {
      count: n, ids: b.ids, phase: b.phase, alpha,
      t: w * a.t + alpha * b.t,
      positions: P.subarray(0, 3 * n), temperature: T.subarray(0, n),
    };
  }
}
