//! Continuous algebraic Riccati equations, including the indefinite H∞ form.
//!
//! Solves AᵀX + XA − X G X + Q = 0 for symmetric G that may be indefinite:
//! - LQR: G = B R⁻¹ Bᵀ;
//! - H∞ state feedback (paper 2 eq. 34, the uncertainty pulled out as an LFT):
//!   G = B2 R⁻¹ B2ᵀ − γ⁻² B1 B1ᵀ.
//!
//! Method: the matrix sign function of the Hamiltonian H = [[A, −G], [−Q, −Aᵀ]] by Newton's
//! iteration with determinant scaling (Roberts 1971; Byers 1987), which needs no eigenvalue
//! ordering and fails loudly when H has eigenvalues on the imaginary axis (γ too small); X
//! from the stable invariant subspace, then Newton–Kleinman steps (one Lyapunov solve each)
//! polish it to working precision. The solution is accepted only if it is symmetric, the
//! residual is small and A − G X is Hurwitz (stabilising); for H∞ also X ⪰ 0.

use super::dense::lyapunov;
use nalgebra::DMatrix;

#[derive(Debug, Clone, PartialEq)]
pub enum CareError {
    /// The Hamiltonian has eigenvalues on (or numerically at) the imaginary axis: no
    /// stabilising solution. For H∞ this means γ is below the achievable level.
    ImaginaryAxisEigenvalues,
    /// A solution was found but it is not stabilising, or (H∞) not positive semidefinite.
    NotStabilising(String),
    Numerical(String),
}

impl std::fmt::Display for CareError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::ImaginaryAxisEigenvalues => write!(f, "the Hamiltonian has eigenvalues on the imaginary axis: no stabilising solution (for H∞, γ is too small)"),
            Self::NotStabilising(s) => write!(f, "no stabilising solution: {s}"),
            Self::Numerical(s) => write!(f, "numerical failure: {s}"),
        }
    }
}

/// ‖AᵀX + XA − XGX + Q‖_F.
pub fn care_residual(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    (a.transpose() * x + x * a - x * g * x + q).norm()
}

/// Largest real part of the eigenvalues of M (+∞ if they cannot be computed: treated as
/// not stable).
pub fn spectral_abscissa(m: &DMatrix<f64>) -> f64 {
    super::dense::spectral_abscissa(m).unwrap_or(f64::INFINITY)
}

/// sign(H) by scaled Newton iteration.
fn sign(h: &DMatrix<f64>) -> Result<DMatrix<f64>, CareError> {
    let n2 = h.nrows();
    let mut z = h.clone();
    for _ in 0..100 {
        let lu = z.clone().lu();
        let det = lu.determinant();
        if !det.is_finite() || det == 0.0 {
            return Err(CareError::ImaginaryAxisEigenvalues);
        }
        let zi = lu
            .try_inverse()
            .ok_or(CareError::ImaginaryAxisEigenvalues)?;
        // Determinant scaling c = |det Z|^(−1/n) speeds the early steps (libm for bitwise
        // reproducibility across targets).
        let c = crate::math::exp(-crate::math::ln(det.abs()) / n2 as f64);
        let next = (&z * c + &zi / c) * 0.5;
        let change = (&next - &z).norm() / next.norm().max(1e-300);
        z = next;
        if change < 1e-13 {
            // A Hamiltonian's sign squares to I, has trace 0 (n stable, n unstable
            // eigenvalues) and commutes with H; anything else means eigenvalues on the imaginary axis, which
            // Newton's iteration cannot split.
            let n2i = DMatrix::<f64>::identity(n2, n2);
            let commutes = (&z * h - h * &z).norm() <= 1e-6 * h.norm();
            if (&z * &z - &n2i).norm() > 1e-8 * (n2 as f64).sqrt()
                || z.trace().abs() > 0.5
                || !commutes
            {
                return Err(CareError::ImaginaryAxisEigenvalues);
            }
            return Ok(z);
        }
    }
    Err(CareError::ImaginaryAxisEigenvalues)
}

