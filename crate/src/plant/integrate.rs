//! Classic fourth-order Runge–Kutta with a reusable workspace (no allocation per step): the
//! integrator of a plant's ODE, shared by the runner, the identification rig and controllers
//! that simulate their own model.

use super::Plant;

pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Rk4 {
    pub fn new(n: usize) -> Self {
        Self {
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            tmp: vec![0.0; n],
        }
    }

    /// Advance x by one step h with u and d held.
    pub fn step(&mut self, p: &dyn Plant, x: &mut [f64], u: &[f64], d: &[f64], h: f64) {
        self.step_with(|x, dx| p.f(x, u, d, dx), x, h);
    }

    /// Advance x by one step h of ẋ = f(x) (a modified model, e.g. with joints locked).
    pub fn step_with(&mut self, mut f: impl FnMut(&[f64], &mut [f64]), x: &mut [f64], h: f64) {
        let n = x.len();
        f(x, &mut self.k1);
        for i in 0..n {
            self.tmp[i] = x[i] + 0.5 * h * self.k1[i];
        }
        f(&self.tmp, &mut self.k2);
        for i in 0..n {
            self.tmp[i] = x[i] + 0.5 * h * self.k2[i];
        }
        f(&self.tmp, &mut self.k3);
        for i in 0..n {
            self.tmp[i] = x[i] + h * self.k3[i];
        }
        f(&self.tmp, &mut self.k4);
        for i in 0..n {
            x[i] += h / 6.0 * (self.k1[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
        }
    }
}
