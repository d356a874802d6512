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
//! [`crate::solve::qp::active_set`] by default, ADMM ([`crate::solve::qp::admm`]) as the option.

mod backend;
mod build;
pub(crate) mod condense;
pub(crate) mod layout;
mod step;

use backend::Backend;
pub use build::{build, learned_model, learned_trainer};
use condense::Design;
pub use condense::{discretize, Discretization};
use layout::Layout;
pub use step::joint_stiffness;

use super::mpc_cost::{CostKind, StageCost};
use super::soft_models::ModelKind;
use super::{Controller, Measurement, SolveStats};
use crate::params::Params;
use crate::plant::Plant;
use crate::reference::{RefSample, Reference};
use crate::solve::qp::QpResult;
use nalgebra::DVector;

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

pub use crate::solve::qp::QpExport;

pub struct MpcLinear {
    pub(crate) p: MpcLinearParams,
    /// The controller's nominal model (re-linearised at every step when asked).
    pub(crate) model: Box<dyn Plant>,
    pub(crate) n: usize,
    nu: usize,
    ny: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
    slew: Vec<f64>,
    pub(crate) period_s: f64,
    /// The design at the operating point, and the one in use (the same unless re-linearising).
    pub(crate) op: Design,
    pub(crate) d: Design,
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
    pub(crate) state_map: Option<Vec<usize>>,
    xm: Vec<f64>,
    /// What the identification found (for the run's controller info).
    identified: Option<serde_json::Value>,
    /// The stage cost, and this step's pressure targets (eq. 4.3; `thesis` only).
    pub(crate) cost: StageCost,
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
    fn qp_exporter(&self) -> Option<&dyn super::QpExporter> {
        Some(self)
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

#[cfg(not(target_arch = "wasm32"))]
impl super::QpExporter for MpcLinear {
    fn qp_export(&self) -> Option<QpExport> {
        self.export()
    }
}
