//! PI tuned by Ziegler–Nichols' ultimate-gain procedure (paper 5, eq. 4).
//!
//! For each joint k, on the controller's own nominal model and on the same discrete loop the
//! runner closes (zero-order hold at the control period, RK4 sub-steps, optionally extra
//! samples of delay): apply P-only control v_k = K (r_k − y_k) to a step with the other joints
//! locked, and fit the growth rate σ of the error's extrema. Locked means braked, as one tunes a
//! joint of an arm on the bench: the other joints' accelerations are held at zero by a
//! constraint torque on them (λ = −S_LL⁻¹ a_L from the free accelerations a and their
//! sensitivity S to a torque on those joints — the joint-torque inputs of an arm, or the
//! joint-torque disturbances of the soft arm), so joint k moves with its own inertia M_kk and
//! feels the locked joints' reaction through the coupling terms. (Earlier versions reset the
//! locked joints' states after each integration step, which left joint k with the free-joint
//! inertia 1/(M⁻¹)_kk — 25 % lighter for the direct-drive arm's joint 2.) The experiment is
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
use crate::plant::integrate::Rk4;
use crate::plant::{trim, Plant, PlantInfo};
use crate::reference::Reference;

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

/// How the other joints are held during one joint's experiment: a torque on each locked
/// joint, through the plant's joint-torque inputs (arms) or its joint-torque disturbances.
#[derive(Clone, Copy, PartialEq)]
enum Channel {
    Inputs,
    Disturbances,
}

struct Lock {
    channel: Option<Channel>,
    /// (velocity state, channel index) of each locked joint.
    joints: Vec<(usize, usize)>,
}

impl Lock {
    fn new(info: &PlantInfo, joint: usize) -> Self {
        let torque = |s: &[crate::plant::Signal]| {
            s.len() == info.joints.len() && s.iter().all(|s| s.unit == "N·m")
        };
        let channel = if torque(&info.inputs) {
            Some(Channel::Inputs)
        } else if torque(&info.disturbances) && info.id != "triple-pendulum" {
            Some(Channel::Disturbances)
        } else {
            None
        };
        let joints = (0..info.joints.len())
            .filter(|&j| j != joint)
            .map(|j| (info.joints[j].vel, j))
            .collect();
        Self { channel, joints }
    }

    /// ẋ with the locked joints' accelerations held at zero by their constraint torques.
    fn f(&self, model: &dyn Plant, x: &[f64], u: &[f64], d: &[f64], dx: &mut [f64]) {
        model.f(x, u, d, dx);
        let Some(ch) = self.channel else { return };
        let n = self.joints.len();
        if n == 0 {
            return;
        }
        // Sensitivity of ẋ to a torque on each locked joint (exact: one dual evaluation each).
        use crate::jet::Jet;
        let dual = |v: &[f64]| v.iter().map(|&a| Jet::constant(a)).collect::<Vec<_>>();
        let (xd, mut ud, mut dd) = (dual(x), dual(u), dual(d));
        let mut out = vec![Jet::constant(0.0); x.len()];
        let mut cols = Vec::with_capacity(n);
        for &(_, c) in &self.joints {
            let w = if ch == Channel::Inputs {
                &mut ud
            } else {
                &mut dd
            };
            w[c].eps[0] = 1.0;
            model.f_jet(&xd, &ud, &dd, &mut out);
            cols.push(out.iter().map(|o| o.eps[0]).collect::<Vec<f64>>());
            let w = if ch == Channel::Inputs {
                &mut ud
            } else {
                &mut dd
            };
            w[c].eps[0] = 0.0;
        }
        let mut s_ll: Vec<f64> = (0..n * n)
            .map(|i| cols[i % n][self.joints[i / n].0])
            .collect();
        let mut rhs: Vec<f64> = self.joints.iter().map(|&(v, _)| -dx[v]).collect();
        if crate::solve::dense::solve_in_place(&mut s_ll, &mut rhs, n) {
            for (col, lambda) in cols.iter().zip(&rhs) {
                for (o, c) in dx.iter_mut().zip(col) {
                    *o += c * lambda;
                }
            }
        }
    }
}

pub fn supports(info: &PlantInfo) -> Result<(), String> {
    if info.id == "triple-pendulum" {
        return Err("the upright pendulum is open-loop unstable and underactuated; a per-joint P-only oscillation experiment is not defined".into());
    }
    Ok(())
}

