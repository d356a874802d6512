//! Linear MPC about an operating point (every plant), condensed into one dense QP per step.
//!
//! Model: the nominal model's Jacobians at its operating point (friction at a moving rate,
//! see [`super::design_linearization`]), discretised by zero-order hold at the control
//! period, in deviations δx = x − x_op, δu = u − u_op: δx⁺ = A δx + B δu. Over the horizon
//! N, X = Φ δx₀ + Γ U with U = [δu₀ … δu_{N−1}].
//!
//! Cost (paper 4 eq. 4.1 in spirit: output error Q, input R, input rate S):
//! Σ_{k=1..N} q‖y_k − r_k‖² + Σ_{k=0..N−1} r‖u_k − u_s(r_k)‖² + s‖u_k − u_{k−1}‖² plus
//! ‖x_N − x_s(r_N)‖²_P, where (x_s, u_s) is the steady state that holds the reference
//! (as in [`super::lqr`]) and P solves the DARE, so the horizon's tail is priced as the LQR
//! would finish it. The reference is previewed over the horizon.
//!
//! Constraints: input bounds, input-rate bounds |u_k − u_{k−1}| ≤ Δu_max (paper 4's
//! |ΔP_D| ≤ ΔP_max, paper 5's ΔU), and output bounds |y_k| ≤ y_max made soft by one slack
//! ε ≥ 0 priced linearly and quadratically, so a disturbed state never makes the QP
//! infeasible. The QP's matrices are fixed, so the solver's factorisations are reused; q, l,
//! u change per step, and each solve is warm-started from the previous solution (and active
//! set) shifted by one stage. Solver: the dual active-set method of
//! [`crate::solve::qp_active_set`] by default, ADMM ([`crate::solve::qp`]) as the option.

use super::{ControlContext, Controller, Measurement, SolveStats};
use crate::params::{ConfigError, Params};
use crate::plant::output_matrix;
use crate::sim::{RefSample, Reference};
use crate::solve::qp::{QpResult, QpSettings, QpSolver, QpStatus, INF};
use crate::solve::qp_active_set::{ActiveSetQp, ActiveSetSettings};
use crate::solve::{discretize::zoh, riccati::dare};
use nalgebra::{DMatrix, DVector};

crate::choice! {
    /// The QP solver behind the MPC (`cargo bench --bench mpc` prints both on paper 4's problem).
    pub enum QpMethod {
        /// Dual active set (Goldfarb–Idnani) on the fixed P and A, warm-started from the
        /// previous step's active set: exact, and fastest at these sizes.
        ActiveSet = "active-set",
        /// ADMM (OSQP-style) with polishing: the first-order alternative, for comparison.
        Admm = "admm",
    }
}

/// The two solvers behind one interface: only q, l, u change between steps.
enum Backend {
    ActiveSet(ActiveSetQp),
    Admm(QpSolver),
}

impl Backend {
    fn update(&mut self, q: &DVector<f64>, l: &DVector<f64>, u: &DVector<f64>) -> Result<(), String> {
        let v = (Some(q.clone()), Some(l.clone()), Some(u.clone()));
        match self {
            Backend::ActiveSet(s) => s.update_vectors(v.0, v.1, v.2),
            Backend::Admm(s) => s.update_vectors(v.0, v.1, v.2),
        }
    }

    fn warm_start(&mut self, x: &DVector<f64>, y: &DVector<f64>) {
        match self {
            Backend::ActiveSet(s) => s.warm_start(y),
            Backend::Admm(s) => s.warm_start(x, y),
        }
    }

    fn solve(&mut self) -> QpResult {
        match self {
            Backend::ActiveSet(s) => s.solve(),
            Backend::Admm(s) => s.solve(),
        }
    }
}

