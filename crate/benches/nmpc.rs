//! Per-step time of paper 5's MPC-NSL (`nmpc-sl`) on the direct-drive arm's unit steps, at
//! N_p = 20, N_u = 5: the whole control step (linearise + discretise + condense + QP), timed
//! in the loop as the runner times it, and where it goes — the Jacobians (dual numbers, with
//! the friction smoothing), the zero-order hold (one expm), and the rest (condensing and the
//! QP). Goal: p99 below 100 µs natively (250 µs in wasm: `tests/bench_wasm_mpc.mjs`).

use control_playground::config::RunConfig;
use control_playground::control::linearization_at;
use control_playground::plant;
use control_playground::solve::discretize::zoh;
use nalgebra::DMatrix;
use web_time::Instant;

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((p / 100.0) * (v.len() - 1) as f64).round() as usize]
}

fn main() {
    for (label, set) in [
        ("constrained (torque limits)", vec![]),
        (
            "+ ΔU and output bounds",
            vec![
                ("controller.du_max", "60,10"),
                ("controller.q_bounds", "true"),
                ("controller.q_max", "1.05"),
            ],
        ),
    ] {
        let mut all = Vec::new();
        for _ in 0..5 {
            let mut cfg =
                RunConfig::new("direct-drive", "nmpc-sl", "multi-step").with("sim.duration", "2");
            for (k, v) in &set {
                cfg = cfg.with(k, v);
            }
            let mut sim = cfg.build().unwrap();
            sim.run();
            all.extend(sim.trace().solve_time_us.iter().copied());
        }
        let n = all.len();
        let (p50, p99) = (pct(&mut all, 50.0), pct(&mut all, 99.0));
        let max = all[n - 1];
        println!(
            "nmpc-sl, direct-drive, N_p = 20, N_u = 5, {label}: {n} steps, p50 {p50:.1} µs, p99 {p99:.1} µs, max {max:.0} µs (goal p99 < 100 µs: {})",
            if p99 < 100.0 { "met" } else { "NOT met" }
        );
    }
    // Where the time goes: the kernels of one step, at a moving state.
    let model = plant::build("direct-drive", &[]).unwrap();
    let (x, u) = (vec![0.4, 0.3, 2.0, -1.0], vec![100.0, -10.0]);
    let reps = 20_000;
    let t = Instant::now();
    let mut keep = 0.0;
    for _ in 0..reps {
        let (a, _) = linearization_at(model.as_ref(), &x, &u, 0.5);
        keep += a[(0, 0)];
    }
    let jac = t.elapsed().as_secs_f64() * 1e6 / reps as f64;
    let (a, b) = linearization_at(model.as_ref(), &x, &u, 0.5);
    let mut baug = DMatrix::zeros(4, 3);
    baug.columns_mut(0, 2).copy_from(&b);
    let t = Instant::now();
    for _ in 0..reps {
        keep += zoh(&a, &baug, 0.01).0[(0, 0)];
    }
    let zoh_us = t.elapsed().as_secs_f64() * 1e6 / reps as f64;
    println!("  per step: Jacobians with friction smoothing {jac:.2} µs, zero-order hold {zoh_us:.2} µs; condensing and the QP take the rest ({keep:.0})");
}
