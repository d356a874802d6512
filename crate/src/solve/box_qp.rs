//! Small box-constrained QPs by projected Newton: minimise ½xᵀHx + gᵀx subject to
//! lo ≤ x ≤ hi, H symmetric (Bertsekas 1982; the form used by box-DDP, Tassa, Mansard &
//! Todorov 2014, Algorithm 3).
//!
//! Each iteration fixes the *clamped* set — variables at a bound whose gradient pushes them
//! outwards — takes the Newton step on the free ones (Cholesky of H_ff), and backtracks along
//! the projection of that step onto the box (Armijo). It ends when the free gradient
//! vanishes or the step no longer improves. The result carries the free set and the
//! Cholesky factor of H_ff, from which box-DDP builds its feedback gain: only free directions
//! get feedback, a clamped input stays on its bound whatever the state does. When the
//! unconstrained minimiser −H⁻¹g lies strictly inside the box it is the solution and is
//! taken at once, with the factor of the whole H. With one or two variables and H positive
//! definite, a minimiser outside the box is followed directly to the solution on the
//! boundary (fix a bound it violates, minimise over the other variable, check the KKT sign):
//! paper 1's forearm (2 inputs) and its fast subsystem (1) clamp a voltage in about half of
//! their stages, where projected Newton took 2.1 iterations. The rest (more variables, or H
//! indefinite with a positive definite free block) goes to projected Newton.
//!
//! Sized for DDP's per-stage problems (a handful of inputs): dense, allocation-free after the
//! first call of a given size.

/// Why the iteration stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoxQpStatus {
    /// The free gradient vanished or the step stopped improving: a KKT point.
    Converged,
    /// Every variable is clamped: the minimiser is a corner of the box.
    AllClamped,
    /// H restricted to the free variables is not positive definite (the caller regularises).
    NotPositiveDefinite,
    /// The projected line search found no decrease (numerically converged, or H indefinite
    /// across the bounds).
    NoDescent,
    IterationLimit,
}

/// Reusable buffers and the last solution.
#[derive(Clone, Debug, Default)]
pub struct BoxQp {
    n: usize,
    /// Solution.
    pub x: Vec<f64>,
    /// Free (not clamped) variables at the solution.
    pub free: Vec<bool>,
    /// Lower-triangular Cholesky factor of H over the free variables (row-major, `n_free`²).
    pub chol: Vec<f64>,
    pub n_free: usize,
    pub iterations: usize,
    grad: Vec<f64>,
    dx: Vec<f64>,
    xc: Vec<f64>,
    idx: Vec<usize>,
    rhs: Vec<f64>,
    factored_free: Vec<bool>,
}

const MAX_ITER: usize = 100;
const MIN_GRAD: f64 = 1e-10;
const MIN_REL_IMPROVE: f64 = 1e-12;
const ARMIJO: f64 = 0.1;
const STEP_DEC: f64 = 0.6;
const MIN_STEP: f64 = 1e-22;

impl BoxQp {
    fn resize(&mut self, n: usize) {
        if self.n != n {
            self.n = n;
            self.x = vec![0.0; n];
            self.free = vec![true; n];
            self.chol = vec![0.0; n * n];
            self.grad = vec![0.0; n];
            self.dx = vec![0.0; n];
            self.xc = vec![0.0; n];
            self.idx = Vec::with_capacity(n);
            self.rhs = vec![0.0; n];
            self.factored_free = vec![false; n];
        }
    }

    /// Solve from the warm start `x0` (projected onto the box). `h` is n × n, column-major
    /// (nalgebra's layout; symmetric, so either).
    pub fn solve(
        &mut self,
        h: &[f64],
        g: &[f64],
        lo: &[f64],
        hi: &[f64],
        x0: &[f64],
    ) -> BoxQpStatus {
        let n = g.len();
        self.resize(n);
        // Compiled for one and two inputs (paper 1's subsystems and arms) and in general.
        match n {
            1 => self.solve_sized(h, g, lo, hi, x0, 1),
            2 => self.solve_sized(h, g, lo, hi, x0, 2),
            _ => self.solve_sized(h, g, lo, hi, x0, n),
        }
    }

