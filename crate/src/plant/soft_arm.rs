//! Two-joint soft arm, King Louie joints 0 and 1 (paper 4, thesis ch. 5).
//!
//! Each joint is the antagonistic soft actuator of [`super::soft_joint`] (eq. 3.4, 3.14, 3.15,
//! hysteresis). The thesis controls the joints as uncoupled; the simulated arm couples them as
//! a real arm does, which is what the independent-joint models ignore:
//! - rigid two-link inertia in the arm2 form, M(q) = [[p1 + 2p3 cos q1, p2 + p3 cos q1],
//!   [p2 + p3 cos q1, p2]] with p1 = I1 + I2 + m1c1² + m2(l1² + c2²), p2 = I2 + m2c2²,
//!   p3 = m2 l1 c2, and its Coriolis torques;
//! - gravity in a vertical plane, angles from hanging straight down:
//!   G = [(m1c1 + m2l1) g sin q0 + m2c2 g sin(q0 + q1), m2c2 g sin(q0 + q1)].
//!
//! Link values are ours (a light inflatable arm of about 1 kg, see each field).
//! State x = [q0, q1, q̇0, q̇1, P0a, P1a, P0b, P1b, z0, z1] (pressures psig),
//! input u = [P_D0a, P_D1a, P_D0b, P_D1b], disturbance d = [τ_d0, τ_d1].

use super::arm2::Arm2;
use super::soft_joint::SoftActuator;
use super::{
    angle, check_joints, impl_dynamics, impl_torques, rate, sig, Joint, Plant, PlantEntry,
    PlantInfo, Scalar,
};
use crate::params::{check_len, ConfigError, Params};
use nalgebra::DMatrix;

crate::params! {
    /// Parameters of the two-joint soft arm (paper 4 King Louie; values are ours).
    pub struct SoftArmParams {
        /// Upper link mass. Ours: inflatable fabric link with valves.
        m1: f64 = 0.6, "kg", [1e-4, 100.0];
        /// Upper link length.
        l1: f64 = 0.36, "m", [1e-3, 10.0];
        /// Upper link joint-to-centre-of-mass distance.
        c1: f64 = 0.18, "m", [0.0, 10.0];
        /// Upper link inertia about its centre of mass (uniform rod, m l²/12).
        i1: f64 = 0.0065, "kg·m²", [0.0, 10.0];
        /// Forearm mass.
        m2: f64 = 0.4, "kg", [1e-4, 100.0];
        /// Forearm joint-to-centre-of-mass distance.
        c2: f64 = 0.15, "m", [0.0, 10.0];
        /// Forearm inertia about its centre of mass.
        i2: f64 = 0.003, "kg·m²", [0.0, 10.0];
        /// Gravity; 0 leaves only the inertial coupling.
        g: f64 = 9.81, "m/s²", [0.0, 100.0];
        /// Joint damping K_d per joint. Ours: damping ratios near 0.2.
        k_d: Vec<f64> = vec![0.15, 0.05], "N·m·s/rad", [0.0, 100.0];
        /// Base stiffness K_sm per joint (eq. 3.15). Ours: King Louie's joints are larger
        /// than the Grub's.
        k_sm: Vec<f64> = vec![2.0, 1.5], "N·m/rad", [0.0, 100.0];
        /// Torque coefficient β per joint (both bladders, eq. 3.14). Ours: 5 and 3.75 N·m at
        /// 25 psi, enough for (−25°, 60°) against gravity and stiffness.
        beta: Vec<f64> = vec![0.2, 0.15], "N·m/psi", [0.0, 10.0];
        /// Stiffening slope beyond ±15° (eq. 3.15). Ours, as for the Grub.
        stiffening: f64 = 0.02, "N·m/rad per deg", [0.0, 10.0];
        /// Stiffness per psi of total pressure. Ours, as for the Grub.
        k_pressure: f64 = 0.016, "N·m/rad/psi", [0.0, 10.0];
        /// Pressure pole a of eq. (3.4). Ours, as for the Grub.
        a: f64 = 8.0, "1/s", [1e-3, 1e4];
        /// Pressure input gain b of eq. (3.4). Ours.
        b: f64 = 8.0, "1/s", [0.0, 1e4];
        /// Hysteresis stiffness σ. Ours.
        hyst_sigma: f64 = 5.0, "N·m/rad", [1e-6, 1e4];
        /// Hysteresis torque level. Ours.
        hyst_torque: f64 = 0.05, "N·m", [1e-9, 100.0];
        /// Highest commanded pressure (25 psig as the Grub).
        p_max: f64 = 25.0, "psi", [1e-3, 200.0];
    }
}

