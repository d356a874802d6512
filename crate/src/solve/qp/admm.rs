//! ADMM for the dense MPC QP ([`super`]): minimise ½ xᵀPx + qᵀx subject to l ≤ Ax ≤ u.
//!
//! Operator splitting (ADMM) in the form of OSQP (Stellato et al., 2020), specialised to the
//! small dense problems a condensed MPC produces:
//! - the matrix K = P + σI + Aᵀ diag(ρ) A is factored once (Cholesky) and reused while the
//!   matrices stay the same — an MPC with a fixed model only changes q, l and u between
//!   steps ([`QpSolver::update_vectors`]), and re-factors only when ρ adapts;
//! - equality rows (l = u) get a 10³ larger ρ, as OSQP does;
//! - warm start from any (x, y), e.g. the previous step's solution shifted by one stage;
//! - primal and dual infeasibility detected from the iterate differences (certificates);
//! - Ruiz equilibration of [P Aᵀ; A 0] and cost scaling, as OSQP does, so badly scaled MPC
//!   problems (tiny tracking Hessians next to unit slew rows and heavy slack prices) converge;
//!   iterations run on the scaled problem, residuals and polishing on the original;
//! - solution polishing: guess the active set from the duals, solve the equality-constrained
//!   QP on it exactly (with iterative refinement) and keep it if it is primal and dual
//!   feasible — which turns ADMM's moderate accuracy into a vertex-exact answer.

use super::{check_problem, inf_norm, replace_vectors, QpResult, QpStatus, INF};
use nalgebra::{DMatrix, DVector};

#[derive(Clone, Debug)]
pub struct QpSettings {
    pub rho: f64,
    pub sigma: f64,
    /// Over-relaxation α ∈ (0, 2).
    pub alpha: f64,
    pub eps_abs: f64,
    pub eps_rel: f64,
    pub eps_infeasible: f64,
    pub max_iter: usize,
    /// Residuals are checked (and ρ adapted) every this many iterations.
    pub check_every: usize,
    pub adaptive_rho: bool,
    pub polish: bool,
}

impl Default for QpSettings {
    fn default() -> Self {
        Self {
            rho: 0.1,
            sigma: 1e-6,
            alpha: 1.6,
            eps_abs: 1e-6,
            eps_rel: 1e-6,
            eps_infeasible: 1e-7,
            max_iter: 4000,
            check_every: 5,
            adaptive_rho: true,
            polish: true,
        }
    }
}

pub struct QpSolver {
    p: DMatrix<f64>,
    q: DVector<f64>,
    a: DMatrix<f64>,
    l: DVector<f64>,
    u: DVector<f64>,
    // Scaled problem: P̄ = c D P D, q̄ = c D q, Ā = E A D, l̄ = E l, ū = E u.
    d: DVector<f64>,
    e: DVector<f64>,
    c: f64,
    ps: DMatrix<f64>,
    qs: DVector<f64>,
    as_: DMatrix<f64>,
    ls: DVector<f64>,
    us: DVector<f64>,
    s: QpSettings,
    rho: DVector<f64>,
    rho_scalar: f64,
    chol: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    x: DVector<f64>,
    z: DVector<f64>,
    y: DVector<f64>,
    // Work vectors.
    rhs: DVector<f64>,
    ztil: DVector<f64>,
    w: DVector<f64>,
    /// Āᵀ and Aᵀ, kept so the loop and the checks do not transpose.
    ast: DMatrix<f64>,
    at: DMatrix<f64>,
    /// Polishing's KKT factorisation for the last active set (an MPC's active set rarely
    /// changes between steps, so the factorisation is mostly reused).
    polish_cache: Option<PolishCache>,
}

struct PolishCache {
    active: Vec<(usize, bool)>,
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    exact: DMatrix<f64>,
}

