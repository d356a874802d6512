//! Dual active-set QP solver for strictly convex problems: minimise ½ xᵀPx + qᵀx subject to
//! l ≤ Ax ≤ u, with P positive definite.
//!
//! The method of Goldfarb & Idnani (1983, "A numerically stable dual method for solving
//! strictly convex quadratic programs", Math. Prog. 27), written in the range space of a
//! fixed P and A as suits a condensed MPC whose matrices never change between steps:
//! - at set-up, P = LLᵀ is factored once and M = A P⁻¹ Aᵀ (the dual Hessian) is formed;
//! - a working set W of constraints held as equalities, with multipliers μ ≥ 0, always has
//!   x = −P⁻¹(q + N_Wᵀ μ) as the minimiser on W (dual feasibility); each iteration adds the
//!   most violated constraint p, raising its multiplier t until p holds (full step) or a
//!   multiplier in W reaches zero (partial step: that constraint leaves W). Each change
//!   costs one append or delete in the Cholesky factor of M_WW, O(|W|²), and the violation
//!   scan one product M_{:,W} μ, O(m|W|). The objective rises monotonically, so the method
//!   terminates; a violated constraint that no multiplier can absorb certifies
//!   infeasibility.
//! - warm start: the previous step's active set (shifted by one stage by the MPC) is loaded
//!   into W, constraints whose multipliers come out negative are dropped until W is dual
//!   feasible, and the iteration continues from there — after a small change of q, l, u the
//!   active set barely moves, so a solve is a handful of O(|W|²) updates.
//!
//! The answer is vertex-exact (to rounding), unlike ADMM's moderate-accuracy iterates; the
//! ADMM solver in [`super::admm`] stays for problems with a semidefinite P (LPs, the solver
//! tests' degenerate cases).
//!
//! Why this method for the MPC: warm-started from the previous answer, a solve is a handful
//! of O(|W|²) factor updates, which no splitting or interior-point method matches once the
//! active set is known (`crate/qp-bench` prints it beside our ADMM, OSQP and Clarabel on
//! paper 4's 15 000 QPs). The MPC's shifted warm start names the last solve's final set but
//! for a row or two, so the working-set factor is kept and updated (`update_factor`) rather
//! than rebuilt, and the residual's A x is read off the tracked A x.

use super::{check_problem, replace_vectors, QpResult, QpStatus, INF};
use nalgebra::{DMatrix, DVector};

#[derive(Clone, Debug)]
pub struct ActiveSetSettings {
    /// Most working-set changes per solve.
    pub max_iter: usize,
    /// A constraint counts as violated beyond this (absolute, on the row scaled to unit norm).
    pub eps_feas: f64,
    /// A constraint whose normal is this close (relative Schur complement) to the span of
    /// the working set's normals counts as linearly dependent.
    pub eps_dep: f64,
}

impl Default for ActiveSetSettings {
    fn default() -> Self {
        Self {
            max_iter: 1000,
            eps_feas: 1e-9,
            eps_dep: 1e-12,
        }
    }
}

/// One constraint of the working set: row `row` held as σ aᵢ x = σ bᵢ (σ = +1 at the upper
/// bound, −1 at the lower); an equality row (l = u) is never dropped and its multiplier may
/// take either sign.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Entry {
    row: usize,
    sigma: f64,
    eq: bool,
}

pub struct ActiveSetQp {
    n: usize,
    m: usize,
    p: DMatrix<f64>,
    a: DMatrix<f64>,
    q: DVector<f64>,
    l: DVector<f64>,
    u: DVector<f64>,
    chol: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    /// P⁻¹Aᵀ (n×m) and M = A P⁻¹ Aᵀ (m×m).
    pinv_at: DMatrix<f64>,
    mm: DMatrix<f64>,
    /// Aᵀ, for column access.
    at: DMatrix<f64>,
    /// ‖a_i‖ per row, so violations are compared in distance units.
    row_norm: Vec<f64>,
    s: ActiveSetSettings,
    /// Working set and its multipliers (μ ≥ 0 for inequalities).
    w: Vec<Entry>,
    mu: Vec<f64>,
    /// Cholesky factor of the signed M̃_WW (M̃_ij = σ_i σ_j M_ij), row-major, cap × cap.
    lw: Vec<f64>,
    cap: usize,
    /// Working set to load at the next solve (from the warm start).
    guess: Vec<Entry>,
    /// Whether `w` and `lw` are the last solve's final working set and its factor (a warm
    /// start close to that set updates the factor, [`Self::update_factor`]).
    factor_kept: bool,
    /// Scratch, all 0 between calls: a row's mark in `update_factor`.
    held: Vec<i8>,
    /// Solves that updated the kept factor rather than rebuilding it (tests).
    #[cfg(test)]
    factor_updates: usize,
    // Work vectors.
    c: DVector<f64>,
    ax: DVector<f64>,
    r: Vec<f64>,
    lv: Vec<f64>,
}

