//! Paper 1's strategies on the PAM forearm's 1 Hz ±30° sinusoid, 10 s, timed as the runner
//! times them: solve time p50 / p99 / max and iterations per solve for Fine 4 ms, Fine 8 ms,
//! Coarse 20 ms, Coarse 40 ms, Two-stage and PAM-only; the time of one iLQG iteration of
//! Fine 4 ms (N = 50); and µs per unit of the deterministic clock's work (stage passes ×
//! variables, `SolveStats::work`), from which the experiments' `sim.iteration_cost_us` comes.
//! Goals (issue 9): one Fine 4 ms iteration under 40 µs natively; every strategy's max within
//! the 4 ms period in wasm (`tests/bench_wasm_mpc.mjs`), two-stage max under 0.4 ms.

use control_playground::config::RunConfig;
use control_playground::control::Measurement;
use control_playground::experiments::paper1::STRATEGIES;
use web_time::Instant;

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((p / 100.0) * (v.len() - 1) as f64).round() as usize]
}

fn config(controller: &str, set: &[(&str, &str)]) -> RunConfig {
    let mut c = RunConfig::new("hybrid-pam", controller, "sine")
        .with("sim.duration", "10")
        .with("scenario.frequency", "1");
    for (k, v) in set {
        c = c.with(k, v);
    }
    c
}

fn main() {
    let (mut wall_total, mut work_total) = (0.0, 0.0);
    for s in STRATEGIES {
        let mut sim = config(s.controller, s.set).build().unwrap();
        sim.run();
        let tr = sim.trace();
        let mut t = tr.solve_time_us.clone();
        let it: f64 = tr.iterations.iter().map(|&i| i as f64).sum::<f64>() / tr.len() as f64;
        let n = t.len();
        let (p50, p99) = (pct(&mut t, 50.0), pct(&mut t, 99.0));
        let max = t[n - 1];
        wall_total += t.iter().sum::<f64>();
        // The same run on the work clock (1 µs per unit): its total work.
        let mut w = config(s.controller, s.set)
            .with("sim.timing", "iterations")
            .with("sim.iteration_cost_us", "1")
            .build()
            .unwrap();
        w.run();
        let mut work = w.trace().solve_time_us.clone();
        work_total += work.iter().sum::<f64>();
        let wmax = pct(&mut work, 100.0);
        println!(
            "ilqg {:<13} 1 Hz: solve p50 {p50:7.1} µs, p99 {p99:7.1} µs, max {max:7.1} µs, {it:.2} iterations/solve, max work {wmax:.0} (budget 4000 µs: {})",
            s.name,
            if max < 4000.0 { "met" } else { "NOT met" }
        );
    }
    println!(
        "ilqg work clock: {:.3} µs per unit of work on this machine (all strategies together)",
        wall_total / work_total
    );
    // One iteration of Fine 4 ms, on the problem of a mid-run step (1 s into the sinusoid).
    let mut sim = config(
        "ilqg-mpc",
        &[
            ("controller.strategy", "fine-4ms"),
            ("controller.max_iter", "1"),
            ("controller.tol", "0"),
        ],
    )
    .with("sim.duration", "1")
    .build()
    .unwrap();
    sim.run();
    let x = sim.state().to_vec();
    let y = [x[0]];
    let (ctl, reference) = sim.controller_and_reference();
    let mut u = vec![0.0; 2];
    let reps = 3000;
    let t0 = Instant::now();
    let mut iters = 0u64;
    for _ in 0..reps {
        let m = Measurement {
            t: 1.0,
            x: &x,
            y: &y,
        };
        iters += ctl.compute(&m, reference, &mut u).iterations as u64;
    }
    let per = t0.elapsed().as_secs_f64() * 1e6 / iters.max(1) as f64;
    println!(
        "ilqg Fine 4ms (N = 50, 3 states, 2 inputs): one iteration (rollout, derivatives, backward pass, line search) {per:.1} µs (goal < 40 µs: {})",
        if per < 40.0 { "met" } else { "NOT met" }
    );
}
