//! Direct-drive 2-DoF arm (paper 5, eq. 2 and 5).
//!
//! M(q) q̈ + C(q, q̇) q̇ + F_v q̇ + F_c sgn(q̇) = τ, no gravity, with
//! p1 = 3.473, p2 = 0.193, p3 = 0.242 kg·m². The paper printed the friction units swapped; the
//! physically consistent reading is viscous f_d = (1.3, 0.88) N·m·s/rad and Coulomb
//! f_s = (1.519, 0.932) N·m. Torque limits ±225.4 and ±36.2 N·m (eq. 5).
//! State x = [q1, q2, q̇1, q̇2], input u = [τ1, τ2].

use super::arm2::{friction, Arm2};
use super::{
    angle, check_joints, impl_dynamics, impl_torques, rate, sig, Joint, Plant, PlantEntry,
    PlantInfo, Scalar,
};
use crate::params::{ConfigError, Params};
use nalgebra::DMatrix;

crate::params! {
    /// Parameters of the direct-drive arm (paper 5).
    pub struct DirectDriveParams {
        /// Inertia constant p1 (paper 5, eq. 2).
        p1: f64 = 3.473, "kg·m²", [1e-6, 1e3];
        /// Inertia constant p2 (paper 5, eq. 2).
        p2: f64 = 0.193, "kg·m²", [1e-6, 1e3];
        /// Inertia constant p3 (paper 5, eq. 2); p1·p2 > p3² keeps M positive definite.
        p3: f64 = 0.242, "kg·m²", [0.0, 1e3];
        /// Viscous friction of joint 1 (paper 5, units corrected).
        fv1: f64 = 1.3, "N·m·s/rad", [0.0, 1e3];
        /// Viscous friction of joint 2 (paper 5, units corrected).
        fv2: f64 = 0.88, "N·m·s/rad", [0.0, 1e3];
        /// Coulomb friction of joint 1 (paper 5, units corrected).
        fc1: f64 = 1.519, "N·m", [0.0, 1e3];
        /// Coulomb friction of joint 2 (paper 5, units corrected).
        fc2: f64 = 0.932, "N·m", [0.0, 1e3];
        /// Velocity over which Coulomb friction rounds off (tanh). Not in the paper: 0.02 rad/s
        /// is below any speed the step tasks dwell at, yet keeps the RK4 step at 1 ms stable.
        coulomb_vel: f64 = 0.02, "rad/s", [1e-4, 10.0];
        /// Torque limit of joint 1 (paper 5, eq. 5).
        tau1_max: f64 = 225.4, "N·m", [1e-3, 1e5];
        /// Torque limit of joint 2 (paper 5, eq. 5).
        tau2_max: f64 = 36.2, "N·m", [1e-3, 1e5];
        /// Apply the torque limits (false: paper 5's "unconstrained" cases, a plant and
        /// controller models without limits — they become ±1e9 N·m).
        torque_limits: bool = true, "", [0, 0];
    }
}

/// The "no limit" of an unconstrained arm: far beyond any torque a run here needs, finite so
/// that bound rows and anti-windup arithmetic stay ordinary numbers.
const NO_LIMIT: f64 = 1e9;

pub struct DirectDrive {
    p: DirectDriveParams,
    arm: Arm2,
    info: PlantInfo,
    lo: [f64; 2],
    hi: [f64; 2],
}

impl DirectDrive {
    pub fn new(p: DirectDriveParams) -> Result<Self, ConfigError> {
        p.validate_fields("plant")?;
        if p.p1 * p.p2 <= p.p3 * p.p3 {
            return Err(ConfigError::new(
                "plant.p3",
                "p1·p2 must exceed p3² (mass matrix positive definite)",
            ));
        }
        Ok(Self {
            arm: Arm2 {
                p1: p.p1,
                p2: p.p2,
                p3: p.p3,
            },
            info: PlantInfo {
                id: "direct-drive",
                name: "Direct-drive 2-DoF arm",
                paper: "Paper 5, eq. (2), (5)",
                states: vec![angle("q1"), angle("q2"), rate("q1_dot"), rate("q2_dot")],
                inputs: vec![sig("tau1", "N·m"), sig("tau2", "N·m")],
                outputs: vec![angle("q1"), angle("q2")],
                output_states: vec![0, 1],
                disturbances: vec![sig("d1", "N·m"), sig("d2", "N·m")],
                joints: vec![Joint { pos: 0, vel: 2 }, Joint { pos: 1, vel: 3 }],
                joint_states: vec![vec![0, 2], vec![1, 3]],
                trim_hold: vec![],
                torques: vec![sig("tau1", "N·m"), sig("tau2", "N·m")],
                time_scales: None,
            },
            lo: if p.torque_limits {
                [-p.tau1_max, -p.tau2_max]
            } else {
                [-NO_LIMIT; 2]
            },
            hi: if p.torque_limits {
                [p.tau1_max, p.tau2_max]
            } else {
                [NO_LIMIT; 2]
            },
            p,
        })
    }

    /// Actuator torques: the inputs are the torques.
    fn actuator_torques<T: Scalar>(&self, _x: &[T], u: &[T], out: &mut [T]) {
        out.copy_from_slice(&u[..out.len()]);
    }

