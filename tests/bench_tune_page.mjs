// Tuning throughput in the page: closed-loop evaluations per second of the same PSO run with
// a pool of 1 and of 2 workers, in headless Chromium (Debian's) against the project's own
// server; then paper 2's whole PSO as an experiment with 1 and 2 workers; then paper 1's
// iLQG strategies' and paper 4's MPC QP's solve times as the page measures them. Run by `cargo xtask bench` after it builds www/pkg; CP_XTASK names the xtask binary.
import { spawn } from 'node:child_process';
import { readFileSync, readdirSync } from 'node:fs';
import { chromium } from 'playwright-core';

// Scheduler statistics of Chromium's dedicated-worker threads (Linux: /proc/PID/task/TID/
// schedstat = time on a CPU, time runnable but waiting for one, timeslices; in ns): how long
// the solver's worker waited for a core while it ran, which a wall-clock solve time includes.
function workerSched() {
  const out = new Map();
  let pids = [];
  try { pids = readdirSync('/proc').filter((p) => /^\d+$/.test(p)); } catch (_) { return out; }
  for (const pid of pids) {
    let tids = [];
    try { tids = readdirSync(`/proc/${pid}/task`); } catch (_) { continue; }
    for (const tid of tids) {
      try {
        if (!readFileSync(`/proc/${pid}/task/${tid}/comm`, 'utf8').startsWith('DedicatedWorker')) continue;
        const [run, wait, slices] = readFileSync(`/proc/${pid}/task/${tid}/schedstat`, 'utf8').trim().split(' ').map(Number);
        out.set(`${pid}/${tid}`, { run, wait, slices });
      } catch (_) { /* gone */ }
    }
  }
  return out;
}
/** The busiest worker thread's CPU and waiting time (ms) between two readings. */
function schedDelta(before, after) {
  let best = null;
  for (const [id, a] of after) {
    const b = before.get(id) || { run: 0, wait: 0, slices: 0 };
    const d = { run: (a.run - b.run) / 1e6, wait: (a.wait - b.wait) / 1e6, slices: a.slices - b.slices };
    if (!best || d.run > best.run) best = d;
  }
  return best;
}

