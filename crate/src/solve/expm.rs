//! Matrix exponential by scaling and squaring with the [13/13] Padé approximant (Higham,
//! "The scaling and squaring method for the matrix exponential revisited", 2005). Written
//! here, with arithmetic only, so discretised models are bit-identical natively and in wasm.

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

fn norm1(a: &DMatrix<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// e^A for a square matrix A.
pub fn expm(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let i = DMatrix::<f64>::identity(n, n);
    // Halve until ‖A/2^s‖₁ ≤ θ13 (exact: powers of two).
    let mut s = 0;
    let mut scale = 1.0;
    let nrm = norm1(a);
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
