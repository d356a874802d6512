//! Elementary functions that give the same bits on every target.
//!
//! `f64::sin` and friends call the platform's maths library natively (glibc here) but a
//! compiled-in port of musl's in wasm; the two differ in the last bit now and then, and a
//! closed loop amplifies that into visibly different runs. Every transcendental function
//! that can reach a result goes through the pure-Rust `libm` crate instead, or for tanh
//! (the models' smooth switches, in iLQG's hottest loop) through our own in [`mod@tanh`],
//! so a run in the browser is bit-identical to the CLI's. Models are generic over [`Scalar`]: f64, and the
//! num-dual numbers used for exact derivatives (Dual64 for Jacobians, Dual2_64 for the
//! reference's first and second time derivatives), whose derivative parts are formed here
//! from the same libm values.

mod tanh;

use num_dual::{Dual2_64, Dual64};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}
/// (sin x, cos x) with one argument reduction; the same bits as [`sin`] and [`cos`] (libm
/// shares their kernels), for the derivative rules that need both.
pub fn sincos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}
/// Our own (see [`tanh`](mod@tanh)): libm's was a third of an iLQG solve of the forearm.
pub fn tanh(x: f64) -> f64 {
    tanh::tanh(x)
}
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}
/// 10^x.
/// A standard normal draw by Box–Muller with libm (rand_distr's ziggurat uses the platform's
/// exp/ln), so seeded noise is the same natively and in wasm. Draws u1 then u2.
pub fn standard_normal(rng: &mut impl rand::Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    f64::sqrt(-2.0 * ln(u1)) * cos(2.0 * std::f64::consts::PI * u2)
}

pub fn exp10(x: f64) -> f64 {
    libm::pow(10.0, x)
}

/// Partial derivatives of atan2(y, x): the gradient (∂/∂y, ∂/∂x) and the Hessian's
/// (∂²/∂y², ∂²/∂x², ∂²/∂y∂x), for the dual numbers' atan2.
pub(crate) fn atan2_partials(y: f64, x: f64) -> ((f64, f64), (f64, f64, f64)) {
    let r2 = x * x + y * y;
    let r4 = r2 * r2;
    (
        (x / r2, -y / r2),
        (-2.0 * x * y / r4, 2.0 * x * y / r4, (y * y - x * x) / r4),
    )
}

/// The number types the models are written over.
pub trait Scalar:
    Copy
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// The value (real part).
    fn re(&self) -> f64;
    /// g(self) for an elementary g with value f, g′ = df and g″ = ddf at `self.re()`: each
    /// number type's chain rule (first-order types ignore ddf).
    fn chain_rule(self, f: f64, df: f64, ddf: f64) -> Self;
    fn atan2(self, x: Self) -> Self;
    // The elementary functions, one table of partials ([`partials`]) for every derivative
    // type; f64 calls libm directly.
    fn sin(self) -> Self {
        self.elementary(Elementary::Sin)
    }
    fn cos(self) -> Self {
        self.elementary(Elementary::Cos)
    }
    fn tanh(self) -> Self {
        self.elementary(Elementary::Tanh)
    }
    fn exp(self) -> Self {
        self.elementary(Elementary::Exp)
    }
    fn ln(self) -> Self {
        self.elementary(Elementary::Ln)
    }
    fn sqrt(self) -> Self {
        self.elementary(Elementary::Sqrt)
    }
    fn acos(self) -> Self {
        self.elementary(Elementary::Acos)
    }
    fn abs(self) -> Self {
        if self.re() < 0.0 {
            -self
        } else {
            self
        }
    }
    #[inline(always)]
    fn elementary(self, g: Elementary) -> Self {
        let (f, df, ddf) = partials(g, self.re());
        self.chain_rule(f, df, ddf)
    }
}

/// The elementary functions the models use besides atan2.
#[derive(Clone, Copy, Debug)]
pub enum Elementary {
    Sin,
    Cos,
    Tanh,
    Exp,
    Ln,
    Sqrt,
    Acos,
}

/// (g(x), g′(x), g″(x)) from the libm values (sin and cos from one `sincos`): the partials
/// every dual number's chain rule uses, so Dual64, Dual2_64, Jet and Jet2 agree bit for bit.
#[inline(always)]
pub fn partials(g: Elementary, x: f64) -> (f64, f64, f64) {
    match g {
        Elementary::Sin => {
            let (s, c) = sincos(x);
            (s, c, -s)
        }
        Elementary::Cos => {
            let (s, c) = sincos(x);
            (c, -s, -c)
        }
        Elementary::Tanh => {
            let t = tanh(x);
            let dt = 1.0 - t * t;
            (t, dt, -2.0 * t * dt)
        }
        Elementary::Exp => {
            let e = exp(x);
            (e, e, e)
        }
        Elementary::Ln => (ln(x), 1.0 / x, -1.0 / (x * x)),
        Elementary::Sqrt => {
            let s = f64::sqrt(x);
            (s, 0.5 / s, -0.25 / (s * s * s))
        }
        Elementary::Acos => {
            let q = 1.0 - x * x;
            (acos(x), -1.0 / f64::sqrt(q), -x / (q * f64::sqrt(q)))
        }
    }
}

