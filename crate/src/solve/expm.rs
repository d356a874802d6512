//! Matrix exponential by scaling and squaring with Padé approximants (Higham, "The scaling
//! and squaring method for the matrix exponential revisited", 2005, Algorithm 2.3): the
//! lowest degree m ∈ {3, 5, 7, 9} whose θ_m bounds ‖A‖₁, else [13/13] after halving A until
//! ‖A/2^s‖₁ ≤ θ13. A discretisation over one control step usually has a small norm, where
//! degree 3 or 5 is already accurate to double precision at a fraction of degree 13's cost.
//! Written here, with arithmetic only, so discretised models are bit-identical natively and
//! in wasm.

use nalgebra::DMatrix;

const B: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];
/// Largest 1-norm for which [13/13] Padé is accurate to double precision (Higham, Table 2.3).
const THETA13: f64 = 5.371920351148152;
/// θ_m and the Padé coefficients b_0 … b_m for m = 3, 5, 7, 9 (Higham, Table 2.3 and eq. 2.4).
const LOW: [(f64, &[f64]); 4] = [
    (1.495585217958292e-2, &[120.0, 60.0, 12.0, 1.0]),
    (
        2.53939833006323e-1,
        &[30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0],
    ),
    (
        9.504178996162932e-1,
        &[
            17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
        ],
    ),
    (
        2.097847961257068,
        &[
            17643225600.0,
            8821612800.0,
            2075673600.0,
            302702400.0,
            30270240.0,
            2162160.0,
            110880.0,
            3960.0,
            90.0,
            1.0,
        ],
    ),
];

fn norm1(a: &DMatrix<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// e^A for a square matrix A.
pub fn expm(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let i = DMatrix::<f64>::identity(n, n);
    let nrm = norm1(a);
    if let Some((_, b)) = LOW.iter().find(|(theta, _)| nrm <= *theta) {
        // U = A Σ_odd b_k A^{k−1}, V = Σ_even b_k A^k, from the even powers.
        let a2 = a * a;
        let mut pow = i.clone(); // A^{2j}
        let mut u_inner = &i * 0.0;
        let mut v = &i * 0.0;
        for j in 0..b.len() / 2 {
            v += &pow * b[2 * j];
            u_inner += &pow * b[2 * j + 1];
            pow = &pow * &a2;
        }
        let u = a * u_inner;
        return (&v - &u)
            .lu()
            .solve(&(&v + &u))
            .expect("V − U is nonsingular for ‖A‖ ≤ θ_m");
    }
    // Halve until ‖A/2^s‖₁ ≤ θ13 (exact: powers of two).
    let mut s = 0;
    let mut scale = 1.0;
    while nrm * scale > THETA13 {
        scale *= 0.5;
        s += 1;
    }
    let a = a * scale;
    let a2 = &a * &a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let u_inner = &a6 * (&a6 * B[13] + &a4 * B[11] + &a2 * B[9])
        + &a6 * B[7]
        + &a4 * B[5]
        + &a2 * B[3]
        + &i * B[1];
    let u = &a * u_inner;
    let v = &a6 * (&a6 * B[12] + &a4 * B[10] + &a2 * B[8])
        + &a6 * B[6]
        + &a4 * B[4]
        + &a2 * B[2]
        + &i * B[0];
    let mut r = (&v - &u)
        .lu()
        .solve(&(&v + &u))
        .expect("V − U is nonsingular for ‖A‖ ≤ θ13");
    for _ in 0..s {
        r = &r * &r;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each low Padé degree, used just inside its θ_m, against a 60-term Taylor series (which
    /// converges to rounding for these norms): relative error at double precision.
    #[test]
    fn every_pade_degree_is_accurate_inside_its_theta() {
        let base = DMatrix::from_row_slice(
            4,
            4,
            &[
                -1.0, 0.3, 0.0, 0.2, 0.5, -2.0, 1.0, 0.0, 0.0, 0.7, -0.4, 1.1, -0.6, 0.0, 0.2, -1.5,
            ],
        );
        let n1 = norm1(&base);
        for theta in LOW.iter().map(|(t, _)| *t).chain([THETA13]) {
            let a = &base * (0.999 * theta / n1);
            let (mut term, mut y) = (
                DMatrix::<f64>::identity(4, 4),
                DMatrix::<f64>::identity(4, 4),
            );
            for k in 1..60 {
                term = &term * &a / k as f64;
                y += &term;
            }
            let e = expm(&a);
            let err = (&e - &y).amax() / y.amax();
            assert!(
                err < 1e-14,
                "‖A‖₁ = {}: relative error {err:e}",
                0.999 * theta
            );
        }
    }

    #[test]
    fn matches_closed_forms_and_nalgebra() {
        // Rotation generator: e^{[[0, −t], [t, 0]]} = [[cos t, −sin t], [sin t, cos t]].
        let t = 2.3;
        let e = expm(&DMatrix::from_row_slice(2, 2, &[0.0, -t, t, 0.0]));
        assert!((e[(0, 0)] - t.cos()).abs() < 1e-14 && (e[(1, 0)] - t.sin()).abs() < 1e-14);
        // Nilpotent: e^N = I + N.
        let e = expm(&DMatrix::from_row_slice(2, 2, &[0.0, 7.0, 0.0, 0.0]));
        assert_eq!(e[(0, 1)], 7.0);
        // A stiff, large-norm matrix against an independent reference: a 40-term Taylor
        // series of e^{A/2^10}, squared 10 times.
        let a =
            DMatrix::from_row_slice(3, 3, &[-200.0, 3.0, 0.5, 1.0, -0.3, 2.0, 0.0, -40.0, -1.0])
                * 0.05;
        let small = &a / 1024.0;
        let (mut term, mut y) = (
            DMatrix::<f64>::identity(3, 3),
            DMatrix::<f64>::identity(3, 3),
        );
        for k in 1..40 {
            term = &term * &small / k as f64;
            y += &term;
        }
        for _ in 0..10 {
            y = &y * &y;
        }
        let x = expm(&a);
        assert!((&x - &y).abs().max() < 1e-12 * y.abs().max(), "{x} vs {y}");
    }
}
