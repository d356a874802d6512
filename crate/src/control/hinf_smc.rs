//! `hinf-smc`: hybrid H∞ / sliding-mode control (paper 2, section 4, eqs. (18)–(48)).
//!
//! Design, from the controller's model linearised about its operating point (exact
//! Jacobians; paper 2's printed A, B, H and K do not follow from its Table 1, so every
//! matrix here is derived from our model):
//! 1. ẋ = (A + ΔA) x + B u, the uncertainty bounded elementwise by Q (eq. 19): the rows of the
//!    joint rates all `q_bound` (paper: 0.2), the others 0.
//! 2. N: an orthonormal basis of the null space of Bᵀ (Gram–Schmidt of the unit vectors
//!    against range B, so that on a mechanical plant, where B has zero angle rows, N's first
//!    columns are the angle axes); H = [N B]ᵀ (eq. 22), q = H x, q1 = Nᵀx (n − m), q2 = Bᵀx
//!    (m); Ā = H A H⁻¹, B̄ = H B = [0; BᵀB] (eqs. 24–27).
//! 3. The upper subsystem q̇1 = (Ā11 + ΔĀ11) q1 + (Ā12 + ΔĀ12) q2 (eq. 30) with the bound's
//!    upper block rows [Q̄11 Q̄12] of Q̄ = H Q H⁻¹ pulled out as an upper LFT (Fig. 5):
//!    [Q̄11 Q̄12] = U Σ Vᵀ (rank r), B̃ = U_r Σ_r^½, [C̃ D̃] = Σ_r^½ V_rᵀ, so d = Δ z,
//!    z = C̃ q1 + D̃ q2.
//! 4. Eq. (33)'s Riccati-like equation at γ,
//!    P(Ā11 − Ā12 O22⁻¹ O12ᵀ) + (·)ᵀP − P(Ā12 O22⁻¹ Ā12ᵀ − γ⁻² B̃B̃ᵀ)P + O11 − O12 O22⁻¹ O12ᵀ = 0,
//!    O11 = C̃ᵀC̃ + ε I, O12 = C̃ᵀD̃, O22 = D̃ᵀD̃ + ρ I (the remedy below), solved by
//!    [`crate::solve::care::care_general`]
//!    (stabilising, P ⪰ 0 required); K = O22⁻¹(Ā12ᵀ P + O12ᵀ) (eq. 34), the sliding
//!    dynamics q2 = −K q1 (the extraction lost the minus sign), G = [K I] H (eq. 39).
//!
//! **The remedy (ρ, ε).** Paper 2's Q has rank 1 (every nonzero row is the same), so r = 1,
//! D̃ is 1 × m and O22 = D̃ᵀD̃ has rank 1 < m = 2: eq. (33) needs O22⁻¹ and is undefined as
//! printed. A control weight alone does not rescue it: the rank-1 C̃ also leaves the state
//! weight O11 − O12 O22⁻¹ O12ᵀ of rank 1, and on the pendulum Ā11 has two integrator modes
//! (angle directions whose rate is q2 alone) of which C̃ sees one combination — the other is
//! an unobserved eigenvalue at 0, so the Hamiltonian of eq. (33) has an eigenvalue on the
//! imaginary axis for every γ and no stabilising P exists. We regularise the performance
//! output in both directions, z = [C̃ q1 + D̃ q2; √ε q1; √ρ q2]: O11 = C̃ᵀC̃ + ε I,
//! O22 = D̃ᵀD̃ + ρ I — the standard regularised H∞ problem, a price on the sliding-manifold
//! "input" q2 and on q1 in every direction, not only in the one the uncertainty sees. Both
//! are relative to the LFT's own scale (so they do not depend on the plant's input scaling,
//! which sets q2 = Bᵀx's size): ε ‖C̃‖² and ρ ‖D̃‖² (ε, ρ alone when C̃, D̃ = 0); the defaults
//! 1, 1 weigh every direction as much as the uncertainty's own. Smaller ρ makes q2 cheaper,
//! K (the manifold's slope) larger and the sliding dynamics faster (on the pendulum at ε = 1:
//! slowest sliding mode −0.29 /s at ρ = 10, −0.92 at ρ = 1, −2.3 at ρ = 0.1); smaller ε lets
//! the slowest mode crawl (−0.01 /s at ε = 10⁻⁴, ρ = 1). The test
//! `rho_trades_manifold_speed_for_gain` checks the trend; `design` prints K at the chosen
//! weights.
//!
//! γ: `gamma` > 0 designs at that level (an error naming `controller.gamma` if it is below
//! what is achievable); `gamma` = 0 finds the smallest feasible γ* by bisection on log γ
//! (feasible = a stabilising P ⪰ 0 exists) and designs at `gamma_margin` × γ*, since at γ*
//! itself P blows up.
//!
//! Control law (eqs. 40–47), on the deviation x̃ = x − x_s from the steady target (the
//! operating point for paper 2's regulation) and u = u_s + u° + u_d:
//! s = G x̃; u° = −(GB)⁻¹ G A x̃ (ṡ = 0 on the nominal model);
//! u_d,i = −[(GB)⁻¹ ((ρ_i(x̃) + η_ii) σ(s_i))_i]. **How we read |GQx|.** Eq. (47) prints
//! u_d = −(GB)⁻¹(|GQx| + η sgn(s)); added literally, the |GQx| term would not change sign
//! with s and would push s the same way on both sides of the manifold, breaking the reaching
//! condition s ṡ < 0 (eq. 46) for every s_i of the other sign. The derivation (eq. 46,
//! "replacing the uncertainty matrix by its upper bound Q") gives ṡ_i = (GΔAx)_i −
//! (ρ_i + η_ii) sgn(s_i), so ρ multiplies the sign: with `bound` = `paper`, ρ = |G Q x̃|
//! elementwise, the paper's expression; with `worst-case`, ρ = |G| Q |x̃| (absolute values
//! of every entry), the smallest ρ that dominates |(GΔAx)_i| for every |ΔA| ≤ Q
//! elementwise — the bound the reaching condition actually needs. σ = sgn (`switching` =
//! `sign`, the paper) or sat(s/φ) (`sat`, a boundary layer of width φ — the sign function
//! chatters at a finite control period). The plant's torque limit applies after the law.
//!
//! GB = BᵀB (NᵀB = 0): singular only if B loses rank, which the design reports.

