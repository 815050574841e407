// Temperature colour map (for the "temperature" toggle and its legend): a perceptually ordered
// dark-blue -> purple -> orange -> yellow ramp (control points sampled from matplotlib's "inferno").

const STOPS = [
  [0.0, [0.001, 0.0, 0.014]],
  [0.125, [0.078, 0.043, 0.206]],
  [0.25, [0.258, 0.039, 0.406]],
  [0.375, [0.416, 0.106, 0.433]],
  [0.5, [0.578, 0.148, 0.404]],
  [0.625, [0.736, 0.216, 0.33]],
  [0.75, [0.865, 0.317, 0.226]],
  [0.875, [0.955, 0.48, 0.096]],
  [1.0, [0.988, 0.998, 0.645]],
];

/** sRGB colour [r, g, b] in 0..1 for a value u in 0..1 (clamped). */
export function inferno(u) {
  const x = Math.min(Math.max(u, 0), 1);
  for (let i = 1; i < STOPS.length; i++) {
    const [u1, c1] = STOPS[i];
    if (x <= u1) {
      const [u0, c0] = STOPS[i - 1];
      const f = (x - u0) / (u1 - u0);
      return [0, 1, 2].map((k) => c0[k] + f * (c1[k] - c0[k]));
    }
  }
  return STOPS[STOPS.length - 1][1].slice();
}

/** Temperature range of the map, kelvin; default covers room temperature to well above steel's liquidus. */
export const DEFAULT_RANGE = { tMin: 293, tMax: 2300 };

export function temperatureToUnit(T, range = DEFAULT_RANGE) {
  return (T - range.tMin) / (range.tMax - range.tMin);
}

/** RGBA8 lookup table, sRGB encoded, for the shading pass. */
export function buildColormapLUT(size = 256) {
  const data = new Uint8Array(size * 4);
  for (let i = 0; i < size; i++) {
    const c = inferno(i / (size - 1));
    data.set([c[0] * 255, c[1] * 255, c[2] * 255, 255].map(Math.round), i * 4);
  }
  return { data, size };
}

/** Tick labels for the legend: n evenly spaced temperatures in kelvin. */
export function legendTicks(range = DEFAULT_RANGE, n = 5) {
  const out = [];
  for (let i = 0; i < n; i++) out.push(range.tMin + ((range.tMax - range.tMin) * i) / (n - 1));
  return out;
}