    #[inline(always)]
    fn solve_sized(
        &mut self,
        h: &[f64],
        g: &[f64],
        lo: &[f64],
        hi: &[f64],
        x0: &[f64],
        n: usize,
    ) -> BoxQpStatus {
        // An unconstrained minimiser −H⁻¹g strictly inside the box is the convex QP's
        // solution, every variable free, and one Cholesky gives it (the projected Newton
        // iteration would reach the same point in two).
        match self.interior(h, g, lo, hi, n) {
            Some(true) => return BoxQpStatus::Converged,
            // Outside, H positive definite, one or two variables: the active set directly.
            Some(false) if n <= 2 => {
                if let Some(st) = self.on_the_boundary(h, g, lo, hi, n) {
                    return st;
                }
            }
            _ => {}
        }
        self.projected_newton(h, g, lo, hi, x0, n)
    }

    /// The minimiser of a strictly convex QP in one or two variables whose unconstrained
    /// minimiser x* (in `rhs`) lies outside the box. The solution then has a bound active
    /// that x* violates (else the segment towards x* would stay feasible and descend), so for
    /// each variable i beyond a bound b: fix x_i = b, minimise over the other variable (a
    /// clamped 1-D Newton step, exact), and keep the point if the gradient in i pushes
    /// outwards (the KKT condition; the other variable's holds by construction). None if
    /// rounding left no candidate satisfying it: projected Newton decides then.
    #[inline(always)]
    fn on_the_boundary(
        &mut self,
        h: &[f64],
        g: &[f64],
        lo: &[f64],
        hi: &[f64],
        n: usize,
    ) -> Option<BoxQpStatus> {
        for i in 0..n {
            let xs = self.rhs[i];
            let b = if xs <= lo[i] {
                lo[i]
            } else if xs >= hi[i] {
                hi[i]
            } else {
                continue;
            };
            let mut x = [b; 2];
            if n == 2 {
                let j = 1 - i;
                x[j] = (-(g[j] + h[j + i * 2] * b) / h[j + j * 2]).clamp(lo[j], hi[j]);
            }
            let gi = g[i] + (0..n).map(|k| h[i + k * n] * x[k]).sum::<f64>();
            if (b == lo[i] && gi >= 0.0) || (b == hi[i] && gi <= 0.0) {
                self.x.copy_from_slice(&x[..n]);
                self.iterations = 1;
                self.refresh_free(h, g, lo, hi);
                if self.n_free == 0 {
                    return Some(BoxQpStatus::AllClamped);
                }
                // A positive definite H has positive definite principal blocks.
                self.factor(h);
                return Some(BoxQpStatus::Converged);
            }
        }
        None
    }

