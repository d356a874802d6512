//! PAM + electric motor hybrid forearm (paper 1, eq. 10).
//!
//! T_p Ṗ = −k_vp P + v_p,  I θ̈ = c(θ, θ̇) + τ_p(P, θ) + τ_m(v_m) + d, with
//! c = −m g l_c cos θ − f(θ̇), friction (Makkar et al. 2005)
//! f(θ̇) = γ1(tanh γ2θ̇ − tanh γ3θ̇) + γ4 tanh γ5θ̇ + γ6θ̇,
//! PAM torque τ_p = r F(P, θ) s(P), F = P (f_a − f_b κ), contraction κ = κ0 + r θ / L0, and
//! motor τ_m = k_m v_m. The paper gives none of I, gravity, the force law, k_vp, T_p or k_m;
//! the values below are ours (see each field). θ is measured from the horizontal, positive up;
//! the PAM pulls up against gravity. The wire goes slack below P0: s(P) is a smooth step
//! ½(1 + tanh((P − P0)/w)) instead of a hard switch so that exact Jacobians exist.
//! State x = [θ, θ̇, P] (P in MPa), input u = [v_m, v_p] (V), disturbance d = [τ_d] (N·m).

use super::{
    angle, check_joints, impl_torques, rate, sig, Joint, Plant, PlantEntry, PlantInfo, Scalar,
    TimeScales,
};
use crate::jet::{Jet, JET_DIRS};
use crate::math;
use crate::params::{ConfigError, Params};
use nalgebra::DMatrix;

crate::params! {
    /// Parameters of the hybrid PAM + motor forearm (paper 1; unstated values are ours).
    pub struct HybridPamParams {
        /// Forearm mass. Not in the paper: a 1 kg forearm-sized link.
        m: f64 = 1.0, "kg", [0.0, 100.0];
        /// Distance from the elbow to the centre of mass. Not in the paper.
        lc: f64 = 0.15, "m", [0.0, 2.0];
        /// Inertia about the elbow including the reflected motor. Not in the paper:
        /// m l_c² = 0.0225 plus the link's own and the motor's inertia.
        inertia: f64 = 0.035, "kg·m²", [1e-5, 100.0];
        /// Gravity.
        g: f64 = 9.81, "m/s²", [0.0, 100.0];
        /// PAM moment arm. Not in the paper: a 3 cm pulley.
        r: f64 = 0.03, "m", [1e-4, 1.0];
        /// PAM force per pressure at zero contraction. Not in the paper: typical of a
        /// 20 mm McKibben muscle (about 240 N at 0.6 MPa and 10 % contraction).
        fa: f64 = 400.0, "N/MPa", [0.0, 1e5];
        /// Loss of PAM force per pressure per unit contraction. Not in the paper.
        fb: f64 = 1200.0, "N/MPa", [0.0, 1e6];
        /// PAM contraction at θ = 0. Not in the paper.
        kappa0: f64 = 0.10, "", [0.0, 0.5];
        /// PAM rest length. Not in the paper.
        l0: f64 = 0.25, "m", [1e-3, 10.0];
        /// Pressure below which the wire goes slack (paper 1, eq. 12; value ours).
        p0: f64 = 0.05, "MPa", [0.0, 1.0];
        /// Width of the smooth slack transition. Ours: 5 kPa, narrow against the 0–0.6 MPa range.
        slack_width: f64 = 0.005, "MPa", [1e-6, 0.1];
        /// Voltage-to-pressure gain k_vp in eq. (10). Ours: 5 V gives 0.6 MPa full scale.
        kvp: f64 = 8.333333333333334, "V/MPa", [1e-3, 1e4];
        /// Pressure dynamics constant T_p in eq. (10). Ours: T_p / k_vp = 0.15 s, clearly slower
        /// than the mechanics, the time-scale gap the two-stage method exploits.
        tp: f64 = 1.25, "V·s/MPa", [1e-4, 1e4];
        /// Motor torque constant. Ours: a small motor, ±0.5 N·m at ±5 V, fast.
        km: f64 = 0.1, "N·m/V", [0.0, 100.0];
        /// Friction γ1 (Makkar form). Ours.
        gamma1: f64 = 0.02, "N·m", [0.0, 100.0];
        /// Friction γ2. Ours.
        gamma2: f64 = 100.0, "s/rad", [0.0, 1e5];
        /// Friction γ3. Ours.
        gamma3: f64 = 10.0, "s/rad", [0.0, 1e5];
        /// Friction γ4 (Coulomb level). Ours.
        gamma4: f64 = 0.05, "N·m", [0.0, 100.0];
        /// Friction γ5. Ours.
        gamma5: f64 = 100.0, "s/rad", [0.0, 1e5];
        /// Friction γ6 (viscous). Ours.
        gamma6: f64 = 0.05, "N·m·s/rad", [0.0, 100.0];
        /// Motor voltage limit (paper 1: −5 ≤ v_m ≤ 5 V).
        vm_max: f64 = 5.0, "V", [0.0, 100.0];
        /// PAM valve voltage limit (paper 1: 0 ≤ v_p ≤ 5 V).
        vp_max: f64 = 5.0, "V", [0.0, 100.0];
    }
}

