//! Small dense solves in place (no allocation), for per-step control laws, and a
//! pseudo-inverse from arithmetic only (nalgebra's SVD calls `hypot`, which differs in the
//! last bit between targets; see crate::math).

use nalgebra::DMatrix;

/// Solve A x = b for a row-major n × n `a` by Gaussian elimination with partial pivoting;
/// `b` becomes x. Returns false if A is singular to working precision.
pub fn solve_in_place(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    let scale = a
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))
            .unwrap();
        if a[p * n + c].abs() <= 1e-14 * scale {
            return false;
        }
        if p != c {
            for k in 0..n {
                a.swap(p * n + k, c * n + k);
            }
            b.swap(p, c);
        }
        for r in c + 1..n {
            let f = a[r * n + c] / a[c * n + c];
            for k in c..n {
                a[r * n + k] -= f * a[c * n + k];
            }
            b[r] -= f * b[c];
        }
    }
    for c in (0..n).rev() {
        let mut s = b[c];
        for k in c + 1..n {
            s -= a[c * n + k] * b[k];
        }
        b[c] = s / a[c * n + c];
    }
    true
}

/// Moore–Penrose pseudo-inverse of a matrix of full row or column rank, by the normal
/// equations with a relative ridge of 1e-12 (so a rank-deficient input gives a usable
/// least-squares / minimum-norm answer rather than a failure). `None` if not finite.
pub fn pinv(m: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let tall = m.nrows() >= m.ncols();
    let g = if tall {
        m.transpose() * m
    } else {
        m * m.transpose()
    };
    let k = g.nrows();
    let ridge = 1e-12
        * (0..k)
            .map(|i| g[(i, i)])
            .sum::<f64>()
            .max(f64::MIN_POSITIVE)
        / k as f64;
    let g = g + DMatrix::identity(k, k) * ridge;
    let inv = g.lu().try_inverse()?;
    let p = if tall {
        inv * m.transpose()
    } else {
        m.transpose() * inv
    };
    p.iter().all(|v| v.is_finite()).then_some(p)
}

/// Solve the Lyapunov equation Aᵀ X + X A = C (n small) by vectorisation:
/// (I ⊗ Aᵀ + Aᵀ ⊗ I) vec X = vec C. `None` if A has eigenvalues λi + λj = 0.
pub fn lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let at = a.transpose();
    let mut k = DMatrix::zeros(n * n, n * n);
    // Column-major vec: X[(i, j)] is entry j*n + i.
    for j in 0..n {
        for i in 0..n {
            let row = j * n + i;
            for l in 0..n {
                // (Aᵀ X)[(i, j)] = Σ_l Aᵀ[(i, l)] X[(l, j)]
                k[(row, j * n + l)] += at[(i, l)];
                // (X A)[(i, j)] = Σ_l X[(i, l)] A[(l, j)]
                k[(row, l * n + i)] += a[(l, j)];
            }
        }
    }
    let v = DMatrix::from_column_slice(n * n, 1, c.as_slice());
    let x = k.lu().solve(&v)?;
    Some(DMatrix::from_column_slice(n, n, x.as_slice()))
}

/// Eigenvalues of a square matrix by the real Schur form, with a bound on the QR sweeps:
/// nalgebra's `complex_eigenvalues` iterates without limit and never returns on some
/// matrices (a run that asked for an LQR with R = 1e8 on the soft arm hung there). `None` if
/// the form did not converge or the matrix is not finite.
pub fn eigenvalues(m: &DMatrix<f64>) -> Option<Vec<nalgebra::Complex<f64>>> {
    if m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let schur = m.clone().try_schur(f64::EPSILON, 100 * m.nrows().max(10))?;
    Some(schur.complex_eigenvalues().iter().copied().collect())
}

/// Largest |λ| (None: see [`eigenvalues`]).
pub fn spectral_radius(m: &DMatrix<f64>) -> Option<f64> {
    eigenvalues(m).map(|e| {
        e.iter()
            .map(|e| (e.re * e.re + e.im * e.im).sqrt())
            .fold(0.0, f64::max)
    })
}

/// Largest Re λ (None: see [`eigenvalues`]).
pub fn spectral_abscissa(m: &DMatrix<f64>) -> Option<f64> {
    eigenvalues(m).map(|e| e.iter().map(|e| e.re).fold(f64::NEG_INFINITY, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn matches_nalgebra_lu_and_detects_singular() {
        let a = [0.0, 2.0, 1.0, 1.0, -1.0, 3.0, 4.0, 0.5, -2.0];
        let b = [1.0, -2.0, 0.5];
        let (mut a1, mut b1) = (a, b);
        assert!(solve_in_place(&mut a1, &mut b1, 3));
        let x = DMatrix::from_row_slice(3, 3, &a)
            .lu()
            .solve(&DVector::from_row_slice(&b))
            .unwrap();
        for i in 0..3 {
            assert!((b1[i] - x[i]).abs() < 1e-14);
        }
        let mut s = [1.0, 2.0, 2.0, 4.0];
        assert!(!solve_in_place(&mut s, &mut [1.0, 1.0], 2));
    }

    #[test]
    fn lyapunov_residual() {
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.0, 0.0, -3.0, 1.0, 0.5, 0.0, -2.0]);
        let c = DMatrix::from_row_slice(3, 3, &[-1.0, 0.2, 0.0, 0.2, -2.0, 0.1, 0.0, 0.1, -1.0]);
        let x = lyapunov(&a, &c).unwrap();
        assert!((a.transpose() * &x + &x * &a - &c).norm() < 1e-12);
    }

    #[test]
    fn pinv_matches_svd_on_tall_and_wide() {
        let tall = DMatrix::from_row_slice(3, 2, &[30.72, 0.0, -30.72, 27.0, 0.0, -27.0]);
        let wide = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 0.5, -1.0, 0.0, 3.0]);
        for m in [tall, wide] {
            let (a, b) = (pinv(&m).unwrap(), m.clone().pseudo_inverse(1e-14).unwrap());
            assert!((&a - &b).abs().max() < 1e-9 * b.abs().max(), "{a} vs {b}");
        }
    }
}
