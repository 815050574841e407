// SessionSocket against a scripted in-memory WebSocket: hello on open, welcome -> open, snapshot
// frames from the shared vectors, need_key -> request_key, poses only after welcome, reconnect
// with backoff after a drop (decoder reset, fresh hello), final close on a refused token.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { dirname, join } from 'node:path';
import { SessionSocket } from '../../web/src/net/session_socket.js';
import { Backoff } from '../../web/src/net/backoff.js';
import { encodeMessage, decodeMessage } from '../../web/src/protocol/index.js';

const VECTORS = JSON.parse(readFileSync(join(dirname(fileURLToPath(import.meta.url)), '..', '..', 'proto', 'vectors', 'snapshots.json'), 'utf8'));
const stream = VECTORS.streams.find((s) => s.codec !== 'deflate' && s.frames.length >= 2);
const fromHex = (h) => Uint8Array.from(h.match(/../g).map((x) => parseInt(x, 16)));
const frames = stream.frames.map((f) => fromHex(f.hex));

class FakeSocket {
  static all = [];
  constructor(url) {
    this.url = url;
    this.readyState = 0;
    this.sent = [];
    this.bufferedAmount = 0;
    FakeSocket.all.push(this);
    queueMicrotask(() => { this.readyState = 1; this.onopen?.(); });
  }
  send(bytes) { this.sent.push(decodeMessage(bytes, { direction: 'c2s' })); }
  close(code = 1000, reason = '') { if (this.readyState === 3) return; this.readyState = 3; queueMicrotask(() => this.onclose?.({ code, reason })); }
  serverSends(msg) { const b = msg instanceof Uint8Array ? msg : encodeMessage(msg); this.onmessage?.({ data: b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength) }); }
  serverCloses(code, reason) { this.readyState = 3; this.onclose?.({ code, reason }); }
}

const welcome = { t: 'welcome', role: 'student', session: 's1', box_lo: stream.encoder.box_lo, box_hi: stream.encoder.box_hi, capacity: 100, spacing: 0.002, snapshot_hz: 30 };
const tick = () => new Promise((r) => setTimeout(r, 5));

const live = new Set();
process.on('beforeExit', () => live.forEach((s) => s.close()));

function open(handlers = {}) {
  FakeSocket.all = [];
  const events = { snaps: [], status: [], errors: [] };
  const sock = new SessionSocket({
    url: 'ws://x/ws/sessions/s1', session: 's1', token: 'tok', role: 'student', WebSocketImpl: FakeSocket,
    backoff: new Backoff({ initial: 0.01, max: 0.02, jitter: 0 }), pingInterval: 60,
    handlers: {
      onSnapshot: (s) => events.snaps.push({ count: s.count, frame: s.frame }),
      onStatus: (st) => events.status.push(st.state),
      onError: (e) => events.errors.push(e.code),
      ...handlers,
    },
  });
  live.add(sock);
  return { sock, events };
}

test('hello first, poses only after welcome, snapshots decoded in order', async (t) => {
  const { sock, events } = open();
  t.after(() => sock.close());
  await tick();
  const ws = FakeSocket.all[0];
  assert.deepEqual(ws.sent[0], { v: 1, t: 'hello', role: 'student', session: 's1', token: 'tok', client: 'weldsph-web/0.1' });
  const pose = { seq: 0, t: 1.0, tip: [0, 0, 0.01], axis: [0, 0, -1], arc: true, source: 'mouse', workAngleDeg: 90, travelAngleDeg: 10 };
  assert.equal(sock.sendPose(pose), false, 'no pose before welcome');
  ws.serverSends(welcome);
  assert.equal(sock.status.state, 'open');
  assert.equal(ws.sent.find((m) => m.t === 'ping')?.seq, 0, 'latency probe started');
  assert.equal(sock.sendPose(pose), true);
  const sent = ws.sent.find((m) => m.t === 'pose');
  assert.ok(Math.abs(sent.work_angle - Math.PI / 2) < 1e-12 && sent.t_client === 1.0 && sent.source === 'mouse');
  for (const f of frames) ws.serverSends(f);
  assert.deepEqual(events.snaps.map((s) => s.frame), stream.frames.map((f) => f.expect.frame));
  ws.serverSends({ t: 'pong', seq: 0, t_client: sock.now() - 0.02, t_server: 5.0 });
  assert.ok(sock.latency >= 0.02 && sock.latency < 1);
  sock.close();
});

test('a delta without its key frame asks for a key frame', async (t) => {
  const { sock, events } = open();
  t.after(() => sock.close());
  await tick();
  const ws = FakeSocket.all[0];
  ws.serverSends(welcome);
  ws.serverSends(frames[1]); // a delta first
  const ctl = ws.sent.filter((m) => m.t === 'control');
  assert.equal(ctl.length, 1);
  assert.equal(ctl[0].op, 'request_key');
  assert.equal(events.snaps.length, 0);
  sock.close();
});

test('a dropped connection reconnects with backoff and starts over with a fresh hello', async (t) => {
  const { sock, events } = open();
  t.after(() => sock.close());
  await tick();
  const first = FakeSocket.all[0];
  first.serverSends(welcome);
  first.serverSends(frames[0]);
  first.serverCloses(1006, '');
  assert.equal(sock.status.state, 'reconnecting');
  assert.match(sock.status.label(), /connection lost \(network\)/);
  assert.equal(sock.sendPose({ seq: 1, t: 2, tip: [0, 0, 0], axis: [0, 0, -1], arc: false, source: 'mouse' }), false);
  await new Promise((r) => setTimeout(r, 40));
  assert.equal(FakeSocket.all.length, 2, 'reconnected');
  const second = FakeSocket.all[1];
  assert.equal(second.sent[0].t, 'hello');
  second.serverSends(welcome);
  assert.equal(sock.status.state, 'open');
  assert.equal(sock.status.reconnects, 1);
  assert.equal(sock.decoder.hasKey, false, 'decoder reset: the stream resumes at a key frame');
  second.serverSends(frames[0]);
  assert.equal(events.snaps.length, 2);
  assert.deepEqual(events.status, ['open', 'reconnecting', 'open']);
  sock.close();
});

test('a refused token closes for good and says why', async () => {
  const { sock } = open();
  await tick();
  FakeSocket.all[0].serverCloses(4401, 'missing or invalid token');
  await new Promise((r) => setTimeout(r, 40));
  assert.equal(FakeSocket.all.length, 1, 'no retry');
  assert.equal(sock.status.state, 'closed');
  assert.match(sock.status.label(), /invalid token/);
});

test('poses are not queued on a congested link', async (t) => {
  const { sock } = open();
  t.after(() => sock.close());
  await tick();
  const ws = FakeSocket.all[0];
  ws.serverSends(welcome);
  ws.bufferedAmount = 1 << 20;
  assert.equal(sock.sendPose({ seq: 0, t: 1, tip: [0, 0, 0], axis: [0, 0, -1], arc: false, source: 'mouse' }), false);
  assert.notEqual(sock.control('pause'), null, 'control still goes out');
  sock.close();
});