impl QpSolver {
    /// Set up for P (n×n, symmetric PSD), q, A (m×n), l, u. Errors on mismatched sizes,
    /// l > u, or a non-finite entry.
    pub fn new(
        p: DMatrix<f64>,
        q: DVector<f64>,
        a: DMatrix<f64>,
        l: DVector<f64>,
        u: DVector<f64>,
        s: QpSettings,
    ) -> Result<Self, String> {
        check_problem(&p, &q, &a, &l, &u)?;
        let (n, m) = (q.len(), l.len());
        let rho_scalar = s.rho;
        let (d, e, c, ps, as_) = ruiz(&p, &a, &q);
        let mut me = Self {
            qs: &q * c,
            ls: l.clone(),
            us: u.clone(),
            d,
            e,
            c,
            ps,
            as_,
            chol: nalgebra::Cholesky::new(DMatrix::identity(n, n)).expect("identity"),
            rho: DVector::zeros(m),
            rho_scalar,
            x: DVector::zeros(n),
            z: DVector::zeros(m),
            y: DVector::zeros(m),
            rhs: DVector::zeros(n),
            ztil: DVector::zeros(m),
            w: DVector::zeros(m),
            ast: DMatrix::zeros(0, 0),
            at: DMatrix::zeros(0, 0),
            polish_cache: None,
            p,
            q,
            a,
            l: l.clone(),
            u: u.clone(),
            s,
        };
        me.ast = me.as_.transpose();
        me.at = me.a.transpose();
        me.update_vectors(None, Some(l), Some(u))?;
        Ok(me)
    }

    pub fn n(&self) -> usize {
        self.q.len()
    }

    /// Change q, l, u (same matrices; the factorisation is kept unless the set of equality
    /// rows changes).
    pub fn update_vectors(
        &mut self,
        q: Option<DVector<f64>>,
        l: Option<DVector<f64>>,
        u: Option<DVector<f64>>,
    ) -> Result<(), String> {
        let m = self.a.nrows();
        replace_vectors((&mut self.q, &mut self.l, &mut self.u), q, l, u, m)?;
        self.qs = DVector::from_fn(self.q.len(), |j, _| self.c * self.d[j] * self.q[j]);
        let scale = |v: f64, e: f64| if v.abs() >= INF { v } else { v * e };
        self.ls = DVector::from_fn(self.l.len(), |i, _| scale(self.l[i], self.e[i]));
        self.us = DVector::from_fn(self.u.len(), |i, _| scale(self.u[i], self.e[i]));
        let rho = self.rho_vector(self.rho_scalar);
        if rho != self.rho || self.chol.l_dirty().nrows() != self.q.len() {
            self.rho = rho;
            self.factor()?;
        }
        Ok(())
    }

    fn rho_vector(&self, rho: f64) -> DVector<f64> {
        DVector::from_iterator(
            self.l.len(),
            (0..self.l.len()).map(|i| {
                if self.l[i] <= -INF && self.u[i] >= INF {
                    1e-6 // free row: barely weighted
                } else if self.u[i] - self.l[i] < 1e-4 * (1.0 + self.u[i].abs()) {
                    1e3 * rho // equality row
                } else {
                    rho
                }
            }),
        )
    }

    fn factor(&mut self) -> Result<(), String> {
        let n = self.q.len();
        let mut k = &self.ps + DMatrix::identity(n, n) * self.s.sigma;
        let ra = DMatrix::from_fn(self.as_.nrows(), n, |i, j| self.rho[i] * self.as_[(i, j)]);
        k += self.as_.transpose() * ra;
        self.chol = nalgebra::Cholesky::new(k).ok_or("P is not positive semidefinite")?;
        Ok(())
    }

    /// Start the next solve from (x, y) of the original problem (z = Ax projected).
    pub fn warm_start(&mut self, x: &DVector<f64>, y: &DVector<f64>) {
        if x.len() == self.x.len() && y.len() == self.y.len() {
            self.x = DVector::from_fn(x.len(), |j, _| x[j] / self.d[j]);
            self.y = DVector::from_fn(y.len(), |i, _| self.c * y[i] / self.e[i]);
            self.z = &self.as_ * &self.x;
            self.project_z();
        }
    }

    fn project_z(&mut self) {
        for i in 0..self.z.len() {
            self.z[i] = self.z[i].clamp(self.ls[i], self.us[i]);
        }
    }

