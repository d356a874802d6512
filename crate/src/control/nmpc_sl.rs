//! Nonlinear MPC by successive linearisation ("MPC-NSL") — paper 5, eqs. (6)–(7).
//!
//! At every sample k the controller's model is linearised about the measured state x_k and
//! the input in force u_{k−1} (Taylor, eq. 6: ẋ ≈ f(x̄, ū) + A_c (x − x̄) + B_c (u − ū); the
//! Coulomb corner is smoothed as in [`super::linearization_at`]), discretised by zero-order
//! hold over the prediction step, and the outputs are predicted over N_p steps with a control
//! horizon N_u ≤ N_p: the decision variables are the increments ΔU = (Δu_0 … Δu_{N_u−1}),
//! the input at prediction step j is u_{k−1} + Σ_{i ≤ min(j, N_u−1)} Δu_i, held after N_u.
//! With δx_0 = 0 (the linearisation point is the measured state) the outputs are
//! Y = Y_free + G ΔU, where Y_free is the drift's response f(x̄, ū) held over the horizon and
//! G's block (j, i) is C E_{j−i}, E_m = Σ_{l<m} A^l B the step response (zero for j ≤ i).
//!
//! Cost, eq. (7): Σ_{j=1..N_p} ‖q^d_{k+j} − q_{k+j}‖²_Ψ + Σ_{i<N_u} ‖Δu_i‖²_λ (Ψ, λ diagonal,
//! one weight per output / input; the reference is previewed over the horizon), so the QP is
//! ½ΔUᵀHΔU + gᵀΔU with H = 2(GᵀΨG + Λ), g = −2GᵀΨ(R − Y_free). Constraints, each switchable
//! and set per input or output: |Δu_i| ≤ ΔU_max, U_min ≤ u_{k−1} + JΔU ≤ U_max at every move
//! (J the cumulative sum; the held tail repeats the last), and q_min ≤ q_{k+j} ≤ q_max at every
//! predicted step. Solved by the crate's dual active-set QP (ADMM as the option).
//!
//! Output bounds can make the QP infeasible (the arm already moving towards a bound faster
//! than the input limits can stop it). Then the step is solved again with the output bounds
//! made soft — one slack ε ≥ 0 priced linearly and quadratically — and the trace's
//! `soft_fallback` signal is 1 for that step. If even that fails (or the solver stops at its
//! iteration limit) the input in force is held and `held` is 1: a command the QP did not
//! solve for is never applied.
//!
//! The paper states neither its sampling period nor N_p, N_u, Ψ, λ or ΔU_max ("the
//! controller parameters were tuned to achieve the goal"); the defaults are ours, chosen on
//! this model (see each field).

use super::{per_item, ControlContext, Controller, Measurement, SolveStats};
use crate::control::mpc_linear::{QpExport, QpMethod};
use crate::params::{ConfigError, Params};
use crate::plant::Plant;
use crate::reference::{RefSample, Reference};
use crate::solve::discretize::zoh;
use crate::solve::qp::active_set::{ActiveSetQp, ActiveSetSettings};
use crate::solve::qp::{residuals, QpResult, QpSettings, QpSolver, QpStatus, INF};
use nalgebra::{DMatrix, DVector};