/// Stabilising solution of AᵀX + XA − XGX + Q = 0 (G, Q symmetric; G may be indefinite).
pub fn care_general(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, CareError> {
    let n = a.nrows();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let w = sign(&h)?;
    // The stable subspace is ker(W + I): [W12; W22 + I] X = −[W11 + I; W21].
    let i = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(w.view((n, n), (n, n)) + &i));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(w.view((0, 0), (n, n)) + &i)));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-w.view((n, 0), (n, n))));
    let lt = lhs.transpose();
    let mut x = (&lt * &lhs)
        .lu()
        .solve(&(&lt * &rhs))
        .ok_or_else(|| CareError::Numerical("singular subspace equations".into()))?;
    x = (&x + x.transpose()) * 0.5;
    // Newton–Kleinman refinement: (A − GX)ᵀ X⁺ + X⁺ (A − GX) = −Q − X G X.
    for _ in 0..8 {
        let acl = a - g * &x;
        let rhs = -(q + &x * g * &x);
        let Some(xn) = lyapunov(&acl, &rhs) else {
            break;
        };
        let xn = (&xn + xn.transpose()) * 0.5;
        let better = care_residual(a, g, q, &xn) < care_residual(a, g, q, &x);
        let step = (&xn - &x).norm();
        if better {
            x = xn;
        }
        if !better || step <= 1e-15 * x.norm() {
            break;
        }
    }
    let res = care_residual(a, g, q, &x);
    let scale = (a.norm() * x.norm() + q.norm() + x.norm() * g.norm() * x.norm()).max(1e-300);
    if !(res <= 1e-9 * scale) {
        return Err(CareError::Numerical(format!(
            "relative residual {:.2e}",
            res / scale
        )));
    }
    let alpha = spectral_abscissa(&(a - g * &x));
    if alpha >= 0.0 {
        return Err(CareError::NotStabilising(format!(
            "A − GX has an eigenvalue with real part {alpha:.3e}"
        )));
    }
    Ok(x)
}

/// LQR CARE: G = B R⁻¹ Bᵀ; returns (K, X) with u = −K x, K = R⁻¹ Bᵀ X.
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), CareError> {
    let rinv = r
        .clone()
        .cholesky()
        .ok_or_else(|| CareError::Numerical("R must be positive definite".into()))?
        .inverse();
    let x = care_general(a, &(b * &rinv * b.transpose()), q)?;
    Ok((&rinv * b.transpose() * &x, x))
}

