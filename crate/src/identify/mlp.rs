//! A small fully connected network, eqs. (3.19)–(3.20) of paper 4: sigmoid hidden layers, a
//! linear output layer, Xavier initialisation (Glorot & Bengio 2010), trained on the mean
//! squared error by Adam (Kingma & Ba 2015), as section 3.4 trains its network in TensorFlow.
//!
//! The forward pass is generic over [`Scalar`], so one evaluation in dual numbers gives the
//! network's exact derivatives with respect to its inputs (the gradients section 3.4 took by
//! central differences, eq. 3.27). Training uses the ordinary reverse pass ([`Mlp::backprop`]),
//! checked against finite differences in the tests. Parameters are one flat vector, layer by
//! layer, each layer's weights row-major (out × in) followed by its biases.

use crate::math::Scalar;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use serde::{Deserialize, Serialize};

/// The network: layer sizes (inputs first, one output last) and its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    pub sizes: Vec<usize>,
    pub params: Vec<f64>,
}

/// The logistic sigmoid of eq. (3.19), as ½(1 + tanh(z/2)) (no overflow for large |z|).
fn sigmoid<T: Scalar>(z: T) -> T {
    ((z * 0.5).tanh() + 1.0) * 0.5
}

impl Mlp {
    /// Xavier-uniform weights U(±√(6/(n_in + n_out))) and zero biases, from `seed`.
    pub fn new(sizes: &[usize], seed: u64) -> Self {
        assert!(sizes.len() >= 2 && sizes.iter().all(|&n| n > 0));
        let mut rng = ChaCha12Rng::seed_from_u64(seed);
        let mut params = Vec::new();
        for w in sizes.windows(2) {
            let (n_in, n_out) = (w[0], w[1]);
            let lim = (6.0 / (n_in + n_out) as f64).sqrt();
            params.extend((0..n_in * n_out).map(|_| lim * (2.0 * rng.random::<f64>() - 1.0)));
            params.extend(std::iter::repeat_n(0.0, n_out));
        }
        Self {
            sizes: sizes.to_vec(),
            params,
        }
    }

    /// Number of parameters a network of `sizes` has.
    pub fn count(sizes: &[usize]) -> usize {
        sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
    }

    /// Whether the parameters fit the sizes and are finite (for weights loaded from JSON).
    pub fn check(&self) -> Result<(), String> {
        if self.sizes.len() < 2 || self.sizes.contains(&0) {
            return Err(format!("layer sizes {:?} are not a network", self.sizes));
        }
        if *self.sizes.last().unwrap() != 1 {
            return Err("the network must have one output".into());
        }
        let n = Self::count(&self.sizes);
        if self.params.len() != n {
            return Err(format!(
                "layer sizes {:?} need {n} parameters, the weights have {}",
                self.sizes,
                self.params.len()
            ));
        }
        if self.params.iter().any(|p| !p.is_finite()) {
            return Err("a weight is not finite".into());
        }
        Ok(())
    }

    pub fn inputs(&self) -> usize {
        self.sizes[0]
    }

    /// The output for input `x` (any scalar type: dual numbers give its input derivatives).
    pub fn eval<T: Scalar>(&self, x: &[T]) -> T {
        debug_assert_eq!(x.len(), self.sizes[0]);
        let mut a: Vec<T> = x.to_vec();
        let mut off = 0;
        let last = self.sizes.len() - 2;
        for (l, w) in self.sizes.windows(2).enumerate() {
            let (n_in, n_out) = (w[0], w[1]);
            let (wm, b) = (
                &self.params[off..off + n_in * n_out],
                &self.params[off + n_in * n_out..],
            );
            let next: Vec<T> = (0..n_out)
                .map(|o| {
                    let mut z = T::from(b[o]);
                    for (i, ai) in a.iter().enumerate() {
                        z += *ai * wm[o * n_in + i];
                    }
                    if l == last {
                        z
                    } else {
                        sigmoid(z)
                    }
                })
                .collect();
            a = next;
            off += n_in * n_out + n_out;
        }
        a[0]
    }

    /// Adds d(½(f(x) − y)²)/dθ to `grad` (θ the parameters) and returns the residual f(x) − y:
    /// the forward pass keeping every layer's activations, then the reverse pass.
    pub fn backprop(&self, x: &[f64], y: f64, grad: &mut [f64]) -> f64 {
        let nl = self.sizes.len() - 1;
        let mut acts: Vec<Vec<f64>> = Vec::with_capacity(nl + 1);
        acts.push(x.to_vec());
        let mut offs = Vec::with_capacity(nl);
        let mut off = 0;
        for (l, w) in self.sizes.windows(2).enumerate() {
            let (n_in, n_out) = (w[0], w[1]);
            offs.push(off);
            let wm = &self.params[off..off + n_in * n_out];
            let b = &self.params[off + n_in * n_out..off + n_in * n_out + n_out];
            let prev = &acts[l];
            let next: Vec<f64> = (0..n_out)
                .map(|o| {
                    let z = b[o] + (0..n_in).map(|i| wm[o * n_in + i] * prev[i]).sum::<f64>();
                    if l == nl - 1 {
                        z
                    } else {
                        sigmoid(z)
                    }
                })
                .collect();
            acts.push(next);
            off += n_in * n_out + n_out;
        }
        let r = acts[nl][0] - y;
        // delta = dL/dz of the current layer.
        let mut delta = vec![r];
        for l in (0..nl).rev() {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let off = offs[l];
            let prev = &acts[l];
            for o in 0..n_out {
                for i in 0..n_in {
                    grad[off + o * n_in + i] += delta[o] * prev[i];
                }
                grad[off + n_in * n_out + o] += delta[o];
            }
            if l > 0 {
                let wm = &self.params[off..off + n_in * n_out];
                delta = (0..n_in)
                    .map(|i| {
                        let s = prev[i];
                        let back: f64 = (0..n_out).map(|o| wm[o * n_in + i] * delta[o]).sum();
                        back * s * (1.0 - s)
                    })
                    .collect();
            }
        }
        r
    }
}

