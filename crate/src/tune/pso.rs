//! Particle swarm optimisation exactly as paper 2's Algorithm 1 (Table 2's settings as
//! defaults), written as ask/tell so a caller can evaluate each iteration's agents in
//! parallel.
//!
//! - Initialisation (steps 3–6): positions uniform in the bounds, velocities zero (the paper
//!   does not say; zero is the common choice and keeps the first move a pure attraction);
//!   every agent is evaluated, p_best = its position, g_best = the best of them.
//! - Each iteration t = 1 … T (step 7): for every agent i and dimension d, with fresh
//!   r1, r2 ~ U(0, 1), eq. (16) v ← w(t) v + c1 r1 (p_best,i − x) + c2 r2 (g_best − x) and
//!   eq. (17) x ← x + v; then all agents are evaluated, each p_best updated, and g_best
//!   updated once after the whole swarm (step 7-c: a synchronous swarm, which is also what
//!   makes the result independent of evaluation order).
//! - Inertia w(t) = w̄ − (w̄ − w̲)(t − 1)/(T − 1): 0.7 at the first update, 0.2 at the last
//!   ("falling linearly from 0.7 to 0.2"; the printed formula lost its operators).
//! - Bounds (the paper does not say how it keeps agents inside): positions live in the unit
//!   cube of [`super::space`]; a velocity component is limited to the full range (|v| ≤ 1)
//!   and a position that leaves the cube is put back on the wall with that velocity component
//!   zeroed ("absorbing walls"), so an optimum on a bound is reachable and nothing is
//!   evaluated outside the bounds.
//! - Random numbers: one seeded ChaCha generator (`ChaCha12Rng`), drawn in a fixed order (agents,
//!   then dimensions, r1 before r2), so a seed fixes the whole run on every platform.
//!
//! Ties keep the earlier agent, and an update needs a strictly smaller cost.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

/// Table 2's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct PsoSettings {
    pub agents: usize,
    pub iterations: usize,
    pub w_max: f64,
    pub w_min: f64,
    pub c1: f64,
    pub c2: f64,
    pub seed: u64,
}

impl Default for PsoSettings {
    fn default() -> Self {
        Self {
            agents: 10,
            iterations: 100,
            w_max: 0.7,
            w_min: 0.2,
            c1: 2.0,
            c2: 2.0,
            seed: 1,
        }
    }
}

pub struct Pso {
    s: PsoSettings,
    n: usize,
    rng: ChaCha12Rng,
    x: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    pbest: Vec<(Vec<f64>, f64)>,
    gbest: (Vec<f64>, f64),
    /// Iterations done (0 = only the initial swarm).
    t: usize,
    started: bool,
}

impl Pso {
    pub fn new(n: usize, s: PsoSettings) -> Self {
        Self {
            rng: ChaCha12Rng::seed_from_u64(s.seed),
            n,
            x: Vec::new(),
            v: vec![vec![0.0; n]; s.agents],
            pbest: Vec::new(),
            gbest: (vec![0.5; n], f64::INFINITY),
            t: 0,
            started: false,
            s,
        }
    }

    /// Inertia weight of update t (1-based).
    pub fn inertia(&self, t: usize) -> f64 {
        let s = &self.s;
        if s.iterations <= 1 {
            return s.w_max;
        }
        s.w_max - (s.w_max - s.w_min) * (t - 1) as f64 / (s.iterations - 1) as f64
    }

    /// The next positions to evaluate (unit cube), or `None` when the last iteration is done.
    pub fn ask(&mut self) -> Option<Vec<Vec<f64>>> {
        if !self.started {
            self.x = (0..self.s.agents)
                .map(|_| (0..self.n).map(|_| self.rng.random::<f64>()).collect())
                .collect();
            return Some(self.x.clone());
        }
        if self.t >= self.s.iterations {
            return None;
        }
        let w = self.inertia(self.t + 1);
        for i in 0..self.s.agents {
            for d in 0..self.n {
                let r1: f64 = self.rng.random();
                let r2: f64 = self.rng.random();
                let x = self.x[i][d];
                let v = w * self.v[i][d]
                    + self.s.c1 * r1 * (self.pbest[i].0[d] - x)
                    + self.s.c2 * r2 * (self.gbest.0[d] - x);
                let v = v.clamp(-1.0, 1.0);
                let nx = x + v;
                if !(0.0..=1.0).contains(&nx) {
                    self.x[i][d] = nx.clamp(0.0, 1.0);
                    self.v[i][d] = 0.0;
                } else {
                    self.x[i][d] = nx;
                    self.v[i][d] = v;
                }
            }
        }
        Some(self.x.clone())
    }