use super::{matrix_json, ControlContext, Controller, Measurement, SolveStats, SteadyTarget};
use crate::params::{ConfigError, Params};
use crate::reference::Reference;
use crate::solve::care::{care_general, care_residual, spectral_abscissa};
use nalgebra::{DMatrix, DVector};
use serde_json::json;

crate::choice! {
    /// The switching function of u_d.
    pub enum Switching {
        /// sgn(s), eq. (47) as printed.
        Sign = "sign",
        /// sat(s/φ): a boundary layer of width φ.
        Sat = "sat",
    }
}

crate::choice! {
    /// The uncertainty magnitude ρ(x) that multiplies the switching function.
    pub enum BoundKind {
        /// ρ = |G Q x| elementwise (eq. 47's expression).
        Paper = "paper",
        /// ρ = |G| Q |x|: dominates G ΔA x for every |ΔA| ≤ Q.
        WorstCase = "worst-case",
    }
}

crate::params! {
    /// Hybrid H∞ / SMC settings (paper 2's values where it gives them).
    pub struct HinfSmcParams {
        /// η = diag(η11, η22) of eq. (47): the reaching gain per sliding variable (paper 2's
        /// PSO optimum, section 5: 168.4755, 1017.3), in the units of ṡ.
        eta: Vec<f64> = vec![168.4755, 1017.3], "", [0.0, 1e9];
        /// H∞ level γ of eq. (33); 0 = the smallest feasible γ times `gamma_margin`.
        gamma: f64 = 0.0, "", [0.0, 1e12];
        /// Factor over the smallest feasible γ when `gamma` = 0. 1.1: at γ* P is unbounded;
        /// 10 % above it the design is well conditioned and still near-optimal.
        gamma_margin: f64 = 1.1, "", [1.0, 1e6];
        /// ρ: control weight added to O22 = D̃ᵀD̃, relative to ‖D̃‖² (see the module docs).
        /// 1 weighs q2 in every direction as much as the uncertainty's own direction.
        rho: f64 = 1.0, "", [1e-9, 1e9];
        /// ε: state weight added to O11 = C̃ᵀC̃, relative to ‖C̃‖² (see the module docs).
        epsilon: f64 = 1.0, "", [1e-9, 1e9];
        /// Elementwise bound of ΔA on the joint-rate rows (paper 2: 0.2).
        q_bound: f64 = 0.2, "1/s", [0.0, 1e6];
        /// Switching function: `sign` (the paper) or `sat` (boundary layer of width phi).
        switching: Switching = Switching::Sign, "", [0, 0];
        /// Boundary-layer width φ of sat(s/φ), in the units of s = G x (Bᵀx-sized: s1, s2
        /// start near 184, 259 from paper 2's initial tilt). Inside the layer the law is
        /// ṡ_i ≈ −(η_ii/φ) s_i, which sampled at T is stable only for η_ii T/φ < 2: 2 gives
        /// η22 T/φ ≈ 0.5 at the paper's η and T = 1 ms (no reversals once inside), and is
        /// still ~1 % of s's initial size.
        phi: f64 = 2.0, "", [1e-9, 1e9];
        /// ρ(x) of u_d: `paper` = |GQx|, `worst-case` = |G| Q |x| (see the module docs).
        bound: BoundKind = BoundKind::Paper, "", [0, 0];
    }
}

