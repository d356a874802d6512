// Unit tests of the page's pure Share module (www/share.js), run by `cargo xtask test`.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { shareUrl, embedCode, parseSize } from '../../www/share.js';

const BASE = 'http://127.0.0.1:8080/playground/?plant=scara';

test('shareUrl resolves the page link and sets or removes embed and autorun, keeping every other parameter as it was', () => {
  const link = '/playground/?experiment=paper4-steps&sim.duration=20&embed=1&scenario.note=a%26b%3Dc';
  const on = new URL(shareUrl(link, BASE, { embed: true, autorun: true }));
  assert.equal(on.origin + on.pathname, 'http://127.0.0.1:8080/playground/');
  assert.equal(on.searchParams.get('embed'), '1');
  assert.equal(on.searchParams.get('autorun'), '1');
  assert.equal(on.searchParams.get('scenario.note'), 'a&b=c');
  assert.equal(on.searchParams.get('sim.duration'), '20');
  const off = new URL(shareUrl(link + '#x', BASE, { embed: false, autorun: false }));
  assert.equal(off.searchParams.has('embed'), false, 'the page was embedded: the plain link drops embed=1');
  assert.equal(off.searchParams.has('autorun'), false);
  assert.equal(off.hash, '');
  assert.deepEqual([...off.searchParams.keys()], ['experiment', 'sim.duration', 'scenario.note']);
});

test('embedCode is one iframe whose attributes give back the exact link, size and title', () => {
  const url = shareUrl('?plant=scara&controller=ctc-pd&scenario.note=say "hi" <b>', BASE, { embed: true, autorun: true });
  const code = embedCode(url, { width: 960, height: 760, title: 'Control Playground: "SCARA" & co' });
  const m = code.match(/^<iframe src="([^"]*)" width="(\d+)" height="(\d+)" title="([^"]*)"[^<>]*><\/iframe>$/);
  assert.ok(m, code);
  const unescape = (s) => s.replace(/&quot;/g, '"').replace(/&lt;/g, '<').replace(/&amp;/g, '&');
  assert.ok(!/&(?!amp;|quot;|lt;)/.test(m[1]), 'every & in the src is escaped');
  assert.equal(unescape(m[1]), url);
  assert.equal(new URL(unescape(m[1])).searchParams.get('scenario.note'), 'say "hi" <b>');
  assert.deepEqual([m[2], m[3]], ['960', '760']);
  assert.equal(unescape(m[4]), 'Control Playground: "SCARA" & co');
});

test('parseSize takes whole pixels in [240, 4000] and names the field otherwise', () => {
  assert.deepEqual(parseSize('share.width', ' 960 '), { value: 960 });
  assert.deepEqual(parseSize('share.width', '240'), { value: 240 });
  assert.deepEqual(parseSize('share.height', '4000'), { value: 4000 });
  for (const bad of ['', '12.5', '0x10', '-300', '1e3', 'NaN', '239', '4001']) {
    const r = parseSize('share.height', bad);
    assert.equal(r.value, undefined, bad);
    assert.equal(r.error.field, 'share.height', bad);
    assert.match(r.error.message, /pixels|outside/, bad);
  }
});
