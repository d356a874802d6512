//! One control step: the QP's vectors from the measurement and the reference preview, the
//! warm start, the solve, the export; and the joint-stiffness signal.

use super::*;
use crate::control::mpc_cost::{integrator_increment, CostKind, RowTarget};
use crate::control::{Controller, Measurement, SolveStats};
use crate::plant::Plant;
use crate::reference::Reference;
use crate::solve::qp::active_set::{ActiveSetQp, ActiveSetSettings};
use crate::solve::qp::{residuals, QpSettings, QpSolver, QpStatus, INF};
use nalgebra::{DMatrix, DVector};

/// The stiffness of a plant's first joint, K = −∂τ/∂θ of its actuator torque at (x, u) (exact,
/// by dual numbers): for the soft joint K_s(θ) of eq. (3.15) plus the pneumatic spring's
/// pressure-borne part (eq. 4.7), which is what P_S moves in section 4.3.
pub fn joint_stiffness(plant: &dyn Plant, x: &[f64], u: &[f64]) -> f64 {
    use num_dual::Dual2_64;
    let info = plant.info();
    let pos = info.joints[0].pos;
    let mut xd: Vec<Dual2_64> = x.iter().map(|&v| Dual2_64::from(v)).collect();
    xd[pos].v1 = 1.0;
    let ud: Vec<Dual2_64> = u.iter().map(|&v| Dual2_64::from(v)).collect();
    let mut tau = vec![Dual2_64::from(0.0); info.torques.len()];
    plant.torques_dual2(&xd, &ud, &mut tau);
    -tau[0].v1
}

impl MpcLinear {
    /// The linear MPC behind a controller, if it is one (for its QP export).
    pub fn of(c: &dyn Controller) -> Option<&MpcLinear> {
        c.as_any()?.downcast_ref::<MpcLinear>()
    }

    pub(super) fn nz(&self) -> usize {
        self.d.layout.nz()
    }

    pub(super) fn backend(p: &MpcLinearParams, d: &Design) -> Result<Backend, String> {
        let (nz, mrows) = (d.h.nrows(), d.am.nrows());
        let (q0, l0, u0) = (
            DVector::zeros(nz),
            DVector::from_element(mrows, -INF),
            DVector::from_element(mrows, INF),
        );
        match p.solver {
            QpMethod::ActiveSet => {
                let s = ActiveSetSettings {
                    max_iter: p.max_iter,
                    ..Default::default()
                };
                ActiveSetQp::new(d.h.clone(), q0, d.am.clone(), l0, u0, s)
                    .map(|s| Backend::ActiveSet(Box::new(s)))
            }
            QpMethod::Admm => {
                let s = QpSettings {
                    eps_abs: p.eps,
                    eps_rel: p.eps,
                    max_iter: p.max_iter,
                    ..Default::default()
                };
                QpSolver::new(d.h.clone(), q0, d.am.clone(), l0, u0, s)
                    .map(|s| Backend::Admm(Box::new(s)))
            }
        }
    }