crate::params! {
    /// Linear MPC settings.
    pub struct MpcLinearParams {
        /// Prediction (and control) horizon N (paper 4: 20 at 300 Hz).
        horizon: usize = 20, "steps", [1, 200];
        /// Weight on output tracking error (paper 4's hand-tuned Q = 6.5).
        q: f64 = 6.5, "1/rad²", [0.0, 1e9];
        /// Weight on input deviation from the steady state (paper 4's R = 0.01).
        r: f64 = 0.01, "1/input²", [1e-12, 1e9];
        /// Weight on input rate (paper 4's S = 0.0005).
        s: f64 = 0.0005, "1/input²", [0.0, 1e9];
        /// Input-rate bound per control step (one value = all inputs; 0 = none).
        slew_max: Vec<f64> = vec![0.0], "input/step", [0.0, 1e9];
        /// Output bound |y| ≤ y_max (soft; 0 = none).
        y_max: f64 = 0.0, "rad", [0.0, 100.0];
        /// Price of violating the output bound (quadratic and linear in the slack).
        soft_weight: f64 = 1e4, "", [0.0, 1e12];
        /// Joint rate for linearising friction (see design_linearization).
        friction_rate: f64 = 0.5, "rad/s", [0.0, 100.0];
        /// QP solver.
        solver: QpMethod = QpMethod::ActiveSet, "", [0.0, 0.0];
        /// Most solver iterations per solve (ADMM steps, or active-set changes).
        max_iter: usize = 4000, "", [1, 1000000];
        /// ADMM tolerance (absolute and relative); the active set solves to rounding.
        eps: f64 = 1e-6, "", [1e-12, 1e-1];
        /// Integral action (paper 4 eq. 4.4–4.6 in spirit): the previewed reference is shifted
        /// by k_i ∫(r − y) dt, frozen while an input saturates (anti-windup). Removes the
        /// offset the linear model's mismatch leaves. 0 = off.
        ki: f64 = 0.0, "1/s", [0.0, 1e4];
    }
}

/// One step's QP in the CLI's export form (dense, ±1e20 for no bound) and its solution.
#[derive(Clone, Debug, serde::Serialize)]
pub struct QpExport {
    #[serde(rename = "P")]
    pub p: Vec<Vec<f64>>,
    pub q: Vec<f64>,
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    pub l: Vec<f64>,
    pub u: Vec<f64>,
    pub x: Vec<f64>,
    pub objective: f64,
    pub iterations: usize,
    pub status: QpStatus,
    pub prim_res: f64,
    pub dual_res: f64,
}

pub struct MpcLinear {
    p: MpcLinearParams,
    n: usize,
    nu: usize,
    ny: usize,
    x_op: DVector<f64>,
    u_op: DVector<f64>,
    y_op: DVector<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    slew: Vec<f64>,
    solver: Backend,
    /// Output-bound rows of A (2 per output per stage when y_max > 0).
    rows_out: usize,
    u_prev: DVector<f64>,
    warm: Option<(DVector<f64>, DVector<f64>)>,
    r: RefSample,
    last: Option<(
        DVector<f64>,
        DVector<f64>,
        DVector<f64>,
        QpResult,
    )>,
    h: DMatrix<f64>,
    a_mat: DMatrix<f64>,
    period_s: f64,
    /// Integral-action shift of the reference.
    integ: DVector<f64>,
    pre: Precomputed,
}

/// Products fixed by the model and weights, so each step is a few matrix–vector products.
struct Precomputed {
    /// [CΦ₁; …; CΦ_N] (N·ny × nx).
    cphi: DMatrix<f64>,
    /// [CΓ₁; …; CΓ_N]ᵀ (N·nu × N·ny).
    cgt: DMatrix<f64>,
    /// Γ_Nᵀ P and Γ_Nᵀ P Φ_N.
    gnpf: DMatrix<f64>,
    gnpf_phi: DMatrix<f64>,
    /// Steady-state target rows for δx and δu.
    tx: DMatrix<f64>,
    tu: DMatrix<f64>,
}

impl MpcLinear {
    fn nz(&self) -> usize {
        self.n * self.nu + 1
    }

