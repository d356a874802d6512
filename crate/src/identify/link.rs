//! The link's dynamics I θ̈ + K_d θ̇ = τ (eq. 3.5): I and K_d by least squares on a driven
//! response, given the torque model the load-cell rig identified ([`super::torque`]).
//!
//! Experiment (ours; the thesis identifies I and K_d without describing how): about mid-range
//! pressure, the commanded pressures swing antagonistically by ±3 psi in a square wave of
//! 1.4 s period for 7 s (moves of ~±10°, inside the ±15° constant-stiffness band). The angle's
//! rate and acceleration come from a Savitzky–Golay filter (a quadratic fitted over ±50 ms
//! around each sample); with the measured pressures and angle the torque model gives τ, and
//! [θ̈ θ̇ θ] [I K_d ΔK]ᵀ = τ is solved by least squares (ΔK: see [`LinkModel`]).
//!
//! Why not a ring-down: the joint's hysteresis acts like Coulomb friction once its Dahl state
//! saturates (0.05 N·m on the default joint), which stops a small free oscillation within
//! half a cycle, and a pressure step rises too slowly (0.125 s) to make the joint ring. The
//! driven fit reads the hysteresis as a disturbance torque — it biases K_d a little and
//! leaves I nearly untouched.

use super::torque::TorqueModel;
use super::{least_squares, Rig};

/// Identified inertia (kg·m²), damping (N·m·s/rad), and the stiffness the torque model
/// misses at the experiment's pressures (N·m/rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkModel {
    pub inertia: f64,
    pub k_d: f64,
    /// K_s at the operating pressures minus the torque model's K_sm: the load-cell rig fills
    /// one bladder with the other drained (as the thesis does), where a pneumatic joint is
    /// softer than with both bladders at mid-range; left out of the fit, this stiffness
    /// error would be read as inertia (−28 % on the default joint).
    pub stiffness_correction: f64,
}

impl LinkModel {
    /// Natural frequency and damping ratio at stiffness K_s.
    pub fn omega_zeta(&self, k_s: f64) -> (f64, f64) {
        let wn = (k_s / self.inertia).sqrt();
        (wn, self.k_d / (2.0 * (k_s * self.inertia).sqrt()))
    }
}

/// Savitzky–Golay: the quadratic fitted over samples k−m … k+m gives (θ̇, θ̈) at k.
pub fn derivatives(theta: &[f64], h: f64, m: usize) -> Vec<(f64, f64)> {
    let n = theta.len();
    let mf = m as f64;
    // Σ j² and Σ j⁴ over j = −m … m.
    let s2: f64 = (1..=m).map(|j| 2.0 * (j * j) as f64).sum();
    let s4: f64 = (1..=m).map(|j| 2.0 * ((j * j) as f64).powi(2)).sum();
    let n0 = 2.0 * mf + 1.0;
    (0..n)
        .map(|k| {
            if k < m || k + m >= n {
                return (f64::NAN, f64::NAN);
            }
            let (mut a1, mut a0, mut a2) = (0.0, 0.0, 0.0);
            for j in -(m as isize)..=(m as isize) {
                let y = theta[(k as isize + j) as usize];
                let jf = j as f64;
                a0 += y;
                a1 += jf * y;
                a2 += jf * jf * y;
            }
            // Normal equations of y ≈ c0 + c1 j + c2 j² on symmetric j.
            let c1 = a1 / s2;
            let c2 = (n0 * a2 - s2 * a0) / (n0 * s4 - s2 * s2);
            (c1 / h, 2.0 * c2 / (h * h))
        })
        .collect()
}

/// Fit I, K_d from θ, the pressures and the torque model.
pub fn fit(
    theta: &[f64],
    p0: &[f64],
    p1: &[f64],
    h: f64,
    torque: &TorqueModel,
) -> Option<LinkModel> {
    let m = ((0.05 / h).round() as usize).max(2);
    let d = derivatives(theta, h, m);
    let (mut rows, mut y) = (Vec::new(), Vec::new());
    for k in 0..theta.len() {
        let (w, acc) = d[k];
        if !w.is_finite() {
            continue;
        }
        rows.push(vec![acc, w, theta[k]]);
        y.push(torque.torque(theta[k], p0[k], p1[k]));
    }
    let c = least_squares(&rows, &y)?;
    (c[0] > 0.0 && c[1] >= 0.0).then_some(LinkModel {
        inertia: c[0],
        k_d: c[1],
        stiffness_correction: c[2],
    })
}

