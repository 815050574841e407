import { test } from 'node:test';
import assert from 'node:assert/strict';
import { ViewSpaceMapping, Calibration, DEFAULT_CALIBRATION } from '../../web/src/input/view_mapping.js';
import { torchFromLeapFrame, PinchTrigger } from '../../web/src/input/leap_frame.js';
import { lookAtMatrix, transformPoint, invertRigid, sub, length } from '../../web/src/input/vec3.js';
import { SurfaceHeight } from '../../web/src/input/surface_height.js';
import { PoseStream } from '../../web/src/input/pose_stream.js';

const near3 = (a, b, tol = 1e-9) => assert.ok(length(sub(a, b)) <= tol, `${a} vs ${b}`);

test('hand at the calibration origin lands on the anchor; moves scale by metresPerMm', () => {
  const m = new ViewSpaceMapping({ originMm: [10, 150, 20], anchorView: [0, 0, -0.3], metresPerMm: 0.001 });
  near3(m.pointToView([10, 150, 20]), [0, 0, -0.3]);
  near3(m.pointToView([60, 150, 20]), [0.05, 0, -0.3], 1e-12); // right
  near3(m.pointToView([10, 170, 20]), [0, 0.02, -0.3], 1e-12); // up
  near3(m.pointToView([10, 150, 50]), [0, 0, -0.27], 1e-12); // towards the user = towards the camera
});

test('camera-relative: orbiting the camera keeps the torch at the same place on screen', () => {
  const m = new ViewSpaceMapping(DEFAULT_CALIBRATION);
  const hand = [30, 220, -10];
  for (const eye of [[0.3, 0, 0.2], [0, -0.3, 0.2], [-0.2, 0.2, 0.3]]) {
    const cam = lookAtMatrix(eye, [0, 0, 0], [0, 0, 1]);
    const world = m.pointToWorld(hand, cam);
    near3(transformPoint(invertRigid(cam), world), m.pointToView(hand), 1e-12);
  }
  // and world positions differ between cameras (it is not a world-space mapping)
  const w1 = m.pointToWorld(hand, lookAtMatrix([0.3, 0, 0.2], [0, 0, 0], [0, 0, 1]));
  const w2 = m.pointToWorld(hand, lookAtMatrix([0, -0.3, 0.2], [0, 0, 0], [0, 0, 1]));
  assert.ok(length(sub(w1, w2)) > 0.01);
});

test('finger pointing down in Leap space points along the camera -y (screen down) in the desktop mount', () => {
  const m = new ViewSpaceMapping(DEFAULT_CALIBRATION);
  near3(m.directionToView([0, -1, 0]), [0, -1, 0]);
  const cam = lookAtMatrix([0, -0.3, 0.3], [0, 0, 0], [0, 0, 1]);
  const d = m.directionToWorld([0, -1, 0], cam);
  assert.ok(d[2] < -0.5, `should point mostly down in the world, got ${d}`);
});

test('facing-user mount: device y (out of its face) is towards the user, device z is down', () => {
  const m = new ViewSpaceMapping({ ...DEFAULT_CALIBRATION, originMm: [0, 0, 0], anchorView: [0, 0, 0], metresPerMm: 0.001, mount: 'facing-user' });
  near3(m.pointToView([0, 100, 0]), [0, 0, 0.1], 1e-12);
  near3(m.pointToView([0, 0, 100]), [0, -0.1, 0], 1e-12);
  assert.throws(() => m.setCalibration({ ...DEFAULT_CALIBRATION, mount: 'ceiling' }), RangeError);
});

test('two-point calibration recovers origin, anchor and scale', () => {
  const truth = new ViewSpaceMapping({ originMm: [5, 180, 0], anchorView: [0.01, -0.02, -0.35], metresPerMm: 0.0004 });
  const cal = new Calibration('desktop');
  const h1 = [5, 180, 0], h2 = [155, 190, -20];
  assert.equal(cal.capture(h1, truth.pointToView(h1)), null);
  assert.equal(cal.step, 1);
  const res = cal.capture(h2, truth.pointToView(h2));
  assert.ok(Math.abs(res.metresPerMm - 0.0004) < 1e-12);
  const m = new ViewSpaceMapping(res);
  const probe = [80, 230, 40];
  near3(m.pointToView(probe), truth.pointToView(probe), 1e-12);
  assert.throws(() => cal.capture(h1, [0, 0, 0]), /already complete/);
});

