//! The linear MPC's QP at paper 4's size — the soft joint at 300 Hz, horizon 20 (41 variables:
//! 2 inputs × 20 + one slack; input, slew and soft angle rows), over the whole 50 s step
//! sequence — solved by our two solvers and by Clarabel and OSQP, on the same QPs, in one run.
//!
//! 1. In the loop: the controller as it runs (`controller.solver` = `active-set` | `admm`,
//!    warm-started from the previous step's shifted solution). The time is the whole control
//!    step as the runner measures it: building q, l, u from the reference, the warm start,
//!    the solve, the command.
//! 2. Every QP the active-set run posed is recorded (P and A once per change — they stay for
//!    the whole run — and q, l, u per step) and solved again, in order, by each solver alone,
//!    each warm-started from its own previous answer (unshifted: the plain warm start a
//!    general solver offers): the QP solve and nothing else.
//! 3. Cold solves (set-up + solve from scratch) on every 25th QP: Clarabel (interior point,
//!    no warm start) and OSQP.
//!
//! Accuracy beside speed: each answer's objective against the active set's (exact at the
//! vertex, to rounding) and its worst constraint violation. OSQP runs twice: at the accuracy
//! our ADMM uses (ε 1e-6, polished) and at its defaults (ε 1e-3), the setting MPC users
//! usually time it at.
//!
//! Run by `cargo xtask bench` (`cargo run --release -p qp-bench`); OSQP's C sources are built
//! by cmake, which xtask installs. `qp-bench loop` runs only the in-loop active set, for a
//! profiler.

use clarabel::algebra::CscMatrix as ClarabelCsc;
use clarabel::solver::*;
use control_playground::config::RunConfig;
use control_playground::control::mpc_linear::MpcLinear;
use control_playground::solve::qp::active_set::ActiveSetQp;
use control_playground::solve::qp::{QpSettings, QpSolver, QpStatus, INF};
use nalgebra::{DMatrix, DVector};
use web_time::Instant;

/// One recorded QP: its matrices (index into [`Recording::matrices`]) and vectors.
struct Qp {
    mats: usize,
    q: Vec<f64>,
    l: Vec<f64>,
    u: Vec<f64>,
}

struct Recording {
    /// (P, A), a new entry whenever they change.
    matrices: Vec<(DMatrix<f64>, DMatrix<f64>)>,
    qps: Vec<Qp>,
}

fn dense(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn pct(v: &[f64], p: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[((p / 100.0) * (v.len() - 1) as f64).round() as usize]
}

fn us(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e6
}

/// The closed loop with `solver`: in-loop times (µs), iterations, and (when `record`) every QP.
fn in_loop(solver: &str, record: bool) -> (Vec<f64>, Vec<f64>, Recording) {
    let cfg = RunConfig::new("soft-joint", "mpc-linear", "step-sequence")
        .with("controller.solver", solver);
    let mut sim = cfg.build().expect("paper 4's configuration builds");
    let (mut t, mut it) = (Vec::new(), Vec::new());
    let mut rec = Recording {
        matrices: Vec::new(),
        qps: Vec::new(),
    };
    let mut k = 0;
    while sim.step() {
        t.push(sim.trace().solve_time_us[k]);
        it.push(sim.trace().iterations[k] as f64);
        k += 1;
        if !record {
            continue;
        }
        let e = MpcLinear::of(sim.controller())
            .and_then(|m| m.export())
            .expect("mpc-linear exports its QP");
        let (p, a) = (dense(&e.p), dense(&e.a));
        if rec
            .matrices
            .last()
            .is_none_or(|(p0, a0)| *p0 != p || *a0 != a)
        {
            rec.matrices.push((p, a));
        }
        rec.qps.push(Qp {
            mats: rec.matrices.len() - 1,
            q: e.q,
            l: e.l,
            u: e.u,
        });
    }
    (t, it, rec)
}

/// One solver's answers on the recording: times (µs), objectives, worst violation.
#[derive(Default)]
struct Answers {
    t: Vec<f64>,
    obj: Vec<f64>,
    iters: Vec<f64>,
    viol: f64,
    /// Answers the solver did not mark solved (iteration limit, inaccurate).
    unsolved: usize,
    /// Rows held at a bound in each answer (the active set only).
    held: Vec<usize>,
}

impl Answers {
    fn push(&mut self, t: f64, x: &[f64], iters: f64, rec: &Recording, k: usize) {
        let qp = &rec.qps[k];
        let (p, a) = &rec.matrices[qp.mats];
        let x = DVector::from_column_slice(x);
        let q = DVector::from_column_slice(&qp.q);
        self.obj.push(0.5 * x.dot(&(p * &x)) + q.dot(&x));
        let ax = a * &x;
        for i in 0..ax.len() {
            self.viol = self.viol.max(qp.l[i] - ax[i]).max(ax[i] - qp.u[i]);
        }
        self.t.push(t);
        self.iters.push(iters);
    }
}

fn vecs(qp: &Qp) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    (
        DVector::from_column_slice(&qp.q),
        DVector::from_column_slice(&qp.l),
        DVector::from_column_slice(&qp.u),
    )
}

