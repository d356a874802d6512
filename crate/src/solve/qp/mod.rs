//! The MPC QP: minimise ½ xᵀPx + qᵀx subject to l ≤ Ax ≤ u, dense, as a condensed MPC
//! produces it — the types both solvers share (the result, its status, the export form, the
//! residuals and the set-up checks), the dual active set ([`active_set`], the default) and
//! operator splitting ([`admm`], OSQP's method), and, for the tests, a general conic solver as
//! the oracle ([`oracle`], Clarabel).
//!
//! Why condensed dense rather than a stage-wise Riccati recursion: the linear MPC's matrices
//! are fixed, so the condensed Hessian is factored once and every inner solve is two
//! triangular solves. Measured (`cargo bench --bench kernels`, paper 4's size n = 5, m = 2,
//! N = 20, native): one Riccati sweep ([`super::lq`]) 17 µs, one condensed solve with the
//! cached factor 1.1 µs, building and factoring the condensed Hessian 109 µs. So condensing
//! wins whenever the model stays (both solvers here); a model that changes every step (the
//! MPC's `relinearize`) is where a stage-wise solver would pay off.

pub mod active_set;
pub mod admm;
#[cfg(all(test, not(target_arch = "wasm32")))]
pub(crate) mod oracle;

pub use admm::{QpSettings, QpSolver};

use nalgebra::{DMatrix, DVector};

/// Bounds at or beyond this magnitude count as infinite.
pub const INF: f64 = 1e20;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum QpStatus {
    Solved,
    PrimalInfeasible,
    DualInfeasible,
    IterationLimit,
    /// The active-set method could not go on: its working set was full of dependent rows, or
    /// a held row stayed violated beyond rounding. Not a solution.
    NumericalFailure,
}

/// One step's QP in the CLI's export form (dense, ±1e20 for no bound) and its solution.
#[derive(Clone, Debug, serde::Serialize)]
pub struct QpExport {
    #[serde(rename = "P")]
    pub p: Vec<Vec<f64>>,
    pub q: Vec<f64>,
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    pub l: Vec<f64>,
    pub u: Vec<f64>,
    pub x: Vec<f64>,
    pub objective: f64,
    pub iterations: usize,
    pub status: QpStatus,
    pub prim_res: f64,
    pub dual_res: f64,
}

#[derive(Clone, Debug)]
pub struct QpResult {
    pub x: DVector<f64>,
    /// Constraint multipliers (y > 0 at an upper bound, y < 0 at a lower bound).
    pub y: DVector<f64>,
    pub status: QpStatus,
    pub iterations: usize,
    /// ‖Ax − Π(Ax)‖∞ after the solve (constraint violation; the active set's, when solved,
    /// of A x as it tracks it — [`residuals`] computes it from A and x).
    pub prim_res: f64,
    /// ‖Px + q + Aᵀy‖∞.
    pub dual_res: f64,
    pub objective: f64,
    pub polished: bool,
}

/// The residuals of an answer (x, y) to ½ xᵀPx + qᵀx s.t. l ≤ Ax ≤ u, computed from the
/// problem's own matrices: (‖Ax − Π_[l,u](Ax)‖∞, ‖Px + q + Aᵀy‖∞). What the exports report,
/// independent of how the solver tracked them.
pub fn residuals(
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    a: &DMatrix<f64>,
    l: &DVector<f64>,
    u: &DVector<f64>,
    x: &DVector<f64>,
    y: &DVector<f64>,
) -> (f64, f64) {
    let ax = a * x;
    let prim = (0..ax.len()).fold(0.0f64, |v, i| v.max(ax[i] - u[i]).max(l[i] - ax[i]));
    let g = p * x + q + a.transpose() * y;
    (prim, g.iter().fold(0.0f64, |v, e| v.max(e.abs())))
}

/// Set-up checks both QP solvers share: consistent sizes, finite P, q and A.
pub(crate) fn check_problem(
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    a: &DMatrix<f64>,
    l: &DVector<f64>,
    u: &DVector<f64>,
) -> Result<(), String> {
    let (n, m) = (q.len(), l.len());
    if p.shape() != (n, n) || a.shape() != (m, n) || u.len() != m {
        return Err(format!(
            "inconsistent sizes: P {:?}, q {}, A {:?}, l {}, u {}",
            p.shape(),
            n,
            a.shape(),
            m,
            u.len()
        ));
    }
    if p.iter()
        .chain(q.iter())
        .chain(a.iter())
        .any(|v| !v.is_finite())
    {
        return Err("P, q and A must be finite".into());
    }
    Ok(())
}

/// Replace a solver's (q, l, u) by the given ones, checked: q finite and of the same size, l
/// and u of m rows with l ≤ u and no NaN; bounds beyond ±[`INF`] become ±INF.
pub(crate) fn replace_vectors(
    (dq, dl, du): (&mut DVector<f64>, &mut DVector<f64>, &mut DVector<f64>),
    q: Option<DVector<f64>>,
    l: Option<DVector<f64>>,
    u: Option<DVector<f64>>,
    m: usize,
) -> Result<(), String> {
    if let Some(q) = q {
        if q.len() != dq.len() || q.iter().any(|v| !v.is_finite()) {
            return Err("q: wrong size or not finite".into());
        }
        *dq = q;
    }
    if let Some(l) = l {
        *dl = l.map(|v| v.max(-INF));
    }
    if let Some(u) = u {
        *du = u.map(|v| v.min(INF));
    }
    if dl.len() != m || du.len() != m {
        return Err("l, u: wrong size".into());
    }
    for i in 0..m {
        if dl[i].is_nan() || du[i].is_nan() || dl[i] > du[i] {
            return Err(format!("bounds of row {i}: l = {} > u = {}", dl[i], du[i]));
        }
    }
    Ok(())
}

pub(crate) fn inf_norm(v: &DVector<f64>) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}
