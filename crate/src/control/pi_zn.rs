//! PI tuned by Ziegler–Nichols' ultimate-gain procedure (paper 5, eq. 4).
//!
//! For each joint k, on the controller's own nominal model and on the same discrete loop the
//! runner closes (zero-order hold at the control period, RK4 sub-steps, optionally extra
//! samples of delay): apply P-only control v_k = K (r_k − y_k) to a step, the other joints
//! locked (their states reset to the start after every integration step; their reaction
//! torques are not modelled, so joint k moves with its free-joint inertia 1/(M⁻¹)_kk), and fit the growth rate σ of the error's extrema. The experiment is
//! virtual, so the actuator limits are lifted: the oscillation can then be watched at an
//! amplitude where Coulomb friction (whose decrement does not scale with amplitude) is small
//! against the viscous and sampling effects that set K_u — on hardware the step must instead
//! stay small enough not to saturate. The ultimate gain K_u is where σ crosses zero (bisection in log K), T_u twice the
//! mean spacing of successive extrema there. Then K_p = 0.45 K_u, T_i = T_u / 1.2.
//!
//! A continuous double integrator with damping has no finite ultimate gain: K_u exists here
//! only because of the sample-and-hold (and any delay) in the loop — the paper's point. On the
//! direct-drive arm at 1 ms the sampled loop's theory gives K_u ≈ 2 f_v / T = 2.6·10³ and
//! T_u ≈ 0.21 s for joint 1 (paper: 2080 and 0.2 s); the experiment finds about that.

use super::pid::PidLoops;
use super::{ControlContext, Controller, Measurement, SolveStats};
use crate::params::{ConfigError, Params};
use crate::plant::{trim, Plant, PlantInfo};
use crate::sim::integrate::Rk4;
use crate::sim::Reference;

crate::params! {
    /// Settings of the Ziegler–Nichols experiment and the resulting PI.
    pub struct PiZnParams {
        /// Step used in the P-only experiment: large enough that Coulomb friction does not mask
        /// the oscillation, small enough to stay where the model is near-linear.
        test_step: f64 = 0.5, "rad", [1e-6, 2.0];
        /// Length of each P-only experiment.
        test_time: f64 = 4.0, "s", [0.05, 100.0];
        /// Extra samples of computation delay in the experiment loop (0 = sample-and-hold only).
        delay_samples: usize = 0, "", [0, 100];
        /// Fraction of K_u used as K_p (Ziegler–Nichols PI: 0.45).
        kp_fraction: f64 = 0.45, "", [0.0, 1.0];
        /// T_i as a fraction of T_u (Ziegler–Nichols PI: 1/1.2).
        ti_fraction: f64 = 0.8333333333333334, "", [1e-3, 100.0];
        /// Anti-windup tracking time constant T_t.
        tt: f64 = 0.05, "s", [1e-6, 100.0];
    }
}

/// Result of the experiment on one joint.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Ultimate {
    pub ku: f64,
    pub tu: f64,
}

pub fn supports(info: &PlantInfo) -> Result<(), String> {
    if info.id == "triple-pendulum" {
        return Err("the upright pendulum is open-loop unstable and underactuated; a per-joint P-only oscillation experiment is not defined".into());
    }
    Ok(())
}

/// Growth rate σ of the error extrema and mean half-period of one P-only experiment.
fn experiment(
    model: &dyn Plant,
    joint: usize,
    gain: f64,
    p: &PiZnParams,
    period: f64,
    dt: f64,
) -> Result<(f64, Option<f64>), String> {
    let info = model.info();
    // Start at rest at the operating point's outputs, held by the trim input u0.
    let mut y = vec![0.0; info.ny()];
    let (x_op, _) = model.operating_point();
    model.output(&x_op, &mut y);
    let (mut x, u0) = trim(model, &y)?;
    let target = y[joint] + p.test_step;
    let x_start = x.clone();
    let locked: Vec<usize> = (0..info.ny())
        .filter(|&j| j != joint)
        .flat_map(|j| info.joint_states[j].iter().copied())
        .collect();
    let e_map = model.effort_map();
    let n_sub = ((period / dt) - 1e-9).ceil().max(1.0) as usize;
    let h = period / n_sub as f64;
    let steps = (p.test_time / period).ceil() as usize;
    let mut rk = Rk4::new(x.len());
    let d = vec![0.0; info.nd()];
    let mut u = u0.clone();
    let mut history = vec![0.0; p.delay_samples + 1];
    let (mut extrema, mut prev, mut prev2) = (Vec::<(f64, f64)>::new(), f64::NAN, f64::NAN);
    let pos = info.output_states[joint];
    for k in 0..steps {
        let e = target - x[pos];
        // Detect a local extremum of |e| at the previous sample.
        if prev.is_finite() && prev2.is_finite() && ((prev - prev2) * (e - prev) < 0.0) {
            extrema.push(((k - 1) as f64 * period, prev));
        }
        prev2 = prev;
        prev = e;
        history.rotate_right(1);
        history[0] = e;
        let v = gain * history[p.delay_samples];
        for j in 0..u.len() {
            u[j] = u0[j] + e_map[(j, joint)] * v;
        }
        for _ in 0..n_sub {
            rk.step(model, &mut x, &u, &d, h);
            for &i in &locked {
                x[i] = x_start[i];
            }
        }
        if model.check_state(&x).is_some() || x.iter().any(|v| !v.is_finite()) {
            return Ok((f64::INFINITY, None));
        }
    }
    // Ignore the first extremum (the step's own overshoot shape); fit log|e| over the next few.
    let ex: Vec<_> = extrema
        .iter()
        .skip(1)
        .take(12)
        .filter(|(_, v)| v.abs() > 1e-12)
        .copied()
        .collect();
    if ex.len() < 3 {
        return Ok((-1.0, None)); // no sustained oscillation: well damped
    }
    let n = ex.len() as f64;
    let (mt, ml) = (
        ex.iter().map(|e| e.0).sum::<f64>() / n,
        ex.iter().map(|e| crate::math::ln(e.1.abs())).sum::<f64>() / n,
    );
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (t, v) in &ex {
        sxy += (t - mt) * (crate::math::ln(v.abs()) - ml);
        sxx += (t - mt) * (t - mt);
    }
    let half = (ex.last().unwrap().0 - ex[0].0) / (n - 1.0);
    Ok((sxy / sxx, Some(half)))
}

