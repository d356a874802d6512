//! `h2`: H2-optimal control with paper 2's performance weighting W_s (section 5) — the
//! comparator of the hybrid H∞ / SMC.
//!
//! Paper 2 prints W_s = diag(w1, w2, w3), one second-order filter per link angle (the
//! extraction lost the layout; the entries are)
//! w1 = 10 (51.123 s² + 94.763 s + 10)/(10 s² + 100 s + 10),
//! w2 = 39.14 (17.412 s² + 10 s + 10)/(53.782 s² + 55.429 s + 14.368),
//! w3 = 10 (53.8 s² + 100 s + 100)/(100 s² + 100 s + 73.998),
//! each a gain and three numerator and three denominator coefficients — the 21 numbers PSO
//! tuned (`ws1`, `ws2`, `ws3` = [k, a2, a1, a0, b2, b1, b0]). It does not give the rest of its
//! generalised plant; ours:
//!
//! - exogenous input w = the three link disturbance torques d (paper 2's test cases 3 and
//!   4 disturb the links), B1 = ∂f/∂d at the upright;
//! - performance output z = [W_s θ̃; w_u u]: the weighted angle errors and a control
//!   weight. H2 needs D12 = [0; w_u I] of full column rank (without a price on u the
//!   optimum is singular); the paper names none, so w_u = 1 /(N·m): one N·m costs what one
//!   radian of weighted error does, and W_s ≥ 5.4 at every frequency makes a radian of raw
//!   error cost at least 29× a N·m²;
//! - measured output y = the whole augmented state (C2 = I, D21 = 0, D22 = 0).
//!
//! **Formulation: state feedback on the augmented state.** The pendulum's six states are
//! measured (the playground gives every controller the full state, as paper 2's
//! controllers use it: its SMC law needs x) and the weights' six states live inside the
//! controller, so they are known exactly: the information is full and the H2 optimum is the
//! state feedback u = −K [x̃; x_w], K = R⁻¹B2ᵀX, X the stabilising solution of
//! AᵀX + XA − X B2 R⁻¹ B2ᵀ X + C1ᵀC1 = 0 (R = D12ᵀD12; C1ᵀD12 = 0 here). Output feedback
//! from θ alone would add a Kalman filter whose noise model the paper does not give, and
//! would make the comparison with the SMC (which uses the full state) unfair. The H2 norm
//! of the closed loop from w to z is √trace(B1ᵀ X B1) (paper 2 reports 6.102 for its own,
//! unstated, generalised plant).
//!
//! Realisation of each filter (controllable canonical form, with α = a/b2, β = b/b2):
//! ẋ_w = [[0, 1], [−β0, −β1]] x_w + [0; 1] θ̃_i,
//! z_i = k [α0 − α2β0, α1 − α2β1] x_w + k α2 θ̃_i. The filters are run in the controller by
//! their exact zero-order-hold discretisation at the control period, from rest.

use super::{matrix_json, ControlContext, Controller, Measurement, SolveStats, SteadyTarget};
use crate::jet::Jet;
use crate::params::{ConfigError, Params};
use crate::reference::Reference;
use crate::solve::care::{care_general, care_residual, spectral_abscissa};
use crate::solve::discretize::zoh;
use nalgebra::{DMatrix, DVector};
use serde_json::json;

crate::params! {
    /// H2 settings: paper 2's W_s and our control weight.
    pub struct H2Params {
        /// Filter on θ1: [k, a2, a1, a0, b2, b1, b0] of k (a2 s² + a1 s + a0)/(b2 s² + b1 s + b0)
        /// (paper 2, section 5).
        ws1: Vec<f64> = vec![10.0, 51.123, 94.763, 10.0, 10.0, 100.0, 10.0], "", [-1e6, 1e6];
        /// Filter on θ2 (paper 2, section 5).
        ws2: Vec<f64> = vec![39.14, 17.412, 10.0, 10.0, 53.782, 55.429, 14.368], "", [-1e6, 1e6];
        /// Filter on θ3 (paper 2, section 5).
        ws3: Vec<f64> = vec![10.0, 53.8, 100.0, 100.0, 100.0, 100.0, 73.998], "", [-1e6, 1e6];
        /// Control weight w_u in z = [W_s θ; w_u u] (not in the paper; see the module docs).
        w_u: f64 = 1.0, "1/(N·m)", [1e-9, 1e9];
    }
}

