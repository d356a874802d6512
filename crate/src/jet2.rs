//! A second-order forward-mode dual number over up to [`JET2_DIRS`] directions: the value,
//! the gradient and the whole Hessian of an expression in one evaluation.
//!
//! Paper 1's cost (eq. (12)) penalises the actuator torques, w_τ Σ τ(x, u)², and iLQG needs
//! its exact Hessian 2w Σ (∇τ∇τᵀ + τ∇²τ). One pass in `Jet2`s evaluates every transcendental
//! of the torque model once, where the directional second-order duals (`Dual2_64`) needed a
//! pass per variable and per pair of variables — four passes and four `tanh`s of the PAM's
//! slack switch per stage for the hybrid forearm. Values and first-order parts are formed
//! from [`crate::math`] (libm) as everywhere, so they are the f64 model's bit for bit.
//!
//! Rules (a, b Jet2s; g the gradient, H the Hessian): f(a) has g = f′ g_a and
//! H = f′ H_a + f″ g_a g_aᵀ; ab has H = b H_a + a H_b + g_a g_bᵀ + g_b g_aᵀ; q = a/b follows
//! from a = q b differentiated twice: g_q = (g_a − q g_b)/b,
//! H_q = (H_a − q H_b − g_q g_bᵀ − g_b g_qᵀ)/b.

use crate::math::{self, Scalar};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// Directions carried: the variables the torques of paper 1's cost depend on (θ, P, v_m for
/// the hybrid forearm; three for the soft joint, two for the others); the soft arm's six take
/// directional passes instead.
pub const JET2_DIRS: usize = 3;

const D: usize = JET2_DIRS;
/// Entries of the Hessian's upper triangle, stored row by row.
const T: usize = D * (D + 1) / 2;
/// (row, column) of each stored entry.
const PAIRS: [(usize, usize); T] = pairs();

