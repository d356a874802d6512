//! Paper 1's strategies on the PAM forearm's 1 Hz ±30° sinusoid, 10 s, timed as the runner
//! times them: solve time p50 / p99 / max and iterations per solve for Fine 4 ms, Fine 8 ms,
//! Coarse 20 ms, Coarse 40 ms, Two-stage and PAM-only; the time of one iLQG iteration of
//! Fine 4 ms (N = 50); and µs per unit of the deterministic clock's work (stage passes ×
//! variables, `SolveStats::work`), from which the experiments' `sim.iteration_cost_us` comes.
//! This machine's speed varies by 2× from hour to hour (a shared virtual machine): the first
//! line times libm's `tanh`, a fixed workload, so that figures of different runs compare.
//! Goals (issue 9): one Fine 4 ms iteration under 40 µs natively; every strategy's max within
//! the 4 ms period in wasm (`tests/bench_wasm_mpc.mjs`), two-stage max under 0.4 ms.

use control_playground::config::RunConfig;
use control_playground::experiments::paper1::STRATEGIES;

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
    {
        let xs: Vec<f64> = (0..1000).map(|i| -15.0 + 0.03 * i as f64).collect();
        let t0 = web_time::Instant::now();
        let mut s = 0.0;
        for _ in 0..2000 {
            for &x in &xs {
                s += libm::tanh(std::hint::black_box(x));
            }
        }
        std::hint::black_box(s);
        println!(
            "machine reference: libm tanh {:.1} ns per call (a fixed workload: the speed of this run)",
            t0.elapsed().as_secs_f64() * 1e9 / 2e6
        );
    }
    let (mut wall_total, mut work_total) = (0.0, 0.0);
    for s in STRATEGIES {
        let mut sim = config(s.controller, s.set).build().unwrap();
        sim.run();
        let tr = sim.trace();
        let mut t = tr.solve_time_us.clone();
        let it: f64 = tr.iterations.iter().map(|&i| i as f64).sum::<f64>() / tr.len() as f64;
        // Σ solve time / Σ iterations: an iteration with its share of the rollouts.
        let per_it = tr.solve_time_us.iter().sum::<f64>() / (it * tr.len() as f64);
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
            "ilqg {:<13} 1 Hz: solve p50 {p50:7.1} µs, p99 {p99:7.1} µs, max {max:7.1} µs, {it:.2} iterations/solve ({per_it:.1} µs per iteration with the rollouts' share), max work {wmax:.0} (budget 4000 µs: {})",
            s.name,
            if max < 4000.0 { "met" } else { "NOT met" }
        );
    }
    println!(
        "ilqg work clock: {:.3} µs per unit of work on this machine (all strategies together)",
        wall_total / work_total
    );
    // One iteration of Fine 4 ms. A solve is a rollout of the shifted warm start (with the
    // dynamics' Jacobians) and k iterations (cost derivatives, backward pass, line search
    // whose full step brings the next Jacobians): time R + k·I. Closed-loop runs whose every
    // solve makes one iteration (`max_iter` = 1, `tol` = 0) give R + I, with two R + 2I;
    // I is their difference over the iterations made, R + I the one-iteration solve. The
    // mean over the run's solves, the best of seven runs of each (the least disturbed by the
    // machine), the two kinds interleaved so that a change of the machine's speed (it drifts
    // within seconds here) reaches both alike.
    let mean_solve = |iters: &str| {
        let mut sim = config(
            "ilqg-mpc",
            &[
                ("controller.strategy", "fine-4ms"),
                ("controller.max_iter", iters),
                ("controller.tol", "0"),
            ],
        )
        .with("sim.duration", "2")
        .build()
        .unwrap();
        sim.run();
        let tr = sim.trace();
        let n = tr.len() as f64;
        let mean = tr.solve_time_us.iter().sum::<f64>() / n;
        let k = tr.iterations.iter().map(|&i| i as f64).sum::<f64>() / n;
        (mean, k)
    };
    let (mut best1, mut best2) = ((f64::INFINITY, 0.0), (f64::INFINITY, 0.0));
    for _ in 0..7 {
        for (iters, best) in [("1", &mut best1), ("2", &mut best2)] {
            let r = mean_solve(iters);
            if r.0 < best.0 {
                *best = r;
            }
        }
    }
    let ((t1, k1), (t2, k2)) = (best1, best2);
    let per = (t2 - t1) / (k2 - k1);
    println!(
        "ilqg Fine 4ms (N = 50, 3 states, 2 inputs): one iteration (derivatives, backward pass, line search) {per:.1} µs (goal < 40 µs: {}); a solve of one iteration (with the rollout of the warm start) {t1:.1} µs, of two {t2:.1} µs ({k1:.2} and {k2:.2} iterations per solve)",
        if per < 40.0 { "met" } else { "NOT met" }
    );
}
