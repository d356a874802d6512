//! tanh in pure f64 arithmetic: the same bits on every target, in about half libm's time.
//!
//! Why not `libm::tanh`: the models' smooth switches (paper 1's slack wire, eq. (10)'s
//! Makkar friction) put three tanh in every evaluation of the forearm, 200 evaluations per
//! iLQG pass of Fine 4 ms, and libm's tanh (musl's) goes through `expm1` with two dependent
//! divisions: 35 % of a Fine 4 ms solve was spent there. This one takes one branch per
//! range and at most one division:
//! - |x| < 0.55: tanh x = x + x·s·P(s), s = x², P a degree-10 Chebyshev fit of
//!   (tanh √s / √s − 1)/s on [0, 0.55²] (error of the fit 2.6·10⁻¹⁸ relative, below half an
//!   ulp), evaluated by Estrin's scheme (short dependency chains, no division);
//! - 0.55 ≤ |x| ≤ 20: tanh x = 1 − 2/(e^{2|x|} + 1), with e^y = 2^k · 2^{j/32} · e^r,
//!   y = (32k + j)·ln2/32 + r, |r| ≤ ln2/64 (a 32-entry table of 2^{j/32} in two parts and
//!   the degree-6 Taylor polynomial of e^r − 1, whose remainder is below 4·10⁻¹⁸). The
//!   result is ≥ 0.5 there, so e's rounding reaches it damped;
//! - |x| > 20: ±1 (tanh 20 rounds to 1), NaN stays NaN.
//!
//! Accuracy, against 200-bit mpmath over 125 000 arguments in [10⁻¹⁰, 20]: at most 1.48
//! ulp (worst just above the 0.55 seam, where 1 − 2/(e+1) loses a bit to cancellation),
//! 0.5 ulp below 0.125; musl documents up to 2 ulp for its own in [0.1, 0.2554]. Every
//! constant is written as its bits, computed with mpmath; the rounding to an integer is the
//! 1.5·2⁵² trick (IEEE addition, so wasm and x86 agree bit for bit: no FMA, no `round`).

/// 2^{j/32} for j = 0..31 as (hi, lo): hi the nearest double, lo the nearest double of the
/// remainder.
const EXP2_32: [(u64, u64); 32] = [
    (0x3ff0000000000000, 0x0),
    (0x3ff059b0d3158574, 0x3c8d73e2a475b465),
    (0x3ff0b5586cf9890f, 0x3c98a62e4adc610b),
    (0x3ff11301d0125b51, 0xbc96c51039449b3a),
    (0x3ff172b83c7d517b, 0xbc819041b9d78a76),
    (0x3ff1d4873168b9aa, 0x3c9e016e00a2643c),
    (0x3ff2387a6e756238, 0x3c99b07eb6c70573),
    (0x3ff29e9df51fdee1, 0x3c8612e8afad1255),
    (0x3ff306fe0a31b715, 0x3c86f46ad23182e4),
    (0x3ff371a7373aa9cb, 0xbc963aeabf42eae2),
    (0x3ff3dea64c123422, 0x3c8ada0911f09ebc),
    (0x3ff44e086061892d, 0x3c489b7a04ef80d0),
    (0x3ff4bfdad5362a27, 0x3c7d4397afec42e2),
    (0x3ff5342b569d4f82, 0xbc807abe1db13cad),
    (0x3ff5ab07dd485429, 0x3c96324c054647ad),
    (0x3ff6247eb03a5585, 0xbc9383c17e40b497),
    (0x3ff6a09e667f3bcd, 0xbc9bdd3413b26456),
    (0x3ff71f75e8ec5f74, 0xbc816e4786887a99),
    (0x3ff7a11473eb0187, 0xbc841577ee04992f),
    (0x3ff82589994cce13, 0xbc9d4c1dd41532d8),
    (0x3ff8ace5422aa0db, 0x3c96e9f156864b27),
    (0x3ff93737b0cdc5e5, 0xbc675fc781b57ebc),
    (0x3ff9c49182a3f090, 0x3c7c7c46b071f2be),
    (0x3ffa5503b23e255d, 0xbc9d2f6edb8d41e1),
    (0x3ffae89f995ad3ad, 0x3c97a1cd345dcc81),
    (0x3ffb7f76f2fb5e47, 0xbc75584f7e54ac3b),
    (0x3ffc199bdd85529c, 0x3c811065895048dd),
    (0x3ffcb720dcef9069, 0x3c7503cbd1e949db),
    (0x3ffd5818dcfba487, 0x3c82ed02d75b3707),
    (0x3ffdfc97337b9b5f, 0xbc91a5cd4f184b5c),
    (0x3ffea4afa2a490da, 0xbc9e9c23179c2893),
    (0x3fff50765b6e4540, 0x3c99d3e12dd8a18b),
];

