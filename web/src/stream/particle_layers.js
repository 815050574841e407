// Which particles must be re-splatted every frame and which can live in a cached depth layer.
// "Static": solid, cool (below hotK), and not moved for `quietSnapshots` snapshots. The static
// layer is rebuilt at a limited rate, except when a static particle moves: then at once, so no
// stale copy is ever drawn away from the real one. Heat arrives before melting, so particles
// leave the static layer (by temperature) well before they start to move.

export const PHASE_SOLID = 0;

export class ParticleLayers {
  constructor({ quietSnapshots = 15, moveEpsM = 5e-5, hotK = 1000, tempEpsK = 20, minRebuildInterval = 0.25 } = {}) {
    Object.assign(this, { quietSnapshots, moveEpsM, hotK, tempEpsK, minRebuildInterval });
    this.count = 0;
    this.quiet = new Uint16Array(0); // consecutive quiet snapshots per particle (by slot)
    this.isStatic = new Uint8Array(0);
    this.lastPos = new Float32Array(0);
    this.splatTemp = new Float32Array(0); // temperature when the static layer was last splatted
    this.staticIndices = new Uint32Array(0);
    this.dynamicIndices = new Uint32Array(0);
    this.staticVersion = 0; // bumps whenever the static layer's content must be re-splatted
    this.lastRebuild = -Infinity;
    this.pendingRebuild = true;
  }

  /** Feeds one snapshot (owned frame, particles in slot order). `now` in seconds. */
  update(frame, now) {
    const n = frame.count;
    if (n !== this.count) this.resize(n, frame);
    const P = frame.positions, T = frame.temperature, ph = frame.phase;
    let urgent = false;
    let tempDrift = false;
    for (let i = 0; i < n; i++) {
      const dx = P[3 * i] - this.lastPos[3 * i], dy = P[3 * i + 1] - this.lastPos[3 * i + 1], dz = P[3 * i + 2] - this.lastPos[3 * i + 2];
      const moved = dx * dx + dy * dy + dz * dz > this.moveEpsM * this.moveEpsM;
      if (moved) { this.lastPos[3 * i] = P[3 * i]; this.lastPos[3 * i + 1] = P[3 * i + 1]; this.lastPos[3 * i + 2] = P[3 * i + 2]; }
      const active = moved || ph[i] !== PHASE_SOLID || T[i] >= this.hotK;
      this.quiet[i] = active ? 0 : Math.min(this.quiet[i] + 1, 65535);
      const wantStatic = this.quiet[i] >= this.quietSnapshots;
      if (this.isStatic[i]) {
        if (moved) urgent = true;
        if (!wantStatic) this.pendingRebuild = true;
        else if (Math.abs(T[i] - this.splatTemp[i]) > this.tempEpsK) tempDrift = true;
      } else if (wantStatic) this.pendingRebuild = true;
    }
    if (tempDrift) this.pendingRebuild = true;
    if (urgent || (this.pendingRebuild && now - this.lastRebuild >= this.minRebuildInterval)) this.rebuild(frame, now);
  }

  /** A rebuild deferred by the rate limit happens here once it is due (called every display frame). */
  poll(frame, now) {
    if (this.pendingRebuild && frame && frame.count === this.count && now - this.lastRebuild >= this.minRebuildInterval) {
      this.rebuild(frame, now);
      return true;
    }
    return false;
  }

  resize(n, frame) {
    // a changed particle count (filler added, or a new key frame): start over, all dynamic
    this.count = n;
    this.quiet = new Uint16Array(n);
    this.isStatic = new Uint8Array(n);
    this.lastPos = Float32Array.from(frame.positions.subarray(0, 3 * n));
    this.splatTemp = new Float32Array(n);
    this.pendingRebuild = true;
  }

  rebuild(frame, now) {
    const n = this.count;
    let ns = 0;
    for (let i = 0; i < n; i++) {
      const s = this.quiet[i] >= this.quietSnapshots ? 1 : 0;
      this.isStatic[i] = s;
      ns += s;
    }
    this.staticIndices = new Uint32Array(ns);
    this.dynamicIndices = new Uint32Array(n - ns);
    let a = 0, b = 0;
    for (let i = 0; i < n; i++) {
      if (this.isStatic[i]) { this.staticIndices[a++] = i; this.splatTemp[i] = frame.temperature[i]; }
      else this.dynamicIndices[b++] = i;
    }
    this.staticVersion++;
    this.lastRebuild = now;
    this.pendingRebuild = false;
  }
}