    /// Iterates mapped back to the original problem: x = D x̄, y = E ȳ / c.
    fn unscaled(&self) -> (DVector<f64>, DVector<f64>) {
        (
            DVector::from_fn(self.x.len(), |j, _| self.d[j] * self.x[j]),
            DVector::from_fn(self.y.len(), |i, _| self.e[i] * self.y[i] / self.c),
        )
    }

    fn objective(&self, x: &DVector<f64>) -> f64 {
        0.5 * x.dot(&(&self.p * x)) + self.q.dot(x)
    }

    /// Primal and dual residuals of the original problem at (x, y) with z = Π(Ax), and their
    /// tolerances.
    fn residuals(&self, x: &DVector<f64>, y: &DVector<f64>) -> (f64, f64, f64, f64) {
        let ax = &self.a * x;
        let mut rp: f64 = 0.0;
        let mut nz: f64 = 0.0;
        for i in 0..ax.len() {
            let zi = ax[i].clamp(self.l[i], self.u[i]);
            rp = rp.max((ax[i] - zi).abs());
            nz = nz.max(zi.abs());
        }
        let px = &self.p * x;
        let aty = &self.at * y;
        let rd = inf_norm(&(&px + &self.q + &aty));
        let tol_p = self.s.eps_abs + self.s.eps_rel * inf_norm(&ax).max(nz);
        let tol_d = self.s.eps_abs
            + self.s.eps_rel * inf_norm(&px).max(inf_norm(&aty)).max(inf_norm(&self.q));
        (rp, rd, tol_p, tol_d)
    }

    /// ADMM (OSQP's iteration) until the residuals meet the tolerance, a certificate of
    /// infeasibility appears, or the iteration limit; then the polished answer.
    pub fn solve(&mut self) -> QpResult {
        let (mut x_prev, mut y_prev) = (self.x.clone(), self.y.clone());
        let mut status = QpStatus::IterationLimit;
        let mut iters = 0;
        let mut last_polish_try = 0usize;
        let mut early: Option<(DVector<f64>, DVector<f64>)> = None;
        for k in 1..=self.s.max_iter {
            iters = k;
            x_prev.copy_from(&self.x);
            y_prev.copy_from(&self.y);
            self.admm_step();
            if k % self.s.check_every != 0 && k != self.s.max_iter {
                continue;
            }
            let (xo, yo) = self.unscaled();
            let (rp, rd, tp, td) = self.residuals(&xo, &yo);
            if rp <= tp && rd <= td {
                status = QpStatus::Solved;
                break;
            }
            // Early polish: once ADMM is within 10⁵ of the tolerance its active set is usually
            // right, and an exact solve on it that meets the full tolerance ends the solve many
            // iterations sooner. Tried at most every 10 iterations; on paper 4's MPC this cut
            // the p99 solve time by a quarter against (10³, 25).
            if self.s.polish
                && rp <= 1e5 * tp
                && rd <= 1e5 * td
                && (last_polish_try == 0 || k >= last_polish_try + 10)
            {
                last_polish_try = k;
                if let Some((xp, yp)) = self.polish(&xo, &yo) {
                    let (rp1, rd1, _, _) = self.residuals(&xp, &yp);
                    if rp1 <= tp.min(1e-9 + 1e-3 * tp) && rd1 <= td {
                        self.warm_start(&xp, &yp);
                        status = QpStatus::Solved;
                        early = Some((xp, yp));
                        break;
                    }
                }
            }
            if self.primal_infeasible(&y_prev) {
                status = QpStatus::PrimalInfeasible;
                break;
            }
            if self.dual_infeasible(&x_prev) {
                status = QpStatus::DualInfeasible;
                break;
            }
            if self.s.adaptive_rho && self.adapt_rho().is_err() {
                break;
            }
        }
        self.result(status, iters, early)
    }

