// The student's camera stream (10 Hz at most, only on change, valid `camera` messages) and the
// instructor's eased following of it.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { CameraStream, cameraFields, cameraChanged } from '../../web/src/student/camera_stream.js';
import { followStep, easeFactor } from '../../web/src/instructor/camera_follow.js';
import { encodeMessage, decodeMessage } from '../../web/src/protocol/index.js';

const CAM = { position: [0.1, -0.3, 0.2], target: [0, 0, 0.01], up: [0, 0, 2], fov: 40 };
const near = (a, b, eps = 1e-12) => a.every((v, i) => Math.abs(v - b[i]) <= eps);

test('cameraFields gives a message the codec accepts, up normalised', () => {
  const m = cameraFields(CAM, 3.25);
  assert.deepEqual(m.up, [0, 0, 1]);
  const back = decodeMessage(encodeMessage(m), { direction: 'c2s' });
  assert.equal(back.t, 'camera');
  assert.deepEqual(back.position, CAM.position);
  assert.equal(back.fov, 40);
  assert.equal(back.t_client, 3.25);
});

test('cameraFields refuses what the protocol would refuse', () => {
  assert.equal(cameraFields({ ...CAM, position: [NaN, 0, 0] }, 1), null);
  assert.equal(cameraFields({ ...CAM, up: [0, 0, 0] }, 1), null);
  assert.equal(cameraFields({ ...CAM, fov: 180 }, 1), null);
  assert.equal(cameraFields(CAM, -1), null);
});

test('cameraChanged ignores sub-0.1 mm jitter', () => {
  const up = [0, 0, 1];
  const a = { ...CAM, up };
  assert.equal(cameraChanged(a, { ...a, position: [0.10005, -0.3, 0.2] }), false);
  assert.equal(cameraChanged(a, { ...a, position: [0.1005, -0.3, 0.2] }), true);
  assert.equal(cameraChanged(a, { ...a, fov: 41 }), true);
  assert.equal(cameraChanged(a, { ...a, target: [0, 0.001, 0.01] }), true);
  assert.equal(cameraChanged(null, a), true);
});

test('CameraStream sends at most 10 Hz and only when the view changed', () => {
  let t = 0;
  const sent = [];
  const s = new CameraStream({ rateHz: 10, now: () => t, send: (m) => { sent.push(m); return true; } });
  for (let i = 0; i < 60; i++) { // one second of 60 Hz frames, camera moving every frame
    t = i / 60;
    s.update({ ...CAM, position: [0.1 + i * 1e-3, -0.3, 0.2] });
  }
  assert.ok(sent.length >= 9 && sent.length <= 10, `${sent.length} messages`);
  for (let i = 1; i < sent.length; i++) assert.ok(sent[i].t_client - sent[i - 1].t_client >= 0.1 - 1e-9);
  const n = sent.length;
  for (let i = 60; i < 120; i++) { t = i / 60; s.update({ ...CAM, position: [0.2, -0.3, 0.2] }); } // still
  assert.equal(sent.length, n + 1); // the final position once, then nothing
  s.reset();
  t += 0.01;
  s.update({ ...CAM, position: [0.2, -0.3, 0.2] });
  assert.equal(sent.length, n + 2); // a reconnect sends the view again
});

test('CameraStream retries when the socket could not send', () => {
  let t = 0, ok = false;
  const sent = [];
  const s = new CameraStream({ now: () => t, send: (m) => { if (ok) sent.push(m); return ok; } });
  s.update(CAM);
  ok = true;
  t = 0.01;
  assert.equal(s.update(CAM), 1);
  assert.equal(sent.length, 1);
  assert.throws(() => new CameraStream({ rateHz: 100, send: () => true }), RangeError);
});

test('followStep eases towards the goal, keeps up unit and converges', () => {
  const goal = { position: [1, 0, 0], target: [0, 0, 0], up: [0, 1, 0], fov: 60 };
  const start = { position: [0, 0, 0], target: [0, 0, 1], up: [0, 0, 1], fov: 40 };
  const first = followStep(null, goal, 0.016);
  assert.deepEqual(first, goal); // nothing shown yet: jump
  let cam = start;
  cam = followStep(cam, goal, 0.15, 0.15);
  assert.ok(Math.abs(cam.position[0] - (1 - Math.exp(-1))) < 1e-12);
  assert.ok(cam.fov > 40 && cam.fov < 60);
  assert.ok(Math.abs(Math.hypot(...cam.up) - 1) < 1e-12);
  for (let i = 0; i < 120; i++) cam = followStep(cam, goal, 1 / 60, 0.15);
  assert.ok(near(cam.position, goal.position, 1e-4) && near(cam.up, goal.up, 1e-4) && Math.abs(cam.fov - 60) < 1e-3);
  const flipped = followStep({ ...goal, up: [0, -1, 0] }, goal, 1, 1 / Math.log(2)); // half way: up degenerate
  assert.deepEqual(flipped.up, [0, 1, 0]);
  assert.equal(easeFactor(0, 0.1), 0);
  assert.equal(easeFactor(0.1, 0), 1);
});