/// The design of section 4, every matrix of it.
#[derive(Clone, Debug)]
pub struct SmcDesign {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub q: DMatrix<f64>,
    pub n: DMatrix<f64>,
    pub h: DMatrix<f64>,
    pub a_bar: DMatrix<f64>,
    pub b_bar: DMatrix<f64>,
    pub lft_b: DMatrix<f64>,
    pub lft_c: DMatrix<f64>,
    pub lft_d: DMatrix<f64>,
    pub o11: DMatrix<f64>,
    pub o12: DMatrix<f64>,
    /// With the remedy ρ added.
    pub o22: DMatrix<f64>,
    /// ρ ‖D̃‖² (absolute) actually added to O22.
    pub rho_abs: f64,
    pub gamma: f64,
    /// The smallest feasible γ, when it was searched.
    pub gamma_min: Option<f64>,
    pub p: DMatrix<f64>,
    pub k: DMatrix<f64>,
    pub g: DMatrix<f64>,
    pub gb: DMatrix<f64>,
    pub gb_inv: DMatrix<f64>,
    /// ‖residual of eq. (33)‖_F.
    pub residual: f64,
    /// Eigenvalues of the sliding dynamics Ā11 − Ā12 K (re, im).
    pub sliding_eigenvalues: Vec<(f64, f64)>,
}

/// How γ is chosen.
#[derive(Clone, Copy, Debug)]
pub enum GammaChoice {
    Given(f64),
    Smallest { margin: f64 },
}

fn err(field: &str, msg: impl Into<String>) -> ConfigError {
    ConfigError::new(field, msg)
}

/// Orthonormal basis of the null space of Bᵀ: the unit vectors, in order, made orthogonal
/// to range(B) and to the basis so far (modified Gram–Schmidt, twice for accuracy).
pub fn null_space_of_transpose(b: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let (n, m) = b.shape();
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let scale = b.norm().max(1e-300);
    for j in 0..m {
        let mut v = b.column(j).into_owned();
        for _ in 0..2 {
            for u in &basis {
                let c = u.dot(&v);
                v -= u * c;
            }
        }
        let nv = v.norm();
        if nv <= 1e-10 * scale {
            return None; // B has lost rank
        }
        basis.push(v / nv);
    }
    let mut out = Vec::new();
    for i in 0..n {
        if basis.len() == n {
            break;
        }
        let mut v = DVector::zeros(n);
        v[i] = 1.0;
        for _ in 0..2 {
            for u in &basis {
                let c = u.dot(&v);
                v -= u * c;
            }
        }
        let nv = v.norm();
        if nv > 1e-6 {
            let v = v / nv;
            out.push(v.clone());
            basis.push(v);
        }
    }
    if out.len() != n - m {
        return None;
    }
    Some(DMatrix::from_columns(&out))
}