    /// q, l, u of this step's QP, from matrices precomputed at build time (allocation-light:
    /// a handful of matrix–vector products per step).
    fn vectors(
        &mut self,
        m: &Measurement,
        refs: &dyn Reference,
        period: f64,
    ) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
        let (n, nu, ny) = (self.n, self.nu, self.ny);
        let pc = &self.pre;
        let dx0 = DVector::from_column_slice(m.x) - &self.x_op;
        // References at stages 0..=N (shifted by the integral action), as offsets from y_op.
        let mut roff = DVector::zeros((n + 1) * ny);
        for k in 0..=n {
            refs.sample(m.t + k as f64 * period, &mut self.r);
            for o in 0..ny {
                roff[k * ny + o] = self.r.y[o] + self.integ[o] - self.y_op[o];
            }
        }
        // Free response of the outputs (offsets from y_op) at stages 1..=N.
        let yfree = &pc.cphi * &dx0;
        let nz = self.nz();
        let mut q = DVector::zeros(nz);
        {
            let e = &yfree - roff.rows(ny, n * ny);
            let mut qu = q.rows_mut(0, n * nu);
            qu.gemv(2.0 * self.p.q, &pc.cgt, &e, 0.0);
            for k in 0..n {
                let us = &pc.tu * roff.rows(k * ny, ny);
                qu.rows_mut(k * nu, nu).axpy(-2.0 * self.p.r, &us, 1.0);
            }
            let du_prev = &self.u_prev - &self.u_op;
            qu.rows_mut(0, nu).axpy(-2.0 * self.p.s, &du_prev, 1.0);
            let xs = &pc.tx * roff.rows(n * ny, ny);
            qu.gemv(2.0, &pc.gnpf_phi, &dx0, 1.0);
            qu.gemv(-2.0, &pc.gnpf, &xs, 1.0);
        }
        q[nz - 1] = if self.rows_out > 0 {
            self.p.soft_weight
        } else {
            0.0
        };

        let mrows = self.a_mat.nrows();
        let (mut l, mut u) = (
            DVector::from_element(mrows, -INF),
            DVector::from_element(mrows, INF),
        );
        for k in 0..n {
            for j in 0..nu {
                l[k * nu + j] = self.lo[j] - self.u_op[j];
                u[k * nu + j] = self.hi[j] - self.u_op[j];
            }
        }
        let mut row = n * nu;
        for k in 0..n {
            for j in 0..nu {
                if self.slew[j] > 0.0 {
                    // Row: δu_k − δu_{k−1}; for k = 0 the previous move is a constant.
                    let off = if k == 0 {
                        self.u_prev[j] - self.u_op[j]
                    } else {
                        0.0
                    };
                    l[row] = -self.slew[j] + off;
                    u[row] = self.slew[j] + off;
                    row += 1;
                }
            }
        }
        if self.rows_out > 0 {
            for k in 0..n {
                for o in 0..ny {
                    // y = y_op + yfree + CΓU: C Γ_k U − ε ≤ y_max − y_free, … + ε ≥ −y_max − y_free.
                    let yf = self.y_op[o] + yfree[k * ny + o];
                    u[row] = self.p.y_max - yf;
                    l[row + 1] = -self.p.y_max - yf;
                    row += 2;
                }
            }
            l[row] = 0.0; // ε ≥ 0
        } else {
            l[row] = 0.0;
            u[row] = 0.0;
        }
        (q, l, u)
    }

    /// The QP the controller solved at its last step, in the export form.
    pub fn export(&self) -> Option<QpExport> {
        let (q, l, u, res) = self.last.as_ref()?;
        let rows = |m: &DMatrix<f64>| {
            (0..m.nrows())
                .map(|i| m.row(i).iter().copied().collect())
                .collect()
        };
        Some(QpExport {
            p: rows(&self.h),
            q: q.iter().copied().collect(),
            a: rows(&self.a_mat),
            l: l.iter().map(|v| v.max(-INF)).collect(),
            u: u.iter().map(|v| v.min(INF)).collect(),
            x: res.x.iter().copied().collect(),
            objective: res.objective,
            iterations: res.iterations,
            status: res.status,
            prim_res: res.prim_res,
            dual_res: res.dual_res,
        })
    }
}