/// One weighting filter's state-space realisation.
#[derive(Clone, Debug)]
pub struct Filter {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: f64,
}

/// Realise k (a2 s² + a1 s + a0)/(b2 s² + b1 s + b0); errors name `field`.
pub fn filter(field: &str, w: &[f64]) -> Result<Filter, ConfigError> {
    crate::params::check_len(field, w, 7)?;
    let (k, a2, a1, a0, b2, b1, b0) = (w[0], w[1], w[2], w[3], w[4], w[5], w[6]);
    if b2 == 0.0 {
        return Err(ConfigError::new(
            field,
            "b2 (the s² coefficient of the denominator) must not be 0: the filter would be improper",
        ));
    }
    let (al, be) = ([a0 / b2, a1 / b2, a2 / b2], [b0 / b2, b1 / b2]);
    // Stable poles: s² + β1 s + β0 is Hurwitz iff β1 > 0 and β0 > 0.
    if !(be[0] > 0.0 && be[1] > 0.0) {
        return Err(ConfigError::new(
            field,
            format!(
                "the denominator {b2} s² + {b1} s + {b0} has a root in the closed right half-plane: a weight must be stable"
            ),
        ));
    }
    Ok(Filter {
        a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -be[0], -be[1]]),
        b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        c: DMatrix::from_row_slice(
            1,
            2,
            &[k * (al[0] - al[2] * be[0]), k * (al[1] - al[2] * be[1])],
        ),
        d: k * al[2],
    })
}

/// ∂f/∂d at (x, u) (dual numbers along each disturbance channel).
pub fn disturbance_jacobian(model: &dyn crate::plant::Plant, x: &[f64], u: &[f64]) -> DMatrix<f64> {
    let info = model.info();
    let (nx, nd) = (info.nx(), info.nd());
    let mut bd = DMatrix::zeros(nx, nd);
    let xd: Vec<Jet> = x.iter().map(|&v| Jet::constant(v)).collect();
    let ud: Vec<Jet> = u.iter().map(|&v| Jet::constant(v)).collect();
    let mut out = vec![Jet::constant(0.0); nx];
    let mut first = 0;
    while first < nd {
        let last = (first + crate::jet::JET_DIRS).min(nd);
        let mut dd: Vec<Jet> = vec![Jet::constant(0.0); nd];
        for j in first..last {
            dd[j].eps[j - first] = 1.0;
        }
        model.f_jet(&xd, &ud, &dd, &mut out);
        for i in 0..nx {
            for j in first..last {
                bd[(i, j)] = out[i].eps[j - first];
            }
        }
        first = last;
    }
    bd
}

/// The generalised plant and the H2 solution.
#[derive(Clone, Debug)]
pub struct H2Design {
    pub a: DMatrix<f64>,
    pub b1: DMatrix<f64>,
    pub b2: DMatrix<f64>,
    pub c1: DMatrix<f64>,
    pub d11: DMatrix<f64>,
    pub d12: DMatrix<f64>,
    pub c2: DMatrix<f64>,
    pub d21: DMatrix<f64>,
    pub d22: DMatrix<f64>,
    pub x: DMatrix<f64>,
    pub k: DMatrix<f64>,
    pub residual: f64,
    pub h2_norm: f64,
    pub closed_loop_eigenvalues: Vec<(f64, f64)>,
}

