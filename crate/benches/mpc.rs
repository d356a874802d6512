//! Solve times of the linear MPC's QP on paper 4's problem size: the soft joint at 300 Hz,
//! horizon 20 (41 variables: 2 inputs × 20 + one slack), input, slew and soft angle bounds,
//! over the whole 50 s step sequence. Prints, for both of the controller's solvers, the in-loop
//! median and p99 (warm-started, as the controller runs) and, on a sample of the same QPs, the
//! time Clarabel (a general interior-point solver) needs, with the ratio.

use clarabel::algebra::CscMatrix;
use clarabel::solver::*;
use control_playground::config::RunConfig;
use control_playground::control::mpc_linear::MpcLinear;
use control_playground::solve::qp::INF;
use web_time::Instant;

fn csc(rows: &[Vec<f64>], upper: bool) -> CscMatrix<f64> {
    let (r, c) = (rows.len(), rows[0].len());
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for j in 0..c {
        for (i, row) in rows.iter().enumerate() {
            if (!upper || i <= j) && row[j] != 0.0 {
                rowval.push(i);
                nzval.push(row[j]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(r, c, colptr, rowval, nzval)
}

fn clarabel_us(p: &[Vec<f64>], q: &[f64], a: &[Vec<f64>], l: &[f64], u: &[f64]) -> f64 {
    let mut rows = Vec::new();
    let mut b = Vec::new();
    for i in 0..l.len() {
        if u[i] < INF {
            rows.push(a[i].clone());
            b.push(u[i]);
        }
        if l[i] > -INF {
            rows.push(a[i].iter().map(|v| -v).collect());
            b.push(-l[i]);
        }
    }
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let cones = [NonnegativeConeT(rows.len())];
    let t = Instant::now();
    let mut s =
        DefaultSolver::new(&csc(p, true), q, &csc(&rows, false), &b, &cones, settings).unwrap();
    s.solve();
    t.elapsed().as_secs_f64() * 1e6
}

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((p / 100.0) * (v.len() - 1) as f64).round() as usize]
}

/// In-loop solve times (µs), iterations, and Clarabel's times on every 25th QP.
fn run(solver: &str) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let cfg = RunConfig::new("soft-joint", "mpc-linear", "step-sequence")
        .with("controller.solver", solver);
    let mut sim = cfg.build().unwrap();
    let (mut ours, mut iters, mut theirs) = (Vec::new(), Vec::new(), Vec::new());
    let mut k = 0;
    while sim.step() {
        ours.push(sim.trace().solve_time_us[k]);
        iters.push(sim.trace().iterations[k] as f64);
        if k % 25 == 0 {
            let m = MpcLinear::of(sim.controller()).unwrap();
            let e = m.export().unwrap();
            theirs.push(clarabel_us(&e.p, &e.q, &e.a, &e.l, &e.u));
        }
        k += 1;
    }
    (ours, iters, theirs)
}

fn main() {
    println!("linear MPC QP, soft joint, N = 20 at 300 Hz, 50 s step sequence (native)");
    let mut c50 = 0.0;
    for (solver, label) in [
        ("active-set", "dual active set (Goldfarb–Idnani), warm"),
        ("admm", "ADMM + polish, warm"),
    ] {
        let (mut t, mut it, mut cl) = run(solver);
        let n = t.len();
        let (m50, m99, mx) = (
            pct(&mut t.clone(), 50.0),
            pct(&mut t.clone(), 99.0),
            pct(&mut t, 100.0),
        );
        let (i50, i99, imax) = (
            pct(&mut it.clone(), 50.0),
            pct(&mut it.clone(), 99.0),
            pct(&mut it, 100.0),
        );
        c50 = pct(&mut cl, 50.0);
        println!(
            "  {label:<42} {n} solves: median {m50:.1} µs, p99 {m99:.1} µs, max {mx:.1} µs; \
             iterations median {i50:.0}, p99 {i99:.0}, max {imax:.0}; Clarabel/ours (medians) {:.0}×",
            c50 / m50
        );
    }
    println!("  Clarabel (interior point) on every 25th QP: median {c50:.1} µs");
    println!("  budget: control period 3333 µs (a max far above p99 at few iterations is the machine's scheduling)");
}
