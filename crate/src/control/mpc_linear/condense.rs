//! One linearisation point's discrete model and the condensed QP's matrices over the horizon.

use super::*;
use crate::control::mpc_cost::StageCost;
use crate::control::soft_models::ModelKind;
use crate::plant::{output_matrix, Plant};
use crate::solve::{
    discretize::{tustin, zoh},
    riccati::dare,
};
use nalgebra::{DMatrix, DVector};

/// One linearisation point (x̄, ū), its discrete affine model δx⁺ = A δx + B δu + d
/// (δx = x − x̄, δu = u − ū, d the drift f(x̄, ū) held over a period; d = 0 at an equilibrium),
/// the condensed QP's matrices, and the products each step's q, l, u need.
#[derive(Clone)]
pub(crate) struct Design {
    pub(crate) layout: Layout,
    /// Terminal weight P (DARE).
    pub(crate) pf: DMatrix<f64>,
    pub(crate) x_lin: DVector<f64>,
    pub(crate) u_lin: DVector<f64>,
    pub(crate) y_lin: DVector<f64>,
    /// The cost rows z = C_z x at the linearisation point, and how many there are per stage
    /// (the first ny are the outputs).
    pub(crate) z_lin: DVector<f64>,
    pub(crate) zr: usize,
    /// Hessian (½ zᵀ H z form) and constraint matrix of the QP.
    pub(crate) h: DMatrix<f64>,
    pub(crate) am: DMatrix<f64>,
    /// [C_zΦ₁; …; C_zΦ_N] (N·zr × nx) and the cost rows' response to the drift
    /// [C_zD₁; …; C_zD_N].
    pub(crate) cphi: DMatrix<f64>,
    pub(crate) cdrift: DVector<f64>,
    /// [C_zΓ₁; …; C_zΓ_N]ᵀ (N_u·nu × N·zr), Γ over the moves (the held tail folded in).
    pub(crate) cgt: DMatrix<f64>,
    /// Γ_Nᵀ P, Γ_Nᵀ P Φ_N and the drift's share of the terminal state D_N.
    pub(crate) gnpf: DMatrix<f64>,
    pub(crate) gnpf_phi: DMatrix<f64>,
    pub(crate) dn: DVector<f64>,
    /// Steady state holding reference offset ρ = r − ȳ: δx_s = tx ρ + sx, δu_s = tu ρ + su.
    pub(crate) tx: DMatrix<f64>,
    pub(crate) tu: DMatrix<f64>,
    pub(crate) sx: DVector<f64>,
    pub(crate) su: DVector<f64>,
}

/// How a model is discretised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Discretization {
    ZeroOrderHold,
    Bilinear,
}

/// A zero singular value (to rounding, relative to the largest). Asked only of the
/// identified models' small matrices; a matrix with non-finite entries, or whose SVD does not
/// converge in 200 sweeps, counts as not singular (nalgebra's unbounded SVD never returned on
/// a fuzzed direct-drive Jacobian).
pub(crate) fn singular(a: &DMatrix<f64>) -> bool {
    if a.nrows() == 0 || a.iter().any(|v| !v.is_finite()) {
        return false;
    }
    match a.clone().try_svd(false, false, f64::EPSILON, 200) {
        Some(svd) => {
            let (lo, hi) = svd
                .singular_values
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            lo <= 1e-12 * hi.max(1e-300)
        }
        None => false,
    }
}

/// Paper 4's identified models are discretised by the bilinear (Tustin) transform where their
/// A is singular (the 4-state planar model, eq. (3.11): no θ column), as the thesis does, and
/// by zero-order hold otherwise; the plant's own Jacobian always by zero-order hold.
pub fn discretize(
    kind: ModelKind,
    ac: &DMatrix<f64>,
    b: &DMatrix<f64>,
    period: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>, Discretization), String> {
    if kind != ModelKind::Plant && singular(ac) {
        let (a, bd) = tustin(ac, b, period).ok_or("the bilinear transform is singular")?;
        Ok((a, bd, Discretization::Bilinear))
    } else {
        let (a, bd) = zoh(ac, b, period);
        Ok((a, bd, Discretization::ZeroOrderHold))
    }
}