/// The H2 state-feedback design on the plant (A, B_u, B_d) with angle outputs C_θ, the
/// weights `filters` (one per angle) and control weight w_u.
pub fn design(
    ap: &DMatrix<f64>,
    bu: &DMatrix<f64>,
    bd: &DMatrix<f64>,
    c_theta: &DMatrix<f64>,
    filters: &[Filter],
    w_u: f64,
) -> Result<H2Design, ConfigError> {
    let (np, nu, nd, ny) = (ap.nrows(), bu.ncols(), bd.ncols(), c_theta.nrows());
    if filters.len() != ny {
        return Err(ConfigError::new(
            "controller",
            format!(
                "h2 needs one weight per output: {} weights for {ny} outputs",
                filters.len()
            ),
        ));
    }
    let nw = 2 * ny;
    let n = np + nw;
    let mut a = DMatrix::zeros(n, n);
    a.view_mut((0, 0), (np, np)).copy_from(ap);
    let mut b1 = DMatrix::zeros(n, nd);
    b1.view_mut((0, 0), (np, nd)).copy_from(bd);
    let mut b2 = DMatrix::zeros(n, nu);
    b2.view_mut((0, 0), (np, nu)).copy_from(bu);
    let nz = ny + nu;
    let mut c1 = DMatrix::zeros(nz, n);
    let mut d12 = DMatrix::zeros(nz, nu);
    for (i, f) in filters.iter().enumerate() {
        let o = np + 2 * i;
        a.view_mut((o, o), (2, 2)).copy_from(&f.a);
        // ẋ_w = A_w x_w + B_w θ_i.
        let drive = &f.b * c_theta.row(i);
        a.view_mut((o, 0), (2, np)).copy_from(&drive);
        c1.view_mut((i, o), (1, 2)).copy_from(&f.c);
        let ct = c_theta.row(i) * f.d;
        c1.view_mut((i, 0), (1, np)).copy_from(&ct);
    }
    for j in 0..nu {
        d12[(ny + j, j)] = w_u;
    }
    let r = d12.transpose() * &d12;
    let q = c1.transpose() * &c1;
    let rinv = r
        .cholesky()
        .ok_or_else(|| ConfigError::new("controller.w_u", "D12ᵀD12 must be positive definite"))?
        .inverse();
    let g = &b2 * &rinv * b2.transpose();
    let x = care_general(&a, &g, &q)
        .map_err(|e| ConfigError::new("controller", format!("H2 Riccati equation failed: {e}")))?;
    let residual = care_residual(&a, &g, &q, &x);
    let k = &rinv * b2.transpose() * &x;
    let acl = &a - &b2 * &k;
    if spectral_abscissa(&acl) >= 0.0 {
        return Err(ConfigError::new(
            "controller",
            "H2 closed loop is not stable",
        ));
    }
    let h2_norm = (b1.transpose() * &x * &b1).trace().max(0.0).sqrt();
    let closed_loop_eigenvalues = crate::solve::dense::eigenvalues(&acl)
        .unwrap_or_default()
        .iter()
        .map(|e| (e.re, e.im))
        .collect();
    Ok(H2Design {
        d11: DMatrix::zeros(nz, nd),
        c2: DMatrix::identity(n, n),
        d21: DMatrix::zeros(n, nd),
        d22: DMatrix::zeros(n, nu),
        a,
        b1,
        b2,
        c1,
        d12,
        x,
        k,
        residual,
        h2_norm,
        closed_loop_eigenvalues,
    })
}

impl H2Design {
    pub fn to_json(&self) -> serde_json::Value {
        json!({
            "controller": "h2",
            "form": "continuous generalised plant ẋ = A x + B1 w + B2 u, z = C1 x + D11 w + D12 u, y = C2 x + D21 w + D22 u on x = [pendulum; weight states]; full-information H2 state feedback u = −K x, K = (D12ᵀD12)⁻¹ B2ᵀ X, X the stabilising CARE solution",
            "A": matrix_json(&self.a),
            "B1": matrix_json(&self.b1),
            "B2": matrix_json(&self.b2),
            "C1": matrix_json(&self.c1),
            "D11": matrix_json(&self.d11),
            "D12": matrix_json(&self.d12),
            "C2": matrix_json(&self.c2),
            "D21": matrix_json(&self.d21),
            "D22": matrix_json(&self.d22),
            "riccati": {"X": matrix_json(&self.x), "residual": self.residual,
                "note": "state feedback needs only the control Riccati equation; the filter equation of output feedback does not arise (C2 = I)"},
            "K": matrix_json(&self.k),
            "h2_norm": self.h2_norm,
            "closed_loop_eigenvalues": self.closed_loop_eigenvalues.iter().map(|(r, i)| json!([r, i])).collect::<Vec<_>>(),
        })
    }
}

