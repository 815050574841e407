// Page configuration from the URL query: ?session=ID&token=TOKEN&input=mouse|leap
// &leap=HOST:PORT&mount=desktop|facing-user&pixelRatio=1
export function pageConfig(search = globalThis.location?.search ?? '') {
  const q = new URLSearchParams(search);
  const [leapHost, leapPort] = (q.get('leap') ?? '127.0.0.1:6437').split(':');
  const port = Number(leapPort ?? 6437);
  if (!Number.isInteger(port) || port <= 0 || port > 65535) throw new RangeError(`bad Leap port in "${q.get('leap')}"`);
  return {
    session: q.get('session'),
    token: q.get('token'),
    input: q.get('input') === 'leap' ? 'leap' : 'mouse',
    leapHost: leapHost || '127.0.0.1',
    leapPort: port,
    mount: q.get('mount') ?? 'desktop',
    pixelRatio: q.has('pixelRatio') ? Number(q.get('pixelRatio')) : undefined,
    follow: q.get('follow') !== 'off',
  };
}