crate::params! {
    /// MPC-NSL settings (paper 5 gives none of the numbers).
    pub struct NmpcSlParams {
        /// Prediction horizon N_p (steps of `step`).
        np: usize = 20, "steps", [1, 400];
        /// Control horizon N_u ≤ N_p: moves after it are held.
        nu: usize = 5, "moves", [1, 400];
        /// Prediction step; 0 = the control period. Longer steps see further ahead with the
        /// same N_p; the first move is applied for one control period and the problem solved
        /// again (the plan's later moves are then re-decided).
        step: f64 = 0.01, "s", [0.0, 10.0];
        /// Output weight Ψ per output (one value = all).
        psi: Vec<f64> = vec![1.0e4], "1/rad²", [0.0, 1e12];
        /// Increment weight λ per input (one value = all).
        lambda: Vec<f64> = vec![1.0e-3], "1/input²", [1e-12, 1e12];
        /// Bound |Δu| ≤ ΔU_max per input and move (0 = none).
        du_max: Vec<f64> = vec![0.0], "input/move", [0.0, 1e9];
        /// Keep the inputs within the plant's limits as constraints (eq. 7's second row).
        u_bounds: bool = true, "", [0, 0];
        /// Keep the predicted outputs within [q_min, q_max] (eq. 7's third row).
        q_bounds: bool = false, "", [0, 0];
        /// Lower output bound q_min per output (one value = all).
        q_min: Vec<f64> = vec![-3.0], "rad", [-100.0, 100.0];
        /// Upper output bound q_max per output (one value = all).
        q_max: Vec<f64> = vec![3.0], "rad", [-100.0, 100.0];
        /// Price of the slack of the soft fallback (linear and quadratic).
        soft_weight: f64 = 1e6, "", [1e-6, 1e12];
        /// Joint rate for linearising friction (see design_linearization).
        friction_rate: f64 = 0.5, "rad/s", [0.0, 100.0];
        /// QP solver.
        solver: QpMethod = QpMethod::ActiveSet, "", [0, 0];
        /// Most solver iterations per solve: working-set changes of the active set (a few per
        /// step here), or ADMM steps (which need ~10⁴ on the near-parallel output-bound rows).
        max_iter: usize = 2000, "", [1, 1000000];
    }
}

/// One step's QP (kept for `export-qp` and the signals).
pub(crate) struct Solved {
    p: DMatrix<f64>,
    q: DVector<f64>,
    a: DMatrix<f64>,
    l: DVector<f64>,
    u: DVector<f64>,
    pub(crate) res: QpResult,
}

pub struct NmpcSl {
    pub(crate) p: NmpcSlParams,
    pub(crate) model: Box<dyn Plant>,
    nx: usize,
    nin: usize,
    ny: usize,
    np: usize,
    nc: usize,
    pub(crate) step: f64,
    lo: Vec<f64>,
    hi: Vec<f64>,
    psi: Vec<f64>,
    lambda: Vec<f64>,
    du_max: Vec<f64>,
    q_min: Vec<f64>,
    q_max: Vec<f64>,
    u_prev: DVector<f64>,
    r: RefSample,
    pub(crate) last: Option<Solved>,
    soft: bool,
    pub(crate) held: bool,
    /// How far the QP's own first move lay outside the input limits (rounding only).
    excess: f64,
}

/// Solve one step's QP, keeping it (in the export form's pieces) with its solution.
fn solve_qp(
    method: QpMethod,
    max_iter: usize,
    p: DMatrix<f64>,
    q: DVector<f64>,
    a: DMatrix<f64>,
    l: DVector<f64>,
    u: DVector<f64>,
) -> Result<Solved, String> {
    let res = match method {
        QpMethod::ActiveSet => {
            let s = ActiveSetSettings {
                max_iter,
                ..Default::default()
            };
            ActiveSetQp::new(p.clone(), q.clone(), a.clone(), l.clone(), u.clone(), s)?.solve()
        }
        QpMethod::Admm => {
            let s = QpSettings {
                eps_abs: 1e-6,
                eps_rel: 1e-6,
                max_iter,
                ..Default::default()
            };
            QpSolver::new(p.clone(), q.clone(), a.clone(), l.clone(), u.clone(), s)?.solve()
        }
    };
    Ok(Solved { p, q, a, l, u, res })
}