impl Scalar for f64 {
    fn re(&self) -> f64 {
        *self
    }
    fn chain_rule(self, f: f64, _: f64, _: f64) -> Self {
        f
    }
    fn sin(self) -> Self {
        sin(self)
    }
    fn cos(self) -> Self {
        cos(self)
    }
    fn tanh(self) -> Self {
        tanh(self)
    }
    fn exp(self) -> Self {
        exp(self)
    }
    fn ln(self) -> Self {
        ln(self)
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self) // IEEE 754 correctly rounded everywhere
    }
    fn abs(self) -> Self {
        f64::abs(self)
    }
    fn acos(self) -> Self {
        acos(self)
    }
    fn atan2(self, x: Self) -> Self {
        atan2(self, x)
    }
}

/// f(a + εa′) = f(a) + ε f′(a) a′.
fn d1(a: Dual64, f: f64, df: f64) -> Dual64 {
    Dual64::new(f, df * a.eps)
}

impl Scalar for Dual64 {
    fn re(&self) -> f64 {
        self.re
    }
    fn chain_rule(self, f: f64, df: f64, _: f64) -> Self {
        d1(self, f, df)
    }
    fn atan2(self, x: Self) -> Self {
        let r2 = x.re * x.re + self.re * self.re;
        Dual64::new(
            atan2(self.re, x.re),
            (x.re * self.eps - self.re * x.eps) / r2,
        )
    }
}

/// f(g) to second order: value f, v1 = f′ g′, v2 = f′ g″ + f″ g′².
fn d2(a: Dual2_64, f: f64, df: f64, ddf: f64) -> Dual2_64 {
    Dual2_64::new(f, df * a.v1, df * a.v2 + ddf * a.v1 * a.v1)
}

impl Scalar for Dual2_64 {
    fn re(&self) -> f64 {
        self.re
    }
    fn chain_rule(self, f: f64, df: f64, ddf: f64) -> Self {
        d2(self, f, df, ddf)
    }
    fn atan2(self, x: Self) -> Self {
        let (y0, x0) = (self.re, x.re);
        let ((gy, gx), (hyy, hxx, hxy)) = atan2_partials(y0, x0);
        let v1 = gy * self.v1 + gx * x.v1;
        let v2 = gy * self.v2
            + gx * x.v2
            + hyy * self.v1 * self.v1
            + 2.0 * hxy * self.v1 * x.v1
            + hxx * x.v1 * x.v1;
        Dual2_64::new(atan2(y0, x0), v1, v2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::DualNum;

    #[test]
    fn derivatives_agree_with_num_dual() {
        let x = 0.37;
        let d = Dual64::new(x, 1.3);
        let q = Dual2_64::new(x, 0.7, -0.4);
        let y = Dual64::new(-0.8, 0.25);
        let p = Dual2_64::new(-0.8, 0.3, 0.9);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * (1.0 + b.abs());
        macro_rules! check {
            ($mine:expr, $theirs:expr) => {{
                let (m, t) = ($mine, $theirs);
                assert!(
                    close(m.re, t.re) && close(m.eps, t.eps),
                    "{:?} vs {:?}",
                    m,
                    t
                );
            }};
        }
        macro_rules! check2 {
            ($mine:expr, $theirs:expr) => {{
                let (m, t) = ($mine, $theirs);
                assert!(
                    close(m.re, t.re) && close(m.v1, t.v1) && close(m.v2, t.v2),
                    "{:?} vs {:?}",
                    m,
                    t
                );
            }};
        }
        check!(Scalar::sin(d), DualNum::sin(&d));
        check!(Scalar::cos(d), DualNum::cos(&d));
        check!(Scalar::tanh(d), DualNum::tanh(&d));
        check!(Scalar::exp(d), DualNum::exp(&d));
        check!(Scalar::ln(d), DualNum::ln(&d));
        check!(Scalar::sqrt(d), DualNum::sqrt(&d));
        check!(Scalar::acos(d), DualNum::acos(&d));
        check!(Scalar::atan2(y, d), DualNum::atan2(&y, d));
        check2!(Scalar::sin(q), DualNum::sin(&q));
        check2!(Scalar::cos(q), DualNum::cos(&q));
        check2!(Scalar::tanh(q), DualNum::tanh(&q));
        check2!(Scalar::exp(q), DualNum::exp(&q));
        check2!(Scalar::ln(q), DualNum::ln(&q));
        check2!(Scalar::sqrt(q), DualNum::sqrt(&q));
        check2!(Scalar::acos(q), DualNum::acos(&q));
        check2!(Scalar::atan2(p, q), DualNum::atan2(&p, q));
    }

    #[test]
    fn libm_is_accurate() {
        for k in 0..1000 {
            let x = -10.0 + 0.0213 * k as f64;
            assert!((sin(x) - x.sin()).abs() <= 2.0 * f64::EPSILON);
            assert!((exp(x) - x.exp()).abs() <= 4.0 * f64::EPSILON * x.exp());
        }
    }

    /// The derivative rules take sin and cos from one `sincos`: it must give the bits the
    /// models' own `sin` and `cos` give, or a Jet's value would leave the f64 model's.
    #[test]
    fn sincos_is_sin_and_cos_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        use rand_chacha::ChaCha12Rng;
        let mut rng = ChaCha12Rng::seed_from_u64(2);
        let special = [
            0.0,
            -0.0,
            1e-300,
            1e-9,
            0.785398,
            std::f64::consts::FRAC_PI_4,
            3.14159,
            1e6,
            -7e15,
            1e300,
        ];
        let random = (0..20_000).map(|k| {
            let scale = [1.0, 10.0, 1e3, 1e9][k % 4];
            rng.random_range(-scale..scale)
        });
        for x in special.into_iter().chain(random) {
            let (s, c) = sincos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (sin(x).to_bits(), cos(x).to_bits()),
                "x = {x}"
            );
        }
    }
}
