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
