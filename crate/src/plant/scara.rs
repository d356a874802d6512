//! 2-DoF SCARA arm with a tip force (paper 3, eq. 2 and 5–7, Table 1).
//!
//! Horizontal plane, so no gravity: M(θ) θ̈ + C(θ, θ̇) = τ + J(θ)ᵀ F, with
//! α = I1 + I2 + m1 c1² + m2 (L1² + c2²), β = m2 L1 c2, δ = I2 + m2 c2² (eq. 5).
//! The paper's virtual-work derivation of the tip-force torques (eq. 8–12) is garbled; the
//! torques of a tip force F are J(θ)ᵀ F. For F perpendicular to link 2 (magnitude F_n, along
//! n = (−sin(θ1+θ2), cos(θ1+θ2))) that is τ = F_n (L1 cos θ2 + L2, L2).
//! State x = [θ1, θ2, θ̇1, θ̇2], input u = [τ1, τ2], disturbance d = [F_x, F_y] (world frame,
//! added to the configured perpendicular tip force).

use super::arm2::Arm2;
use super::{
    angle, check_joints, impl_dynamics, impl_torques, rate, sig, Joint, Plant, PlantEntry,
    PlantInfo, Scalar,
};
use crate::params::{ConfigError, Params};
use nalgebra::DMatrix;
use num_dual::Dual2_64;

crate::params! {
    /// Parameters of the SCARA arm (paper 3, Table 1).
    pub struct ScaraParams {
        /// Length of link 1 (Table 1).
        l1: f64 = 0.390, "m", [1e-3, 10.0];
        /// Length of link 2 (Table 1).
        l2: f64 = 0.156, "m", [1e-3, 10.0];
        /// Joint-1-to-centre-of-mass distance of link 1 (Table 1).
        c1: f64 = 0.195, "m", [0.0, 10.0];
        /// Joint-2-to-centre-of-mass distance of link 2 (Table 1).
        c2: f64 = 0.078, "m", [0.0, 10.0];
        /// Mass of link 1 (Table 1).
        m1: f64 = 3.3, "kg", [1e-4, 1e3];
        /// Mass of link 2 (Table 1).
        m2: f64 = 0.3, "kg", [1e-4, 1e3];
        /// Inertia of link 1 about its centre of mass (Table 1).
        i1: f64 = 0.1255, "kg·m²", [0.0, 1e3];
        /// Inertia of link 2 about its centre of mass (Table 1).
        i2: f64 = 0.00183, "kg·m²", [0.0, 1e3];
        /// Tip force perpendicular to link 2 (paper 3's load case; 0 switches it off).
        tip_force: f64 = 1.0, "N", [-1e3, 1e3];
        /// Viscous joint friction. Paper 3 models none; a small value (not in the paper) keeps
        /// free motion from drifting forever. 0 reproduces the paper.
        friction: f64 = 0.0, "N·m·s/rad", [0.0, 1e3];
        /// Torque limit of both joints. Not in the paper: 20 N·m is far above what the line
        /// task needs (a few N·m) and bounds runaway loops.
        tau_max: f64 = 20.0, "N·m", [1e-3, 1e5];
    }
}

