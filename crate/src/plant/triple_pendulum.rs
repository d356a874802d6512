//! Triple inverted pendulum driven by two belt-pulley motors (paper 2, eq. 3, Table 1).
//!
//! M(θ) θ̈ + C_d θ̇ + n(θ, θ̇) − g(θ) = B_u [tm1, tm2]ᵀ + D d, derived from the Lagrangian:
//! - kinetic energy of the three links plus the pulleys with reflected motor inertia turning
//!   with the relative joint angles, ½ Ip1′(θ̇1 − θ̇2)² + ½ Ip2′(θ̇2 − θ̇3)²,
//!   Ip_i′ = Ip_i + K_i² Im_i, giving
//!   M = [[J1+Ip1′, l1M2 cos(θ1−θ2) − Ip1′, l1M3 cos(θ1−θ3)], [·, J2+Ip1′+Ip2′,
//!   l2M3 cos(θ2−θ3) − Ip2′], [·, ·, J3+Ip2′]] (matches eq. 3);
//! - potential V = g (M1 cos θ1 + M2 cos θ2 + M3 cos θ3) (eq. 3 prints M3 where M1 belongs);
//! - n_i = Σ_j a_ij sin(θ_i − θ_j) θ̇_j² with a12 = l1M2, a13 = l1M3, a23 = l2M3. The printed
//!   row 3 carries extra −2θ̇_iθ̇_3 terms from a sign slip; with them energy is not conserved.
//! - dissipation ½C1θ̇1² + ½(C2 + Cp1′)(θ̇1−θ̇2)² + ½(C3 + Cp2′)(θ̇2−θ̇3)², Cp_i′ = Cp_i + K_i² Cm_i
//!   (matches the printed damping matrix);
//! - B_u = [[K1, 0], [−K1, K2], [0, −K2]], D = [[1, −1, 0], [0, 1, −1], [0, 0, 1]].
//!
//! J1 = I1 + m1h1² + (m2+m3)l1², J2 = I2 + m2h2² + m3l2², J3 = I3 + m3h3²,
//! M1 = m1h1 + (m2+m3)l1, M2 = m2h2 + m3l2, M3 = m3h3. Angles from the upward vertical.
//! State x = [θ1, θ2, θ3, θ̇1, θ̇2, θ̇3], input u = [tm1, tm2], disturbance d = [d1, d2, d3].

use super::{
    angle, check_joints, impl_dynamics, impl_torques, rate, sig, solve_spd, Joint, Plant,
    PlantEntry, PlantInfo, Scalar,
};
use crate::params::{ConfigError, Params};
use nalgebra::DMatrix;

crate::params! {
    /// Parameters of the triple inverted pendulum (paper 2, Table 1).
    pub struct TriplePendulumParams {
        /// Inertia of link 1 about its centre of gravity (Table 1).
        i1: f64 = 0.654, "kg·m²", [0.0, 1e3];
        /// Inertia of link 2 about its centre of gravity (Table 1).
        i2: f64 = 0.117, "kg·m²", [0.0, 1e3];
        /// Inertia of link 3 about its centre of gravity (Table 1).
        i3: f64 = 0.535, "kg·m²", [0.0, 1e3];
        /// Mass of link 1 (Table 1).
        m1: f64 = 3.25, "kg", [1e-4, 1e3];
        /// Mass of link 2 (Table 1).
        m2: f64 = 1.9, "kg", [1e-4, 1e3];
        /// Mass of link 3 (Table 1).
        m3: f64 = 2.23, "kg", [1e-4, 1e3];
        /// Distance from the bottom of link 1 to its centre of gravity (Table 1).
        h1: f64 = 0.35, "m", [0.0, 10.0];
        /// Distance from the bottom of link 2 to its centre of gravity (Table 1).
        h2: f64 = 0.181, "m", [0.0, 10.0];
        /// Distance from the bottom of link 3 to its centre of gravity (Table 1).
        h3: f64 = 0.245, "m", [0.0, 10.0];
        /// Length of link 1 (Table 1).
        l1: f64 = 0.5, "m", [0.0, 10.0];
        /// Length of link 2 (Table 1).
        l2: f64 = 0.4, "m", [0.0, 10.0];
        /// Pulley inertia of hinge 1 (Table 1).
        ip1: f64 = 7.95e-3, "kg·m²", [0.0, 10.0];
        /// Pulley inertia of hinge 2 (Table 1).
        ip2: f64 = 3.97e-3, "kg·m²", [0.0, 10.0];
        /// Belt-pulley teeth ratio of hinge 1 (Table 1).
        k1: f64 = 30.72, "", [1e-3, 1e3];
        /// Belt-pulley teeth ratio of hinge 2 (Table 1).
        k2: f64 = 27.0, "", [1e-3, 1e3];
        /// Inertia of motor 1 (Table 1).
        im1: f64 = 2.4e-5, "kg·m²", [0.0, 1.0];
        /// Inertia of motor 2 (Table 1).
        im2: f64 = 4.90e-6, "kg·m²", [0.0, 1.0];
        /// Viscous friction of hinge 1 (Table 1).
        c1: f64 = 6.54e-2, "N·m·s", [0.0, 100.0];
        /// Viscous friction of hinge 2 (Table 1).
        c2: f64 = 2.32e-2, "N·m·s", [0.0, 100.0];
        /// Viscous friction of hinge 3 (Table 1).
        c3: f64 = 8.80e-3, "N·m·s", [0.0, 100.0];
        /// Viscous friction of motor 1 (Table 1).
        cm1: f64 = 2.19e-3, "N·m·s", [0.0, 10.0];
        /// Viscous friction of motor 2 (Table 1).
        cm2: f64 = 7.17e-4, "N·m·s", [0.0, 10.0];
        /// Viscous friction of belt-pulley 1 (Table 1).
        cp1: f64 = 0.0, "N·m·s", [0.0, 100.0];
        /// Viscous friction of belt-pulley 2 (Table 1).
        cp2: f64 = 0.0, "N·m·s", [0.0, 100.0];
        /// Gravity (Table 1).
        g: f64 = 9.81, "m/s²", [0.0, 100.0];
        /// Motor torque limit. Not in the paper: ±20 N·m covers the paper's H2 start-up peaks
        /// (about 11–14 N·m) with margin.
        tm_max: f64 = 20.0, "N·m", [1e-3, 1e4];
    }
}