impl NmpcSl {
    /// The prediction at the measurement: (Y_free, G), outputs as absolute values. The
    /// recursions run on plain slices (the state is a handful of numbers; allocating a matrix
    /// per stage cost more than the arithmetic).
    pub(crate) fn predict(&self, x: &[f64], u: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
        let (nx, nin, ny, np, nc) = (self.nx, self.nin, self.ny, self.np, self.nc);
        let model = self.model.as_ref();
        let info = model.info();
        let (ac, bc) = super::linearization_at(model, x, u, self.p.friction_rate);
        let mut fbar = vec![0.0; nx];
        model.f(x, u, &vec![0.0; info.nd()], &mut fbar);
        // ZOH of the affine model: the drift f(x̄, ū) is one more input, held at 1.
        let mut baug = DMatrix::zeros(nx, nin + 1);
        baug.columns_mut(0, nin).copy_from(&bc);
        baug.set_column(nin, &DVector::from_vec(fbar));
        let (a, bd) = zoh(&ac, &baug, self.step);
        let outs = &info.output_states;
        let mut yfree = DVector::zeros(np * ny);
        // Free response xf_j = A xf_{j−1} + d, and the step responses E_j = A E_{j−1} + B
        // (column-major nx × nin), both from zero; C picks the output states.
        let (mut xf, mut xn) = (vec![0.0; nx], vec![0.0; nx]);
        let (mut e, mut en) = (vec![0.0; nx * nin], vec![0.0; nx * nin]);
        let mut ce = vec![0.0; np * ny * nin]; // C E_j, stage-major, then output, then input
        for j in 0..np {
            for r in 0..nx {
                let mut s = bd[(r, nin)];
                for c in 0..nx {
                    s += a[(r, c)] * xf[c];
                }
                xn[r] = s;
                for k in 0..nin {
                    let mut s = bd[(r, k)];
                    for c in 0..nx {
                        s += a[(r, c)] * e[k * nx + c];
                    }
                    en[k * nx + r] = s;
                }
            }
            std::mem::swap(&mut xf, &mut xn);
            std::mem::swap(&mut e, &mut en);
            for (o, &st) in outs.iter().enumerate() {
                yfree[j * ny + o] = x[st] + xf[st];
                for k in 0..nin {
                    ce[(j * ny + o) * nin + k] = e[k * nx + st];
                }
            }
        }
        // G block (j, i) = C E_{j−i} for stage j (1-based) after move i.
        let mut g = DMatrix::zeros(np * ny, nc * nin);
        for j in 1..=np {
            for i in 0..nc.min(j) {
                let m = j - i - 1;
                for o in 0..ny {
                    for k in 0..nin {
                        g[((j - 1) * ny + o, i * nin + k)] = ce[(m * ny + o) * nin + k];
                    }
                }
            }
        }
        (yfree, g)
    }

    /// Constraint rows [ΔU bounds; input bounds; output bounds] with their bounds; with
    /// `slack` the output rows are split into upper and lower rows that the last variable ε
    /// relaxes, plus ε ≥ 0.
    fn constraints(
        &self,
        g: &DMatrix<f64>,
        yfree: &DVector<f64>,
        slack: bool,
    ) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
        let (nin, ny, np, nc) = (self.nin, self.ny, self.np, self.nc);
        let nz = nc * nin + slack as usize;
        let n_du = nc * self.du_max.iter().filter(|&&d| d > 0.0).count();
        let n_u = if self.p.u_bounds { nc * nin } else { 0 };
        let n_q = if self.p.q_bounds { np * ny } else { 0 };
        let m = (n_du + n_u + if slack { 2 * n_q + 1 } else { n_q }).max(1);
        let mut am = DMatrix::zeros(m, nz);
        let (mut l, mut u) = (
            DVector::from_element(m, -INF),
            DVector::from_element(m, INF),
        );
        let mut row = 0;
        for i in 0..nc {
            for j in 0..nin {
                if self.du_max[j] > 0.0 {
                    am[(row, i * nin + j)] = 1.0;
                    (l[row], u[row]) = (-self.du_max[j], self.du_max[j]);
                    row += 1;
                }
            }
        }
        if self.p.u_bounds {
            for i in 0..nc {
                for j in 0..nin {
                    for mv in 0..=i {
                        am[(row, mv * nin + j)] = 1.0;
                    }
                    (l[row], u[row]) = (self.lo[j] - self.u_prev[j], self.hi[j] - self.u_prev[j]);
                    row += 1;
                }
            }
        }
        if self.p.q_bounds {
            for k in 0..np {
                for o in 0..ny {
                    let r = k * ny + o;
                    let (lo, hi) = (self.q_min[o] - yfree[r], self.q_max[o] - yfree[r]);
                    let copies = if slack { 2 } else { 1 };
                    for c in 0..nc * nin {
                        for s in 0..copies {
                            am[(row + s, c)] = g[(r, c)];
                        }
                    }
                    if slack {
                        am[(row, nz - 1)] = -1.0;
                        u[row] = hi;
                        am[(row + 1, nz - 1)] = 1.0;
                        l[row + 1] = lo;
                    } else {
                        (l[row], u[row]) = (lo, hi);
                    }
                    row += copies;
                }
            }
        }
        if slack {
            am[(row, nz - 1)] = 1.0;
            l[row] = 0.0;
        }
        (am, l, u)
    }

    /// The QP the controller solved at its last step, in the export form.
    pub fn export(&self) -> Option<QpExport> {
        let s = self.last.as_ref()?;
        let (prim_res, dual_res) = residuals(&s.p, &s.q, &s.a, &s.l, &s.u, &s.res.x, &s.res.y);
        let rows = |m: &DMatrix<f64>| {
            (0..m.nrows())
                .map(|i| m.row(i).iter().copied().collect())
                .collect()
        };
        Some(QpExport {
            p: rows(&s.p),
            q: s.q.iter().copied().collect(),
            a: rows(&s.a),
            l: s.l.iter().map(|v| v.max(-INF)).collect(),
            u: s.u.iter().map(|v| v.min(INF)).collect(),
            x: s.res.x.iter().copied().collect(),
            objective: s.res.objective,
            iterations: s.res.iterations,
            status: s.res.status,
            prim_res,
            dual_res,
        })
    }
}