pub struct Scara {
    p: ScaraParams,
    arm: Arm2,
    info: PlantInfo,
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Scara {
    pub fn new(p: ScaraParams) -> Result<Self, ConfigError> {
        p.validate_fields("plant")?;
        let alpha = p.i1 + p.i2 + p.m1 * p.c1 * p.c1 + p.m2 * (p.l1 * p.l1 + p.c2 * p.c2);
        let beta = p.m2 * p.l1 * p.c2;
        let delta = p.i2 + p.m2 * p.c2 * p.c2;
        Ok(Self {
            arm: Arm2 {
                p1: alpha,
                p2: delta,
                p3: beta,
            },
            info: PlantInfo {
                id: "scara",
                name: "SCARA 2-DoF arm",
                paper: "Paper 3, eq. (2), (5)–(7), Table 1",
                states: vec![
                    angle("theta1"),
                    angle("theta2"),
                    rate("theta1_dot"),
                    rate("theta2_dot"),
                ],
                inputs: vec![sig("tau1", "N·m"), sig("tau2", "N·m")],
                outputs: vec![angle("theta1"), angle("theta2")],
                output_states: vec![0, 1],
                disturbances: vec![sig("Fx", "N"), sig("Fy", "N")],
                joints: vec![Joint { pos: 0, vel: 2 }, Joint { pos: 1, vel: 3 }],
                joint_states: vec![vec![0, 2], vec![1, 3]],
                trim_hold: vec![],
                torques: vec![sig("tau1", "N·m"), sig("tau2", "N·m")],
                time_scales: None,
            },
            lo: [-p.tau_max; 2],
            hi: [p.tau_max; 2],
            p,
        })
    }

    /// α, β, δ of eq. (5) as the shared arm constants.
    pub fn arm(&self) -> Arm2 {
        self.arm
    }

    /// Joint torques J(θ)ᵀ F of the tip force: the perpendicular load plus (F_x, F_y).
    pub fn tip_torques<T: Scalar>(&self, q1: T, q2: T, fx: T, fy: T) -> [T; 2] {
        let (l1, l2) = (self.p.l1, self.p.l2);
        let (s1, c1) = (q1.sin(), q1.cos());
        let (s12, c12) = ((q1 + q2).sin(), (q1 + q2).cos());
        // Jacobian of (x, y) = (L1 c1 + L2 c12, L1 s1 + L2 s12).
        let j11 = -(s1 * l1 + s12 * l2);
        let j12 = -(s12 * l2);
        let j21 = c1 * l1 + c12 * l2;
        let j22 = c12 * l2;
        let fn_ = self.p.tip_force;
        let (fxt, fyt) = (fx - s12 * fn_, fy + c12 * fn_);
        [j11 * fxt + j21 * fyt, j12 * fxt + j22 * fyt]
    }

    /// Actuator torques: the inputs are the torques.
    fn actuator_torques<T: Scalar>(&self, _x: &[T], u: &[T], out: &mut [T]) {
        out.copy_from_slice(&u[..out.len()]);
    }

    fn deriv<T: Scalar>(&self, x: &[T], u: &[T], d: &[T], dx: &mut [T]) {
        let tf = self.tip_torques(x[0], x[1], d[0], d[1]);
        let tau = [
            u[0] + tf[0] - x[2] * self.p.friction,
            u[1] + tf[1] - x[3] * self.p.friction,
        ];
        let a = self.arm.accel(x[1], x[2], x[3], tau);
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = a[0];
        dx[3] = a[1];
    }

    /// Inverse kinematics, eq. (2) (elbow with θ2 ≥ 0), generic so references get exact
    /// time derivatives.
    pub fn ik<T: Scalar>(&self, x: T, y: T) -> Result<[T; 2], String> {
        let (l1, l2) = (self.p.l1, self.p.l2);
        let c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if c2.re() > 1.0 || c2.re() < -1.0 {
            return Err(format!(
                "tip position ({:.3}, {:.3}) m is out of reach",
                x.re(),
                y.re()
            ));
        }
        let q2 = c2.acos();
        let s2 = q2.sin();
        let k1 = c2 * l2 + l1;
        let q1 = (y * k1 - x * s2 * l2).atan2(x * k1 + y * s2 * l2);
        Ok([q1, q2])
    }
}

impl Plant for Scara {
    impl_dynamics!();
    impl_torques!();
    fn info(&self) -> &PlantInfo {
        &self.info
    }
    fn input_limits(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }
    /// At rest at the line's start point (0.438, 0.315) m, holding the tip force.
    fn operating_point(&self) -> (Vec<f64>, Vec<f64>) {
        let q = self.ik(0.438, 0.315).unwrap_or([0.0, 0.0]);
        let tf = self.tip_torques(q[0], q[1], 0.0, 0.0);
        (vec![q[0], q[1], 0.0, 0.0], vec![-tf[0], -tf[1]])
    }
    fn check_state(&self, x: &[f64]) -> Option<String> {
        check_joints(&self.info, x, 20.0, 200.0)
    }
    fn effort_map(&self) -> DMatrix<f64> {
        DMatrix::identity(2, 2)
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
    fn forward_kinematics(&self, q: &[f64]) -> Option<[f64; 2]> {
        let (l1, l2) = (self.p.l1, self.p.l2);
        Some([
            l1 * Scalar::cos(q[0]) + l2 * Scalar::cos(q[0] + q[1]),
            l1 * Scalar::sin(q[0]) + l2 * Scalar::sin(q[0] + q[1]),
        ])
    }
    fn inverse_kinematics_dual2(&self, p: [Dual2_64; 2]) -> Option<Result<[Dual2_64; 2], String>> {
        Some(self.ik(p[0], p[1]))
    }
}

pub const ENTRY: PlantEntry = PlantEntry {
    id: "scara",
    name: "SCARA 2-DoF arm",
    paper: "Paper 3: computed torque with predictive PD gains, Cartesian line, tip force",
    specs: ScaraParams::specs,
    build: |o| {
        Ok(Box::new(Scara::new(ScaraParams::from_overrides(
            "plant", o,
        )?)?))
    },
    // Paper 3 gives no sampling period; 1 ms is typical for a computed-torque loop.
    defaults: &[
        // iLQG MPC, tracking cost: torques (N·m) cheap against angle errors.
        ("ilqg-mpc.w_theta", "10000"),
        ("ilqg-mpc.w_rate", "1"),
        ("ilqg-mpc.w_v", "1e-6"),
        ("sim.control_period", "0.001"),
        ("step.size", "0.3"),
        ("sine.amplitude", "0.3"),
        // PID: joint loops at ~20 rad/s for the inertias of eq. (5).
        ("pid.kp", "127,1.5"),
        ("pid.ki", "500,6"),
        ("pid.kd", "12.7,0.15"),
    ],
    presets: &[],
};

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::*;