pub struct TriplePendulum {
    p: TriplePendulumParams,
    info: PlantInfo,
    lo: [f64; 2],
    hi: [f64; 2],
    /// Derived constants: J1..3, M1..3, Ip′, Cp′.
    j: [f64; 3],
    mm: [f64; 3],
    ipr: [f64; 2],
    cpr: [f64; 2],
}

impl TriplePendulum {
    pub fn new(p: TriplePendulumParams) -> Result<Self, ConfigError> {
        p.validate_fields("plant")?;
        let j = [
            p.i1 + p.m1 * p.h1 * p.h1 + (p.m2 + p.m3) * p.l1 * p.l1,
            p.i2 + p.m2 * p.h2 * p.h2 + p.m3 * p.l2 * p.l2,
            p.i3 + p.m3 * p.h3 * p.h3,
        ];
        let mm = [
            p.m1 * p.h1 + (p.m2 + p.m3) * p.l1,
            p.m2 * p.h2 + p.m3 * p.l2,
            p.m3 * p.h3,
        ];
        let ipr = [p.ip1 + p.k1 * p.k1 * p.im1, p.ip2 + p.k2 * p.k2 * p.im2];
        let cpr = [p.cp1 + p.k1 * p.k1 * p.cm1, p.cp2 + p.k2 * p.k2 * p.cm2];
        let s = Self {
            info: PlantInfo {
                id: "triple-pendulum",
                name: "Triple inverted pendulum",
                paper: "Paper 2, eq. (3), Table 1",
                states: vec![
                    angle("theta1"),
                    angle("theta2"),
                    angle("theta3"),
                    rate("theta1_dot"),
                    rate("theta2_dot"),
                    rate("theta3_dot"),
                ],
                inputs: vec![sig("tm1", "N·m"), sig("tm2", "N·m")],
                outputs: vec![angle("theta1"), angle("theta2"), angle("theta3")],
                output_states: vec![0, 1, 2],
                disturbances: vec![sig("d1", "N·m"), sig("d2", "N·m"), sig("d3", "N·m")],
                joints: vec![
                    Joint { pos: 0, vel: 3 },
                    Joint { pos: 1, vel: 4 },
                    Joint { pos: 2, vel: 5 },
                ],
                joint_states: vec![vec![0, 3], vec![1, 4], vec![2, 5]],
                trim_hold: vec![],
                torques: vec![sig("tm1", "N·m"), sig("tm2", "N·m")],
                time_scales: None,
            },
            lo: [-p.tm_max; 2],
            hi: [p.tm_max; 2],
            j,
            mm,
            ipr,
            cpr,
            p,
        };
        // Positive-definite mass matrix at the upright (a user could break it with odd values).
        let m = s.mass(&[0.0f64, 0.0, 0.0]);
        let d1 = m[0][0];
        let d2 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        if d1 <= 0.0 || d2 <= 0.0 {
            return Err(ConfigError::new(
                "plant.i1",
                "parameters give a mass matrix that is not positive definite",
            ));
        }
        Ok(s)
    }