/// The uncertainty bound of eq. (19): rows `rate_rows` all `q`, the rest 0.
pub fn uncertainty_bound(n: usize, rate_rows: &[usize], q: f64) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    for &r in rate_rows {
        for c in 0..n {
            m[(r, c)] = q;
        }
    }
    m
}

struct Reduced {
    a: DMatrix<f64>,
    g: DMatrix<f64>,
    q: DMatrix<f64>,
}

/// The pieces of eq. (33) at γ: A_r = Ā11 − Ā12 O22⁻¹ O12ᵀ, G_r = Ā12 O22⁻¹ Ā12ᵀ − γ⁻² B̃B̃ᵀ,
/// Q_r = O11 − O12 O22⁻¹ O12ᵀ.
fn reduced(
    a11: &DMatrix<f64>,
    a12: &DMatrix<f64>,
    lft_b: &DMatrix<f64>,
    o11: &DMatrix<f64>,
    o12: &DMatrix<f64>,
    o22_inv: &DMatrix<f64>,
    gamma: f64,
) -> Reduced {
    Reduced {
        a: a11 - a12 * o22_inv * o12.transpose(),
        g: a12 * o22_inv * a12.transpose() - lft_b * lft_b.transpose() / (gamma * gamma),
        q: o11 - o12 * o22_inv * o12.transpose(),
    }
}

/// P ⪰ 0 of eq. (33) at γ, or why not.
fn solve_at(r: &Reduced) -> Result<DMatrix<f64>, String> {
    let p = care_general(&r.a, &r.g, &r.q).map_err(|e| e.to_string())?;
    let n = p.nrows();
    let shift = 1e-9 * p.norm().max(1.0);
    if (&p + DMatrix::identity(n, n) * shift).cholesky().is_none() {
        return Err("the stabilising solution P is not positive semidefinite".into());
    }
    Ok(p)
}