/// Run the driven experiment on the rig (see the module docs). On valves slower than the
/// design's, the commanded swing grows so that the bladders still swing by about ±3 psi in
/// each 0.7 s half-period (a first-order lag τ reaches tanh(0.35 s / τ) of a square wave's
/// amplitude), within the valves' range.
pub fn identify(rig: &mut Rig, torque: &TorqueModel) -> Option<LinkModel> {
    let (lo, hi) = rig.limits();
    let mid = 0.5 * (lo + hi);
    let reach = |lag: f64| crate::math::tanh(0.35 / lag);
    let gain = reach(super::DESIGN_LAG) / reach(rig.pressure_lag.max(super::DESIGN_LAG));
    let dp = (3.0 * gain).min(0.5 * (hi - lo));
    rig.hold(mid, mid, 2.0 + rig.extra_settle());
    let mut s = Vec::new();
    for i in 0..10 {
        let sgn = if i % 2 == 0 { 1.0 } else { -1.0 };
        s.extend(rig.hold(mid + sgn * dp, mid - sgn * dp, 0.7));
    }
    let th: Vec<f64> = s.iter().map(|x| x.theta).collect();
    let p0: Vec<f64> = s.iter().map(|x| x.p0).collect();
    let p1: Vec<f64> = s.iter().map(|x| x.p1).collect();
    fit(&th, &p0, &p1, rig.h, torque)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::{Noise, Rig};

    #[test]
    fn savitzky_golay_is_exact_on_a_quadratic() {
        let h = 0.01;
        let th: Vec<f64> = (0..50)
            .map(|k| {
                let t = k as f64 * h;
                1.0 + 2.0 * t - 3.0 * t * t
            })
            .collect();
        let d = derivatives(&th, h, 5);
        let t = 20.0 * h;
        assert!(
            (d[20].0 - (2.0 - 6.0 * t)).abs() < 1e-9 && (d[20].1 + 6.0).abs() < 1e-6,
            "{:?}",
            d[20]
        );
    }

    /// The bench as identify_joint runs it: the pressure experiment first, whose lag the
    /// link experiment then allows for.
    fn bench(set: &[(&str, &str)]) -> (TorqueModel, LinkModel) {
        let o: Vec<(String, String)> = set
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        let plant = crate::plant::build("soft-joint", &o).unwrap();
        let mut rig = Rig::new(plant.as_ref(), 1.0 / 300.0, Noise::default(), 5).unwrap();
        let pm = crate::identify::pressure::identify(&mut rig).unwrap();
        rig.pressure_lag = 1.0 / pm.a;
        let tm = crate::identify::torque::identify(&mut rig).unwrap();
        (tm, identify(&mut rig, &tm).unwrap())
    }

    /// On the calibrated joint's slow valves (a = 1.47 /s, a 0.68 s lag) the swing is raised
    /// so that the bladders still swing by ±3 psi; without that (the design's ±3 psi
    /// commanded) the fit read I = 0.017 for 0.050. The hysteresis weighs more against the
    /// slower torque swings: within 15 % and 50 %.
    #[test]
    fn the_bench_finds_the_calibrated_joints_inertia_and_damping() {
        let p = crate::plant::build("soft-joint", &[])
            .unwrap()
            .params_json();
        let (i, kd) = (p["inertia"].as_f64().unwrap(), p["k_d"].as_f64().unwrap());
        let (_, m) = bench(&[]);
        assert!((m.inertia - i).abs() < 0.15 * i, "{m:?} against I = {i}");
        assert!((m.k_d - kd).abs() < 0.5 * kd, "{m:?} against K_d = {kd}");
    }

    #[test]
    fn the_bench_finds_the_plausible_joints_inertia_and_damping() {
        // The joint before calibration: I = 0.025 kg·m², K_d = 0.08 N·m·s/rad, valves of
        // 125 ms; its hysteresis (a disturbance to this linear fit) and the rig's noise move
        // the estimates a little.
        let (tm, m) = bench(&[
            ("a", "8"),
            ("b", "8"),
            ("inertia", "0.025"),
            ("k_d", "0.08"),
        ]);
        assert!((m.inertia - 0.025).abs() < 0.1 * 0.025, "{m:?}");
        assert!((m.k_d - 0.08).abs() < 0.5 * 0.08, "{m:?}");
        // The rig's K_sm (≈ 1.0: the average over its one-bladder fills, the joint's
        // pressure stiffness 0.016 N·m/rad/psi below the reference sum) plus the correction
        // is the joint's stiffness at mid-range pressures, 1.2.
        assert!(
            (tm.k_sm + m.stiffness_correction - 1.2).abs() < 0.1,
            "{tm:?} {m:?}"
        );
    }
}