/// Adam's state and settings (Kingma & Ba 2015, algorithm 1).
#[derive(Clone, Debug)]
pub struct Adam {
    pub rate: f64,
    beta1: f64,
    beta2: f64,
    eps: f64,
    m: Vec<f64>,
    v: Vec<f64>,
    t: i32,
}

impl Adam {
    /// Adam for `n` parameters with step size `rate` and the paper's β1 = 0.9, β2 = 0.999,
    /// ε = 1e-8 (TensorFlow's defaults too).
    pub fn new(n: usize, rate: f64) -> Self {
        Self {
            rate,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            m: vec![0.0; n],
            v: vec![0.0; n],
            t: 0,
        }
    }

    /// One step on `params` along the gradient `g`.
    pub fn step(&mut self, params: &mut [f64], g: &[f64]) {
        self.t += 1;
        let c1 = 1.0 - self.beta1.powi(self.t);
        let c2 = 1.0 - self.beta2.powi(self.t);
        for i in 0..params.len() {
            self.m[i] = self.beta1 * self.m[i] + (1.0 - self.beta1) * g[i];
            self.v[i] = self.beta2 * self.v[i] + (1.0 - self.beta2) * g[i] * g[i];
            let (mh, vh) = (self.m[i] / c1, self.v[i] / c2);
            params[i] -= self.rate * mh / (vh.sqrt() + self.eps);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    fn net() -> Mlp {
        let mut m = Mlp::new(&[3, 5, 4, 1], 7);
        // Non-zero biases, so their gradients are exercised too.
        for (i, p) in m.params.iter_mut().enumerate() {
            *p += 0.05 * ((i % 7) as f64 - 3.0);
        }
        m
    }

    #[test]
    fn backprop_matches_central_differences_of_the_loss() {
        let m = net();
        let (x, y) = ([0.3, -1.2, 0.8], 0.4);
        let mut g = vec![0.0; m.params.len()];
        m.backprop(&x, y, &mut g);
        let loss = |m: &Mlp| 0.5 * (m.eval(&x) - y).powi(2);
        for i in 0..m.params.len() {
            let (mut a, mut b) = (m.clone(), m.clone());
            a.params[i] += 1e-6;
            b.params[i] -= 1e-6;
            let fd = (loss(&a) - loss(&b)) / 2e-6;
            assert!(
                (g[i] - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                "param {i}: {} vs {fd}",
                g[i]
            );
        }
    }

    #[test]
    fn dual_numbers_give_the_input_derivatives() {
        let m = net();
        let x = [0.3, -1.2, 0.8];
        for k in 0..3 {
            let xd: Vec<Dual64> = x
                .iter()
                .enumerate()
                .map(|(i, &v)| {
                    if i == k {
                        Dual64::new(v, 1.0)
                    } else {
                        Dual64::from(v)
                    }
                })
                .collect();
            let d = m.eval(&xd).eps;
            let (mut a, mut b) = (x, x);
            a[k] += 1e-6;
            b[k] -= 1e-6;
            let fd = (m.eval(&a) - m.eval(&b)) / 2e-6;
            assert!((d - fd).abs() < 1e-8, "input {k}: {d} vs {fd}");
        }
    }

    #[test]
    fn adam_fits_a_smooth_function() {
        // y = sin(2x) on [−1, 1]: the network and optimiser together learn it.
        let mut m = Mlp::new(&[1, 12, 1], 3);
        let mut adam = Adam::new(m.params.len(), 0.02);
        let xs: Vec<f64> = (0..41).map(|i| -1.0 + i as f64 / 20.0).collect();
        let mse = |m: &Mlp| {
            xs.iter()
                .map(|&x| (m.eval(&[x]) - (2.0 * x).sin()).powi(2))
                .sum::<f64>()
                / 41.0
        };
        let before = mse(&m);
        for _ in 0..3000 {
            let mut g = vec![0.0; m.params.len()];
            for &x in &xs {
                m.backprop(&[x], (2.0 * x).sin(), &mut g);
            }
            g.iter_mut().for_each(|v| *v /= 41.0);
            adam.step(&mut m.params, &g);
        }
        let after = mse(&m);
        assert!(
            after < 3e-3 && after < before / 300.0,
            "mse {before} → {after}"
        );
    }

    #[test]
    fn check_rejects_mismatched_weights() {
        let mut m = net();
        assert!(m.check().is_ok());
        m.params.pop();
        assert!(m.check().unwrap_err().contains("parameters"));
        let mut m = net();
        m.params[0] = f64::NAN;
        assert!(m.check().is_err());
    }
}
