//! Clarabel (interior point, conic form) as the independent reference the QP solvers'
//! tests check against (`solve::qp::admm`, `solve::qp::active_set`, and the MPC controllers' "every
//! QP of a run" tests): test support only, compiled for native tests, never in the library.

use super::{QpResult, INF};
use clarabel::algebra::CscMatrix;
use clarabel::solver::*;
use nalgebra::{DMatrix, DVector};
use rand::Rng;

fn csc(m: &DMatrix<f64>, upper_only: bool) -> CscMatrix<f64> {
    let (r, c) = m.shape();
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for j in 0..c {
        for i in 0..r {
            if (!upper_only || i <= j) && m[(i, j)] != 0.0 {
                rowval.push(i);
                nzval.push(m[(i, j)]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(r, c, colptr, rowval, nzval)
}

/// The acceptance test for a solver's answer: solved, objective within 1e-6
/// (relative) of Clarabel's, constraints met within 1e-7.
pub fn assert_agrees(
    r: &QpResult,
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    a: &DMatrix<f64>,
    l: &DVector<f64>,
    u: &DVector<f64>,
) {
    assert_agrees_tol(r, p, q, a, l, u, 1e-12)
}

/// [`assert_agrees`] with the oracle solved to `tol`.
pub fn assert_agrees_tol(
    r: &QpResult,
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    a: &DMatrix<f64>,
    l: &DVector<f64>,
    u: &DVector<f64>,
    tol: f64,
) {
    let (ok, _, obj) = solve_tol(p, q, a, l, u, tol);
    assert!(ok, "oracle failed");
    assert_eq!(r.status, super::QpStatus::Solved);
    assert!(
        (r.objective - obj).abs() <= 1e-6 * obj.abs().max(1.0),
        "objective {} vs oracle {obj}",
        r.objective
    );
    let ax = a * &r.x;
    for i in 0..ax.len() {
        assert!(
            ax[i] >= l[i] - 1e-7 && ax[i] <= u[i] + 1e-7,
            "row {i}: {} ∉ [{}, {}]",
            ax[i],
            l[i],
            u[i]
        );
    }
}

/// A random QP with P ≻ 0 (P = GGᵀ + 0.1 I), feasible by construction (bounds around
/// A x₀), about a fifth of its bounds infinite.
pub fn random_qp(
    rng: &mut rand_chacha::ChaCha12Rng,
    n: usize,
    m: usize,
) -> (
    DMatrix<f64>,
    DVector<f64>,
    DMatrix<f64>,
    DVector<f64>,
    DVector<f64>,
) {
    let g = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    let p = &g * g.transpose() + DMatrix::identity(n, n) * 0.1;
    let q = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
    let a = DMatrix::from_fn(m, n, |_, _| rng.random_range(-1.0..1.0));
    // Feasible by construction: bounds around A x0.
    let x0 = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
    let ax0 = &a * &x0;
    let l = DVector::from_fn(m, |i, _| {
        if rng.random_bool(0.2) {
            -INF
        } else {
            ax0[i] - rng.random_range(0.0..1.0)
        }
    });
    let u = DVector::from_fn(m, |i, _| {
        if rng.random_bool(0.2) {
            INF
        } else {
            ax0[i] + rng.random_range(0.0..1.0)
        }
    });
    (p, q, a, l, u)
}

/// (status solved?, x, objective).
pub fn solve(
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    a: &DMatrix<f64>,
    l: &DVector<f64>,
    u: &DVector<f64>,
) -> (bool, DVector<f64>, f64) {
    solve_tol(p, q, a, l, u, 1e-12)
}

/// [`solve`] to a given gap and feasibility tolerance (a QP with many nearly parallel
/// active rows, such as an MPC's output bounds at consecutive stages, stalls an interior
/// point short of 1e-12).
pub fn solve_tol(
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    a: &DMatrix<f64>,
    l: &DVector<f64>,
    u: &DVector<f64>,
    tol: f64,
) -> (bool, DVector<f64>, f64) {
    let n = q.len();
    let mut eq_rows = Vec::new();
    let mut ineq_rows: Vec<(Vec<f64>, f64)> = Vec::new();
    for i in 0..l.len() {
        let row: Vec<f64> = (0..n).map(|j| a[(i, j)]).collect();
        if (u[i] - l[i]).abs() <= 1e-12 {
            eq_rows.push((row, u[i]));
            continue;
        }
        if u[i] < INF {
            ineq_rows.push((row.clone(), u[i]));
        }
        if l[i] > -INF {
            ineq_rows.push((row.iter().map(|v| -v).collect(), -l[i]));
        }
    }
    let rows: Vec<&(Vec<f64>, f64)> = eq_rows.iter().chain(ineq_rows.iter()).collect();
    let am = DMatrix::from_fn(rows.len(), n, |i, j| rows[i].0[j]);
    let b: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let mut cones = Vec::new();
    if !eq_rows.is_empty() {
        cones.push(ZeroConeT(eq_rows.len()));
    }
    if !ineq_rows.is_empty() {
        cones.push(NonnegativeConeT(ineq_rows.len()));
    }
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(tol)
        .tol_gap_rel(tol)
        .tol_feas(tol)
        .build()
        .unwrap();
    let mut s = DefaultSolver::new(
        &csc(p, true),
        q.as_slice(),
        &csc(&am, false),
        &b,
        &cones,
        settings,
    )
    .unwrap();
    s.solve();
    let ok = matches!(
        s.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    );
    (
        ok,
        DVector::from_vec(s.solution.x.clone()),
        s.solution.obj_val,
    )
}