pub struct SoftArm {
    p: SoftArmParams,
    act: [SoftActuator; 2],
    arm: Arm2,
    info: PlantInfo,
    lo: [f64; 4],
    hi: [f64; 4],
}

impl SoftArm {
    pub fn new(p: SoftArmParams) -> Result<Self, ConfigError> {
        p.validate_fields("plant")?;
        check_len("plant.k_d", &p.k_d, 2)?;
        check_len("plant.k_sm", &p.k_sm, 2)?;
        check_len("plant.beta", &p.beta, 2)?;
        let act = |j: usize| SoftActuator {
            beta0: p.beta[j],
            beta1: p.beta[j],
            k_sm: p.k_sm[j],
            stiffening: p.stiffening,
            k_pressure: p.k_pressure,
            p_ref_sum: p.p_max,
            k_d: p.k_d[j],
            a: p.a,
            b: p.b,
            hyst_sigma: p.hyst_sigma,
            hyst_torque: p.hyst_torque,
        };
        let arm = Arm2 {
            p1: p.i1 + p.i2 + p.m1 * p.c1 * p.c1 + p.m2 * (p.l1 * p.l1 + p.c2 * p.c2),
            p2: p.i2 + p.m2 * p.c2 * p.c2,
            p3: p.m2 * p.l1 * p.c2,
        };
        Ok(Self {
            act: [act(0), act(1)],
            arm,
            info: PlantInfo {
                id: "soft-arm",
                name: "Two-joint soft arm (King Louie joints 0, 1)",
                paper: "Paper 4, ch. 5; eq. (3.4), (3.14), (3.15) per joint",
                states: vec![
                    angle("q0"),
                    angle("q1"),
                    rate("q0_dot"),
                    rate("q1_dot"),
                    sig("P0a", "psi"),
                    sig("P1a", "psi"),
                    sig("P0b", "psi"),
                    sig("P1b", "psi"),
                    sig("z0", "N·m"),
                    sig("z1", "N·m"),
                ],
                inputs: vec![
                    sig("P_D0a", "psi"),
                    sig("P_D1a", "psi"),
                    sig("P_D0b", "psi"),
                    sig("P_D1b", "psi"),
                ],
                outputs: vec![angle("q0"), angle("q1")],
                output_states: vec![0, 1],
                disturbances: vec![sig("tau_d0", "N·m"), sig("tau_d1", "N·m")],
                joints: vec![Joint { pos: 0, vel: 2 }, Joint { pos: 1, vel: 3 }],
                joint_states: vec![vec![0, 2, 4, 5, 8], vec![1, 3, 6, 7, 9]],
                trim_hold: vec![8, 9],
                torques: vec![sig("tau0", "N·m"), sig("tau1", "N·m")],
                time_scales: None,
            },
            lo: [0.0; 4],
            hi: [p.p_max; 4],
            p,
        })
    }

    fn gravity<T: Scalar>(&self, q0: T, q1: T) -> [T; 2] {
        let p = &self.p;
        let g2 = (q0 + q1).sin() * (p.m2 * p.c2 * p.g);
        [q0.sin() * ((p.m1 * p.c1 + p.m2 * p.l1) * p.g) + g2, g2]
    }