/// H∞ state-feedback Riccati equation AᵀX + XA + X(γ⁻² B1B1ᵀ − B2R⁻¹B2ᵀ)X + Q = 0.
/// Returns X ⪰ 0 (stabilising) or why none exists at this γ.
pub fn hinf(
    a: &DMatrix<f64>,
    b1: &DMatrix<f64>,
    b2: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    gamma: f64,
) -> Result<DMatrix<f64>, CareError> {
    if !(gamma > 0.0) {
        return Err(CareError::Numerical("γ must be positive".into()));
    }
    let rinv = r
        .clone()
        .cholesky()
        .ok_or_else(|| CareError::Numerical("R must be positive definite".into()))?
        .inverse();
    let g = b2 * &rinv * b2.transpose() - b1 * b1.transpose() / (gamma * gamma);
    let x = care_general(a, &g, q)?;
    let n = x.nrows();
    let shift = 1e-10 * x.norm().max(1.0);
    if (&x + DMatrix::identity(n, n) * shift).cholesky().is_none() {
        return Err(CareError::NotStabilising(
            "the stabilising solution is not positive semidefinite (γ too small)".into(),
        ));
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(r, c, v)
    }

    #[test]
    fn scalar_lqr_and_hinf_closed_forms() {
        // 2aX − gX² + q = 0, stabilising root X = (a + √(a² + gq))/g.
        let (a, b, q, r) = (0.7, 2.0, 3.0, 0.5);
        let (_, x) = lqr(
            &m(1, 1, &[a]),
            &m(1, 1, &[b]),
            &m(1, 1, &[q]),
            &m(1, 1, &[r]),
        )
        .unwrap();
        let g = b * b / r;
        assert!((x[0] - (a + (a * a + g * q).sqrt()) / g).abs() < 1e-12);
        // H∞ with disturbance gain d: g = b²/r − d²/γ².
        let d = 1.5;
        let gamma = 2.0;
        let x = hinf(
            &m(1, 1, &[a]),
            &m(1, 1, &[d]),
            &m(1, 1, &[b]),
            &m(1, 1, &[q]),
            &m(1, 1, &[r]),
            gamma,
        )
        .unwrap();
        let g = b * b / r - d * d / (gamma * gamma);
        assert!((x[0] - (a + (a * a + g * q).sqrt()) / g).abs() < 1e-12);
        // γ small enough that a² + gq < 0: the Hamiltonian has imaginary eigenvalues.
        let e = hinf(
            &m(1, 1, &[a]),
            &m(1, 1, &[d]),
            &m(1, 1, &[b]),
            &m(1, 1, &[q]),
            &m(1, 1, &[r]),
            0.5,
        )
        .unwrap_err();
        assert!(
            matches!(
                e,
                CareError::ImaginaryAxisEigenvalues | CareError::NotStabilising(_)
            ),
            "{e:?}"
        );
    }

    #[test]
    fn pendulum_care_agrees_with_kleinman_from_a_dare_gain() {
        // Paper 2's pendulum linearised at the upright (exact Jacobian), 6 states, 2 inputs.
        let p = crate::plant::build("triple-pendulum", &[]).unwrap();
        let (x0, u0) = p.operating_point();
        let (a, b) = crate::plant::jacobian(p.as_ref(), &x0, &u0, &[0.0; 3]);
        let q = DMatrix::identity(6, 6) * 10.0;
        let r = DMatrix::identity(2, 2);
        let (k, x) = lqr(&a, &b, &q, &r).unwrap();
        let g = &b * &b.transpose();
        assert!(care_residual(&a, &g, &q, &x) <= 1e-9 * x.norm() * a.norm());
        assert!(spectral_abscissa(&(&a - &b * &k)) < 0.0);
        // Independent reference: Newton–Kleinman from a stabilising gain of the sampled
        // system's DARE, iterated on its own (no sign function).
        let (ad, bd) = crate::solve::discretize::zoh(&a, &b, 1e-3);
        let (kd, _) = crate::solve::riccati::dlqr(&ad, &bd, &(&q * 1e-3), &(&r * 1e-3)).unwrap();
        let mut kk = kd;
        let mut xr = DMatrix::zeros(6, 6);
        for _ in 0..30 {
            let acl = &a - &b * &kk;
            xr = lyapunov(&acl, &(-(&q + kk.transpose() * &r * &kk))).unwrap();
            kk = r.clone().lu().solve(&(b.transpose() * &xr)).unwrap();
        }
        assert!(
            (&x - &xr).norm() <= 1e-9 * x.norm(),
            "{}",
            (&x - &xr).norm() / x.norm()
        );
    }

    #[test]
    fn hinf_gamma_search_brackets_the_optimum() {
        // Pendulum with the uncertainty entering through B1 = I on the velocity rows (0.2,
        // the paper's bound on rows 4–6 of Q): feasibility is monotone in γ.
        let p = crate::plant::build("triple-pendulum", &[]).unwrap();
        let (x0, u0) = p.operating_point();
        let (a, b) = crate::plant::jacobian(p.as_ref(), &x0, &u0, &[0.0; 3]);
        let mut b1 = DMatrix::zeros(6, 3);
        for i in 0..3 {
            b1[(3 + i, i)] = 0.2;
        }
        let q = DMatrix::identity(6, 6);
        let r = DMatrix::identity(2, 2);
        assert!(hinf(&a, &b1, &b, &q, &r, 1e3).is_ok());
        let (mut lo, mut hi) = (1e-3, 1e3);
        assert!(hinf(&a, &b1, &b, &q, &r, lo).is_err());
        for _ in 0..40 {
            let mid = (lo * hi).sqrt();
            if hinf(&a, &b1, &b, &q, &r, mid).is_ok() {
                hi = mid
            } else {
                lo = mid
            }
        }
        let x = hinf(&a, &b1, &b, &q, &r, hi * 1.01).unwrap();
        let g = &b * &b.transpose() - &b1 * b1.transpose() / ((hi * 1.01) * (hi * 1.01));
        assert!(care_residual(&a, &g, &q, &x) <= 1e-8 * x.norm().max(1.0) * a.norm());
        assert!(hi > 1e-3 && hi < 1e3, "γ* = {hi}");
    }
}
