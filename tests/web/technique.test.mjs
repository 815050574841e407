import { test } from 'node:test';
import assert from 'node:assert/strict';
import { travelAngleDeg, workAngleDeg, ctwd, TravelEstimator, techniqueFigures, poseFromTechnique } from '../../web/src/input/technique.js';

const N = [0, 1, 0];
const X = [1, 0, 0];
const deg = (d) => (d * Math.PI) / 180;
const near = (a, b, tol, msg) => assert.ok(Math.abs(a - b) <= tol, `${msg ?? ''} ${a} vs ${b}`);

test('upright torch: 0 deg travel, 90 deg work angle', () => {
  near(travelAngleDeg([0, -1, 0], N, X), 0, 1e-9);
  near(workAngleDeg([0, -1, 0], N, X), 90, 1e-9);
});

test('push is positive, drag negative (15 deg)', () => {
  const push = [Math.sin(deg(15)), -Math.cos(deg(15)), 0]; // wire points ahead (+x = travel)
  near(travelAngleDeg(push, N, X), 15, 1e-9);
  near(travelAngleDeg([-push[0], push[1], 0], N, X), -15, 1e-9);
  near(workAngleDeg(push, N, X), 90, 1e-9, 'tilt along the weld axis leaves the work angle');
});

test('work angle 45 deg when the torch leans sideways (fillet-like)', () => {
  // side = weld x normal = x * y = +z; torch top leaning to +z -> wire points to -z
  const a = [0, -Math.cos(deg(45)), -Math.sin(deg(45))];
  near(workAngleDeg(a, N, X), 45, 1e-9);
  near(travelAngleDeg(a, N, X), 0, 1e-9);
  near(workAngleDeg([0, a[1], -a[2]], N, X), 135, 1e-9);
});

test('weld axis estimate slightly out of the surface plane is projected', () => {
  const push = [Math.sin(deg(10)), -Math.cos(deg(10)), 0];
  near(travelAngleDeg(push, N, [1, 0.2, 0]), 10, 1e-9);
});

test('CTWD along the axis: 15 mm upright, longer when tilted', () => {
  near(ctwd([0, 0.015, 0], [0, -1, 0], [0, 0, 0], N), 0.015, 1e-12);
  const a = [Math.sin(deg(30)), -Math.cos(deg(30)), 0];
  near(ctwd([0, 0.015, 0], a, [0.3, 0, 0.2], N), 0.015 / Math.cos(deg(30)), 1e-12);
  assert.equal(ctwd([0, 0.015, 0], [0, 1, 0], [0, 0, 0], N), Infinity, 'pointing away');
});

test('travel speed from noisy samples: 5 mm/s within 3 %, direction +x', () => {
  const est = new TravelEstimator({ window: 1.0, normal: N });
  let seed = 1;
  const rnd = () => ((seed = (seed * 16807) % 2147483647) / 2147483647 - 0.5);
  for (let i = 0; i <= 60; i++) {
    const t = i / 60;
    est.add(t, [0.005 * t + 2e-4 * rnd(), 0.015 + 2e-4 * rnd(), 2e-4 * rnd()]);
  }
  near(est.speed(), 0.005, 0.00015);
  assert.deepEqual(est.directionAlong([1, 0, 0]), [1, 0, 0]);
  const still = new TravelEstimator({ normal: N });
  assert.equal(still.speed(), 0);
  assert.deepEqual(still.directionAlong([1, 0, 0]), [1, 0, 0]);
});

test('vertical motion is not travel; old samples leave the window', () => {
  const est = new TravelEstimator({ window: 0.5, normal: N });
  for (let i = 0; i < 30; i++) est.add(i / 60, [0, 0.01 + i * 0.001, 0]);
  near(est.speed(), 0, 1e-9);
  est.add(5, [0, 0, 0]);
  assert.equal(est.samples.length, 1);
  est.add(4, [1, 0, 0]);
  assert.equal(est.samples.length, 1, 'out-of-order sample ignored');
});

test('poseFromTechnique is the inverse of the figures', () => {
  for (const [work, travel, d] of [[90, 0, 0.012], [70, 15, 0.018], [110, -20, 0.01], [45, 5, 0.02]]) {
    const pose = poseFromTechnique({ surfacePoint: [0.01, 0.002, -0.03], normal: N, weldAxis: [0, 0, -1], ctwdM: d, workAngle: work, travelAngle: travel });
    const f = techniqueFigures({ tip: pose.tip, axis: pose.axis, surfacePoint: [0.01, 0.002, -0.03], normal: N, weldAxis: [0, 0, -1] });
    near(f.workAngleDeg, work, 1e-9, 'work');
    near(f.travelAngleDeg, travel, 1e-9, 'travel');
    near(f.ctwdMm, d * 1000, 1e-9, 'ctwd');
  }
});

test('default travel plane is the scene horizontal (z up): vertical z motion is no travel', () => {
  const est = new TravelEstimator();
  for (let i = 0; i < 30; i++) est.add(i / 60, [0.001 * i, 0, 0.002 * i]);
  near(est.speed(), 0.06, 1e-9);
});

test('travelling backwards along the joint flips the weld direction; pauses keep it', () => {
  const est = new TravelEstimator({ window: 0.5, normal: N });
  for (let i = 0; i < 30; i++) est.add(i / 60, [-0.004 * (i / 60), 0.01, 0]);
  assert.deepEqual(est.directionAlong([1, 0, 0]), [-1, 0, 0]);
  for (let i = 30; i < 90; i++) est.add(i / 60, [-0.002, 0.01, 0]); // still
  assert.deepEqual(est.directionAlong([1, 0, 0]), [-1, 0, 0], 'sign held while still');
  const push = [-Math.sin(deg(12)), -Math.cos(deg(12)), 0]; // wire ahead of a torch moving to -x
  const f = techniqueFigures({ tip: [0, 0.015, 0], axis: push, surfacePoint: [0, 0, 0], normal: N, weldAxis: [1, 0, 0], estimator: est });
  near(f.travelAngleDeg, 12, 1e-9, 'push while travelling to -x');
});
