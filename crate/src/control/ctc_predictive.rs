//! Computed torque with predictive PD gains — paper 3, sections 3–4, eqs. (21)–(32).
//!
//! The law is eq. (24), τ = M(θ)(θ̈_d + K_d ė + K_p e) + C(θ, θ̇)θ̇ + T, on the controller's
//! model ([`super::ctc_pd::CtcLaw`]). Its gains come from a one-step prediction: with the
//! joint's acceleration u held over a horizon h, eq. (25) predicts θ(t+h) = θ + θ̇h + ½uh² and
//! θ̇(t+h) = θ̇ + uh; minimising eq. (26), J = e²(t+h) + ρ ė²(t+h) (the extraction lost the dot
//! of the second term), over u gives u = k1 e + k2 ė with eq. (27):
//!
//!   k1 = 2/(h² + 4ρ),  k2 = (2h² + 4ρ)/(h³ + 4ρh)
//!
//! (k3, k4 for joint 2, as the paper numbers them). With the θ̈_d feed-forward each joint's
//! error then obeys ë + k2 ė + k1 e = 0 on the nominal model, for any reference — eq. (28)'s
//! second-order system with ω² = k1 and 2ζω = k2 (eq. 29).
//!
//! The gains are entered either as (h, ρ) per joint, or as the (ζ, ω) the closed loop should
//! have: eq. (30) gives ρ = (2 − ω²h²)/(4ω²), and substituting it into eq. (29) leaves
//! (ωh)² − 4ζ(ωh) + 2 = 0, eq. (31): ωh = 2ζ ± √(4ζ² − 2). Real roots need ζ ≥ 1/√2; the root
//! with the minus sign gives ρ > 0 for every ζ > 1/√2 (the plus root always gives ρ ≤ 0), so
//! that is the one taken. The printed condition (32), 2(4ζ² − 2) − ζ√(4ζ² − 2) < 0, does not
//! follow from (29)–(31) — it would allow only 0.707 < ζ < 0.730 and reject a critically
//! damped loop, whose weight ρ = (2 − (2 − √2)²)/(4ω²) is positive — so ρ > 0 is checked
//! directly: ζ ≤ 1/√2 (a lightly damped loop) has no positive weight and is refused, naming
//! `controller.zeta`.

use super::ctc_pd::CtcLaw;
use super::{per_joint, ControlContext, Controller, Measurement, SolveStats};
use crate::params::{ConfigError, Params};
use crate::reference::Reference;
use serde_json::json;

crate::choice! {
    /// How the predictive gains are entered.
    pub enum GainEntry {
        /// Prediction horizon h and weight ρ per joint (eq. 27).
        Horizon = "horizon",
        /// Closed-loop damping ratio ζ and natural frequency ω per joint (eqs. 29–31).
        Damping = "damping",
    }
}

crate::params! {
    /// Paper 3 gives no numbers for h, ρ, ζ or ω. The defaults, h = 30 ms and ρ = 0.001 s²,
    /// put each error loop at ω ≈ 20.2 rad/s, ζ ≈ 0.98 — close to `ctc-pd`'s poles at −20,
    /// so the two controllers can be compared on the same footing; (ζ, ω) = (1, 20) is the
    /// critically damped equivalent.
    pub struct CtcPredictiveParams {
        /// Which of (h, ρ) or (ζ, ω) sets the gains.
        entry: GainEntry = GainEntry::Horizon, "", [0, 0];
        /// Prediction horizon h per joint (eq. 25).
        h: Vec<f64> = vec![0.03], "s", [1e-6, 100.0];
        /// Weight ρ of the predicted rate error per joint (eq. 26).
        rho: Vec<f64> = vec![0.001], "s²", [0.0, 1e4];
        /// Desired damping ratio ζ per joint (> 1/√2 for a positive weight).
        zeta: Vec<f64> = vec![1.0], "", [0.0, 100.0];
        /// Desired natural frequency ω per joint.
        omega: Vec<f64> = vec![20.0], "rad/s", [1e-6, 1e5];
    }
}

/// Eq. (27): (k1, k2) of one joint from its horizon and weight.
pub fn gains(h: f64, rho: f64) -> (f64, f64) {
    let d = h * h + 4.0 * rho;
    (
        2.0 / d,
        (2.0 * h * h + 4.0 * rho) / (h * h * h + 4.0 * rho * h),
    )
}

/// Eqs. (29)–(31): the (h, ρ) that give damping ζ and natural frequency ω, with ρ > 0;
/// `Err` if there is none (ζ ≤ 1/√2).
pub fn horizon_for(zeta: f64, omega: f64) -> Result<(f64, f64), String> {
    let disc = 4.0 * zeta * zeta - 2.0;
    if !(disc > 0.0) {
        return Err(format!(
            "ζ = {zeta} has no positive weight ρ: eq. (31) needs ζ > 1/√2 ≈ 0.7071 (ζ = 1/√2 gives ρ = 0)"
        ));
    }
    let lambda = 2.0 * zeta - disc.sqrt();
    let h = lambda / omega;
    let rho = (2.0 - lambda * lambda) / (4.0 * omega * omega);
    Ok((h, rho))
}