    /// The projected Newton iteration from the warm start (see the module docs).
    #[inline(always)]
    fn projected_newton(
        &mut self,
        h: &[f64],
        g: &[f64],
        lo: &[f64],
        hi: &[f64],
        x0: &[f64],
        n: usize,
    ) -> BoxQpStatus {
        // Cut to their sizes: with n constant the loops unroll.
        let (h, g, lo, hi) = (&h[..n * n], &g[..n], &lo[..n], &hi[..n]);
        for i in 0..n {
            self.x[i] = x0[i].clamp(lo[i], hi[i]);
        }
        self.iterations = 0;
        let mut value = quad(h, g, &self.x);
        // The free set the factor in `chol` belongs to (none yet this solve).
        let mut factored = false;
        let mut status = BoxQpStatus::IterationLimit;
        for it in 0..MAX_ITER {
            self.iterations = it + 1;
            for i in 0..n {
                self.grad[i] = g[i] + (0..n).map(|j| h[i + j * n] * self.x[j]).sum::<f64>();
            }
            for i in 0..n {
                let at_lo = self.x[i] <= lo[i] && self.grad[i] > 0.0;
                let at_hi = self.x[i] >= hi[i] && self.grad[i] < 0.0;
                self.free[i] = !(at_lo || at_hi);
            }
            if self.free.iter().all(|f| !f) {
                self.n_free = 0;
                status = BoxQpStatus::AllClamped;
                break;
            }
            if !factored || self.factored_free != self.free {
                if !self.factor(h) {
                    return BoxQpStatus::NotPositiveDefinite;
                }
                factored = true;
                self.factored_free.copy_from_slice(&self.free);
            }
            let gnorm = self
                .idx
                .iter()
                .map(|&i| self.grad[i] * self.grad[i])
                .sum::<f64>()
                .sqrt();
            if gnorm < MIN_GRAD {
                status = BoxQpStatus::Converged;
                break;
            }
            // Newton step on the free variables, zero on the clamped ones.
            for (r, &i) in self.idx.iter().enumerate() {
                self.rhs[r] = -self.grad[i];
            }
            chol_solve(&self.chol, self.n_free, &mut self.rhs[..self.n_free]);
            self.dx.iter_mut().for_each(|d| *d = 0.0);
            for (r, &i) in self.idx.iter().enumerate() {
                self.dx[i] = self.rhs[r];
            }
            let sdotg: f64 = (0..n).map(|i| self.dx[i] * self.grad[i]).sum();
            if sdotg >= 0.0 {
                status = BoxQpStatus::NoDescent;
                break;
            }
            let mut step = 1.0;
            let mut accepted = None;
            while step > MIN_STEP {
                for i in 0..n {
                    self.xc[i] = (self.x[i] + step * self.dx[i]).clamp(lo[i], hi[i]);
                }
                let vc = quad(h, g, &self.xc);
                if (vc - value) / (step * sdotg) > ARMIJO {
                    accepted = Some(vc);
                    break;
                }
                step *= STEP_DEC;
            }
            let Some(vc) = accepted else {
                status = BoxQpStatus::NoDescent;
                break;
            };
            let improve = value - vc;
            std::mem::swap(&mut self.x, &mut self.xc);
            value = vc;
            if improve < MIN_REL_IMPROVE * value.abs().max(1e-300) {
                status = BoxQpStatus::Converged;
                // The free set may have changed with the last step: refresh it and its factor.
                self.refresh_free(h, g, lo, hi);
                if self.n_free > 0 && !self.factor(h) {
                    return BoxQpStatus::NotPositiveDefinite;
                }
                break;
            }
        }
        status
    }

    fn refresh_free(&mut self, h: &[f64], g: &[f64], lo: &[f64], hi: &[f64]) {
        let n = self.n;
        for i in 0..n {
            let gi = g[i] + (0..n).map(|j| h[i + j * n] * self.x[j]).sum::<f64>();
            self.free[i] = !((self.x[i] <= lo[i] && gi > 0.0) || (self.x[i] >= hi[i] && gi < 0.0));
        }
        self.n_free = self.free.iter().filter(|f| **f).count();
    }

    /// x* = −H⁻¹g into `rhs` if H is positive definite (else None); Some(true) if x* lies
    /// strictly inside the box: then it is the solution, every variable free, `chol` the
    /// factor of the whole H.
    #[inline(always)]
    fn interior(&mut self, h: &[f64], g: &[f64], lo: &[f64], hi: &[f64], n: usize) -> Option<bool> {
        let h = &h[..n * n];
        if !cholesky(n, |r, c| h[r + c * n], &mut self.chol[..n * n]) {
            return None;
        }
        let x = &mut self.rhs[..n];
        for i in 0..n {
            x[i] = -g[i];
        }
        chol_solve(&self.chol[..n * n], n, x);
        if !(0..n).all(|i| x[i] > lo[i] && x[i] < hi[i]) {
            return Some(false);
        }
        self.x.copy_from_slice(x);
        self.free.fill(true);
        self.idx.clear();
        self.idx.extend(0..n);
        self.n_free = n;
        self.iterations = 1;
        Some(true)
    }

