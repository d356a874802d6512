//! The torque model τ = β0 P0 − β1 P1 − K_s θ (eq. 3.14) with K_s = max(K_sm, K_sm +
//! m(|θ| − 15°)) (eq. 3.15), from the load-cell rig (thesis section 3.3, Figs. 3.5–3.6): the
//! link clamped at a series of angles while one bladder at a time is filled to a series of
//! pressures, the torque on the link read by a load cell.
//!
//! Fit in two stages, as the model's two regimes suggest: β0, β1, K_sm by least squares on
//! the samples within ±15°, where K_s is constant; then m by least squares on the residual of
//! the samples beyond, r = τ − (β0 P0 − β1 P1 − K_sm θ) = −m (|θ|° − 15) θ.

use super::{least_squares, Rig};

/// Identified coefficients: β in N·m/psi, K_sm in N·m/rad, m in N·m/rad per degree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueModel {
    pub beta0: f64,
    pub beta1: f64,
    pub k_sm: f64,
    pub m: f64,
}

impl TorqueModel {
    /// K_s at θ (eq. 3.15).
    pub fn stiffness(&self, theta: f64) -> f64 {
        let deg = theta.abs().to_degrees();
        self.k_sm + self.m * (deg - 15.0).max(0.0)
    }

    pub fn torque(&self, theta: f64, p0: f64, p1: f64) -> f64 {
        self.beta0 * p0 - self.beta1 * p1 - self.stiffness(theta) * theta
    }
}

/// One load-cell reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    pub theta: f64,
    pub p0: f64,
    pub p1: f64,
    pub tau: f64,
}

/// Fit eq. (3.14)–(3.15) to readings (needs some within ±15° and, for m, some beyond).
pub fn fit(r: &[Reading]) -> Option<TorqueModel> {
    let lim = 15f64.to_radians();
    let inner: Vec<&Reading> = r.iter().filter(|x| x.theta.abs() <= lim).collect();
    let rows: Vec<Vec<f64>> = inner.iter().map(|x| vec![x.p0, -x.p1, -x.theta]).collect();
    let y: Vec<f64> = inner.iter().map(|x| x.tau).collect();
    let c = least_squares(&rows, &y)?;
    let (beta0, beta1, k_sm) = (c[0], c[1], c[2]);
    let outer: Vec<&Reading> = r.iter().filter(|x| x.theta.abs() > lim).collect();
    let m = if outer.is_empty() {
        0.0
    } else {
        let rows: Vec<Vec<f64>> = outer
            .iter()
            .map(|x| vec![-(x.theta.abs().to_degrees() - 15.0) * x.theta])
            .collect();
        let y: Vec<f64> = outer
            .iter()
            .map(|x| x.tau - (beta0 * x.p0 - beta1 * x.p1 - k_sm * x.theta))
            .collect();
        least_squares(&rows, &y)?[0]
    };
    Some(TorqueModel {
        beta0,
        beta1,
        k_sm,
        m,
    })
}

/// The rig: angles −45° … 45° every 5°, each bladder in turn filled to 0 … 100 % of the range
/// in six levels with the other drained, 1 s per level (eight pressure time constants), the
/// load cell read once at the end of each.
pub fn identify(rig: &mut Rig) -> Option<TorqueModel> {
    let (lo, hi) = rig.limits();
    let mut readings = Vec::new();
    for k in -9..=9 {
        let th = (5.0 * k as f64).to_radians();
        rig.clamp(Some(th));
        for bladder in 0..2 {
            rig.drain(1.0);
            for level in 0..6 {
                let p = lo + (hi - lo) * level as f64 / 5.0;
                let (a, b) = if bladder == 0 { (p, lo) } else { (lo, p) };
                // The gauges' last reading (noisy) and the load cell's, at the settled
                // pressures; the angle is the clamp's, known exactly.
                let s = rig.hold(a, b, 1.0);
                let last = s[s.len() - 1];
                readings.push(Reading {
                    theta: th,
                    p0: last.p0,
                    p1: last.p1,
                    tau: rig.load_cell(),
                });
            }
        }
    }
    rig.clamp(None);
    fit(&readings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::{Noise, Rig};

    #[test]
    fn recovers_beta_and_the_stiffening_on_noise_free_data() {
        let truth = TorqueModel {
            beta0: 0.11,
            beta1: 0.07,
            k_sm: 1.4,
            m: 0.03,
        };
        let mut r = Vec::new();
        for k in -9..=9 {
            let th = (5.0 * k as f64).to_radians();
            for p in [0.0, 5.0, 10.0, 15.0, 20.0, 25.0] {
                for (p0, p1) in [(p, 0.0), (0.0, p)] {
                    r.push(Reading {
                        theta: th,
                        p0,
                        p1,
                        tau: truth.torque(th, p0, p1),
                    });
                }
            }
        }
        let m = fit(&r).unwrap();
        for (got, want) in [
            (m.beta0, truth.beta0),
            (m.beta1, truth.beta1),
            (m.k_sm, truth.k_sm),
            (m.m, truth.m),
        ] {
            assert!((got - want).abs() < 1e-9 * want.abs().max(1.0), "{m:?}");
        }
    }

    #[test]
    fn the_load_cell_rig_reads_the_simulated_joints_bladders() {
        // The default joint: β0 = β1 = 0.09 N·m/psi; its stiffness 1.2 N·m/rad at a total
        // pressure of 25 psi, 0.016 N·m/rad less per psi below — the rig fills one bladder at
        // a time (total 0–25 psi), so its K_sm is the average, about 1.0, not 1.2.
        let plant = crate::plant::build("soft-joint", &[]).unwrap();
        let mut rig = Rig::new(plant.as_ref(), 1.0 / 300.0, Noise::default(), 9).unwrap();
        let m = identify(&mut rig).unwrap();
        assert!(
            (m.beta0 - 0.09).abs() < 0.02 * 0.09 && (m.beta1 - 0.09).abs() < 0.02 * 0.09,
            "{m:?}"
        );
        assert!((m.k_sm - 1.0).abs() < 0.05, "{m:?}");
        // The stiffening beyond 15°: the joint's 0.02 N·m/rad per degree (softplus corner).
        assert!((m.m - 0.02).abs() < 0.004, "{m:?}");
    }
}