impl ActiveSetQp {
    /// Set up for P (n×n, symmetric positive definite), q, A (m×n), l, u. Errors on
    /// mismatched sizes, non-finite entries, l > u, or a P that is not positive definite.
    pub fn new(
        p: DMatrix<f64>,
        q: DVector<f64>,
        a: DMatrix<f64>,
        l: DVector<f64>,
        u: DVector<f64>,
        s: ActiveSetSettings,
    ) -> Result<Self, String> {
        check_problem(&p, &q, &a, &l, &u)?;
        let (n, m) = (q.len(), l.len());
        let chol = nalgebra::Cholesky::new(p.clone())
            .ok_or("P is not positive definite (the active-set method needs it; use ADMM)")?;
        // P⁻¹Aᵀ and M from A's nonzeros: an MPC's input and rate rows hold one or two
        // entries, so this is O(n³ + nnz(A)·(n + m)) rather than O(n²m + nm²) — what a
        // re-linearised MPC pays at every step (docs/benchmarks.md has the figure).
        let nz: Vec<Vec<(usize, f64)>> = (0..m)
            .map(|i| {
                (0..n)
                    .filter_map(|k| (a[(i, k)] != 0.0).then_some((k, a[(i, k)])))
                    .collect()
            })
            .collect();
        let pinv = chol.inverse();
        let mut pinv_at = DMatrix::zeros(n, m);
        for (i, row) in nz.iter().enumerate() {
            let mut col = pinv_at.column_mut(i);
            for &(k, v) in row {
                col.axpy(v, &pinv.column(k), 1.0);
            }
        }
        let mut mm = DMatrix::zeros(m, m);
        for j in 0..m {
            let col = pinv_at.column(j);
            for i in 0..=j {
                let v: f64 = nz[i].iter().map(|&(k, aik)| aik * col[k]).sum();
                mm[(i, j)] = v;
                mm[(j, i)] = v;
            }
        }
        let at = a.transpose();
        let row_norm = (0..m).map(|i| a.row(i).norm().max(1e-300)).collect();
        // At most n independent normals can be held at once.
        let cap = n.min(m) + 1;
        let mut me = Self {
            n,
            m,
            p,
            a,
            q: DVector::zeros(n),
            l: DVector::zeros(m),
            u: DVector::zeros(m),
            chol,
            pinv_at,
            mm,
            at,
            row_norm,
            s,
            w: Vec::with_capacity(cap),
            mu: Vec::with_capacity(cap),
            lw: vec![0.0; cap * cap],
            cap,
            guess: Vec::new(),
            factor_kept: false,
            held: vec![0; m],
            #[cfg(test)]
            factor_updates: 0,
            c: DVector::zeros(m),
            ax: DVector::zeros(m),
            r: vec![0.0; cap],
            lv: vec![0.0; cap],
        };
        me.update_vectors(Some(q), Some(l), Some(u))?;
        Ok(me)
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// Change q, l, u (the matrices, and so every factorisation, stay).
    pub fn update_vectors(
        &mut self,
        q: Option<DVector<f64>>,
        l: Option<DVector<f64>>,
        u: Option<DVector<f64>>,
    ) -> Result<(), String> {
        replace_vectors((&mut self.q, &mut self.l, &mut self.u), q, l, u, self.m)
    }

    /// Start the next solve from the active set that y marks (y > 0: upper bound active,
    /// y < 0: lower bound active; the convention of [`QpResult::y`]).
    pub fn warm_start(&mut self, y: &DVector<f64>) {
        self.guess.clear();
        if y.len() == self.m {
            for (row, &v) in y.iter().enumerate() {
                if v != 0.0 {
                    let sigma = v.signum();
                    self.guess.push(Entry {
                        row,
                        sigma,
                        eq: false,
                    });
                }
            }
        }
    }

    /// σ b of an entry (the right-hand side of σ aᵢ x ≤ σ bᵢ).
    fn rhs(&self, e: Entry) -> f64 {
        if e.sigma > 0.0 {
            self.u[e.row]
        } else {
            -self.l[e.row]
        }
    }

    fn msig(&self, a: Entry, b: Entry) -> f64 {
        a.sigma * b.sigma * self.mm[(b.row, a.row)]
    }

    /// lv = L⁻¹ M̃_{W,p}; returns the Schur complement M̃_pp − lvᵀlv (how fast adding p
    /// moves its own constraint value; ≈ 0 when p's normal lies in the span of W's).
    fn forward(&mut self, p: Entry) -> f64 {
        let (k, cap) = (self.w.len(), self.cap);
        let col = self.mm.column(p.row);
        let mut ss = 0.0;
        for i in 0..k {
            let e = self.w[i];
            let li = &self.lw[i * cap..i * cap + i];
            let v = e.sigma * p.sigma * col[e.row]
                - li.iter()
                    .zip(&self.lv[..i])
                    .map(|(a, b)| a * b)
                    .sum::<f64>();
            self.lv[i] = v / self.lw[i * cap + i];
            ss += self.lv[i] * self.lv[i];
        }
        self.msig(p, p) - ss
    }

    /// [`Self::forward`], then r = L⁻ᵀ lv = M̃_WW⁻¹ M̃_{W,p}: how fast each multiplier in W
    /// falls as p's rises.
    fn direction(&mut self, p: Entry) -> f64 {
        let d2 = self.forward(p);
        let (k, cap) = (self.w.len(), self.cap);
        for i in (0..k).rev() {
            let mut v = self.lv[i];
            for j in i + 1..k {
                v -= self.lw[j * cap + i] * self.r[j];
            }
            self.r[i] = v / self.lw[i * cap + i];
        }
        d2
    }

    fn dependent(&self, p: Entry, d2: f64) -> bool {
        d2 <= self.s.eps_dep * self.msig(p, p).max(1e-300)
    }

    /// Append p with multiplier t, given lv from [`Self::forward`] and its d² > 0.
    fn append(&mut self, p: Entry, t: f64, d2: f64) {
        let (k, cap) = (self.w.len(), self.cap);
        self.lw[k * cap..k * cap + k].copy_from_slice(&self.lv[..k]);
        self.lw[k * cap + k] = d2.sqrt();
        self.w.push(p);
        self.mu.push(t);
    }

    /// Remove the entry at `pos`: delete its row and column of M̃_WW and restore the factor of
    /// the trailing block by a rank-one update with the deleted column's lower part
    /// (T'T'ᵀ = TTᵀ + xxᵀ), O(|W|²).
    fn remove(&mut self, pos: usize) {
        let (k, cap) = (self.w.len(), self.cap);
        for j in pos + 1..k {
            self.lv[j] = self.lw[j * cap + pos];
        }
        for j in pos + 1..k {
            let ljj = self.lw[j * cap + j];
            // libm's hypot: the platform's differs between native and wasm in the last bit.
            let rr = crate::math::hypot(ljj, self.lv[j]);
            let (c, s) = (rr / ljj, self.lv[j] / ljj);
            self.lw[j * cap + j] = rr;
            for i in j + 1..k {
                let lij = (self.lw[i * cap + j] + s * self.lv[i]) / c;
                self.lv[i] = c * self.lv[i] - s * lij;
                self.lw[i * cap + j] = lij;
            }
        }
        // Rows below pos move up one; columns right of pos move left one.
        for i in pos..k - 1 {
            for j in 0..=i {
                let src = if j < pos { j } else { j + 1 };
                self.lw[i * cap + j] = self.lw[(i + 1) * cap + src];
            }
        }
        self.w.remove(pos);
        self.mu.remove(pos);
    }

    /// Turn the kept working set into `rows` by deleting and appending the rows that differ,
    /// O(|W|²) each, instead of refactoring from scratch, O(|W|³) — when few differ: the
    /// MPC's shifted warm start names the last solve's final set but for a row or two at the
    /// moving edge of a saturated stretch (paper 4's slew rows: 30–40 held, 1–3 changing),
    /// and M_WW depends on W only. Returns false, changing nothing, when many differ.
    fn update_factor(&mut self, rows: &[Entry]) -> bool {
        // A row's mark: its bound's sign, doubled for an equality (a row whose l and u met
        // since the last solve must enter as one).
        let sign = |e: &Entry| (if e.sigma > 0.0 { 1i8 } else { -1 }) * (1 + e.eq as i8);
        for e in rows {
            self.held[e.row] = sign(e);
        }
        let removed = self
            .w
            .iter()
            .filter(|e| self.held[e.row] != sign(e))
            .count();
        let kept = self.w.len() - removed;
        let added = rows.len().saturating_sub(kept);
        if removed + added > 2 + self.w.len() / 4 {
            for e in rows {
                self.held[e.row] = 0;
            }
            return false;
        }
        for pos in (0..self.w.len()).rev() {
            let e = self.w[pos];
            if self.held[e.row] != sign(&e) {
                self.remove(pos);
            }
        }
        // Rows of W are now exactly the kept ones; mark them so that only new rows append.
        for e in rows {
            self.held[e.row] = 0;
        }
        for e in &self.w {
            self.held[e.row] = sign(e);
        }
        for &p in rows {
            if self.held[p.row] == sign(&p) || self.w.len() + 1 >= self.cap {
                continue;
            }
            let d2 = self.forward(p);
            if !self.dependent(p, d2) {
                self.append(p, 0.0, d2);
                self.held[p.row] = sign(&p);
            }
        }
        for e in &self.w {
            self.held[e.row] = 0;
        }
        self.solve_multipliers();
        #[cfg(test)]
        {
            self.factor_updates += 1;
        }
        true
    }

    /// Load a working set (skipping repeated and dependent rows) and its multipliers.
    fn load(&mut self, rows: &[Entry]) {
        self.w.clear();
        self.mu.clear();
        for &p in rows {
            if self.w.len() + 1 >= self.cap || self.w.iter().any(|e| e.row == p.row) {
                continue;
            }
            let d2 = self.forward(p);
            if !self.dependent(p, d2) {
                self.append(p, 0.0, d2);
            }
        }
        self.solve_multipliers();
    }

    /// μ_W = −M̃_WW⁻¹ (σb + σc)_W: the multipliers of the minimiser with W held.
    fn solve_multipliers(&mut self) {
        let (k, cap) = (self.w.len(), self.cap);
        for i in 0..k {
            let e = self.w[i];
            let mut v = -(self.rhs(e) + e.sigma * self.c[e.row]);
            for j in 0..i {
                v -= self.lw[i * cap + j] * self.lv[j];
            }
            self.lv[i] = v / self.lw[i * cap + i];
        }
        for i in (0..k).rev() {
            let mut v = self.lv[i];
            for j in i + 1..k {
                v -= self.lw[j * cap + i] * self.mu[j];
            }
            self.mu[i] = v / self.lw[i * cap + i];
        }
    }

    /// ax = A x at the minimiser with W held: −c − M_{:,W} (σμ)_W.
    fn update_ax(&mut self) {
        self.ax.copy_from(&self.c);
        self.ax.neg_mut();
        for (e, &mu) in self.w.iter().zip(&self.mu) {
            self.ax.axpy(-e.sigma * mu, &self.mm.column(e.row), 1.0);
        }
    }

    /// The most violated constraint outside W (in distance units), as the entry to add and
    /// its violation.
    fn most_violated(&self) -> Option<(Entry, f64)> {
        let mut best: Option<(Entry, f64)> = None;
        for i in 0..self.m {
            let (lo, hi, v) = (self.l[i], self.u[i], self.ax[i]);
            let (viol, sigma) = if v > hi {
                (v - hi, 1.0)
            } else if v < lo {
                (lo - v, -1.0)
            } else {
                continue;
            };
            let scale = 1.0 + if sigma > 0.0 { hi.abs() } else { lo.abs() };
            if viol / self.row_norm[i] > self.s.eps_feas * scale
                && best.is_none_or(|(_, b)| viol / self.row_norm[i] > b)
            {
                let e = Entry {
                    row: i,
                    sigma,
                    eq: lo == hi,
                };
                best = Some((e, viol / self.row_norm[i]));
            }
        }
        best
    }

    pub fn solve(&mut self) -> QpResult {
        // Unconstrained minimiser −P⁻¹q, and c = A P⁻¹ q.
        let xu = self.chol.solve(&self.q);
        self.c.gemv_tr(1.0, &self.pinv_at, &self.q, 0.0);
        // Working set: the equalities, then the warm-start guess; drop negative multipliers
        // until W is dual feasible (the method's invariant).
        let mut rows: Vec<Entry> = (0..self.m)
            .filter(|&i| self.l[i] == self.u[i])
            .map(|row| Entry {
                row,
                sigma: 1.0,
                eq: true,
            })
            .collect();
        let guess = std::mem::take(&mut self.guess);
        rows.extend(
            guess
                .iter()
                .copied()
                .filter(|e| self.l[e.row] != self.u[e.row] && self.rhs(*e).abs() < INF),
        );
        self.guess = guess;
        if !(self.factor_kept && self.update_factor(&rows)) {
            self.load(&rows);
        }
        self.factor_kept = false;
        let mut iterations = 0;
        while let Some(i) = (0..self.w.len())
            .filter(|&i| !self.w[i].eq && self.mu[i] < 0.0)
            .min_by(|&i, &j| self.mu[i].total_cmp(&self.mu[j]))
        {
            self.remove(i);
            self.solve_multipliers();
            iterations += 1;
        }
        let status = self.iterate(&mut iterations);
        self.finish(xu, status, iterations)
    }

    /// Goldfarb–Idnani iterations from a dual-feasible W.
    fn iterate(&mut self, iterations: &mut usize) -> QpStatus {
        loop {
            self.update_ax();
            let Some((p, viol)) = self.most_violated() else {
                return QpStatus::Solved;
            };
            if self.w.iter().any(|e| e.row == p.row) {
                // Held yet violated: rounding in a nearly dependent working set. Accept a
                // rounding-sized violation; anything larger is reported as unconverged.
                return if viol <= 1e3 * self.s.eps_feas {
                    QpStatus::Solved
                } else {
                    QpStatus::NumericalFailure
                };
            }
            let mut slack = p.sigma * self.ax[p.row] - self.rhs(p);
            let mut t_p = 0.0;
            loop {
                *iterations += 1;
                if *iterations > self.s.max_iter {
                    return QpStatus::IterationLimit;
                }
                let d2 = self.direction(p);
                let t_full = if self.dependent(p, d2) {
                    f64::INFINITY
                } else {
                    slack / d2
                };
                let mut t_part = f64::INFINITY;
                let mut block = None;
                for i in 0..self.w.len() {
                    if !self.w[i].eq && self.r[i] > 0.0 {
                        let t = self.mu[i] / self.r[i];
                        if t < t_part {
                            (t_part, block) = (t, Some(i));
                        }
                    }
                }
                let t = t_full.min(t_part);
                if !t.is_finite() {
                    // p is violated, dependent on W, and no multiplier can make room.
                    return QpStatus::PrimalInfeasible;
                }
                for i in 0..self.w.len() {
                    self.mu[i] -= t * self.r[i];
                }
                t_p += t;
                match block {
                    Some(i) if t_part < t_full => {
                        slack -= t * d2;
                        self.mu[i] = 0.0;
                        self.remove(i);
                    }
                    _ => {
                        if self.w.len() + 1 >= self.cap {
                            return QpStatus::NumericalFailure;
                        }
                        self.append(p, t_p, d2);
                        break;
                    }
                }
            }
        }
    }

    fn finish(&mut self, xu: DVector<f64>, status: QpStatus, iterations: usize) -> QpResult {
        let mut y = DVector::zeros(self.m);
        // x = −P⁻¹(q + Aᵀy) and g = q + Aᵀy, over W's columns only.
        let mut x = -xu;
        let mut g = self.q.clone();
        for (e, &mu) in self.w.iter().zip(&self.mu) {
            let yi = e.sigma * mu;
            y[e.row] = yi;
            x.axpy(-yi, &self.pinv_at.column(e.row), 1.0);
            g.axpy(yi, &self.at.column(e.row), 1.0);
        }
        // The next solve starts from this active set unless told otherwise; its factor is
        // kept for that solve if this one converged.
        self.factor_kept = status == QpStatus::Solved;
        self.guess.clear();
        self.guess
            .extend(self.w.iter().map(|e| Entry { eq: false, ..*e }));
        // The violation: when solved, of A x as the method tracked it (−c − M_{:,W}σμ, what
        // its feasibility test saw) — the product A x itself was a quarter of a warm solve
        // at paper 4's size; otherwise (the tracked value may be stale) of A x. Exports
        // recompute it from A and x ([`super::residuals`]).
        let viol = |ax: &DVector<f64>| {
            (0..self.m).fold(0.0f64, |v, i| {
                v.max(ax[i] - self.u[i]).max(self.l[i] - ax[i])
            })
        };
        let prim_res = if status == QpStatus::Solved {
            viol(&self.ax)
        } else {
            viol(&(&self.a * &x))
        };
        let px = &self.p * &x;
        g += &px;
        let dual_res = g.iter().fold(0.0f64, |v, e| v.max(e.abs()));
        let objective = 0.5 * x.dot(&px) + self.q.dot(&x);
        QpResult {
            x,
            y,
            status,
            iterations,
            prim_res,
            dual_res,
            objective,
            polished: false,
        }
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::solve::qp::oracle::{self as oracle, random_qp};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;

    fn solve_checked(
        p: DMatrix<f64>,
        q: DVector<f64>,
        a: DMatrix<f64>,
        l: DVector<f64>,
        u: DVector<f64>,
    ) -> QpResult {
        let r = ActiveSetQp::new(
            p.clone(),
            q.clone(),
            a.clone(),
            l.clone(),
            u.clone(),
            Default::default(),
        )
        .unwrap()
        .solve();
        oracle::assert_agrees(&r, &p, &q, &a, &l, &u);
        // The tracked violation is the true one's, to rounding.
        let (prim, dual) = crate::solve::qp::residuals(&p, &q, &a, &l, &u, &r.x, &r.y);
        let scale = 1.0
            + u.iter()
                .chain(l.iter())
                .filter(|v| v.abs() < INF)
                .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            (r.prim_res - prim).abs() <= 1e-9 * scale,
            "{} vs {prim}",
            r.prim_res
        );
        assert!(
            (r.dual_res - dual).abs() <= 1e-9 * (1.0 + dual),
            "{} vs {dual}",
            r.dual_res
        );
        let ax = &a * &r.x;
        // KKT: stationarity to rounding, multipliers of the right sign and complementary.
        assert!(r.dual_res <= 1e-8, "dual residual {}", r.dual_res);
        for i in 0..ax.len() {
            if r.y[i] > 0.0 {
                assert!(
                    (ax[i] - u[i]).abs() <= 1e-7,
                    "row {i}: y > 0 off its upper bound"
                );
            } else if r.y[i] < 0.0 {
                assert!(
                    (ax[i] - l[i]).abs() <= 1e-7,
                    "row {i}: y < 0 off its lower bound"
                );
            }
        }
        r
    }

    #[test]
    fn random_feasible_qps_match_clarabel() {
        let mut rng = ChaCha12Rng::seed_from_u64(7);
        for k in 0..60 {
            let (n, m) = (2 + k % 13, 1 + (k * 7) % 31);
            let (p, q, a, l, u) = random_qp(&mut rng, n, m);
            solve_checked(p, q, a, l, u);
        }
    }

    #[test]
    fn more_constraints_than_variables_and_many_active() {
        // A tight box around a far-away unconstrained minimum: every variable at a bound, plus
        // redundant rows (duplicates, parallel rows) that must not break the factorisation.
        let mut rng = ChaCha12Rng::seed_from_u64(5);
        let n = 8;
        let g = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
        let p = &g * g.transpose() + DMatrix::identity(n, n);
        let q = DVector::from_fn(n, |_, _| rng.random_range(-50.0..50.0));
        let mut a = DMatrix::zeros(3 * n + 2, n);
        for i in 0..n {
            a[(i, i)] = 1.0;
            a[(n + i, i)] = 1.0; // duplicate
            a[(2 * n + i, i)] = 2.0; // parallel, same bound scaled
        }
        for j in 0..n {
            a[(3 * n, j)] = 1.0;
            a[(3 * n + 1, j)] = -1.0;
        }
        let mut l = DVector::from_element(3 * n + 2, -1.0);
        let mut u = DVector::from_element(3 * n + 2, 1.0);
        for i in 0..n {
            l[2 * n + i] = -2.0;
            u[2 * n + i] = 2.0;
        }
        (l[3 * n], u[3 * n]) = (0.5, 0.5); // Σx = 0.5 (equality)
        (l[3 * n + 1], u[3 * n + 1]) = (-INF, INF); // free row
        solve_checked(p, q, a, l, u);
    }

    #[test]
    fn equality_constraints_take_either_sign() {
        let mut rng = ChaCha12Rng::seed_from_u64(9);
        for _ in 0..10 {
            let (p, q, a, mut l, mut u) = random_qp(&mut rng, 6, 9);
            let ax0 = (&l + &u) * 0.5;
            for i in 0..3 {
                if ax0[i].abs() < 1e10 {
                    (l[i], u[i]) = (ax0[i], ax0[i]);
                }
            }
            solve_checked(p, q, a, l, u);
        }
    }

    #[test]
    fn infeasible_is_detected_and_bad_input_is_an_error() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, 0.0]);
        let r = ActiveSetQp::new(
            DMatrix::identity(2, 2),
            DVector::zeros(2),
            a,
            DVector::from_vec(vec![1.0, -INF]),
            DVector::from_vec(vec![INF, -1.0]),
            Default::default(),
        )
        .unwrap()
        .solve();
        assert_eq!(r.status, QpStatus::PrimalInfeasible);
        // Semidefinite P is refused with a reason, not a panic.
        let e = ActiveSetQp::new(
            DMatrix::zeros(1, 1),
            DVector::zeros(1),
            DMatrix::identity(1, 1),
            DVector::zeros(1),
            DVector::zeros(1),
            Default::default(),
        )
        .err()
        .unwrap();
        assert!(e.contains("positive definite"));
        let mut s = ActiveSetQp::new(
            DMatrix::identity(1, 1),
            DVector::zeros(1),
            DMatrix::identity(1, 1),
            DVector::zeros(1),
            DVector::zeros(1),
            Default::default(),
        )
        .unwrap();
        assert!(s
            .update_vectors(None, Some(DVector::from_vec(vec![1.0])), None)
            .is_err());
        assert!(s
            .update_vectors(Some(DVector::from_vec(vec![f64::NAN])), None, None)
            .is_err());
    }

    #[test]
    fn factor_updates_match_a_fresh_factorisation() {
        let mut rng = ChaCha12Rng::seed_from_u64(2);
        let (p, q, a, l, u) = random_qp(&mut rng, 10, 12);
        let mut s = ActiveSetQp::new(p, q, a, l, u, Default::default()).unwrap();
        let rows: Vec<Entry> = (0..8)
            .map(|row| Entry {
                row,
                sigma: if row % 3 == 0 { -1.0 } else { 1.0 },
                eq: false,
            })
            .collect();
        s.load(&rows);
        for pos in [3, 0, 5] {
            s.remove(pos);
        }
        let k = s.w.len();
        let mw = DMatrix::from_fn(k, k, |i, j| s.msig(s.w[i], s.w[j]));
        let lw = DMatrix::from_fn(k, k, |i, j| if j <= i { s.lw[i * s.cap + j] } else { 0.0 });
        let err = (&lw * lw.transpose() - &mw).abs().max();
        assert!(err <= 1e-12 * mw.abs().max(), "LLᵀ − M_WW = {err:e}");
    }

    /// LLᵀ − M̃_WW, relative: how far the held factor is from a fresh one of its set.
    fn factor_error(s: &ActiveSetQp) -> f64 {
        let k = s.w.len();
        let mw = DMatrix::from_fn(k, k, |i, j| s.msig(s.w[i], s.w[j]));
        let lw = DMatrix::from_fn(k, k, |i, j| if j <= i { s.lw[i * s.cap + j] } else { 0.0 });
        (&lw * lw.transpose() - &mw).abs().max() / mw.abs().max()
    }

    #[test]
    fn a_warm_start_near_the_last_working_set_updates_its_factor() {
        // A tight box around a far-away minimum: every variable at a bound (|W| = n).
        let mut rng = ChaCha12Rng::seed_from_u64(11);
        let n = 16;
        let g = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
        let p = &g * g.transpose() + DMatrix::identity(n, n);
        let q = DVector::from_fn(n, |_, _| rng.random_range(-80.0..80.0));
        let a = DMatrix::identity(n, n);
        let (l, u) = (DVector::repeat(n, -1.0), DVector::repeat(n, 1.0));
        let mut s = ActiveSetQp::new(
            p.clone(),
            q,
            a.clone(),
            l.clone(),
            u.clone(),
            Default::default(),
        )
        .unwrap();
        let first = s.solve();
        assert_eq!(first.y.iter().filter(|v| **v != 0.0).count(), n);
        // The next QP: a new q, the warm start one row short and one row flipped (as the MPC's
        // shift leaves it at a saturated stretch's edge).
        for (step, drop, flip) in [(0, 3, 7), (1, 0, 12), (2, 9, 1)] {
            let q = DVector::from_fn(n, |_, _| rng.random_range(-80.0..80.0));
            let mut y =
                s.w.iter()
                    .map(|e| (e.row, e.sigma))
                    .fold(DVector::zeros(n), |mut y, (r, sg)| {
                        y[r] = sg;
                        y
                    });
            y[drop] = 0.0;
            y[flip] = -y[flip];
            s.update_vectors(Some(q.clone()), None, None).unwrap();
            s.warm_start(&y);
            let r = s.solve();
            assert_eq!(
                s.factor_updates,
                step + 1,
                "the kept factor was updated, not rebuilt"
            );
            oracle::assert_agrees(&r, &p, &q, &a, &l, &u);
            assert!(
                factor_error(&s) <= 1e-12,
                "LLᵀ − M_WW = {:e}",
                factor_error(&s)
            );
        }
        // The update itself: W becomes exactly the asked set (no row left over, none missing).
        let mut want: Vec<Entry> = s.w.iter().skip(1).copied().collect();
        want[2].sigma = -want[2].sigma;
        assert!(s.update_factor(&want));
        let key = |w: &[Entry]| {
            let mut k: Vec<(usize, bool)> = w.iter().map(|e| (e.row, e.sigma > 0.0)).collect();
            k.sort();
            k
        };
        assert_eq!(key(&s.w), key(&want));
        assert!(
            factor_error(&s) <= 1e-12,
            "LLᵀ − M_WW = {:e}",
            factor_error(&s)
        );
        assert!(
            s.held.iter().all(|&h| h == 0),
            "the scratch marks are cleared"
        );
        s.solve_multipliers();
        // A guess far from the last set rebuilds the factor.
        let y = DVector::from_fn(n, |i, _| if i % 2 == 0 { 1.0 } else { 0.0 });
        let q = DVector::from_fn(n, |_, _| rng.random_range(-80.0..80.0));
        s.update_vectors(Some(q.clone()), None, None).unwrap();
        s.warm_start(&y);
        let r = s.solve();
        assert_eq!(
            s.factor_updates, 4,
            "three solves and the direct call updated; this one rebuilt"
        );
        oracle::assert_agrees(&r, &p, &q, &a, &l, &u);
    }

    #[test]
    fn warm_start_from_the_previous_active_set_cuts_iterations() {
        let mut rng = ChaCha12Rng::seed_from_u64(3);
        let (p, q, a, l, u) = random_qp(&mut rng, 12, 30);
        let mut s = ActiveSetQp::new(
            p.clone(),
            q.clone(),
            a.clone(),
            l.clone(),
            u.clone(),
            Default::default(),
        )
        .unwrap();
        s.guess.clear();
        let cold = s.solve();
        let q2 = &q * 1.01;
        s.update_vectors(Some(q2.clone()), None, None).unwrap();
        s.warm_start(&cold.y);
        let warm = s.solve();
        assert_eq!(warm.status, QpStatus::Solved);
        assert!(cold.y.iter().filter(|v| **v != 0.0).count() >= 3);
        assert!(
            warm.iterations < cold.iterations,
            "warm {} vs cold {}",
            warm.iterations,
            cold.iterations
        );
        let (_, _, obj) = oracle::solve(&p, &q2, &a, &l, &u);
        assert!((warm.objective - obj).abs() <= 1e-6 * obj.abs().max(1.0));
    }
}