fn ours_active_set(rec: &Recording) -> Answers {
    let mut out = Answers::default();
    let mut solver: Option<(usize, ActiveSetQp)> = None;
    let mut y = None;
    for (k, qp) in rec.qps.iter().enumerate() {
        let (q, l, u) = vecs(qp);
        let t0 = Instant::now();
        if solver.as_ref().is_none_or(|(m, _)| *m != qp.mats) {
            let (p, a) = rec.matrices[qp.mats].clone();
            let s = ActiveSetQp::new(p, q.clone(), a, l.clone(), u.clone(), Default::default());
            solver = Some((qp.mats, s.expect("valid QP")));
            y = None;
        }
        let s = &mut solver.as_mut().unwrap().1;
        s.update_vectors(Some(q), Some(l), Some(u)).unwrap();
        if let Some(y) = &y {
            s.warm_start(y);
        }
        let r = s.solve();
        let t = us(t0);
        out.unsolved += (r.status != QpStatus::Solved) as usize;
        out.push(t, r.x.as_slice(), r.iterations as f64, rec, k);
        out.held.push(r.y.iter().filter(|v| **v != 0.0).count());
        y = Some(r.y);
    }
    out
}

fn ours_admm(rec: &Recording) -> Answers {
    let mut out = Answers::default();
    let mut solver: Option<(usize, QpSolver)> = None;
    let mut xy = None;
    for (k, qp) in rec.qps.iter().enumerate() {
        let (q, l, u) = vecs(qp);
        let t0 = Instant::now();
        if solver.as_ref().is_none_or(|(m, _)| *m != qp.mats) {
            let (p, a) = rec.matrices[qp.mats].clone();
            let s = QpSolver::new(p, q.clone(), a, l.clone(), u.clone(), QpSettings::default());
            solver = Some((qp.mats, s.expect("valid QP")));
            xy = None;
        }
        let s = &mut solver.as_mut().unwrap().1;
        s.update_vectors(Some(q), Some(l), Some(u)).unwrap();
        if let Some((x, y)) = &xy {
            s.warm_start(x, y);
        }
        let r = s.solve();
        let t = us(t0);
        out.unsolved += (r.status != QpStatus::Solved) as usize;
        out.push(t, r.x.as_slice(), r.iterations as f64, rec, k);
        xy = Some((r.x, r.y));
    }
    out
}

/// OSQP's bounds: ours are clamped at ±1e20, OSQP's infinity is 1e30.
fn osqp_bound(v: &[f64]) -> Vec<f64> {
    v.iter()
        .map(|&b| if b.abs() >= INF { b.signum() * 1e30 } else { b })
        .collect()
}

fn osqp_problem(rec: &Recording, k: usize, s: &osqp::Settings) -> osqp::Problem {
    let qp = &rec.qps[k];
    let (p, a) = &rec.matrices[qp.mats];
    let pc =
        osqp::CscMatrix::from_column_iter(p.nrows(), p.ncols(), p.iter().copied()).into_upper_tri();
    let ac = osqp::CscMatrix::from_column_iter(a.nrows(), a.ncols(), a.iter().copied());
    osqp::Problem::new(pc, &qp.q, ac, &osqp_bound(&qp.l), &osqp_bound(&qp.u), s)
        .expect("OSQP sets up the QP")
}

fn osqp_settings(eps: f64, polish: bool) -> osqp::Settings {
    osqp::Settings::default()
        .verbose(false)
        .eps_abs(eps)
        .eps_rel(eps)
        .polish(polish)
}

