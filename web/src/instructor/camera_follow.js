// "Follow the student's camera": the instructor's view eases towards the newest camera the
// student sent (10 Hz messages, 60 Hz display), so it glides instead of jumping. Pure.

/** Fraction of the remaining way covered in `dt` seconds with time constant `tau` seconds. */
export function easeFactor(dt, tau) {
  if (!(dt > 0)) return 0;
  if (!(tau > 0)) return 1;
  return 1 - Math.exp(-dt / tau);
}

const lerp3 = (a, b, k) => [a[0] + (b[0] - a[0]) * k, a[1] + (b[1] - a[1]) * k, a[2] + (b[2] - a[2]) * k];

/**
 * One display frame of following: current and goal are {position, target, up, fov} (metres,
 * unit up, degrees); returns the camera to show now. Up stays a unit vector; if the eased up is
 * degenerate (a half turn in one step) the goal's up is taken.
 */
export function followStep(current, goal, dt, tau = 0.15) {
  if (!current) return { position: [...goal.position], target: [...goal.target], up: [...goal.up], fov: goal.fov };
  const k = easeFactor(dt, tau);
  const up = lerp3(current.up, goal.up, k);
  const n = Math.hypot(up[0], up[1], up[2]);
  return {
    position: lerp3(current.position, goal.position, k),
    target: lerp3(current.target, goal.target, k),
    up: n > 1e-6 ? [up[0] / n, up[1] / n, up[2] / n] : [...goal.up],
    fov: current.fov + (goal.fov - current.fov) * k,
  };
}