const fn pairs() -> [(usize, usize); T] {
    let mut out = [(0, 0); T];
    let (mut r, mut k) = (0, 0);
    while r < D {
        let mut c = r;
        while c < D {
            out[k] = (r, c);
            k += 1;
            c += 1;
        }
        r += 1;
    }
    out
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet2 {
    pub re: f64,
    pub g: [f64; D],
    /// The Hessian's upper triangle (see [`Jet2::hess`]).
    h: [f64; T],
}

impl Jet2 {
    pub const fn constant(re: f64) -> Self {
        Self {
            re,
            g: [0.0; D],
            h: [0.0; T],
        }
    }
    /// ∂²/∂a∂b.
    pub fn hess(&self, a: usize, b: usize) -> f64 {
        let (r, c) = if a <= b { (a, b) } else { (b, a) };
        self.h[r * D - r * (r + 1) / 2 + c]
    }
    /// A variable seeded in direction `k`.
    pub fn variable(re: f64, k: usize) -> Self {
        let mut j = Self::constant(re);
        j.g[k] = 1.0;
        j
    }
    /// f(self) with f = `f`, f′ = `df`, f″ = `ddf` at the value.
    #[inline]
    fn chain(self, f: f64, df: f64, ddf: f64) -> Self {
        let mut out = Self::constant(f);
        for r in 0..D {
            out.g[r] = df * self.g[r];
        }
        for (k, &(r, c)) in PAIRS.iter().enumerate() {
            out.h[k] = df * self.h[k] + ddf * self.g[r] * self.g[c];
        }
        out
    }
    /// Linear combination α a + β b (value given, so that it is the f64 operation's).
    #[inline]
    fn lin(re: f64, a: &Self, alpha: f64, b: &Self, beta: f64) -> Self {
        let mut out = Self::constant(re);
        for r in 0..D {
            out.g[r] = alpha * a.g[r] + beta * b.g[r];
        }
        for k in 0..T {
            out.h[k] = alpha * a.h[k] + beta * b.h[k];
        }
        out
    }
    #[inline]
    fn scale(self, re: f64, s: f64) -> Self {
        let mut out = self;
        out.re = re;
        out.g
            .iter_mut()
            .chain(out.h.iter_mut())
            .for_each(|v| *v *= s);
        out
    }
}

impl From<f64> for Jet2 {
    fn from(v: f64) -> Self {
        Self::constant(v)
    }
}

impl Add for Jet2 {
    type Output = Jet2;
    #[inline]
    fn add(self, o: Jet2) -> Jet2 {
        Jet2::lin(self.re + o.re, &self, 1.0, &o, 1.0)
    }
}
impl Sub for Jet2 {
    type Output = Jet2;
    #[inline]
    fn sub(self, o: Jet2) -> Jet2 {
        Jet2::lin(self.re - o.re, &self, 1.0, &o, -1.0)
    }
}
impl Mul for Jet2 {
    type Output = Jet2;
    #[inline]
    fn mul(self, o: Jet2) -> Jet2 {
        let mut out = Jet2::lin(self.re * o.re, &self, o.re, &o, self.re);
        for (k, &(r, c)) in PAIRS.iter().enumerate() {
            out.h[k] += self.g[r] * o.g[c] + o.g[r] * self.g[c];
        }
        out
    }
}
impl Div for Jet2 {
    type Output = Jet2;
    #[inline]
    fn div(self, o: Jet2) -> Jet2 {
        let q = self.re / o.re;
        let inv = 1.0 / o.re;
        let mut out = Jet2::constant(q);
        for r in 0..D {
            out.g[r] = (self.g[r] - q * o.g[r]) * inv;
        }
        for (k, &(r, c)) in PAIRS.iter().enumerate() {
            out.h[k] = (self.h[k] - q * o.h[k] - out.g[r] * o.g[c] - o.g[r] * out.g[c]) * inv;
        }
        out
    }
}
impl Neg for Jet2 {
    type Output = Jet2;
    #[inline]
    fn neg(self) -> Jet2 {
        self.scale(-self.re, -1.0)
    }
}
impl Add<f64> for Jet2 {
    type Output = Jet2;
    #[inline]
    fn add(mut self, o: f64) -> Jet2 {
        self.re += o;
        self
    }
}
impl Sub<f64> for Jet2 {
    type Output = Jet2;
    #[inline]
    fn sub(mut self, o: f64) -> Jet2 {
        self.re -= o;
        self
    }
}
impl Mul<f64> for Jet2 {
    type Output = Jet2;
    #[inline]
    fn mul(self, o: f64) -> Jet2 {
        self.scale(self.re * o, o)
    }
}
impl Div<f64> for Jet2 {
    type Output = Jet2;
    #[inline]
    fn div(self, o: f64) -> Jet2 {
        self.scale(self.re / o, 1.0 / o)
    }
}
macro_rules! assign_ops {
    ($($tr:ident $f:ident $op:tt),*) => {$(
        impl $tr for Jet2 {
            #[inline]
            fn $f(&mut self, o: Jet2) {
                *self = *self $op o;
            }
        }
    )*};
}
assign_ops!(AddAssign add_assign +, SubAssign sub_assign -, MulAssign mul_assign *, DivAssign div_assign /);

impl Scalar for Jet2 {
    fn re(&self) -> f64 {
        self.re
    }
    fn chain_rule(self, f: f64, df: f64, ddf: f64) -> Self {
        self.chain(f, df, ddf)
    }
    fn atan2(self, x: Self) -> Self {
        let (y0, x0) = (self.re, x.re);
        let ((gy, gx), (hyy, hxx, hxy)) = math::atan2_partials(y0, x0);
        let mut out = Jet2::lin(math::atan2(y0, x0), &self, gy, &x, gx);
        for (k, &(r, c)) in PAIRS.iter().enumerate() {
            out.h[k] += hyy * self.g[r] * self.g[c]
                + hxy * (self.g[r] * x.g[c] + x.g[r] * self.g[c])
                + hxx * x.g[r] * x.g[c];
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual2_64;

    /// Every operation of [`Scalar`], on two variables.
    fn expr<T: Scalar>(a: T, b: T) -> T {
        let mut v = (a * b).sin() / (b.exp() + 2.0) - a.tanh() * b.cos()
            + (a * a + 1.0).sqrt().ln()
            + b.atan2(a)
            + (a - 3.0).abs()
            + (a * 0.3).acos()
            - (b - a) * 0.5
            + (a + b) / 3.0;
        v += a;
        v -= b * 0.25;
        v *= b + 4.0;
        v /= a * a + 2.0;
        -v
    }

    /// The Hessian's entries against directional second derivatives of `Dual2_64` (along e_a,
    /// e_b and e_a + e_b), the gradient against their first parts.
    #[test]
    fn value_gradient_and_hessian_match_directional_second_order_passes() {
        for &(a, b) in &[(0.7, -1.3), (-0.2, 0.4), (1.9, 2.2)] {
            let j = expr(Jet2::variable(a, 0), Jet2::variable(b, 2));
            let along =
                |da: f64, db: f64| expr(Dual2_64::new(a, da, 0.0), Dual2_64::new(b, db, 0.0));
            let (ea, eb, eab) = (along(1.0, 0.0), along(0.0, 1.0), along(1.0, 1.0));
            assert_eq!(
                j.re,
                expr(a, b),
                "the value is the f64 evaluation's, bit for bit"
            );
            let close = |x: f64, y: f64| (x - y).abs() < 1e-12 * (1.0 + y.abs());
            assert!(close(j.g[0], ea.v1) && close(j.g[2], eb.v1), "{j:?}");
            assert!(
                close(j.hess(0, 0), ea.v2) && close(j.hess(2, 2), eb.v2),
                "{j:?}"
            );
            let hab = 0.5 * (eab.v2 - ea.v2 - eb.v2);
            assert!(
                close(j.hess(0, 2), hab) && close(j.hess(2, 0), hab),
                "{j:?} vs {hab}"
            );
            // The unseeded direction stays zero.
            assert!(j.g[1] == 0.0 && (0..D).all(|c| j.hess(1, c) == 0.0 && j.hess(c, 1) == 0.0));
        }
    }
}