    fn deriv<T: Scalar>(&self, x: &[T], u: &[T], d: &[T], dx: &mut [T]) {
        let p = &self.p;
        let tau = [
            u[0] + d[0] - friction(x[2], p.fv1, p.fc1, p.coulomb_vel),
            u[1] + d[1] - friction(x[3], p.fv2, p.fc2, p.coulomb_vel),
        ];
        let a = self.arm.accel(x[1], x[2], x[3], tau);
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = a[0];
        dx[3] = a[1];
    }

    pub fn arm(&self) -> Arm2 {
        self.arm
    }
}

impl Plant for DirectDrive {
    impl_dynamics!();
    impl_torques!();
    fn info(&self) -> &PlantInfo {
        &self.info
    }
    fn input_limits(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }
    fn operating_point(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 4], vec![0.0; 2])
    }
    fn check_state(&self, x: &[f64]) -> Option<String> {
        // 20 rad of travel or 100 rad/s means the loop has run away.
        check_joints(&self.info, x, 20.0, 100.0)
    }
    fn effort_map(&self) -> DMatrix<f64> {
        DMatrix::identity(2, 2)
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
}

pub const ENTRY: PlantEntry = PlantEntry {
    id: "direct-drive",
    name: "Direct-drive 2-DoF arm",
    paper: "Paper 5: nonlinear MPC by successive linearization vs Ziegler–Nichols PI",
    specs: DirectDriveParams::specs,
    build: |o| {
        Ok(Box::new(DirectDrive::new(
            DirectDriveParams::from_overrides("plant", o)?,
        )?))
    },
    defaults: &[
        // iLQG MPC, tracking cost: torques (N·m) cheap against angle errors.
        ("ilqg-mpc.w_theta", "10000"),
        ("ilqg-mpc.w_rate", "1"),
        ("ilqg-mpc.w_v", "1e-6"),
        // Paper 5 does not state its sampling period: calibrated on Fig. 2's K_u and T_u
        // (paper5-calibrate; plausible range 0.2–10 ms, 1 ms before calibration).
        ("sim.control_period", "0.0026222737190731435"),
        // Eq. (7) as the paper writes it: ΔU bounds and predicted-angle bounds on. The paper
        // gives no values; ours: half the torque range per 10 ms move (a full reversal of
        // either joint in four moves) and ±3 rad (±172°, a horizontal arm's joint stops).
        ("nmpc-sl.du_max", "112.7,18.1"),
        ("nmpc-sl.q_bounds", "true"),
        ("step.size", "1.0"),
        ("multi-step.from", "0,0"),
        ("multi-step.to", "1,1"),
        ("multi-step.time", "0"),
        // PID: joint loops at ~15 and ~28 rad/s for the inertias of eq. (2).
        ("pid.kp", "900,150"),
        ("pid.ki", "1000,150"),
        ("pid.kd", "110,10"),
    ],
    presets: &[
        super::Preset {
            name: "calibrated",
            doc: "the loop's sample time as paper5-calibrate fits it to Fig. 2's K_u and T_u",
            set: &[],
        },
        super::Preset {
            name: "plausible",
            doc: "the value picked before calibration: a 1 ms loop",
            set: &[("sim.control_period", "0.001")],
        },
    ],
};

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::*;

    fn plant() -> DirectDrive {
        DirectDrive::new(DirectDriveParams::default()).unwrap()
    }

    #[test]
    fn equilibrium_and_jacobian() {
        let p = plant();
        assert_eq!(op_residual(&p), 0.0);
        let e = jacobian_fd_error(&p, &[0.3, -0.8, 0.5, -1.2], &[10.0, -3.0]);
        assert!(e < 1e-6, "jacobian error {e}");
    }

    #[test]
    fn energy_conserved_without_friction() {
        let mut pr = DirectDriveParams::default();
        pr.fv1 = 0.0;
        pr.fv2 = 0.0;
        pr.fc1 = 0.0;
        pr.fc2 = 0.0;
        let p = DirectDrive::new(pr).unwrap();
        let x0 = [0.0, 0.5, 2.0, -3.0];
        let x1 = integrate(&p, &x0, &[0.0, 0.0], 5.0, 1e-4);
        let e0 = p.arm.kinetic_energy(x0[1], [x0[2], x0[3]]);
        let e1 = p.arm.kinetic_energy(x1[1], [x1[2], x1[3]]);
        assert!((e1 - e0).abs() / e0 < 1e-8, "energy drift {e0} -> {e1}");
        // With friction the energy only decreases.
        let q = plant();
        let x2 = integrate(&q, &x0, &[0.0, 0.0], 1.0, 1e-4);
        assert!(q.arm.kinetic_energy(x2[1], [x2[2], x2[3]]) < 0.5 * e0);
    }

    #[test]
    fn validation_names_field() {
        let e =
            DirectDriveParams::from_overrides("plant", &[("fv1".into(), "-1".into())]).unwrap_err();
        assert_eq!(e.field, "plant.fv1");
        let mut p = DirectDriveParams::default();
        p.p3 = 1.0;
        assert_eq!(DirectDrive::new(p).err().unwrap().field, "plant.p3");
    }
}