    /// One ADMM iteration on the scaled problem: x̃ = K⁻¹ (σ x − q + Aᵀ(ρ∘z − y)), then the
    /// relaxed x, the projection of z onto [l, u] and the dual step, in place (no
    /// allocation per iteration).
    fn admm_step(&mut self) {
        let (m, a) = (self.l.len(), self.s.alpha);
        for i in 0..m {
            self.w[i] = self.rho[i] * self.z[i] - self.y[i];
        }
        // rhs = σx − q̄ + Āᵀw
        self.rhs.copy_from(&self.qs);
        self.rhs.axpy(self.s.sigma, &self.x, -1.0);
        self.rhs.gemv(1.0, &self.ast, &self.w, 1.0);
        self.chol.solve_mut(&mut self.rhs);
        self.ztil.gemv(1.0, &self.as_, &self.rhs, 0.0);
        self.x.axpy(a, &self.rhs, 1.0 - a);
        for i in 0..m {
            let zr = a * self.ztil[i] + (1.0 - a) * self.z[i];
            let zn = (zr + self.y[i] / self.rho[i]).clamp(self.ls[i], self.us[i]);
            self.y[i] += self.rho[i] * (zr - zn);
            self.z[i] = zn;
        }
    }

    /// OSQP's primal infeasibility certificate from the last dual step δy (original units):
    /// Aᵀδy ≈ 0 with uᵀδy₊ + lᵀδy₋ < 0.
    fn primal_infeasible(&self, y_prev: &DVector<f64>) -> bool {
        let m = self.l.len();
        let dy = DVector::from_fn(m, |i, _| self.e[i] * (self.y[i] - y_prev[i]) / self.c);
        let ndy = inf_norm(&dy);
        if ndy <= 1e-30 {
            return false;
        }
        let atdy = inf_norm(&(&self.at * &dy));
        let mut support = 0.0;
        for i in 0..m {
            if dy[i] > 0.0 {
                if self.u[i] >= INF {
                    return false;
                }
                support += self.u[i] * dy[i];
            } else if dy[i] < 0.0 {
                if self.l[i] <= -INF {
                    return false;
                }
                support += self.l[i] * dy[i];
            }
        }
        atdy <= self.s.eps_infeasible * ndy && support < -self.s.eps_infeasible * ndy
    }

    /// OSQP's dual infeasibility (unboundedness) certificate from the last primal step δx:
    /// Pδx ≈ 0, qᵀδx < 0 and Aδx within the cone of the bounds.
    fn dual_infeasible(&self, x_prev: &DVector<f64>) -> bool {
        let n = self.n();
        let dx = DVector::from_fn(n, |j, _| self.d[j] * (self.x[j] - x_prev[j]));
        let ndx = inf_norm(&dx);
        if ndx <= 1e-30 {
            return false;
        }
        let pdx = inf_norm(&(&self.p * &dx));
        let qdx = self.q.dot(&dx);
        let adx = &self.a * &dx;
        let e = self.s.eps_infeasible * ndx;
        let ok_dir = (0..self.l.len())
            .all(|i| (self.u[i] >= INF || adx[i] <= e) && (self.l[i] <= -INF || adx[i] >= -e));
        ok_dir && pdx <= e && qdx < -e
    }

    /// Adapt ρ to balance the scaled residuals (OSQP's rule), re-factoring when it moves by
    /// more than 5×; an error if the new factorisation fails.
    fn adapt_rho(&mut self) -> Result<(), String> {
        let m = self.l.len();
        let ax = &self.as_ * &self.x;
        let px = &self.ps * &self.x;
        let aty = &self.ast * &self.y;
        let mut rps: f64 = 0.0;
        for i in 0..m {
            rps = rps.max((ax[i] - self.z[i]).abs());
        }
        let rds = inf_norm(&(&px + &self.qs + &aty));
        let np = rps / inf_norm(&ax).max(inf_norm(&self.z)).max(1e-30);
        let nd = rds
            / inf_norm(&px)
                .max(inf_norm(&aty))
                .max(inf_norm(&self.qs))
                .max(1e-30);
        let new = (self.rho_scalar * (np / nd.max(1e-30)).sqrt()).clamp(1e-6, 1e6);
        if new > 5.0 * self.rho_scalar || new < 0.2 * self.rho_scalar {
            self.rho_scalar = new;
            self.rho = self.rho_vector(new);
            self.factor()?;
        }
        Ok(())
    }