/// Why a search for K_u gave no result.
#[derive(Debug)]
pub enum SearchError {
    /// Over [`SEARCH_BUDGET`]: valid but too long to run (the field to name is
    /// `controller.test_time`).
    OverBudget(String),
    /// No trim at the start, or no oscillation found.
    Failed(String),
}

impl std::fmt::Display for SearchError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::OverBudget(m) | Self::Failed(m) => f.write_str(m),
        }
    }
}

impl From<String> for SearchError {
    fn from(m: String) -> Self {
        Self::Failed(m)
    }
}

impl From<&str> for SearchError {
    fn from(m: &str) -> Self {
        Self::Failed(m.into())
    }
}

/// Growth rate σ of the error extrema and mean half-period of one P-only experiment.
fn experiment(
    model: &dyn Plant,
    joint: usize,
    gain: f64,
    p: &PiZnParams,
    period: f64,
    dt: f64,
    budget: &mut usize,
    mut record: Option<&mut Vec<f64>>,
) -> Result<(f64, Option<f64>), SearchError> {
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
    let lock = Lock::new(info, joint);
    let e_map = model.effort_map();
    let n_sub = ((period / dt) - 1e-9).ceil().max(1.0) as usize;
    let h = period / n_sub as f64;
    let steps = (p.test_time / period).ceil() as usize;
    let need = steps.saturating_mul(n_sub);
    if need > *budget {
        return Err(SearchError::OverBudget(format!(
            "the experiment is over its work budget: {steps} control steps × {n_sub} \
             integration steps per trial gain, {SEARCH_BUDGET} model steps in all per joint; \
             shorten controller.test_time or lengthen sim.dt"
        )));
    }
    *budget -= need;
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
            rk.step_with(|x, dx| lock.f(model, x, &u, &d, dx), &mut x, h);
            // The locked joints do not move (their accelerations are zero; this removes the
            // rounding, and holds any other state of theirs, such as bladder pressures).
            for &i in &locked {
                x[i] = x_start[i];
            }
        }
        if let Some(r) = record.as_mut() {
            r.push(e);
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

/// Model integration steps the search for one joint's K_u may take (every trial gain). The
/// search runs about 30 trials; at the defaults (4 s at 1 ms, one step per period) it needs
/// ~1.2·10⁵, and the paper's setting with a 10× finer integration 1.2·10⁶. The cap turns a
/// valid but hopeless request (100 s trials at sim.dt = 1 µs: ~10¹⁰ steps, hours) into an
/// error that says why, deterministically (it counts steps, not seconds).
pub const SEARCH_BUDGET: usize = 2_000_000;

/// Ultimate gain and period of joint `joint` on the discrete loop.
pub fn ultimate(
    model: &dyn Plant,
    joint: usize,
    p: &PiZnParams,
    period: f64,
    dt: f64,
) -> Result<Ultimate, SearchError> {
    let mut lo = 0.0;
    let mut hi = 1.0;
    let mut left = SEARCH_BUDGET;
    let budget = &mut left;
    // Bracket: grow K until the loop oscillates with growing amplitude.
    let mut found = false;
    for _ in 0..60 {
        let (sigma, _) = experiment(model, joint, hi, p, period, dt, budget, None)?;
        if sigma > 0.0 {
            found = true;
            break;
        }
        lo = hi;
        hi *= 2.0;
    }
    if !found {
        return Err(
            format!("no ultimate gain up to {hi:.3e}: the loop never became unstable").into(),
        );
    }
    for _ in 0..40 {
        let mid = if lo > 0.0 { (lo * hi).sqrt() } else { 0.5 * hi };
        if experiment(model, joint, mid, p, period, dt, budget, None)?.0 > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi / lo.max(1e-300) < 1.0 + 1e-4 {
            break;
        }
    }
    let (_, half) = experiment(model, joint, hi, p, period, dt, budget, None)?;
    let half = half.ok_or("no oscillation at the ultimate gain")?;
    Ok(Ultimate {
        ku: hi,
        tu: 2.0 * half,
    })
}

/// The error e(t) of joint `joint`'s P-only experiment at gain `gain`, one sample per
/// control period (what the page draws: the sustained oscillation at K_u).
pub fn experiment_trace(
    model: &dyn Plant,
    joint: usize,
    gain: f64,
    p: &PiZnParams,
    period: f64,
    dt: f64,
) -> Result<Vec<f64>, String> {
    let mut e = Vec::new();
    let mut left = SEARCH_BUDGET;
    experiment(model, joint, gain, p, period, dt, &mut left, Some(&mut e))
        .map_err(|e| e.to_string())?;
    Ok(e)
}

pub struct PiZn {
    p: PiZnParams,
    found: Vec<Ultimate>,
    loops: PidLoops,
    /// Per joint: the P-only experiment's error at K_u, thinned for the page's chart.
    zn_test: Vec<serde_json::Value>,
}

impl Controller for PiZn {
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
        let ti: Vec<f64> = self
            .found
            .iter()
            .map(|f| self.p.ti_fraction * f.tu)
            .collect();
        j.insert("ti".into(), ti.into());
        j.insert("zn_test".into(), self.zn_test.clone().into());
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
            let field = match e {
                SearchError::OverBudget(_) => "controller.test_time",
                SearchError::Failed(_) => "controller",
            };
            ConfigError::new(
                field,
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
    // The experiment at K_u, for the chart: about 600 points per joint.
    let mut zn_test = Vec::new();
    for (j, f) in found.iter().enumerate() {
        let e = experiment_trace(model, j, f.ku, &p, ctx.period, ctx.dt)
            .map_err(|m| ConfigError::new("controller", m))?;
        let stride = (e.len() / 600).max(1);
        let (t, v): (Vec<f64>, Vec<f64>) = e
            .iter()
            .enumerate()
            .step_by(stride)
            .map(|(k, &v)| (k as f64 * ctx.period, v))
            .unzip();
        zn_test.push(serde_json::json!({"joint": j, "gain": f.ku, "tu": f.tu, "t": t, "e": v}));
    }
    let loops = PidLoops::new(model, ctx.period, kp, ki, vec![0.0; n], 0.0, p.tt);
    Ok(Box::new(PiZn {
        p,
        found,
        loops,
        zn_test,
    }))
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
        // Joint 2's inertia with joint 1 braked: M22 = p2 (with joint 1 free it would be
        // p2 − (p2 + p3)²/(p1 + 2p3) = 0.145 at q2 = 0, and K_u 25 % lower).
        let j: f64 = 0.193;
        let w2 = 2.0 * 0.88 / (j * 1e-3);
        let (ku, tu) = (j * w2, 2.0 * std::f64::consts::PI / w2.sqrt());
        assert!((u.ku / ku - 1.0).abs() < 0.1, "Ku {} vs {ku}", u.ku);
        assert!((u.tu / tu - 1.0).abs() < 0.1, "Tu {} vs {tu}", u.tu);
    }
}

#[cfg(test)]
mod oscillation_tests {
    use super::*;
    use crate::plant;

    /// At the K_u it finds, the P-only loop oscillates neither growing nor decaying: over ten
    /// periods the swing's amplitude stays within 10 % (each joint of the direct-drive arm,
    /// the other braked).
    #[test]
    fn the_ultimate_gain_gives_a_sustained_oscillation() {
        let pl = plant::build("direct-drive", &[]).unwrap();
        let p = PiZnParams {
            test_time: 4.0,
            ..Default::default()
        };
        for joint in 0..2 {
            let u = ultimate(pl.as_ref(), joint, &p, 1e-3, 1e-3).unwrap();
            let e = experiment_trace(pl.as_ref(), joint, u.ku, &p, 1e-3, 1e-3).unwrap();
            // Peaks of |e| (one per half period), after the step's first swing.
            let peaks: Vec<(usize, f64)> = (1..e.len() - 1)
                .filter(|&k| (e[k] - e[k - 1]) * (e[k + 1] - e[k]) < 0.0)
                .map(|k| (k, e[k].abs()))
                .collect();
            let first = peaks[1];
            let period_steps = (u.tu / 1e-3).round() as usize;
            let last = *peaks
                .iter()
                .filter(|(k, _)| *k >= first.0 + 10 * period_steps)
                .min_by_key(|(k, _)| *k)
                .expect("ten periods recorded");
            let ratio = last.1 / first.1;
            assert!(
                (0.9..1.1).contains(&ratio),
                "joint {joint}: amplitude ×{ratio} over ten periods (K_u {}, T_u {})",
                u.ku,
                u.tu
            );
        }
    }
}