    /// M(θ) of eq. (3).
    pub fn mass<T: Scalar>(&self, th: &[T]) -> [[T; 3]; 3] {
        let p = &self.p;
        let (a12, a13, a23) = (p.l1 * self.mm[1], p.l1 * self.mm[2], p.l2 * self.mm[2]);
        let m12 = (th[0] - th[1]).cos() * a12 - self.ipr[0];
        let m13 = (th[0] - th[2]).cos() * a13;
        let m23 = (th[1] - th[2]).cos() * a23 - self.ipr[1];
        [
            [T::from(self.j[0] + self.ipr[0]), m12, m13],
            [m12, T::from(self.j[1] + self.ipr[0] + self.ipr[1]), m23],
            [m13, m23, T::from(self.j[2] + self.ipr[1])],
        ]
    }

    /// Actuator torques: the inputs are the torques.
    fn actuator_torques<T: Scalar>(&self, _x: &[T], u: &[T], out: &mut [T]) {
        out.copy_from_slice(&u[..out.len()]);
    }

    fn deriv<T: Scalar>(&self, x: &[T], u: &[T], d: &[T], dx: &mut [T]) {
        let p = &self.p;
        let (th, w) = (&x[0..3], &x[3..6]);
        let a = [
            [0.0, p.l1 * self.mm[1], p.l1 * self.mm[2]],
            [0.0, 0.0, p.l2 * self.mm[2]],
            [0.0; 3],
        ];
        let aij = |i: usize, j: usize| if i < j { a[i][j] } else { a[j][i] };
        let c12 = p.c2 + self.cpr[0];
        let c23 = p.c3 + self.cpr[1];
        // Relative rates across the hinges carry the hinge and pulley damping.
        let r12 = w[0] - w[1];
        let r23 = w[1] - w[2];
        let damp = [w[0] * p.c1 + r12 * c12, r23 * c23 - r12 * c12, -(r23 * c23)];
        let mut rhs = [T::from(0.0); 3];
        // sin(θi − θj) once per pair (odd in its argument): the step's hot spot.
        let s01 = (th[0] - th[1]).sin();
        let s02 = (th[0] - th[2]).sin();
        let s12 = (th[1] - th[2]).sin();
        let sd = |i: usize, j: usize| match (i, j) {
            (0, 1) => s01,
            (1, 0) => -s01,
            (0, 2) => s02,
            (2, 0) => -s02,
            (1, 2) => s12,
            _ => -s12,
        };
        for i in 0..3 {
            let mut n = T::from(0.0);
            for j in 0..3 {
                if i != j {
                    n += sd(i, j) * w[j] * w[j] * aij(i, j);
                }
            }
            let grav = th[i].sin() * (self.mm[i] * p.g);
            rhs[i] = grav - damp[i] - n;
        }
        // B_u [tm1, tm2] and D d.
        rhs[0] += u[0] * p.k1 + d[0] - d[1];
        rhs[1] += u[1] * p.k2 - u[0] * p.k1 + d[1] - d[2];
        rhs[2] += d[2] - u[1] * p.k2;
        let acc = solve_spd(self.mass(th), rhs);
        for i in 0..3 {
            dx[i] = w[i];
            dx[3 + i] = acc[i];
        }
    }

    /// Total mechanical energy ½θ̇ᵀMθ̇ + V (for conservation tests).
    pub fn energy(&self, x: &[f64]) -> f64 {
        let m = self.mass(&x[0..3]);
        let w = &x[3..6];
        let mut t = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                t += 0.5 * w[i] * m[i][j] * w[j];
            }
        }
        t + self.p.g * (0..3).map(|i| self.mm[i] * x[i].cos()).sum::<f64>()
    }
}

impl Plant for TriplePendulum {
    impl_dynamics!();
    impl_torques!();
    fn info(&self) -> &PlantInfo {
        &self.info
    }
    fn input_limits(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }
    /// Upright, at rest, motors off.
    fn operating_point(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 6], vec![0.0; 2])
    }
    fn check_state(&self, x: &[f64]) -> Option<String> {
        // Beyond 90° from the upright a link has fallen over.
        check_joints(&self.info, x, std::f64::consts::FRAC_PI_2, 100.0)
            .map(|r| format!("pendulum fell: {r}"))
    }
    /// Least-squares allocation of joint efforts to the two motors: pinv(B_u).
    fn effort_map(&self) -> DMatrix<f64> {
        let b = DMatrix::from_row_slice(
            3,
            2,
            &[self.p.k1, 0.0, -self.p.k1, self.p.k2, 0.0, -self.p.k2],
        );
        crate::solve::dense::pinv(&b).expect("B_u has full column rank")
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
}

