//! PID per joint with filtered derivative and back-calculation anti-windup.
//!
//! For output i: e = r − y, v_i = K_p e + I + D, with
//! D the derivative term K_d (ṙ − ẏ) passed through a first-order filter of time constant T_f
//! (the rate comes from the measured joint rate and the reference's exact derivative, so a
//! step gives no derivative kick), and I += T (K_i e + (v_sat − v)/T_t) (back-calculation,
//! Åström & Hägglund). Efforts map to inputs through the plant's allocation,
//! u = u_op + E v, so the same law drives torques, voltages or antagonistic pressures.

use super::{per_joint, ControlContext, Controller, Measurement, SolveStats};
use crate::params::{ConfigError, Params};
use crate::plant::Plant;
use crate::reference::{RefSample, Reference};
use nalgebra::{DMatrix, DVector};

crate::params! {
    /// PID gains per joint (one value = all joints). Units are the plant's effort units
    /// (N·m, V or psi) per rad.
    pub struct PidParams {
        /// Proportional gain per joint.
        kp: Vec<f64> = vec![10.0], "effort/rad", [0.0, 1e7];
        /// Integral gain per joint.
        ki: Vec<f64> = vec![0.0], "effort/(rad·s)", [0.0, 1e8];
        /// Derivative gain per joint.
        kd: Vec<f64> = vec![0.0], "effort·s/rad", [0.0, 1e6];
        /// Derivative filter time constant (0 = unfiltered).
        tf: f64 = 0.002, "s", [0.0, 10.0];
        /// Anti-windup tracking time constant T_t.
        tt: f64 = 0.05, "s", [1e-6, 100.0];
    }
}

/// The per-joint PID law, shared with the Ziegler–Nichols PI.
pub struct PidLoops {
    pub kp: Vec<f64>,
    pub ki: Vec<f64>,
    pub kd: Vec<f64>,
    tf: f64,
    tt: f64,
    period: f64,
    e_map: DMatrix<f64>,
    e_pinv: DMatrix<f64>,
    u_op: DVector<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    vel: Vec<usize>,
    integ: Vec<f64>,
    dterm: Vec<f64>,
    r: RefSample,
    v: DVector<f64>,
    e: Vec<f64>,
    du: DVector<f64>,
    v_sat: DVector<f64>,
}

impl PidLoops {
    pub fn new(
        model: &dyn Plant,
        period: f64,
        kp: Vec<f64>,
        ki: Vec<f64>,
        kd: Vec<f64>,
        tf: f64,
        tt: f64,
    ) -> Self {
        let info = model.info();
        let e_map = model.effort_map();
        let nu = e_map.nrows();
        let e_pinv = crate::solve::dense::pinv(&e_map).unwrap_or_else(|| e_map.transpose());
        let (_, u_op) = model.operating_point();
        let (lo, hi) = model.input_limits();
        let ny = info.ny();
        Self {
            kp,
            ki,
            kd,
            tf,
            tt,
            period,
            e_map,
            e_pinv,
            u_op: DVector::from_vec(u_op),
            lo: lo.to_vec(),
            hi: hi.to_vec(),
            vel: info.joints.iter().map(|j| j.vel).collect(),
            integ: vec![0.0; ny],
            dterm: vec![0.0; ny],
            r: RefSample::new(ny),
            v: DVector::zeros(ny),
            e: vec![0.0; ny],
            du: DVector::zeros(nu),
            v_sat: DVector::zeros(ny),
        }
    }

    pub fn reset(&mut self) {
        self.integ.fill(0.0);
        self.dterm.fill(0.0);
    }

    pub fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) {
        r.sample(m.t, &mut self.r);
        let ts = self.period;
        let ny = self.v.len();
        let e = &mut self.e;
        for i in 0..ny {
            e[i] = self.r.y[i] - m.y[i];
            let rate_err = self.r.dy[i] - m.x[self.vel[i]];
            // Backward-Euler discretisation of K_d s/(T_f s + 1) acting on the rate error.
            let a = self.tf / (self.tf + ts);
            self.dterm[i] = a * self.dterm[i] + (1.0 - a) * self.kd[i] * rate_err;
            self.v[i] = self.kp[i] * e[i] + self.integ[i] + self.dterm[i];
        }
        // u = u_op + E v, saturated; du = u_sat − u_op (buffers, no allocation per step).
        self.du.gemv(1.0, &self.e_map, &self.v, 0.0);
        for j in 0..self.du.len() {
            u[j] = (self.u_op[j] + self.du[j]).clamp(self.lo[j], self.hi[j]);
            self.du[j] = u[j] - self.u_op[j];
        }
        // Effort actually delivered after saturation, for back-calculation.
        self.v_sat.gemv(1.0, &self.e_pinv, &self.du, 0.0);
        for i in 0..ny {
            if self.ki[i] > 0.0 {
                self.integ[i] += ts * (self.ki[i] * e[i] + (self.v_sat[i] - self.v[i]) / self.tt);
            }
        }
    }
}

pub struct Pid {
    p: PidParams,
    loops: PidLoops,
}

impl Controller for Pid {
    fn reset(&mut self, _x0: &[f64], _u0: &[f64]) {
        self.loops.reset();
    }
    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        self.loops.compute(m, r, u);
        SolveStats {
            iterations: 1,
            unsolved: false,
            work: 0.0,
        }
    }
    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = PidParams::from_overrides("controller", o)?;
    let n = ctx.model.info().ny();
    let kp = per_joint("controller.kp", &p.kp, n)?;
    let ki = per_joint("controller.ki", &p.ki, n)?;
    let kd = per_joint("controller.kd", &p.kd, n)?;
    let loops = PidLoops::new(ctx.model.as_ref(), ctx.period, kp, ki, kd, p.tf, p.tt);
    Ok(Box::new(Pid { p, loops }))
}
