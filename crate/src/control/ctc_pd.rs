//! Computed-torque control with fixed PD gains (paper 3 eq. 24 with gains given directly;
//! paper 5's arm). Paper 3's predictive gains are [`super::ctc_predictive`].
//!
//! τ = M(q)(q̈_d + K_d ė + K_p e) + h(q, q̇), e = q_d − q, where M and h (Coriolis, friction,
//! known tip load) come from the controller's nominal model. The model's acceleration is
//! affine in τ, q̈ = a0(x) + B(x) τ with B = M⁻¹, so both are read off the model exactly:
//! a0 = q̈ at τ = 0, B = ∂q̈/∂τ (dual numbers). Then τ = B⁻¹(q̈_cmd − a0).

use super::{per_joint, ControlContext, Controller, Measurement, SolveStats};
use crate::params::{ConfigError, Params};
use crate::plant::{InputJacobian, Plant};
use crate::reference::{RefSample, Reference};
use crate::solve::dense::solve_in_place;

crate::params! {
    /// PD gains of the computed-torque law, per joint (one value = all). The defaults place
    /// both poles of each error loop at −20 rad/s (critically damped).
    pub struct CtcParams {
        /// Proportional gain K_p per joint.
        kp: Vec<f64> = vec![400.0], "1/s²", [0.0, 1e8];
        /// Derivative gain K_d per joint.
        kd: Vec<f64> = vec![40.0], "1/s", [0.0, 1e5];
    }
}

/// The computed-torque law with given per-joint gains; [`Ctc`] and paper 3's predictive
/// gains ([`super::ctc_predictive`]) both drive it.
pub struct CtcLaw {
    model: Box<dyn Plant>,
    kp: Vec<f64>,
    kd: Vec<f64>,
    r: RefSample,
    zero_u: Vec<f64>,
    zero_d: Vec<f64>,
    dx: Vec<f64>,
    jac: InputJacobian,
    bq: Vec<f64>,
    rhs: Vec<f64>,
}

impl CtcLaw {
    /// The law on `model` with gains K_p, K_d (one per joint).
    pub fn new(model: Box<dyn Plant>, kp: Vec<f64>, kd: Vec<f64>) -> Self {
        let info = model.info();
        let n = info.joints.len();
        let (nx, nu, nd) = (info.nx(), info.nu(), info.nd());
        Self {
            kp,
            kd,
            r: RefSample::new(n),
            zero_u: vec![0.0; nu],
            zero_d: vec![0.0; nd],
            dx: vec![0.0; nx],
            jac: InputJacobian::new(info),
            bq: vec![0.0; n * n],
            rhs: vec![0.0; n],
            model,
        }
    }

    /// τ for the measurement and reference (NaN if M is singular there).
    pub fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        r.sample(m.t, &mut self.r);
        let info = self.model.info();
        let n = info.joints.len();
        self.model.f(m.x, &self.zero_u, &self.zero_d, &mut self.dx);
        let b = self
            .jac
            .eval(self.model.as_ref(), m.x, &self.zero_u, &self.zero_d);
        let nx = self.dx.len();
        let (bq, rhs) = (&mut self.bq, &mut self.rhs);
        for (i, j) in info.joints.iter().enumerate() {
            let e = self.r.y[i] - m.x[j.pos];
            let ed = self.r.dy[i] - m.x[j.vel];
            rhs[i] = self.r.ddy[i] + self.kd[i] * ed + self.kp[i] * e - self.dx[j.vel];
            for k in 0..n {
                bq[i * n + k] = b[k * nx + j.vel];
            }
        }
        if solve_in_place(bq, rhs, n) {
            u.copy_from_slice(rhs);
        } else {
            u.fill(f64::NAN); // the runner reports a non-finite command
        }
        SolveStats {
            iterations: 1,
            unsolved: false,
            work: 0.0,
        }
    }
}

pub struct Ctc {
    p: CtcParams,
    law: CtcLaw,
}

impl Controller for Ctc {
    fn reset(&mut self, _x0: &[f64], _u0: &[f64]) {}

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        self.law.compute(m, r, u)
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = CtcParams::from_overrides("controller", o)?;
    let info = ctx.model.info();
    let n = info.joints.len();
    let kp = per_joint("controller.kp", &p.kp, n)?;
    let kd = per_joint("controller.kd", &p.kd, n)?;
    Ok(Box::new(Ctc {
        p,
        law: CtcLaw::new(ctx.model, kp, kd),
    }))
}