    /// q, l, u of this step's QP for the current design (a handful of matrix–vector
    /// products with matrices fixed by the design), row by row as the layout places them.
    pub(super) fn vectors(
        &mut self,
        m: &Measurement,
        refs: &dyn Reference,
        period: f64,
    ) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
        let (n, nu, ny) = (self.n, self.nu, self.ny);
        let d = &self.d;
        let lay = &d.layout;
        let nc = lay.nc;
        let dx0 = DVector::from_column_slice(m.x) - &d.x_lin;
        let cost = &self.cost;
        let thesis = cost.kind == CostKind::Thesis;
        // References at stages 0..=N (shifted by the integral action), as offsets from ȳ:
        // previewed for the tracking cost, held at the present one for the thesis's.
        let mut roff = DVector::zeros((n + 1) * ny);
        for k in 0..=n {
            if k == 0 || !thesis {
                refs.sample(m.t + k as f64 * period, &mut self.r);
            }
            for o in 0..ny {
                roff[k * ny + o] = self.r.y[o] + self.integ[o] - d.y_lin[o];
            }
        }
        if thesis {
            // Eq. (4.3) at the present goal (the loop's only sample, k = 0) and P_S, held over
            // the horizon.
            let p_s = self.p.p_s
                + self.p.p_s_amplitude
                    * crate::math::sin(2.0 * std::f64::consts::PI * self.p.p_s_frequency * m.t);
            cost.pressure_targets(&self.r.y, p_s, self.p.p_m, &mut self.pt);
            self.p_s_now = p_s;
        }
        // Free response of the cost rows (offsets from z̄) at stages 1..=N, and its weighted
        // distance from the rows' targets.
        let zr = d.zr;
        let zfree = &d.cphi * &dx0 + &d.cdrift;
        let mut e = zfree.clone();
        for k in 0..n {
            for (i, t) in cost.targets.iter().enumerate() {
                let target = match *t {
                    RowTarget::Output(o) => roff[(k + 1) * ny + o] + d.y_lin[o],
                    RowTarget::Zero => 0.0,
                    RowTarget::Pressure(j) => self.pt[j],
                };
                let row = k * zr + i;
                e[row] = cost.wz[i] * (e[row] - (target - d.z_lin[i]));
            }
        }
        let nz = lay.nz();
        let mut q = DVector::zeros(nz);
        {
            let mut qu = q.rows_mut(0, nc * nu);
            qu.gemv(2.0, &d.cgt, &e, 0.0);
            // Every stage's input is pulled towards its target (the steady input holding the
            // reference, or a pressure target), through its move.
            for k in 0..n {
                let us = &d.tu * roff.rows(k * ny, ny) + &d.su;
                let mv = lay.move_of(k);
                for j in 0..nu {
                    let target = if cost.u_pressure[j] {
                        self.pt[j] - d.u_lin[j]
                    } else {
                        us[j]
                    };
                    qu[mv * nu + j] -= 2.0 * cost.wu[j] * target;
                }
            }
            let du_prev = &self.u_prev - &d.u_lin;
            qu.rows_mut(0, nu).axpy(-2.0 * cost.rate, &du_prev, 1.0);
            if cost.terminal {
                // Terminal: 2 Γ_Nᵀ P (Φ_N δx₀ + D_N − δx_s).
                let xs = &d.tx * roff.rows(n * ny, ny) + &d.sx;
                qu.gemv(2.0, &d.gnpf_phi, &dx0, 1.0);
                qu.gemv(2.0, &d.gnpf, &(&d.dn - xs), 1.0);
            }
        }
        q[lay.slack()] = if lay.outputs { self.p.soft_weight } else { 0.0 };

        let mrows = lay.rows();
        let (mut l, mut u) = (
            DVector::from_element(mrows, -INF),
            DVector::from_element(mrows, INF),
        );
        for i in 0..nc {
            for j in 0..nu {
                let row = lay.input_row(i, j);
                l[row] = self.lo[j] - d.u_lin[j];
                u[row] = self.hi[j] - d.u_lin[j];
            }
            for (r, &j) in lay.rated.iter().enumerate() {
                // Row: δu_i − δu_{i−1}; for the first move the previous input is a constant.
                let row = lay.rate_row(i, r);
                let off = if i == 0 {
                    self.u_prev[j] - d.u_lin[j]
                } else {
                    0.0
                };
                l[row] = -self.slew[j] + off;
                u[row] = self.slew[j] + off;
            }
        }
        if lay.outputs {
            for k in 0..n {
                for o in 0..ny {
                    // y = ȳ + y_free + CΓU: C Γ_k U − ε ≤ y_max − y_free, … + ε ≥ −y_max − y_free;
                    // an output without a bound keeps both rows open.
                    if self.y_max[o] > 0.0 {
                        let yf = d.y_lin[o] + zfree[k * zr + o];
                        let (up, lo) = lay.output_rows(k, o);
                        u[up] = self.y_max[o] - yf;
                        l[lo] = -self.y_max[o] - yf;
                    }
                }
            }
            l[lay.slack_row()] = 0.0; // ε ≥ 0
        } else {
            l[lay.slack_row()] = 0.0;
            u[lay.slack_row()] = 0.0;
        }
        (q, l, u)
    }

    /// The QP the controller solved at its last step, in the export form.
    pub fn export(&self) -> Option<QpExport> {
        let (q, l, u, res) = self.last.as_ref()?;
        let (prim_res, dual_res) = residuals(&self.d.h, q, &self.d.am, l, u, &res.x, &res.y);
        let rows = |m: &DMatrix<f64>| {
            (0..m.nrows())
                .map(|i| m.row(i).iter().copied().collect())
                .collect()
        };
        Some(QpExport {
            p: rows(&self.d.h),
            q: q.iter().copied().collect(),
            a: rows(&self.d.am),
            l: l.iter().map(|v| v.max(-INF)).collect(),
            u: u.iter().map(|v| v.min(INF)).collect(),
            x: res.x.iter().copied().collect(),
            objective: res.objective,
            iterations: res.iterations,
            status: res.status,
            prim_res,
            dual_res,
        })
    }

    /// The multipliers moved one stage earlier within each block of rows (inputs, rates,
    /// outputs), the last stage repeated: the active set the next step most likely has.
    pub(super) fn shift_duals(&self, y: &DVector<f64>) -> DVector<f64> {
        let mut out = y.clone();
        for (start, stride, stages) in self.d.layout.blocks() {
            for k in 0..stages.saturating_sub(1) {
                for j in 0..stride {
                    out[start + k * stride + j] = y[start + (k + 1) * stride + j];
                }
            }
        }
        out
    }
}