    /// The answer in original units: the early-polished one, or the polished final iterate
    /// when polishing improves both residuals, or the iterate itself.
    fn result(
        &mut self,
        status: QpStatus,
        iterations: usize,
        early: Option<(DVector<f64>, DVector<f64>)>,
    ) -> QpResult {
        let (mut xo, mut yo) = self.unscaled();
        let mut polished = false;
        if let Some((xp, yp)) = early {
            xo = xp;
            yo = yp;
            polished = true;
        } else if status == QpStatus::Solved && self.s.polish {
            if let Some((xp, yp)) = self.polish(&xo, &yo) {
                let (rp0, rd0, _, _) = self.residuals(&xo, &yo);
                let (rp1, rd1, _, _) = self.residuals(&xp, &yp);
                if rp1 <= rp0.max(1e-9) && rd1 <= rd0.max(1e-9) {
                    xo = xp;
                    yo = yp;
                    self.warm_start(&xo.clone(), &yo.clone());
                    polished = true;
                }
            }
        }
        let (rp, rd, _, _) = self.residuals(&xo, &yo);
        QpResult {
            objective: self.objective(&xo),
            x: xo,
            y: yo,
            status,
            iterations,
            prim_res: rp,
            dual_res: rd,
            polished,
        }
    }

    /// Solve the KKT system on the active set guessed from the ADMM iterate.
    fn polish(
        &mut self,
        x: &DVector<f64>,
        y: &DVector<f64>,
    ) -> Option<(DVector<f64>, DVector<f64>)> {
        let (n, m) = (self.n(), self.l.len());
        let ax = &self.a * x;
        // Lower-active where z − l < −y, upper-active where u − z < y (OSQP's rule).
        let act: Vec<(usize, f64)> = (0..m)
            .filter_map(|i| {
                if self.l[i] > -INF && ax[i] - self.l[i] < -y[i] {
                    Some((i, self.l[i]))
                } else if self.u[i] < INF && self.u[i] - ax[i] < y[i] {
                    Some((i, self.u[i]))
                } else {
                    None
                }
            })
            .collect();
        let k = act.len();
        let key: Vec<(usize, bool)> = act.iter().map(|&(i, b)| (i, b == self.u[i])).collect();
        let mut rhs = DVector::zeros(n + k);
        for j in 0..n {
            rhs[j] = -self.q[j];
        }
        for (r, &(_, b)) in act.iter().enumerate() {
            rhs[n + r] = b;
        }
        if self.polish_cache.as_ref().map(|c| &c.active) != Some(&key) {
            self.polish_cache = Some(self.polish_factor(&act, key)?);
        }
        let cache = self.polish_cache.as_ref()?;
        let mut sol = cache.lu.solve(&rhs)?;
        // Iterative refinement against the unregularised system.
        for _ in 0..3 {
            let res = &rhs - &cache.exact * &sol;
            sol += cache.lu.solve(&res)?;
        }
        let x = sol.rows(0, n).into_owned();
        let mut y = DVector::zeros(m);
        for (r, &(i, _)) in act.iter().enumerate() {
            y[i] = sol[n + r];
        }
        // Multipliers must have the right signs for the bounds they hold.
        for &(i, b) in &act {
            let at_upper = b == self.u[i] && b != self.l[i];
            let at_lower = b == self.l[i] && b != self.u[i];
            if (at_upper && y[i] < -1e-9) || (at_lower && y[i] > 1e-9) {
                return None;
            }
        }
        Some((x, y))
    }

    /// Regularised KKT matrix of the active set, its LU, and the exact matrix for refinement.
    fn polish_factor(&self, act: &[(usize, f64)], key: Vec<(usize, bool)>) -> Option<PolishCache> {
        let n = self.n();
        let k = act.len();
        let delta = 1e-9;
        let mut kkt = DMatrix::zeros(n + k, n + k);
        kkt.view_mut((0, 0), (n, n))
            .copy_from(&(&self.p + DMatrix::identity(n, n) * delta));
        for (r, &(i, _)) in act.iter().enumerate() {
            for j in 0..n {
                kkt[(n + r, j)] = self.a[(i, j)];
                kkt[(j, n + r)] = self.a[(i, j)];
            }
            kkt[(n + r, n + r)] = -delta;
        }
        let lu = kkt.clone().lu();
        let mut exact = kkt;
        for j in 0..n {
            exact[(j, j)] -= delta;
        }
        for r in 0..k {
            exact[(n + r, n + r)] = 0.0;
        }
        Some(PolishCache {
            active: key,
            lu,
            exact,
        })
    }
}

