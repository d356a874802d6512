//! iLQG / box-DDP for discrete-time optimal control problems (paper 1, eqs. (1)–(3)):
//!
//! minimise J = Σ_{i=0}^{N−2} l_i(x_i, u_i) + l_T(x_{N−1}) subject to x_{i+1} = f_i(x_i, u_i),
//! x_0 given, lo ≤ u_i ≤ hi — N states and N − 1 inputs, as paper 1's eq. (2) counts them.
//!
//! The iteration is Todorov & Li (2005) in the form of Tassa, Erez & Todorov (2012):
//! derivatives along the nominal trajectory (first order for f — the "iLQG" Gauss–Newton
//! approximation of DDP —, first and second order for l), a backward pass with
//! Levenberg–Marquardt regularisation μ on V_xx (Q̃_uu = l_uu + f_uᵀ(V'_xx + μI)f_u, likewise
//! Q̃_ux), and a forward pass with a backtracking line search on the actual cost, accepted
//! when the actual reduction is a positive fraction of the expected one
//! ΔJ(α) = −(α ΔV₁ + α² ΔV₂). μ follows Tassa's schedule: on a failure μ ← max(μ_min, μ·Δ)
//! with Δ ← max(Δ₀, Δ·Δ₀); on a success Δ ← min(1/Δ₀, Δ/Δ₀), μ ← μ·Δ (0 below μ_min).
//!
//! Input bounds are box-DDP (Tassa, Mansard & Todorov 2014): each stage's
//! min_δu ½δuᵀQ̃_uuδu + Q_uᵀδu s.t. lo ≤ u + δu ≤ hi is solved by projected Newton
//! ([`super::box_qp`]); the feedforward k is its solution and the feedback K = −Q̃_ff⁻¹Q̃_ux,f
//! acts only on the free inputs, so an input on its bound stays there — the bounds shape the
//! value function instead of being clipped after the fact.
//!
//! It stops when the relative cost reduction of an accepted step falls below `tol` (paper 1:
//! 5e-4), at `max_iter` iterations (paper 1: 50), or when μ exceeds `reg_max`.

use super::box_qp::{chol_solve, BoxQp, BoxQpStatus};
use nalgebra::{DMatrix, DVector};

/// Derivatives of a stage cost (u-parts empty for the terminal cost).
#[derive(Clone, Debug)]
pub struct CostDerivs {
    pub lx: DVector<f64>,
    pub lu: DVector<f64>,
    pub lxx: DMatrix<f64>,
    pub luu: DMatrix<f64>,
    /// ∂²l/∂u∂x (nu × nx).
    pub lux: DMatrix<f64>,
}

impl CostDerivs {
    pub fn zeros(nx: usize, nu: usize) -> Self {
        Self {
            lx: DVector::zeros(nx),
            lu: DVector::zeros(nu),
            lxx: DMatrix::zeros(nx, nx),
            luu: DMatrix::zeros(nu, nu),
            lux: DMatrix::zeros(nu, nx),
        }
    }
    pub fn clear(&mut self) {
        for v in [
            self.lx.as_mut_slice(),
            self.lu.as_mut_slice(),
            self.lxx.as_mut_slice(),
            self.luu.as_mut_slice(),
            self.lux.as_mut_slice(),
        ] {
            v.fill(0.0);
        }
    }
}

/// An optimal control problem as the solver sees it.
pub trait Problem {
    fn nx(&self) -> usize;
    fn nu(&self) -> usize;
    /// Number of states N (N − 1 inputs).
    fn horizon(&self) -> usize;
    /// Bounds on u_i (they may differ per stage: a deviation from a varying base).
    fn input_bounds(&self, i: usize) -> (&[f64], &[f64]);
    /// x_{i+1} = f_i(x_i, u_i).
    fn step(&mut self, i: usize, x: &[f64], u: &[f64], next: &mut [f64]);
    /// f_x = ∂f_i/∂x (nx × nx) and f_u (nx × nu) at (x, u).
    fn step_jacobians(
        &mut self,
        i: usize,
        x: &[f64],
        u: &[f64],
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    );
    /// x_{i+1} and its Jacobians together (one pass where the derivatives carry the value, as
    /// dual numbers do); `next` must equal [`Problem::step`]'s bit for bit.
    fn step_with_jacobians(
        &mut self,
        i: usize,
        x: &[f64],
        u: &[f64],
        next: &mut [f64],
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        self.step(i, x, u, next);
        self.step_jacobians(i, x, u, fx, fu);
    }
    /// l_i(x, u), or l_T(x) for `u = None` (i = N − 1).
    fn cost(&mut self, i: usize, x: &[f64], u: Option<&[f64]>) -> f64;
    /// The cost's gradient and Hessian at (x, u) into `d` (cleared by the caller).
    fn cost_derivs(&mut self, i: usize, x: &[f64], u: Option<&[f64]>, d: &mut CostDerivs);
}

