//! The steady-state angle map θ_ss(P0, P1) (thesis section 3.1, Fig. 3.1) and its tangent
//! plane (section 3.2, eq. (3.7), Fig. 3.4).
//!
//! Experiment, as the thesis ran it: for each pressure pair of a grid, drain both bladders
//! completely, command the pair, wait for the joint to settle, record the angle. Draining
//! between points makes every point approached from the same side, so the hysteresis shifts
//! the whole map alike instead of scattering it.
//!
//! Tangent plane: the thesis smooths the measured surface (MATLAB `interp2`, cubic, four times
//! denser) and takes the tangent plane θ = α1 + α2 P0 + α3 P1 at the operating point. We fit a
//! cubic surface to the grid points around it by weighted least squares (Gaussian weights
//! of one grid step's width) — a local polynomial smoother, which averages the measurement
//! noise as a spline through every noisy point would not — and take its plane at the point.

use super::{least_squares, Rig};

/// A measured map on the grid p0 × p1: `theta[i][j]` at (p0[i], p1[j]).
#[derive(Clone, Debug, PartialEq)]
pub struct SteadyMap {
    pub p0: Vec<f64>,
    pub p1: Vec<f64>,
    pub theta: Vec<Vec<f64>>,
}

/// θ = α1 + α2 P0 + α3 P1 (eq. 3.7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub alpha1: f64,
    pub alpha2: f64,
    pub alpha3: f64,
}

impl Plane {
    pub fn at(&self, p0: f64, p1: f64) -> f64 {
        self.alpha1 + self.alpha2 * p0 + self.alpha3 * p1
    }
}

/// Measure the map on `grid` × `grid` with `measure(P0, P1)` → steady angle.
pub fn identify_with(grid: &[f64], mut measure: impl FnMut(f64, f64) -> f64) -> SteadyMap {
    let theta = grid
        .iter()
        .map(|&a| grid.iter().map(|&b| measure(a, b)).collect())
        .collect();
    SteadyMap {
        p0: grid.to_vec(),
        p1: grid.to_vec(),
        theta,
    }
}

/// Drain 1.5 s, hold the pair 3 s (five decay times of the default joint's ring-down, 24 of
/// the pressure pole at the design lag), both longer on slower valves
/// ([`Rig::extra_settle`]); average the angle over the last 0.5 s; on an `n` × `n` grid
/// spanning the valves' range.
pub fn identify(rig: &mut Rig, n: usize) -> SteadyMap {
    let (lo, hi) = rig.limits();
    let grid: Vec<f64> = (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1).max(1) as f64)
        .collect();
    identify_with(&grid, |a, b| {
        let extra = rig.extra_settle();
        rig.drain(1.5 + extra);
        let s = rig.hold(a, b, 3.0 + extra);
        let tail = &s[s.len() - (0.5 / rig.h).round() as usize..];
        tail.iter().map(|x| x.theta).sum::<f64>() / tail.len() as f64
    })
}

