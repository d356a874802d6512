// End-to-end tests of the playground page in real headless Chromium (Debian's), driven by
// playwright-core. `cargo xtask test` builds www/pkg and the CLI and sets CP_* variables.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFileSync } from 'node:child_process';
import { readFileSync, mkdirSync, readdirSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { createServer } from 'node:http';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const CLI = process.env.CP_CLI, XTASK = process.env.CP_XTASK, WWW = process.env.CP_WWW, DOCS = process.env.CP_DOCS;
let server, browser, base;
// The same page without cross-origin isolation (an iframe in a course page: a ~100 µs clock).
let coarseServer, coarseBase;
// The server's last requests, printed when a page fails to load (to tell a stalled server
// from a stalled browser).
const serverLog = [];
const figures = {};

// The project's own static server (the one `cargo xtask serve` runs), on a free port.
async function serve(extra = []) {
  for (let attempt = 0; attempt < 5; attempt++) {
    const port = 20000 + Math.floor(Math.random() * 20000);
    const srv = spawn(XTASK, ['serve', '--no-build', '--port', String(port), ...extra], { stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, CP_SERVE_LOG: '1' } });
    srv.stderr.on('data', (d) => { serverLog.push(String(d)); if (serverLog.length > 400) serverLog.splice(0, 100); });
    const url = await new Promise((resolve) => {
      const t = setTimeout(() => resolve(null), 5000);
      srv.stdout.on('data', (d) => { if (String(d).includes('http://')) { clearTimeout(t); resolve(`http://127.0.0.1:${port}`); } });
      srv.on('exit', () => { clearTimeout(t); resolve(null); });
    });
    if (url) return [srv, url];
    srv.kill();
  }
  return [null, null];
}

before(async () => {
  assert.ok(CLI && XTASK && WWW, 'run through `cargo xtask test`');
  [server, base] = await serve();
  assert.ok(base, 'static server did not start');
  [coarseServer, coarseBase] = await serve(['--no-isolation']);
  assert.ok(coarseBase, 'static server (no isolation) did not start');
  browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill();
  if (coarseServer) coarseServer.kill();
  console.log('FIGURES ' + JSON.stringify(figures));
});