/// Section 4's design from (A, B), the bound Q, the remedy ρ and the choice of γ. Errors
/// name `controller.gamma` (γ infeasible), `controller.rho` or `controller` (B without full
/// column rank, G·B singular).
pub fn design(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    epsilon: f64,
    rho: f64,
    gamma: GammaChoice,
) -> Result<SmcDesign, ConfigError> {
    let (n, m) = b.shape();
    if m == 0 || m >= n {
        return Err(err(
            "controller",
            format!("sliding-mode design needs fewer inputs than states (n = {n}, m = {m})"),
        ));
    }
    let nn = null_space_of_transpose(b).ok_or_else(|| {
        err(
            "controller",
            "B does not have full column rank: G·B = BᵀB is singular, no sliding-mode design",
        )
    })?;
    let mut h = DMatrix::zeros(n, n);
    h.view_mut((0, 0), (n - m, n)).copy_from(&nn.transpose());
    h.view_mut((n - m, 0), (m, n)).copy_from(&b.transpose());
    let h_inv = h.clone().lu().try_inverse().ok_or_else(|| {
        err(
            "controller",
            "the similarity transform H = [N B]ᵀ is singular",
        )
    })?;
    let a_bar = &h * a * &h_inv;
    let b_bar = &h * b;
    let q_bar = &h * q * &h_inv;
    let k1 = n - m;
    let a11 = a_bar.view((0, 0), (k1, k1)).into_owned();
    let a12 = a_bar.view((0, k1), (k1, m)).into_owned();
    // Upper LFT of the upper block rows of the bound.
    let upper = q_bar.rows(0, k1).into_owned();
    let svd = upper.clone().svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let smax = svd.singular_values.iter().cloned().fold(0.0, f64::max);
    let keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&i| svd.singular_values[i] > 1e-10 * smax.max(1e-300) && smax > 0.0)
        .collect();
    let r = keep.len();
    let mut lft_b = DMatrix::zeros(k1, r);
    let mut cd = DMatrix::zeros(r, n);
    for (c, &i) in keep.iter().enumerate() {
        let s = svd.singular_values[i].sqrt();
        lft_b.set_column(c, &(u.column(i) * s));
        cd.set_row(c, &(vt.row(i) * s));
    }
    let lft_c = cd.columns(0, k1).into_owned();
    let lft_d = cd.columns(k1, m).into_owned();
    let c2 = lft_c.norm_squared();
    let eps_abs = if c2 > 0.0 { epsilon * c2 } else { epsilon };
    let o11 = lft_c.transpose() * &lft_c + DMatrix::identity(k1, k1) * eps_abs;
    let o12 = lft_c.transpose() * &lft_d;
    let d2 = lft_d.norm_squared();
    let rho_abs = if d2 > 0.0 { rho * d2 } else { rho };
    let o22 = lft_d.transpose() * &lft_d + DMatrix::identity(m, m) * rho_abs;
    let o22_inv = o22
        .clone()
        .cholesky()
        .ok_or_else(|| err("controller.rho", "O22 + ρI is not positive definite"))?
        .inverse();
    let at = |g: f64| reduced(&a11, &a12, &lft_b, &o11, &o12, &o22_inv, g);
    // The design level: a given γ (its feasibility check is the design's solve), or
    // `margin` × the smallest feasible one (solved once more there).
    let (gamma, gamma_min) = match gamma {
        GammaChoice::Given(g) => (g, None),
        GammaChoice::Smallest { margin } => {
            let g = smallest_gamma(&at).ok_or_else(|| {
                err(
                    "controller.gamma",
                    "no feasible γ up to 1e9: the upper subsystem cannot be stabilised by q2",
                )
            })?;
            (g * margin, Some(g))
        }
    };
    let red = at(gamma);
    let p = solve_at(&red).map_err(|why| {
        let hint = match gamma_min {
            None => smallest_gamma(&at)
                .map(|g| format!("; the smallest feasible γ is ≈ {g:.6}"))
                .unwrap_or_default(),
            Some(_) => String::new(),
        };
        err(
            "controller.gamma",
            format!("γ = {gamma} is infeasible ({why}){hint}"),
        )
    })?;
    let residual = care_residual(&red.a, &red.g, &red.q, &p);
    let k = &o22_inv * (a12.transpose() * &p + o12.transpose());
    let mut ki = DMatrix::zeros(m, n);
    ki.view_mut((0, 0), (m, k1)).copy_from(&k);
    ki.view_mut((0, k1), (m, m))
        .copy_from(&DMatrix::identity(m, m));
    let g = &ki * &h;
    let gb = &g * b;
    let gb_inv = gb
        .clone()
        .lu()
        .try_inverse()
        .filter(|i| i.iter().all(|v| v.is_finite()))
        .ok_or_else(|| {
            err(
                "controller",
                "G·B is singular: the equivalent control u° does not exist",
            )
        })?;
    let sliding = &a11 - &a12 * &k;
    let sliding_eigenvalues = crate::solve::dense::eigenvalues(&sliding)
        .unwrap_or_default()
        .iter()
        .map(|e| (e.re, e.im))
        .collect();
    if spectral_abscissa(&sliding) >= 0.0 {
        return Err(err(
            "controller.gamma",
            format!("γ = {gamma}: the sliding dynamics Ā11 − Ā12K are not stable"),
        ));
    }
    Ok(SmcDesign {
        a: a.clone(),
        b: b.clone(),
        q: q.clone(),
        n: nn,
        h,
        a_bar,
        b_bar,
        lft_b,
        lft_c,
        lft_d,
        o11,
        o12,
        o22,
        rho_abs,
        gamma,
        gamma_min,
        p,
        k,
        g,
        gb,
        gb_inv,
        residual,
        sliding_eigenvalues,
    })
}