impl SteadyMap {
    /// Grid step (the smoother's length scale).
    fn step(&self) -> f64 {
        let d = |v: &[f64]| {
            if v.len() > 1 {
                (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64
            } else {
                1.0
            }
        };
        0.5 * (d(&self.p0) + d(&self.p1))
    }

    /// The smoothed surface's local cubic fit at (p0, p1): [c0, c1, c2, …] in
    /// θ ≈ c0 + c1 δ0 + c2 δ1 + (second- and third-order terms), δ = P − (p0, p1). Cubic, not
    /// quadratic: a sigmoid's third derivative would otherwise bias the slope by ~10 % (the
    /// test's map); a one-step bandwidth keeps the fourth-order bias of the value under 0.2°.
    fn local_fit(&self, p0: f64, p1: f64) -> Option<Vec<f64>> {
        let bw = 1.0 * self.step();
        let (mut rows, mut y) = (Vec::new(), Vec::new());
        for (i, &a) in self.p0.iter().enumerate() {
            for (j, &b) in self.p1.iter().enumerate() {
                let (d0, d1) = (a - p0, b - p1);
                let w = crate::math::exp(-0.5 * (d0 * d0 + d1 * d1) / (bw * bw)).sqrt();
                if w < 1e-4 {
                    continue;
                }
                rows.push(vec![
                    w,
                    w * d0,
                    w * d1,
                    w * d0 * d0,
                    w * d0 * d1,
                    w * d1 * d1,
                    w * d0 * d0 * d0,
                    w * d0 * d0 * d1,
                    w * d0 * d1 * d1,
                    w * d1 * d1 * d1,
                ]);
                y.push(w * self.theta[i][j]);
            }
        }
        least_squares(&rows, &y)
    }

    /// The tangent plane of the smoothed map at (p0, p1) (eq. 3.7).
    pub fn tangent_plane(&self, p0: f64, p1: f64) -> Option<Plane> {
        let c = self.local_fit(p0, p1)?;
        Some(Plane {
            alpha1: c[0] - c[1] * p0 - c[2] * p1,
            alpha2: c[1],
            alpha3: c[2],
        })
    }

    /// The smoothed map's value at (p0, p1).
    pub fn value(&self, p0: f64, p1: f64) -> Option<f64> {
        self.local_fit(p0, p1).map(|c| c[0])
    }
}

/// The smoothed map as a C¹ surface: at every grid node the local fit's value, slopes and
/// twist, joined by bicubic Hermite patches — the thesis's `interp2` (cubic) on the smoothed
/// surface, here evaluable on dual numbers, so a model built on it has exact Jacobians: its
/// tangent plane (eq. 3.7) at any pressures.
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothMap {
    p0: Vec<f64>,
    p1: Vec<f64>,
    /// [value, ∂/∂P0, ∂/∂P1, ∂²/∂P0∂P1] per node, `[i][j]`.
    nodes: Vec<Vec<[f64; 4]>>,
}

impl SmoothMap {
    pub fn new(map: &SteadyMap) -> Option<Self> {
        let mut nodes = Vec::with_capacity(map.p0.len());
        for &a in &map.p0 {
            let mut row = Vec::with_capacity(map.p1.len());
            for &b in &map.p1 {
                let c = map.local_fit(a, b)?;
                row.push([c[0], c[1], c[2], c[4]]);
            }
            nodes.push(row);
        }
        Some(Self {
            p0: map.p0.clone(),
            p1: map.p1.clone(),
            nodes,
        })
    }

    fn cell(grid: &[f64], v: f64) -> usize {
        let n = grid.len();
        let mut i = 0;
        while i + 2 < n && v >= grid[i + 1] {
            i += 1;
        }
        i
    }