impl Controller for MpcLinear {
    fn reset(&mut self, _x0: &[f64], u0: &[f64]) {
        self.warm = None;
        self.last = None;
        self.u_prev = DVector::from_column_slice(u0);
        self.integ.fill(0.0);
    }

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        let period = self.period();
        let (q, l, uu) = self.vectors(m, r, period);
        if self.solver.update(&q, &l, &uu).is_err() {
            u.fill(f64::NAN);
            return SolveStats { iterations: 0 };
        }
        if let Some((x, y)) = &self.warm {
            self.solver.warm_start(x, y);
        }
        let res = self.solver.solve();
        let (n, nu) = (self.n, self.nu);
        // Apply the first move (if the QP failed, hold the last command: the safest fallback).
        if matches!(res.status, QpStatus::Solved | QpStatus::IterationLimit) {
            // The QP meets its constraints to the solver tolerance; the applied move meets
            // the hard ones (input and rate bounds) exactly.
            for j in 0..nu {
                let mut v = self.u_op[j] + res.x[j];
                if self.slew[j] > 0.0 {
                    v = v.clamp(self.u_prev[j] - self.slew[j], self.u_prev[j] + self.slew[j]);
                }
                u[j] = v.clamp(self.lo[j], self.hi[j]);
            }
            // Shift by one stage for the next warm start.
            let mut xs = res.x.clone();
            for k in 0..n - 1 {
                for j in 0..nu {
                    xs[k * nu + j] = res.x[(k + 1) * nu + j];
                }
            }
            self.warm = Some((xs, self.shift_duals(&res.y)));
        } else {
            u.copy_from_slice(self.u_prev.as_slice());
            self.warm = None;
        }
        self.u_prev = DVector::from_column_slice(u);
        if self.p.ki > 0.0 {
            let saturated = (0..nu).any(|j| u[j] <= self.lo[j] + 1e-9 || u[j] >= self.hi[j] - 1e-9);
            if !saturated {
                r.sample(m.t, &mut self.r);
                for o in 0..self.ny {
                    self.integ[o] += period * self.p.ki * (self.r.y[o] - m.y[o]);
                }
            }
        }
        let it = res.iterations as u32;
        self.last = Some((q, l, uu, res));
        SolveStats {
            iterations: it.max(1),
        }
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut j = self.p.to_json();
        j.insert("decision_variables".into(), self.nz().into());
        j.insert("constraints".into(), self.a_mat.nrows().into());
        j
    }

    fn as_any(&self) -> Option<&dyn std::any::Any> {
        Some(self)
    }
}

impl MpcLinear {
    fn period(&self) -> f64 {
        self.period_s
    }