impl Controller for NmpcSl {
    fn reset(&mut self, _x0: &[f64], u0: &[f64]) {
        self.u_prev = DVector::from_column_slice(u0);
        self.last = None;
        self.soft = false;
        self.held = false;
        self.excess = 0.0;
    }

    fn compute(&mut self, m: &Measurement, refs: &dyn Reference, u: &mut [f64]) -> SolveStats {
        let (nin, ny, np, nc) = (self.nin, self.ny, self.np, self.nc);
        let (yfree, g) = self.predict(m.x, self.u_prev.as_slice());
        // Weighted tracking: e = R − Y_free over the previewed reference.
        let mut e = DVector::zeros(np * ny);
        let mut wg = g.clone();
        for k in 0..np {
            refs.sample(m.t + (k + 1) as f64 * self.step, &mut self.r);
            for o in 0..ny {
                let r = k * ny + o;
                e[r] = self.psi[o] * (self.r.y[o] - yfree[r]);
                wg.row_mut(r).scale_mut(self.psi[o]);
            }
        }
        let nz0 = nc * nin;
        let mut h0 = g.transpose() * &wg;
        for i in 0..nc {
            for j in 0..nin {
                h0[(i * nin + j, i * nin + j)] += self.lambda[j];
            }
        }
        let h0 = (&h0 + h0.transpose()) * 1.0; // 2·(GᵀΨG + Λ), exactly symmetric
        let q0 = g.transpose() * &e * -2.0;
        let solve = |slack: bool, me: &Self| -> Result<Solved, String> {
            let nz = nz0 + slack as usize;
            let mut p = DMatrix::zeros(nz, nz);
            p.view_mut((0, 0), (nz0, nz0)).copy_from(&h0);
            let mut q = DVector::zeros(nz);
            q.rows_mut(0, nz0).copy_from(&q0);
            if slack {
                p[(nz - 1, nz - 1)] = 2.0 * me.p.soft_weight;
                q[nz - 1] = me.p.soft_weight;
            }
            let (a, l, uu) = me.constraints(&g, &yfree, slack);
            solve_qp(me.p.solver, me.p.max_iter, p, q, a, l, uu)
        };
        let mut s = solve(false, self);
        self.soft = false;
        if self.p.q_bounds && matches!(&s, Ok(x) if x.res.status == QpStatus::PrimalInfeasible) {
            s = solve(true, self);
            self.soft = true;
        }
        let iterations;
        match s {
            Ok(sol) if sol.res.status == QpStatus::Solved => {
                self.excess = 0.0;
                for j in 0..nin {
                    let v = self.u_prev[j] + sol.res.x[j];
                    // The QP meets its bounds to rounding; the command meets them exactly.
                    if self.p.u_bounds {
                        self.excess = self.excess.max(v - self.hi[j]).max(self.lo[j] - v);
                        u[j] = v.clamp(self.lo[j], self.hi[j]);
                    } else {
                        u[j] = v;
                    }
                }
                self.held = false;
                iterations = sol.res.iterations;
                self.last = Some(sol);
            }
            other => {
                // Not solved (infeasible even soft, or stopped at the iteration limit): hold.
                u.copy_from_slice(self.u_prev.as_slice());
                self.held = true;
                iterations = other.as_ref().map_or(0, |s| s.res.iterations);
                self.last = other.ok();
            }
        }
        self.u_prev.copy_from_slice(u);
        SolveStats {
            iterations: (iterations as u32).max(1),
            unsolved: self.held,
            work: 0.0,
        }
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut j = self.p.to_json();
        j.insert("step".into(), self.step.into());
        j.insert("decision_variables".into(), (self.nc * self.nin).into());
        j
    }