pub struct CtcPredictive {
    p: CtcPredictiveParams,
    law: CtcLaw,
    h: Vec<f64>,
    rho: Vec<f64>,
    k: Vec<(f64, f64)>,
}

impl Controller for CtcPredictive {
    fn reset(&mut self, _x0: &[f64], _u0: &[f64]) {}

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        self.law.compute(m, r, u)
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut j = serde_json::Map::new();
        j.insert("entry".into(), json!(self.p.entry.as_str()));
        j.insert("h".into(), json!(self.h));
        j.insert("rho".into(), json!(self.rho));
        // The loop each joint gets: ω = √k1, ζ = k2/(2ω).
        let omega: Vec<f64> = self.k.iter().map(|k| k.0.sqrt()).collect();
        let zeta: Vec<f64> = self
            .k
            .iter()
            .zip(&omega)
            .map(|(k, w)| k.1 / (2.0 * w))
            .collect();
        j.insert("zeta".into(), json!(zeta));
        j.insert("omega".into(), json!(omega));
        // The paper's numbering: k1, k2 for joint 1, k3, k4 for joint 2, …
        for (i, (kp, kd)) in self.k.iter().enumerate() {
            j.insert(format!("k{}", 2 * i + 1), json!(kp));
            j.insert(format!("k{}", 2 * i + 2), json!(kd));
        }
        j
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = CtcPredictiveParams::from_overrides("controller", o)?;
    let n = ctx.model.info().joints.len();
    let (h, rho) = match p.entry {
        GainEntry::Horizon => (
            per_joint("controller.h", &p.h, n)?,
            per_joint("controller.rho", &p.rho, n)?,
        ),
        GainEntry::Damping => {
            let zeta = per_joint("controller.zeta", &p.zeta, n)?;
            let omega = per_joint("controller.omega", &p.omega, n)?;
            let mut h = Vec::new();
            let mut rho = Vec::new();
            for j in 0..n {
                let (hj, rj) = horizon_for(zeta[j], omega[j]).map_err(|m| {
                    ConfigError::new("controller.zeta", format!("joint {}: {m}", j + 1))
                })?;
                h.push(hj);
                rho.push(rj);
            }
            (h, rho)
        }
    };
    let k: Vec<(f64, f64)> = h.iter().zip(&rho).map(|(&h, &r)| gains(h, r)).collect();
    let law = CtcLaw::new(
        ctx.model,
        k.iter().map(|k| k.0).collect(),
        k.iter().map(|k| k.1).collect(),
    );
    Ok(Box::new(CtcPredictive { p, law, h, rho, k }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_minimise_the_predicted_cost_of_eq26() {
        // Minimise J(u) = (e + ė h − ½uh²)² + ρ(ė − uh)² numerically over u, independently of
        // eq. (27), and compare with u = k1 e + k2 ė.
        for (h, rho, e, ed) in [
            (0.03, 0.001, 0.2, -1.0),
            (0.5, 0.0, -1.0, 0.3),
            (0.1, 2.0, 0.7, 0.7),
        ] {
            let j = |u: f64| (e + ed * h - 0.5 * u * h * h).powi(2) + rho * (ed - u * h).powi(2);
            let (mut a, mut b) = (-1e7, 1e7);
            for _ in 0..300 {
                let (m1, m2) = (a + (b - a) / 3.0, b - (b - a) / 3.0);
                if j(m1) < j(m2) {
                    b = m2
                } else {
                    a = m1
                }
            }
            let (k1, k2) = gains(h, rho);
            let u = k1 * e + k2 * ed;
            assert!(
                (u - 0.5 * (a + b)).abs() < 1e-6 * u.abs().max(1.0),
                "h {h} ρ {rho}: {u} vs {}",
                0.5 * (a + b)
            );
        }
        // The defaults: ω ≈ 20.2 rad/s, ζ ≈ 0.98.
        let (k1, k2) = gains(0.03, 0.001);
        assert!((k1 - 2.0 / 0.0049).abs() < 1e-9);
        assert!(
            ((k1.sqrt()) - 20.203).abs() < 1e-3 && (k2 / (2.0 * k1.sqrt()) - 0.9766).abs() < 1e-3
        );
    }

    #[test]
    fn zeta_omega_round_trip_and_rejection() {
        for (z, w) in [(1.0, 20.0), (0.75, 5.0), (3.0, 100.0), (0.7072, 1.0)] {
            let (h, rho) = horizon_for(z, w).unwrap();
            assert!(rho > 0.0 && h > 0.0, "{z}, {w}");
            let (k1, k2) = gains(h, rho);
            assert!((k1.sqrt() - w).abs() < 1e-9 * w, "ω: {} vs {w}", k1.sqrt());
            assert!(
                (k2 / (2.0 * k1.sqrt()) - z).abs() < 1e-9,
                "ζ: {} vs {z}",
                k2 / (2.0 * k1.sqrt())
            );
        }
        // Critically damped is allowed (the printed eq. 32 would refuse it).
        assert!(horizon_for(1.0, 10.0).unwrap().1 > 0.0);
        for z in [0.7, 0.5, 0.0, 1.0 / 2f64.sqrt()] {
            assert!(horizon_for(z, 10.0).unwrap_err().contains("1/√2"), "{z}");
        }
    }
}
