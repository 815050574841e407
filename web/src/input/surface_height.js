// Height field of the workpiece's top surface from the particles (max height per horizontal
// cell), and a ray march against it: where the mouse ray meets the metal, grooves and beads
// included. Axes from scene_axes.js (z up).
import { UP_AXIS as U, PLANE_AXES } from '../scene_axes.js';

const [A, B] = PLANE_AXES;

export class SurfaceHeight {
  constructor({ lo, hi }, cellM) {
    if (!(cellM > 0)) throw new RangeError('cell size must be positive');
    this.lo = lo; this.hi = hi; this.cell = cellM;
    this.nx = Math.max(1, Math.ceil((hi[A] - lo[A]) / cellM));
    this.nz = Math.max(1, Math.ceil((hi[B] - lo[B]) / cellM));
    this.h = new Float32Array(this.nx * this.nz).fill(-Infinity);
  }

  /** Rebuilds from particle positions (3N floats); `include(i)` may skip particles (e.g. droplets). */
  build(positions, count, include = null) {
    this.h.fill(-Infinity);
    const { lo, cell, nx, nz } = this;
    for (let i = 0; i < count; i++) {
      if (include && !include(i)) continue;
      const ix = Math.floor((positions[3 * i + A] - lo[A]) / cell);
      const iz = Math.floor((positions[3 * i + B] - lo[B]) / cell);
      if (ix < 0 || iz < 0 || ix >= nx || iz >= nz) continue;
      const k = iz * nx + ix;
      if (positions[3 * i + U] > this.h[k]) this.h[k] = positions[3 * i + U];
    }
    return this;
  }

  /** Surface height over the horizontal point (a, b) (scene x, y). */
  heightAt(a, b) {
    const ix = Math.floor((a - this.lo[A]) / this.cell);
    const iz = Math.floor((b - this.lo[B]) / this.cell);
    if (ix < 0 || iz < 0 || ix >= this.nx || iz >= this.nz) return -Infinity;
    return this.h[iz * this.nx + ix];
  }

  /** First point where the ray (origin, unit dir) goes below the surface, or null. */
  raycast(origin, dir, maxDist = 10) {
    // clip the ray to the box's horizontal footprint first, then march at a quarter cell
    let t0 = 0, t1 = maxDist;
    for (const k of [A, B]) {
      if (Math.abs(dir[k]) < 1e-12) {
        if (origin[k] < this.lo[k] || origin[k] > this.hi[k]) return null;
      } else {
        let a = (this.lo[k] - origin[k]) / dir[k], b = (this.hi[k] - origin[k]) / dir[k];
        if (a > b) [a, b] = [b, a];
        t0 = Math.max(t0, a); t1 = Math.min(t1, b);
      }
    }
    if (t0 > t1) return null;
    const step = this.cell / 4;
    let prevT = t0;
    for (let t = t0; t <= t1; t += step) {
      const p = [origin[0] + dir[0] * t, origin[1] + dir[1] * t, origin[2] + dir[2] * t];
      const h = this.heightAt(p[A], p[B]);
      if (p[U] <= h) {
        // bisect between the last point above and this one
        let a = prevT, b = t;
        for (let i = 0; i < 20; i++) {
          const m = 0.5 * (a + b);
          const up = origin[U] + dir[U] * m;
          if (up <= this.heightAt(origin[A] + dir[A] * m, origin[B] + dir[B] * m)) b = m; else a = m;
        }
        return [origin[0] + dir[0] * b, origin[1] + dir[1] * b, origin[2] + dir[2] * b];
      }
      prevT = t;
    }
    return null;
  }
}