    fn plant() -> Scara {
        Scara::new(ScaraParams::default()).unwrap()
    }

    #[test]
    fn table1_constants() {
        let a = plant().arm();
        // α = 0.1255 + 0.00183 + 3.3·0.195² + 0.3·(0.39² + 0.078²)
        assert!((a.p1 - 0.300_267_7).abs() < 1e-7, "{}", a.p1);
        assert!((a.p3 - 0.009_126).abs() < 1e-9);
        assert!((a.p2 - 0.003_655_2).abs() < 1e-9);
    }

    #[test]
    fn kinematics_round_trip_and_tip_torque() {
        let p = plant();
        for &(x, y) in &[(0.438, 0.315), (0.168, 0.491), (0.3, 0.4)] {
            let q = p.ik(x, y).unwrap();
            let f = p.forward_kinematics(&q).unwrap();
            assert!((f[0] - x).abs() < 1e-12 && (f[1] - y).abs() < 1e-12);
        }
        assert!(p.ik(1.0, 0.0).is_err());
        // Perpendicular force: τ = F (L1 cos θ2 + L2, L2), whatever θ1.
        let t = p.tip_torques(0.4, 0.9, 0.0, 0.0);
        assert!((t[0] - (0.39 * 0.9f64.cos() + 0.156)).abs() < 1e-12);
        assert!((t[1] - 0.156).abs() < 1e-12);
    }

    #[test]
    fn equilibrium_jacobian_energy() {
        let p = plant();
        assert!(op_residual(&p) < 1e-12);
        assert!(jacobian_fd_error(&p, &[0.2, 0.7, 1.0, -0.4], &[0.5, 0.1]) < 1e-6);
        let mut pr = ScaraParams::default();
        pr.tip_force = 0.0;
        let q = Scara::new(pr).unwrap();
        let x0 = [0.0, 0.5, 2.0, -3.0];
        let x1 = integrate(&q, &x0, &[0.0, 0.0], 3.0, 1e-4);
        let (e0, e1) = (
            q.arm.kinetic_energy(x0[1], [x0[2], x0[3]]),
            q.arm.kinetic_energy(x1[1], [x1[2], x1[3]]),
        );
        assert!((e1 - e0).abs() / e0 < 1e-8, "{e0} {e1}");
    }
}