/// Ultimate gain and period of joint `joint` on the discrete loop.
pub fn ultimate(
    model: &dyn Plant,
    joint: usize,
    p: &PiZnParams,
    period: f64,
    dt: f64,
) -> Result<Ultimate, String> {
    let mut lo = 0.0;
    let mut hi = 1.0;
    // Bracket: grow K until the loop oscillates with growing amplitude.
    let mut found = false;
    for _ in 0..60 {
        let (sigma, _) = experiment(model, joint, hi, p, period, dt)?;
        if sigma > 0.0 {
            found = true;
            break;
        }
        lo = hi;
        hi *= 2.0;
    }
    if !found {
        return Err(format!(
            "no ultimate gain up to {hi:.3e}: the loop never became unstable"
        ));
    }
    for _ in 0..40 {
        let mid = if lo > 0.0 { (lo * hi).sqrt() } else { 0.5 * hi };
        if experiment(model, joint, mid, p, period, dt)?.0 > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi / lo.max(1e-300) < 1.0 + 1e-4 {
            break;
        }
    }
    let (_, half) = experiment(model, joint, hi, p, period, dt)?;
    let half = half.ok_or("no oscillation at the ultimate gain")?;
    Ok(Ultimate {
        ku: hi,
        tu: 2.0 * half,
    })
}

pub struct PiZn {
    p: PiZnParams,
    found: Vec<Ultimate>,
    loops: PidLoops,
}

impl Controller for PiZn {
    fn reset(&mut self, _x0: &[f64], _u0: &[f64]) {
        self.loops.reset();
    }
    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        self.loops.compute(m, r, u);
        SolveStats { iterations: 1 }
    }
    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut j = self.p.to_json();
        j.insert(
            "ku".into(),
            self.found.iter().map(|f| f.ku).collect::<Vec<_>>().into(),
        );
        j.insert(
            "tu".into(),
            self.found.iter().map(|f| f.tu).collect::<Vec<_>>().into(),
        );
        j.insert("kp".into(), self.loops.kp.clone().into());
        j.insert("ki".into(), self.loops.ki.clone().into());
        j
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = PiZnParams::from_overrides("controller", o)?;
    let model = ctx.model.as_ref();
    let mut found = Vec::new();
    for j in 0..model.info().ny() {
        let u = ultimate(model, j, &p, ctx.period, ctx.dt).map_err(|e| {
            ConfigError::new(
                "controller",
                format!("Ziegler–Nichols experiment on joint {}: {e}", j + 1),
            )
        })?;
        found.push(u);
    }
    let kp: Vec<f64> = found.iter().map(|f| p.kp_fraction * f.ku).collect();
    let ki: Vec<f64> = found
        .iter()
        .zip(&kp)
        .map(|(f, kp)| kp / (p.ti_fraction * f.tu))
        .collect();
    let n = kp.len();
    let loops = PidLoops::new(model, ctx.period, kp, ki, vec![0.0; n], 0.0, p.tt);
    Ok(Box::new(PiZn { p, found, loops }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant;

    #[test]
    fn ultimate_gain_of_a_sampled_servo_matches_theory() {
        // Direct-drive joint 2 without Coulomb friction is J q̈ + b q̇ = τ. Under P control
        // with a zero-order hold T, the loop's phase reaches −180° where the hold's lag ωT/2
        // equals the plant's phase margin atan(b/(Jω)), i.e. ω² ≈ 2b/(JT), K_u ≈ J ω². Check
        // the experiment against that (first-order in ωT) to 10 %.
        let pl = plant::build(
            "direct-drive",
            &[("fc1".into(), "0".into()), ("fc2".into(), "0".into())],
        )
        .unwrap();
        let p = PiZnParams::default();
        let u = ultimate(pl.as_ref(), 1, &p, 1e-3, 1e-4).unwrap();
        // Joint 2's effective inertia with joint 1 free: p2 − (p2 + p3)²/(p1 + 2p3) at q2 = 0.
        let j = 0.193 - (0.193f64 + 0.242).powi(2) / (3.473 + 2.0 * 0.242);
        let w2 = 2.0 * 0.88 / (j * 1e-3);
        let (ku, tu) = (j * w2, 2.0 * std::f64::consts::PI / w2.sqrt());
        assert!((u.ku / ku - 1.0).abs() < 0.1, "Ku {} vs {ku}", u.ku);
        assert!((u.tu / tu - 1.0).abs() < 0.1, "Tu {} vs {tu}", u.tu);
    }
}