pub struct HybridPam {
    p: HybridPamParams,
    info: PlantInfo,
    lo: [f64; 2],
    hi: [f64; 2],
    /// 1/I, 1/T_p and 1/w: eq. (10) multiplies by them (a division on RK4's dependency chain
    /// takes several times a product's latency, four per evaluation in iLQG's hottest loop).
    inv_inertia: f64,
    inv_tp: f64,
    inv_width: f64,
}

impl HybridPam {
    pub fn new(p: HybridPamParams) -> Result<Self, ConfigError> {
        p.validate_fields("plant")?;
        Ok(Self {
            info: PlantInfo {
                id: "hybrid-pam",
                name: "PAM + motor hybrid forearm",
                paper: "Paper 1, eq. (10)",
                states: vec![angle("theta"), rate("theta_dot"), sig("P", "MPa")],
                inputs: vec![sig("v_m", "V"), sig("v_p", "V")],
                outputs: vec![angle("theta")],
                output_states: vec![0],
                disturbances: vec![sig("tau_d", "N·m")],
                joints: vec![Joint { pos: 0, vel: 1 }],
                joint_states: vec![vec![0, 1, 2]],
                trim_hold: vec![],
                torques: vec![sig("tau_p", "N·m"), sig("tau_m", "N·m")],
                // Paper 1, section 3.2: P is slow (ε = 1/T_p), θ and θ̇ fast; only the motor
                // acts on the fast states directly.
                time_scales: Some(TimeScales {
                    slow_states: vec![2],
                    fast_inputs: vec![0],
                    epsilon: 1.0 / p.tp,
                }),
            },
            lo: [-p.vm_max, 0.0],
            hi: [p.vm_max, p.vp_max],
            inv_inertia: 1.0 / p.inertia,
            inv_tp: 1.0 / p.tp,
            inv_width: 1.0 / p.slack_width,
            p,
        })
    }

    /// PAM torque τ_p(P, θ) with the smooth slack switch.
    pub fn pam_torque<T: Scalar>(&self, pressure: T, theta: T) -> T {
        let p = &self.p;
        let kappa = theta * (p.r / p.l0) + p.kappa0;
        let force = pressure * (-(kappa * p.fb) + p.fa);
        let taut = (((pressure - p.p0) * self.inv_width).tanh() + 1.0) * 0.5;
        force * taut * p.r
    }

    /// Friction f(θ̇), Makkar et al. form.
    pub fn friction<T: Scalar>(&self, w: T) -> T {
        let p = &self.p;
        let t2 = (w * p.gamma2).tanh();
        // γ5 = γ2 by default: one tanh fewer in the iLQG's hottest loop, the same value.
        let t5 = if p.gamma5 == p.gamma2 {
            t2
        } else {
            (w * p.gamma5).tanh()
        };
        (t2 - (w * p.gamma3).tanh()) * p.gamma1 + t5 * p.gamma4 + w * p.gamma6
    }