/// OSQP warm: set up once per matrix pair, then new q, l, u and its own warm start.
fn osqp_warm(rec: &Recording, eps: f64, polish: bool) -> Answers {
    let settings = osqp_settings(eps, polish);
    let mut out = Answers::default();
    let mut solver: Option<(usize, osqp::Problem)> = None;
    for (k, qp) in rec.qps.iter().enumerate() {
        let t0 = Instant::now();
        if solver.as_ref().is_none_or(|(m, _)| *m != qp.mats) {
            solver = Some((qp.mats, osqp_problem(rec, k, &settings)));
        }
        let s = &mut solver.as_mut().unwrap().1;
        s.update_lin_cost(&qp.q);
        s.update_bounds(&osqp_bound(&qp.l), &osqp_bound(&qp.u));
        let st = s.solve();
        let t = us(t0);
        let (x, it) = osqp_answer(&st, &mut out);
        out.push(t, &x, it, rec, k);
    }
    out
}

/// OSQP's x (also when it stopped short of its tolerance: counted) and iterations.
fn osqp_answer(st: &osqp::Status, out: &mut Answers) -> (Vec<f64>, f64) {
    use osqp::Status::*;
    let x = match st {
        Solved(s) => s.x(),
        SolvedInaccurate(s) | MaxIterationsReached(s) | TimeLimitReached(s) => {
            out.unsolved += 1;
            s.x()
        }
        _ => panic!("OSQP found a recorded QP infeasible"),
    };
    (x.to_vec(), st.iter() as f64)
}

/// Cold solves, set-up included, on every `every`-th QP: OSQP and Clarabel.
fn cold(rec: &Recording, every: usize) -> (Answers, Answers, Vec<usize>) {
    let settings = osqp_settings(1e-6, true);
    let (mut o, mut c, mut ks) = (Answers::default(), Answers::default(), Vec::new());
    for k in (0..rec.qps.len()).step_by(every) {
        let t0 = Instant::now();
        let mut prob = osqp_problem(rec, k, &settings);
        let st = prob.solve();
        let t = us(t0);
        let (x, it) = osqp_answer(&st, &mut o);
        o.push(t, &x, it, rec, k);
        let (t, x, it) = clarabel(rec, k);
        c.push(t, &x, it, rec, k);
        ks.push(k);
    }
    (o, c, ks)
}

fn clarabel_csc(m: &DMatrix<f64>, upper: bool) -> ClarabelCsc<f64> {
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if (!upper || i <= j) && m[(i, j)] != 0.0 {
                rowval.push(i);
                nzval.push(m[(i, j)]);
            }
        }
        colptr.push(rowval.len());
    }
    ClarabelCsc::new(m.nrows(), m.ncols(), colptr, rowval, nzval)
}

/// Clarabel on QP k (l ≤ Ax ≤ u as two one-sided cones): µs, x, iterations.
fn clarabel(rec: &Recording, k: usize) -> (f64, Vec<f64>, f64) {
    let qp = &rec.qps[k];
    let (p, a) = &rec.matrices[qp.mats];
    let (mut rows, mut b) = (Vec::new(), Vec::new());
    for i in 0..qp.l.len() {
        if qp.u[i] < INF {
            rows.push(a.row(i).clone_owned());
            b.push(qp.u[i]);
        }
        if qp.l[i] > -INF {
            rows.push(-a.row(i));
            b.push(-qp.l[i]);
        }
    }
    let g = DMatrix::from_rows(&rows);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let cones = [NonnegativeConeT(rows.len())];
    let t0 = Instant::now();
    let mut s = DefaultSolver::new(
        &clarabel_csc(p, true),
        &qp.q,
        &clarabel_csc(&g, false),
        &b,
        &cones,
        settings,
    )
    .unwrap();
    s.solve();
    let t = us(t0);
    (t, s.solution.x.clone(), s.solution.iterations as f64)
}

/// Worst objective gap to the reference (relative to max(1, |f*|)) over the QPs `ks`.
fn gap(a: &Answers, reference: &Answers, ks: &[usize]) -> f64 {
    a.obj
        .iter()
        .zip(ks)
        .map(|(f, &k)| (f - reference.obj[k]).abs() / reference.obj[k].abs().max(1.0))
        .fold(0.0, f64::max)
}

fn line(label: &str, a: &Answers, reference: &Answers, ks: &[usize]) {
    println!(
        "  {label:<46} median {:>7.1} µs, p99 {:>7.1} µs, max {:>8.1} µs; iterations median {:.0}, \
         p99 {:.0}; objective gap ≤ {:.1e}, violation ≤ {:.1e}, not solved {}",
        pct(&a.t, 50.0),
        pct(&a.t, 99.0),
        pct(&a.t, 100.0),
        pct(&a.iters, 50.0),
        pct(&a.iters, 99.0),
        gap(a, reference, ks),
        a.viol.max(0.0),
        a.unsolved,
    );
}

