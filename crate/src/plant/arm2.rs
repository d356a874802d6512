//! Shared rigid 2-DoF planar arm pieces (papers 3 and 5).
//!
//! Both papers write the arm in the same form (paper 5 eq. 2; paper 3 eq. 5–7 with α = p1,
//! δ = p2, β = p3):
//!
//! M(q) = [[p1 + 2 p3 cos q2, p2 + p3 cos q2], [p2 + p3 cos q2, p2]],
//! C(q, q̇) q̇ = [−p3 sin q2 (2 q̇1 q̇2 + q̇2²), p3 sin q2 q̇1²],
//!
//! and the dynamics M q̈ + C q̇ + F(q̇) = τ, no gravity (horizontal plane / direct drive).

use super::Scalar;

/// Inertia constants of the 2-DoF arm.
#[derive(Clone, Copy, Debug)]
pub struct Arm2 {
    pub p1: f64,
    pub p2: f64,
    pub p3: f64,
}

impl Arm2 {
    /// M(q), paper 5 eq. (2) / paper 3 eq. (7).
    pub fn mass<T: Scalar>(&self, q2: T) -> [[T; 2]; 2] {
        let c = q2.cos();
        let m12 = c * self.p3 + self.p2;
        [
            [c * (2.0 * self.p3) + self.p1, m12],
            [m12, T::from(self.p2)],
        ]
    }

    /// Coriolis/centrifugal torques C(q, q̇) q̇.
    pub fn coriolis<T: Scalar>(&self, q2: T, qd1: T, qd2: T) -> [T; 2] {
        let s = q2.sin() * self.p3;
        [-(s * (qd1 * qd2 * 2.0 + qd2 * qd2)), s * qd1 * qd1]
    }

    /// Joint accelerations for joint torques `tau` (all non-inertial torques already in it).
    pub fn accel<T: Scalar>(&self, q2: T, qd1: T, qd2: T, tau: [T; 2]) -> [T; 2] {
        let c = self.coriolis(q2, qd1, qd2);
        super::solve_spd(self.mass(q2), [tau[0] - c[0], tau[1] - c[1]])
    }

    /// Kinetic energy ½ q̇ᵀ M q̇ (for energy tests).
    pub fn kinetic_energy(&self, q2: f64, qd: [f64; 2]) -> f64 {
        let m = self.mass(q2);
        0.5 * (m[0][0] * qd[0] * qd[0] + 2.0 * m[0][1] * qd[0] * qd[1] + m[1][1] * qd[1] * qd[1])
    }
}

/// Viscous plus Coulomb joint friction, f_v q̇ + f_c tanh(q̇ / v_s). The tanh replaces sign(q̇)
/// so the model stays differentiable; `v_s` is the velocity over which it rounds off.
pub fn friction<T: Scalar>(qd: T, f_v: f64, f_c: f64, v_s: f64) -> T {
    qd * f_v + (qd / v_s).tanh() * f_c
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Power balance: d/dt(½ q̇ᵀMq̇) = q̇ᵀτ when friction is off, which holds only if C is the
    /// Coriolis matrix of this M (skew-symmetry of Ṁ − 2C).
    #[test]
    fn coriolis_is_consistent_with_mass_matrix() {
        let arm = Arm2 {
            p1: 3.473,
            p2: 0.193,
            p3: 0.242,
        };
        let (q2, qd) = (0.7f64, [1.3f64, -2.1]);
        let tau = [0.4, -0.9];
        let a = arm.accel(q2, qd[0], qd[1], tau);
        // dE/dt = q̇ᵀ M q̈ + ½ q̇ᵀ Ṁ q̇ with Ṁ from ∂M/∂q2 · q̇2.
        let m = arm.mass(q2);
        let dm = -2.0 * arm.p3 * q2.sin() * qd[1];
        let mdot = [[dm, dm / 2.0], [dm / 2.0, 0.0]];
        let mut de = 0.0;
        for i in 0..2 {
            for j in 0..2 {
                de += qd[i] * m[i][j] * a[j] + 0.5 * qd[i] * mdot[i][j] * qd[j];
            }
        }
        let power = qd[0] * tau[0] + qd[1] * tau[1];
        assert!((de - power).abs() < 1e-12, "{de} vs {power}");
    }
}
