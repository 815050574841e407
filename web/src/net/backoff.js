// Reconnect delays: exponential backoff with full jitter, capped, reset once a connection has
// stayed up. Pure (random source injectable) so the schedule is unit-tested.

export class Backoff {
  constructor({ initial = 0.25, max = 8, factor = 2, jitter = 0.5, random = Math.random } = {}) {
    if (!(initial > 0 && max >= initial && factor >= 1)) throw new RangeError('bad backoff parameters');
    this.initial = initial;
    this.max = max;
    this.factor = factor;
    this.jitter = jitter; // fraction of the delay that is randomised
    this.random = random;
    this.attempt = 0;
  }

  /** Delay in seconds before the next attempt; each call counts one attempt. */
  next() {
    const base = Math.min(this.max, this.initial * this.factor ** this.attempt);
    this.attempt++;
    return base * (1 - this.jitter + this.jitter * this.random());
  }

  reset() {
    this.attempt = 0;
  }
}

/**
 * Connection state machine for the on-screen indicator: 'connecting' -> 'open' ->
 * 'reconnecting' (with attempt count and next delay) -> 'open' ... or 'closed' (given up / left).
 */
export class ConnectionState {
  constructor() {
    this.state = 'connecting';
    this.attempt = 0;
    this.retryIn = 0;
    this.lastError = null;
    this.reconnects = 0;
  }

  opened() {
    if (this.state === 'reconnecting') this.reconnects++;
    this.state = 'open';
    this.attempt = 0;
    this.lastError = null;
  }

  lost(reason, retryIn) {
    this.state = 'reconnecting';
    this.attempt++;
    this.retryIn = retryIn;
    this.lastError = reason ?? null;
  }

  closed(reason) {
    this.state = 'closed';
    this.lastError = reason ?? null;
  }

  label() {
    switch (this.state) {
      case 'open': return 'connected';
      case 'connecting': return 'connecting…';
      case 'reconnecting':
        return `connection lost${this.lastError ? ` (${this.lastError})` : ''} – reconnecting in ${this.retryIn.toFixed(1)} s (attempt ${this.attempt})`;
      default: return `disconnected${this.lastError ? `: ${this.lastError}` : ''}`;
    }
  }
}
