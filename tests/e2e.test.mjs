// End-to-end tests of the playground page in real headless Chromium (Debian's), driven by
// playwright-core. `cargo xtask test` builds www/pkg and the CLI and sets CP_* variables.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFileSync } from 'node:child_process';
import { readFileSync, mkdirSync, readdirSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const CLI = process.env.CP_CLI, XTASK = process.env.CP_XTASK, WWW = process.env.CP_WWW, DOCS = process.env.CP_DOCS;
let server, browser, base;
const figures = {};

before(async () => {
  assert.ok(CLI && XTASK && WWW, 'run through `cargo xtask test`');
  // The project's own static server (the one `cargo xtask serve` runs), on a free port.
  for (let attempt = 0; attempt < 5 && !base; attempt++) {
    const port = 20000 + Math.floor(Math.random() * 20000);
    server = spawn(XTASK, ['serve', '--no-build', '--port', String(port)], { stdio: ['ignore', 'pipe', 'pipe'] });
    base = await new Promise((resolve) => {
      const t = setTimeout(() => resolve(null), 5000);
      server.stdout.on('data', (d) => { if (String(d).includes('http://')) { clearTimeout(t); resolve(`http://127.0.0.1:${port}`); } });
      server.on('exit', () => { clearTimeout(t); resolve(null); });
    });
  }
  assert.ok(base, 'static server did not start');
  browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill();
  console.log('FIGURES ' + JSON.stringify(figures));
});

async function newPage() {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  page.errors = [];
  page.on('pageerror', (e) => page.errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error' && !m.text().includes('favicon')) page.errors.push(m.text()); });
  return page;
}

const qs = (cfg, extra = {}) => {
  const q = new URLSearchParams({ plant: cfg.plant, controller: cfg.controller, scenario: cfg.scenario });
  for (const [k, v] of cfg.set || []) q.set(k, v);
  for (const [k, v] of Object.entries(extra)) q.set(k, v);
  return q.toString();
};

async function waitEnd(page, timeout = 60000) {
  await page.waitForFunction(() => window.__app && (['done', 'stopped'].includes(window.__app.state) || window.__app.error), null, { timeout });
  return page.evaluate(() => ({ state: __app.state, error: __app.error, rtf: __app.rtf, summary: __app.summary }));
}

function cli(cfg) {
  const args = ['run', '--plant', cfg.plant, '--controller', cfg.controller, '--scenario', cfg.scenario];
  for (const [k, v] of cfg.set || []) args.push('--set', `${k}=${v}`);
  return JSON.parse(execFileSync(CLI, args, { maxBuffer: 1 << 30 }));
}

// Fraction of non-white pixels of each chart canvas.
const ink = (page) => page.evaluate(() => ['chart-angles', 'chart-inputs', 'chart-solve'].map((id) => {
  const c = document.getElementById(id);
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4) if (d[i] < 245 || d[i + 1] < 245 || d[i + 2] < 245) n++;
  return n / (d.length / 4);
}));

const tableMetrics = (page) => page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#metrics [data-metric]')].map((td) => [td.dataset.metric, Number(td.dataset.value)])));
const at = (obj, path) => path.split('.').reduce((o, k) => (o == null ? o : o[k]), obj);

async function checkAgainstCli(page, cfg) {
  const shown = await tableMetrics(page);
  const ref = cli(cfg).metrics;
  const keys = Object.keys(shown).filter((k) => !k.startsWith('solve_time'));
  assert.ok(keys.length >= 6, `metrics table has ${keys.length} entries`);
  for (const k of keys) assert.equal(shown[k], at(ref, k), `${cfg.plant}/${cfg.scenario}: ${k} page ${shown[k]} vs CLI ${at(ref, k)}`);
}

test('step and sine on two plants: charts drawn, metrics equal the CLI', async () => {
  const page = await newPage();
  await page.goto(base + '/');
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  figures.ready_ms = await page.evaluate(() => __app.readyMs);
  // Through the controls, as a student would: pick, then Run.
  for (const [plant, controller, scenario] of [['soft-joint', 'pid', 'step'], ['soft-joint', 'pid', 'sine'], ['direct-drive', 'ctc-pd', 'step'], ['direct-drive', 'ctc-pd', 'sine']]) {
    await page.selectOption('#plant', plant);
    await page.selectOption('#controller', controller);
    await page.selectOption('#scenario', scenario);
    await page.fill('input[data-key="sim.duration"]', '3');
    await page.click('#run');
    const r = await waitEnd(page);
    assert.equal(r.state, 'done', JSON.stringify(r.error));
    const k = await ink(page);
    for (const f of k) assert.ok(f > 0.02, `blank chart: ${k}`);
    assert.ok(await page.isVisible('#chart-solve'));
    await checkAgainstCli(page, { plant, controller, scenario, set: [['sim.duration', '3']] });
    // The robot is drawn too.
    const robot = await page.evaluate(() => { const c = document.getElementById('robot'); const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; let n = 0; for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++; return n; });
    assert.ok(robot > 500, 'robot drawing');
  }
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('an invalid parameter shows an error naming it, and the next valid run works', async () => {
  const page = await newPage();
  await page.goto(base + '/?' + qs({ plant: 'soft-joint', controller: 'pid', scenario: 'step', set: [['sim.duration', '1']] }));
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  // Caught as typed …
  await page.fill('input[data-key="plant.inertia"]', '-1');
  assert.match(await page.textContent('.param[data-key="plant.inertia"] .msg'), /plant\.inertia: .*outside the valid range/);
  await page.click('#run');
  assert.ok(await page.isVisible('#error'));
  assert.match(await page.textContent('#error'), /plant\.inertia/);
  // … and by the core when only it can tell (a relation between fields).
  await page.fill('input[data-key="plant.inertia"]', '0.025');
  await page.fill('input[data-key="plant.p_min"]', '30');
  await page.click('#run');
  assert.match(await page.textContent('#error'), /plant\.p_max: must exceed p_min/);
  await page.fill('input[data-key="plant.p_min"]', '0');
  await page.click('#run');
  const r = await waitEnd(page);
  assert.equal(r.state, 'done');
  assert.ok(await page.isHidden('#error'));
  await page.close();
});

test('Stop ends a long run promptly', async () => {
  const page = await newPage();
  await page.goto(base + '/?' + qs({ plant: 'soft-arm', controller: 'pid', scenario: 'multi-step', set: [['sim.duration', '3600']] }, { autorun: '1' }));
  await page.waitForFunction(() => window.__app && window.__app.state === 'running' && window.__app.rtf > 0);
  await page.waitForTimeout(300);
  const ms = await page.evaluate(() => new Promise((resolve) => {
    const t0 = performance.now();
    document.getElementById('stop').click();
    const poll = () => (window.__app.state === 'stopped' ? resolve(performance.now() - t0) : setTimeout(poll, 2));
    poll();
  }));
  figures.stop_ms = ms;
  assert.ok(ms < 500, `stop took ${ms} ms`);
  assert.match(await page.textContent('#status'), /Stopped/);
  // The worker stays usable.
  await page.fill('input[data-key="sim.duration"]', '1');
  await page.click('#run');
  assert.equal((await waitEnd(page)).state, 'done');
  await page.close();
});

test('a link with a full configuration and autorun=1 runs it; bad links say what is wrong', async () => {
  const page = await newPage();
  const cfg = { plant: 'triple-pendulum', controller: 'lqr', scenario: 'regulate', set: [['sim.duration', '3'], ['true.i1', '0.7194'], ['sim.noise', '0.0005'], ['sim.noise_kind', 'uniform']] };
  await page.goto(base + '/?' + qs(cfg, { autorun: '1' }));
  const r = await waitEnd(page);
  assert.equal(r.state, 'done');
  await checkAgainstCli(page, cfg); // seeded noise: identical in wasm and natively
  // The downloads are the CLI's own output: the whole trajectory, bit for bit.
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#dl-json')]);
  const got = JSON.parse(readFileSync(await dl.path(), 'utf8'));
  const want = cli(cfg);
  assert.deepEqual(got.state, want.state);
  assert.deepEqual(got.input, want.input);
  const [dl2] = await Promise.all([page.waitForEvent('download'), page.click('#dl-csv')]);
  const csv = readFileSync(await dl2.path(), 'utf8').split('\n');
  assert.match(csv[0], /^t,theta1,theta2,theta3,/);
  assert.equal(csv.filter((l) => l).length, want.t.length + 1);
  assert.equal(await page.inputValue('input[data-key="true.i1"]'), '0.7194');
  // Angles are shown in degrees but carried in rad: a link's value round-trips exactly.
  const ang = { plant: 'soft-joint', controller: 'pid', scenario: 'step', set: [['scenario.size', '0.3'], ['sim.duration', '2']] };
  await page.goto(base + '/?' + qs(ang, { autorun: '1' }));
  assert.equal((await waitEnd(page)).state, 'done');
  assert.equal(await page.inputValue('input[data-key="scenario.size"]'), '17.1887338539');
  assert.match(await page.textContent('.param[data-key="scenario.size"] label'), /\[deg\]/);
  await checkAgainstCli(page, ang);
  assert.match(page.url(), /scenario\.size=0\.3(&|$)/);
  for (const [q, want] of [
    ['plant=robot&autorun=1', /plant: unknown plant 'robot'/],
    ['plant=soft-joint&controller=pid&scenario=step&plant.inertia=abc&autorun=1', /plant\.inertia/],
    ['plant=soft-joint&controller=pid&scenario=step&plant.wobble=1&autorun=1', /plant\.wobble: unknown parameter/],
  ]) {
    await page.goto(base + '/?' + q);
    await page.waitForFunction(() => window.__app && window.__app.error);
    assert.match(await page.textContent('#error'), want);
  }
  await page.close();
});

test('embed=1 shows only the charts and a run button', async () => {
  const page = await newPage();
  await page.goto(base + '/?' + qs({ plant: 'scara', controller: 'ctc-pd', scenario: 'line' }, { embed: '1', autorun: '1' }));
  assert.equal((await waitEnd(page)).state, 'done');
  assert.ok(await page.isHidden('#controls'));
  assert.ok(await page.isVisible('#run'));
  assert.ok(await page.isVisible('#chart-angles'));
  await page.close();
});

test('figures: real-time factor per plant, frame time while streaming, wasm size, screenshot', async () => {
  const page = await newPage();
  figures.rtf = {};
  for (const [plant, controller, scenario, dur] of [['hybrid-pam', 'pid', 'sine', 10], ['triple-pendulum', 'lqr', 'regulate', 20], ['scara', 'ctc-pd', 'line', 10],
    ['soft-joint', 'pid', 'step-sequence', 50], ['soft-arm', 'pid', 'multi-step', 30], ['direct-drive', 'ctc-pd', 'multi-step', 20]]) {
    await page.goto(base + '/?' + qs({ plant, controller, scenario, set: [['sim.duration', String(dur)]] }, { autorun: '1' }));
    const r = await waitEnd(page);
    assert.equal(r.state, 'done', `${plant}: ${JSON.stringify(r.error)}`);
    figures.rtf[plant] = Math.round(r.rtf);
  }
  // A long run at 1 kHz (300 s, 300 001 samples) while it streams: main-thread frame times.
  await page.goto(base + '/?' + qs({ plant: 'direct-drive', controller: 'pid', scenario: 'sine', set: [['sim.duration', '300']] }, { autorun: '1' }));
  assert.equal((await waitEnd(page)).state, 'done');
  const ft = (await page.evaluate(() => __app.frameTimes)).sort((a, b) => a - b);
  figures.frames = ft.length;
  figures.frame_p95_ms = ft[Math.floor(0.95 * (ft.length - 1))];
  // The linear MPC on paper 4's problem in the browser: solve times as the page measures them.
  await page.goto(base + '/?' + qs({ plant: 'soft-joint', controller: 'mpc-linear', scenario: 'step-sequence' }, { autorun: '1' }));
  const mpc = await waitEnd(page, 120000);
  assert.equal(mpc.state, 'done');
  const st = mpc.summary.metrics.solve_time;
  figures.wasm_mpc = { timing: await page.evaluate(() => document.getElementById('timing-note').textContent), p50_us: st.p50_us, p99_us: st.p99_us, max_us: st.max_us, misses: st.deadline_misses };
  const wasm = readFileSync(join(WWW, 'pkg', readdirSync(join(WWW, 'pkg')).find((f) => f.endsWith('.wasm'))));
  figures.wasm_kb = Math.round(wasm.length / 1024);
  figures.wasm_gzip_kb = Math.round(gzipSync(wasm, { level: 9 }).length / 1024);
  assert.ok(wasm.length <= 1.5 * 1024 * 1024 && figures.wasm_gzip_kb <= 500, 'wasm size budget');
  // The screenshot in README.
  await page.goto(base + '/?' + qs({ plant: 'soft-joint', controller: 'pid', scenario: 'step-sequence' }, { autorun: '1' }));
  assert.equal((await waitEnd(page)).state, 'done');
  if (DOCS) {
    mkdirSync(DOCS, { recursive: true });
    await page.screenshot({ path: join(DOCS, 'screenshot.png'), fullPage: true });
  }
  await page.close();
});
