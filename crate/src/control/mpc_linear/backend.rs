//! The two QP solvers behind one interface (only q, l, u change between steps).

use crate::solve::qp::active_set::ActiveSetQp;
use crate::solve::qp::{QpResult, QpSolver};
use nalgebra::DVector;

/// The two solvers behind one interface: only q, l, u change between steps.
pub(super) enum Backend {
    ActiveSet(Box<ActiveSetQp>),
    Admm(Box<QpSolver>),
}

impl Backend {
    pub(super) fn update(
        &mut self,
        q: &DVector<f64>,
        l: &DVector<f64>,
        u: &DVector<f64>,
    ) -> Result<(), String> {
        let v = (Some(q.clone()), Some(l.clone()), Some(u.clone()));
        match self {
            Backend::ActiveSet(s) => s.update_vectors(v.0, v.1, v.2),
            Backend::Admm(s) => s.update_vectors(v.0, v.1, v.2),
        }
    }

    pub(super) fn warm_start(&mut self, x: &DVector<f64>, y: &DVector<f64>) {
        match self {
            Backend::ActiveSet(s) => s.warm_start(y),
            Backend::Admm(s) => s.warm_start(x, y),
        }
    }

    pub(super) fn solve(&mut self) -> QpResult {
        match self {
            Backend::ActiveSet(s) => s.solve(),
            Backend::Admm(s) => s.solve(),
        }
    }
}