    /// Actuator torques [τ_p(P, θ), τ_m(v_m)] of eq. (10).
    fn actuator_torques<T: Scalar>(&self, x: &[T], u: &[T], out: &mut [T]) {
        out[0] = self.pam_torque(x[2], x[0]);
        out[1] = u[0] * self.p.km;
    }

    fn deriv<T: Scalar>(&self, x: &[T], u: &[T], d: &[T], dx: &mut [T]) {
        let p = &self.p;
        let grav = x[0].cos() * (-p.m * p.g * p.lc);
        let torque = grav - self.friction(x[1]) + self.pam_torque(x[2], x[0]) + u[0] * p.km + d[0];
        dx[0] = x[1];
        dx[1] = torque * self.inv_inertia;
        dx[2] = (u[1] - x[2] * p.kvp) * self.inv_tp;
    }

    /// [`Self::deriv`] in [`Jet`]s with the chain rule through f written out: f's value by the
    /// very operations of `deriv::<f64>` (the same bits), then each direction's derivative as
    /// ∂f/∂x · ẋ_ε + ∂f/∂u · u_ε from the partials of eq. (10) at that value. iLQG's rollouts
    /// evaluate this four times per RK4 step (paper 1's Fine 4 ms: 200 per pass); the generic
    /// Jet evaluation carried every one of the ~40 operations across all directions, this
    /// carries only the final combination. Checked against the generic evaluation by test.
    fn deriv_jet(&self, x: &[Jet], u: &[Jet], d: &[Jet], dx: &mut [Jet]) {
        let p = &self.p;
        let (th, w, pr, vm, vp, td) = (x[0].re, x[1].re, x[2].re, u[0].re, u[1].re, d[0].re);
        // Values, operation for operation as in `deriv`, `friction` and `pam_torque`.
        let (sin, cos) = math::sincos(th);
        let grav = cos * (-p.m * p.g * p.lc);
        let t2 = math::tanh(w * p.gamma2);
        let t3 = math::tanh(w * p.gamma3);
        let t5 = if p.gamma5 == p.gamma2 {
            t2
        } else {
            math::tanh(w * p.gamma5)
        };
        let fric = (t2 - t3) * p.gamma1 + t5 * p.gamma4 + w * p.gamma6;
        let kappa = th * (p.r / p.l0) + p.kappa0;
        let stiff = -(kappa * p.fb) + p.fa;
        let force = pr * stiff;
        let ts = math::tanh((pr - p.p0) * self.inv_width);
        let taut = (ts + 1.0) * 0.5;
        let torque = grav - fric + force * taut * p.r + vm * p.km + td;
        // Partials of the torque.
        let d_th = -sin * (-p.m * p.g * p.lc) + pr * (-(p.r / p.l0) * p.fb) * taut * p.r;
        let d_w = -((p.gamma2 * (1.0 - t2 * t2) - p.gamma3 * (1.0 - t3 * t3)) * p.gamma1
            + p.gamma5 * (1.0 - t5 * t5) * p.gamma4
            + p.gamma6);
        let d_p = (stiff * taut + force * (0.5 * (1.0 - ts * ts) * self.inv_width)) * p.r;
        let (inv_i, inv_tp) = (self.inv_inertia, self.inv_tp);
        let mut e1 = [0.0; JET_DIRS];
        let mut e2 = [0.0; JET_DIRS];
        for k in 0..JET_DIRS {
            e1[k] = (d_th * x[0].eps[k]
                + d_w * x[1].eps[k]
                + d_p * x[2].eps[k]
                + p.km * u[0].eps[k]
                + d[0].eps[k])
                * inv_i;
            e2[k] = (u[1].eps[k] - p.kvp * x[2].eps[k]) * inv_tp;
        }
        dx[0] = x[1];
        dx[1] = Jet {
            re: torque * inv_i,
            eps: e1,
        };
        dx[2] = Jet {
            re: (vp - pr * p.kvp) * inv_tp,
            eps: e2,
        };
    }