    /// θ_ss at (p0, p1); outside the grid the edge patches extend.
    pub fn eval<T: crate::math::Scalar>(&self, p0: T, p1: T) -> T {
        let (i, j) = (Self::cell(&self.p0, p0.re()), Self::cell(&self.p1, p1.re()));
        let (dx, dy) = (self.p0[i + 1] - self.p0[i], self.p1[j + 1] - self.p1[j]);
        let u = (p0 - self.p0[i]) / dx;
        let v = (p1 - self.p1[j]) / dy;
        let one = T::from(1.0);
        // Hermite basis: H0 = 2t³ − 3t² + 1, H1 = −2t³ + 3t², G0 = t³ − 2t² + t, G1 = t³ − t².
        let h = |t: T| {
            let (t2, t3) = (t * t, t * t * t);
            (
                t3 * 2.0 - t2 * 3.0 + one,
                t3 * -2.0 + t2 * 3.0,
                t3 - t2 * 2.0 + t,
                t3 - t2,
            )
        };
        let (hu0, hu1, gu0, gu1) = h(u);
        let (hv0, hv1, gv0, gv1) = h(v);
        let mut out = T::from(0.0);
        for (a, hu, gu) in [(0, hu0, gu0), (1, hu1, gu1)] {
            for (b, hv, gv) in [(0, hv0, gv0), (1, hv1, gv1)] {
                let n = self.nodes[i + a][j + b];
                out += hu * hv * n[0]
                    + gu * hv * (n[1] * dx)
                    + hu * gv * (n[2] * dy)
                    + gu * gv * (n[3] * dx * dy);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::{Noise, Rig};

    #[test]
    fn recovers_a_known_synthetic_map_and_its_tangent_plane_through_noise() {
        // A sigmoid-shaped map like Fig. 3.2's: θ = 1.2 tanh(0.08 (P0 − P1)) + 0.004 (P0 + P1),
        // measured with 0.1° noise on a 11 × 11 grid over 0–25 psi.
        let f = |a: f64, b: f64| 1.2 * (0.08 * (a - b)).tanh() + 0.004 * (a + b);
        let grid: Vec<f64> = (0..11).map(|i| 2.5 * i as f64).collect();
        let mut rng = 12345u64;
        let mut noise = || {
            rng = rng
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0 * 0.1f64.to_radians()
        };
        let map = identify_with(&grid, |a, b| f(a, b) + noise());
        for (p0, p1) in [(12.5, 12.5), (15.0, 10.0), (8.0, 14.0)] {
            let pl = map.tangent_plane(p0, p1).unwrap();
            let (g0, g1) = (
                1.2 * 0.08 / (0.08 * (p0 - p1)).cosh().powi(2) + 0.004,
                -1.2 * 0.08 / (0.08 * (p0 - p1)).cosh().powi(2) + 0.004,
            );
            assert!(
                (pl.alpha2 - g0).abs() < 0.05 * g0.abs(),
                "∂θ/∂P0 at ({p0}, {p1}): {} vs {g0}",
                pl.alpha2
            );
            assert!(
                (pl.alpha3 - g1).abs() < 0.05 * g1.abs(),
                "∂θ/∂P1 at ({p0}, {p1}): {} vs {g1}",
                pl.alpha3
            );
            assert!(
                (pl.at(p0, p1) - f(p0, p1)).abs() < 0.2f64.to_radians(),
                "value at ({p0}, {p1}): {} vs {}",
                pl.at(p0, p1),
                f(p0, p1)
            );
        }
    }

    #[test]
    fn the_smoothed_surface_interpolates_the_fits_and_its_jet_slopes_are_the_tangent_plane() {
        let f = |a: f64, b: f64| 1.2 * (0.08 * (a - b)).tanh() + 0.004 * (a + b);
        let grid: Vec<f64> = (0..11).map(|i| 2.5 * i as f64).collect();
        let map = identify_with(&grid, f);
        let sm = SmoothMap::new(&map).unwrap();
        // At a node: the fit's value and slopes, exactly (Hermite data).
        let pl = map.tangent_plane(12.5, 10.0).unwrap();
        let mut x = [
            crate::jet::Jet::constant(12.5),
            crate::jet::Jet::constant(10.0),
        ];
        x[0].eps[0] = 1.0;
        x[1].eps[1] = 1.0;
        let j = sm.eval(x[0], x[1]);
        assert!((j.re - pl.at(12.5, 10.0)).abs() < 1e-12);
        assert!((j.eps[0] - pl.alpha2).abs() < 1e-12 && (j.eps[1] - pl.alpha3).abs() < 1e-12);
        // Between nodes: close to the map, and continuous across a cell edge.
        for (a, b) in [(11.3, 9.1), (3.7, 21.0), (18.8, 4.4)] {
            assert!(
                (sm.eval(a, b) - f(a, b)).abs() < 0.2f64.to_radians(),
                "({a}, {b}): {} vs {}",
                sm.eval(a, b),
                f(a, b)
            );
        }
        let e = 1e-9;
        assert!((sm.eval(12.5 - e, 11.0) - sm.eval(12.5 + e, 11.0)).abs() < 1e-8);
    }

    #[test]
    fn the_simulated_joints_map_matches_its_static_balance() {
        // On the soft joint: the drained-then-filled steady angle solves the static torque
        // balance β0 P0 − β1 P1 − K_s(θ, P) θ = z, z the hysteresis torque left by the fill
        // (≤ τ_h = 0.05 N·m: ≤ 0.05 / 1.2 rad ≈ 2.4° of offset at most).
        let plant = crate::plant::build("soft-joint", &[]).unwrap();
        let mut rig = Rig::new(plant.as_ref(), 1.0 / 300.0, Noise::NONE, 1).unwrap();
        // The lag the pressure experiment would have measured: the joint's own 1/a.
        rig.pressure_lag = 1.0 / plant.params_json()["a"].as_f64().unwrap();
        let map = identify(&mut rig, 6);
        let j = crate::plant::soft_joint::SoftJoint::new(Default::default()).unwrap();
        let act = j.actuator();
        for (i, &a) in map.p0.iter().enumerate() {
            for (k, &b) in map.p1.iter().enumerate() {
                let th = map.theta[i][k];
                let residual = act.torque(th, a, b);
                assert!(
                    residual.abs() <= 0.05 + 1e-3,
                    "({a}, {b}): θ {th}, τ residual {residual}"
                );
            }
        }
        // Monotone as a map should be: more P0 turns the joint one way, more P1 the other.
        assert!(map.theta[5][0] > map.theta[0][0] && map.theta[0][5] < map.theta[0][0]);
    }
}