/// Ruiz equilibration (10 passes) of [P Aᵀ; A 0] and a cost scale c (OSQP §5.1).
/// Returns (D, E, c, c·D P D, E A D).
fn ruiz(
    p: &DMatrix<f64>,
    a: &DMatrix<f64>,
    q: &DVector<f64>,
) -> (DVector<f64>, DVector<f64>, f64, DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (p.nrows(), a.nrows());
    let (mut d, mut e) = (DVector::from_element(n, 1.0), DVector::from_element(m, 1.0));
    let (mut ps, mut as_) = (p.clone(), a.clone());
    let safe = |v: f64| {
        if v < 1e-4 {
            1.0
        } else if v > 1e4 {
            1e-2
        } else {
            1.0 / v.sqrt()
        }
    };
    for _ in 0..10 {
        let dj: Vec<f64> = (0..n)
            .map(|j| {
                let mut v: f64 = 0.0;
                for i in 0..n {
                    v = v.max(ps[(i, j)].abs());
                }
                for i in 0..m {
                    v = v.max(as_[(i, j)].abs());
                }
                safe(v)
            })
            .collect();
        let ei: Vec<f64> = (0..m)
            .map(|i| safe((0..n).fold(0.0f64, |v, j| v.max(as_[(i, j)].abs()))))
            .collect();
        for j in 0..n {
            for i in 0..n {
                ps[(i, j)] *= dj[i] * dj[j];
            }
            for i in 0..m {
                as_[(i, j)] *= ei[i] * dj[j];
            }
            d[j] *= dj[j];
        }
        for i in 0..m {
            e[i] *= ei[i];
        }
    }
    // Cost scale: bring the mean column norm of P̄ or ‖D q‖∞ to about one.
    let mean_col = (0..n)
        .map(|j| (0..n).fold(0.0f64, |v, i| v.max(ps[(i, j)].abs())))
        .sum::<f64>()
        / n.max(1) as f64;
    let qn = (0..n).fold(0.0f64, |v, j| v.max((d[j] * q[j]).abs()));
    let c = 1.0 / mean_col.max(qn).clamp(1e-4, 1e4);
    (d, e, c, ps * c, as_)
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::solve::qp::oracle::{self as oracle, random_qp};
    use crate::solve::qp::residuals;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;

    #[test]
    fn residuals_of_a_known_answer() {
        // min ½(x1² + 2 x2²) + x1 s.t. 0 ≤ x1 + x2 ≤ 1, x2 ≤ 0.5, at x = (2, 1), y = (0.5, 0):
        // A x = (3, 1): 2 and 0.5 over the bounds; P x + q + Aᵀy = (2 + 1 + 0.5, 2 + 0.5).
        let p = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]);
        let q = DVector::from_vec(vec![1.0, 0.0]);
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]);
        let (l, u) = (
            DVector::from_vec(vec![0.0, -INF]),
            DVector::from_vec(vec![1.0, 0.5]),
        );
        let (x, y) = (
            DVector::from_vec(vec![2.0, 1.0]),
            DVector::from_vec(vec![0.5, 0.0]),
        );
        assert_eq!(residuals(&p, &q, &a, &l, &u, &x, &y), (2.0, 3.5));
    }

    fn check_against_oracle(
        p: DMatrix<f64>,
        q: DVector<f64>,
        a: DMatrix<f64>,
        l: DVector<f64>,
        u: DVector<f64>,
    ) {
        let r = QpSolver::new(
            p.clone(),
            q.clone(),
            a.clone(),
            l.clone(),
            u.clone(),
            QpSettings::default(),
        )
        .unwrap()
        .solve();
        oracle::assert_agrees(&r, &p, &q, &a, &l, &u);
    }

    #[test]
    fn random_feasible_qps_match_clarabel() {
        let mut rng = ChaCha12Rng::seed_from_u64(7);
        for k in 0..40 {
            let (n, m) = (2 + k % 13, 1 + (k * 7) % 25);
            let (p, q, a, l, u) = random_qp(&mut rng, n, m);
            check_against_oracle(p, q, a, l, u);
        }
    }

    #[test]
    fn degenerate_qps_match_clarabel() {
        let mut rng = ChaCha12Rng::seed_from_u64(11);
        // LP (P = 0) with a bounded box, redundant duplicated rows and equalities.
        let n = 5;
        let p = DMatrix::zeros(n, n);
        let q = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
        let mut a = DMatrix::zeros(2 * n + 2, n);
        for i in 0..n {
            a[(i, i)] = 1.0;
            a[(n + i, i)] = 1.0; // duplicate of the box row
        }
        for j in 0..n {
            a[(2 * n, j)] = 1.0;
            a[(2 * n + 1, j)] = 2.0; // parallel to the previous: degenerate
        }
        let mut l = DVector::from_element(2 * n + 2, -1.0);
        let mut u = DVector::from_element(2 * n + 2, 1.0);
        l[2 * n] = 0.5;
        u[2 * n] = 0.5; // equality
        l[2 * n + 1] = 1.0;
        u[2 * n + 1] = 1.0; // the same equality, scaled
        check_against_oracle(p, q, a, l, u);
        // Semidefinite P (rank 1) with some free rows.
        let v = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
        let p = &v * v.transpose();
        let a = DMatrix::identity(n, n);
        let l = DVector::from_fn(n, |i, _| if i == 0 { -INF } else { -2.0 });
        let u = DVector::from_element(n, 2.0);
        check_against_oracle(
            p,
            DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0)),
            a,
            l,
            u,
        );
    }

    #[test]
    fn infeasible_and_unbounded_are_detected() {
        // x ≥ 1 and x ≤ −1 through two rows.
        let p = DMatrix::identity(2, 2);
        let q = DVector::zeros(2);
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, 0.0]);
        let l = DVector::from_vec(vec![1.0, -INF]);
        let u = DVector::from_vec(vec![INF, -1.0]);
        let r = QpSolver::new(p, q, a, l, u, QpSettings::default())
            .unwrap()
            .solve();
        assert_eq!(r.status, QpStatus::PrimalInfeasible);
        // min −x with x free: unbounded below.
        let r = QpSolver::new(
            DMatrix::zeros(1, 1),
            DVector::from_vec(vec![-1.0]),
            DMatrix::from_row_slice(1, 1, &[1.0]),
            DVector::from_vec(vec![0.0]),
            DVector::from_vec(vec![INF]),
            QpSettings::default(),
        )
        .unwrap()
        .solve();
        assert_eq!(r.status, QpStatus::DualInfeasible);
        // Bad input is an error, not a panic.
        assert!(QpSolver::new(
            DMatrix::zeros(1, 1),
            DVector::zeros(1),
            DMatrix::zeros(1, 1),
            DVector::from_vec(vec![1.0]),
            DVector::from_vec(vec![0.0]),
            QpSettings::default()
        )
        .is_err());
    }

    #[test]
    fn warm_start_cuts_iterations() {
        let mut rng = ChaCha12Rng::seed_from_u64(3);
        let (p, q, a, l, u) = random_qp(&mut rng, 12, 20);
        let mut s = QpSolver::new(
            p,
            q.clone(),
            a,
            l,
            u,
            QpSettings {
                polish: false,
                ..Default::default()
            },
        )
        .unwrap();
        let cold = s.solve();
        // A slightly changed q, warm-started from the previous solution.
        s.update_vectors(Some(&q * 1.01), None, None).unwrap();
        s.warm_start(&cold.x, &cold.y);
        let warm = s.solve();
        assert_eq!(warm.status, QpStatus::Solved);
        assert!(
            warm.iterations < cold.iterations,
            "warm {} vs cold {}",
            warm.iterations,
            cold.iterations
        );
    }
}
