//! Small dense solves in place (no allocation), for per-step control laws.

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
}