    /// Actuator torques: each joint's bladder pair (before damping and hysteresis).
    fn actuator_torques<T: Scalar>(&self, x: &[T], _u: &[T], out: &mut [T]) {
        for j in 0..2 {
            out[j] = self.act[j].torque(x[j], x[4 + 2 * j], x[5 + 2 * j]);
        }
    }

    fn deriv<T: Scalar>(&self, x: &[T], u: &[T], d: &[T], dx: &mut [T]) {
        let g = self.gravity(x[0], x[1]);
        let mut tau = [T::from(0.0); 2];
        for j in 0..2 {
            let a = &self.act[j];
            let (p0, p1, z) = (x[4 + 2 * j], x[5 + 2 * j], x[8 + j]);
            tau[j] = a.torque(x[j], p0, p1) - x[2 + j] * a.k_d - z + d[j] - g[j];
            dx[4 + 2 * j] = a.pressure_rate(p0, u[2 * j]);
            dx[5 + 2 * j] = a.pressure_rate(p1, u[2 * j + 1]);
            dx[8 + j] = a.hysteresis_rate(x[2 + j], z);
        }
        // The elbow angle q1 is the arm2 form's "q2".
        let acc = self.arm.accel(x[1], x[2], x[3], tau);
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = acc[0];
        dx[3] = acc[1];
    }
}

impl Plant for SoftArm {
    impl_dynamics!();
    impl_torques!();
    fn info(&self) -> &PlantInfo {
        &self.info
    }
    fn input_limits(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }
    /// Hanging straight down with every bladder at mid-range pressure.
    fn operating_point(&self) -> (Vec<f64>, Vec<f64>) {
        let mid = 0.5 * self.p.p_max;
        let ps = mid * self.p.b / self.p.a;
        let mut x = vec![0.0; 10];
        x[4..8].fill(ps);
        (x, vec![mid; 4])
    }
    fn check_state(&self, x: &[f64]) -> Option<String> {
        check_joints(&self.info, x, 3.2, 100.0)
    }
    /// Each joint's effort drives its own antagonistic pair.
    fn effort_map(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(4, 2, &[1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, -1.0])
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
}

pub const ENTRY: PlantEntry = PlantEntry {
    id: "soft-arm",
    name: "Two-joint soft arm (King Louie)",
    paper: "Paper 4, ch. 5: King Louie joints 0 and 1",
    specs: SoftArmParams::specs,
    build: |o| {
        Ok(Box::new(SoftArm::new(SoftArmParams::from_overrides(
            "plant", o,
        )?)?))
    },
    defaults: &[
        // iLQG MPC, tracking cost: angle errors dominate, pressures (psi, large numbers) barely
        // weighed; chosen on the thesis's steps.
        ("ilqg-mpc.w_theta", "1000"),
        ("ilqg-mpc.w_rate", "1"),
        ("ilqg-mpc.w_v", "1e-6"),
        // Thesis section 5.3: 300 Hz; joints step from (−5°, 0°) to (−25°, 60°) at 15 s, 30 s.
        ("sim.control_period", "0.0033333333333333335"),
        ("sim.duration", "30"),
        ("multi-step.from", "-0.08726646259971647,0"),
        ("multi-step.to", "-0.4363323129985824,1.0471975511965976"),
        ("multi-step.time", "15"),
        ("step.size", "0.3"),
        ("sine.amplitude", "0.3"),
        ("sine.frequency", "0.2"),
        // Baseline gains tuned on this model.
        ("pid.kp", "10"),
        ("pid.ki", "15"),
        ("pid.kd", "1.0"),
        ("mpc-linear.ki", "2"),
        ("mpc-linear.slew_max", "0.05"),
    ],
    presets: &[],
};

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::super::trim;
    use super::*;

    fn plant() -> SoftArm {
        SoftArm::new(SoftArmParams::default()).unwrap()
    }

