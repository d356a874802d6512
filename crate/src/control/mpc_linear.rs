//! Linear MPC about an operating point (every plant), condensed into one dense QP per step.
//!
//! Model: the nominal model's Jacobians at a linearisation point (x̄, ū) (friction at a
//! moving rate, see [`super::linearization_at`]), discretised by zero-order hold at the
//! control period, in deviations δx = x − x̄, δu = u − ū: δx⁺ = A δx + B δu + d, where the
//! drift d is f(x̄, ū) held over one period (zero at an equilibrium). Over the horizon N,
//! X = Φ δx₀ + Γ U + D with U = [δu₀ … δu_{N−1}].
//!
//! The point is the model's operating point, fixed (the QP's matrices never change), or —
//! with `relinearize` — the measured state and the input that holds the current reference,
//! at every step: paper 5's successive linearisation ("MPC-NSL"), which rebuilds the QP each
//! step (~0.1–0.6 ms) and removes the fixed model's steady-state offset without integral
//! action. The terminal weight stays the operating point's (see `Design::new` for why).
//!
//! Cost (`controller.cost`, see [`super::mpc_cost`]): `tracking` —
//! Σ_{k=1..N} q‖y_k − r_k‖² + Σ_{k=0..N−1} r‖u_k − u_s(r_k)‖² + s‖u_k − u_{k−1}‖² plus
//! ‖x_N − x_s(r_N)‖²_P, where (x_s, u_s) is the steady state that holds the reference
//! (as in [`super::lqr`]) and P solves the DARE, so the horizon's tail is priced as the LQR
//! would finish it, the reference previewed over the horizon; or `thesis` — paper 4's
//! eq. (4.1) on the angle, the joint rate and the bladder pressures' distance from the
//! targets (4.3), no terminal weight, the goal held over the horizon. Both are weighted
//! cost rows C_z x of the predicted state plus weighted inputs; the condensing below does
//! not know which.
//!
//! Constraints: input bounds, input-rate bounds |u_k − u_{k−1}| ≤ Δu_max (paper 4's
//! |ΔP_D| ≤ ΔP_max, paper 5's ΔU), and per-output bounds |y_k| ≤ y_max made soft by one
//! slack ε ≥ 0 priced linearly and quadratically, so a disturbed state never makes the QP
//! infeasible. With a control horizon N_u < N the input moves N_u times and is then held
//! (the decision variables are the N_u moves). One `Layout` places every variable and row;
//! the matrix, the bounds, the warm start's shift and the export all read it. The QP's matrices are fixed, so the solver's factorisations are reused; q, l,
//! u change per step, and each solve is warm-started from the previous solution (and active
//! set) shifted by one stage. Solver: the dual active-set method of
//! [`crate::solve::qp_active_set`] by default, ADMM ([`crate::solve::qp`]) as the option.

use super::mpc_cost::{integrator_increment, CostKind, RowTarget, StageCost};
use super::soft_models::{self, Disturbance, ModelKind, SoftModel};
use super::{ControlContext, Controller, Measurement, SolveStats};
use crate::identify::learned::{self, Dataset, EpochLoss, LearnedModel, TrainSettings, Trainer};
use crate::params::{ConfigError, Params};
use crate::plant::{output_matrix, Plant};
use crate::sim::{RefSample, Reference};
use crate::solve::qp::{residuals, QpResult, QpSettings, QpSolver, QpStatus, INF};
use crate::solve::qp_active_set::{ActiveSetQp, ActiveSetSettings};
use crate::solve::{
    discretize::{tustin, zoh},
    riccati::dare,
};
use nalgebra::{DMatrix, DVector};

crate::choice! {
    /// The QP solver behind the MPC (`cargo run --release -p qp-bench` prints both on paper 4's problem, beside Clarabel and OSQP).
    pub enum QpMethod {
        /// Dual active set (Goldfarb–Idnani) on the fixed P and A, warm-started from the
        /// previous step's active set: exact, and fastest at these sizes.
        ActiveSet = "active-set",
        /// ADMM (OSQP-style) with polishing: the first-order alternative, for comparison.
        Admm = "admm",
    }
}

crate::choice! {
    /// The input about which `relinearize` linearises (the state is always the measured one).
    pub enum RelinInput {
        /// The steady-state input that holds the current reference: the input the plan
        /// settles to, so the model is right where the horizon ends.
        Target = "target",
        /// The command in force (u_{k−1}). A transient command is a poor centre when the
        /// input's effect depends on the state (the pendulum's M(q)⁻¹τ: at the −4/−5 N·m of
        /// its first corrections A differs by 20%, and the loop falls within 2 s).
        Last = "last",
    }
}

/// The two solvers behind one interface: only q, l, u change between steps.
enum Backend {
    ActiveSet(Box<ActiveSetQp>),
    Admm(Box<QpSolver>),
}

