//! Antagonistic pneumatic soft joint, the "Grub" (paper 4, thesis ch. 3).
//!
//! Pressures follow the first-order model Ṗ_i = −a P_i + b P_D,i (eq. 3.4). Joint torque is
//! the torque model τ = β0 P0 − β1 P1 − K_s θ (eq. 3.14) with the stiffening of eq. (3.15),
//! K_s = max(K_sm, K_sm + m(|θ| − 15°)) (rounded off over 1° so it stays differentiable),
//! plus two effects the controller's linear models do not capture, so that they only
//! approximate this "true" joint:
//! - pressure-dependent stiffness k_P (P0 + P1 − P_ref): a pneumatic spring stiffens with
//!   pressure (thesis section 4.3 and its ref. [33]), which is what makes co-contraction change
//!   stiffness;
//! - mild hysteresis, a Dahl friction state z: ż = σ (θ̇ − |θ̇| z / τ_h), torque −z.
//!
//! Link: I θ̈ + K_d θ̇ = τ − z + d (eq. 3.5, gravity negligible as the thesis found).
//! The thesis gives none of I, K_d, K_s, β, a, b; the defaults are ours (see each field):
//! a = b, I and K_d calibrated on Table 4.1's 2-state row (experiment `paper4-calibrate`),
//! the others plausible values; `plant.preset=plausible` restores the values picked before
//! calibration.
//! State x = [θ, θ̇, P0, P1, z], input u = [P_D0, P_D1] (psig), disturbance d = [τ_d].

use super::{
    angle, check_joints, impl_dynamics, impl_torques, rate, sig, Joint, Plant, PlantEntry,
    PlantInfo, Scalar,
};
use crate::params::{ConfigError, Params};
use nalgebra::DMatrix;

/// Actuator and joint constants of one antagonistic soft joint (shared with the two-joint arm).
#[derive(Clone, Copy, Debug)]
pub struct SoftActuator {
    pub beta0: f64,
    pub beta1: f64,
    pub k_sm: f64,
    /// Stiffening per degree beyond 15°, N·m/rad per degree.
    pub stiffening: f64,
    pub k_pressure: f64,
    pub p_ref_sum: f64,
    pub k_d: f64,
    pub a: f64,
    pub b: f64,
    pub hyst_sigma: f64,
    pub hyst_torque: f64,
}

/// max(0, |θ| − 15°) in degrees (eq. 3.15), rounded by a softplus with a 1° corner so that
/// it has a derivative.
pub fn degrees_beyond_15<T: Scalar>(theta: T) -> T {
    let deg = theta.abs() * (180.0 / std::f64::consts::PI);
    ((deg - 15.0).exp() + 1.0).ln()
}

impl SoftActuator {
    /// Joint stiffness K_s(θ, P) of eq. (3.15) plus the pressure term.
    pub fn stiffness<T: Scalar>(&self, theta: T, p0: T, p1: T) -> T {
        (p0 + p1 - self.p_ref_sum) * self.k_pressure
            + degrees_beyond_15(theta) * self.stiffening
            + self.k_sm
    }

    /// Net joint torque from the bladders and the stiffness (eq. 3.14), without hysteresis.
    pub fn torque<T: Scalar>(&self, theta: T, p0: T, p1: T) -> T {
        p0 * self.beta0 - p1 * self.beta1 - self.stiffness(theta, p0, p1) * theta
    }

    /// Dahl hysteresis rate ż.
    pub fn hysteresis_rate<T: Scalar>(&self, w: T, z: T) -> T {
        (w - w.abs() * z / self.hyst_torque) * self.hyst_sigma
    }

    /// Pressure rate of eq. (3.4).
    pub fn pressure_rate<T: Scalar>(&self, p: T, pd: T) -> T {
        pd * self.b - p * self.a
    }
}