    #[test]
    fn equilibrium_jacobian_and_reach() {
        let p = plant();
        assert!(op_residual(&p) < 1e-12);
        let x = [0.3, 0.5, 0.2, -0.4, 14.0, 9.0, 20.0, 3.0, 0.01, -0.02];
        assert!(jacobian_fd_error(&p, &x, &[20.0, 5.0, 10.0, 12.0]) < 1e-5);
        // King Louie's final pose (−25°, 60°) is a reachable steady state.
        let (xs, u) = trim(&p, &[(-25f64).to_radians(), 60f64.to_radians()]).unwrap();
        assert!((xs[1] - 60f64.to_radians()).abs() < 1e-9);
        // A genuine steady state (trim clamps u into range; the derivatives are independent).
        let mut dx = vec![0.0; 10];
        p.f(&xs, &u, &[0.0, 0.0], &mut dx);
        assert!(dx.iter().all(|v| v.abs() < 1e-8), "{dx:?} at u = {u:?}");
    }

    #[test]
    fn joints_are_coupled() {
        // Moving the elbow alone changes the shoulder's acceleration (inertia and gravity).
        let p = plant();
        let (x0, u0) = p.operating_point();
        let mut dx = vec![0.0; 10];
        let mut x = x0.clone();
        x[3] = 0.0;
        x[1] = 0.5;
        p.f(&x, &u0, &[0.0, 0.0], &mut dx);
        assert!(dx[2].abs() > 1e-3, "shoulder sees the elbow: {}", dx[2]);
    }

    /// Spring potential of a soft joint at constant pressures: V(θ) = ∫₀^θ K_s(s) s ds.
    fn spring_potential(a: &SoftActuator, theta: f64, psum: f64) -> f64 {
        let n = 2000;
        let h = theta / n as f64;
        // Simpson's rule on the torque K_s(s) s (P0 = P1 so the bladder torques cancel).
        let f = |s: f64| a.stiffness(s, psum / 2.0, psum / 2.0) * s;
        let mut acc = f(0.0) + f(theta);
        for k in 1..n {
            acc += f(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        acc * h / 3.0
    }

    #[test]
    fn energy_conserved_without_damping_and_decays_with_it() {
        // Damping off and hysteresis negligible; bladders held at equal constant pressures.
        let pr = SoftArmParams {
            k_d: vec![0.0, 0.0],
            hyst_sigma: 1e-6,
            ..Default::default()
        };
        let p = SoftArm::new(pr.clone()).unwrap();
        let (mut x0, u0) = p.operating_point();
        x0[0] = 0.4;
        x0[1] = -0.3;
        x0[2] = 0.5;
        let energy = |x: &[f64]| {
            let ke = p.arm.kinetic_energy(x[1], [x[2], x[3]]);
            let g = -(pr.m1 * pr.c1 + pr.m2 * pr.l1) * pr.g * x[0].cos()
                - pr.m2 * pr.c2 * pr.g * (x[0] + x[1]).cos();
            let psum = x[4] + x[5];
            ke + g
                + spring_potential(&p.act[0], x[0], psum)
                + spring_potential(&p.act[1], x[1], psum)
        };
        let x1 = integrate(&p, &x0, &u0, 3.0, 1e-4);
        let (e0, e1) = (energy(&x0), energy(&x1));
        assert!((e1 - e0).abs() < 1e-6 * e0.abs().max(1.0), "{e0} -> {e1}");
        // With the default damping the same motion loses energy.
        let q = plant();
        let x2 = integrate(&q, &x0, &u0, 3.0, 1e-4);
        assert!(energy(&x2) < e0 - 0.01, "{} vs {e0}", energy(&x2));
    }

    #[test]
    fn length_checked() {
        let e = SoftArm::new(SoftArmParams {
            beta: vec![0.2],
            ..Default::default()
        })
        .err()
        .unwrap();
        assert_eq!(e.field, "plant.beta");
    }
}