/// P(s), ascending: P(0) = −1/3, then 2/15, −17/315, … perturbed by the fit.
const P: [u64; 11] = [
    0xbfd5555555555555,
    0x3fc1111111111032,
    0xbfaba1ba1b9fec84,
    0x3f9664f487713373,
    0xbf8226e32f00cf0c,
    0x3f6d6d339333f329,
    0xbf57d97cfd138c28,
    0x3f434c5a8a996cd4,
    0xbf2ec1091436eb2a,
    0x3f164fd88e9900a4,
    0xbef59a834187ce22,
];
/// 32/ln 2, and ln 2/32 split so that N·hi is exact for N < 2¹¹ (hi has 42 bits).
const INV_LN2_32: u64 = 0x40471547652b82fe;
const LN2_32_HI: u64 = 0x3f962e42fefa3800;
const LN2_32_LO: u64 = 0x3cdef35793c76730;
/// 1/n! for n = 2..6.
const C: [u64; 5] = [
    0x3fe0000000000000,
    0x3fc5555555555555,
    0x3fa5555555555555,
    0x3f81111111111111,
    0x3f56c16c16c16c17,
];
/// Adding 1.5·2⁵² rounds a double below 2⁵¹ to the nearest integer, found in the low bits.
const ROUND: f64 = 6755399441055744.0;
/// Below: the polynomial; above: the exponential.
const SEAM: f64 = 0.55;

#[inline(always)]
fn f(b: u64) -> f64 {
    f64::from_bits(b)
}

