// The student's view camera leaves the browser as `camera` messages (proto/schema.json) so an
// instructor can follow it: at most `rateHz` (default 10 Hz) and only when the view changed, the
// newest view winning. Pure: the clock is injected, the caller samples the camera.

const POSITION_EPS_M = 1e-4; // smaller moves of eye or target are not worth a message
const FOV_EPS_DEG = 0.01;
const UP_EPS = 1e-4;

const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

/** Camera {position, target, up, fov} -> the `camera` message fields; null when not sendable. */
export function cameraFields(cam, tClient) {
  const n = Math.hypot(cam.up[0], cam.up[1], cam.up[2]);
  const finite = [...cam.position, ...cam.target, ...cam.up, cam.fov, tClient].every(Number.isFinite);
  if (!finite || !(n > 0) || !(cam.fov >= 1 && cam.fov <= 179) || !(tClient >= 0)) return null;
  return {
    t: 'camera', t_client: tClient,
    position: [cam.position[0], cam.position[1], cam.position[2]],
    target: [cam.target[0], cam.target[1], cam.target[2]],
    up: [cam.up[0] / n, cam.up[1] / n, cam.up[2] / n],
    fov: cam.fov,
  };
}

/** True when two cameras differ by more than the thresholds above. */
export function cameraChanged(a, b) {
  if (!a || !b) return true;
  return dist(a.position, b.position) > POSITION_EPS_M || dist(a.target, b.target) > POSITION_EPS_M
    || dist(a.up, b.up) > UP_EPS || Math.abs(a.fov - b.fov) > FOV_EPS_DEG;
}

export class CameraStream {
  constructor({ rateHz = 10, now = () => performance.now() / 1000, send }) {
    if (!(rateHz > 0 && rateHz <= 30)) throw new RangeError('camera rate must be in (0, 30] Hz');
    this.period = 1 / rateHz;
    this.now = now;
    this.send = send; // (message fields) -> bool: false when not sent (not connected yet)
    this.lastSent = null;
    this.lastTime = -Infinity;
    this.sent = 0;
  }

  /** Offer the current camera; sends it when a period has passed and it changed. Returns 0 or 1. */
  update(cam) {
    const t = this.now();
    if (t - this.lastTime < this.period) return 0;
    const msg = cameraFields(cam, t); // compared normalised, as sent
    if (!msg || !cameraChanged(msg, this.lastSent) || !this.send(msg)) return 0;
    this.lastSent = { position: msg.position, target: msg.target, up: msg.up, fov: msg.fov };
    this.lastTime = t;
    this.sent++;
    return 1;
  }

  /** Forget what was sent (a reconnect): the next update sends the view again. */
  reset() {
    this.lastSent = null;
    this.lastTime = -Infinity;
  }
}
