// Torch poses leave the browser at a steady rate (default 60 Hz), each stamped with a sequence
// number and the sender's clock, whatever the input device's own rate is: the latest sampled
// pose is sent on every tick. The clock and timer are injected so node tests drive it.

export class PoseStream {
  constructor({ rateHz = 60, now = () => performance.now() / 1000, send }) {
    if (!(rateHz > 0 && rateHz <= 240)) throw new RangeError('pose rate must be in (0, 240] Hz');
    this.period = 1 / rateHz;
    this.now = now;
    this.send = send;
    this.seq = 0;
    this.latest = null;
    this.nextDue = null;
  }

  /** Records the newest pose {tip:[m], axis:[unit], arc:bool}; sent on the next tick. */
  update(pose) {
    this.latest = pose;
  }

  /**
   * Call often (e.g. every animation frame and from a timer); sends when a period has elapsed.
   * Late ticks send once and re-phase the schedule instead of bursting catch-up messages.
   * Returns the number of messages sent (0 or 1).
   */
  tick() {
    if (!this.latest) return 0;
    const t = this.now();
    if (this.nextDue !== null && t < this.nextDue) return 0;
    this.nextDue = this.nextDue === null || t - this.nextDue > this.period ? t + this.period : this.nextDue + this.period;
    const msg = { seq: this.seq++, t, tip: this.latest.tip, axis: this.latest.axis, arc: !!this.latest.arc };
    this.send(msg);
    return 1;
  }
}