    /// Pressure holding θ at rest against gravity (bisection; τ_p is monotone in P there).
    pub fn holding_pressure(&self, theta: f64) -> f64 {
        let need = self.p.m * self.p.g * self.p.lc * crate::math::cos(theta);
        let (mut lo, mut hi) = (0.0, self.p.vp_max / self.p.kvp);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if self.pam_torque(mid, theta) < need {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

impl Plant for HybridPam {
    fn f(&self, x: &[f64], u: &[f64], d: &[f64], dx: &mut [f64]) {
        self.deriv(x, u, d, dx)
    }
    fn f_jet(&self, x: &[Jet], u: &[Jet], d: &[Jet], dx: &mut [Jet]) {
        self.deriv_jet(x, u, d, dx)
    }
    impl_torques!();
    fn info(&self) -> &PlantInfo {
        &self.info
    }
    fn input_limits(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }
    /// Horizontal forearm at rest, held by the PAM alone.
    fn operating_point(&self) -> (Vec<f64>, Vec<f64>) {
        let pr = self.holding_pressure(0.0);
        (vec![0.0, 0.0, pr], vec![0.0, pr * self.p.kvp])
    }
    fn check_state(&self, x: &[f64]) -> Option<String> {
        if let Some(r) = check_joints(&self.info, x, 3.0, 200.0) {
            return Some(r);
        }
        (x[2] < -0.1 || x[2] > 10.0)
            .then(|| format!("P = {:.3} MPa is outside the physical range", x[2]))
    }
    /// Per-joint loops drive both actuators with the same effort in volts: the motor answers
    /// fast, the PAM carries the load.
    fn effort_map(&self) -> DMatrix<f64> {
        DMatrix::from_column_slice(2, 1, &[1.0, 1.0])
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
}

pub const ENTRY: PlantEntry = PlantEntry {
    id: "hybrid-pam",
    name: "PAM + motor hybrid forearm",
    paper: "Paper 1: iLQG MPC, fine / coarse / two-stage (singular perturbation)",
    specs: HybridPamParams::specs,
    build: |o| {
        Ok(Box::new(HybridPam::new(HybridPamParams::from_overrides(
            "plant", o,
        )?)?))
    },
    defaults: &[
        // Paper 1: 4 ms control period; ±30° sinusoids at 0.25 / 0.5 / 1 Hz over 10 s.
        ("sim.control_period", "0.004"),
        ("sine.amplitude", "0.5235987755982988"),
        ("sine.frequency", "0.5"),
        ("step.size", "0.5235987755982988"),
        // PID gains tuned on this model: ~2° RMS on the 0.5 Hz ±30° sine.
        ("pid.kp", "5"),
        ("pid.ki", "8"),
        ("pid.kd", "1.2"),
        // Paper 1's own cost, eq. (12), and its best standard strategy (Coarse 20 ms).
        ("ilqg-mpc.cost", "paper1"),
        ("ilqg-mpc.strategy", "coarse-20ms"),
        ("two-stage-mpc.cost", "paper1"),
    ],
    presets: &[],
};

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::*;

    fn plant() -> HybridPam {
        HybridPam::new(HybridPamParams::default()).unwrap()
    }

    #[test]
    fn holds_horizontal_and_pam_dominates() {
        let p = plant();
        assert!(op_residual(&p) < 1e-9);
        let (x, u) = p.operating_point();
        assert!(x[2] > 0.1 && x[2] < 0.3, "holding pressure {}", x[2]);
        assert!(u[1] > 0.0 && u[1] < 5.0);
        // Full pressure gives several times the gravity torque; the motor only ±0.5 N·m.
        assert!(p.pam_torque(0.6, 0.0) > 3.0 * 1.0 * 9.81 * 0.15);
        assert!(p.pam_torque(0.01f64, 0.0).abs() < 1e-3, "slack below P0");
    }

    #[test]
    fn pressure_slower_than_mechanics() {
        let p = plant();
        let tau_p = p.p.tp / p.p.kvp;
        // The motor reaches its torque instantly; the PAM needs T_p/k_vp = 0.15 s.
        assert!((tau_p - 0.15).abs() < 1e-12);
        // Step response of pressure reaches 63 % at T_p/k_vp.
        let x1 = integrate(&p, &[0.0, 0.0, 0.0], &[0.0, 5.0], tau_p, 1e-4);
        assert!((x1[2] / 0.6 - (1.0 - (-1.0f64).exp())).abs() < 1e-6);
    }

    #[test]
    fn jacobian_exact() {
        let p = plant();
        assert!(jacobian_fd_error(&p, &[0.3, 0.4, 0.2], &[1.0, 2.0]) < 1e-6);
        assert!(jacobian_fd_error(&p, &[-0.2, -1.0, 0.052], &[-1.0, 0.5]) < 1e-5);
    }

    /// The hand-differentiated Jet model against the generic one (`deriv` in Jets): the same
    /// value bit for bit (iLQG requires the Jet rollout to be the f64 one), the same
    /// derivatives to rounding — across the slack switch and the friction's corner, with
    /// γ5 ≠ γ2 too, and every direction seeded.
    #[test]
    fn the_hand_differentiated_jet_model_is_the_generic_one() {
        use rand::{Rng, SeedableRng};
        use rand_chacha::ChaCha12Rng;
        let mut rng = ChaCha12Rng::seed_from_u64(9);
        let mut other = HybridPamParams::default();
        other.gamma5 = 60.0;
        other.kappa0 = 0.05;
        for p in [plant(), HybridPam::new(other).unwrap()] {
            for k in 0..2000 {
                let xv = [
                    rng.random_range(-1.5..1.5),
                    rng.random_range(-3.0..3.0) * if k % 3 == 0 { 0.01 } else { 1.0 },
                    rng.random_range(0.0..0.6) * if k % 3 == 1 { 0.15 } else { 1.0 },
                ];
                let uv = [rng.random_range(-5.0..5.0), rng.random_range(0.0..5.0)];
                let dv = [rng.random_range(-0.5..0.5)];
                let mut seed = |v: &[f64], first: usize| -> Vec<Jet> {
                    v.iter()
                        .enumerate()
                        .map(|(i, &re)| {
                            let mut j = Jet::constant(re);
                            for e in j.eps.iter_mut() {
                                *e = rng.random_range(-1.0..1.0);
                            }
                            j.eps[(first + i) % JET_DIRS] += 1.0;
                            j
                        })
                        .collect()
                };
                let (x, u, d) = (seed(&xv, 0), seed(&uv, 3), seed(&dv, 5));
                let (mut mine, mut generic) = ([Jet::constant(0.0); 3], [Jet::constant(0.0); 3]);
                p.deriv_jet(&x, &u, &d, &mut mine);
                p.deriv(&x, &u, &d, &mut generic);
                let mut f = [0.0; 3];
                p.f(&xv, &uv, &dv, &mut f);
                for i in 0..3 {
                    assert_eq!(mine[i].re.to_bits(), f[i].to_bits(), "value {i} at {xv:?}");
                    assert_eq!(generic[i].re.to_bits(), f[i].to_bits());
                    for e in 0..JET_DIRS {
                        let (a, b) = (mine[i].eps[e], generic[i].eps[e]);
                        let scale =
                            1.0 + generic[i].eps.iter().map(|v| v.abs()).fold(0.0, f64::max);
                        assert!(
                            (a - b).abs() <= 1e-12 * scale,
                            "d f{i} dir {e} at {xv:?}: {a} vs {b}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn energy_falls_with_friction_and_is_kept_without() {
        let mut pr = HybridPamParams::default();
        for g in [&mut pr.gamma1, &mut pr.gamma4, &mut pr.gamma6] {
            *g = 0.0;
        }
        let p = HybridPam::new(pr).unwrap();
        // Inputs off, P = 0 (slack): a pendulum under gravity alone.
        let energy = |x: &[f64]| 0.5 * 0.035 * x[1] * x[1] + 1.0 * 9.81 * 0.15 * x[0].sin();
        let x0 = [0.5, 0.0, 0.0];
        let x1 = integrate(&p, &x0, &[0.0, 0.0], 3.0, 1e-4);
        assert!(
            (energy(&x1) - energy(&x0)).abs() < 1e-8,
            "{} {}",
            energy(&x0),
            energy(&x1)
        );
        let q = plant();
        let x2 = integrate(&q, &x0, &[0.0, 0.0], 3.0, 1e-4);
        assert!(energy(&x2) < energy(&x0) - 0.1);
    }
}