    /// Costs of the positions of the last `ask`, in the same order. Returns true: every
    /// batch is one whole iteration.
    pub fn tell(&mut self, costs: &[f64]) -> bool {
        assert_eq!(costs.len(), self.s.agents, "one cost per agent");
        if !self.started {
            self.started = true;
            self.pbest = self.x.iter().cloned().zip(costs.iter().copied()).collect();
        } else {
            self.t += 1;
            for (i, &c) in costs.iter().enumerate() {
                if c < self.pbest[i].1 {
                    self.pbest[i] = (self.x[i].clone(), c);
                }
            }
        }
        for (p, c) in &self.pbest {
            if *c < self.gbest.1 {
                self.gbest = (p.clone(), *c);
            }
        }
        true
    }

    /// g_best and its cost.
    pub fn best(&self) -> (&[f64], f64) {
        (&self.gbest.0, self.gbest.1)
    }

    /// Iterations completed (the initial swarm is iteration 0).
    pub fn iteration(&self) -> usize {
        self.t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn minimise(f: impl Fn(&[f64]) -> f64, n: usize, s: PsoSettings) -> (Vec<f64>, f64, Vec<f64>) {
        let mut p = Pso::new(n, s);
        let mut trace = Vec::new();
        while let Some(xs) = p.ask() {
            assert!(
                xs.iter().flatten().all(|x| (0.0..=1.0).contains(x)),
                "left the box"
            );
            let c: Vec<f64> = xs.iter().map(|x| f(x)).collect();
            p.tell(&c);
            trace.push(p.best().1);
        }
        let (x, c) = p.best();
        (x.to_vec(), c, trace)
    }

    #[test]
    fn sphere_with_the_optimum_inside_and_on_a_bound() {
        // Minimum at (0.3, 1.0): the second coordinate on the upper wall.
        let f = |x: &[f64]| (x[0] - 0.3).powi(2) + (x[1] - 1.4).powi(2);
        let (x, c, trace) = minimise(f, 2, PsoSettings::default());
        assert!((x[0] - 0.3).abs() < 1e-4, "{x:?}");
        assert_eq!(x[1], 1.0, "absorbing wall reached exactly");
        assert!((c - 0.16).abs() < 1e-7, "{c}");
        assert!(
            trace.windows(2).all(|w| w[1] <= w[0]),
            "g_best never worsens"
        );
        assert_eq!(trace.len(), 101, "initial swarm + 100 iterations");
    }

    #[test]
    fn rosenbrock_and_determinism() {
        // Rosenbrock on [-2, 2]²: the unit cube maps to it; minimum 0 at (1, 1) ↦ (0.75, 0.75).
        let f = |u: &[f64]| {
            let (a, b) = (4.0 * u[0] - 2.0, 4.0 * u[1] - 2.0);
            (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2)
        };
        let s = PsoSettings {
            agents: 30,
            iterations: 300,
            ..Default::default()
        };
        let (x, c, _) = minimise(f, 2, s.clone());
        assert!(c < 1e-6, "cost {c}");
        assert!(
            (x[0] - 0.75).abs() < 1e-3 && (x[1] - 0.75).abs() < 1e-3,
            "{x:?}"
        );
        let again = minimise(f, 2, s.clone());
        assert_eq!(again.0, x);
        let other = minimise(f, 2, PsoSettings { seed: 2, ..s });
        assert_ne!(other.0, x, "another seed, another swarm");
    }

    #[test]
    fn inertia_falls_from_w_max_to_w_min() {
        let p = Pso::new(1, PsoSettings::default());
        assert_eq!(p.inertia(1), 0.7);
        assert!((p.inertia(100) - 0.2).abs() < 1e-15);
    }
}