const XTASK = process.env.CP_XTASK;
const port = 20000 + Math.floor(Math.random() * 20000);
const server = spawn(XTASK, ['serve', '--no-build', '--port', String(port)], { stdio: ['ignore', 'pipe', 'inherit'] });
await new Promise((resolve, reject) => {
  const t = setTimeout(() => reject(new Error('server did not start')), 10000);
  server.stdout.on('data', (d) => { if (String(d).includes('http://')) { clearTimeout(t); resolve(); } });
});
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const q = (workers) => new URLSearchParams({
  plant: 'soft-joint', controller: 'pid', scenario: 'step-sequence', 'sim.duration': '20', tune: '1', 'tune.method': 'pso',
  'tune.iterations': '10', 'tune.agents': '10', 'tune.objective': 'paper4-eq6.7', 'tune.workers': String(workers), autorun: '1',
}).toString() + '&tune.param=' + encodeURIComponent('controller.kp=1:50:log') + '&tune.param=' + encodeURIComponent('controller.kd=0:3');
console.log('tuning throughput in the page (PSO, 10 agents × 10 iterations = 110 runs of the soft joint, best of 3)');
const rates = {}, overall = {};
try {
  for (const workers of [1, 2]) {
    let best = 0;
    for (let rep = 0; rep < 3; rep++) {
      const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
      await page.goto(`http://127.0.0.1:${port}/?${q(workers)}`);
      await page.waitForFunction(() => window.__app && (window.__app.state === 'tuned' || window.__app.error), null, { timeout: 300000 });
      const s = await page.evaluate(() => __app.tuneStats);
      best = Math.max(best, s.steady);
      overall[workers] = Math.max(overall[workers] || 0, s.rate);
      await page.close();
    }
    rates[workers] = best;
    console.log(`  ${workers} worker${workers > 1 ? 's' : ''}: ${best.toFixed(1)} runs/s after the first iteration (${overall[workers].toFixed(1)} runs/s with the workers' start-up)`);
  }
  const speedup = rates[2] / rates[1];
  console.log(`  speed-up ${speedup.toFixed(2)}× (goal ≥ 1.6×: ${speedup >= 1.6 ? 'met' : 'NOT met'})`);

  // Paper 2's whole PSO as an experiment from a link (Table 2: 1 010 runs of the pendulum).
  console.log("paper 2's PSO of η in the page (paper2-pso: 1 010 closed-loop runs; goal < 10 s)");
  const pso = {};
  for (const workers of [1, 2]) {
    const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
    await page.goto(`http://127.0.0.1:${port}/?experiment=paper2-pso&tune.workers=${workers}&autorun=1`);
    await page.waitForFunction(() => window.__app && (window.__app.state === 'done' || window.__app.error), null, { timeout: 300000 });
    const s = await page.evaluate(() => __app.expTuneStats);
    await page.close();
    pso[workers] = s.seconds;
    console.log(`  ${workers} worker${workers > 1 ? 's' : ''}: ${s.seconds.toFixed(2)} s for ${s.evaluations} runs (${(s.evaluations / s.seconds).toFixed(0)} runs/s; goal < 10 s: ${s.seconds < 10 ? 'met' : 'NOT met'})`);
  }
  console.log(`  speed-up ${(pso[1] / pso[2]).toFixed(2)}× over one worker`);

  // Paper 4's chapter-6 tuning as an experiment from a link, at the thesis's settings: two
  // Nelder–Mead searches of 60 iterations (side by side), then the five variants. Goal: under
  // 30 s in the page on this 2-core machine.
  console.log("paper 4's tuning in the page (paper4-tuning: two Nelder–Mead searches, then 5 runs; goal < 30 s)");
  for (const workers of [1, 2]) {
    const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
    await page.goto(`http://127.0.0.1:${port}/?experiment=paper4-tuning&tune.workers=${workers}&autorun=1`);
    await page.waitForFunction(() => window.__app && (window.__app.state === 'done' || window.__app.error), null, { timeout: 900000 });
    const s = await page.evaluate(() => ({ total: __app.experimentTotal, tunings: __app.expTuning.map((t) => ({ evaluations: t.evaluations, cost: t.best.cost })) }));
    await page.close();
    console.log(`  ${workers} worker${workers > 1 ? 's' : ''}: ${s.total.toFixed(1)} s in all, ${s.tunings.map((t) => `${t.evaluations} runs to ${t.cost.toFixed(3)}`).join(' and ')} (goal < 30 s: ${s.total < 30 ? 'met' : 'NOT met'})`);
  }

  // Paper 1's strategies as the page runs them (one worker, single-threaded wasm, the page's
  // clock — 5 µs resolution, cross-origin isolated): 1 Hz ±30° sinusoid, 10 s, run twice.
  console.log('paper 1 strategies in the page (Chromium, wasm, one worker; hybrid-pam, 1 Hz sinusoid, 10 s)');
  const strategies = [
    ['Fine 4ms', 'ilqg-mpc', { 'controller.strategy': 'fine-4ms' }],
    ['Fine 8ms', 'ilqg-mpc', { 'controller.strategy': 'fine-8ms' }],
    ['Coarse 20ms', 'ilqg-mpc', { 'controller.strategy': 'coarse-20ms' }],
    ['Coarse 40ms', 'ilqg-mpc', { 'controller.strategy': 'coarse-40ms' }],
    ['Two-stage', 'two-stage-mpc', {}],
    ['PAM-only', 'ilqg-mpc', { 'controller.strategy': 'coarse-20ms', 'controller.input_off': '1,0' }],
  ];
  for (const [name, controller, set] of strategies) {
    const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
    // debug_wall_clock: every solve read by the 5 µs clock (a warm solve at rest, the
    // calibration's, can fall under the page's ten-clock-step threshold, and the page would
    // then charge the calibrated model: no measurement of a max).
    const qs = new URLSearchParams({ plant: 'hybrid-pam', controller, scenario: 'sine', 'scenario.frequency': '1', 'sim.duration': '10', ...set, autorun: '1', debug_wall_clock: '1' });
    await page.goto(`http://127.0.0.1:${port}/?${qs}`);
    await page.waitForFunction(() => window.__app && (window.__app.state === 'done' || window.__app.error), null, { timeout: 300000 });
    // The page's first run is partly V8's baseline tier (a fresh page compiles the module
    // anew; hot functions move to the optimising tier as they run, shared by the workers):
    // its max is printed, the same run again is measured.
    const cold = await page.evaluate(() => __app.summary && __app.summary.metrics.solve_time);
    await page.evaluate(() => { window.__coldSummary = __app.summary; });
    const before = workerSched();
    await page.click('#run');
    await page.waitForFunction(() => (__app.summary !== window.__coldSummary && __app.state === 'done') || __app.error, null, { timeout: 300000 });
    const sched = schedDelta(before, workerSched());
    const st = await page.evaluate(() => __app.summary && __app.summary.metrics.solve_time);
    const timing = await page.evaluate(() => document.getElementById('timing-note').textContent);
    await page.close();
    console.log(`  ${name.padEnd(12)} the page's first run: max ${cold.max_us.toFixed(0)} µs, without its ${cold.pauses} pauses ${cold.max_unpaused_us.toFixed(0)} µs; the same run again:`);
    const goal = name === 'Two-stage' ? 400 : 4000;
    // The goal is the solver's: a reading the runner marked as a pause (the worker stopped
    // by the machine, ≥ 20× the recent time per unit of work) is shown, not judged.
    const own = st.max_unpaused_us;
    console.log(`  ${name.padEnd(12)} p50 ${st.p50_us.toFixed(1)} µs, p99 ${st.p99_us.toFixed(1)} µs, max ${st.max_us.toFixed(0)} µs, ${st.pauses} pauses, max without them ${own.toFixed(0)} µs (goal max < ${goal} µs: ${own < goal ? 'met' : 'NOT met'}) — ${timing}`);
    // A wall-clock max includes the worker's waits for a core (the page's own threads, the
    // machine): on a 2-core machine they, not the solver, set it (in Node the same module's
    // maxima are tests/bench_wasm_mpc.mjs's).
    if (sched) console.log(`  ${''.padEnd(12)} the worker's thread meanwhile: ${sched.run.toFixed(0)} ms on a core, ${sched.wait.toFixed(0)} ms runnable but waiting for one, over ${sched.slices} timeslices`);
  }

  // Paper 4's QP as the page measures it (issue goal: p99 ≤ 100 µs in wasm in Chromium): the
  // soft joint's 50 s step sequence, mpc-linear at 300 Hz, N = 20, both solvers.
  console.log("paper 4's MPC QP in the page (Chromium, wasm, one worker; soft-joint, mpc-linear, 50 s step sequence)");
  for (const solver of ['active-set', 'admm']) {
    const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
    // debug_wall_clock: every solve read by the 5 µs clock (the page would otherwise charge a
    // calibrated model for a solve this short, and a model's p99 is no measurement).
    const qs = new URLSearchParams({ plant: 'soft-joint', controller: 'mpc-linear', scenario: 'step-sequence', 'controller.solver': solver, autorun: '1', debug_wall_clock: '1' });
    await page.goto(`http://127.0.0.1:${port}/?${qs}`);
    await page.waitForFunction(() => window.__app && (window.__app.state === 'done' || window.__app.error), null, { timeout: 300000 });
    const st = await page.evaluate(() => __app.summary && __app.summary.metrics.solve_time);
    const timing = await page.evaluate(() => document.getElementById('timing-note').textContent);
    await page.close();
    const goal = solver === 'active-set' ? ` (goal p99 ≤ 100 µs: ${st.p99_us <= 100 ? 'met' : 'NOT met'})` : '';
    console.log(`  ${solver.padEnd(12)} p50 ${st.p50_us.toFixed(1)} µs, p99 ${st.p99_us.toFixed(1)} µs, max ${st.max_us.toFixed(0)} µs${goal} — ${timing}`);
  }
} finally {
  await browser.close();
  server.kill();
}