    /// Cholesky of H over the free set into `chol`; false if not positive definite.
    fn factor(&mut self, h: &[f64]) -> bool {
        let n = self.n;
        self.idx.clear();
        self.idx.extend((0..n).filter(|&i| self.free[i]));
        let m = self.idx.len();
        self.n_free = m;
        let idx = &self.idx;
        cholesky(m, |r, c| h[idx[r] + idx[c] * n], &mut self.chol[..m * m])
    }

    /// Indices of the free variables (in order), matching the rows of `chol`.
    pub fn free_indices(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.n).filter(|&i| self.free[i])
    }

    /// Solve H_ff y = b in place with the factor of the last solve (b has `n_free` entries).
    pub fn solve_free(&self, b: &mut [f64]) {
        chol_solve(&self.chol, self.n_free, b);
    }
}

fn quad(h: &[f64], g: &[f64], x: &[f64]) -> f64 {
    let n = g.len();
    let mut v = 0.0;
    for i in 0..n {
        let hx: f64 = (0..n).map(|j| h[i + j * n] * x[j]).sum();
        v += x[i] * (g[i] + 0.5 * hx);
    }
    v
}

/// Lower-triangular L (row-major m × m) with L Lᵀ = A, A's entries given by `a(r, c)`; false
/// if A is not positive definite.
#[inline(always)]
fn cholesky(m: usize, a: impl Fn(usize, usize) -> f64, l: &mut [f64]) -> bool {
    for r in 0..m {
        for c in 0..=r {
            let mut s = a(r, c);
            for k in 0..c {
                s -= l[r * m + k] * l[c * m + k];
            }
            if r == c {
                if !(s > 0.0) || !s.is_finite() {
                    return false;
                }
                l[r * m + r] = s.sqrt();
            } else {
                l[r * m + c] = s / l[c * m + c];
            }
        }
    }
    true
}

