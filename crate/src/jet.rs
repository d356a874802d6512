//! A forward-mode dual number with up to [`JET_DIRS`] derivative directions at once.
//!
//! One evaluation of a model in `Jet`s gives f and its whole Jacobian: the value and each
//! elementary function (tanh, cos, …) are computed once and the directions propagated by
//! the chain rule, where a Dual64 pass per direction would recompute every transcendental
//! for each one. iLQG's dynamics derivatives through the RK4 step (paper 1) spend most of
//! their time in those functions; problems with more variables are taken in chunks.
//! Values come from [`crate::math`] (libm), so results are identical natively and in wasm.

use crate::math::{self, Scalar};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// Directions carried per pass.
pub const JET_DIRS: usize = 8;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet {
    pub re: f64,
    pub eps: [f64; JET_DIRS],
}

impl Jet {
    pub const fn constant(re: f64) -> Self {
        Self {
            re,
            eps: [0.0; JET_DIRS],
        }
    }
    /// A variable seeded in direction `k`.
    pub fn variable(re: f64, k: usize) -> Self {
        let mut j = Self::constant(re);
        j.eps[k] = 1.0;
        j
    }
    #[inline]
    fn chain(self, f: f64, df: f64) -> Self {
        let mut eps = [0.0; JET_DIRS];
        for (e, a) in eps.iter_mut().zip(&self.eps) {
            *e = df * a;
        }
        Self { re: f, eps }
    }
}

impl From<f64> for Jet {
    fn from(v: f64) -> Self {
        Self::constant(v)
    }
}

impl Add for Jet {
    type Output = Jet;
    #[inline]
    fn add(mut self, o: Jet) -> Jet {
        self += o;
        self
    }
}
impl AddAssign for Jet {
    #[inline]
    fn add_assign(&mut self, o: Jet) {
        self.re += o.re;
        for (a, b) in self.eps.iter_mut().zip(&o.eps) {
            *a += b;
        }
    }
}
impl Sub for Jet {
    type Output = Jet;
    #[inline]
    fn sub(mut self, o: Jet) -> Jet {
        self -= o;
        self
    }
}
impl SubAssign for Jet {
    #[inline]
    fn sub_assign(&mut self, o: Jet) {
        self.re -= o.re;
        for (a, b) in self.eps.iter_mut().zip(&o.eps) {
            *a -= b;
        }
    }
}
impl Mul for Jet {
    type Output = Jet;
    #[inline]
    fn mul(self, o: Jet) -> Jet {
        let mut eps = [0.0; JET_DIRS];
        for k in 0..JET_DIRS {
            eps[k] = self.eps[k] * o.re + self.re * o.eps[k];
        }
        Jet {
            re: self.re * o.re,
            eps,
        }
    }
}
impl MulAssign for Jet {
    #[inline]
    fn mul_assign(&mut self, o: Jet) {
        *self = *self * o;
    }
}
impl Div for Jet {
    type Output = Jet;
    #[inline]
    fn div(self, o: Jet) -> Jet {
        // The value as f64 division gives it: a model's Jet value is its f64 value, bit for bit.
        let inv = 1.0 / o.re;
        let q = self.re / o.re;
        let mut eps = [0.0; JET_DIRS];
        for k in 0..JET_DIRS {
            eps[k] = (self.eps[k] - q * o.eps[k]) * inv;
        }
        Jet { re: q, eps }
    }
}
impl DivAssign for Jet {
    #[inline]
    fn div_assign(&mut self, o: Jet) {
        *self = *self / o;
    }
}
impl Neg for Jet {
    type Output = Jet;
    #[inline]
    fn neg(self) -> Jet {
        self.chain(-self.re, -1.0)
    }
}
impl Add<f64> for Jet {
    type Output = Jet;
    #[inline]
    fn add(mut self, o: f64) -> Jet {
        self.re += o;
        self
    }
}
impl Sub<f64> for Jet {
    type Output = Jet;
    #[inline]
    fn sub(mut self, o: f64) -> Jet {
        self.re -= o;
        self
    }
}
impl Mul<f64> for Jet {
    type Output = Jet;
    #[inline]
    fn mul(self, o: f64) -> Jet {
        self.chain(self.re * o, o)
    }
}
impl Div<f64> for Jet {
    type Output = Jet;
    #[inline]
    fn div(self, o: f64) -> Jet {
        let inv = 1.0 / o;
        let mut eps = self.eps;
        for e in eps.iter_mut() {
            *e *= inv;
        }
        Jet {
            re: self.re / o,
            eps,
        }
    }
}

impl Scalar for Jet {
    fn re(&self) -> f64 {
        self.re
    }
    fn chain_rule(self, f: f64, df: f64, _: f64) -> Self {
        self.chain(f, df)
    }
    fn atan2(self, x: Self) -> Self {
        let r2 = x.re * x.re + self.re * self.re;
        let (gy, gx) = (x.re / r2, -self.re / r2);
        let mut eps = [0.0; JET_DIRS];
        for k in 0..JET_DIRS {
            eps[k] = gy * self.eps[k] + gx * x.eps[k];
        }
        Jet {
            re: math::atan2(self.re, x.re),
            eps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    /// The same expression in Jets and, one direction at a time, in Dual64.
    fn expr<T: Scalar>(a: T, b: T) -> T {
        (a * b).sin() / (b.exp() + 2.0) - a.tanh() * b.cos()
            + (a * a + 1.0).sqrt().ln()
            + b.atan2(a)
            + (a - 3.0).abs()
            + (a * 0.3).acos()
    }

    #[test]
    fn every_direction_matches_a_dual_pass() {
        let (a, b) = (0.7, -1.3);
        let j = expr(Jet::variable(a, 0), Jet::variable(b, 3));
        let da = expr(Dual64::new(a, 1.0), Dual64::new(b, 0.0));
        let db = expr(Dual64::new(a, 0.0), Dual64::new(b, 1.0));
        assert_eq!(j.re, da.re);
        assert_eq!(
            j.re,
            expr(a, b),
            "the value is the f64 evaluation's, bit for bit"
        );
        assert!(
            (j.eps[0] - da.eps).abs() < 1e-14 && (j.eps[3] - db.eps).abs() < 1e-14,
            "{j:?} {da:?} {db:?}"
        );
        assert!(j
            .eps
            .iter()
            .enumerate()
            .all(|(k, e)| k == 0 || k == 3 || *e == 0.0));
    }
}