async function newPage() {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  page.errors = [];
  page.on('pageerror', (e) => page.errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error' && !m.text().includes('favicon')) page.errors.push(m.text()); });
  const goto = page.goto.bind(page);
  page.goto = async (url, opts) => {
    try { return await goto(url, opts); } catch (e) {
      console.log(`SERVER LOG before the failed navigation to ${url}\n` + serverLog.join('').split('\n').slice(-40).join('\n'));
      throw e;
    }
  };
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

// Click Stop while the page is `busy` (its __app.state); ms until it leaves that state.
const stopTime = (page, busy) => page.evaluate((busy) => new Promise((resolve) => {
  const t0 = performance.now();
  document.getElementById('stop').click();
  window.__stopClicked = t0;
  const poll = () => (window.__app.state !== busy ? resolve(performance.now() - t0) : setTimeout(poll, 2));
  poll();
}), busy);
// After stopTime: ms from the click until the run's summary is in and Run is enabled again.
const summaryTime = (page) => page.evaluate(() => new Promise((resolve) => {
  const poll = () => (!document.getElementById('run').disabled ? resolve(performance.now() - window.__stopClicked) : setTimeout(poll, 2));
  poll();
}));

const tableMetrics = (page) => page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#metrics [data-metric]')].map((td) => [td.dataset.metric, Number(td.dataset.value)])));
// A parameter field, as a student reaches it: its group (collapsed by default) opened first.
async function fillParam(page, key, value) {
  const group = `details.group[data-ns="${key.slice(0, key.indexOf('.'))}"]`;
  if (!(await page.$eval(group, (d) => d.open))) await page.click(`${group} > summary`);
  await page.fill(`input[data-key="${key}"]`, value);
}
const at = (obj, path) => path.split('.').reduce((o, k) => (o == null ? o : o[k]), obj);

async function checkAgainstCli(page, cfg) {
  const shown = await tableMetrics(page);
  const ref = cli(cfg).metrics;
  const keys = Object.keys(shown).filter((k) => !k.startsWith('solve_time'));
  assert.ok(keys.length >= 6, `metrics table has ${keys.length} entries`);
  for (const k of keys) assert.equal(shown[k], at(ref, k), `${cfg.plant}/${cfg.scenario}: ${k} page ${shown[k]} vs CLI ${at(ref, k)}`);
  // The table shows angle errors in degrees (deg), as the charts do, and says so.
  const cells = await page.$$eval('#metrics td[data-metric$="rms_error"], #metrics td[data-metric$="max_error"]', (tds) => tds.map((td) => [td.textContent, Number(td.dataset.value)]));
  assert.ok(cells.length >= 2);
  for (const [text, v] of cells) {
    assert.match(text, / deg$/, `${cfg.plant}: '${text}'`);
    const deg = Number(text.replace(/ deg$/, ''));
    assert.ok(Math.abs(deg - (v * 180) / Math.PI) <= 1e-3 * Math.max(1, Math.abs(deg)), `${cfg.plant}: ${text} for ${v} rad`);
  }
}

test('step and sine on two plants: charts drawn, metrics equal the CLI', async () => {
  const page = await newPage();
  await page.goto(base + '/');
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  figures.ready_ms = await page.evaluate(() => __app.readyMs);
  assert.ok(figures.ready_ms > 0 && figures.ready_ms < 2000, `page ready after ${figures.ready_ms} ms (CI: 0.45–0.6 s)`);
  // Through the controls, as a student would: pick, then Run.
  for (const [plant, controller, scenario] of [['soft-joint', 'pid', 'step'], ['soft-joint', 'pid', 'sine'], ['direct-drive', 'ctc-pd', 'step'], ['direct-drive', 'ctc-pd', 'sine']]) {
    await page.selectOption('#plant', plant);
    await page.selectOption('#controller', controller);
    await page.selectOption('#scenario', scenario);
    await fillParam(page, 'sim.duration', '3');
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
  await fillParam(page, 'plant.inertia', '-1');
  assert.match(await page.textContent('.param[data-key="plant.inertia"] .msg'), /plant\.inertia: .*outside the valid range/);
  await page.click('#run');
  assert.ok(await page.isVisible('#error'));
  assert.match(await page.textContent('#error'), /plant\.inertia/);
  // The typing check speaks the core's number grammar: JavaScript's Number('0x10') is 16,
  // the core refuses it, so the form must too (it passed while typing and failed on Run).
  await fillParam(page, 'plant.inertia', '0x10');
  assert.match(await page.textContent('.param[data-key="plant.inertia"] .msg'), /plant\.inertia: must be a finite number/);
  const kp0 = await page.inputValue('input[data-key="controller.kp"]');
  await fillParam(page, 'controller.kp', '0x10');
  assert.match(await page.textContent('.param[data-key="controller.kp"] .msg'), /controller\.kp: '0x10' must be a number/);
  await fillParam(page, 'controller.kp', kp0);
  // … and by the core when only it can tell (a relation between fields).
  await fillParam(page, 'plant.inertia', '0.025');
  await fillParam(page, 'plant.p_min', '30');
  await page.click('#run');
  assert.match(await page.textContent('#error'), /plant\.p_max: must exceed p_min/);
  await fillParam(page, 'plant.p_min', '0');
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
  const ms = await stopTime(page, 'running');
  assert.equal(await page.evaluate(() => __app.state), 'stopped');
  figures.stop_ms = ms;
  assert.ok(ms < 200, `stop took ${ms} ms`);
  assert.match(await page.textContent('#status'), /Stopped/);
  // The summary of what was simulated follows: metrics over every sample, then Run again.
  figures.stop_summary_ms = await summaryTime(page);
  assert.ok(figures.stop_summary_ms < 2000, `summary after ${figures.stop_summary_ms} ms`);
  const sum = await page.evaluate(() => ({ summary: __app.summary, status: document.getElementById('status').textContent, rows: document.querySelectorAll('#metrics [data-metric]').length }));
  assert.ok(sum.summary && sum.summary.stopped, 'no stopped summary');
  assert.match(sum.status, /^Stopped at t = \d+\.\d\d s/);
  assert.ok(sum.rows >= 6, `metrics table has ${sum.rows} entries`);
  // The worker stays usable.
  await fillParam(page, 'sim.duration', '1');
  await page.click('#run');
  assert.equal((await waitEnd(page)).state, 'done');
  await page.close();
});

test('an hour at 1 kHz: the worker keeps every sample, the page a bounded decimation, and the charts stay usable', async () => {
  const page = await newPage();
  await page.goto(base + '/?plant=direct-drive&controller=ctc-pd&scenario=multi-step&sim.duration=3600&sim.control_period=0.001&autorun=1');
  const r = await waitEnd(page, 300000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  const mem = await page.evaluate(() => __app.memory);
  const perSample = mem.worker / mem.samples;
  figures.hour = { samples: mem.samples, worker_mb: mem.worker / 2 ** 20, bytes_per_sample: perSample, page_wasm_mb: mem.page / 2 ** 20, heap_mb: mem.heap / 2 ** 20, rtf: r.rtf };
  assert.ok(mem.samples >= 3600000, JSON.stringify(mem));
  // The worker's record holds every sample: 135 bytes each for this arm (t, 4 states, 2
  // outputs, references, inputs, commands, torques, the solve time, iterations, 3 flags).
  assert.ok(perSample >= 135 && perSample < 250, `worker: ${perSample} bytes per sample`);
  // The page keeps no samples: its charts hold 4096 min/max columns per series, its robot
  // drawing 8192 samples (a layer that kept the trace would need ~500 MB here).
  assert.ok(mem.page < 64 * 2 ** 20, `page wasm memory ${mem.page} bytes`);
  assert.ok(mem.heap === null || mem.heap < 200 * 2 ** 20, `JS heap ${mem.heap} bytes`);
  // A redraw at another width is decimated again from the kept columns, within a frame or so.
  await page.setViewportSize({ width: 1000, height: 900 });
  await page.waitForTimeout(300);
  figures.hour.redraw_ms = await page.evaluate(() => __app.redrawMs());
  assert.ok(figures.hour.redraw_ms < 200, `redraw took ${figures.hour.redraw_ms} ms`);
  const k = await ink(page);
  for (const f of k) assert.ok(f > 0.02, `blank chart: ${k}`);
  // The hour's CSV download (1.25 GB, every line checked) takes 30 s on a quiet machine and
  // timed out once at 300 s on a slow one: it is `cargo xtask bench`'s (bench_long_run.mjs).
  // The parts-to-file path itself is checked on a short run (the link test below).
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('without cross-origin isolation (a ~100 µs clock) solve times are within 2× of the isolated page\'s: every optimiser on every plant against its wall clock, the sub-µs laws against its estimate', async () => {
  // The isolated page times each solve by its 5 µs clock (debug_wall_clock: no model at all);
  // the page in an ordinary iframe cannot, and charges the calibrated model at the level its
  // clock's readings sum to (sim::runner::ClockScale). A machine this loaded scatters single
  // runs: a combination outside 2× is measured again, up to twice.
  const combos = [];
  for (const c of JSON.parse(execFileSync(CLI, ['list'])).controllers) {
    if (!['mpc-linear', 'ilqg-mpc', 'nmpc-sl', 'two-stage-mpc'].includes(c.id)) continue;
    for (const plant of c.plants) combos.push([plant, c.id]);
  }
  assert.ok(combos.length >= 19, `${combos.length} combinations`);
  // Laws far below the isolated page's 5 µs step have no wall-clock figure there: both pages
  // charge the calibrated model at the level their clock sums to. A sample of them (the whole
  // matrix is `cargo xtask bench`'s), compared with the isolated page's estimate.
  const subMicro = [['soft-joint', 'pid'], ['triple-pendulum', 'lqr'], ['scara', 'h2'], ['triple-pendulum', 'hinf-smc'], ['direct-drive', 'ctc-pd'], ['scara', 'ctc-predictive'], ['direct-drive', 'pi-zn']];
  combos.push(...subMicro);
  const p50 = async (url) => {
    const page = await newPage();
    await page.goto(url);
    const r = await waitEnd(page, 120000);
    await page.close();
    assert.equal(r.state, 'done', JSON.stringify(r.error));
    return r.summary.metrics.solve_time.p50_us;
  };
  figures.coarse_clock = {};
  for (const [plant, controller] of combos) {
    // The pendulum regulates: its solves lighten as it settles, while the calibration (and
    // the clock scale's prior) are set at the heavy initial state, so its level needs more
    // readings than 0.5 s gives (iLQG there: ×1.77–1.93 at 0.5 s, ×1.07–1.58 at 2 s).
    const pendulum = plant === 'triple-pendulum';
    const q = new URLSearchParams({ plant, controller, scenario: pendulum ? 'regulate' : 'step', 'sim.duration': pendulum ? '2' : '0.5', autorun: '1' });
    let ratio, tries = 0;
    const sub = subMicro.some(([p, c]) => p === plant && c === controller);
    do {
      const wall = await p50(`${base}/?${q}${sub ? '' : '&debug_wall_clock=1'}`);
      const coarse = await p50(`${coarseBase}/?${q}`);
      ratio = coarse / Math.max(wall, 1e-9);
      tries += 1;
    } while (!(ratio >= 0.5 && ratio <= 2) && tries < 3);
    figures.coarse_clock[`${plant}/${controller}`] = tries > 1 ? `${ratio.toFixed(2)} (try ${tries})` : Number(ratio.toFixed(2));
    assert.ok(ratio >= 0.5 && ratio <= 2, `${plant}/${controller}: coarse ×${ratio.toFixed(2)} of the wall clock in ${tries} tries`);
  }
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
  // Everything but the wall-clock solve times (which differ between any two runs), through
  // the library's own helper (report::without_wall_clock, the page's module exports it).
  const noClock = (v) => page.evaluate(async (text) => JSON.parse((await import('./pkg/control_playground.js')).without_wall_clock(text)), JSON.stringify(v));
  assert.deepEqual(await noClock(got), await noClock(want));
  const jsonExport = await page.evaluate(() => __app.exported);
  assert.ok(jsonExport.parts > 20 && jsonExport.file, `the JSON was written in parts to a file: ${JSON.stringify(jsonExport)}`);
  const [dl2] = await Promise.all([page.waitForEvent('download'), page.click('#dl-csv')]);
  const csvText = readFileSync(await dl2.path(), 'utf8');
  const csv = csvText.trimEnd().split('\n');
  assert.equal(await page.evaluate(() => __app.exported.parts), 3, 'the CSV of 3 001 rows in parts of 1 024');
  // Where there is no private file system, the parts come by message: the same bytes.
  const again = await newPage();
  await again.goto(base + '/?' + qs(cfg, { autorun: '1', debug_export_by_message: '1' }));
  assert.equal((await waitEnd(again)).state, 'done');
  const [dl3] = await Promise.all([again.waitForEvent('download'), again.click('#dl-csv')]);
  const csvByMessage = readFileSync(await dl3.path(), 'utf8');
  assert.equal((await again.evaluate(() => __app.exported)).file, false);
  const noClockCsv = (t) => t.split('\n').map((l) => l.split(',').filter((_, i) => i !== csv[0].split(',').indexOf('solve_time_us')).join(',')).join('\n');
  assert.equal(noClockCsv(csvByMessage), noClockCsv(csvText), 'CSV by message = CSV by file');
  await again.close();
  const wantCsv = execFileSync(CLI, ['run', '--plant', cfg.plant, '--controller', cfg.controller, '--scenario', cfg.scenario,
    ...cfg.set.flatMap(([k, v]) => ['--set', `${k}=${v}`]), '--format', 'csv'], { maxBuffer: 1 << 30 }).toString().trimEnd().split('\n');
  assert.match(csv[0], /^t,theta1,theta2,theta3,/);
  assert.equal(csv[0], wantCsv[0], 'CSV header');
  assert.equal(csv.length, want.t.length + 1);
  assert.equal(csv.length, wantCsv.length);
  // Every cell of every row, bit for bit (shortest round-trip decimals), but the solve times.
  const clockCols = csv[0].split(',').map((h, i) => (h.startsWith('solve_time') ? i : -1)).filter((i) => i >= 0);
  assert.ok(clockCols.length >= 1, 'the CSV has a solve-time column');
  const cells = (l) => l.split(',').filter((_, i) => !clockCols.includes(i)).join(',');
  for (let i = 1; i < csv.length; i++) assert.equal(cells(csv[i]), cells(wantCsv[i]), `CSV row ${i}`);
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
    // The page's own flags and numbers are checked too (they were ignored when malformed).
    ['plant=soft-joint&controller=pid&scenario=step&autorun=yes', /autorun: expected 1 \(or 0\), got 'yes'/],
    ['plant=soft-joint&controller=pid&scenario=step&tune=1&tune.workers=9&autorun=1', /tune\.workers: expected an integer from 1 to 8, got '9'/],
    ['plant=soft-joint&controller=pid&scenario=step&plant.inertia=abc&autorun=1', /plant\.inertia/],
    ['plant=soft-joint&controller=pid&scenario=step&plant.wobble=1&autorun=1', /plant\.wobble: unknown parameter/],
    // A 70 KB link is served (the server reset the connection over 64 KiB) and its error named.
    [`plant=soft-joint&controller=pid&scenario=step&plant.wobble=${'7'.repeat(70000)}&autorun=1`, /plant\.wobble: unknown parameter/],
  ]) {
    await page.goto(base + '/?' + q);
    await page.waitForFunction(() => window.__app && window.__app.error);
    assert.match(await page.textContent('#error'), want);
  }
  // Over the server's 1 MiB a link gets an answer that says why, not a dropped connection.
  const huge = await fetch(base + '/?plant.wobble=' + '7'.repeat(1100000));
  assert.equal(huge.status, 414);
  assert.match(await huge.text(), /the link is over 1024 KiB/);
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

test('Share: the copied embed code, pasted into a course page on another origin, runs the configured run there', async () => {
  const context = await browser.newContext({ viewport: { width: 1366, height: 900 }, permissions: ['clipboard-read', 'clipboard-write'] });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  const cfg = { plant: 'scara', controller: 'ctc-pd', scenario: 'line', set: [['sim.duration', '2.5'], ['sim.noise', '0.0005'], ['sim.noise_kind', 'uniform']] };
  await page.goto(base + '/?' + qs(cfg));
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  assert.ok(await page.isHidden('#share-panel'));
  await page.click('#share-open');
  assert.equal(await page.getAttribute('#share-open', 'aria-expanded'), 'true');
  // A bad size names its field and leaves nothing to copy.
  await page.fill('#share-width', '12.5');
  assert.match(await page.textContent('#share-msg'), /^share\.width: expected a whole number of pixels/);
  assert.ok(await page.isDisabled('#share-copy-code'));
  assert.equal(await page.inputValue('#share-code'), '');
  await page.fill('#share-width', '820');
  await page.fill('#share-height', '700');
  assert.ok(await page.isEnabled('#share-copy-code'));
  await page.click('#share-copy-link');
  await page.waitForFunction(() => document.getElementById('share-msg').textContent === 'Copied the link.');
  const link = new URL(await page.evaluate(() => navigator.clipboard.readText()));
  assert.equal(link.origin, base);
  assert.equal(link.searchParams.get('autorun'), '1');
  assert.equal(link.searchParams.has('embed'), false);
  // The page's own link (what it shows) plus autorun; whether it runs what cfg says is the
  // course page's run against the CLI below.
  const own = new URL(await page.evaluate(() => location.href));
  own.searchParams.set('autorun', '1');
  assert.deepEqual([...link.searchParams].sort(), [...own.searchParams].sort());
  await page.click('#share-copy-code');
  await page.waitForFunction(() => document.getElementById('share-msg').textContent === 'Copied the embed code.');
  const code = await page.evaluate(() => navigator.clipboard.readText());
  assert.match(code, /^<iframe src="[^"]+" width="820" height="700" title="Control Playground: [^"]+"/);
  // The course page: another origin (another server, host and port), the code pasted as an
  // instructor would. It is served on loopback too: Chromium blocks a public page's frame
  // from a loopback address (local network access checks), as it should, so a page the
  // browser's router invents would be refused where a real course site would not.
  const courseServer = createServer((req, res) => {
    res.writeHead(200, { 'content-type': 'text/html; charset=utf-8' });
    res.end(`<!doctype html><html lang="en"><title>Week 3</title><h1>Week 3: computed torque</h1>\n${code}\n<p>Change the gains and run again.</p></html>`);
  });
  await new Promise((ok) => courseServer.listen(0, '127.0.0.1', ok));
  const courseUrl = `http://localhost:${courseServer.address().port}/week3.html`;
  const course = await context.newPage();
  course.on('pageerror', (e) => errors.push(e.message));
  await course.goto(courseUrl);
  assert.notEqual(await course.evaluate(() => location.origin), new URL(base).origin);
  const box = await course.locator('iframe').boundingBox();
  assert.deepEqual([Math.round(box.width), Math.round(box.height)], [822, 702], 'the size asked for, plus the 1 px border');
  const handle = await course.waitForSelector('iframe');
  const frame = await handle.contentFrame();
  await frame.waitForFunction(() => window.__app && ['done', 'stopped'].includes(window.__app.state) || (window.__app && window.__app.error), null, { timeout: 60000 });
  assert.equal(await frame.evaluate(() => __app.state), 'done', JSON.stringify(await frame.evaluate(() => __app.error)));
  assert.equal(await frame.evaluate(() => crossOriginIsolated), false, 'an iframe in an ordinary page is not isolated');
  assert.ok(await frame.evaluate(() => document.body.classList.contains('embed')));
  assert.ok(await frame.isHidden('#controls'));
  await checkAgainstCli(frame, cfg); // the same run, seeded noise and all, as the CLI's
  assert.deepEqual(errors, []);
  await context.close();
  courseServer.close();
});

// axe-core (npm, pinned in package-lock.json): the WCAG rules over the page in each state a
// student or an instructor meets. Every violation's id and impact go to the figures, and any
// fails.
const AXE = readFileSync(new URL('./node_modules/axe-core/axe.min.js', import.meta.url), 'utf8');
async function axeCheck(page, label) {
  if (!(await page.evaluate(() => typeof window.axe === 'object'))) await page.addScriptTag({ content: AXE });
  const found = await page.evaluate(async () => (await window.axe.run(document, { resultTypes: ['violations'] })).violations
    .map((v) => ({ id: v.id, impact: v.impact, help: v.help, nodes: v.nodes.length, first: v.nodes.slice(0, 3).map((n) => n.target.join(' ')) })));
  (figures.axe ||= {})[label] = found.map((v) => `${v.id} (${v.impact}, ${v.nodes})`);
  // None of any impact (the last minor and moderate ones, an empty table header and a
  // skipped heading level, are fixed too).
  assert.deepEqual(found, [], `${label}: ${JSON.stringify(found, null, 1)}`);
}

test('axe-core finds no accessibility violation of any impact: start page, a run, Share, an experiment, Tune, the claims scoreboard', async () => {
  const page = await newPage();
  await page.goto(base + '/');
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  await axeCheck(page, 'start page');
  await page.goto(base + '/?' + qs({ plant: 'scara', controller: 'ctc-pd', scenario: 'line', set: [['sim.duration', '2']] }, { autorun: '1' }));
  assert.equal((await waitEnd(page)).state, 'done');
  await page.click('#share-open');
  await axeCheck(page, 'a run, Share open');
  await page.goto(base + '/?experiment=paper5-pi-vs-ctc&sim.duration=2&autorun=1');
  assert.equal((await waitEnd(page, 120000)).state, 'done');
  await axeCheck(page, 'experiment paper5-pi-vs-ctc');
  await page.goto(base + '/?' + tuneQuery(1));
  await page.waitForFunction(() => window.__app && (window.__app.state === 'tuned' || window.__app.error), null, { timeout: 60000 });
  assert.equal(await page.evaluate(() => __app.state), 'tuned');
  await axeCheck(page, 'Tune, finished');
  await page.goto(base + '/?claims=1&paper=5');
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  await axeCheck(page, 'claims scoreboard, paper 5');
  assert.deepEqual(page.errors, []);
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
    // A bound that catches a 5x regression of the slowest plant (~200x real time in CI).
    assert.ok(r.rtf >= 40, `${plant}: real-time factor ${r.rtf}`);
  }
  // A long run at 1 kHz (300 s, 300 001 samples) while it streams: main-thread frame times.
  await page.goto(base + '/?' + qs({ plant: 'direct-drive', controller: 'pid', scenario: 'sine', set: [['sim.duration', '300']] }, { autorun: '1' }));
  assert.equal((await waitEnd(page)).state, 'done');
  const ft = (await page.evaluate(() => __app.frameTimes)).sort((a, b) => a - b);
  figures.frames = ft.length;
  figures.frame_p95_ms = ft[Math.floor(0.95 * (ft.length - 1))];
  assert.ok(figures.frame_p95_ms <= 150, `p95 frame ${figures.frame_p95_ms} ms while streaming (CI: 14–42 ms)`);
  // On two cores or fewer the live redraw is throttled (the worker gets the CPU): no two frames
  // of a streaming run closer than the throttle's interval; on more cores every batch is drawn.
  // Both branches on every machine: the page is told its core count. A run of paper 1's Fine
  // 4 ms, whose batches arrive ~30 times a second.
  for (const n of [2, 8]) {
    const p = await newPage();
    await p.addInitScript((k) => Object.defineProperty(Navigator.prototype, 'hardwareConcurrency', { get: () => k }), n);
    await p.goto(base + '/?' + qs({ plant: 'hybrid-pam', controller: 'ilqg-mpc', scenario: 'sine', set: [['controller.strategy', 'fine-4ms'], ['sim.duration', '10']] }, { autorun: '1' }));
    assert.equal((await waitEnd(p)).state, 'done');
    const { starts, live, cores } = await p.evaluate(() => ({ starts: __app.frameStarts, live: __app.liveDrawMs, cores: navigator.hardwareConcurrency }));
    assert.equal(cores, n);
    const gaps = starts.slice(1).map((t, i) => t - starts[i]);
    if (n === 2) figures.live_draw = { cores, interval_ms: live, frames: starts.length, min_gap_ms: gaps.length ? Math.min(...gaps) : null };
    assert.ok(starts.length >= 2, `${n} cores: only ${starts.length} live frames`);
    if (n === 2) {
      assert.equal(live, 100);
      assert.ok(Math.min(...gaps) >= live - 1, `live frames ${JSON.stringify(gaps.map(Math.round))} ms apart`);
    } else {
      assert.equal(live, 0);
      assert.ok(Math.min(...gaps) < 99, `${n} cores: frames at least ${Math.round(Math.min(...gaps))} ms apart, as if throttled`);
    }
    await p.close();
  }
  // The linear MPC on paper 4's problem in the browser: solve times as the page measures them.
  await page.goto(base + '/?' + qs({ plant: 'soft-joint', controller: 'mpc-linear', scenario: 'step-sequence' }, { autorun: '1' }));
  const mpc = await waitEnd(page, 120000);
  assert.equal(mpc.state, 'done');
  const st = mpc.summary.metrics.solve_time;
  figures.wasm_mpc = { timing: await page.evaluate(() => document.getElementById('timing-note').textContent), p50_us: st.p50_us, p99_us: st.p99_us, max_us: st.max_us, misses: st.deadline_misses };
  // Median solve 15–45 µs in CI against the 3.3 ms period: a bound that a 3x regression of the
  // slowest CI figure crosses.
  assert.ok(st.p50_us > 0 && st.p50_us <= 150, `median MPC solve ${st.p50_us} us`);
  const wasm = readFileSync(join(WWW, 'pkg', readdirSync(join(WWW, 'pkg')).find((f) => f.endsWith('.wasm'))));
  figures.wasm_kb = Math.round(wasm.length / 1024);
  figures.wasm_gzip_kb = Math.round(gzipSync(wasm, { level: 9 }).length / 1024);
  // A guard against accidental bloat (a debug build, a heavy dependency, the name section), a
  // few per cent above today's module; what a student waits for is asserted in the first test.
  assert.ok(wasm.length <= 2.0 * 1024 * 1024 && figures.wasm_gzip_kb <= 750, `wasm size budget: ${figures.wasm_kb} KB, ${figures.wasm_gzip_kb} KB gzipped`);
  // The screenshot in README.
  await page.goto(base + '/?' + qs({ plant: 'soft-joint', controller: 'pid', scenario: 'step-sequence' }, { autorun: '1' }));
  assert.equal((await waitEnd(page)).state, 'done');
  if (DOCS) {
    mkdirSync(DOCS, { recursive: true });
    await page.screenshot({ path: join(DOCS, 'screenshot.png'), fullPage: true });
  }
  await page.close();
});

function cliJson(args) {
  return JSON.parse(execFileSync(CLI, args, { maxBuffer: 1 << 30 }));
}

// Pixels of a canvas close to a CSS colour (an overlay's layer colour).
const colorPixels = (page, id, hex) => page.evaluate(([id, hex]) => {
  const c = document.getElementById(id);
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  const [r, g, b] = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
  let n = 0;
  for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - r) < 12 && Math.abs(d[i + 1] - g) < 12 && Math.abs(d[i + 2] - b) < 12) n++;
  return n;
}, [id, hex]);

test('an experiment link runs every variant, overlays them and shows its summary (= CLI)', async () => {
  const page = await newPage();
  await page.goto(base + '/?experiment=paper4-pid-vs-mpc&sim.duration=20&autorun=1');
  const r = await waitEnd(page, 120000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  // One legend entry per variant, each drawn in its own colour on the angle chart.
  const legend = await page.$$eval('#legend li', (li) => li.map((l) => l.textContent.trim()));
  assert.deepEqual(legend, ['PID', 'Linear MPC']);
  const palette = await page.evaluate(() => [...document.querySelectorAll('#legend .swatch')].map((s) => s.style.background));
  assert.equal(palette.length, 2);
  for (const [i, hex] of [[0, '#1f77b4'], [1, '#d62728']]) assert.ok(await colorPixels(page, 'chart-angles', hex) > 200, `variant ${i} not drawn`);
  // A variant switched off disappears from the chart.
  await page.click('#legend li:nth-child(2) input');
  await page.waitForTimeout(300);
  assert.ok(await colorPixels(page, 'chart-angles', '#d62728') < 50, 'hidden variant still drawn');
  await page.click('#legend li:nth-child(2) input');
  // The summary: the CLI's numbers (all but wall-clock solve times), the thesis's beside them.
  const cli = cliJson(['experiment', 'run', 'paper4-pid-vs-mpc', '--set', 'sim.duration=20']);
  const shown = await page.$$eval('#exp-summary td[data-value]', (tds) => tds.map((td) => [td.dataset.variant, td.dataset.column, Number(td.dataset.value)]));
  const cols = cli.summary.columns.map((c) => c.key);
  let compared = 0;
  for (const [variant, column, value] of shown) {
    const row = cli.summary.rows.find((rr) => rr[0] === variant);
    const want = row[cols.indexOf(column)];
    if (column.startsWith('solve')) continue;
    assert.equal(value, want, `${variant} ${column}`);
    compared++;
  }
  assert.ok(compared >= 12, `compared ${compared} cells`);
  // The thesis has no counterpart of this comparison: no thesis column, no claims panel.
  assert.equal(await page.$$eval('#exp-summary td.paper', (tds) => tds.length), 0);
  assert.equal(await page.isVisible('#exp-claims-panel'), false);
  // The bar charts (overshoot; max solve time against the 300 Hz period) are drawn.
  assert.equal(await page.$$eval('#exp-bars canvas', (c) => c.length), 2);
  assert.ok(await colorPixels(page, 'bars-solve_max', '#d62728') > 100, 'control-period line');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('claims from links: an experiment\'s panel, the scoreboard of one paper and a sweep\'s heatmap (= CLI)', async () => {
  const page = await newPage();
  // An experiment's claims panel: every claim with the CLI's verdict and number, a failing one
  // with its reason and a link to its sweep.
  await page.goto(base + '/?experiment=paper5-pi-vs-mpc&autorun=1');
  let r = await waitEnd(page, 120000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  const cli = cliJson(['experiment', 'run', 'paper5-pi-vs-mpc']);
  const shown = await page.$$eval('#exp-claims tr.claim', (trs) => trs.map((tr) => [tr.dataset.claim, tr.dataset.verdict, tr.querySelector('.why').textContent]));
  assert.deepEqual(shown.map(([id, v]) => [id, v]), cli.claims.map((c) => [c.id, c.verdict]));
  assert.ok(shown.length >= 10, `${shown.length} claims`);
  for (const [id, v, why] of shown) if (v !== 'holds') assert.ok(why.length > 20, `${id}: no reason shown`);
  assert.equal(await page.$$eval('#exp-claims a[href*="sweep=paper5.fig3.pi.stable"]', (a) => a.length), 1);
  assert.match(await page.textContent('#exp-claims-line'), /claims: \d+ hold, \d+ fail/);
  // The scoreboard, limited to paper 5: pending rows from the catalogue, then every verdict
  // computed in the workers, the CLI's.
  await page.goto(base + '/?claims=1&paper=5');
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  const pending = await page.$$eval('#board-papers tr.claim', (trs) => trs.map((tr) => tr.dataset.verdict));
  const board = cliJson(['claims', '--paper', '5']);
  assert.equal(pending.length, board.claims.length);
  assert.ok(pending.every((v) => v === 'pending'));
  assert.deepEqual(await page.$$eval('#board-papers section', (s) => s.map((x) => x.dataset.paper)), ['5']);
  await page.click('#run');
  r = await waitEnd(page, 180000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  const verdicts = await page.$$eval('#board-papers tr.claim', (trs) => trs.map((tr) => [tr.dataset.claim, tr.dataset.verdict]));
  assert.deepEqual(verdicts, board.claims.map((c) => [c.id, c.verdict]));
  assert.match(await page.textContent('#board-line'), /All papers: \d+ claims/);
  // A claim's sweep from its link: the grid the CLI prints, drawn with the holding region.
  await page.goto(base + '/?sweep=paper5.fig10.mpc.ise_q1&grid=3&autorun=1');
  r = await waitEnd(page, 180000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  const grid = await page.evaluate(() => window.__app.sweep);
  const want = cliJson(['sweep', 'paper5.fig10.mpc.ise_q1', '--grid', '3']);
  assert.deepEqual(grid.holds, want.holds);
  assert.deepEqual(grid.params.map((p) => p.values), want.params.map((p) => p.values));
  if (want.holds.flat().some(Boolean)) assert.ok(await colorPixels(page, 'chart-sweep', '#2ca02c') > 200, 'holding cells drawn');
  assert.ok(await colorPixels(page, 'chart-sweep', '#d62728') > 10, 'the default marked');
  // A bad link names its field.
  await page.goto(base + '/?sweep=paper5.fig10.mpc.ise_q1&grid=1');
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  assert.match(await page.textContent('#error'), /grid/);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('paper 1 from a link: the strategy experiment runs, shows the torque split and matches the CLI', async () => {
  const page = await newPage();
  // The reproducible clock, so that deadline emulation gives the CLI's numbers exactly.
  await page.goto(base + '/?experiment=paper1-fig8&sim.duration=4&sim.timing=iterations&autorun=1');
  const r = await waitEnd(page, 180000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  const legend = await page.$$eval('#legend li', (li) => li.map((l) => l.textContent.trim()));
  assert.deepEqual(legend, ['Two-stage @ 0.25 Hz', 'PAM-only @ 0.25 Hz', 'Two-stage @ 0.5 Hz', 'PAM-only @ 0.5 Hz', 'Two-stage @ 1 Hz', 'PAM-only @ 1 Hz']);
  const cli = cliJson(['experiment', 'run', 'paper1-fig8', '--set', 'sim.duration=4', '--set', 'sim.timing=iterations']);
  const cols = cli.summary.columns.map((c) => c.key);
  const shown = await page.$$eval('#exp-summary td[data-value]', (tds) => tds.map((td) => [td.dataset.variant, td.dataset.column, Number(td.dataset.value)]));
  let compared = 0;
  for (const [variant, column, value] of shown) {
    const row = cli.summary.rows.find((rr) => rr[0] === variant);
    assert.equal(value, row[cols.indexOf(column)], `${variant} ${column}`);
    compared++;
  }
  assert.equal(compared, 42);
  // The torque split: the motor's share is small but not zero with the hybrid. (PAM-only's
  // is zero by construction, controller.input_off: not checked.)
  const share = Object.fromEntries(shown.filter(([, c]) => c === 'share_m').map(([v, , x]) => [v, x]));
  for (const f of ['0.25', '0.5', '1']) {
    assert.ok(share[`Two-stage @ ${f} Hz`] > 0.05 && share[`Two-stage @ ${f} Hz`] < 0.3, JSON.stringify(share));
  }
  // Fig. 8's claims, evaluated in the page from the workers' runs, as the CLI evaluates them.
  const claims = await page.$$eval('#exp-claims tr.claim', (trs) => trs.map((tr) => [tr.dataset.claim, tr.dataset.verdict]));
  assert.deepEqual(claims, cli.claims.map((c) => [c.id, c.verdict]));
  assert.equal(claims.length, 8);
  // Each variant's actuator torques (τ_p and τ_m) on the torque chart, and the commands offered.
  for (const hex of ['#1f77b4', '#d62728']) assert.ok(await colorPixels(page, 'chart-inputs', hex) > 100, `torques of ${hex}`);
  const kinds = await page.$$eval('#extra-kind option', (o) => o.map((x) => x.value));
  assert.ok(kinds.includes('commands'), kinds.join());
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('paper 1 from a link: the frequency experiment runs its 45 variants and its 1.8 Hz claim as the CLI does', async () => {
  const page = await newPage();
  await page.goto(base + '/?experiment=paper1-frequency&sim.duration=2&autorun=1');
  const r = await waitEnd(page, 180000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  const cli = cliJson(['experiment', 'run', 'paper1-frequency', '--set', 'sim.duration=2']);
  const cols = cli.summary.columns.map((c) => c.key);
  const shown = await page.$$eval('#exp-summary td[data-value]', (tds) => tds.map((td) => [td.dataset.variant, td.dataset.column, Number(td.dataset.value)]));
  for (const [variant, column, value] of shown) {
    const row = cli.summary.rows.find((rr) => rr[0] === variant);
    assert.equal(value, row[cols.indexOf(column)], `${variant} ${column}`);
  }
  assert.equal(shown.length, 45 * cli.summary.columns.filter((c) => c.kind === 'ours').length);
  assert.ok(shown.some(([v]) => v === 'Two-stage @ 1.8 Hz'));
  const claims = await page.$$eval('#exp-claims tr.claim', (trs) => trs.map((tr) => [tr.dataset.claim, tr.dataset.verdict]));
  assert.deepEqual(claims, cli.claims.map((c) => [c.id, c.verdict]));
  assert.deepEqual(claims.map((c) => c[0]), ['paper1.s5.2.two_stage_1p8hz']);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a pause of the page is drawn apart from the solve times and is no deadline miss', async () => {
  const page = await newPage();
  // The iLQG MPC's Fine 8 ms strategy (a solve ~0.3 ms natively, far above ten clock steps
  // even warm at rest) is timed solve by solve on the isolated page, never by the calibrated
  // model (which a pause could not show); step 300 is held up 30 ms. (The default coarse
  // grid's warm solve at rest, 30–60 µs, sat at the page's ten-clock-step threshold and went
  // either way.)
  await page.goto(base + '/?' + qs({ plant: 'hybrid-pam', controller: 'ilqg-mpc', scenario: 'step', set: [['controller.strategy', 'fine-8ms'], ['sim.duration', '2'], ['sim.deadline', 'true']] }, { autorun: '1', debug_pause_at: '300' }));
  const r = await waitEnd(page, 60000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  const st = r.summary.metrics.solve_time;
  assert.match(await page.textContent('#timing-note'), /wall clock per solve/);
  assert.ok(st.max_us >= 30000, `the pause's reading is kept: max ${st.max_us} µs`);
  assert.ok(st.pauses >= 1, JSON.stringify(st));
  // The metrics table gives the solver's own worst case beside the max. (Which readings it
  // leaves out is the metrics unit test's: here a loaded machine can read a solve that is no
  // pause over the hook's 30 ms — 40.8 ms once, among a cold page's first solves.)
  assert.ok(st.max_unpaused_us > 0 && st.max_unpaused_us <= st.max_us, JSON.stringify(st));
  const shown = await tableMetrics(page);
  assert.equal(shown['solve_time.max_unpaused_us'], st.max_unpaused_us);
  assert.match(await page.textContent('#metrics'), /without the \d+ pauses?/);
  // Drawn apart (magenta crosses, outside the palette); that it is no deadline miss is the
  // runner's unit test (the page's summary has no per-step misses).
  assert.ok(await colorPixels(page, 'chart-solve', '#be00be') > 10, 'the pause is drawn');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('solve times below the clock\'s resolution are drawn as such, never as values', async () => {
  const page = await newPage();
  // Computed torque on the SCARA takes about a microsecond in wasm, below the isolated page's
  // 5 µs clock step; the test hook makes the page time it solve by solve anyway (the page
  // itself would calibrate a model for it), so that most readings are 0 or one clock step.
  await page.goto(base + '/?' + qs({ plant: 'scara', controller: 'ctc-pd', scenario: 'line', set: [['sim.duration', '1']] }, { autorun: '1', debug_wall_clock: '1' }));
  const r = await waitEnd(page);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  const note = await page.textContent('#timing-note');
  const m = note.match(/wall clock per solve, resolution ([0-9.]+) µs/);
  assert.ok(m, note);
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#dl-json')]);
  const readings = JSON.parse(readFileSync(await dl.path(), 'utf8')).solve_time_us;
  const drawn = await page.evaluate(() => __app.solveDrawn());
  const res = drawn.resolution_us;
  assert.ok(res > 0 && Math.abs(res - Number(m[1])) < 0.051, JSON.stringify(drawn));
  const nBelow = readings.filter((v) => v < res || v <= 0).length;
  assert.ok(nBelow >= 50, `${nBelow} of ${readings.length} readings below ${res} µs`);
  assert.ok(drawn.below > 0, JSON.stringify(drawn));
  // Nothing below the resolution is plotted as a value (a 0 reading would sit at the log
  // axis's 0.001 µs floor).
  assert.ok(drawn.min_plotted_us === -1 || drawn.min_plotted_us >= res, JSON.stringify(drawn));
  if (nBelow === readings.length) assert.equal(drawn.plotted, 0, JSON.stringify(drawn));
  assert.ok(drawn.legend.some((l) => /below the clock's resolution \([0-9.]+ µs\): not a value/.test(l)), JSON.stringify(drawn.legend));
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('Keep pins a run; the next run is drawn over it; pinned runs survive a controller change', async () => {
  const page = await newPage();
  // At a 1 ms loop: 2 001 samples a run.
  await page.goto(base + '/?' + qs({ plant: 'direct-drive', controller: 'ctc-pd', scenario: 'step', set: [['sim.duration', '2'], ['sim.control_period', '0.001']] }, { autorun: '1' }));
  assert.equal((await waitEnd(page)).state, 'done');
  await page.click('#keep');
  assert.match(await page.textContent('#status'), /^Kept as #1 .*: the next run is drawn beside it/);
  await page.selectOption('#controller', 'pid');
  await fillParam(page, 'sim.duration', '2');
  await fillParam(page, 'sim.control_period', '0.001');
  const before = await page.evaluate(() => __app.runCount);
  await page.click('#run');
  await page.waitForFunction((n) => window.__app.runCount > n, before);
  assert.equal((await waitEnd(page)).state, 'done');
  const layers = await page.evaluate(() => __app.layers);
  assert.deepEqual(layers.map((l) => l.kind), ['kept', 'current']);
  assert.ok(layers.every((l) => l.visible && l.samples === 2001), JSON.stringify(layers));
  assert.match(layers[0].label, /^#1 ctc-pd/);
  // Both drawn, each in its own colour (the runs' keys are the shared legend's, none is
  // drawn inside the chart: these are the lines' pixels; where the two runs coincide the
  // current one covers the kept one, 170–180 of the kept run's stay visible).
  for (const hex of ['#1f77b4', '#d62728']) { const n = await colorPixels(page, 'chart-angles', hex); assert.ok(n > 100, `${hex}: ${n}`); }
  await page.click('#clear');
  assert.deepEqual((await page.evaluate(() => __app.layers)).map((l) => l.kind), ['current']);
  await page.close();
});

const TUNE = { plant: 'soft-joint', controller: 'pid', scenario: 'step', set: [['sim.duration', '2']] };
const tuneQuery = (workers) => qs(TUNE, { tune: '1', 'tune.method': 'pso', 'tune.iterations': '6', 'tune.agents': '6', 'tune.seed': '5', 'tune.objective': 'ise,input_energy:0.001', 'tune.workers': String(workers), autorun: '1' })
  + '&tune.param=' + encodeURIComponent('controller.kp=1:40:log') + '&tune.param=' + encodeURIComponent('controller.kd=0:2');

test('tuning streams a convergence chart whose best never rises; Apply best fills the form; = the CLI bit for bit', async () => {
  const page = await newPage();
  await page.goto(base + '/?' + tuneQuery(2));
  await page.waitForFunction(() => window.__app);
  await page.waitForFunction(() => window.__app && (window.__app.state === 'tuned' || window.__app.error), null, { timeout: 60000 });
  const rep = await page.evaluate(() => __app.tune);
  assert.ok(rep, JSON.stringify(await page.evaluate(() => __app.error)));
  // The history the chart is drawn from grew iteration by iteration while the tuner ran
  // (recorded by the page: sampling it from here raced a fast machine), and the chart was
  // drawn live at least once before the end.
  const seen = await page.evaluate(() => __app.tuneSeen);
  assert.ok(seen.every((n, i) => i === 0 || n >= seen[i - 1]) && seen[seen.length - 1] === 7 && new Set(seen).size >= 3,
    `history while running: ${seen.join(',')}`);
  assert.ok(await page.evaluate(() => __app.tuneLiveDraws) >= 1, 'no live draw');
  const best = rep.history.map((h) => h.best_cost);
  assert.equal(best.length, 7);
  for (let i = 1; i < best.length; i++) assert.ok(best[i] <= best[i - 1], `best rose at ${i}: ${best}`);
  assert.ok((await ink(page)).length && await colorPixels(page, 'chart-convergence', '#1f77b4') > 100, 'convergence chart drawn');
  // The same request through the CLI: the same result, bit for bit (wasm = native, 2 workers = 2 threads).
  const args = ['tune', '--plant', 'soft-joint', '--controller', 'pid', '--scenario', 'step', '--set', 'sim.duration=2', '--method', 'pso',
    '--param', 'controller.kp=1:40:log', '--param', 'controller.kd=0:2', '--objective', 'ise,input_energy:0.001', '--iterations', '6', '--agents', '6', '--seed', '5'];
  const cli = cliJson(args);
  assert.deepEqual(rep.best, cli.best);
  assert.deepEqual(rep.history, cli.history);
  // The student narrows the selection by hand (unlike the link's): K_d off, K_p up to 30.
  const row = (n) => `#tune-params tr[data-name="${n}"]`;
  await page.uncheck(`${row('controller.kd')} input[type=checkbox]:not(.log)`);
  await page.fill(`${row('controller.kp')} .hi`, '30');
  // Apply best: the form takes the found gains.
  await page.click('#tune-apply');
  assert.equal(await page.inputValue('input[data-key="controller.kp"]'), cli.best.set[0][1]);
  assert.equal(await page.inputValue('input[data-key="controller.kd"]'), cli.best.set[1][1]);
  assert.match(page.url(), /controller\.kp=/);
  // The tuner's status ends with the result, not a mid-run iteration.
  assert.match(await page.textContent('#tune-status'), /^finished after iteration 6 of 6 · \d+ runs in [\d.]+ s · best cost /);
  // Apply best keeps the student's selection and ranges, so the next Tune starts from the
  // applied gains (it failed with "give at least one KEY=LO:HI" when the selection was reset).
  assert.ok(await page.isChecked(`${row('controller.kp')} input[type=checkbox]:not(.log)`));
  assert.ok(!(await page.isChecked(`${row('controller.kd')} input[type=checkbox]:not(.log)`)));
  assert.equal(await page.inputValue(`${row('controller.kp')} .hi`), '30');
  assert.ok(await page.isChecked(`${row('controller.kp')} .log`));
  await page.evaluate(() => { window.__oldTune = __app.tune; });
  await page.click('#tune-start');
  await page.waitForFunction(() => window.__app.error || (window.__app.state === 'tuned' && window.__app.tune && window.__app.tune !== window.__oldTune), null, { timeout: 60000 });
  assert.equal(await page.evaluate(() => __app.error), null);
  const again = await page.evaluate(() => __app.tune.settings.params.map((p) => [p.name, p.start]));
  assert.deepEqual(again, [['controller.kp', Number(cli.best.set[0][1])]]);
  // One worker gives the same result.
  await page.goto(base + '/?' + tuneQuery(1));
  await page.waitForFunction(() => window.__app && (window.__app.state === 'tuned' || window.__app.error), null, { timeout: 60000 });
  assert.deepEqual(await page.evaluate(() => __app.tune.best), cli.best);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the Tune panel fits a 320 px phone and the sidebar at 1366 px: no column cut off, every input labelled', async () => {
  for (const width of [320, 1366]) {
    const page = await newPage();
    await page.setViewportSize({ width, height: 800 });
    await page.goto(base + '/?plant=soft-arm&controller=mpc-linear&scenario=step&tune=1');
    await page.waitForFunction(() => window.__app && document.querySelectorAll('#tune-params tr[data-name]').length > 10);
    const over = await page.evaluate(() => {
      const panel = document.getElementById('tune-panel').getBoundingClientRect();
      const bad = [];
      for (const el of document.querySelectorAll('#tune-panel input, #tune-panel select, #tune-panel th, #tune-panel td')) {
        const r = el.getBoundingClientRect();
        if (r.width > 0 && (r.right > panel.right + 0.5 || r.left < panel.left - 0.5)) bad.push(`${el.tagName}#${el.id || el.className} ${r.left.toFixed(0)}–${r.right.toFixed(0)}`);
      }
      return { panel: [panel.left, panel.right], viewport: window.innerWidth, bad };
    });
    assert.ok(over.panel[1] <= over.viewport + 0.5, `${width} px: panel ends at ${over.panel[1]} of ${over.viewport}`);
    assert.deepEqual(over.bad.slice(0, 5), [], `${width} px: outside the panel ${JSON.stringify(over.panel)}`);
    // Every input has a name a screen reader can say (an aria-label or an enclosing label).
    const unnamed = await page.evaluate(() => [...document.querySelectorAll('#tune-panel input, #tune-panel select')]
      .filter((el) => !(el.getAttribute('aria-label') || el.closest('label')))
      .map((el) => el.closest('tr')?.dataset.name + ' ' + el.className));
    assert.deepEqual(unnamed.slice(0, 5), [], `${unnamed.length} unlabelled Tune inputs`);
    assert.deepEqual(page.errors, []);
    await page.close();
  }
});

test('the status line is true after an error: an experiment link with sim.duration=-1 says it is not running', async () => {
  const page = await newPage();
  await page.goto(base + '/?experiment=paper5-pi-vs-ctc&sim.duration=-1&autorun=1');
  await page.waitForFunction(() => window.__app && window.__app.error, null, { timeout: 60000 });
  assert.equal(await page.evaluate(() => __app.error.field), 'sim.duration');
  const status = await page.textContent('#status');
  assert.doesNotMatch(status, /Running|Searching/);
  assert.match(status, /^Not running: error in sim\.duration/);
  await page.close();
});

test('Stop ends an experiment with its variants still running within 200 ms, and the next run works', async () => {
  const page = await newPage();
  // Three variants of an hour each on two workers: all still running when Stop is pressed.
  await page.goto(base + '/?experiment=paper5-pi-vs-ctc&sim.duration=3600&autorun=1');
  await page.waitForFunction(() => window.__app && window.__app.state === 'experiment'
    && [...document.querySelectorAll('#exp-progress .state')].some((s) => s.textContent === 'running'), null, { timeout: 60000 });
  await page.waitForTimeout(300);
  const ms = await stopTime(page, 'experiment');
  figures.experiment_stop_ms = ms;
  assert.ok(ms < 200, `stop took ${ms} ms`);
  assert.equal(await page.evaluate(() => __app.state), 'stopped');
  figures.experiment_stop_summary_ms = await summaryTime(page);
  assert.ok(figures.experiment_stop_summary_ms < 2000, `summary after ${figures.experiment_stop_summary_ms} ms`);
  assert.match(await page.textContent('#status'), /^Stopped: (some variants did not run|the summary covers what was simulated)/);
  await page.goto(base + '/?plant=soft-joint&controller=pid&scenario=step&sim.duration=1&autorun=1');
  assert.equal((await waitEnd(page)).state, 'done');
  await page.close();
});

test('a panic inside wasm is reported with its configuration, and the next run works without a reload', async () => {
  const page = await newPage();
  // debug_panic_at: the test hook that makes this run panic inside wasm at step 200 (of 1200).
  await page.goto(base + '/?plant=soft-joint&controller=pid&scenario=step&sim.duration=4&debug_panic_at=200&autorun=1');
  const r = await waitEnd(page);
  assert.ok(r.error, `no error reported: ${JSON.stringify(r)}`);
  assert.equal(r.error.field, 'panic');
  assert.match(r.error.message, /forced by the test hook at control step 200 \(crate\/src\/web\/mod\.rs:\d+\)/);
  assert.ok(!r.error.message.includes('\n'), 'one line');
  assert.match(r.error.message, /soft-joint \/ pid \/ step with sim\.duration=4;/);
  assert.match(await page.textContent('#error'), /^panic: the simulation crashed/);
  // The crashed worker was replaced: Run again, same page, no reload.
  const before = await page.evaluate(() => __app.runCount);
  await page.click('#run');
  await page.waitForFunction((n) => window.__app && window.__app.runCount > n && (['done', 'stopped'].includes(window.__app.state) || window.__app.error), before, { timeout: 60000 });
  const after = await page.evaluate(() => ({ state: __app.state, error: __app.error }));
  assert.equal(after.state, 'done', JSON.stringify(after.error));
  assert.ok(await page.isHidden('#error'));
  await page.close();
});

test('first visit on a phone: Run is in the first screen, stays in view and is the first Tab stop; the parameter groups are collapsed and say what they hold', async () => {
  const context = await browser.newContext({ viewport: { width: 390, height: 844 }, deviceScaleFactor: 3, isMobile: true, hasTouch: true });
  const page = await context.newPage();
  await page.goto(base + '/');
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  const inView = () => page.evaluate(() => { const r = document.getElementById('run').getBoundingClientRect(); return r.top >= 0 && r.bottom <= innerHeight && r.width > 0; });
  assert.ok(await inView(), 'Run in the first phone screen');
  await page.evaluate(() => document.getElementById('chart-extra').scrollIntoView());
  assert.ok(await page.evaluate(() => scrollY) > 500, 'the page scrolled');
  assert.ok(await inView(), 'Run still in view beside the charts');
  await page.evaluate(() => scrollTo(0, 0));
  // Run is the first Tab stop after the header's Start-here link (it was the 46th).
  const stops = [];
  for (let i = 0; i < 3 && stops.at(-1) !== 'run'; i++) {
    await page.keyboard.press('Tab');
    stops.push(await page.evaluate(() => document.activeElement.id || document.activeElement.textContent));
  }
  assert.deepEqual(stops, ['Start here', 'run']);
  const groups = await page.$$eval('details.group', (ds) => ds.map((d) => ({ ns: d.dataset.ns, open: d.open, text: d.querySelector('summary').textContent })));
  assert.deepEqual(groups.map((g) => g.ns), ['plant', 'controller', 'scenario', 'sim', 'true']);
  for (const g of groups) {
    assert.equal(g.open, false, g.ns);
    const n = await page.$$eval(`details.group[data-ns="${g.ns}"] .param`, (r) => r.length);
    assert.ok(g.text.endsWith(` · ${n} values`), `${g.ns}: '${g.text}'`);
  }
  // A link's override opens its group and is counted; a bad value typed there is counted too.
  await page.goto(base + '/?plant=soft-joint&controller=pid&scenario=step&controller.kp=3');
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  assert.deepEqual(await page.$$eval('details.group[open]', (ds) => ds.map((d) => d.dataset.ns)), ['controller']);
  assert.match(await page.textContent('details.group[data-ns="controller"] summary'), / · \d+ values, 1 changed$/);
  await fillParam(page, 'sim.duration', '-1');
  assert.match(await page.textContent('details.group[data-ns="sim"] summary'), /1 changed, 1 invalid$/);
  // Closed again, the group still says it holds an error; Run opens it at the field.
  await page.click('details.group[data-ns="sim"] > summary');
  await page.click('#run');
  assert.equal(await page.$eval('details.group[data-ns="sim"]', (d) => d.open), true);
  assert.equal(await page.evaluate(() => document.activeElement.dataset.key), 'sim.duration');
  await context.close();
});

test('first visit: five paper cards, each with its robot drawn, its question and a thing to try; a card opens and runs its headline experiment', async () => {
  const page = await newPage();
  await page.goto(base + '/');
  await page.waitForFunction(() => window.__app && window.__app.state === 'idle');
  assert.ok(await page.isVisible('#start'));
  const cards = await page.$$eval('#start-cards li', (lis) => lis.map((li) => {
    const c = li.querySelector('canvas');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let inked = 0;
    for (let i = 3; i < d.length; i += 4) if (d[i] > 0) inked++;
    return { exp: li.dataset.experiment, q: li.querySelector('.question').textContent, t: li.querySelector('.try').textContent,
      href: li.querySelector('a.open').getAttribute('href'), ink: inked / (c.width * c.height), png: c.toDataURL() };
  }));
  assert.deepEqual(cards.map((c) => c.exp), ['paper1-fig3', 'paper2-cases', 'paper3-line', 'paper4-models', 'paper5-pi-vs-mpc']);
  for (const c of cards) {
    assert.match(c.q, /^[A-Z].{40,}\?$/, c.exp);
    assert.match(c.t, /^Try this: .{30,}/, c.exp);
    assert.ok(c.ink > 0.01, `${c.exp}: its picture is blank (${c.ink})`);
    assert.equal(new URL(c.href, base).searchParams.get('experiment'), c.exp);
  }
  assert.equal(new Set(cards.map((c) => c.png)).size, 5, 'five different robots');
  // The empty charts say what will be there, with no made-up axes ("angle []", every tick
  // "0.0") and no keys.
  assert.deepEqual(await page.evaluate(() => __app.keys), { angles: [], inputs: [], solve: [], extra: [] });
  const blank = await ink(page);
  assert.ok(blank.every((f) => f > 0 && f < 0.01), `empty charts' ink: ${blank}`);
  await page.click('#start-cards li[data-experiment="paper3-line"] a.open');
  await page.waitForURL(/experiment=paper3-line/);
  const r = await waitEnd(page, 120000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  assert.ok(await page.isHidden('#start'), 'a configured page shows no cards');
  assert.equal(await page.evaluate(() => __app.experiment.id), 'paper3-line');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('every canvas is drawn at the screen\'s pixel ratio (1, 2 and 3) with text of at least 11 CSS px; bar labels never overlap', async () => {
  for (const dpr of [1, 2, 3]) {
    const context = await browser.newContext({ viewport: dpr === 3 ? { width: 390, height: 844 } : { width: 1366, height: 900 }, deviceScaleFactor: dpr });
    // Every fillText on a canvas, with its font and the canvas's transform: the text's size
    // in CSS px is font px × transform scale (rotated text too) × CSS width / backing-store
    // width.
    await context.addInitScript(() => {
      window.__text = [];
      const fill = CanvasRenderingContext2D.prototype.fillText;
      CanvasRenderingContext2D.prototype.fillText = function (text, x, y, ...rest) {
        const c = this.canvas;
        const px = Number((this.font.match(/([0-9.]+)px/) || [])[1]);
        if (c.id && String(text).trim()) window.__text.push({ id: c.id, text: String(text), css: (px * Math.hypot(this.getTransform().a, this.getTransform().b) * c.clientWidth) / c.width });
        return fill.call(this, text, x, y, ...rest);
      };
    });
    const page = await context.newPage();
    const byCanvas = {};
    const r = { canvases: [] };
    // The ZN experiment's line charts, then paper 1's bar charts, each with the four run
    // charts and the robot.
    for (const link of ['experiment=paper5-pi-vs-ctc&sim.duration=2', 'experiment=paper1-fig8&sim.duration=2&sim.timing=iterations']) {
      await page.goto(base + '/?' + link + '&autorun=1');
      assert.equal((await waitEnd(page, 120000)).state, 'done', link);
      const got = await page.evaluate(() => ({
        text: window.__text,
        canvases: [...document.querySelectorAll('canvas')].filter((c) => c.clientWidth > 0).map((c) => ({ id: c.id, ratio: c.width / c.clientWidth })),
      }));
      for (const t of got.text) byCanvas[t.id] = Math.min(byCanvas[t.id] ?? Infinity, t.css);
      r.canvases.push(...got.canvases);
      if (!link.includes('paper1-fig8')) continue;
      // Bar labels never overlap: each, as drawn, fits its bar's slot (measured in the
      // drawing's own font); a cut one is whole in the tooltip.
      const bars = await page.evaluate((dpr) => {
        const ctx = document.createElement('canvas').getContext('2d');
        ctx.font = `${12 * dpr}px sans-serif`;
        return Object.entries(__app.barLabels).map(([id, b]) => ({ id, slot: b.slot_px, full: b.full, labels: b.labels, widths: b.labels.map((l) => ctx.measureText(l).width), title: document.getElementById(id).title }));
      }, dpr);
      assert.ok(bars.length >= 2, JSON.stringify(bars));
      for (const b of bars) {
        for (const [i, w] of b.widths.entries()) assert.ok(w <= 0.95 * b.slot, `${dpr}×: '${b.labels[i]}' is ${w.toFixed(0)} px in a ${b.slot.toFixed(0)} px slot (${b.id})`);
        for (const f of b.full) assert.ok(b.title.includes(f), `${b.id}: tooltip lacks '${f}'`);
        if (dpr === 3) assert.ok(b.labels.some((l, i) => l !== b.full[i]), `${b.id}: on the phone some label must be cut: ${b.labels}`);
      }
    }
    for (const id of ['chart-angles', 'chart-inputs', 'chart-solve', 'chart-extra', 'robot']) assert.ok(byCanvas[id] !== undefined, `${dpr}×: no text on ${id}`);
    assert.ok(Object.keys(byCanvas).some((id) => id.startsWith('bars-')) && Object.keys(byCanvas).some((id) => id.startsWith('zn-')), Object.keys(byCanvas).join(' '));
    for (const [id, css] of Object.entries(byCanvas)) assert.ok(css >= 11, `${dpr}×: text of ${css.toFixed(1)} CSS px on ${id}`);
    // The robot is drawn at a fixed 320 CSS px, scaled down on a phone: its backing store
    // still holds at least the screen's pixels.
    for (const c of r.canvases) assert.ok(c.ratio >= dpr * 0.99 && (c.id === 'robot' || c.ratio <= dpr * 1.01), `${dpr}×: ${c.id} at ${c.ratio.toFixed(2)} device px per CSS px`);
    (figures.text_css_px ||= {})[dpr] = Number(Math.min(...Object.values(byCanvas)).toFixed(1));
    await context.close();
  }
});

test('on a phone-sized screen nothing scrolls sideways and the charts fit', async () => {
  const page = await browser.newPage({ viewport: { width: 390, height: 844 } });
  await page.goto(base + '/?experiment=paper5-pi-vs-ctc&sim.duration=2&autorun=1');
  assert.equal((await waitEnd(page, 120000)).state, 'done');
  const w = await page.evaluate(() => ({ doc: document.documentElement.scrollWidth, charts: ['chart-angles', 'chart-inputs', 'chart-solve', 'chart-extra'].map((id) => document.getElementById(id).getBoundingClientRect().right) }));
  assert.ok(w.doc <= 390, `page is ${w.doc} px wide`);
  for (const r of w.charts) assert.ok(r <= 390, `a chart ends at ${r} px`);
  const k = await ink(page);
  for (const f of k) assert.ok(f > 0.02, `blank chart: ${k}`);
  await page.close();
});

test('Stop ends a tuning run at once with the best so far, and the pool works again', async () => {
  const page = await newPage();
  const q = qs(TUNE, { tune: '1', 'tune.method': 'pso', 'tune.iterations': '200', 'tune.agents': '10', 'tune.objective': 'ise', autorun: '1' }) + '&tune.param=' + encodeURIComponent('controller.kp=1:40:log');
  await page.goto(base + '/?' + q);
  await page.waitForFunction(() => window.__app && window.__app.state === 'tuning' && (window.__app.tuneHistory || []).length >= 2, null, { timeout: 60000 });
  const ms = await stopTime(page, 'tuning');
  assert.equal(await page.evaluate(() => __app.state), 'stopped');
  figures.tune_stop_ms = ms;
  assert.ok(ms < 200, `stop took ${ms} ms`);
  const rep = await page.evaluate(() => __app.tune);
  assert.equal(rep.status, 'stopped');
  assert.ok(Number.isFinite(rep.best.cost) && rep.history.length >= 2);
  // The pool's workers were replaced: an experiment runs right after.
  await page.goto(base + '/?experiment=paper4-pid-vs-mpc&sim.duration=2&autorun=1');
  assert.equal((await waitEnd(page, 60000)).state, 'done');
  await page.close();
});

test('papers 3 and 5 from links: the SCARA tip path, the PI/MPC comparison and the Ziegler–Nichols oscillation', async () => {
  const page = await newPage();
  await page.goto(base + '/?experiment=paper3-line&autorun=1');
  assert.equal((await waitEnd(page, 120000)).state, 'done');
  assert.equal(await page.inputValue('#extra-kind'), 'xy');
  // The tip paths on the XY chart, one colour per variant (the no-force and the known-force
  // paths lie on the line, within micrometres: the one drawn last covers the other).
  for (const hex of ['#d62728', '#2ca02c']) assert.ok(await colorPixels(page, 'chart-extra', hex) > 100, `tip path ${hex}`);
  const tip = await page.$$eval('#exp-summary td[data-column="tip_max"]', (tds) => tds.map((td) => Number(td.dataset.value)));
  assert.equal(tip.length, 3);
  assert.ok(tip[0] < 0.01 && tip[1] > 5 && tip[2] < 0.01, `tip deviation [mm]: ${tip}`);
  await page.goto(base + '/?experiment=paper5-pi-vs-mpc&autorun=1');
  assert.equal((await waitEnd(page, 120000)).state, 'done');
  assert.equal(await page.$$eval('#exp-summary tr', (r) => r.length), 5);
  assert.match(await page.textContent('#exp-summary'), /diverged/);
  // The two PI variants share one Ziegler–Nichols experiment per joint (the same K_u and T_u):
  // shown once, not once per variant.
  assert.ok(await page.isVisible('#zn'));
  assert.equal(await page.$$eval('#zn-charts canvas', (c) => c.length), 2);
  assert.ok(await colorPixels(page, 'zn-0-0', '#1f77b4') > 300, 'the oscillation is drawn');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('paper 2 from links: the four cases with phase planes and s(t), and the PSO of η streamed (= CLI)', async () => {
  const page = await newPage();
  await page.goto(base + '/?experiment=paper2-cases&autorun=1');
  const r = await waitEnd(page, 120000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  assert.equal((await page.$$eval('#legend li', (li) => li.length)), 12);
  // One shared legend outside the plots: a key per variant in a colour of its own. The
  // charts' own keys (the chart model the page draws them from) name no variant; the solve
  // chart's says its timing method in a few words, the calibration sentence is the note's.
  const legend = await page.$$eval('#legend li', (li) => li.map((l) => ({ label: l.querySelector('.label').textContent, rgb: getComputedStyle(l.querySelector('.swatch')).backgroundColor })));
  const colours = legend.map((k) => '#' + k.rgb.match(/\d+/g).slice(0, 3).map((v) => Number(v).toString(16).padStart(2, '0')).join(''));
  assert.equal(new Set(colours).size, 12, JSON.stringify(colours));
  const model = await page.evaluate(() => __app.keys);
  for (const [chart, keys] of Object.entries(model)) for (const k of keys) assert.ok(!legend.some((v) => v.label === k.label), `${chart}: '${k.label}' keyed inside a chart`);
  assert.match(model.solve[0].label, /^each run's solve times \((wall clock, [0-9.]+ µs ticks|estimated \((coarse clock|calibrated model)\))\)$/);
  assert.ok(model.solve.every((k) => k.label.length < 100 && !k.label.includes('work ×')), JSON.stringify(model.solve));
  assert.ok(model.solve.some((k) => /^budget: control period 1000 µs$/.test(k.label) && k.mark === 'line'));
  assert.match(await page.textContent('#keys-solve'), /budget: control period 1000 µs/);
  assert.match(await page.textContent('#timing-note'), /^Solve time: .+ Why: .+\.$/);
  // Each variant alone is drawn in its key's colour, and in no other variant's.
  const only = async (i) => { for (let j = 1; j <= 12; j++) { const cb = `#legend li:nth-child(${j}) input`; if ((await page.isChecked(cb)) !== (j === i)) await page.click(cb); } await page.waitForTimeout(300); };
  for (const i of [1, 7, 12]) {
    await only(i);
    const own = await colorPixels(page, 'chart-angles', colours[i - 1]);
    const others = [];
    for (const c of colours) if (c !== colours[i - 1]) others.push(await colorPixels(page, 'chart-angles', c));
    assert.ok(own > 50 && Math.max(...others) < own / 10, `variant ${i} (${colours[i - 1]}): ${own} own pixels, others ${others}`);
  }
  for (let j = 1; j <= 12; j++) if (!(await page.isChecked(`#legend li:nth-child(${j}) input`))) await page.click(`#legend li:nth-child(${j}) input`);
  // The summary is the CLI's, cell for cell, with the paper's numbers beside ours.
  const cli = cliJson(['experiment', 'run', 'paper2-cases']);
  const cols = cli.summary.columns.map((c) => c.key);
  const shown = await page.$$eval('#exp-summary td[data-value]', (tds) => tds.map((td) => [td.dataset.variant, td.dataset.column, Number(td.dataset.value)]));
  let compared = 0;
  for (const [variant, column, value] of shown) {
    if (column.startsWith('paper:')) continue;
    assert.equal(value, cli.summary.rows.find((rr) => rr[0] === variant)[cols.indexOf(column)], `${variant} ${column}`);
    compared++;
  }
  assert.equal(compared, 12 * 10);
  assert.ok((await page.$$eval('#exp-summary td.paper', (tds) => tds.map((td) => td.textContent))).includes('0.053'));
  // Phase planes (the experiment's first chart), then the sliding variables s1, s2: the
  // first variant alone (the other eleven switched off in the legend).
  for (let i = 2; i <= 12; i++) await page.click(`#legend li:nth-child(${i}) input`);
  await page.waitForTimeout(300);
  assert.equal(await page.inputValue('#extra-kind'), 'phase');
  // One variant alone: in its own colour (its key's), later joints (or signals) in darker
  // shades of it (30 % and 60 % of the way to black, so that each keeps 3:1 on white).
  const shade = (hex, k) => '#' + [1, 3, 5].map((i) => { const v = parseInt(hex.slice(i, i + 2), 16); return Math.round(v * (1 - Math.min(0.3 * k, 0.6))).toString(16).padStart(2, '0'); }).join('');
  const drawn = async () => { const n = []; for (const k of [0, 1, 2]) n.push(await colorPixels(page, 'chart-extra', shade(colours[0], k))); return n; };
  const phase = await drawn();
  // (1-px lines, antialiased: only their cores match the colour.)
  assert.ok(phase.every((n) => n > 5) && phase[0] + phase[1] + phase[2] > 100, `phase planes of θ1..θ3: ${phase}`);
  await page.selectOption('#extra-kind', 'signals');
  await page.waitForTimeout(400);
  const sig = await drawn();
  assert.ok(sig[0] > 20 && sig[1] > 20, `s1, s2: ${sig}`);
  // PSO: Table 2's 1 010 runs on the pool, the convergence streamed, the optimum = the CLI's.
  const wall0 = Date.now();
  await page.goto(base + '/?experiment=paper2-pso&autorun=1');
  await page.waitForFunction(() => window.__app && window.__app.expTuneStats && window.__app.expTuneStats.evaluations > 0, null, { timeout: 60000 });
  const r2 = await waitEnd(page, 240000);
  const wall = (Date.now() - wall0) / 1000;
  assert.equal(r2.state, 'done', JSON.stringify(r2.error));
  const stats = await page.evaluate(() => window.__app.expTuneStats);
  assert.equal(stats.evaluations, 1010);
  // The status's time is the experiment's, its search included (it once said 0.2 s after
  // 12.8 s): at least the search's own, at most the wall time from the link to the end.
  const said = Number((await page.textContent('#status')).match(/^Finished in ([0-9.]+) s \(a search, then 2 runs\)/)?.[1]);
  assert.ok(said >= stats.seconds - 0.05 && said <= wall + 0.1, `status ${said} s, search ${stats.seconds} s, wall ${wall} s`);
  figures.paper2_pso_page = { seconds: Number(stats.seconds.toFixed(2)), workers: stats.workers, runs: stats.evaluations };
  const rep = await page.evaluate(() => window.__app.experiment);
  const cliPso = cliJson(['experiment', 'run', 'paper2-pso']);
  assert.equal(rep.tuning.best.cost, cliPso.tuning.best.cost);
  assert.deepEqual(rep.tuning.best.set, cliPso.tuning.best.set);
  assert.deepEqual(rep.summary.rows, cliPso.summary.rows);
  assert.ok(await colorPixels(page, 'chart-exp-convergence-0', '#1f77b4') > 50, 'convergence drawn');
  assert.match(await page.textContent('#exp-tune-paper-0'), /1488\.76/);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('paper 4 tuning from a link: two Nelder–Mead searches streamed, each optimum applied to its variant (= CLI)', async () => {
  // Bounded: 20 s of the sequence, 2 iterations per search (the full searches: CLI, bench).
  const page = await newPage();
  await page.goto(base + '/?experiment=paper4-tuning&search.iterations=2&sim.duration=20&autorun=1');
  const r = await waitEnd(page, 180000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  const rep = await page.evaluate(() => window.__app.experiment);
  const cli = cliJson(['experiment', 'run', 'paper4-tuning', '--set', 'search.iterations=2', '--set', 'sim.duration=20']);
  assert.equal(rep.tunings.length, 2);
  for (const i of [0, 1]) {
    assert.equal(rep.tunings[i].label, cli.tunings[i].label);
    assert.equal(rep.tunings[i].best.cost, cli.tunings[i].best.cost);
    assert.deepEqual(rep.tunings[i].best.set, cli.tunings[i].best.set);
    assert.ok(await colorPixels(page, `chart-exp-convergence-${i}`, '#1f77b4') > 50, `convergence ${i} drawn`);
    assert.match(await page.textContent(`#exp-tune-status-${i}`), /NELDER-MEAD iteration limit: best cost/);
  }
  assert.deepEqual(rep.tuning, rep.tunings[0]);
  assert.deepEqual(rep.summary.rows, cli.summary.rows);
  // Set 1's optimum is in its tuned variant only; the thesis's figures stand beside ours.
  const q = (label) => rep.variants.find((v) => v.label === label).values.q;
  assert.equal(q('set 1, tuned'), rep.tunings[0].best.params['controller.q']);
  assert.equal(q('set 1, hand-tuned'), 6.5);
  assert.match(await page.textContent('#exp-summary'), /59\.55/);
  // A malformed search override in a link is an error naming it; an unknown run key names
  // the variant it does not fit.
  for (const [q, field, msg] of [['search.iterations=0', 'search.iterations', /integer in \[1, 1000000\]/], ['controller.nope=1', 'controller.nope', /unknown parameter \(variant '/]]) {
    await page.goto(base + `/?experiment=paper4-tuning&${q}&autorun=1`);
    const bad = await waitEnd(page);
    assert.equal(bad.error && bad.error.field, field, JSON.stringify(bad));
    assert.match(bad.error.message, msg);
  }
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('paper 4 from links: the models (the learned one trained in its variant), drift, stiffness and King Louie experiments (= CLI)', async () => {
  // Bounded: 10 s of each experiment (the full runs: CLI, README).
  const page = await newPage();
  for (const [id, variants, paper, secs] of [
    ['paper4-models', ['2-state', '4-state planar', 'torque', 'learned', 'simulated-joint Jacobian'], '18.174', 10],
    ['paper4-drift', null, null, 10],
    ['paper4-stiffness', null, null, 10],
    // King Louie's step is at 15 s: 2 s of it.
    ['paper4-king-louie', ['2-state', '4-state planar', 'torque', 'learned', 'coupled Jacobian'], null, 17],
  ]) {
    await page.goto(base + `/?experiment=${id}&sim.duration=${secs}&autorun=1`);
    const r = await waitEnd(page, 180000);
    assert.equal(r.state, 'done', `${id}: ${JSON.stringify(r.error)}`);
    const rep = await page.evaluate(() => window.__app.experiment);
    const cli = cliJson(['experiment', 'run', id, '--set', `sim.duration=${secs}`]);
    if (variants) assert.deepEqual(rep.summary.rows.map((row) => row[0]), variants);
    const keep = cli.summary.columns.map((c, i) => (c.key.startsWith('solve') ? -1 : i)).filter((i) => i >= 0);
    const cells = (rows) => rows.map((row) => keep.map((i) => row[i]));
    assert.deepEqual(cells(rep.summary.rows), cells(cli.summary.rows), id);
    assert.ok(keep.length >= 3 && rep.summary.rows.length >= 2, `${id}: ${keep.length} columns`);
    if (paper) assert.match(await page.textContent('#exp-summary'), new RegExp(paper.replace('.', '\\.')));
    const k = await ink(page);
    assert.ok(k[0] > 0.02, `${id}: blank angle chart`);
  }
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('paper 4 learned model: trained in the worker with a loss curve (= CLI train bit for bit); Stop keeps the best; weights load back', async () => {
  const page = await newPage();
  const small = [['controller.nn_data', '40'], ['controller.nn_epochs', '12']];
  const cfg = { plant: 'soft-joint', controller: 'mpc-linear', scenario: 'step', set: [['controller.model', 'learned'], ...small, ['sim.duration', '1']] };
  await page.goto(base + '/?' + qs(cfg, { autorun: '1' }));
  const r = await waitEnd(page, 120000);
  assert.equal(r.state, 'done', JSON.stringify(r.error));
  // The page's network is the CLI's `train` output, bit for bit (seeded data, initialisation
  // and shuffles; the same arithmetic in wasm).
  const weights = JSON.parse(await page.evaluate(() => __app.learned.weights));
  const trainArgs = ['train', '--plant', 'soft-joint'];
  for (const [k, v] of small) trainArgs.push('--set', `${k}=${v}`);
  const ref = JSON.parse(execFileSync(CLI, trainArgs, { maxBuffer: 1 << 28, stdio: ['ignore', 'pipe', 'ignore'] }));
  assert.deepEqual(weights, ref);
  assert.equal(weights.training.curve.length, 12);
  // The loss curve: training (blue) and validation (red) per epoch.
  assert.ok(await page.isVisible('#chart-train'));
  for (const hex of ['#1f77b4', '#d62728']) assert.ok(await colorPixels(page, 'chart-train', hex) > 100, `loss curve ${hex}`);
  assert.match(await page.textContent('#train-status'), /Network 6-16-16-1 trained in .* 12 epochs/);
  // The run that used it is the CLI's run that trains the same network itself.
  await checkAgainstCli(page, cfg);
  const noTimes = (m) => Object.fromEntries(Object.entries(m).filter(([k]) => !k.startsWith('solve_time')));
  const metrics = noTimes(await tableMetrics(page));

  // Stop during a long training answers within 200 ms and keeps the best network so far;
  // Run then uses it without training again.
  await fillParam(page, 'controller.nn_data', '600');
  await fillParam(page, 'controller.nn_epochs', '5000');
  await page.click('#run');
  await page.waitForFunction(() => __app.state === 'training' && (__app.trainEpochs || 0) >= 3, null, { timeout: 60000 });
  const ms = await stopTime(page, 'training');
  assert.equal(await page.evaluate(() => __app.state), 'stopped');
  figures.train_stop_ms = ms;
  assert.ok(ms < 200, `stop took ${ms} ms`);
  const stopped = await page.evaluate(() => __app.learned);
  assert.ok(stopped.stopped && stopped.epochs >= 3 && stopped.epochs < 5000, JSON.stringify({ ...stopped, weights: undefined }));
  assert.match(await page.textContent('#train-status'), /stopped by you/);
  await page.click('#run');
  assert.equal((await waitEnd(page, 60000)).state, 'done');
  assert.equal(await page.evaluate(() => __app.learned.epochs), stopped.epochs, 'Run trained again');

  // Loading the first weights file: the run is the first run again, metric for metric.
  await page.setInputFiles('#train-load', { name: 'w.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(ref)) });
  await page.waitForFunction(() => /loaded from a file/.test(document.getElementById('train-status').textContent));
  await page.click('#run');
  assert.equal((await waitEnd(page, 60000)).state, 'done');
  assert.deepEqual(noTimes(await tableMetrics(page)), metrics);
  // A file that is not a weights file is refused, naming it.
  await page.setInputFiles('#train-load', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from('{"net": 3') });
  await page.waitForFunction(() => window.__app.error && window.__app.error.field === 'weights');
  assert.match(await page.textContent('#error'), /^weights: not a weights file/);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a worker that dies is reported with its configuration and replaced; a frozen, throttled tab does not corrupt a run', async () => {
  const page = await newPage();
  // debug_worker_die_at: the test hook that makes this run's worker throw an uncaught error
  // (outside wasm) once it has simulated 200 control steps.
  await page.goto(base + '/?plant=soft-joint&controller=pid&scenario=step&sim.duration=4&debug_worker_die_at=200&autorun=1');
  const r = await waitEnd(page);
  assert.ok(r.error, `no error reported: ${JSON.stringify(r)}`);
  assert.equal(r.error.field, 'worker');
  assert.match(r.error.message, /worker killed by the test hook at control step 200/);
  assert.match(r.error.message, /on soft-joint \/ pid \/ step with sim\.duration=4;/);
  assert.ok(!r.error.message.includes('\n'), 'one line');
  // The dead worker was replaced: Run again, same page, no reload.
  const before = await page.evaluate(() => __app.runCount);
  await page.click('#run');
  await page.waitForFunction((n) => window.__app && window.__app.runCount > n && (['done', 'stopped'].includes(window.__app.state) || window.__app.error), before, { timeout: 60000 });
  assert.equal(await page.evaluate(() => __app.state), 'done');
  // A tab frozen mid-run (as a browser freezes a background tab), then CPU-throttled 6×:
  // the run resumes and its numbers are the CLI's, every sample there.
  const cfg = { plant: 'soft-joint', controller: 'mpc-linear', scenario: 'step-sequence', set: [['sim.duration', '50']] };
  const cdp = await page.context().newCDPSession(page);
  await page.goto(base + '/?' + qs(cfg, { autorun: '1' }));
  await page.waitForFunction(() => window.__app && window.__app.state === 'running', null, { timeout: 60000 });
  await page.waitForTimeout(200);
  await cdp.send('Page.setWebLifecycleState', { state: 'frozen' });
  await new Promise((res) => setTimeout(res, 1500));
  await cdp.send('Page.setWebLifecycleState', { state: 'active' });
  await cdp.send('Emulation.setCPUThrottlingRate', { rate: 6 });
  await new Promise((res) => setTimeout(res, 1000));
  await cdp.send('Emulation.setCPUThrottlingRate', { rate: 1 });
  const end = await waitEnd(page, 120000);
  assert.equal(end.state, 'done', JSON.stringify(end.error));
  await checkAgainstCli(page, cfg);
  assert.equal(await page.evaluate(() => __app.summary.metrics.solve_time.solves), cli(cfg).metrics.solve_time.solves);
  assert.deepEqual(page.errors, []);
  await page.close();
});