/// Solver settings (paper 1: 50 iterations, tolerance 5e-4).
#[derive(Clone, Copy, Debug)]
pub struct IlqgSettings {
    pub max_iter: usize,
    /// Stop when an accepted step lowers J by less than this fraction of J.
    pub tol: f64,
    /// μ at the start of a solve (a warm-started MPC passes the last solve's).
    pub reg_init: f64,
    pub reg_min: f64,
    pub reg_max: f64,
    /// Δ₀ of the regularisation schedule.
    pub reg_factor: f64,
    /// Smallest accepted ratio of actual to expected reduction.
    pub accept_ratio: f64,
}

impl Default for IlqgSettings {
    fn default() -> Self {
        Self {
            max_iter: 50,
            tol: 5e-4,
            reg_init: 1e-6,
            reg_min: 1e-6,
            reg_max: 1e10,
            reg_factor: 1.6,
            accept_ratio: 1e-4,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IlqgStatus {
    /// Relative reduction below `tol`, or a zero feedforward (a stationary point).
    Converged,
    /// `max_iter` reached: the trajectory is the last accepted iterate — feasible (dynamics
    /// and bounds hold by construction) and no worse than the warm start, but not converged.
    IterationLimit,
    /// μ passed `reg_max` without an accepted step: the warm start (or the last accepted
    /// iterate) is returned.
    RegularisationLimit,
    /// The rollout of the initial guess is not finite.
    NonFinite,
}

/// What one solve did.
#[derive(Clone, Copy, Debug)]
pub struct IlqgReport {
    pub status: IlqgStatus,
    /// Iterations (backward passes that produced a step, accepted or not).
    pub iterations: usize,
    /// Cost of the returned trajectory and of the initial guess.
    pub cost: f64,
    pub initial_cost: f64,
    /// Expected and actual reduction of the last accepted step.
    pub expected_reduction: f64,
    pub actual_reduction: f64,
    /// μ at the end (the next warm-started solve may start from it).
    pub reg: f64,
    /// Stages × iterations processed (derivative evaluations and backward steps): the unit
    /// of work a deterministic solve-time clock charges.
    pub stage_passes: usize,
}

/// The solver with its trajectory and buffers.
pub struct Ilqg {
    pub settings: IlqgSettings,
    nx: usize,
    nu: usize,
    n: usize,
    /// Nominal trajectory: N states, N − 1 inputs.
    pub xs: Vec<DVector<f64>>,
    pub us: Vec<DVector<f64>>,
    /// Feedback gains and feedforward of the last backward pass.
    pub gains: Vec<DMatrix<f64>>,
    pub ff: Vec<DVector<f64>>,
    xs_new: Vec<DVector<f64>>,
    us_new: Vec<DVector<f64>>,
    fx: Vec<DMatrix<f64>>,
    fu: Vec<DMatrix<f64>>,
    /// Jacobians along the trial trajectory of a full step (α = 1), kept if it is accepted.
    fx_new: Vec<DMatrix<f64>>,
    fu_new: Vec<DMatrix<f64>>,
    /// Whether `fx`, `fu` belong to the nominal trajectory.
    have_jac: bool,
    derivs: Vec<CostDerivs>,
    qp: BoxQp,
    // Backward-pass scratch.
    vx: DVector<f64>,
    vxx: DMatrix<f64>,
    qx: DVector<f64>,
    qu: DVector<f64>,
    qxx: DMatrix<f64>,
    quu: DMatrix<f64>,
    qux: DMatrix<f64>,
    quu_r: DMatrix<f64>,
    qux_r: DMatrix<f64>,
    t_xx: DMatrix<f64>,
    t_xu: DMatrix<f64>,
    lo_d: Vec<f64>,
    hi_d: Vec<f64>,
    kx: DMatrix<f64>,
    quu_k: Vec<f64>,
    free: Vec<usize>,
    col: Vec<f64>,
    dx: DVector<f64>,
    reg_delta: f64,
}

impl Ilqg {
    pub fn new(nx: usize, nu: usize, n: usize, settings: IlqgSettings) -> Self {
        assert!(
            n >= 2,
            "an optimal control problem needs at least two states"
        );
        let m = n - 1;
        Self {
            settings,
            nx,
            nu,
            n,
            xs: vec![DVector::zeros(nx); n],
            us: vec![DVector::zeros(nu); m],
            gains: vec![DMatrix::zeros(nu, nx); m],
            ff: vec![DVector::zeros(nu); m],
            xs_new: vec![DVector::zeros(nx); n],
            us_new: vec![DVector::zeros(nu); m],
            fx: vec![DMatrix::zeros(nx, nx); m],
            fu: vec![DMatrix::zeros(nx, nu); m],
            fx_new: vec![DMatrix::zeros(nx, nx); m],
            fu_new: vec![DMatrix::zeros(nx, nu); m],
            have_jac: false,
            derivs: vec![CostDerivs::zeros(nx, nu); n],
            qp: BoxQp::default(),
            vx: DVector::zeros(nx),
            vxx: DMatrix::zeros(nx, nx),
            qx: DVector::zeros(nx),
            qu: DVector::zeros(nu),
            qxx: DMatrix::zeros(nx, nx),
            quu: DMatrix::zeros(nu, nu),
            qux: DMatrix::zeros(nu, nx),
            quu_r: DMatrix::zeros(nu, nu),
            qux_r: DMatrix::zeros(nu, nx),
            t_xx: DMatrix::zeros(nx, nx),
            t_xu: DMatrix::zeros(nx, nu),
            lo_d: vec![0.0; nu],
            hi_d: vec![0.0; nu],
            kx: DMatrix::zeros(nu, nx),
            quu_k: vec![0.0; nu],
            free: Vec::with_capacity(nu),
            col: vec![0.0; nu],
            dx: DVector::zeros(nx),
            reg_delta: 1.0,
        }
    }

    pub fn horizon(&self) -> usize {
        self.n
    }

    /// Roll out `us` (clamped to the bounds) from x0 into `xs`; returns J.
    fn rollout(&mut self, p: &mut dyn Problem, x0: &[f64]) -> f64 {
        self.xs[0].copy_from_slice(x0);
        let mut j = 0.0;
        for i in 0..self.n - 1 {
            let (lo, hi) = p.input_bounds(i);
            for r in 0..self.nu {
                self.us[i][r] = self.us[i][r].clamp(lo[r], hi[r]);
            }
            let (a, b) = self.xs.split_at_mut(i + 1);
            p.step_with_jacobians(
                i,
                a[i].as_slice(),
                self.us[i].as_slice(),
                b[0].as_mut_slice(),
                &mut self.fx[i],
                &mut self.fu[i],
            );
            j += p.cost(i, self.xs[i].as_slice(), Some(self.us[i].as_slice()));
        }
        self.have_jac = true;
        j + p.cost(self.n - 1, self.xs[self.n - 1].as_slice(), None)
    }

    /// Forward pass with step α: u = ū + αk + K(x − x̄), projected on the box; J of the new
    /// trajectory (into `xs_new`, `us_new`). The full step (α = 1, accepted most of the time)
    /// takes the dynamics' Jacobians along the way, for the next iteration.
    fn forward(&mut self, p: &mut dyn Problem, alpha: f64) -> f64 {
        let with_jac = alpha == 1.0;
        let mut j = 0.0;
        self.xs_new[0].copy_from(&self.xs[0]);
        for i in 0..self.n - 1 {
            self.dx.copy_from(&self.xs_new[i]);
            self.dx -= &self.xs[i];
            let un = &mut self.us_new[i];
            un.copy_from(&self.us[i]);
            un.axpy(alpha, &self.ff[i], 1.0);
            un.gemv(1.0, &self.gains[i], &self.dx, 1.0);
            let (lo, hi) = p.input_bounds(i);
            for r in 0..self.nu {
                un[r] = un[r].clamp(lo[r], hi[r]);
            }
            let (a, b) = self.xs_new.split_at_mut(i + 1);
            if with_jac {
                p.step_with_jacobians(
                    i,
                    a[i].as_slice(),
                    self.us_new[i].as_slice(),
                    b[0].as_mut_slice(),
                    &mut self.fx_new[i],
                    &mut self.fu_new[i],
                );
            } else {
                p.step(
                    i,
                    a[i].as_slice(),
                    self.us_new[i].as_slice(),
                    b[0].as_mut_slice(),
                );
            }
            j += p.cost(
                i,
                self.xs_new[i].as_slice(),
                Some(self.us_new[i].as_slice()),
            );
            if !j.is_finite() {
                return f64::INFINITY;
            }
        }
        j + p.cost(self.n - 1, self.xs_new[self.n - 1].as_slice(), None)
    }

    fn derivatives(&mut self, p: &mut dyn Problem) {
        for i in 0..self.n - 1 {
            if !self.have_jac {
                p.step_jacobians(
                    i,
                    self.xs[i].as_slice(),
                    self.us[i].as_slice(),
                    &mut self.fx[i],
                    &mut self.fu[i],
                );
            }
            self.derivs[i].clear();
            p.cost_derivs(
                i,
                self.xs[i].as_slice(),
                Some(self.us[i].as_slice()),
                &mut self.derivs[i],
            );
        }
        self.have_jac = true;
        let last = self.n - 1;
        self.derivs[last].clear();
        p.cost_derivs(last, self.xs[last].as_slice(), None, &mut self.derivs[last]);
    }

    /// Backward pass at regularisation μ. Returns the expected-reduction terms (ΔV₁, ΔV₂), or
    /// None if a stage's Q̃_uu is not positive definite on its free inputs. The products are
    /// written out over the column-major slices: at these sizes (a handful of states) a
    /// general gemm's set-up costs more than the arithmetic.
    fn backward(&mut self, p: &dyn Problem, mu: f64) -> Option<(f64, f64)> {
        // The same body compiled for paper 1's sizes (the forearm's 3 states and 2 inputs, its
        // fast subsystem's 2 and 1) and the 2-DoF arms' (4, 2), where the constant sizes let
        // every product unroll; the arithmetic and its order are the general version's.
        match (self.nx, self.nu) {
            (3, 2) => self.backward_sized(p, mu, 3, 2),
            (2, 1) => self.backward_sized(p, mu, 2, 1),
            (4, 2) => self.backward_sized(p, mu, 4, 2),
            (nx, nu) => self.backward_sized(p, mu, nx, nu),
        }
    }

    #[inline(always)]
    fn backward_sized(
        &mut self,
        p: &dyn Problem,
        mu: f64,
        nx: usize,
        nu: usize,
    ) -> Option<(f64, f64)> {
        let last = self.n - 1;
        self.vx.copy_from(&self.derivs[last].lx);
        self.vxx.copy_from(&self.derivs[last].lxx);
        let (mut dv1, mut dv2) = (0.0, 0.0);
        for i in (0..last).rev() {
            // Every slice cut to its exact length: with constant sizes the bounds are known.
            let (fx, fu, d) = (
                &self.fx[i].as_slice()[..nx * nx],
                &self.fu[i].as_slice()[..nx * nu],
                &self.derivs[i],
            );
            let (vx, vxx) = (&self.vx.as_slice()[..nx], &self.vxx.as_slice()[..nx * nx]);
            let (lxx, lux, luu) = (
                &d.lxx.as_slice()[..nx * nx],
                &d.lux.as_slice()[..nu * nx],
                &d.luu.as_slice()[..nu * nu],
            );
            let (qxx, qux, qux_r) = (
                &mut self.qxx.as_mut_slice()[..nx * nx],
                &mut self.qux.as_mut_slice()[..nu * nx],
                &mut self.qux_r.as_mut_slice()[..nu * nx],
            );
            let (quu, quu_r) = (
                &mut self.quu.as_mut_slice()[..nu * nu],
                &mut self.quu_r.as_mut_slice()[..nu * nu],
            );
            // Q_x = l_x + f_xᵀV_x, Q_u = l_u + f_uᵀV_x.
            for r in 0..nx {
                self.qx[r] = d.lx[r] + (0..nx).map(|k| fx[k + r * nx] * vx[k]).sum::<f64>();
            }
            for r in 0..nu {
                self.qu[r] = d.lu[r] + (0..nx).map(|k| fu[k + r * nx] * vx[k]).sum::<f64>();
            }
            // T = V_xx [f_x f_u], then Q_xx = l_xx + f_xᵀT_x, Q_uu = l_uu + f_uᵀT_u,
            // Q_ux = l_ux + f_uᵀT_x, and the regularised Q̃ with μ f_uᵀ[f_x f_u].
            let (txx, txu) = (
                &mut self.t_xx.as_mut_slice()[..nx * nx],
                &mut self.t_xu.as_mut_slice()[..nx * nu],
            );
            for c in 0..nx {
                for k in 0..nx {
                    txx[k + c * nx] = (0..nx).map(|m| vxx[k + m * nx] * fx[m + c * nx]).sum();
                }
            }
            for c in 0..nu {
                for k in 0..nx {
                    txu[k + c * nx] = (0..nx).map(|m| vxx[k + m * nx] * fu[m + c * nx]).sum();
                }
            }
            for c in 0..nx {
                for r in 0..nx {
                    qxx[r + c * nx] = lxx[r + c * nx]
                        + (0..nx)
                            .map(|k| fx[k + r * nx] * txx[k + c * nx])
                            .sum::<f64>();
                }
                for r in 0..nu {
                    let q = lux[r + c * nu]
                        + (0..nx)
                            .map(|k| fu[k + r * nx] * txx[k + c * nx])
                            .sum::<f64>();
                    qux[r + c * nu] = q;
                    qux_r[r + c * nu] = q + mu
                        * (0..nx)
                            .map(|k| fu[k + r * nx] * fx[k + c * nx])
                            .sum::<f64>();
                }
            }
            for c in 0..nu {
                for r in 0..nu {
                    let q = luu[r + c * nu]
                        + (0..nx)
                            .map(|k| fu[k + r * nx] * txu[k + c * nx])
                            .sum::<f64>();
                    quu[r + c * nu] = q;
                    quu_r[r + c * nu] = q + mu
                        * (0..nx)
                            .map(|k| fu[k + r * nx] * fu[k + c * nx])
                            .sum::<f64>();
                }
            }
            // Box QP for the feedforward, warm-started from the last pass's.
            let (lo, hi) = p.input_bounds(i);
            for r in 0..nu {
                let u = self.us[i][r];
                self.lo_d[r] = lo[r] - u;
                self.hi_d[r] = hi[r] - u;
            }
            let st = self.qp.solve(
                self.quu_r.as_slice(),
                self.qu.as_slice(),
                &self.lo_d,
                &self.hi_d,
                self.ff[i].as_slice(),
            );
            if st == BoxQpStatus::NotPositiveDefinite {
                return None;
            }
            self.ff[i].copy_from_slice(&self.qp.x);
            // K = −Q̃_ff⁻¹ Q̃_ux,f on the free rows, zero on the clamped ones.
            let k_gain = &mut self.gains[i];
            if self.qp.n_free == nu {
                // Every input free (most stages): K = −Q̃_uu⁻¹Q̃_ux column by column, in place.
                let (kg, qux_r) = (
                    &mut k_gain.as_mut_slice()[..nu * nx],
                    &self.qux_r.as_slice()[..nu * nx],
                );
                for c in 0..nx {
                    let col = &mut kg[c * nu..(c + 1) * nu];
                    for r in 0..nu {
                        col[r] = -qux_r[r + c * nu];
                    }
                    chol_solve(&self.qp.chol, nu, col);
                }
            } else if self.qp.n_free > 0 {
                k_gain.fill(0.0);
                self.free.clear();
                self.free.extend(self.qp.free_indices());
                let nf = self.free.len();
                for c in 0..nx {
                    for (r, &fi) in self.free.iter().enumerate() {
                        self.col[r] = -self.qux_r[(fi, c)];
                    }
                    self.qp.solve_free(&mut self.col[..nf]);
                    for (r, &fi) in self.free.iter().enumerate() {
                        k_gain[(fi, c)] = self.col[r];
                    }
                }
            } else {
                k_gain.fill(0.0);
            }
            let (k, kg) = (
                &self.ff[i].as_slice()[..nu],
                &self.gains[i].as_slice()[..nu * nx],
            );
            let (quu, qux) = (
                &self.quu.as_slice()[..nu * nu],
                &self.qux.as_slice()[..nu * nx],
            );
            let (qu, qx) = (&self.qu.as_slice()[..nu], &self.qx.as_slice()[..nx]);
            let quu_k = &mut self.quu_k[..nu];
            // ΔV and the value update with the unregularised Q (Tassa et al. 2012, eq. 11):
            // V_x = Q_x + KᵀQ_uu k + KᵀQ_u + Q_uxᵀk, V_xx = Q_xx + KᵀQ_uuK + KᵀQ_ux + Q_uxᵀK.
            for r in 0..nu {
                quu_k[r] = (0..nu).map(|c| quu[r + c * nu] * k[c]).sum();
            }
            dv1 += (0..nu).map(|r| k[r] * qu[r]).sum::<f64>();
            dv2 += 0.5 * (0..nu).map(|r| k[r] * quu_k[r]).sum::<f64>();
            let vx = &mut self.vx.as_mut_slice()[..nx];
            for c in 0..nx {
                vx[c] = qx[c]
                    + (0..nu)
                        .map(|r| kg[r + c * nu] * (quu_k[r] + qu[r]) + qux[r + c * nu] * k[r])
                        .sum::<f64>();
            }
            // KX = Q_uu K (nu × nx).
            let kx = &mut self.kx.as_mut_slice()[..nu * nx];
            for c in 0..nx {
                for r in 0..nu {
                    kx[r + c * nu] = (0..nu).map(|m| quu[r + m * nu] * kg[m + c * nu]).sum();
                }
            }
            let vxx = &mut self.vxx.as_mut_slice()[..nx * nx];
            let qxx = &self.qxx.as_slice()[..nx * nx];
            for c in 0..nx {
                for r in 0..=c {
                    let v = qxx[r + c * nx]
                        + (0..nu)
                            .map(|m| {
                                kg[m + r * nu] * (kx[m + c * nu] + qux[m + c * nu])
                                    + qux[m + r * nu] * kg[m + c * nu]
                            })
                            .sum::<f64>();
                    // Symmetric by construction; keep it exactly so against round-off.
                    let v = if r == c {
                        v
                    } else {
                        0.5 * (v
                            + (qxx[c + r * nx]
                                + (0..nu)
                                    .map(|m| {
                                        kg[m + c * nu] * (kx[m + r * nu] + qux[m + r * nu])
                                            + qux[m + c * nu] * kg[m + r * nu]
                                    })
                                    .sum::<f64>()))
                    };
                    vxx[r + c * nx] = v;
                    vxx[c + r * nx] = v;
                }
            }
        }
        Some((dv1, dv2))
    }

    fn increase_reg(&mut self, mu: f64) -> f64 {
        let d0 = self.settings.reg_factor;
        self.reg_delta = (self.reg_delta * d0).max(d0);
        (mu * self.reg_delta).max(self.settings.reg_min)
    }

    fn decrease_reg(&mut self, mu: f64) -> f64 {
        let d0 = self.settings.reg_factor;
        self.reg_delta = (self.reg_delta / d0).min(1.0 / d0);
        let m = mu * self.reg_delta;
        if m > self.settings.reg_min {
            m
        } else {
            0.0
        }
    }

    /// Solve from x0, starting from the inputs in `self.us` (a warm start, clamped to the
    /// bounds). On return `xs`, `us` hold the best trajectory found.
    pub fn solve(&mut self, p: &mut dyn Problem, x0: &[f64]) -> IlqgReport {
        debug_assert_eq!((p.nx(), p.nu(), p.horizon()), (self.nx, self.nu, self.n));
        let s = self.settings;
        let mut j = self.rollout(p, x0);
        let mut rep = IlqgReport {
            status: IlqgStatus::IterationLimit,
            iterations: 0,
            cost: j,
            initial_cost: j,
            expected_reduction: 0.0,
            actual_reduction: 0.0,
            reg: s.reg_init,
            stage_passes: self.n,
        };
        if !j.is_finite() {
            rep.status = IlqgStatus::NonFinite;
            return rep;
        }
        for f in &mut self.ff {
            f.fill(0.0);
        }
        self.reg_delta = 1.0;
        let mut mu = s.reg_init;
        let mut fresh = true;
        while rep.iterations < s.max_iter {
            if fresh {
                self.derivatives(p);
                rep.stage_passes += self.n;
                fresh = false;
            }
            let Some((dv1, dv2)) = self.backward(p, mu) else {
                mu = self.increase_reg(mu);
                if mu > s.reg_max {
                    rep.status = IlqgStatus::RegularisationLimit;
                    break;
                }
                continue;
            };
            rep.iterations += 1;
            rep.stage_passes += self.n;
            // A vanishing feedforward: the nominal trajectory is stationary.
            let kmax = self
                .ff
                .iter()
                .zip(&self.us)
                .map(|(k, u)| {
                    k.iter()
                        .zip(u.iter())
                        .map(|(a, b)| a.abs() / (b.abs() + 1.0))
                        .fold(0.0, f64::max)
                })
                .fold(0.0, f64::max);
            // Or one whose predicted improvement (a full step on the quadratic model) is
            // already below the tolerance: an accepted step could not pass it either.
            let predicted = -(dv1 + dv2);
            if kmax < 1e-9 || predicted < s.tol * j.abs() {
                rep.status = IlqgStatus::Converged;
                rep.expected_reduction = 0.0;
                rep.actual_reduction = 0.0;
                break;
            }
            let mut accepted = None;
            let mut alpha = 1.0;
            for _ in 0..10 {
                let jn = self.forward(p, alpha);
                rep.stage_passes += self.n;
                let expected = -alpha * (dv1 + alpha * dv2);
                let actual = j - jn;
                let ratio = if expected > 0.0 {
                    actual / expected
                } else {
                    actual.signum()
                };
                if jn.is_finite() && ratio > s.accept_ratio {
                    accepted = Some((jn, expected, actual, alpha == 1.0));
                    break;
                }
                alpha *= 0.5;
            }
            match accepted {
                Some((jn, expected, actual, with_jac)) => {
                    std::mem::swap(&mut self.xs, &mut self.xs_new);
                    std::mem::swap(&mut self.us, &mut self.us_new);
                    // The full step brought its Jacobians; a shorter one needs them taken.
                    self.have_jac = with_jac;
                    if with_jac {
                        std::mem::swap(&mut self.fx, &mut self.fx_new);
                        std::mem::swap(&mut self.fu, &mut self.fu_new);
                    }
                    rep.expected_reduction = expected;
                    rep.actual_reduction = actual;
                    j = jn;
                    rep.cost = j;
                    fresh = true;
                    mu = self.decrease_reg(mu);
                    if actual < s.tol * j.abs() {
                        rep.status = IlqgStatus::Converged;
                        break;
                    }
                }
                None => {
                    mu = self.increase_reg(mu);
                    if mu > s.reg_max {
                        rep.status = IlqgStatus::RegularisationLimit;
                        break;
                    }
                }
            }
        }
        rep.reg = mu;
        rep
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::lq;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;

    /// A time-varying linear–quadratic problem, with the same data for [`lq::solve`].
    struct Lq {
        stages: Vec<lq::Stage>,
        pn: DMatrix<f64>,
        pvn: DVector<f64>,
        lo: Vec<f64>,
        hi: Vec<f64>,
    }

    impl Problem for Lq {
        fn nx(&self) -> usize {
            self.pn.nrows()
        }
        fn nu(&self) -> usize {
            self.stages[0].b.ncols()
        }
        fn horizon(&self) -> usize {
            self.stages.len() + 1
        }
        fn input_bounds(&self, _: usize) -> (&[f64], &[f64]) {
            (&self.lo, &self.hi)
        }
        fn step(&mut self, i: usize, x: &[f64], u: &[f64], next: &mut [f64]) {
            let s = &self.stages[i];
            let v =
                &s.a * DVector::from_column_slice(x) + &s.b * DVector::from_column_slice(u) + &s.c;
            next.copy_from_slice(v.as_slice());
        }
        fn step_jacobians(
            &mut self,
            i: usize,
            _: &[f64],
            _: &[f64],
            fx: &mut DMatrix<f64>,
            fu: &mut DMatrix<f64>,
        ) {
            fx.copy_from(&self.stages[i].a);
            fu.copy_from(&self.stages[i].b);
        }
        fn cost(&mut self, i: usize, x: &[f64], u: Option<&[f64]>) -> f64 {
            let x = DVector::from_column_slice(x);
            match u {
                None => 0.5 * x.dot(&(&self.pn * &x)) + self.pvn.dot(&x),
                Some(u) => {
                    let s = &self.stages[i];
                    let u = DVector::from_column_slice(u);
                    0.5 * x.dot(&(&s.q * &x))
                        + u.dot(&(&s.s * &x))
                        + 0.5 * u.dot(&(&s.r * &u))
                        + s.qv.dot(&x)
                        + s.rv.dot(&u)
                }
            }
        }
        fn cost_derivs(&mut self, i: usize, x: &[f64], u: Option<&[f64]>, d: &mut CostDerivs) {
            let x = DVector::from_column_slice(x);
            match u {
                None => {
                    d.lx.copy_from(&(&self.pn * &x + &self.pvn));
                    d.lxx.copy_from(&self.pn);
                }
                Some(u) => {
                    let s = &self.stages[i];
                    let u = DVector::from_column_slice(u);
                    d.lx.copy_from(&(&s.q * &x + s.s.transpose() * &u + &s.qv));
                    d.lu.copy_from(&(&s.r * &u + &s.s * &x + &s.rv));
                    d.lxx.copy_from(&s.q);
                    d.luu.copy_from(&s.r);
                    d.lux.copy_from(&s.s);
                }
            }
        }
    }

    fn random_lq(rng: &mut ChaCha12Rng, nx: usize, nu: usize, n: usize, bound: f64) -> Lq {
        let mut m = |r, c, s: f64| DMatrix::from_fn(r, c, |_, _| rng.random_range(-s..s));
        let stages = (0..n - 1)
            .map(|_| {
                let g = m(nx, nx, 1.0);
                let h = m(nu, nu, 1.0);
                lq::Stage {
                    a: DMatrix::identity(nx, nx) + m(nx, nx, 0.3),
                    b: m(nx, nu, 1.0),
                    c: m(nx, 1, 0.1).column(0).into(),
                    q: &g * g.transpose() + DMatrix::identity(nx, nx) * 0.1,
                    s: m(nu, nx, 0.05),
                    r: &h * h.transpose() + DMatrix::identity(nu, nu) * 0.5,
                    qv: m(nx, 1, 1.0).column(0).into(),
                    rv: m(nu, 1, 1.0).column(0).into(),
                }
            })
            .collect();
        let g = m(nx, nx, 1.0);
        Lq {
            stages,
            pn: &g * g.transpose() + DMatrix::identity(nx, nx),
            pvn: m(nx, 1, 1.0).column(0).into(),
            lo: vec![-bound; nu],
            hi: vec![bound; nu],
        }
    }

    #[test]
    fn one_iteration_on_a_linear_quadratic_problem_is_the_riccati_solution() {
        let mut rng = ChaCha12Rng::seed_from_u64(3);
        for trial in 0..20 {
            let (nx, nu, n) = (2 + trial % 3, 1 + trial % 2, 6 + trial);
            let mut p = random_lq(&mut rng, nx, nu, n, 1e9);
            let x0: Vec<f64> = (0..nx).map(|_| rng.random_range(-1.0..1.0)).collect();
            let exact =
                lq::solve(&p.stages, &p.pn, &p.pvn, &DVector::from_column_slice(&x0)).unwrap();
            let mut s = Ilqg::new(
                nx,
                nu,
                n,
                IlqgSettings {
                    max_iter: 1,
                    reg_init: 0.0,
                    ..Default::default()
                },
            );
            for u in &mut s.us {
                u.iter_mut().for_each(|v| *v = rng.random_range(-1.0..1.0));
            }
            let rep = s.solve(&mut p, &x0);
            assert_eq!(rep.iterations, 1);
            for (a, b) in s.us.iter().zip(&exact.u) {
                assert!(
                    (a - b).norm() < 1e-8 * (1.0 + b.norm()),
                    "trial {trial}: {a} vs {b}"
                );
            }
            assert!((rep.cost - exact.cost).abs() < 1e-8 * (1.0 + exact.cost.abs()));
            // On a quadratic the model of the reduction is exact.
            assert!(
                (rep.actual_reduction - rep.expected_reduction).abs()
                    < 1e-8 * (1.0 + rep.actual_reduction.abs())
            );
            // A second iteration finds nothing left to do.
            s.settings.max_iter = 5;
            let again = s.solve(&mut p, &x0);
            assert_eq!(again.status, IlqgStatus::Converged);
            assert!((again.cost - exact.cost).abs() < 1e-8 * (1.0 + exact.cost.abs()));
        }
    }

    /// ∇_U J of the problem at the solver's trajectory, by the adjoint recursion.
    fn gradient(p: &mut Lq, s: &Ilqg) -> Vec<DVector<f64>> {
        let n = s.horizon();
        let nx = p.nx();
        let mut d = CostDerivs::zeros(nx, p.nu());
        p.cost_derivs(n - 1, s.xs[n - 1].as_slice(), None, &mut d);
        let mut lam = d.lx.clone();
        let mut g = vec![DVector::zeros(0); n - 1];
        for i in (0..n - 1).rev() {
            d.clear();
            p.cost_derivs(i, s.xs[i].as_slice(), Some(s.us[i].as_slice()), &mut d);
            let st = &p.stages[i];
            g[i] = &d.lu + st.b.transpose() * &lam;
            lam = &d.lx + st.a.transpose() * &lam;
        }
        g
    }

    #[test]
    fn box_constraints_hold_with_kkt_conditions_on_the_clamped_inputs() {
        let mut rng = ChaCha12Rng::seed_from_u64(11);
        let mut clamped = 0;
        for trial in 0..20 {
            let (nx, nu, n) = (3, 2, 12);
            let mut p = random_lq(&mut rng, nx, nu, n, 0.3);
            let x0: Vec<f64> = (0..nx).map(|_| rng.random_range(-2.0..2.0)).collect();
            let mut s = Ilqg::new(
                nx,
                nu,
                n,
                IlqgSettings {
                    tol: 1e-12,
                    max_iter: 100,
                    ..Default::default()
                },
            );
            let rep = s.solve(&mut p, &x0);
            assert_eq!(rep.status, IlqgStatus::Converged, "trial {trial}: {rep:?}");
            let g = gradient(&mut p, &s);
            for (i, (u, gi)) in s.us.iter().zip(&g).enumerate() {
                for r in 0..nu {
                    assert!(u[r] >= -0.3 && u[r] <= 0.3, "bound violated");
                    let tol = 1e-5 * (1.0 + gi.amax());
                    if u[r] <= -0.3 + 1e-12 {
                        clamped += 1;
                        assert!(
                            gi[r] >= -tol,
                            "trial {trial} stage {i}: at lower bound, gradient {}",
                            gi[r]
                        );
                    } else if u[r] >= 0.3 - 1e-12 {
                        clamped += 1;
                        assert!(
                            gi[r] <= tol,
                            "trial {trial} stage {i}: at upper bound, gradient {}",
                            gi[r]
                        );
                    } else {
                        assert!(
                            gi[r].abs() < tol,
                            "trial {trial} stage {i}: free input, gradient {}",
                            gi[r]
                        );
                    }
                }
                // Clamped inputs get no feedback.
                for r in 0..nu {
                    if u[r].abs() >= 0.3 - 1e-12 && s.ff[i][r].abs() < 1e-12 {
                        assert!(s.gains[i].row(r).amax() == 0.0 || u[r].abs() < 0.3);
                    }
                }
            }
        }
        assert!(
            clamped > 50,
            "the bounds must be active in the sample ({clamped})"
        );
    }

    /// A nonlinear problem: a pendulum θ̈ = −sin θ + u (Euler) lifted to 0.5 rad in 5 s with
    /// |u| ≤ 0.52, barely above the holding torque sin 0.5 = 0.48.
    struct Pendulum {
        h: f64,
        n: usize,
        lo: Vec<f64>,
        hi: Vec<f64>,
    }

    impl Problem for Pendulum {
        fn nx(&self) -> usize {
            2
        }
        fn nu(&self) -> usize {
            1
        }
        fn horizon(&self) -> usize {
            self.n
        }
        fn input_bounds(&self, _: usize) -> (&[f64], &[f64]) {
            (&self.lo, &self.hi)
        }
        fn step(&mut self, _: usize, x: &[f64], u: &[f64], next: &mut [f64]) {
            next[0] = x[0] + self.h * x[1];
            next[1] = x[1] + self.h * (-x[0].sin() + u[0]);
        }
        fn step_jacobians(
            &mut self,
            _: usize,
            x: &[f64],
            _: &[f64],
            fx: &mut DMatrix<f64>,
            fu: &mut DMatrix<f64>,
        ) {
            fx.copy_from_slice(&[1.0, -self.h * x[0].cos(), self.h, 1.0]);
            fu.copy_from_slice(&[0.0, self.h]);
        }
        fn cost(&mut self, _: usize, x: &[f64], u: Option<&[f64]>) -> f64 {
            let e = x[0] - 0.5;
            match u {
                Some(u) => 0.1 * e * e + 0.01 * x[1] * x[1] + 0.05 * u[0] * u[0],
                None => 10.0 * e * e + x[1] * x[1],
            }
        }
        fn cost_derivs(&mut self, _: usize, x: &[f64], u: Option<&[f64]>, d: &mut CostDerivs) {
            let e = x[0] - 0.5;
            match u {
                Some(u) => {
                    d.lx[0] = 0.2 * e;
                    d.lx[1] = 0.02 * x[1];
                    d.lxx[(0, 0)] = 0.2;
                    d.lxx[(1, 1)] = 0.02;
                    d.lu[0] = 0.1 * u[0];
                    d.luu[(0, 0)] = 0.1;
                }
                None => {
                    d.lx[0] = 20.0 * e;
                    d.lx[1] = 2.0 * x[1];
                    d.lxx[(0, 0)] = 20.0;
                    d.lxx[(1, 1)] = 2.0;
                }
            }
        }
    }

    #[test]
    fn nonlinear_cost_falls_monotonically_and_the_expected_reduction_becomes_exact() {
        let mut p = Pendulum {
            h: 0.05,
            n: 100,
            lo: vec![-0.52],
            hi: vec![0.52],
        };
        let mut s = Ilqg::new(
            2,
            1,
            100,
            IlqgSettings {
                max_iter: 1,
                ..Default::default()
            },
        );
        let mut costs = vec![];
        let mut ratios = vec![];
        for _ in 0..60 {
            let r = s.solve(&mut p, &[0.0, 0.0]);
            costs.push(r.cost);
            if r.expected_reduction > 0.0 {
                ratios.push(r.actual_reduction / r.expected_reduction);
            }
            if r.status == IlqgStatus::Converged && r.actual_reduction < 1e-9 {
                break;
            }
        }
        for w in costs.windows(2) {
            assert!(w[1] <= w[0] + 1e-12, "cost rose: {costs:?}");
        }
        // The lift needs the bound: it is used, and the cost falls far from the rest's.
        assert!(*costs.last().unwrap() < 0.75 * costs[0], "{costs:?}");
        assert!(s.us.iter().any(|u| (u[0].abs() - 0.52).abs() < 1e-12));
        let tail = &ratios[ratios.len().saturating_sub(3)..];
        assert!(
            tail.iter().all(|r| (r - 1.0).abs() < 0.1),
            "actual / expected near the optimum: {ratios:?}"
        );
    }
}