crate::params! {
    /// Parameters of the Grub soft joint (paper 4; the thesis gives none, values are ours).
    pub struct SoftJointParams {
        /// Link inertia about the joint. Calibrated (paper4-calibrate, on Table 4.1's 2-state
        /// row); plausible range 0.005–0.1 kg·m² (an inflatable link of 0.2–1 kg and 0.2–0.4 m);
        /// the value picked before calibration (`plant.preset=plausible`) was 0.025.
        inertia: f64 = 0.0666009715850364, "kg·m²", [1e-5, 10.0];
        /// Joint damping K_d. Calibrated with I and a (paper4-calibrate): damping ratio 0.26
        /// at K_sm, underdamped as the thesis's step responses are; plausible range 0.01–0.5
        /// N·m·s/rad; 0.08 before calibration.
        k_d: f64 = 0.1484335151220966, "N·m·s/rad", [0.0, 100.0];
        /// Base stiffness K_sm within ±15° (eq. 3.15). Ours.
        k_sm: f64 = 1.2, "N·m/rad", [0.0, 100.0];
        /// Stiffening slope m of eq. (3.15) beyond ±15°. Ours.
        stiffening: f64 = 0.02, "N·m/rad per deg", [0.0, 10.0];
        /// Stiffness gained per psi of total bladder pressure (pneumatic spring). Ours: small,
        /// ±0.4 N·m/rad over the pressure range.
        k_pressure: f64 = 0.016, "N·m/rad/psi", [0.0, 10.0];
        /// Total pressure at which the stiffness equals K_sm. Ours: both bladders at mid-range.
        p_ref_sum: f64 = 25.0, "psi", [0.0, 200.0];
        /// Torque coefficient β0 of bladder 0 (eq. 3.14). Ours.
        beta0: f64 = 0.09, "N·m/psi", [0.0, 10.0];
        /// Torque coefficient β1 of bladder 1 (eq. 3.14). Ours.
        beta1: f64 = 0.09, "N·m/psi", [0.0, 10.0];
        /// Pressure pole a of eq. (3.4). Calibrated with b = a, I and K_d on Table 4.1's
        /// 2-state row (paper4-calibrate): 1.37 s⁻¹, a 0.73 s pressure lag. Plausible range
        /// 0.5–80 s⁻¹ (lags of 12 ms to 2 s: proportional valves filling bladders of a few
        /// hundred millilitres); 8 s⁻¹ (125 ms) before calibration.
        a: f64 = 1.3669210137800485, "1/s", [1e-3, 1e4];
        /// Pressure input gain b of eq. (3.4); b = a gives unit static gain (calibrated with a).
        b: f64 = 1.3669210137800485, "1/s", [0.0, 1e4];
        /// Hysteresis stiffness σ of the Dahl state. Ours: loop width τ_h/σ ≈ 0.6°.
        hyst_sigma: f64 = 5.0, "N·m/rad", [1e-6, 1e4];
        /// Hysteresis torque level τ_h. Ours: 0.05 N·m, about 2 % of the torque range (mild).
        hyst_torque: f64 = 0.05, "N·m", [1e-9, 100.0];
        /// Lowest commanded pressure (thesis: 0 psig).
        p_min: f64 = 0.0, "psi", [0.0, 200.0];
        /// Highest commanded pressure (thesis: 25 psig).
        p_max: f64 = 25.0, "psi", [0.0, 200.0];
    }
}

impl SoftJointParams {
    pub fn actuator(&self) -> SoftActuator {
        SoftActuator {
            beta0: self.beta0,
            beta1: self.beta1,
            k_sm: self.k_sm,
            stiffening: self.stiffening,
            k_pressure: self.k_pressure,
            p_ref_sum: self.p_ref_sum,
            k_d: self.k_d,
            a: self.a,
            b: self.b,
            hyst_sigma: self.hyst_sigma,
            hyst_torque: self.hyst_torque,
        }
    }
}

pub struct SoftJoint {
    p: SoftJointParams,
    act: SoftActuator,
    info: PlantInfo,
    lo: [f64; 2],
    hi: [f64; 2],
}

impl SoftJoint {
    pub fn new(p: SoftJointParams) -> Result<Self, ConfigError> {
        p.validate_fields("plant")?;
        if p.p_min >= p.p_max {
            return Err(ConfigError::new("plant.p_max", "must exceed p_min"));
        }
        Ok(Self {
            act: p.actuator(),
            info: PlantInfo {
                id: "soft-joint",
                name: "Antagonistic pneumatic soft joint (Grub)",
                paper: "Paper 4, eq. (3.4), (3.5), (3.14), (3.15)",
                states: vec![
                    angle("theta"),
                    rate("theta_dot"),
                    sig("P0", "psi"),
                    sig("P1", "psi"),
                    sig("z", "N·m"),
                ],
                inputs: vec![sig("P_D0", "psi"), sig("P_D1", "psi")],
                outputs: vec![angle("theta")],
                output_states: vec![0],
                disturbances: vec![sig("tau_d", "N·m")],
                joints: vec![Joint { pos: 0, vel: 1 }],
                joint_states: vec![vec![0, 1, 2, 3, 4]],
                trim_hold: vec![4],
                torques: vec![sig("tau", "N·m")],
                time_scales: None,
            },
            lo: [p.p_min; 2],
            hi: [p.p_max; 2],
            p,
        })
    }