    /// The multipliers moved one stage earlier within each block of rows (inputs, rates,
    /// outputs), the last stage repeated: the active set the next step most likely has.
    fn shift_duals(&self, y: &DVector<f64>) -> DVector<f64> {
        let n = self.n;
        let rates = self.slew.iter().filter(|&&s| s > 0.0).count();
        let mut out = y.clone();
        let mut start = 0;
        for stride in [self.nu, rates, if self.rows_out > 0 { 2 * self.ny } else { 0 }] {
            for k in 0..n.saturating_sub(1) {
                for j in 0..stride {
                    out[start + k * stride + j] = y[start + (k + 1) * stride + j];
                }
            }
            start += n * stride;
        }
        out
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = MpcLinearParams::from_overrides("controller", o)?;
    let model = ctx.model.as_ref();
    let info = model.info();
    let (nx, nu, ny, n) = (info.nx(), info.nu(), info.ny(), p.horizon);
    let slew = super::per_item("controller.slew_max", &p.slew_max, nu, "input")?;
    let (x_op, u_op) = model.operating_point();
    let (ac, bc) = super::design_linearization(model, p.friction_rate);
    let (a, b) = zoh(&ac, &bc, ctx.period);
    let c = output_matrix(info);
    // Φ, Γ.
    let mut phi = DMatrix::zeros(n * nx, nx);
    let mut gamma = DMatrix::zeros(n * nx, n * nu);
    let mut ak = DMatrix::identity(nx, nx);
    let mut powers = Vec::with_capacity(n);
    for k in 0..n {
        powers.push(ak.clone()); // A^k
        ak = &a * &ak;
        phi.view_mut((k * nx, 0), (nx, nx)).copy_from(&ak); // A^{k+1}
    }
    for k in 0..n {
        for j in 0..=k {
            gamma
                .view_mut((k * nx, j * nu), (nx, nu))
                .copy_from(&(&powers[k - j] * &b));
        }
    }
    // Terminal weight from the DARE of the output-weighted problem.
    let qx = c.transpose() * &c * p.q + DMatrix::identity(nx, nx) * 1e-6;
    let rr = DMatrix::identity(nu, nu) * p.r;
    let pf = dare(&a, &b, &qx, &rr)
        .map_err(|e| ConfigError::new("controller", format!("terminal cost (DARE) failed: {e}")))?;
    // Steady-state target map, as in the LQR.
    let mut sys = DMatrix::zeros(nx + ny, nx + nu);
    sys.view_mut((0, 0), (nx, nx)).copy_from(&ac);
    sys.view_mut((0, nx), (nx, nu)).copy_from(&bc);
    sys.view_mut((nx, 0), (ny, nx)).copy_from(&c);
    let target = crate::solve::dense::pinv(&sys)
        .ok_or_else(|| {
            ConfigError::new("controller", "steady-state target equations are singular")
        })?
        .columns(nx, ny)
        .into_owned();
    // Hessian (½ zᵀ H z form, so H = 2 × the quadratic form).
    let nz = n * nu + 1;
    let mut h = DMatrix::zeros(nz, nz);
    {
        let mut hu = DMatrix::zeros(n * nu, n * nu);
        for k in 1..=n {
            let g = &c * gamma.rows((k - 1) * nx, nx);
            hu += g.transpose() * &g * p.q;
        }
        hu += DMatrix::identity(n * nu, n * nu) * p.r;
        // Rate: Σ_k ‖δu_k − δu_{k−1}‖² with δu_{−1} a constant (in q).
        for k in 0..n {
            for j in 0..nu {
                let i = k * nu + j;
                hu[(i, i)] += p.s;
                if k > 0 {
                    let im = (k - 1) * nu + j;
                    hu[(im, im)] += p.s;
                    hu[(i, im)] -= p.s;
                    hu[(im, i)] -= p.s;
                }
            }
        }
        let g_n = gamma.rows((n - 1) * nx, nx).into_owned();
        hu += g_n.transpose() * &pf * &g_n;
        h.view_mut((0, 0), (n * nu, n * nu)).copy_from(&(hu * 2.0));
    }
    let soft = p.y_max > 0.0;
    h[(nz - 1, nz - 1)] = if soft { 2.0 * p.soft_weight } else { 1.0 };
    // Constraint rows.
    let rows_rate = n * slew.iter().filter(|&&s| s > 0.0).count();
    let rows_out = if soft { 2 * n * ny } else { 0 };
    let mrows = n * nu + rows_rate + rows_out + 1;
    let mut am = DMatrix::zeros(mrows, nz);
    for i in 0..n * nu {
        am[(i, i)] = 1.0;
    }
    let mut row = n * nu;
    for k in 0..n {
        for j in 0..nu {
            if slew[j] > 0.0 {
                am[(row, k * nu + j)] = 1.0;
                if k > 0 {
                    am[(row, (k - 1) * nu + j)] = -1.0;
                }
                row += 1;
            }
        }
    }
    if soft {
        for k in 1..=n {
            let g = &c * gamma.rows((k - 1) * nx, nx);
            for o in 0..ny {
                for jj in 0..n * nu {
                    am[(row, jj)] = g[(o, jj)];
                    am[(row + 1, jj)] = g[(o, jj)];
                }
                am[(row, nz - 1)] = -1.0;
                am[(row + 1, nz - 1)] = 1.0;
                row += 2;
            }
        }
    }
    am[(row, nz - 1)] = 1.0;
    let (lo, hi) = model.input_limits();
    let settings = QpSettings {
        eps_abs: p.eps,
        eps_rel: p.eps,
        max_iter: p.max_iter,
        ..Default::default()
    };
    let (q0, l0, u0) = (
        DVector::zeros(nz),
        DVector::from_element(mrows, -INF),
        DVector::from_element(mrows, INF),
    );
    let solver = match p.solver {
        QpMethod::ActiveSet => {
            let s = ActiveSetSettings {
                max_iter: p.max_iter,
                ..Default::default()
            };
            ActiveSetQp::new(h.clone(), q0, am.clone(), l0, u0, s).map(Backend::ActiveSet)
        }
        QpMethod::Admm => QpSolver::new(h.clone(), q0, am.clone(), l0, u0, settings).map(Backend::Admm),
    }
    .map_err(|e| ConfigError::new("controller", format!("QP setup failed: {e}")))?;
    let mut y_op = vec![0.0; ny];
    model.output(&x_op, &mut y_op);
    let mut cphi = DMatrix::zeros(n * ny, nx);
    let mut cg = DMatrix::zeros(n * ny, n * nu);
    for k in 0..n {
        cphi.view_mut((k * ny, 0), (ny, nx))
            .copy_from(&(&c * phi.rows(k * nx, nx)));
        cg.view_mut((k * ny, 0), (ny, n * nu))
            .copy_from(&(&c * gamma.rows(k * nx, nx)));
    }
    let g_n = gamma.rows((n - 1) * nx, nx).into_owned();
    let gnpf = g_n.transpose() * &pf;
    let pre = Precomputed {
        gnpf_phi: &gnpf * phi.rows((n - 1) * nx, nx),
        gnpf,
        cphi,
        cgt: cg.transpose(),
        tx: target.rows(0, nx).into_owned(),
        tu: target.rows(nx, nu).into_owned(),
    };
    Ok(Box::new(MpcLinear {
        n,
        nu,
        ny,
        x_op: DVector::from_vec(x_op),
        u_op: DVector::from_vec(u_op.clone()),
        y_op: DVector::from_vec(y_op),
        lo: lo.to_vec(),
        hi: hi.to_vec(),
        slew,
        solver,
        rows_out,
        u_prev: DVector::from_vec(u_op),
        warm: None,
        r: RefSample::new(ny),
        last: None,
        h,
        a_mat: am,
        period_s: ctx.period,
        integ: DVector::zeros(ny),
        pre,
        p,
    }))
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::config::RunConfig;
    use crate::solve::qp::oracle;

    #[test]
    fn every_qp_of_a_run_matches_clarabel() {
        for solver in QpMethod::OPTIONS {
            qps_of_a_run_match_clarabel(solver);
        }
    }

    fn qps_of_a_run_match_clarabel(solver: &str) {
        // Soft joint with slew and (soft) angle bounds active during a 30° step.
        let cfg = RunConfig::new("soft-joint", "mpc-linear", "step")
            .with("controller.solver", solver)
            .with("controller.slew_max", "0.05")
            .with("controller.y_max", "0.6")
            .with("sim.duration", "0.3");
        let mut sim = cfg.build().unwrap();
        let mut checked = 0;
        while sim.step() {
            let mpc = sim
                .controller()
                .as_any()
                .unwrap()
                .downcast_ref::<MpcLinear>()
                .unwrap();
            let e = mpc.export().unwrap();
            let dm = |rows: &Vec<Vec<f64>>| {
                DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
            };
            let (p, a) = (dm(&e.p), dm(&e.a));
            let (q, l, u) = (
                DVector::from_vec(e.q.clone()),
                DVector::from_vec(e.l.clone()),
                DVector::from_vec(e.u.clone()),
            );
            let (ok, _, obj) = oracle::solve(&p, &q, &a, &l, &u);
            assert!(ok);
            assert_eq!(e.status, QpStatus::Solved);
            assert!(
                (e.objective - obj).abs() <= 1e-6 * obj.abs().max(1.0),
                "{solver}, step {checked}: {} vs {obj}",
                e.objective
            );
            let ax = &a * DVector::from_vec(e.x.clone());
            for i in 0..ax.len() {
                assert!(ax[i] >= l[i] - 1e-7 && ax[i] <= u[i] + 1e-7, "row {i}");
            }
            checked += 1;
        }
        assert!(checked >= 90);
    }
}