fn main() {
    // `qp-bench loop`: only the in-loop active-set run, ten times — the thing to profile
    // (`perf record -g target/release/qp-bench loop`), with nothing else in the samples.
    if std::env::args().nth(1).as_deref() == Some("loop") {
        let t: Vec<f64> = (0..10)
            .flat_map(|_| in_loop("active-set", false).0)
            .collect();
        println!(
            "in-loop active set, 10 runs: median {:.1} µs, p99 {:.1} µs",
            pct(&t, 50.0),
            pct(&t, 99.0)
        );
        return;
    }
    println!(
        "linear MPC QP, soft joint, N = 20 at 300 Hz, 50 s step sequence (native; goals: our \
         median ≤ 10 µs, p99 ≤ 50 µs)"
    );
    // Timed without recording: copying the QP out between steps would evict the solver's
    // data from the cache and slow the next step. The recording run poses the same QPs (the
    // run is deterministic).
    let (t_as, i_as, _) = in_loop("active-set", false);
    let (t_admm, i_admm, _) = in_loop("admm", false);
    let (_, _, rec) = in_loop("active-set", true);
    let (n, m) = (rec.matrices[0].0.nrows(), rec.matrices[0].1.nrows());
    println!(
        "  {} QPs of {n} variables and {m} rows; P and A changed {} time(s) after the first step",
        rec.qps.len(),
        rec.matrices.len() - 1
    );
    println!("in the loop (the whole control step as the runner times it):");
    for (label, t, it) in [
        ("ours, dual active set, warm (default)", &t_as, &i_as),
        ("ours, ADMM + polish, warm", &t_admm, &i_admm),
    ] {
        let (m50, m99) = (pct(t, 50.0), pct(t, 99.0));
        let goal = if m50 <= 10.0 && m99 <= 50.0 {
            "met"
        } else {
            "NOT met"
        };
        println!(
            "  {label:<46} median {m50:>7.1} µs, p99 {m99:>7.1} µs, max {:>8.1} µs; iterations \
             median {:.0}, p99 {:.0}, max {:.0} (goals: {goal})",
            pct(t, 100.0),
            pct(it, 50.0),
            pct(it, 99.0),
            pct(it, 100.0),
        );
    }
    let all: Vec<usize> = (0..rec.qps.len()).collect();
    let reference = ours_active_set(&rec);
    println!("the same QPs, the solve alone, each solver warm from its own previous answer:");
    line("ours, dual active set", &reference, &reference, &all);
    // Where the time goes: by the size of the active set (paper 4's QPs either hold almost
    // no row or almost every one — a saturated stretch of slew rows).
    for (label, lo, hi) in [("0–5", 0, 5), ("6–29", 6, 29), ("30+", 30, usize::MAX)] {
        let t: Vec<f64> = (0..reference.t.len())
            .filter(|&k| (lo..=hi).contains(&reference.held[k]))
            .map(|k| reference.t[k])
            .collect();
        if !t.is_empty() {
            println!(
                "    with {label:>4} rows held: {:>5} QPs, median {:>5.1} µs, p99 {:>5.1} µs",
                t.len(),
                pct(&t, 50.0),
                pct(&t, 99.0)
            );
        }
    }
    line(
        "ours, ADMM + polish (ε 1e-6)",
        &ours_admm(&rec),
        &reference,
        &all,
    );
    let osqp_fine = osqp_warm(&rec, 1e-6, true);
    line("OSQP 0.6, ε 1e-6, polish", &osqp_fine, &reference, &all);
    line(
        "OSQP 0.6, defaults (ε 1e-3, no polish)",
        &osqp_warm(&rec, 1e-3, false),
        &reference,
        &all,
    );
    let (o, c, ks) = cold(&rec, 25);
    println!("cold, set-up included, every 25th QP ({} QPs):", ks.len());
    line("OSQP 0.6, ε 1e-6, polish", &o, &reference, &ks);
    line("Clarabel 0.11 (interior point)", &c, &reference, &ks);
    println!(
        "  Clarabel / ours (medians, cold vs in-loop): {:.0}×; OSQP warm at ε 1e-6 / ours: {:.1}×",
        pct(&c.t, 50.0) / pct(&t_as, 50.0),
        pct(&osqp_fine.t, 50.0) / pct(&reference.t, 50.0),
    );
    println!("  budget: control period 3333 µs (a max far above p99 at few iterations is the machine's scheduling)");
}