    /// Actuator torque: the two bladders' torque at the joint (before damping and hysteresis).
    fn actuator_torques<T: Scalar>(&self, x: &[T], _u: &[T], out: &mut [T]) {
        out[0] = self.act.torque(x[0], x[2], x[3]);
    }

    fn deriv<T: Scalar>(&self, x: &[T], u: &[T], d: &[T], dx: &mut [T]) {
        let a = &self.act;
        let tau = a.torque(x[0], x[2], x[3]) - x[1] * a.k_d - x[4] + d[0];
        dx[0] = x[1];
        dx[1] = tau / self.p.inertia;
        dx[2] = a.pressure_rate(x[2], u[0]);
        dx[3] = a.pressure_rate(x[3], u[1]);
        dx[4] = a.hysteresis_rate(x[1], x[4]);
    }

    pub fn actuator(&self) -> SoftActuator {
        self.act
    }
}

impl Plant for SoftJoint {
    impl_dynamics!();
    impl_torques!();
    fn info(&self) -> &PlantInfo {
        &self.info
    }
    fn input_limits(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }
    /// θ = 0 with both bladders at mid-range pressure.
    fn operating_point(&self) -> (Vec<f64>, Vec<f64>) {
        let mid = 0.5 * (self.p.p_min + self.p.p_max);
        let ps = mid * self.p.b / self.p.a;
        (vec![0.0, 0.0, ps, ps, 0.0], vec![mid, mid])
    }
    fn check_state(&self, x: &[f64]) -> Option<String> {
        check_joints(&self.info, x, 3.0, 100.0)
    }
    /// Antagonistic split: effort v raises P_D0 and lowers P_D1 by the same amount.
    fn effort_map(&self) -> DMatrix<f64> {
        DMatrix::from_column_slice(2, 1, &[1.0, -1.0])
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
}

pub const ENTRY: PlantEntry = PlantEntry {
    id: "soft-joint",
    name: "Pneumatic soft joint (Grub)",
    paper: "Paper 4: impedance / torque / learned models, constrained linear MPC at 300 Hz",
    specs: SoftJointParams::specs,
    build: |o| {
        Ok(Box::new(SoftJoint::new(SoftJointParams::from_overrides(
            "plant", o,
        )?)?))
    },
    defaults: &[
        // Thesis: 300 Hz loop; 30° steps from −60° to 60° every 10 s.
        ("sim.control_period", "0.0033333333333333335"),
        ("step.size", "0.5235987755982988"),
        ("sine.amplitude", "0.5235987755982988"),
        ("sine.frequency", "0.2"),
        // Baseline gains tuned on this model (PID: <1 % mean overshoot on the step sequence).
        ("pid.kp", "10"),
        ("pid.ki", "15"),
        ("pid.kd", "0.8"),
        ("lqr.q_pos", "3000"),
        ("lqr.r", "0.01"),
        // Linear MPC: integral action against model mismatch; slew 0.05 psi per 1/300 s step
        // (15 psi/s, our choice: the thesis names ΔP_max without a value); |θ| ≤ 70°.
        ("mpc-linear.ki", "2"),
        ("mpc-linear.slew_max", "0.05"),
        ("mpc-linear.y_max", "1.2217304763960306"),
    ],
    presets: &[
        super::Preset {
            name: "calibrated",
            doc: "a = b, I and K_d as paper4-calibrate fits them to Table 4.1's 2-state row (the values in this file)",
            set: &[],
        },
        super::Preset {
            name: "plausible",
            doc: "the values picked before calibration: a = b = 8 s⁻¹ (a 125 ms pressure lag), I = 0.025 kg·m², K_d = 0.08 N·m·s/rad",
            set: &[("plant.a", "8"), ("plant.b", "8"), ("plant.inertia", "0.025"), ("plant.k_d", "0.08")],
        },
    ],
};

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::super::{jacobian, trim, Plant};
    use super::*;

    fn plant() -> SoftJoint {
        SoftJoint::new(SoftJointParams::default()).unwrap()
    }