pub struct H2 {
    p: H2Params,
    d: H2Design,
    target: SteadyTarget,
    /// Output states of the plant (θ).
    theta: Vec<usize>,
    np: usize,
    /// Weight filters, discretised at the control period.
    aw: DMatrix<f64>,
    bw: DMatrix<f64>,
    xw: DVector<f64>,
    xa: DVector<f64>,
    e: DVector<f64>,
    ex: DVector<f64>,
    tmp: DVector<f64>,
    cmd: DVector<f64>,
    started: bool,
}

impl Controller for H2 {
    fn reset(&mut self, _x0: &[f64], _u0: &[f64]) {
        self.xw.fill(0.0);
        self.started = false;
    }

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        self.target.update(m.t, r);
        self.target.deviation(m.x, &mut self.ex);
        // Advance the filters over the last period with the angle error held (ZOH).
        if self.started {
            self.tmp.gemv(1.0, &self.aw, &self.xw, 0.0);
            self.tmp.gemv(1.0, &self.bw, &self.e, 1.0);
            self.xw.copy_from(&self.tmp);
        }
        self.started = true;
        for (i, &s) in self.theta.iter().enumerate() {
            self.e[i] = self.ex[s];
        }
        let np = self.np;
        self.xa.rows_mut(0, np).copy_from(&self.ex);
        self.xa.rows_mut(np, self.xw.len()).copy_from(&self.xw);
        self.cmd.copy_from(&self.target.u_s);
        self.cmd.gemv(-1.0, &self.d.k, &self.xa, 1.0);
        u.copy_from_slice(self.cmd.as_slice());
        SolveStats {
            iterations: 1,
            unsolved: false,
            work: 0.0,
        }
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut j = self.p.to_json();
        j.insert("K".into(), matrix_json(&self.d.k));
        j.insert("h2_norm".into(), json!(self.d.h2_norm));
        j
    }

    fn designer(&self) -> Option<&dyn super::Designer> {
        Some(self)
    }
}

impl super::Designer for H2 {
    fn design(&self) -> Option<serde_json::Value> {
        Some(self.d.to_json())
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = H2Params::from_overrides("controller", o)?;
    let model = ctx.model.as_ref();
    let info = model.info();
    let (nx, nu, ny) = (info.nx(), info.nu(), info.ny());
    let weights = [&p.ws1, &p.ws2, &p.ws3];
    if ny > weights.len() {
        return Err(ConfigError::new(
            "controller",
            format!("h2 has weights for 3 outputs; '{}' has {ny}", info.id),
        ));
    }
    let filters = (0..ny)
        .map(|i| filter(&format!("controller.ws{}", i + 1), weights[i]))
        .collect::<Result<Vec<_>, _>>()?;
    let (x_op, u_op) = model.operating_point();
    let (a, b) = super::design_linearization(model, 0.0);
    let bd = disturbance_jacobian(model, &x_op, &u_op);
    let c = crate::plant::output_matrix(info);
    let d = design(&a, &b, &bd, &c, &filters, p.w_u)?;
    let target = SteadyTarget::new(model, &x_op, &u_op, &a, &b)?;
    // The filters alone, driven by the angle errors.
    let nw = 2 * ny;
    let mut af = DMatrix::zeros(nw, nw);
    let mut bf = DMatrix::zeros(nw, ny);
    for (i, f) in filters.iter().enumerate() {
        af.view_mut((2 * i, 2 * i), (2, 2)).copy_from(&f.a);
        bf.view_mut((2 * i, i), (2, 1)).copy_from(&f.b);
    }
    let (aw, bw) = zoh(&af, &bf, ctx.period);
    Ok(Box::new(H2 {
        p,
        d,
        target,
        theta: info.output_states.clone(),
        np: nx,
        aw,
        bw,
        xw: DVector::zeros(nw),
        xa: DVector::zeros(nx + nw),
        e: DVector::zeros(ny),
        ex: DVector::zeros(nx),
        tmp: DVector::zeros(nw),
        cmd: DVector::zeros(nu),
        started: false,
    }))
}
