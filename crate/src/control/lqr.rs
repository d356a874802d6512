//! Discrete LQR about the operating point, with a steady-state target for tracking.
//!
//! The nominal model is linearised at its operating point (exact Jacobians, friction at a
//! moving rate: [`super::design_linearization`]), discretised by
//! zero-order hold at the control period, and K comes from the DARE (solve::riccati).
//! For a reference r the target (x_s, u_s) solves the steady-state equations of the linear
//! model, [[A, B], [C, 0]] [δx; δu] = [0; r − y_op] (minimum-norm), and
//! u = u_s − K (x − x_s). For paper 2's pendulum the target is the upright itself.

use super::{matrix_json, ControlContext, Controller, Measurement, SolveStats, SteadyTarget};
use crate::params::{ConfigError, Params};
use crate::reference::Reference;
use crate::solve::{discretize::zoh, riccati::dlqr};
use nalgebra::{DMatrix, DVector};

crate::params! {
    /// LQR weights: Q diagonal by kind of state, R = r·I.
    pub struct LqrParams {
        /// Weight on joint-angle errors.
        q_pos: f64 = 100.0, "1/rad²", [0.0, 1e12];
        /// Weight on joint-rate errors.
        q_vel: f64 = 1.0, "s²/rad²", [0.0, 1e12];
        /// Weight on the other states (pressures, hysteresis), in their own units.
        q_other: f64 = 1e-4, "", [0.0, 1e12];
        /// Weight on every input.
        r: f64 = 1.0, "1/input²", [1e-12, 1e12];
        /// Joint rate at which friction is linearised (see control::design_linearization);
        /// 0 = at rest, where rounded Coulomb friction looks like huge viscous damping.
        friction_rate: f64 = 0.5, "rad/s", [0.0, 100.0];
    }
}

pub struct Lqr {
    p: LqrParams,
    k: DMatrix<f64>,
    /// The design for `design`: continuous and sampled model, weights, DARE solution.
    design: serde_json::Value,
    target: SteadyTarget,
    // Work buffers (no allocation per step).
    ex: DVector<f64>,
    cmd: DVector<f64>,
}

impl Controller for Lqr {
    fn reset(&mut self, _x0: &[f64], _u0: &[f64]) {}

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        // u = u_s − K (x − x_s), in the preallocated buffers.
        self.target.update(m.t, r);
        self.target.deviation(m.x, &mut self.ex);
        self.cmd.copy_from(&self.target.u_s);
        self.cmd.gemv(-1.0, &self.k, &self.ex, 1.0);
        u.copy_from_slice(self.cmd.as_slice());
        SolveStats {
            iterations: 1,
            unsolved: false,
            work: 0.0,
        }
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut j = self.p.to_json();
        j.insert("K".into(), matrix_json(&self.k));
        j
    }

    fn designer(&self) -> Option<&dyn super::Designer> {
        Some(self)
    }
}

impl super::Designer for Lqr {
    fn design(&self) -> Option<serde_json::Value> {
        Some(self.design.clone())
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = LqrParams::from_overrides("controller", o)?;
    let model = ctx.model.as_ref();
    let info = model.info();
    let (x_op, u_op) = model.operating_point();
    let (a, b) = super::design_linearization(model, p.friction_rate);
    let (ad, bd) = zoh(&a, &b, ctx.period);
    let (nx, nu) = (info.nx(), info.nu());
    let mut q = DMatrix::from_diagonal_element(nx, nx, p.q_other);
    for j in &info.joints {
        q[(j.pos, j.pos)] = p.q_pos;
        q[(j.vel, j.vel)] = p.q_vel;
    }
    let r = DMatrix::from_diagonal_element(nu, nu, p.r);
    let (k, x) = dlqr(&ad, &bd, &q, &r)
        .map_err(|e| ConfigError::new("controller", format!("LQR design failed: {e}")))?;
    let target = SteadyTarget::new(model, &x_op, &u_op, &a, &b)?;
    let design = serde_json::json!({
        "controller": "lqr",
        "form": "discrete: x[k+1] = A x[k] + B u[k] (ZOH of A_continuous, B_continuous at period), u = u_s − K (x − x_s), K = (R + BᵀPB)⁻¹BᵀPA, P the stabilising DARE solution",
        "period": ctx.period,
        "A_continuous": matrix_json(&a),
        "B_continuous": matrix_json(&b),
        "A": matrix_json(&ad),
        "B": matrix_json(&bd),
        "Q": matrix_json(&q),
        "R": matrix_json(&r),
        "K": matrix_json(&k),
        "P": matrix_json(&x),
    });
    Ok(Box::new(Lqr {
        p,
        k,
        design,
        target,
        ex: DVector::zeros(nx),
        cmd: DVector::zeros(nu),
    }))
}