    #[test]
    fn equilibrium_underdamped_and_jacobian() {
        let p = plant();
        assert!(op_residual(&p) < 1e-12);
        let (x, u) = p.operating_point();
        let (a, _) = jacobian(&p, &x, &u, &[0.0]);
        // Mechanical pair is underdamped: complex eigenvalues with damping ratio < 0.5.
        let ev = a.complex_eigenvalues();
        let osc = ev
            .iter()
            .find(|e| e.im.abs() > 1.0)
            .expect("oscillatory mode");
        let zeta = -osc.re / (osc.re * osc.re + osc.im * osc.im).sqrt();
        assert!(zeta > 0.05 && zeta < 0.5, "zeta {zeta}");
        assert!(jacobian_fd_error(&p, &[0.5, 0.3, 14.0, 9.0, 0.01], &[20.0, 5.0]) < 1e-5);
    }

    #[test]
    fn stiffens_beyond_15_degrees_and_reaches_60() {
        let a = plant().actuator();
        let k10 = a.stiffness(10f64.to_radians(), 12.5, 12.5);
        let k40 = a.stiffness(40f64.to_radians(), 12.5, 12.5);
        assert!((k10 - 1.2).abs() < 1e-3, "{k10}");
        assert!((k40 - (1.2 + 0.02 * 25.0)).abs() < 1e-3, "{k40}");
        // ±60° is reachable within 0–25 psig, near the limit.
        let (x, u) = trim(&plant(), &[60f64.to_radians()]).unwrap();
        assert!((x[0] - 60f64.to_radians()).abs() < 1e-9);
        // A genuine steady state of the model (trim clamps u to the limits, so checking the
        // range would check nothing): every derivative vanishes at (x, u).
        let mut dx = [0.0; 5];
        plant().f(&x, &u, &[0.0], &mut dx);
        assert!(dx.iter().all(|v| v.abs() < 1e-8), "{dx:?} at u = {u:?}");
        assert!(trim(&plant(), &[80f64.to_radians()]).is_err());
    }

    #[test]
    fn hysteresis_is_bounded_and_dissipative() {
        let a = plant().actuator();
        // Moving steadily, z saturates at τ_h and opposes motion.
        let (mut z, w, h) = (0.0f64, 1.0f64, 1e-3);
        for _ in 0..5000 {
            z += h * a.hysteresis_rate(w, z);
        }
        assert!((z - 0.05).abs() < 1e-6, "{z}");
        // Energy with inputs held at rest pressures decays (damping and hysteresis dissipate).
        let p = plant();
        let (x0, u0) = p.operating_point();
        let mut x = x0.clone();
        x[1] = 2.0;
        let x1 = integrate(&p, &x, &u0, 5.0, 1e-4);
        assert!(x1[1].abs() < 0.05 && x1[0].abs() < 0.05, "{x1:?}");
    }

    #[test]
    fn energy_conserved_without_damping() {
        // K_d = 0, hysteresis negligible, bladders at equal constant pressure: the joint is a
        // conservative (stiffening) spring, E = ½Iθ̇² + ∫₀^θ K_s(s) s ds.
        let pr = SoftJointParams {
            k_d: 0.0,
            hyst_sigma: 1e-6,
            ..Default::default()
        };
        let p = SoftJoint::new(pr).unwrap();
        let (mut x0, u0) = p.operating_point();
        x0[0] = 0.6; // beyond 15°: the stiffening part of eq. (3.15) is exercised
        let a = p.actuator();
        let v = |th: f64| {
            let n = 2000;
            let h = th / n as f64;
            let f = |s: f64| a.stiffness(s, 12.5, 12.5) * s;
            let mut acc = f(0.0) + f(th);
            for k in 1..n {
                acc += f(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
            }
            acc * h / 3.0
        };
        let inertia = SoftJointParams::default().inertia;
        let energy = |x: &[f64]| 0.5 * inertia * x[1] * x[1] + v(x[0]);
        let x1 = integrate(&p, &x0, &u0, 3.0, 1e-4);
        // The residual hysteresis (σ = 1e-6) still dissipates a few ppm.
        assert!(
            (energy(&x1) - energy(&x0)).abs() < 1e-5 * energy(&x0),
            "{} -> {}",
            energy(&x0),
            energy(&x1)
        );
    }

    #[test]
    fn validation() {
        let e = SoftJointParams::from_overrides("plant", &[("a".into(), "-3".into())]).unwrap_err();
        assert_eq!(e.field, "plant.a");
        let mut p = SoftJointParams::default();
        p.p_min = 30.0;
        assert_eq!(SoftJoint::new(p).err().unwrap().field, "plant.p_max");
    }
}