impl MpcLinear {
    /// One step on the model's own states.
    pub(super) fn compute_on(
        &mut self,
        m: &Measurement,
        r: &dyn Reference,
        u: &mut [f64],
    ) -> SolveStats {
        let period = self.period_s;
        let nu = self.nu;
        if self.p.relinearize {
            // Paper 5's successive linearisation: about the measured state and (by default)
            // the input that holds the current reference, as the operating point's design
            // estimates it. A design that fails here (singular target equations, a Hessian
            // that rounding made indefinite) keeps the previous one.
            let u_lin = match self.p.relin_input {
                RelinInput::Last => self.u_prev.as_slice().to_vec(),
                RelinInput::Target => {
                    // u_s = u_op + tu (r − y_op) + su of the operating point's design.
                    r.sample(m.t, &mut self.r);
                    let op = &self.op;
                    let rho =
                        DVector::from_fn(self.ny, |o, _| self.r.y[o] + self.integ[o] - op.y_lin[o]);
                    let us = &op.u_lin + &op.tu * rho + &op.su;
                    (0..nu)
                        .map(|j| us[j].clamp(self.lo[j], self.hi[j]))
                        .collect()
                }
            };
            let op = Some(&self.op);
            if let Ok(d) = Design::new(
                self.model.as_ref(),
                &self.p,
                &self.op.layout,
                &self.cost,
                period,
                m.x,
                &u_lin,
                op,
            ) {
                if let Ok(b) = Self::backend(&self.p, &d) {
                    self.d = d;
                    self.solver = b;
                }
            }
        }
        let (q, l, uu) = self.vectors(m, r, period);
        if self.solver.update(&q, &l, &uu).is_err() {
            u.fill(f64::NAN);
            return SolveStats {
                iterations: 0,
                unsolved: true,
                work: 0.0,
            };
        }
        let nc = self.d.layout.nc;
        if let Some((xa, y)) = &self.warm {
            let mut x = xa.clone();
            for k in 0..nc {
                for j in 0..nu {
                    x[k * nu + j] -= self.d.u_lin[j];
                }
            }
            self.solver.warm_start(&x, y);
        }
        let res = self.solver.solve();
        // Apply the first move of a solved QP only. An unsolved one (iteration limit,
        // infeasible, numerical failure) holds the last command — a move the solver did not
        // finish could violate the constraints — and the step is marked (`held`, and
        // `unsolved` in the trace and the metrics).
        self.held = res.status != QpStatus::Solved;
        self.clamped = 0.0;
        if !self.held {
            // The QP meets its constraints to the solver tolerance; the applied move meets
            // the hard ones (input and rate bounds) exactly.
            for j in 0..nu {
                let raw = self.d.u_lin[j] + res.x[j];
                let mut v = raw;
                if self.slew[j] > 0.0 {
                    v = v.clamp(self.u_prev[j] - self.slew[j], self.u_prev[j] + self.slew[j]);
                }
                u[j] = v.clamp(self.lo[j], self.hi[j]);
                self.clamped = self.clamped.max((u[j] - raw).abs());
            }
            // Shift by one move (in absolute inputs) for the next warm start.
            let mut xs = res.x.clone();
            for k in 0..nc {
                for j in 0..nu {
                    let src = (k + 1).min(nc - 1) * nu + j;
                    xs[k * nu + j] = res.x[src] + self.d.u_lin[j];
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
                    let e = self.r.y[o] - m.y[o];
                    self.integ[o] += integrator_increment(e, period, self.p.ki, self.p.kes);
                }
            }
        }
        let it = res.iterations as u32;
        self.last = Some((q, l, uu, res));
        SolveStats {
            iterations: it.max(1),
            unsolved: self.held,
            work: 0.0,
        }
    }
}