impl Design {
    /// Linearise `model` at (x̄, ū) and condense the MPC problem over the horizon. A
    /// re-linearised design passes the operating point's design as `anchor` and keeps its
    /// terminal weight: P prices the tail beyond N, which plays out near the target, not at
    /// the transient state and command of this step — a DARE there (on the pendulum, with
    /// A 20% off under its first corrective torques and P ~10⁵) tips the loop over within
    /// 0.3 s. The steady-state target comes from the local model (a Newton step towards the
    /// true one, exact as the plant settles: that is what removes the fixed model's offset).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        model: &dyn Plant,
        p: &MpcLinearParams,
        layout: &Layout,
        cost: &StageCost,
        period: f64,
        x_lin: &[f64],
        u_lin: &[f64],
        anchor: Option<&Design>,
    ) -> Result<Self, String> {
        let info = model.info();
        let (nx, nu, ny, n) = (info.nx(), info.nu(), info.ny(), p.horizon);
        let nc = layout.nc;
        let (ac, bc) = crate::control::linearization_at(model, x_lin, u_lin, p.friction_rate);
        let mut fbar = vec![0.0; nx];
        model.f(x_lin, u_lin, &vec![0.0; info.nd()], &mut fbar);
        let fbar = DVector::from_vec(fbar);
        // ZOH of the affine model: the drift is one more input, held at 1.
        let mut baug = DMatrix::zeros(nx, nu + 1);
        baug.columns_mut(0, nu).copy_from(&bc);
        baug.set_column(nu, &fbar);
        let (a, bd, _) = discretize(p.model, &ac, &baug, period)?;
        let b = bd.columns(0, nu).into_owned();
        let drift = bd.column(nu).into_owned();
        let c = output_matrix(info);
        let mut y_lin = vec![0.0; ny];
        model.output(x_lin, &mut y_lin);
        let y_lin = DVector::from_vec(y_lin);
        // Φ, Γ and the drift's response D_k = Σ_{j<k} A^j d; Γ over the moves: stage k's
        // input is move min(k, N_u − 1), so the held tail's columns fold into the last move.
        let mut phi = DMatrix::zeros(n * nx, nx);
        let mut gamma = DMatrix::zeros(n * nx, nc * nu);
        let mut dk = DMatrix::zeros(n * nx, 1);
        let mut ak = DMatrix::identity(nx, nx);
        let mut powers = Vec::with_capacity(n);
        let mut dacc = DVector::zeros(nx);
        for k in 0..n {
            powers.push(ak.clone()); // A^k
            ak = &a * &ak;
            phi.view_mut((k * nx, 0), (nx, nx)).copy_from(&ak); // A^{k+1}
            dacc = &a * &dacc + &drift; // D_{k+1}
            dk.view_mut((k * nx, 0), (nx, 1)).copy_from(&dacc);
        }
        for k in 0..n {
            for j in 0..=k {
                let mv = layout.move_of(j);
                let mut blk = gamma.view_mut((k * nx, mv * nu), (nx, nu));
                blk += &powers[k - j] * &b;
            }
        }
        // Terminal weight from the DARE of the output-weighted problem (none for the thesis's
        // cost, whose sum ends at the horizon's last stage).
        let pf = match anchor {
            _ if !cost.terminal => DMatrix::zeros(nx, nx),
            Some(op) => op.pf.clone(),
            None => {
                let qx = c.transpose() * &c * p.q + DMatrix::identity(nx, nx) * 1e-6;
                let rr = DMatrix::identity(nu, nu) * p.r;
                dare(&a, &b, &qx, &rr).map_err(|e| format!("terminal cost (DARE) failed: {e}"))?
            }
        };
        let (tx, tu, sx, su) = Self::target(model, &ac, &bc, &c, &fbar, u_lin, anchor.is_some())?;
        let cz = &cost.cz;
        let zr = cz.nrows();
        let h = Self::hessian(layout, cost, p.soft_weight, &gamma, &pf, nx);
        let mut cphi = DMatrix::zeros(n * zr, nx);
        let mut cg = DMatrix::zeros(n * zr, nc * nu);
        let mut cdrift = DVector::zeros(n * zr);
        for k in 0..n {
            cphi.view_mut((k * zr, 0), (zr, nx))
                .copy_from(&(cz * phi.rows(k * nx, nx)));
            cg.view_mut((k * zr, 0), (zr, nc * nu))
                .copy_from(&(cz * gamma.rows(k * nx, nx)));
            cdrift
                .rows_mut(k * zr, zr)
                .copy_from(&(cz * dk.view((k * nx, 0), (nx, 1))));
        }
        let am = Self::constraint_matrix(layout, &cg, zr);
        let g_n = gamma.rows((n - 1) * nx, nx).into_owned();
        let gnpf = g_n.transpose() * &pf;
        Ok(Design {
            layout: layout.clone(),
            pf,
            x_lin: DVector::from_column_slice(x_lin),
            u_lin: DVector::from_column_slice(u_lin),
            y_lin,
            z_lin: cz * DVector::from_column_slice(x_lin),
            zr,
            h,
            am,
            gnpf_phi: &gnpf * phi.rows((n - 1) * nx, nx),
            gnpf,
            dn: dk.view(((n - 1) * nx, 0), (nx, 1)).column(0).into_owned(),
            cphi,
            cdrift,
            cgt: cg.transpose(),
            tx,
            tu,
            sx,
            su,
        })
    }

    /// Steady-state target of the continuous affine model, as in the LQR: A_c δx + B_c δu
    /// = −f̄, C δx = ρ, solved by the pseudo-inverse: δx_s = tx ρ + sx, δu_s = tu ρ + su. Where
    /// the steady states form a family (the soft joint's co-contraction: more inputs than
    /// outputs need) a re-linearised target takes the inputs nearest the operating point's,
    /// not the last command's, so it cannot drift along the family: δ = pinv·rhs +
    /// (I − pinv·sys) δ_op with δ_op = (0, u_op − ū).
    pub(crate) fn target(
        model: &dyn Plant,
        ac: &DMatrix<f64>,
        bc: &DMatrix<f64>,
        c: &DMatrix<f64>,
        fbar: &DVector<f64>,
        u_lin: &[f64],
        anchored: bool,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>, DVector<f64>, DVector<f64>), String> {
        let (nx, nu, ny) = (ac.nrows(), bc.ncols(), c.nrows());
        let mut sys = DMatrix::zeros(nx + ny, nx + nu);
        sys.view_mut((0, 0), (nx, nx)).copy_from(ac);
        sys.view_mut((0, nx), (nx, nu)).copy_from(bc);
        sys.view_mut((nx, 0), (ny, nx)).copy_from(c);
        let target =
            crate::solve::dense::pinv(&sys).ok_or("steady-state target equations are singular")?;
        let mut s_off = target.columns(0, nx) * -fbar;
        if anchored {
            let (_, u_op) = model.operating_point();
            let d_op = DVector::from_fn(nx + nu, |i, _| {
                if i < nx {
                    0.0
                } else {
                    u_op[i - nx] - u_lin[i - nx]
                }
            });
            s_off += &d_op - &target * (&sys * &d_op);
        }
        Ok((
            target.view((0, nx), (nx, ny)).into_owned(),
            target.view((nx, nx), (nu, ny)).into_owned(),
            s_off.rows(0, nx).into_owned(),
            s_off.rows(nx, nu).into_owned(),
        ))
    }

    /// The Hessian (½ zᵀ H z) over the moves and the slack: the weighted cost rows through
    /// Γ, the input weights on every stage's input (a move counts once per stage that uses
    /// it), the rate weight on the moves' rates (the held tail does not move; δu_{−1} is a
    /// constant, in q), the terminal weight. A cost that leaves a direction of the moves
    /// unpriced (the thesis's with S = 0: co-contraction is free) gets 10⁻⁹ of the largest
    /// diagonal entry on every move, so the QP stays strictly convex.
    pub(crate) fn hessian(
        layout: &Layout,
        cost: &StageCost,
        soft_weight: f64,
        gamma: &DMatrix<f64>,
        pf: &DMatrix<f64>,
        nx: usize,
    ) -> DMatrix<f64> {
        let (n, nc, nu) = (layout.n, layout.nc, layout.nu);
        let nm = nc * nu;
        let mut h = DMatrix::zeros(layout.nz(), layout.nz());
        let mut hu = DMatrix::zeros(nm, nm);
        let w = DMatrix::from_diagonal(&DVector::from_column_slice(&cost.wz));
        for k in 1..=n {
            let g = &cost.cz * gamma.rows((k - 1) * nx, nx);
            hu += g.transpose() * &w * &g;
        }
        for k in 0..n {
            let mv = layout.move_of(k);
            for j in 0..nu {
                hu[(mv * nu + j, mv * nu + j)] += cost.wu[j];
            }
        }
        let s = cost.rate;
        for k in 0..nc {
            for j in 0..nu {
                let i = k * nu + j;
                hu[(i, i)] += s;
                if k > 0 {
                    let im = (k - 1) * nu + j;
                    hu[(im, im)] += s;
                    hu[(i, im)] -= s;
                    hu[(im, i)] -= s;
                }
            }
        }
        let g_n = gamma.rows((n - 1) * nx, nx).into_owned();
        hu += g_n.transpose() * pf * &g_n;
        if !cost.terminal {
            let reg = 1e-9 * hu.diagonal().max().max(1e-300);
            for i in 0..nm {
                hu[(i, i)] += reg;
            }
        }
        // Exactly symmetric, whatever the rounding of the products.
        let hu = (&hu + hu.transpose()) * 0.5;
        h.view_mut((0, 0), (nm, nm)).copy_from(&(hu * 2.0));
        let es = layout.slack();
        h[(es, es)] = if layout.outputs {
            2.0 * soft_weight
        } else {
            1.0
        };
        h
    }

    /// The constraint matrix, row by row as the layout places them (`cg`: the cost rows'
    /// response to the moves, `zr` rows per stage, the outputs first).
    pub(crate) fn constraint_matrix(layout: &Layout, cg: &DMatrix<f64>, zr: usize) -> DMatrix<f64> {
        let (n, nc, nu, ny) = (layout.n, layout.nc, layout.nu, layout.ny);
        let es = layout.slack();
        let mut am = DMatrix::zeros(layout.rows(), layout.nz());
        for i in 0..nc {
            for j in 0..nu {
                am[(layout.input_row(i, j), i * nu + j)] = 1.0;
            }
            for (r, &j) in layout.rated.iter().enumerate() {
                let row = layout.rate_row(i, r);
                am[(row, i * nu + j)] = 1.0;
                if i > 0 {
                    am[(row, (i - 1) * nu + j)] = -1.0;
                }
            }
        }
        if layout.outputs {
            for k in 0..n {
                for o in 0..ny {
                    let (up, lo) = layout.output_rows(k, o);
                    for jj in 0..nc * nu {
                        am[(up, jj)] = cg[(k * zr + o, jj)];
                        am[(lo, jj)] = cg[(k * zr + o, jj)];
                    }
                    am[(up, es)] = -1.0;
                    am[(lo, es)] = 1.0;
                }
            }
        }
        am[(layout.slack_row(), es)] = 1.0;
        am
    }
}