/// Solve L Lᵀ y = b in place (L row-major m × m, lower).
#[inline(always)]
pub(crate) fn chol_solve(l: &[f64], m: usize, b: &mut [f64]) {
    for r in 0..m {
        let mut s = b[r];
        for k in 0..r {
            s -= l[r * m + k] * b[k];
        }
        b[r] = s / l[r * m + r];
    }
    for r in (0..m).rev() {
        let mut s = b[r];
        for k in r + 1..m {
            s -= l[k * m + r] * b[k];
        }
        b[r] = s / l[r * m + r];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;

    /// Exhaustive reference: for each assignment of every variable to {lo, free, hi}, solve
    /// the equality-fixed problem and keep the best feasible point.
    fn brute(h: &[f64], g: &[f64], lo: &[f64], hi: &[f64]) -> (Vec<f64>, f64) {
        let n = g.len();
        let mut best = (vec![0.0; n], f64::INFINITY);
        for code in 0..3usize.pow(n as u32) {
            let mut kind = vec![0; n];
            let mut c = code;
            for k in kind.iter_mut() {
                *k = c % 3;
                c /= 3;
            }
            let mut x = vec![0.0; n];
            for i in 0..n {
                x[i] = match kind[i] {
                    0 => lo[i],
                    2 => hi[i],
                    _ => 0.0,
                };
            }
            let free: Vec<usize> = (0..n).filter(|&i| kind[i] == 1).collect();
            if !free.is_empty() {
                let m = free.len();
                let hf = nalgebra::DMatrix::from_fn(m, m, |r, c| h[free[r] + free[c] * n]);
                let b = nalgebra::DVector::from_fn(m, |r, _| {
                    -g[free[r]]
                        - (0..n)
                            .filter(|j| kind[*j] != 1)
                            .map(|j| h[free[r] + j * n] * x[j])
                            .sum::<f64>()
                });
                let Some(y) = hf.lu().solve(&b) else { continue };
                for (r, &i) in free.iter().enumerate() {
                    x[i] = y[r];
                }
            }
            if (0..n).all(|i| x[i] >= lo[i] - 1e-12 && x[i] <= hi[i] + 1e-12) {
                let v = quad(h, g, &x);
                if v < best.1 {
                    best = (x, v);
                }
            }
        }
        best
    }

    fn random_problem(rng: &mut ChaCha12Rng, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let a = nalgebra::DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
        let h = &a * a.transpose() + nalgebra::DMatrix::identity(n, n) * 0.05;
        let g: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        let lo: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..0.0)).collect();
        let hi: Vec<f64> = lo.iter().map(|l| l + rng.random_range(0.1..1.5)).collect();
        (h.as_slice().to_vec(), g, lo, hi)
    }

    #[test]
    fn matches_exhaustive_active_set_search_and_satisfies_kkt() {
        let mut rng = ChaCha12Rng::seed_from_u64(7);
        let mut qp = BoxQp::default();
        // Clamped variables seen at n ≤ 2 (solved on the boundary directly) and n > 2
        // (projected Newton), and all-free solutions.
        let (mut clamped_small, mut clamped_seen, mut interior) = (0, 0, 0);
        for trial in 0..400 {
            let n = 1 + trial % 4;
            let (h, g, mut lo, mut hi) = random_problem(&mut rng, n);
            if trial % 3 == 0 {
                // A wide box: mostly interior solutions.
                lo.iter_mut().for_each(|l| *l -= 20.0);
                hi.iter_mut().for_each(|h| *h += 20.0);
            }
            let x0: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            let st = qp.solve(&h, &g, &lo, &hi, &x0);
            assert!(
                matches!(st, BoxQpStatus::Converged | BoxQpStatus::AllClamped),
                "{st:?}"
            );
            interior += qp.free.iter().all(|f| *f) as usize;
            let (xb, vb) = brute(&h, &g, &lo, &hi);
            let v = quad(&h, &g, &qp.x);
            assert!(
                v <= vb + 1e-9 * (1.0 + vb.abs()),
                "trial {trial}: {v} vs {vb}"
            );
            for i in 0..n {
                assert!(
                    (qp.x[i] - xb[i]).abs() < 1e-6,
                    "trial {trial}: {:?} vs {xb:?}",
                    qp.x
                );
                // KKT: zero gradient on free variables, outward-pushing on clamped ones.
                let gi = g[i] + (0..n).map(|j| h[i + j * n] * qp.x[j]).sum::<f64>();
                if qp.free[i] {
                    assert!(gi.abs() < 1e-7, "trial {trial}: free gradient {gi}");
                } else {
                    clamped_seen += 1;
                    clamped_small += (n <= 2) as usize;
                    let at_lo = qp.x[i] == lo[i] && gi >= 0.0;
                    let at_hi = qp.x[i] == hi[i] && gi <= 0.0;
                    assert!(
                        at_lo || at_hi,
                        "trial {trial}: clamped {i} x {} g {gi}",
                        qp.x[i]
                    );
                }
            }
        }
        // Every way to the solution: an interior one by one Cholesky, a boundary one at
        // n ≤ 2 directly, the rest by projected Newton.
        assert!(
            clamped_small > 100 && clamped_seen - clamped_small > 100 && interior > 30,
            "the sample must exercise the bounds ({clamped_small} at n ≤ 2, {clamped_seen} in \
             all) and the interior ({interior})"
        );
    }

    #[test]
    fn indefinite_free_block_is_reported() {
        let mut qp = BoxQp::default();
        let h = [1.0, 2.0, 2.0, 1.0];
        let st = qp.solve(&h, &[0.1, -0.1], &[-1.0, -1.0], &[1.0, 1.0], &[0.0, 0.0]);
        assert_eq!(st, BoxQpStatus::NotPositiveDefinite);
    }
}