impl Backend {
    fn update(
        &mut self,
        q: &DVector<f64>,
        l: &DVector<f64>,
        u: &DVector<f64>,
    ) -> Result<(), String> {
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
        /// Prediction horizon N (paper 4: 20 at 300 Hz).
        horizon: usize = 20, "steps", [1, 200];
        /// Control horizon N_u ≤ N: the input moves N_u times, then is held (0 = N, a move at
        /// every stage). Fewer moves, a smaller QP.
        control_horizon: usize = 0, "moves", [0, 200];
        /// The cost: `tracking` (output error Q, input deviation from the holding input R,
        /// input rate S, the DARE's terminal weight; every plant) or `thesis` (paper 4's
        /// eq. (4.1): Q on the angle error, R on the joint rate, S on each bladder pressure's
        /// distance from its target (4.3); antagonistic joints; see control::mpc_cost).
        cost: CostKind = CostKind::Tracking, "", [0.0, 0.0];
        /// Q: weight on the output (angle) error (paper 4's hand-tuned Q = 6.5).
        q: f64 = 6.5, "1/rad²", [0.0, 1e9];
        /// R: weight on the input's deviation from the holding input (`tracking`) or on the
        /// joint rate (`thesis`) (paper 4's hand-tuned R = 0.01).
        r: f64 = 0.01, "1/input²", [1e-12, 1e9];
        /// S: weight on the input rate (`tracking`) or on the pressures' distance from their
        /// targets (`thesis`) (paper 4's hand-tuned S = 0.0005).
        s: f64 = 0.0005, "1/input²", [0.0, 1e9];
        /// P_S of eq. (4.3), the base (stiffness) pressure of the targets (`thesis`). 10 psig:
        /// the thesis's stiffness runs operate around 10 psig (section 4.3).
        p_s: f64 = 10.0, "psi", [0.0, 1000.0];
        /// M of eq. (4.3): target pressure per radian of goal angle (`thesis`; the thesis gives
        /// no value). 12 psi/rad: near the rig's pressure-to-angle ratio in the linear range
        /// (K_s/β ≈ 1.2/0.09 = 13 psi/rad), and M·60° + P_S = 22.6 psi stays inside the
        /// 25 psig valve range.
        p_m: f64 = 12.0, "psi/rad", [0.0, 1e4];
        /// Amplitude of a sinusoid on P_S (section 4.3's variable stiffness, Figs. 4.6–4.8:
        /// 5 psi or 2.5 psi about 10 psig); 0 = a constant P_S.
        p_s_amplitude: f64 = 0.0, "psi", [0.0, 1000.0];
        /// Frequency of the P_S sinusoid (Fig. 4.6: 0.2 Hz).
        p_s_frequency: f64 = 0.2, "Hz", [0.0, 100.0];
        /// Input-rate bound per control step (one value = all inputs; 0 = none).
        slew_max: Vec<f64> = vec![0.0], "input/step", [0.0, 1e9];
        /// Output bound |y| ≤ y_max per output (soft; one value = all outputs; 0 = no bound
        /// on that output).
        y_max: Vec<f64> = vec![0.0], "rad", [0.0, 100.0];
        /// Price of violating the output bound (quadratic and linear in the slack).
        soft_weight: f64 = 1e4, "", [0.0, 1e12];
        /// Re-linearise about the measured state at every step (paper 5's successive
        /// linearisation; the QP's matrices are then rebuilt each step, ~0.1–0.6 ms) instead
        /// of once about the operating point. It removes the steady-state offset that `ki`
        /// exists for, so set ki = 0 with it: with both the loop over-corrects (paper 4's
        /// step sequence: cost 0.30 with ki = 0, 0.44 with ki = 2, overshoot 58%).
        relinearize: bool = false, "", [0, 0];
        /// The input a re-linearised design linearises about.
        relin_input: RelinInput = RelinInput::Target, "", [0.0, 0.0];
        /// Joint rate for linearising friction (see design_linearization).
        friction_rate: f64 = 0.5, "rad/s", [0.0, 100.0];
        /// QP solver.
        solver: QpMethod = QpMethod::ActiveSet, "", [0.0, 0.0];
        /// Most solver iterations per solve (ADMM steps, or active-set changes).
        max_iter: usize = 4000, "", [1, 1000000];
        /// ADMM tolerance (absolute and relative); the active set solves to rounding.
        eps: f64 = 1e-6, "", [1e-12, 1e-1];
        /// Integral action (paper 4 eq. 4.4–4.6): the reference is shifted by θ_int, which
        /// grows by k_i Δt E e^{−K_es|E|/Δt} per step (E = r − y; the thesis's K_i = k_i Δt),
        /// frozen while an input saturates (anti-windup). Removes the offset the linear
        /// model's mismatch leaves. 0 = off.
        ki: f64 = 0.0, "1/s", [0.0, 1e4];
        /// K_es of eq. (4.6): the gate that stops θ_int building while the error is large
        /// (0 = no gate; see control::mpc_cost::integrator_increment).
        kes: f64 = 0.0, "s/rad", [0.0, 1e6];
        /// The model: `plant` (the Jacobian of the controller's copy of the plant) or one of
        /// paper 4's identified joint models — `impedance2`, `impedance4`, `torque` (see
        /// control::soft_models; identified on a simulated bench at build time).
        model: ModelKind = ModelKind::Plant, "", [0.0, 0.0];
        /// Seed of the identification bench's sensor noise.
        id_seed: u64 = 1, "", [0, 9007199254740991u64];
        /// Factor on the bench sensors' noise (0.1°, 0.05 psi, 0.005 N·m; 0 = noise-free).
        id_noise: f64 = 1.0, "", [0.0, 100.0];
        /// Points per axis of the steady-state map's drain/fill grid (paper 4, Fig. 3.1).
        map_grid: usize = 11, "", [4, 41];
        /// Factor on the identified model's inertia I (paper 4 section 6.3's disturbed
        /// models: 1.5 in set 1). Identified models only.
        model_inertia: f64 = 1.0, "", [1e-3, 1e3];
        /// Factor on the identified model's damping K_d (section 6.3: 1.5 in set 1, 0.5 in
        /// set 2).
        model_k_d: f64 = 1.0, "", [1e-3, 1e3];
        /// Factor on the identified model's stiffness K_s (section 6.3: 1.5 in set 2).
        model_k_s: f64 = 1.0, "", [1e-3, 1e3];
        /// Paper 4 section 5.1 (King Louie): one single-joint MPC per joint of a soft arm,
        /// each on its own joint's model (identified with the other joints' pressures held)
        /// and blind to the others, as the thesis ran them (control::mpc_joints).
        independent_joints: bool = false, "", [0, 0];
        /// The learned model's hidden layers (paper 4 section 3.4 used 4 of 200 nodes; 2 of
        /// 16 train in about a second and fit this joint as well: identify::learned).
        nn_layers: usize = 2, "", [1, 4];
        /// Nodes per hidden layer of the learned model.
        nn_hidden: usize = 16, "", [2, 64];
        /// Most training epochs (Adam; training stops earlier once 25 epochs bring no better
        /// validation error).
        nn_epochs: usize = 300, "", [1, 5000];
        /// Seconds of randomised pressure steps the learned model is trained on (3.6 s of
        /// data per 100 network samples; 240 s gives ~7 000).
        nn_data: f64 = 240.0, "s", [10.0, 3600.0];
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
    /// The controller's nominal model (re-linearised at every step when asked).
    model: Box<dyn Plant>,
    n: usize,
    nu: usize,
    ny: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
    slew: Vec<f64>,
    period_s: f64,
    /// The design at the operating point, and the one in use (the same unless re-linearising).
    op: Design,
    d: Design,
    solver: Backend,
    /// Output bounds |y_o| ≤ y_max[o] (0 = none), per output.
    y_max: Vec<f64>,
    u_prev: DVector<f64>,
    /// Warm start: the shifted previous solution in absolute inputs (so it survives a change
    /// of linearisation point) and its shifted multipliers.
    warm: Option<(DVector<f64>, DVector<f64>)>,
    r: RefSample,
    last: Option<(DVector<f64>, DVector<f64>, DVector<f64>, QpResult)>,
    /// Integral-action shift of the reference.
    integ: DVector<f64>,
    /// The last QP did not solve; its command was the previous one.
    held: bool,
    /// How far the final clamp moved the QP's first move (largest over the inputs): the
    /// solver's own constraint violation, ~0 for a solved QP.
    clamped: f64,
    /// An identified model's states in the plant's state vector (None: the model is the
    /// plant's own copy, same states), and the buffer the measurement is projected into.
    state_map: Option<Vec<usize>>,
    xm: Vec<f64>,
    /// What the identification found (for the run's controller info).
    identified: Option<serde_json::Value>,
    /// The stage cost, and this step's pressure targets (eq. 4.3; `thesis` only).
    cost: StageCost,
    pt: Vec<f64>,
    /// `thesis`: the plant's bladder-pressure states of the first joint (for the pressure
    /// sum's distance from its targets' sum, section 4.3), that distance and this step's P_S.
    psum: Option<(usize, usize)>,
    psum_err: f64,
    p_s_now: f64,
    /// `thesis`: the controller's copy of the joint when the MPC runs on an identified model
    /// (None: `model` is that copy), for the joint stiffness signal, and that stiffness.
    joint_copy: Option<Box<dyn Plant>>,
    k_joint: f64,
}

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

/// The condensed QP's variables and constraint rows — the one description that the matrix
/// (`Design::new`), the bounds (`MpcLinear::vectors`), the warm start's shift and the export
/// all follow. Variables: the moves δu_0 … δu_{N_u−1} (stage k uses move min(k, N_u − 1)),
/// then the output bounds' slack ε. Rows, in blocks: one per move and input (input bounds),
/// one per move and slew-bounded input (rate bounds), two per stage and output when any
/// output has a bound (upper, lower; relaxed by ε), and ε ≥ 0 (ε = 0 without output bounds).
#[derive(Clone, Debug)]
struct Layout {
    n: usize,
    nc: usize,
    nu: usize,
    ny: usize,
    /// Inputs with a rate bound.
    rated: Vec<usize>,
    /// Whether output-bound rows are present.
    outputs: bool,
}

impl Layout {
    fn new(n: usize, nc: usize, nu: usize, ny: usize, slew: &[f64], y_max: &[f64]) -> Self {
        Self {
            n,
            nc,
            nu,
            ny,
            rated: (0..nu).filter(|&j| slew[j] > 0.0).collect(),
            outputs: y_max.iter().any(|&y| y > 0.0),
        }
    }
    /// Decision variables: moves, then the slack.
    fn nz(&self) -> usize {
        self.nc * self.nu + 1
    }
    fn slack(&self) -> usize {
        self.nc * self.nu
    }
    /// The move stage k uses.
    fn move_of(&self, k: usize) -> usize {
        k.min(self.nc - 1)
    }
    fn input_row(&self, i: usize, j: usize) -> usize {
        i * self.nu + j
    }
    fn rate_row(&self, i: usize, r: usize) -> usize {
        self.nc * self.nu + i * self.rated.len() + r
    }
    fn output_rows(&self, k: usize, o: usize) -> (usize, usize) {
        let base = self.nc * (self.nu + self.rated.len()) + 2 * (k * self.ny + o);
        (base, base + 1)
    }
    fn slack_row(&self) -> usize {
        self.nc * (self.nu + self.rated.len())
            + if self.outputs {
                2 * self.n * self.ny
            } else {
                0
            }
    }
    fn rows(&self) -> usize {
        self.slack_row() + 1
    }
    /// (first row, rows per stage, stages) of each block that shifts with time.
    fn blocks(&self) -> [(usize, usize, usize); 3] {
        [
            (0, self.nu, self.nc),
            (self.nc * self.nu, self.rated.len(), self.nc),
            (
                self.nc * (self.nu + self.rated.len()),
                if self.outputs { 2 * self.ny } else { 0 },
                self.n,
            ),
        ]
    }
}

/// One linearisation point (x̄, ū), its discrete affine model δx⁺ = A δx + B δu + d
/// (δx = x − x̄, δu = u − ū, d the drift f(x̄, ū) held over a period; d = 0 at an equilibrium),
/// the condensed QP's matrices, and the products each step's q, l, u need.
#[derive(Clone)]
struct Design {
    layout: Layout,
    /// Terminal weight P (DARE).
    pf: DMatrix<f64>,
    x_lin: DVector<f64>,
    u_lin: DVector<f64>,
    y_lin: DVector<f64>,
    /// The cost rows z = C_z x at the linearisation point, and how many there are per stage
    /// (the first ny are the outputs).
    z_lin: DVector<f64>,
    zr: usize,
    /// Hessian (½ zᵀ H z form) and constraint matrix of the QP.
    h: DMatrix<f64>,
    am: DMatrix<f64>,
    /// [C_zΦ₁; …; C_zΦ_N] (N·zr × nx) and the cost rows' response to the drift
    /// [C_zD₁; …; C_zD_N].
    cphi: DMatrix<f64>,
    cdrift: DVector<f64>,
    /// [C_zΓ₁; …; C_zΓ_N]ᵀ (N_u·nu × N·zr), Γ over the moves (the held tail folded in).
    cgt: DMatrix<f64>,
    /// Γ_Nᵀ P, Γ_Nᵀ P Φ_N and the drift's share of the terminal state D_N.
    gnpf: DMatrix<f64>,
    gnpf_phi: DMatrix<f64>,
    dn: DVector<f64>,
    /// Steady state holding reference offset ρ = r − ȳ: δx_s = tx ρ + sx, δu_s = tu ρ + su.
    tx: DMatrix<f64>,
    tu: DMatrix<f64>,
    sx: DVector<f64>,
    su: DVector<f64>,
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
fn singular(a: &DMatrix<f64>) -> bool {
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
    fn new(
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
        let (ac, bc) = super::linearization_at(model, x_lin, u_lin, p.friction_rate);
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
    fn target(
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
    fn hessian(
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
    fn constraint_matrix(layout: &Layout, cg: &DMatrix<f64>, zr: usize) -> DMatrix<f64> {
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

impl MpcLinear {
    /// The linear MPC behind a controller, if it is one (for its QP export).
    pub fn of(c: &dyn Controller) -> Option<&MpcLinear> {
        c.as_any()?.downcast_ref::<MpcLinear>()
    }

    fn nz(&self) -> usize {
        self.d.layout.nz()
    }

    fn backend(p: &MpcLinearParams, d: &Design) -> Result<Backend, String> {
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
    fn vectors(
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
    fn shift_duals(&self, y: &DVector<f64>) -> DVector<f64> {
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
    fn compute_on(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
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

impl Controller for MpcLinear {
    fn reset(&mut self, _x0: &[f64], u0: &[f64]) {
        // A fresh solver: the solvers keep state between solves (the active set's last guess,
        // ADMM's iterates and step size), and a run must not depend on what came before it
        // (the page calibrates its clock on a few solves first).
        self.d = self.op.clone();
        if let Ok(b) = Self::backend(&self.p, &self.d) {
            self.solver = b;
        }
        self.warm = None;
        self.last = None;
        self.held = false;
        self.clamped = 0.0;
        self.u_prev = DVector::from_column_slice(u0);
        self.integ.fill(0.0);
    }

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        // An identified model sees its own states of the measurement.
        let st = match &self.state_map {
            None => self.compute_on(m, r, u),
            Some(map) => {
                let mut xm = std::mem::take(&mut self.xm);
                for (k, &i) in map.iter().enumerate() {
                    xm[k] = m.x[i];
                }
                let mm = Measurement {
                    t: m.t,
                    x: &xm,
                    y: m.y,
                };
                let st = self.compute_on(&mm, r, u);
                self.xm = xm;
                st
            }
        };
        if let (Some((i0, i1)), Some(&(a, b))) = (self.psum, self.cost.pairs.first()) {
            // The measured pressures against the targets this step's solve used.
            self.psum_err = m.x[i0] + m.x[i1] - (self.pt[a] + self.pt[b]);
            let joint = self.joint_copy.as_deref().unwrap_or(self.model.as_ref());
            self.k_joint = joint_stiffness(joint, m.x, u);
        }
        st
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut j = self.p.to_json();
        j.insert("decision_variables".into(), self.nz().into());
        j.insert("constraints".into(), self.d.am.nrows().into());
        if let Some(id) = &self.identified {
            j.insert("identified".into(), id.clone());
        }
        j
    }

    fn as_any(&self) -> Option<&dyn std::any::Any> {
        Some(self)
    }

    // The exports serve the CLI only (keeps them out of the page's wasm).
    #[cfg(not(target_arch = "wasm32"))]
    fn qp_export(&self) -> Option<QpExport> {
        self.export()
    }

    /// `qp_objective`: the QP's optimum ½zᵀHz + qᵀz (the horizon's cost up to a term that
    /// no input changes, so it can be negative); `active_constraints`: how many constraint
    /// rows hold with a non-zero multiplier (input, rate or output bounds binding); `held`:
    /// 1 when the QP did not solve and the last command was kept; `clamped`: how far the
    /// final clamp to the input and rate bounds moved the QP's first move (its constraint
    /// violation, in input units).
    ///
    /// With the thesis's cost also `theta_int` (the integrator's shift of the first output's
    /// reference, eq. 4.6), `P_S`, `P_T0`, `P_T1` (the first joint's targets of eq. 4.3, in
    /// the plant's input order) and `P_sum_error` (the first joint's measured bladder
    /// pressures' sum minus its targets' sum: how well the stiffness pressure is followed,
    /// section 4.3) and `K_joint` (the first joint's stiffness −∂τ/∂θ, N·m/rad, of the
    /// controller's copy of the joint at the measured state and this command — what the
    /// pressure sum sets; see [`joint_stiffness`]).
    fn signal_names(&self) -> Vec<&'static str> {
        let mut v = vec!["qp_objective", "active_constraints", "held", "clamped"];
        if self.cost.kind == CostKind::Thesis {
            v.extend(["theta_int", "P_S", "P_T0", "P_T1"]);
            if self.psum.is_some() {
                v.extend(["P_sum_error", "K_joint"]);
            }
        }
        v
    }

    fn signals(&self, out: &mut [f64]) {
        if let Some((_, _, _, res)) = &self.last {
            out[0] = res.objective;
            out[1] = res.y.iter().filter(|y| y.abs() > 1e-9).count() as f64;
        }
        out[2] = self.held as u8 as f64;
        out[3] = self.clamped;
        if let Some(&(a, b)) = self.cost.pairs.first() {
            out[4] = self.integ[0];
            out[5] = self.p_s_now;
            out[6] = self.pt[a.min(b)];
            out[7] = self.pt[a.max(b)];
            if self.psum.is_some() {
                out[8] = self.psum_err;
                out[9] = self.k_joint;
            }
        }
    }
}

/// Section 3.4's network for the joint `bench`, trained to the end as `p` says.
pub fn learned_model(
    bench: &dyn Plant,
    p: &MpcLinearParams,
) -> Result<(LearnedModel, Vec<EpochLoss>), ConfigError> {
    let (data, s) = learning_setup(bench, p)?;
    learned::train(&data, s).map_err(|e| ConfigError::new("controller.nn_data", e))
}

/// A trainer for section 3.4's network on `bench`'s data, for callers that step it themselves
/// (the CLI's `train`, the page's worker).
pub fn learned_trainer(bench: &dyn Plant, p: &MpcLinearParams) -> Result<Trainer, ConfigError> {
    let (data, s) = learning_setup(bench, p)?;
    Trainer::new(&data, s).map_err(|e| ConfigError::new("controller.nn_data", e))
}

/// The bench data and training settings `p` asks for.
fn learning_setup(
    bench: &dyn Plant,
    p: &MpcLinearParams,
) -> Result<(Dataset, TrainSettings), ConfigError> {
    let data = soft_models::learning_data(bench, p.nn_data, p.id_noise, p.id_seed)?;
    let s = TrainSettings {
        hidden: p.nn_hidden,
        layers: p.nn_layers,
        max_epochs: p.nn_epochs,
        seed: p.id_seed,
        ..TrainSettings::default()
    };
    Ok((data, s))
}

/// The trainer [`build`] would use for `cfg`'s `learned` model: the bench is the controller's
/// model of the plant (`plant.*` and `model.*` keys), the settings its `controller.nn_*` and
/// `controller.id_*` keys. For the CLI's `train` and the page's training panel.
pub fn learned_trainer_for(cfg: &crate::config::RunConfig) -> Result<Trainer, ConfigError> {
    let cfg = crate::config::RunConfig {
        controller: "mpc-linear".into(),
        ..cfg.clone()
    };
    let r = cfg.resolve()?;
    let model_o: Vec<_> = r.plant.iter().chain(&r.model).cloned().collect();
    let bench = crate::plant::build(&cfg.plant, &model_o)?;
    let p = MpcLinearParams::from_overrides("controller", &r.controller)?;
    learned_trainer(bench.as_ref(), &p)
}

pub fn build(
    mut ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = MpcLinearParams::from_overrides("controller", o)?;
    if p.independent_joints {
        return super::mpc_joints::build(ctx, o);
    }
    let plant_info = &ctx.model.info().clone();
    if ctx.learned.is_some() && p.model != ModelKind::Learned {
        return Err(ConfigError::new(
            "controller.model",
            "learned weights were given: set controller.model=learned to use them",
        ));
    }

    // Paper 4's identified models: the bench experiments run on the controller's copy of the
    // plant, and the MPC works on the model's own states of the measurement.
    let (model, state_map, identified, joint_copy): (Box<dyn Plant>, _, _, _) = if p.model
        == ModelKind::Plant
    {
        let factors = [
            ("controller.model_inertia", p.model_inertia),
            ("controller.model_k_d", p.model_k_d),
            ("controller.model_k_s", p.model_k_s),
        ];
        if let Some((k, _)) = factors.iter().find(|(_, v)| *v != 1.0) {
            return Err(ConfigError::new(
                *k,
                "disturbs an identified model; set controller.model to impedance2, impedance4, torque or learned",
            ));
        }
        (ctx.model, None, None, None)
    } else {
        let (lo, hi) = ctx.model.input_limits();
        let mut id = soft_models::identify_joint_cached(
            ctx.model.as_ref(),
            p.map_grid,
            p.id_noise,
            p.id_seed,
        )?;
        if p.model == ModelKind::Learned {
            id.learned = Some(match ctx.learned.take() {
                Some(net) => net,
                None => learned_model(ctx.model.as_ref(), &p)?.0,
            });
        }
        let dist = Disturbance {
            inertia: p.model_inertia,
            k_d: p.model_k_d,
            k_s: p.model_k_s,
        };
        let sm = SoftModel::new(p.model, id, lo, hi, dist)?;
        let map = soft_models::state_map(sm.info(), ctx.model.info())?;
        let json = sm.to_json();
        (Box::new(sm), Some(map), Some(json), Some(ctx.model))
    };
    let info = model.info();
    let (nu, ny, n) = (info.nu(), info.ny(), p.horizon);
    let slew = super::per_item("controller.slew_max", &p.slew_max, nu, "input")?;
    let y_max = super::per_item("controller.y_max", &p.y_max, ny, "output")?;
    if p.control_horizon > n {
        return Err(ConfigError::new(
            "controller.control_horizon",
            format!("N_u = {} exceeds the horizon N = {n}", p.control_horizon),
        ));
    }
    let nc = if p.control_horizon == 0 {
        n
    } else {
        p.control_horizon
    };
    let layout = Layout::new(n, nc, nu, ny, &slew, &y_max);
    let cost = StageCost::new(
        p.cost,
        info,
        &model.effort_map(),
        &output_matrix(info),
        (p.q, p.r, p.s),
    )?;
    let (x_op, u_op) = model.operating_point();
    let d = Design::new(
        model.as_ref(),
        &p,
        &layout,
        &cost,
        ctx.period,
        &x_op,
        &u_op,
        None,
    )
    .map_err(|e| ConfigError::new("controller", e))?;
    let solver = MpcLinear::backend(&p, &d)
        .map_err(|e| ConfigError::new("controller", format!("QP setup failed: {e}")))?;
    let (lo, hi) = model.input_limits();
    let (lo, hi) = (lo.to_vec(), hi.to_vec());
    Ok(Box::new(MpcLinear {
        n,
        nu,
        ny,
        lo,
        hi,
        slew,
        period_s: ctx.period,
        solver,
        y_max,
        u_prev: DVector::from_vec(u_op),
        warm: None,
        r: RefSample::new(ny),
        last: None,
        integ: DVector::zeros(ny),
        held: false,
        clamped: 0.0,
        op: d.clone(),
        d,
        psum: match cost.pairs.first() {
            Some(&(a, b)) => {
                let pi = plant_info;
                let st = |j: usize| super::mpc_cost::pressure_state(pi, pi.inputs[j].name);
                st(a).zip(st(b))
            }
            None => None,
        },
        psum_err: 0.0,
        p_s_now: p.p_s,
        joint_copy,
        k_joint: 0.0,
        cost,
        pt: vec![0.0; nu],
        xm: vec![0.0; model.info().nx()],
        model,
        state_map,
        identified,
        p,
    }))
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::config::RunConfig;
    use crate::sim::Status;
    use crate::solve::qp_oracle as oracle;

    #[test]
    fn every_qp_of_a_run_matches_clarabel() {
        for solver in QpMethod::OPTIONS {
            for relin in ["false", "true"] {
                qps_of_a_run_match_clarabel(solver, relin);
            }
        }
    }

    fn qps_of_a_run_match_clarabel(solver: &str, relin: &str) {
        // Soft joint with slew and (soft) angle bounds active during a 30° step; with
        // re-linearisation every step's QP has new matrices.
        let cfg = RunConfig::new("soft-joint", "mpc-linear", "step")
            .with("controller.solver", solver)
            .with("controller.relinearize", relin)
            .with("controller.slew_max", "0.05")
            .with("controller.y_max", "0.6")
            .with("sim.duration", "0.3");
        let mut sim = cfg.build().unwrap();
        let mut checked = 0;
        while sim.step() {
            let mpc = MpcLinear::of(sim.controller()).unwrap();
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
                "{solver}, relinearize {relin}, step {checked}: {} vs {obj}",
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

    fn run(cfg: RunConfig) -> crate::report::RunResult {
        crate::report::run(cfg).unwrap()
    }

    /// A control horizon N_u < N: the QP has N_u moves (plus the slack), every QP of a run
    /// with one output bounded and the other not still matches Clarabel, the bound holds, and
    /// the loop still reaches the step.
    #[test]
    fn control_horizon_and_per_output_bounds() {
        let cfg = RunConfig::new("direct-drive", "mpc-linear", "multi-step")
            .with("sim.control_period", "0.001")
            .with("controller.control_horizon", "4")
            .with("controller.y_max", "1.02,0")
            .with("sim.duration", "1.5");
        let mut sim = cfg.build().unwrap();
        let (mut checked, mut bound_active) = (0, 0);
        while sim.step() {
            let e = MpcLinear::of(sim.controller()).unwrap().export().unwrap();
            assert_eq!(e.q.len(), 4 * 2 + 1, "four moves of two inputs, and ε");
            let dm = |rows: &Vec<Vec<f64>>| {
                DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
            };
            let res = QpResult {
                x: DVector::from_vec(e.x.clone()),
                y: DVector::zeros(e.l.len()),
                status: e.status,
                iterations: e.iterations,
                prim_res: e.prim_res,
                dual_res: e.dual_res,
                objective: e.objective,
                polished: false,
            };
            oracle::assert_agrees(
                &res,
                &dm(&e.p),
                &DVector::from_vec(e.q.clone()),
                &dm(&e.a),
                &DVector::from_vec(e.l.clone()),
                &DVector::from_vec(e.u.clone()),
            );
            // Output 2 (q2) has no bound: its rows stay open.
            let lay = &MpcLinear::of(sim.controller()).unwrap().d.layout;
            let (up, lo) = lay.output_rows(3, 1);
            assert!(e.u[up] >= INF && e.l[lo] <= -INF);
            let (up1, _) = lay.output_rows(0, 0);
            bound_active += (e.u[up1] < INF) as usize;
            checked += 1;
        }
        assert!(checked > 1000 && bound_active == checked);
        let (tr, _) = sim.into_trace();
        let q1_max = tr.state[0].iter().fold(f64::MIN, |m, v| m.max(*v));
        assert!(q1_max <= 1.02 + 0.01, "soft bound on q1 held: {q1_max}");
        // Both joints approach their steps (the fixed model's offset: 0.966 rad at 1.5 s) as
        // with a move at every stage.
        let full = run(RunConfig::new("direct-drive", "mpc-linear", "multi-step")
            .with("controller.y_max", "1.02,0")
            .with("sim.duration", "1.5"));
        for j in 0..2 {
            let (a, b) = (
                *tr.state[j].last().unwrap(),
                *full.trace.state[j].last().unwrap(),
            );
            assert!(
                (a - 1.0).abs() < 0.05 && (a - b).abs() < 1e-3,
                "joint {j}: {a} with N_u = 4, {b} with N_u = N"
            );
        }
        // N_u > N is refused, naming the field.
        let e = RunConfig::new("direct-drive", "mpc-linear", "step")
            .with("controller.control_horizon", "30")
            .build()
            .err()
            .unwrap();
        assert_eq!(e.field, "controller.control_horizon");
    }

    /// The thesis's cost as the QP prices it is eq. (4.1) written out here on the model's own
    /// discrete prediction: for random moves U, ½UᵀHU + qᵀU equals J(U) − J(0) with
    /// J = Σ_{k=1..N} Q(θ_goal − θ_k)² + R θ̇_k² + S Σ_i (P_{i,k} − P_{T,i})² (a model without
    /// pressure states: S on the commanded P_D over k = 0..N−1), P_T by eq. (4.3), on both
    /// sides of the joint and for a model with and without pressure states.
    #[test]
    fn thesis_cost_is_eq_4_1_on_the_models_prediction() {
        let (p_s, m_t, qw, rw, sw) = (9.0, 11.0, 6.5, 0.01, 0.0005);
        for (model, scenario) in [
            ("impedance2", "step"),
            ("impedance4", "step-sequence"),
            ("plant", "step"),
            ("torque", "step-sequence"),
        ] {
            let cfg = RunConfig::new("soft-joint", "mpc-linear", scenario)
                .with("controller.cost", "thesis")
                .with("controller.model", model)
                .with("controller.ki", "0")
                .with("controller.p_s", &p_s.to_string())
                .with("controller.p_m", &m_t.to_string());
            let mut sim = cfg.build().unwrap();
            let x = [0.2, -0.5, 14.0, 9.0, 0.01];
            let t = 1.0;
            let (c, scen) = sim.controller_and_reference();
            c.reset(&x, &[12.0, 11.0]);
            let mut u = [0.0; 2];
            c.compute(
                &Measurement {
                    t,
                    x: &x,
                    y: &x[..1],
                },
                scen,
                &mut u,
            );
            let mut rs = RefSample::new(1);
            scen.sample(t, &mut rs);
            let goal = rs.y[0];
            let pt = if goal >= 0.0 {
                [m_t * goal.abs() + p_s, p_s]
            } else {
                [p_s, m_t * goal.abs() + p_s]
            };
            let mpc = MpcLinear::of(c).unwrap();
            let e = mpc.export().unwrap();
            let d = &mpc.d;
            let md = mpc.model.as_ref();
            let (nx, nu, n) = (md.info().nx(), 2, mpc.n);
            let xm: Vec<f64> = match &mpc.state_map {
                Some(map) => map.iter().map(|&i| x[i]).collect(),
                None => x.to_vec(),
            };
            let (ac, bc) = super::super::linearization_at(
                md,
                d.x_lin.as_slice(),
                d.u_lin.as_slice(),
                mpc.p.friction_rate,
            );
            let mut f = vec![0.0; nx];
            md.f(
                d.x_lin.as_slice(),
                d.u_lin.as_slice(),
                &vec![0.0; md.info().nd()],
                &mut f,
            );
            let mut baug = DMatrix::zeros(nx, nu + 1);
            baug.columns_mut(0, nu).copy_from(&bc);
            baug.set_column(nu, &DVector::from_vec(f));
            let (a, bd, _) = discretize(mpc.p.model, &ac, &baug, mpc.period_s).unwrap();
            let names: Vec<&str> = md.info().states.iter().map(|s| s.name).collect();
            let idx = |n: &str| names.iter().position(|s| *s == n);
            let (ip0, ip1) = (idx("P0"), idx("P1"));
            // Eq. (4.1) along the prediction from the measured state with moves dU.
            let cost = |du: &[f64]| -> f64 {
                let mut dx = DVector::from_fn(nx, |i, _| xm[i] - d.x_lin[i]);
                let mut j = 0.0;
                for k in 0..n {
                    let uk: Vec<f64> = (0..nu).map(|i| d.u_lin[i] + du[k * nu + i]).collect();
                    if ip0.is_none() {
                        j += sw * ((uk[0] - pt[0]).powi(2) + (uk[1] - pt[1]).powi(2));
                    }
                    let mut ua = DVector::from_element(nu + 1, 1.0);
                    for i in 0..nu {
                        ua[i] = du[k * nu + i];
                    }
                    dx = &a * &dx + &bd * ua;
                    let xk = &dx + &d.x_lin;
                    j += qw * (goal - xk[0]).powi(2) + rw * xk[1].powi(2);
                    if let (Some(i0), Some(i1)) = (ip0, ip1) {
                        j += sw * ((xk[i0] - pt[0]).powi(2) + (xk[i1] - pt[1]).powi(2));
                    }
                }
                j
            };
            let nz = e.q.len();
            let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(7);
            let j0 = cost(&vec![0.0; n * nu]);
            for _ in 0..5 {
                let mut z = vec![0.0; nz];
                for v in z.iter_mut().take(n * nu) {
                    *v = rand::Rng::random_range(&mut rng, -3.0..3.0);
                }
                let qp: f64 = (0..nz)
                    .map(|i| {
                        e.q[i] * z[i] + 0.5 * z[i] * (0..nz).map(|j| e.p[i][j] * z[j]).sum::<f64>()
                    })
                    .sum();
                let dj = cost(&z[..n * nu]) - j0;
                assert!(
                    (qp - dj).abs() <= 1e-6 * dj.abs().max(1e-3),
                    "{model}: QP prices {qp}, eq. (4.1) {dj} (goal {goal})"
                );
            }
        }
    }

    #[test]
    fn relinearised_design_at_the_operating_point_is_the_fixed_design() {
        // At (x_op, u_op) with the operating point as anchor, every matrix is the same.
        let cfg = RunConfig::new("direct-drive", "mpc-linear", "multi-step");
        let sim = cfg.build().unwrap();
        let m = MpcLinear::of(sim.controller()).unwrap();
        let (x, u) = m.model.operating_point();
        let d = Design::new(
            m.model.as_ref(),
            &m.p,
            &m.op.layout,
            &m.cost,
            m.period_s,
            &x,
            &u,
            Some(&m.op),
        )
        .unwrap();
        let close = |a: &DMatrix<f64>, b: &DMatrix<f64>| {
            (a - b).abs().max() <= 1e-9 * b.abs().max().max(1.0)
        };
        assert!(close(&d.h, &m.op.h) && close(&d.am, &m.op.am) && close(&d.cgt, &m.op.cgt));
        assert!(d.cdrift.abs().max() <= 1e-12 && (&d.sx - &m.op.sx).abs().max() <= 1e-12);
    }

    #[test]
    fn relinearising_removes_the_fixed_models_offset() {
        // The PAM force (hybrid forearm) and the pressure-to-torque map (soft joint, no
        // integral action) are nonlinear, so the design linearised at the operating point
        // leaves a steady-state error after each step; successive linearisation removes it.
        let sse = |r: &crate::report::RunResult| {
            r.metrics.outputs[0]
                .mean_step
                .as_ref()
                .unwrap()
                .steady_state_error
                .abs()
        };
        for (plant, extra) in [
            ("hybrid-pam", &[][..]),
            ("soft-joint", &[("controller.ki", "0")][..]),
        ] {
            let mut base = RunConfig::new(plant, "mpc-linear", "step");
            for (k, v) in extra {
                base = base.with(k, v);
            }
            let fixed = run(base.clone());
            let relin = run(base.with("controller.relinearize", "true"));
            assert!(fixed.status == Status::Finished && relin.status == Status::Finished);
            assert!(
                sse(&relin) < 0.1 * sse(&fixed) && sse(&relin) < 1e-3,
                "{plant}: steady-state error {} (re-linearised) vs {} (fixed)",
                sse(&relin),
                sse(&fixed)
            );
            assert!(relin.metrics.cost < fixed.metrics.cost, "{plant}");
        }
    }

    #[test]
    fn relinearised_pendulum_holds_about_the_target_input_not_the_last_command() {
        // Paper 2's initial state. Linearised about the measured state and the holding input
        // the pendulum stays up; about its transient first commands (−4/−5 N·m, where M(q)⁻¹τ
        // changes A by ~20%) the loop falls — the reason `relin_input` defaults to target.
        let base = RunConfig::new("triple-pendulum", "mpc-linear", "regulate")
            .with("controller.relinearize", "true")
            .with("sim.duration", "5");
        let ok = run(base.clone());
        assert_eq!(ok.status, Status::Finished);
        let th = &ok.trace.state;
        let n = ok.trace.len();
        for j in 0..3 {
            assert!(
                th[j][n - 1].abs() < 0.01,
                "θ{} ends at {}",
                j + 1,
                th[j][n - 1]
            );
        }
        let last = run(base.with("controller.relin_input", "last"));
        assert!(
            matches!(&last.status, Status::Diverged { reason, .. } if reason.contains("fell")),
            "{:?}",
            last.status
        );
    }
}