    fn as_any(&self) -> Option<&dyn std::any::Any> {
        Some(self)
    }

    /// `qp_objective` (½zᵀPz + qᵀz at the optimum), `active_constraints` (rows with a
    /// non-zero multiplier), `soft_fallback` (1: the output bounds were infeasible and made
    /// soft), `held` (1: no solution, the input in force kept), `bound_excess` (how far the
    /// QP's own first move lay outside the input limits before the command was clamped to
    /// them: rounding, or a bug).
    fn signal_names(&self) -> Vec<&'static str> {
        vec![
            "qp_objective",
            "active_constraints",
            "soft_fallback",
            "held",
            "bound_excess",
        ]
    }

    fn signals(&self, out: &mut [f64]) {
        if let Some(s) = &self.last {
            out[0] = s.res.objective;
            out[1] = s.res.y.iter().filter(|y| y.abs() > 1e-9).count() as f64;
        }
        out[2] = self.soft as u8 as f64;
        out[3] = self.held as u8 as f64;
        out[4] = self.excess;
    }

    // The exports serve the CLI only (keeps them out of the page's wasm).
    #[cfg(not(target_arch = "wasm32"))]
    fn qp_exporter(&self) -> Option<&dyn super::QpExporter> {
        Some(self)
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl super::QpExporter for NmpcSl {
    fn qp_export(&self) -> Option<QpExport> {
        self.export()
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = NmpcSlParams::from_overrides("controller", o)?;
    if p.nu > p.np {
        return Err(ConfigError::new(
            "controller.nu",
            format!(
                "the control horizon N_u = {} exceeds the prediction horizon N_p = {}",
                p.nu, p.np
            ),
        ));
    }
    let info = ctx.model.info().clone();
    let (nx, nin, ny) = (info.nx(), info.nu(), info.ny());
    let psi = per_item("controller.psi", &p.psi, ny, "output")?;
    let lambda = per_item("controller.lambda", &p.lambda, nin, "input")?;
    let du_max = per_item("controller.du_max", &p.du_max, nin, "input")?;
    let q_min = per_item("controller.q_min", &p.q_min, ny, "output")?;
    let q_max = per_item("controller.q_max", &p.q_max, ny, "output")?;
    if let Some(o) = (0..ny).find(|&o| q_min[o] >= q_max[o]) {
        return Err(ConfigError::new(
            "controller.q_max",
            format!("output {}: q_max must exceed q_min", o + 1),
        ));
    }
    let (lo, hi) = ctx.model.input_limits();
    let (lo, hi) = (lo.to_vec(), hi.to_vec());
    let (_, u_op) = ctx.model.operating_point();
    let step = if p.step > 0.0 { p.step } else { ctx.period };
    Ok(Box::new(NmpcSl {
        nx,
        nin,
        ny,
        np: p.np,
        nc: p.nu,
        step,
        lo,
        hi,
        psi,
        lambda,
        du_max,
        q_min,
        q_max,
        u_prev: DVector::from_vec(u_op),
        r: RefSample::new(ny),
        last: None,
        soft: false,
        held: false,
        excess: 0.0,
        model: ctx.model,
        p,
    }))
}
