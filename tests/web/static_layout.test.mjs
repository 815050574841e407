// The pages load everything from the gateway's own URLs (no CDN): the import maps of both pages
// equal web/importmap.json, and every target resolves to a file under web/node_modules by the
// gateway's /vendor mapping (server/weldsph/gateway/static.py).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { dirname, join } from 'node:path';

const WEB = join(dirname(fileURLToPath(import.meta.url)), '..', '..', 'web');
const reference = JSON.parse(readFileSync(join(WEB, 'importmap.json'), 'utf8'));

function vendorMapping() {
  const py = readFileSync(join(WEB, '..', 'server', 'weldsph', 'gateway', 'static.py'), 'utf8');
  const m = py.match(/VENDOR\s*=\s*\{([^}]*)\}/);
  assert.ok(m, 'VENDOR mapping not found in static.py');
  return Object.fromEntries([...m[1].matchAll(/"([^"]+)"\s*:\s*"([^"]+)"/g)].map((x) => [x[1], x[2]]));
}

function toFile(url, vendor) {
  const [, name, rest] = url.match(/^\/vendor\/([^/]+)\/(.*)$/) ?? [];
  if (!name) return join(WEB, url);
  assert.ok(vendor[name], `/vendor/${name} is not served by the gateway`);
  return join(WEB, 'node_modules', vendor[name], rest);
}

for (const page of ['index.html', 'instructor.html']) {
  test(`${page}: import map equals importmap.json and every target exists`, () => {
    const html = readFileSync(join(WEB, page), 'utf8');
    const m = html.match(/<script type="importmap">([\s\S]*?)<\/script>/);
    assert.ok(m, 'no import map');
    assert.deepEqual(JSON.parse(m[1]), reference);
    assert.ok(!/https?:\/\//.test(html.replace(/<!--[\s\S]*?-->/g, '')), 'no absolute URLs (CDN) in the page');
  });
}

test('import map targets and the leapjs script exist under the gateway mapping', () => {
  const vendor = vendorMapping();
  for (const [spec, url] of Object.entries(reference.imports)) {
    const file = toFile(url, vendor);
    if (spec.endsWith('/')) {
      assert.ok(existsSync(join(file, 'controls', 'OrbitControls.js')), `${spec} -> ${file}`);
    } else {
      assert.ok(existsSync(file), `${spec} -> ${file}`);
    }
  }
  assert.ok(existsSync(toFile('/vendor/leapjs/leap-1.1.1.js', vendor)));
});