/// tanh x to within 1.5 ulp, bit-identical on every target (see the module docs).
#[inline]
pub fn tanh(x: f64) -> f64 {
    let a = x.abs();
    let t = if a < SEAM {
        let s = a * a;
        let (s2, s4) = (s * s, s * s * (s * s));
        let s8 = s4 * s4;
        let p = |i: usize| f(P[i]);
        let q = ((p(0) + s * p(1)) + s2 * (p(2) + s * p(3)))
            + s4 * ((p(4) + s * p(5)) + s2 * (p(6) + s * p(7)))
            + s8 * ((p(8) + s * p(9)) + s2 * p(10));
        a + a * (s * q)
    } else if a <= 20.0 {
        let y = a + a;
        let t = y * f(INV_LN2_32) + ROUND;
        let n = t.to_bits() as u32; // y < 40: N < 1 847, k < 58
        let nf = t - ROUND;
        let r = (y - nf * f(LN2_32_HI)) - nf * f(LN2_32_LO);
        let (r2, r4) = (r * r, r * r * (r * r));
        let c = |i: usize| f(C[i]);
        let em_r = r + r2 * ((c(0) + r * c(1)) + r2 * (c(2) + r * c(3)) + r4 * c(4));
        let (hi, lo) = EXP2_32[(n & 31) as usize];
        let (hi, lo) = (f(hi), f(lo));
        let scale = f(((1023 + (n >> 5)) as u64) << 52);
        let e = scale * hi + scale * (lo + hi * em_r);
        1.0 - 2.0 / (e + 1.0)
    } else if a > 20.0 {
        1.0
    } else {
        return x; // NaN
    };
    t.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(got: f64, want: f64) -> f64 {
        let ulp = f64::from_bits(want.abs().to_bits() + 1) - want.abs();
        (got - want).abs() / ulp
    }

    /// Against values of tanh to 200 bits (mpmath; as the nearest double hi and the rest
    /// lo), at the seams of each range and across them: within 1.5 ulp of the exact value.
    #[test]
    fn tanh_is_within_one_and_a_half_ulp_of_the_exact_value() {
        let exact: [(f64, u64, u64); 24] = [
            (1e-300, 0x1a56e1fc2f8f359, 0x0),
            (2.5e-10, 0x3df12e0be826d695, 0xb9da68cd9e985016),
            (3.7e-09, 0x3e2fc862d3e17360, 0xba94e6dbdbb35310),
            (0.001, 0x3f50624d77516ce2, 0x3bd503e7c8bbc70e),
            (0.03125, 0x3f9ffd559992b1de, 0x3c24182fe0b9c110),
            (0.1, 0x3fb983d7795f413a, 0x3c50562af1da747b),
            (0.2554, 0x3fcfff9b3e30a278, 0xbc1ce2533c368f6a),
            (0.3, 0x3fd2a4dda7d914fa, 0xbc5dcaef7d34268a),
            (0.5, 0x3fdd9353d7568af3, 0x3c7944a3b887196c),
            (0.5493061443340549, 0x3fe0000000000000, 0x3c839c13b35800f0),
            (0.5499999999999999, 0x3fe00442f6419202, 0x3c5688202141bf5a),
            (0.55, 0x3fe00442f6419203, 0xbc7a6f0615dc969b),
            (0.5500000000000002, 0x3fe00442f6419204, 0xbc8d400a1a04ce88),
            (0.6, 0x3fe12f8292d2ccfc, 0xbc80d9ae81e75aab),
            (0.8, 0x3fe53fca0a748a41, 0xbc81aa426c56dd47),
            (1.0, 0x3fe85efab514f394, 0x3c85618caf8a4f11),
            (1.5, 0x3fecf6f9786df577, 0x3c8834edd51ae31e),
            (2.2, 0x3fef3949a819042d, 0x3c5f62f08eabba7e),
            (3.7, 0x3feff5fdc948488c, 0xbc887a663d4ad689),
            (5.0, 0x3fefff419668df11, 0x3c7a800b7186cb57),
            (9.9, 0x3feffffffd4bfec7, 0xbc609d4a7893b507),
            (15.0, 0x3feffffffffff96a, 0x3c81f3d538340ee1),
            (19.06, 0x3fefffffffffffff, 0x3c8fe69b67ca73ff),
            (19.99, 0x3ff0000000000000, 0xbc63fce487f69ea0),
        ];
        for (x, hi, lo) in exact {
            let (hi, lo) = (f64::from_bits(hi), f64::from_bits(lo));
            let ulp = f64::from_bits(hi.to_bits() + 1) - hi;
            for (x, sign) in [(x, 1.0), (-x, -1.0)] {
                let err = ((tanh(x) - sign * hi) - sign * lo).abs() / ulp;
                assert!(err <= 1.5, "tanh({x}) = {:e}: {err:.2} ulp", tanh(x));
            }
        }
    }

    /// Against libm's tanh (≤ 2 ulp by its docs) over every range, and the shape a solver
    /// relies on: odd, monotone across the seam at 0.55 (no step a derivative would see),
    /// ±1 beyond 20, ±0 and NaN kept.
    #[test]
    fn tanh_agrees_with_libm_and_is_odd_and_monotone() {
        use rand::{Rng, SeedableRng};
        use rand_chacha::ChaCha12Rng;
        let mut rng = ChaCha12Rng::seed_from_u64(4);
        let mut worst: f64 = 0.0;
        for k in 0..200_000 {
            let x = match k % 4 {
                0 => rng.random_range(-0.6..0.6),
                1 => rng.random_range(-25.0..25.0),
                2 => 10f64.powf(rng.random_range(-12.0..1.3)),
                _ => rng.random_range(0.5..0.6),
            };
            let (mine, libm) = (tanh(x), libm::tanh(x));
            worst = worst.max(ulps(mine, libm));
            assert_eq!(tanh(-x).to_bits(), (-mine).to_bits(), "odd at {x}");
        }
        assert!(worst <= 2.0, "{worst} ulp from libm"); // 2 on this sample
        let mut x = SEAM;
        for _ in 0..64 {
            x = f64::from_bits(x.to_bits() - 1);
        }
        let mut last = tanh(x);
        for _ in 0..128 {
            x = f64::from_bits(x.to_bits() + 1);
            assert!(tanh(x) >= last, "tanh falls at {x}");
            last = tanh(x);
        }
        assert_eq!(tanh(20.5), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
        assert!(tanh(f64::NAN).is_nan());
    }
}
