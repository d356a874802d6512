// The linear MPC's QP solve times in WebAssembly (Node's V8), on paper 4's problem: the soft
// joint at 300 Hz, horizon 20, over the 50 s step sequence, for both of the controller's
// solvers. Run by `cargo xtask bench` after it builds www/pkg; prints median, p99 and max.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { initSync, WebRun } from '../www/pkg/control_playground.js';

const pkg = fileURLToPath(new URL('../www/pkg/control_playground_bg.wasm', import.meta.url));
initSync({ module: readFileSync(pkg) });
console.log('linear MPC QP, soft joint, N = 20 at 300 Hz, 50 s step sequence (wasm in Node)');
for (const solver of ['active-set', 'admm']) {
  const run = new WebRun({
    plant: 'soft-joint',
    controller: 'mpc-linear',
    scenario: 'step-sequence',
    set: [['controller.solver', solver]],
  });
  // performance.now() in Node resolves well below a microsecond.
  run.use_wall_timing(0.001);
  while (run.advance(1000)) { /* run to the end */ }
  run.finish();
  const st = JSON.parse(run.result_json()).solve_time_us;
  const s = [...st].sort((a, b) => a - b);
  const q = (p) => s[Math.round((p / 100) * (s.length - 1))];
  const over = st.filter((v) => v > 3333).length;
  console.log(
    `  ${solver.padEnd(10)} ${s.length} solves: median ${q(50).toFixed(1)} µs, p99 ${q(99).toFixed(1)} µs, ` +
      `max ${s[s.length - 1].toFixed(1)} µs, over the 3333 µs period: ${over}`,
  );
}

// Paper 5's MPC-NSL: the whole control step (linearise + discretise + condense + QP) in wasm,
// on the direct-drive arm's unit steps at N_p = 20, N_u = 5. Goal: p99 below 250 µs.
{
  const times = [];
  for (let rep = 0; rep < 5; rep++) {
    const run = new WebRun({ plant: 'direct-drive', controller: 'nmpc-sl', scenario: 'multi-step', set: [['sim.duration', '2']] });
    run.use_wall_timing(0.001);
    while (run.advance(1000)) { /* run to the end */ }
    run.finish();
    times.push(...JSON.parse(run.result_json()).solve_time_us);
  }
  const s = [...times].sort((a, b) => a - b);
  const q = (p) => s[Math.round((p / 100) * (s.length - 1))];
  console.log(`nmpc-sl, direct-drive, N_p = 20, N_u = 5 (wasm in Node): ${s.length} steps, p50 ${q(50).toFixed(1)} µs, p99 ${q(99).toFixed(1)} µs, max ${s[s.length - 1].toFixed(0)} µs (goal p99 < 250 µs: ${q(99) < 250 ? 'met' : 'NOT met'})`);
}

// Paper 1's iLQG strategies on the PAM forearm's 1 Hz ±30° sinusoid, 10 s (wasm in Node's V8,
// the engine of Chromium). Goals: every strategy's max within the 4 ms period, Two-stage's max
// under 0.4 ms.
{
  const strategies = [
    ['Fine 4ms', 'ilqg-mpc', [['controller.strategy', 'fine-4ms']]],
    ['Fine 8ms', 'ilqg-mpc', [['controller.strategy', 'fine-8ms']]],
    ['Coarse 20ms', 'ilqg-mpc', [['controller.strategy', 'coarse-20ms']]],
    ['Coarse 40ms', 'ilqg-mpc', [['controller.strategy', 'coarse-40ms']]],
    ['Two-stage', 'two-stage-mpc', []],
    ['PAM-only', 'ilqg-mpc', [['controller.strategy', 'coarse-20ms'], ['controller.input_off', '1,0']]],
  ];
  // V8 runs a module's functions first in its baseline compiler and moves the hot ones to its
  // optimising one as they run: the first solves after loading are several times slower (the
  // 8–16 ms readings of one Fine 4 ms run's first 100 steps, then ~1.3 ms at most). One cold
  // run first, its max printed, so that the figures below are the solver's, not the tiers'.
  {
    const run = new WebRun({ plant: 'hybrid-pam', controller: 'ilqg-mpc', scenario: 'sine', set: [['controller.strategy', 'fine-4ms'], ['scenario.frequency', '1'], ['sim.duration', '2']] });
    run.use_wall_timing(0.001);
    while (run.advance(1000)) { /* run to the end */ }
    run.finish();
    const t = JSON.parse(run.result_json()).solve_time_us;
    const worst = t.reduce((a, b) => Math.max(a, b), 0);
    const at = t.indexOf(worst);
    console.log(`ilqg Fine 4ms, the module's first run (cold, V8's baseline tier): max ${worst.toFixed(0)} µs at step ${at}`);
  }
  for (const [name, controller, set] of strategies) {
    const run = new WebRun({ plant: 'hybrid-pam', controller, scenario: 'sine', set: [...set, ['scenario.frequency', '1'], ['sim.duration', '10']] });
    run.use_wall_timing(0.001);
    while (run.advance(1000)) { /* run to the end */ }
    run.finish();
    const r = JSON.parse(run.result_json());
    const s = [...r.solve_time_us].sort((a, b) => a - b);
    const q = (p) => s[Math.round((p / 100) * (s.length - 1))];
    const it = r.iterations.reduce((a, b) => a + b, 0) / r.iterations.length;
    const max = s[s.length - 1];
    const goal = name === 'Two-stage' ? 400 : 4000;
    // Judged on the solver's own worst case: readings the runner marked as pauses (the
    // process stopped by the machine) are counted and shown, not judged.
    const st = r.metrics.solve_time;
    const own = st.max_unpaused_us;
    console.log(`ilqg ${name.padEnd(12)} 1 Hz (wasm in Node): p50 ${q(50).toFixed(1)} µs, p99 ${q(99).toFixed(1)} µs, max ${max.toFixed(0)} µs, ${st.pauses} pauses, max without them ${own.toFixed(0)} µs, ${it.toFixed(2)} iterations/solve (goal max < ${goal} µs: ${own < goal ? 'met' : 'NOT met'})`);
  }
}
