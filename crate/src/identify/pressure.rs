//! Eq. (3.4)'s pressure dynamics Ṗ = −aP + bP_D from pressure steps (thesis section 3.2,
//! Fig. 3.3: one bladder held while the other's commanded pressure steps).
//!
//! Fit: the exact discretisation at the sample period h, P[k+1] = φ P[k] + γ P_D[k] with
//! φ = e^{−ah}, γ = (b/a)(1 − φ), by least squares over both bladders' samples; then
//! a = −ln φ / h, b = γ a / (1 − φ). Fill and drain rates are taken equal, as the thesis does.

use super::{least_squares, Rig, Sample};

/// Identified a, b (1/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PressureModel {
    pub a: f64,
    pub b: f64,
}

/// a, b from the fitted (φ, γ) of P[k+1] = φ P[k] + γ P_D[k].
fn from_discrete(rows: &[Vec<f64>], y: &[f64], h: f64) -> Option<PressureModel> {
    let c = least_squares(rows, y)?;
    let (phi, gamma) = (c[0], c[1]);
    if !(phi > 0.0 && phi < 1.0) {
        return None;
    }
    let a = -crate::math::ln(phi) / h;
    Some(PressureModel {
        a,
        b: gamma * a / (1.0 - phi),
    })
}

/// Fit a, b to one bladder's series: (P[k], P_D[k]) → P[k+1].
pub fn fit(p: &[f64], pd: &[f64], h: f64) -> Option<PressureModel> {
    let n = p.len().min(pd.len()).saturating_sub(1);
    let rows: Vec<Vec<f64>> = (0..n).map(|k| vec![p[k], pd[k]]).collect();
    from_discrete(&rows, &p[1..=n], h)
}

/// The experiment: from drained, bladder 1 held at mid-range while bladder 0 steps up to 80 %
/// and down to 20 % of the range, then the same with the roles swapped; 1.5 s per level
/// (twelve time constants at a = 8 /s). The fit pools both bladders.
pub fn identify(rig: &mut Rig) -> Option<PressureModel> {
    let (lo, hi) = rig.limits();
    let (mid, up, down) = (0.5 * (lo + hi), lo + 0.8 * (hi - lo), lo + 0.2 * (hi - lo));
    rig.drain(1.5);
    let mut s: Vec<Sample> = Vec::new();
    for (a, b) in [(up, mid), (down, mid), (mid, up), (mid, down)] {
        s.extend(rig.hold(a, b, 1.5));
    }
    let (mut rows, mut y) = (Vec::new(), Vec::new());
    for w in s.windows(2) {
        rows.push(vec![w[0].p0, w[0].pd0]);
        y.push(w[1].p0);
        rows.push(vec![w[0].p1, w[0].pd1]);
        y.push(w[1].p1);
    }
    from_discrete(&rows, &y, rig.h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::{Noise, Rig};

    #[test]
    fn recovers_a_and_b_of_exact_first_order_data() {
        // Synthetic: a = 5, b = 4 (static gain 0.8), exact discretisation.
        let (a, b, h) = (5.0f64, 4.0f64, 0.01);
        let phi = (-a * h).exp();
        let mut p = vec![0.0];
        let mut pd = Vec::new();
        for k in 0..600 {
            let cmd = if k < 300 { 20.0 } else { 6.0 };
            pd.push(cmd);
            let last = *p.last().unwrap();
            p.push(phi * last + b / a * (1.0 - phi) * cmd);
        }
        pd.push(6.0);
        let m = fit(&p, &pd, h).unwrap();
        assert!((m.a - a).abs() < 1e-9 && (m.b - b).abs() < 1e-9, "{m:?}");
    }

    #[test]
    fn the_bench_finds_the_simulated_joints_pressure_pole_through_noise() {
        let plant = crate::plant::build(
            "soft-joint",
            &[("a".into(), "6".into()), ("b".into(), "5.5".into())],
        )
        .unwrap();
        let mut rig = Rig::new(plant.as_ref(), 1.0 / 300.0, Noise::default(), 3).unwrap();
        let m = identify(&mut rig).unwrap();
        // Noise on the regressor biases φ slightly towards 0: a few per cent.
        assert!((m.a - 6.0).abs() < 0.05 * 6.0, "{m:?}");
        assert!((m.b / m.a - 5.5 / 6.0).abs() < 0.01, "{m:?}");
    }
}