/// The smallest γ at which eq. (33) has a stabilising P ⪰ 0: bisection on log γ over
/// [1e-9, 1e9] (feasibility is monotone in γ), to 0.01 %.
fn smallest_gamma(at: &dyn Fn(f64) -> Reduced) -> Option<f64> {
    let ok = |g: f64| solve_at(&at(g)).is_ok();
    let (mut lo, mut hi) = (1e-9f64, 1e9f64);
    if !ok(hi) {
        return None;
    }
    if ok(lo) {
        return Some(lo);
    }
    while hi / lo > 1.0001 {
        let mid = (lo * hi).sqrt();
        if ok(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

impl SmcDesign {
    pub fn to_json(&self, eta: &[f64]) -> serde_json::Value {
        let mut j = json!({
            "controller": "hinf-smc",
            "form": "continuous: ẋ = A x + B u; q = H x, H = [N B]ᵀ; s = G x, G = [K I] H; u = −(GB)⁻¹ G A x − (GB)⁻¹ ((ρ(x) + η) ∘ σ(s))",
            "A": matrix_json(&self.a),
            "B": matrix_json(&self.b),
            "Q": matrix_json(&self.q),
            "N": matrix_json(&self.n),
            "H": matrix_json(&self.h),
            "A_bar": matrix_json(&self.a_bar),
            "B_bar": matrix_json(&self.b_bar),
            "lft": {"B": matrix_json(&self.lft_b), "C": matrix_json(&self.lft_c), "D": matrix_json(&self.lft_d)},
            "O11": matrix_json(&self.o11),
            "O12": matrix_json(&self.o12),
            "O22": matrix_json(&self.o22),
            "rho_added": self.rho_abs,
            "gamma": self.gamma,
            "P": matrix_json(&self.p),
            "riccati_residual": self.residual,
            "K": matrix_json(&self.k),
            "G": matrix_json(&self.g),
            "GB": matrix_json(&self.gb),
            "sliding_eigenvalues": self.sliding_eigenvalues.iter().map(|(r, i)| json!([r, i])).collect::<Vec<_>>(),
            "eta": eta,
        });
        // Only when γ was searched (a given γ has no γ* to report).
        if let Some(g) = self.gamma_min {
            j["gamma_min"] = json!(g);
        }
        j
    }
}

const S_NAMES: [&str; 6] = ["s1", "s2", "s3", "s4", "s5", "s6"];
const UD_NAMES: [&str; 6] = ["ud1", "ud2", "ud3", "ud4", "ud5", "ud6"];

pub struct HinfSmc {
    p: HinfSmcParams,
    d: SmcDesign,
    eta: Vec<f64>,
    target: SteadyTarget,
    /// [G; GQ (or |G|Q for `worst-case`); −(GB)⁻¹ G A], stacked, precomputed.
    stacked: DMatrix<f64>,
    // Work buffers.
    ex: DVector<f64>,
    abs_ex: DVector<f64>,
    acc: Vec<f64>,
    s: DVector<f64>,
    w: DVector<f64>,
    ud: DVector<f64>,
}

impl Controller for HinfSmc {
    fn reset(&mut self, _x0: &[f64], _u0: &[f64]) {
        self.s.fill(0.0);
        self.ud.fill(0.0);
    }

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        self.target.update(m.t, r);
        self.target.deviation(m.x, &mut self.ex);
        let (nu, nx) = (self.s.len(), self.ex.len());
        // One pass over the stacked rows [G; GQ or |G|Q; −(GB)⁻¹GA] (column-major).
        if self.p.bound == BoundKind::WorstCase {
            for j in 0..nx {
                self.abs_ex[j] = self.ex[j].abs();
            }
        }
        let rows = 3 * nu;
        let st = self.stacked.as_slice();
        self.acc.fill(0.0);
        for j in 0..nx {
            let (e, ea) = (self.ex[j], self.abs_ex[j]);
            let col = &st[j * rows..(j + 1) * rows];
            for i in 0..nu {
                self.acc[i] += col[i] * e;
                self.acc[nu + i] += col[nu + i]
                    * if self.p.bound == BoundKind::WorstCase {
                        ea
                    } else {
                        e
                    };
                self.acc[2 * nu + i] += col[2 * nu + i] * e;
            }
        }
        for i in 0..nu {
            self.s[i] = self.acc[i];
            let rho = self.acc[nu + i].abs();
            let sw = match self.p.switching {
                Switching::Sign => {
                    if self.s[i] > 0.0 {
                        1.0
                    } else if self.s[i] < 0.0 {
                        -1.0
                    } else {
                        0.0
                    }
                }
                Switching::Sat => (self.s[i] / self.p.phi).clamp(-1.0, 1.0),
            };
            self.w[i] = (rho + self.eta[i]) * sw;
        }
        let gbi = self.d.gb_inv.as_slice();
        for i in 0..nu {
            let mut v = 0.0;
            for k in 0..nu {
                v -= gbi[k * nu + i] * self.w[k];
            }
            self.ud[i] = v;
            u[i] = self.target.u_s[i] + self.acc[2 * nu + i] + v;
        }
        SolveStats {
            iterations: 1,
            unsolved: false,
            work: 0.0,
        }
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut j = self.p.to_json();
        j.insert("gamma_used".into(), json!(self.d.gamma));
        if let Some(g) = self.d.gamma_min {
            j.insert("gamma_min".into(), json!(g));
        }
        j.insert("H".into(), matrix_json(&self.d.h));
        j.insert("K".into(), matrix_json(&self.d.k));
        j.insert("G".into(), matrix_json(&self.d.g));
        j.insert("P".into(), matrix_json(&self.d.p));
        j
    }

    fn signal_names(&self) -> Vec<&'static str> {
        let m = self.s.len();
        S_NAMES[..m].iter().chain(&UD_NAMES[..m]).copied().collect()
    }

    fn signals(&self, out: &mut [f64]) {
        let m = self.s.len();
        out[..m].copy_from_slice(self.s.as_slice());
        out[m..2 * m].copy_from_slice(self.ud.as_slice());
    }

    fn designer(&self) -> Option<&dyn super::Designer> {
        Some(self)
    }

    fn as_any(&self) -> Option<&dyn std::any::Any> {
        Some(self)
    }
}

impl super::Designer for HinfSmc {
    fn design(&self) -> Option<serde_json::Value> {
        Some(self.d.to_json(&self.eta))
    }
}

impl HinfSmc {
    pub fn design_ref(&self) -> &SmcDesign {
        &self.d
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = HinfSmcParams::from_overrides("controller", o)?;
    let model = ctx.model.as_ref();
    let info = model.info();
    let (nx, nu) = (info.nx(), info.nu());
    if nu > S_NAMES.len() {
        return Err(err(
            "controller",
            format!("at most {} inputs", S_NAMES.len()),
        ));
    }
    let eta = super::per_item("controller.eta", &p.eta, nu, "input")?;
    let (x_op, u_op) = model.operating_point();
    let (a, b) = super::design_linearization(model, 0.0);
    let rates: Vec<usize> = info.joints.iter().map(|j| j.vel).collect();
    let q = uncertainty_bound(nx, &rates, p.q_bound);
    let choice = if p.gamma > 0.0 {
        GammaChoice::Given(p.gamma)
    } else {
        GammaChoice::Smallest {
            margin: p.gamma_margin,
        }
    };
    let d = design(&a, &b, &q, p.epsilon, p.rho, choice)?;
    let target = SteadyTarget::new(model, &x_op, &u_op, &a, &b)?;
    let mut stacked = DMatrix::zeros(3 * nu, nx);
    stacked.rows_mut(0, nu).copy_from(&d.g);
    stacked.rows_mut(nu, nu).copy_from(&match p.bound {
        BoundKind::Paper => &d.g * &d.q,
        BoundKind::WorstCase => d.g.abs() * &d.q,
    });
    stacked
        .rows_mut(2 * nu, nu)
        .copy_from(&(-(&d.gb_inv * &d.g * &d.a)));
    Ok(Box::new(HinfSmc {
        eta,
        target,
        stacked,
        ex: DVector::zeros(nx),
        abs_ex: DVector::zeros(nx),
        acc: vec![0.0; 3 * nu],
        s: DVector::zeros(nu),
        w: DVector::zeros(nu),
        ud: DVector::zeros(nu),
        d,
        p,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn null_space_keeps_the_angle_axes_of_a_mechanical_b() {
        // B with zero angle rows (a torque-driven arm): N's first columns are e1, e2, e3.
        let b = DMatrix::from_row_slice(
            6,
            2,
            &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 2.0, -3.0, 1.0, 0.5, -1.0],
        );
        let n = null_space_of_transpose(&b).unwrap();
        assert_eq!(n.shape(), (6, 4));
        for j in 0..3 {
            assert!((n[(j, j)] - 1.0).abs() < 1e-15);
        }
        assert!((n.transpose() * &b).norm() < 1e-14);
        // A rank-deficient B has no complement of the right size.
        let mut b2 = b.clone();
        b2.set_column(1, &(b.column(0) * 3.0));
        assert!(null_space_of_transpose(&b2).is_none());
    }
}
