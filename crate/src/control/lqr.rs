//! Discrete LQR about the operating point, with a steady-state target for tracking.
//!
//! The nominal model is linearised at its operating point (exact Jacobians, friction at a
//! moving rate: [`super::design_linearization`]), discretised by
//! zero-order hold at the control period, and K comes from the DARE (solve::riccati).
//! For a reference r the target (x_s, u_s) solves the steady-state equations of the linear
//! model, [[A, B], [C, 0]] [δx; δu] = [0; r − y_op] (minimum-norm), and
//! u = u_s − K (x − x_s). For paper 2's pendulum the target is the upright itself.

use super::{ControlContext, Controller, Measurement, SolveStats};
use crate::params::{ConfigError, Params};
use crate::plant::output_matrix;
use crate::sim::{RefSample, Reference};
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
    /// Maps r − y_op to [δx; δu].
    target: DMatrix<f64>,
    x_op: DVector<f64>,
    u_op: DVector<f64>,
    y_op: DVector<f64>,
    nx: usize,
    r: RefSample,
    // Work buffers (no allocation per step).
    dr: DVector<f64>,
    s: DVector<f64>,
    ex: DVector<f64>,
    cmd: DVector<f64>,
}

impl Controller for Lqr {
    fn reset(&mut self, _x0: &[f64], _u0: &[f64]) {}

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        // u = u_op + δu_s − K (x − x_op − δx_s), in the preallocated buffers.
        r.sample(m.t, &mut self.r);
        for i in 0..self.dr.len() {
            self.dr[i] = self.r.y[i] - self.y_op[i];
        }
        self.s.gemv(1.0, &self.target, &self.dr, 0.0);
        let nx = self.nx;
        for i in 0..nx {
            self.ex[i] = m.x[i] - self.x_op[i] - self.s[i];
        }
        self.cmd.copy_from(&self.u_op);
        self.cmd += self.s.rows(nx, self.u_op.len());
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
        let rows: Vec<Vec<f64>> = (0..self.k.nrows())
            .map(|i| self.k.row(i).iter().copied().collect())
            .collect();
        j.insert("K".into(), serde_json::json!(rows));
        j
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
    let (k, _) = dlqr(&ad, &bd, &q, &r)
        .map_err(|e| ConfigError::new("controller", format!("LQR design failed: {e}")))?;
    let c = output_matrix(info);
    let ny = info.ny();
    let mut sys = DMatrix::zeros(nx + ny, nx + nu);
    sys.view_mut((0, 0), (nx, nx)).copy_from(&a);
    sys.view_mut((0, nx), (nx, nu)).copy_from(&b);
    sys.view_mut((nx, 0), (ny, nx)).copy_from(&c);
    let pinv = crate::solve::dense::pinv(&sys).ok_or_else(|| {
        ConfigError::new("controller", "steady-state target equations are singular")
    })?;
    let target = pinv.columns(nx, ny).into_owned();
    let mut y_op = vec![0.0; ny];
    model.output(&x_op, &mut y_op);
    Ok(Box::new(Lqr {
        p,
        k,
        target,
        x_op: DVector::from_vec(x_op),
        u_op: DVector::from_vec(u_op),
        y_op: DVector::from_vec(y_op),
        nx,
        r: RefSample::new(ny),
        dr: DVector::zeros(ny),
        s: DVector::zeros(nx + nu),
        ex: DVector::zeros(nx),
        cmd: DVector::zeros(nu),
    }))
}
