//! Discrete algebraic Riccati equation and the discrete LQR gain.
//!
//! X = AᵀXA − AᵀXB (R + BᵀXB)⁻¹ BᵀXA + Q, solved by the structured doubling algorithm (SDA,
//! Chu, Fan, Lin 2005): quadratically convergent, no eigen-decomposition, and robust for the
//! stiff, lightly damped models here. The result is checked by its residual.

use nalgebra::DMatrix;

#[derive(Debug, Clone, PartialEq)]
pub enum RiccatiError {
    /// R (or R + BᵀXB) is not positive definite.
    BadWeights,
    /// No stabilising solution: (A, B) not stabilisable or (A, Q) with unobservable modes on
    /// the unit circle.
    NoSolution(String),
}

impl std::fmt::Display for RiccatiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::BadWeights => write!(f, "R must be positive definite"),
            Self::NoSolution(s) => write!(f, "no stabilising Riccati solution: {s}"),
        }
    }
}

/// Stabilising solution of the DARE.
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let n = a.nrows();
    let i = DMatrix::<f64>::identity(n, n);
    let rinv = r
        .clone()
        .cholesky()
        .ok_or(RiccatiError::BadWeights)?
        .inverse();
    let mut ak = a.clone();
    let mut gk = b * &rinv * b.transpose();
    let mut hk = q.clone();
    for _ in 0..100 {
        let w = (&i + &gk * &hk).lu();
        let wa = w
            .solve(&ak)
            .ok_or_else(|| RiccatiError::NoSolution("singular doubling step".into()))?;
        let wg = w
            .solve(&gk)
            .ok_or_else(|| RiccatiError::NoSolution("singular doubling step".into()))?;
        let h_next = &hk + ak.transpose() * &hk * &wa;
        let g_next = &gk + &ak * &wg * ak.transpose();
        let a_next = &ak * &wa;
        let dh = (&h_next - &hk).norm() / h_next.norm().max(1e-300);
        hk = (&h_next + h_next.transpose()) * 0.5;
        gk = (&g_next + g_next.transpose()) * 0.5;
        ak = a_next;
        if !hk.iter().all(|v| v.is_finite()) {
            return Err(RiccatiError::NoSolution("iteration diverged".into()));
        }
        if dh < 1e-15 {
            break;
        }
    }
    let x = hk;
    let res = dare_residual(a, b, q, r, &x);
    if !(res <= 1e-8 * (1.0 + x.norm())) {
        return Err(RiccatiError::NoSolution(format!("residual {res:.2e}")));
    }
    Ok(x)
}

/// ‖AᵀXA − X − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q‖_F.
pub fn dare_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let s = r + b.transpose() * x * b;
    let Some(k) = s.lu().solve(&(b.transpose() * x * a)) else {
        return f64::INFINITY;
    };
    (a.transpose() * x * a - x - a.transpose() * x * b * k + q).norm()
}

/// Discrete LQR: gain K of u = −K x and the Riccati solution X.
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), RiccatiError> {
    let x = dare(a, b, q, r)?;
    let s = r + b.transpose() * &x * b;
    let k = s
        .lu()
        .solve(&(b.transpose() * &x * a))
        .ok_or(RiccatiError::BadWeights)?;
    let rho = super::dense::spectral_radius(&(a - b * &k)).ok_or_else(|| {
        RiccatiError::NoSolution("the closed loop's eigenvalues did not converge".into())
    })?;
    if rho >= 1.0 {
        return Err(RiccatiError::NoSolution(format!(
            "closed loop not stable (spectral radius {rho:.6})"
        )));
    }
    Ok((k, x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_case_matches_closed_form() {
        // x⁺ = a x + b u: X solves b²X² + (r(1 − a²) − q b²) X − q r = 0.
        let (a, b, q, r) = (1.2, 0.5, 2.0, 0.3);
        let x = dare(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            &DMatrix::from_element(1, 1, q),
            &DMatrix::from_element(1, 1, r),
        )
        .unwrap()[0];
        let (qa, qb, qc) = (b * b, r * (1.0 - a * a) - q * b * b, -q * r);
        let exact = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        assert!((x - exact).abs() < 1e-12 * exact, "{x} vs {exact}");
    }

    #[test]
    fn unstable_mimo_residual_and_stability() {
        let a = DMatrix::from_row_slice(3, 3, &[1.1, 0.2, 0.0, 0.0, 0.95, 0.3, 0.1, 0.0, 1.02]);
        let b = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        let q = DMatrix::identity(3, 3);
        let r = DMatrix::identity(2, 2) * 0.1;
        let (k, x) = dlqr(&a, &b, &q, &r).unwrap();
        assert!(dare_residual(&a, &b, &q, &r, &x) < 1e-10 * x.norm());
        let rho = (&a - &b * &k)
            .complex_eigenvalues()
            .iter()
            .map(|e| (e.re * e.re + e.im * e.im).sqrt())
            .fold(0.0, f64::max);
        assert!(rho < 1.0);
        // X is symmetric positive definite.
        assert!(x.clone().cholesky().is_some());
    }

    #[test]
    fn unstabilisable_is_reported() {
        // An unstable mode that B cannot reach.
        let a = DMatrix::from_row_slice(2, 2, &[1.5, 0.0, 0.0, 0.5]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let r = dlqr(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1));
        assert!(matches!(r, Err(RiccatiError::NoSolution(_))), "{r:?}");
    }
}