pub const ENTRY: PlantEntry = PlantEntry {
    id: "triple-pendulum",
    name: "Triple inverted pendulum",
    paper: "Paper 2: hybrid H∞ / sliding-mode control tuned by PSO, compared with H2",
    specs: TriplePendulumParams::specs,
    build: |o| {
        Ok(Box::new(TriplePendulum::new(
            TriplePendulumParams::from_overrides("plant", o)?,
        )?))
    },
    // Paper 2 gives no sampling period; 1 ms is well inside the fastest closed-loop mode.
    defaults: &[
        // iLQG MPC with the tracking cost on this unstable plant needs a long look-ahead and
        // a heavy terminal cost (no Riccati value): 1 s at 10 ms steps with the end state
        // weighed 100× keeps it up from paper 2's initial tilt (RMS 0.02–0.05 rad over 5 s;
        // 30 steps or a terminal factor of 1 let it fall); heavier weights than the forearm's.
        ("ilqg-mpc.w_terminal", "100"),
        ("ilqg-mpc.step", "0.01"),
        ("ilqg-mpc.horizon", "100"),
        ("ilqg-mpc.w_theta", "1000"),
        ("ilqg-mpc.w_rate", "10"),
        ("ilqg-mpc.w_v", "0.1"),
        ("sim.control_period", "0.001"),
        // H2's control weight (not in the paper), fitted to its performance index 6.102 by
        // paper2-calibrate (Nelder–Mead from w_u = 1; crate/tests/native/claims.rs reruns it).
        ("h2.w_u", "4.254880854133367"),
        // Paper 2 section 5.1: initial angles 0.5°, 1°, 2°.
        (
            "regulate.initial",
            "0.008726646259971648,0.017453292519943295,0.03490658503988659",
        ),
    ],
    presets: &[],
};

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::super::{jacobian, Plant};
    use super::*;

    fn plant() -> TriplePendulum {
        TriplePendulum::new(TriplePendulumParams::default()).unwrap()
    }

    #[test]
    fn upright_is_unstable_equilibrium_and_jacobian_exact() {
        let p = plant();
        assert_eq!(op_residual(&p), 0.0);
        assert!(jacobian_fd_error(&p, &[0.1, -0.2, 0.3, 0.5, -0.4, 0.8], &[0.3, -0.2]) < 1e-6);
        let (a, _) = jacobian(&p, &[0.0; 6], &[0.0; 2], &[0.0; 3]);
        let ev = a.complex_eigenvalues();
        assert!(
            ev.iter().any(|e| e.re > 0.5),
            "upright must be unstable: {ev:?}"
        );
    }

    #[test]
    fn energy_conserved_without_damping_and_inputs() {
        let mut pr = TriplePendulumParams::default();
        for c in [&mut pr.c1, &mut pr.c2, &mut pr.c3, &mut pr.cm1, &mut pr.cm2] {
            *c = 0.0;
        }
        let p = TriplePendulum::new(pr).unwrap();
        let x0 = [0.3, -0.2, 0.5, 0.0, 0.4, -0.3];
        let e0 = p.energy(&x0);
        let x1 = integrate(&p, &x0, &[0.0, 0.0], 5.0, 1e-4);
        let e1 = p.energy(&x1);
        let ke_scale = 0.5 * (p.mm.iter().sum::<f64>()) * p.p.g; // energy scale of the motion
        assert!(
            (e1 - e0).abs() / ke_scale < 1e-7,
            "energy drift {e0} -> {e1}"
        );
        // With damping, energy only falls.
        let q = plant();
        let x2 = integrate(&q, &x0, &[0.0, 0.0], 0.5, 1e-4);
        assert!(q.energy(&x2) < q.energy(&x0));
    }

    #[test]
    fn hanging_down_is_stable() {
        // Hanging straight down (θ = π) all modes decay: the sign of gravity is right.
        let p = plant();
        let pi = std::f64::consts::PI;
        let (a, _) = jacobian(&p, &[pi, pi, pi, 0.0, 0.0, 0.0], &[0.0; 2], &[0.0; 3]);
        for e in a.complex_eigenvalues().iter() {
            assert!(e.re < 0.0, "{e}");
        }
    }

    #[test]
    fn input_sign_convention() {
        // Positive tm1 accelerates link 1 forward and link 2 back.
        let p = plant();
        let mut dx = [0.0; 6];
        p.f(&[0.0; 6], &[1.0, 0.0], &[0.0; 3], &mut dx);
        assert!(dx[3] > 0.0 && dx[4] < 0.0, "{dx:?}");
    }
}
