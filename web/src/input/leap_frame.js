// Reading the torch from one Leap frame (a leapjs Frame or the raw v6 JSON: the property
// names are the same): the index finger is the torch, its tip the contact tip, its direction
// the torch axis, and a pinch of thumb and middle finger (pinchStrength) pulls the trigger.

export const FINGER_INDEX = 1;

/** {tipMm, direction, pinch, handId} of the chosen hand's index finger, or null. */
export function torchFromLeapFrame(frame, preferHand = 'right') {
  const hands = frame?.hands ?? [];
  if (hands.length === 0) return null;
  const hand = hands.find((h) => h.type === preferHand) ?? hands[0];
  const fingers = (frame.pointables ?? []).filter((p) => p.handId === hand.id);
  const index = fingers.find((p) => p.type === FINGER_INDEX) ?? fingers[0];
  if (!index) return null;
  const tip = index.stabilizedTipPosition ?? index.tipPosition;
  if (!validVec(tip) || !validVec(index.direction)) return null;
  return {
    tipMm: [tip[0], tip[1], tip[2]],
    direction: [index.direction[0], index.direction[1], index.direction[2]],
    pinch: Number.isFinite(hand.pinchStrength) ? hand.pinchStrength : 0,
    handId: hand.id,
  };
}

function validVec(v) {
  return Array.isArray(v) || ArrayBuffer.isView(v) ? v.length >= 3 && [0, 1, 2].every((k) => Number.isFinite(v[k])) : false;
}

/** Pinch trigger with hysteresis, so a pinch held near the threshold does not flicker the arc. */
export class PinchTrigger {
  constructor({ on = 0.8, off = 0.5 } = {}) {
    if (!(off < on)) throw new RangeError('release threshold must be below the press threshold');
    this.on = on;
    this.off = off;
    this.pressed = false;
  }

  update(strength) {
    if (!this.pressed && strength >= this.on) this.pressed = true;
    else if (this.pressed && strength <= this.off) this.pressed = false;
    return this.pressed;
  }
}