test('calibration refuses two points too close together', () => {
  const cal = new Calibration();
  cal.capture([0, 200, 0], [0, 0, -0.3]);
  assert.throws(() => cal.capture([5, 200, 0], [0.05, 0, -0.3]), RangeError);
  assert.throws(() => new ViewSpaceMapping({ ...DEFAULT_CALIBRATION, metresPerMm: 0 }), RangeError);
});

const leapFrame = (pinch = 0, type = 'right') => ({
  id: 1, timestamp: 1000,
  hands: [{ id: 7, type, pinchStrength: pinch, palmPosition: [0, 180, 0] }],
  pointables: [
    { id: 70, handId: 7, type: 0, tipPosition: [-30, 170, 0], direction: [0, -1, 0] },
    { id: 71, handId: 7, type: 1, tipPosition: [10, 160, 5], stabilizedTipPosition: [10, 161, 5], direction: [0, -0.8, -0.6] },
  ],
});

test('Leap frame: index finger of the right hand is the torch; stabilised tip preferred', () => {
  const t = torchFromLeapFrame(leapFrame(0.3));
  assert.deepEqual(t.tipMm, [10, 161, 5]);
  assert.deepEqual(t.direction, [0, -0.8, -0.6]);
  assert.equal(t.pinch, 0.3);
  assert.equal(torchFromLeapFrame({ hands: [], pointables: [] }), null);
  assert.equal(torchFromLeapFrame({ hands: [{ id: 1 }], pointables: [{ handId: 1, type: 1, tipPosition: [NaN, 0, 0], direction: [0, -1, 0] }] }), null);
});

test('pinch trigger has hysteresis', () => {
  const p = new PinchTrigger({ on: 0.8, off: 0.5 });
  assert.deepEqual([0.2, 0.79, 0.85, 0.6, 0.51, 0.5, 0.7].map((s) => p.update(s)), [false, false, true, true, true, false, false]);
  assert.throws(() => new PinchTrigger({ on: 0.5, off: 0.6 }), RangeError);
});

test('surface height field: ray from above hits the top of a plate with a groove', () => {
  const pos = [];
  for (let x = 0; x <= 0.05; x += 0.001) for (let y = 0; y <= 0.02; y += 0.001) {
    const top = Math.abs(y - 0.01) < 0.0025 ? 0.002 : 0.004; // groove along x at y = 1 cm
    for (let z = 0; z <= top + 1e-9; z += 0.001) pos.push(x, y, z);
  }
  const s = new SurfaceHeight({ lo: [0, 0, 0], hi: [0.05, 0.02, 0.01] }, 0.001).build(Float32Array.from(pos), pos.length / 3);
  const hit = s.raycast([0.025, 0.004, 0.1], [0, 0, -1]);
  assert.ok(Math.abs(hit[2] - 0.004) < 1e-6, `${hit}`);
  const inGroove = s.raycast([0.0255, 0.0105, 0.1], [0, 0, -1]);
  assert.ok(Math.abs(inGroove[2] - 0.002) < 1e-6, `${inGroove}`);
  const slanted = s.raycast([-0.05, 0.004, 0.054], [Math.SQRT1_2, 0, -Math.SQRT1_2]);
  assert.ok(slanted && Math.abs(slanted[2] - 0.004) < 1e-4 && Math.abs(slanted[0] - 0.0) < 1.5e-3, `${slanted}`);
  assert.equal(s.raycast([0.2, 0.2, 0.1], [0, 0, -1]), null, 'outside the workpiece');
});

test('pose stream sends at a steady rate with increasing seq and timestamps, no catch-up bursts', () => {
  let now = 0;
  const sent = [];
  const ps = new PoseStream({ rateHz: 60, now: () => now, send: (m) => sent.push(m) });
  assert.equal(ps.tick(), 0, 'nothing to send before the first pose');
  ps.update({ tip: [0, 0, 0.01], axis: [0, 0, -1], arc: true });
  for (let i = 0; i < 600; i++) { now = i / 600; ps.tick(); } // polled at 600 Hz for 1 s
  assert.ok(sent.length >= 59 && sent.length <= 61, `${sent.length} messages`);
  sent.forEach((m, i) => { assert.equal(m.seq, i); if (i) assert.ok(m.t > sent[i - 1].t); });
  const before = sent.length;
  now = 5; ps.tick(); now = 5.001; ps.tick();
  assert.equal(sent.length, before + 1, 'a late tick sends once');
  assert.throws(() => new PoseStream({ rateHz: 0, send() {} }), RangeError);
});
