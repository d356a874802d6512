//! Discretisation of continuous LTI models ẋ = A x + B u at sample time T.
//!
//! - Zero-order hold: [[A_d, B_d], [0, I]] = exp([[A, B], [0, 0]] T) (Van Loan's augmented
//!   matrix; exact for piecewise-constant inputs, fine when A is singular).
//! - Bilinear (Tustin): A_d = (I − AT/2)⁻¹(I + AT/2), B_d = (I − AT/2)⁻¹ B T, which the paper 4
//!   thesis uses (section 3.2) because it needs no inverse of a singular A.

use nalgebra::DMatrix;

/// Zero-order-hold discretisation. Each input column is scaled by a power of two (exact)
/// to a 1-norm no larger than ‖AT‖₁'s order before the exponential and scaled back after:
/// B_d is linear in B, and a large column (a drift term, an input in small units) would
/// otherwise set the norm that decides the Padé degree and the squarings.
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, t: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let at = a * t;
    let a_norm = (0..n)
        .map(|j| at.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let target = a_norm.max(1e-3);
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&at);
    let mut scales = vec![1.0; m];
    for j in 0..m {
        let col = b.column(j) * t;
        let norm: f64 = col.iter().map(|v| v.abs()).sum();
        let mut s = 1.0;
        while norm * s > target {
            s *= 0.5;
        }
        scales[j] = s;
        aug.view_mut((0, n + j), (n, 1)).copy_from(&(col * s));
    }
    let e = super::expm::expm(&aug);
    let mut bd = e.view((0, n), (n, m)).into_owned();
    for j in 0..m {
        bd.column_mut(j).unscale_mut(scales[j]);
    }
    (e.view((0, 0), (n, n)).into_owned(), bd)
}

/// Bilinear (Tustin) discretisation; `None` if I − AT/2 is singular.
pub fn tustin(a: &DMatrix<f64>, b: &DMatrix<f64>, t: f64) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    let i = DMatrix::<f64>::identity(n, n);
    let lu = (&i - a * (t / 2.0)).lu();
    let ad = lu.solve(&(&i + a * (t / 2.0)))?;
    let bd = lu.solve(&(b * t))?;
    Some((ad, bd))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh_double_integrator_is_exact() {
        // ẍ = u: A_d = [[1, T], [0, 1]], B_d = [T²/2, T].
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let (ad, bd) = zoh(&a, &b, 0.1);
        assert!((ad[(0, 1)] - 0.1).abs() < 1e-14 && (ad[(0, 0)] - 1.0).abs() < 1e-14);
        assert!((bd[0] - 0.005).abs() < 1e-14 && (bd[1] - 0.1).abs() < 1e-14);
    }

    #[test]
    fn zoh_first_order_lag() {
        // ẋ = −a x + b u: A_d = e^{−aT}, B_d = b/a (1 − e^{−aT}).
        let (ad, bd) = zoh(
            &DMatrix::from_element(1, 1, -8.0),
            &DMatrix::from_element(1, 1, 8.0),
            1.0 / 300.0,
        );
        let e = (-8.0f64 / 300.0).exp();
        assert!((ad[0] - e).abs() < 1e-15 && (bd[0] - (1.0 - e)).abs() < 1e-15);
    }

    #[test]
    fn tustin_matches_zoh_to_second_order() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -48.0, -3.2]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 40.0]);
        let t = 1e-3;
        let (az, _) = zoh(&a, &b, t);
        let (at, _) = tustin(&a, &b, t).unwrap();
        assert!((&az - &at).abs().max() < 1e-6 * 50.0);
        // Tustin maps the stable half-plane into the unit disc.
        for e in at.complex_eigenvalues().iter() {
            assert!((e.re * e.re + e.im * e.im).sqrt() < 1.0);
        }
    }
}
