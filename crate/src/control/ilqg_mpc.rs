//! `ilqg-mpc`: nonlinear MPC by iLQG on any plant (paper 1, section 2, eqs. (1)–(3); the
//! solver is [`crate::solve::ilqg`], the problem [`super::plant_ocp`]).
//!
//! Every control period the problem is solved from the measured state over N states of the
//! controller's model step Δt — Δt is the model's discretisation, not the control period:
//! paper 1's Table 1 strategies use 4–40 ms steps under one 4 ms control period. The first
//! input of the plan is applied for one control period and the problem solved again (so a
//! coarse plan's first input is held for one control period, never for all of Δt).
//!
//! Warm start: the previous plan shifted by the time elapsed since it was computed, in
//! model steps s = (t − t_prev)/Δt (0.2 for Coarse 20 ms): stage i starts from the previous
//! plan's input at i + s, interpolated linearly between its stages and held after its end.
//! With s = 1 (Fine 4 ms) this is the usual shift by one.
//!
//! Costs (`cost`): `tracking` — w_θ per output on the angle error, w_rate on the joint rates'
//! error, w_v on the inputs' distance from the operating-point input — for any plant; and
//! `paper1`, eq. (12)–(13): w_θ (θ − θ^d)² + w_p smin(P − P0, 0)² + w_τ (τ_p² + τ_m²) +
//! w_v (v_p² + v_m²), terminal eq. (12b). The paper does not say in which unit P enters
//! eq. (13). We use bar (`pressure_scale` = 10 per MPa): then γ = 0.1 bar = 10 kPa smooths
//! the floor over twice the wire's own slack width (5 kPa), and at the forearm's holding
//! pressure (~0.2 MPa, 1.5 bar above P0) the penalty is w_p · 2.8·10⁻⁶ — what a 0.08° angle
//! error costs. In MPa, γ = 0.1 would smooth over a sixth of the 0–0.6 MPa range and charge
//! w_p · 2.3·10⁻⁴ there, as much as a 0.75° error, pushing the PAM away from where it must
//! work; in kPa the floor would be a wall (a 5 kPa dip below P0 costs 750).
//!
//! A solve that ends at the iteration limit (paper 1: 50) applies its last accepted iterate:
//! unlike a QP iterate it satisfies the dynamics and bounds and costs no more than the warm
//! start. It is marked unsolved in the trace and counted, with `converged` = 0.

use super::plant_ocp::{OcpCost, PlantOcp};
use super::{per_item, ControlContext, Controller, Measurement, SolveStats};
use crate::params::{ConfigError, Params};
use crate::plant::Plant;
use crate::reference::{RefSample, Reference};
use crate::solve::ilqg::{Ilqg, IlqgReport, IlqgSettings, IlqgStatus};
use nalgebra::DVector;

crate::choice! {
    /// Paper 1's Table 1 strategies (200 ms horizon, 4 ms control period), or `custom` to use
    /// `step` and `horizon`.
    pub enum Strategy {
        Custom = "custom",
        /// Δt = 4 ms, N = 50.
        Fine4 = "fine-4ms",
        /// Δt = 8 ms, N = 25.
        Fine8 = "fine-8ms",
        /// Δt = 20 ms, N = 10.
        Coarse20 = "coarse-20ms",
        /// Δt = 40 ms, N = 5.
        Coarse40 = "coarse-40ms",
    }
}

crate::choice! {
    /// The stage cost.
    pub enum CostKind {
        /// Quadratic tracking: w_θ on output errors, w_rate on rate errors, w_v on inputs
        /// about the operating point. Any plant.
        Tracking = "tracking",
        /// Paper 1's eq. (12)–(13) (angle, pressure floor, actuator torques, voltages).
        Paper1 = "paper1",
    }
}

impl Strategy {
    /// (Δt, N) of Table 1.
    pub fn grid(self) -> Option<(f64, usize)> {
        match self {
            Strategy::Custom => None,
            Strategy::Fine4 => Some((0.004, 50)),
            Strategy::Fine8 => Some((0.008, 25)),
            Strategy::Coarse20 => Some((0.020, 10)),
            Strategy::Coarse40 => Some((0.040, 5)),
        }
    }
}

crate::params! {
    /// iLQG MPC settings (paper 1's values where it gives them).
    pub struct IlqgMpcParams {
        /// Table 1 strategy; `custom` uses `step` and `horizon`.
        strategy: Strategy = Strategy::Custom, "", [0, 0];
        /// Model step Δt of the prediction (custom strategy).
        step: f64 = 0.02, "s", [1e-4, 1.0];
        /// Number of predicted states N (N − 1 inputs; custom strategy).
        horizon: usize = 10, "states", [2, 500];
        /// RK4 steps per model step. Paper 1 discretises over Δt itself (eq. (1)); more
        /// sub-steps make a coarse model more accurate and slower.
        substeps: usize = 1, "", [1, 20];
        /// Stage cost.
        cost: CostKind = CostKind::Tracking, "", [0, 0];
        /// w_θ: weight on each output's error (paper 1: 40).
        w_theta: Vec<f64> = vec![40.0], "1/rad²", [0.0, 1e9];
        /// Weight on joint-rate errors (tracking cost only).
        w_rate: f64 = 0.0, "s²/rad²", [0.0, 1e9];
        /// w_v: weight on each input (paper 1: 0.002; tracking: about the operating point).
        w_v: Vec<f64> = vec![0.002], "1/input²", [0.0, 1e9];
        /// Factor on the terminal cost (1: eq. (12b), the stage's weights).
        w_terminal: f64 = 1.0, "", [0.0, 1e9];
        /// w_p: pressure-floor weight (paper1 cost; paper 1: 30).
        w_p: f64 = 30.0, "", [0.0, 1e9];
        /// w_τ: actuator-torque weight (paper1 cost; paper 1: 0.1).
        w_tau: f64 = 0.1, "1/(N·m)²", [0.0, 1e9];
        /// γ of smin, eq. (13), in the cost's pressure unit (paper 1: 0.1).
        gamma: f64 = 0.1, "bar", [1e-9, 1e3];
        /// Factor from MPa to the cost's pressure unit: 10 = bar (see the module docs).
        pressure_scale: f64 = 10.0, "1/MPa", [1e-6, 1e6];
        /// Most iLQG iterations per solve (paper 1: 50).
        max_iter: usize = 50, "", [1, 1000];
        /// Stop when an accepted step lowers the cost by less than this fraction (paper 1: 5e-4).
        tol: f64 = 5e-4, "", [0.0, 1.0];
        /// Initial Levenberg–Marquardt regularisation μ of a solve.
        reg_init: f64 = 1e-6, "", [0.0, 1e10];
        /// Below this μ is set to 0.
        reg_min: f64 = 1e-6, "", [0.0, 1e6];
        /// Above this the solve gives up.
        reg_max: f64 = 1e10, "", [1.0, 1e20];
        /// Δ₀ of Tassa's regularisation schedule.
        reg_factor: f64 = 1.6, "", [1.01, 100.0];
        /// 1 = hold this input at 0 (one value per input, or one for all): paper 1's PAM-only
        /// baseline is `1,0` on the forearm (v_m = 0).
        input_off: Vec<f64> = vec![0.0], "", [0.0, 1.0];
    }
}

/// Iterations allowed to the untimed first solve.
pub const PREPARE_ITER: usize = 500;

/// One iLQG problem with its solver and warm start: the building block of `ilqg-mpc` and
/// both stages of `two-stage-mpc`.
pub struct IlqgStage {
    pub ocp: PlantOcp,
    pub solver: Ilqg,
    pub report: Option<IlqgReport>,
    /// Time of the last solve (for the shift).
    last_t: Option<f64>,
    prev: Vec<DVector<f64>>,
    /// μ the next solve starts from, and the configured starting μ.
    reg: f64,
    reg_init: f64,
}

impl IlqgStage {
    pub fn new(ocp: PlantOcp, settings: IlqgSettings) -> Self {
        use crate::solve::ilqg::Problem;
        let solver = Ilqg::new(ocp.nx(), ocp.nu(), ocp.horizon(), settings);
        Self {
            prev: solver.us.clone(),
            reg: settings.reg_init,
            reg_init: settings.reg_init,
            solver,
            ocp,
            report: None,
            last_t: None,
        }
    }

    /// Clear the warm start: every stage starts from `u`.
    pub fn reset(&mut self, u: &[f64]) {
        for s in &mut self.solver.us {
            s.copy_from_slice(u);
        }
        self.last_t = None;
        self.report = None;
        self.reg = self.reg_init;
    }

    /// Shift the warm start to time t (see the module docs).
    fn shift(&mut self, t: f64) {
        let Some(t0) = self.last_t else { return };
        let s = ((t - t0) / self.ocp.dt).max(0.0);
        if s == 0.0 {
            return;
        }
        let m = self.solver.us.len();
        for (p, u) in self.prev.iter_mut().zip(&self.solver.us) {
            p.copy_from(u);
        }
        for i in 0..m {
            let a = i as f64 + s;
            let lo = (a.floor() as usize).min(m - 1);
            let hi = (lo + 1).min(m - 1);
            let w = (a - a.floor()).min(1.0);
            let w = if a.floor() as usize >= m - 1 { 0.0 } else { w };
            let u = &mut self.solver.us[i];
            u.copy_from(&self.prev[lo]);
            u.axpy(w, &self.prev[hi], 1.0 - w);
        }
    }

    /// Solve at time t from state x (the decision states of the problem).
    pub fn solve(&mut self, t: f64, x: &[f64]) -> IlqgReport {
        self.shift(t);
        self.solver.settings.reg_init = self.reg.max(self.solver.settings.reg_min);
        let rep = self.solver.solve(&mut self.ocp, x);
        // The next solve starts from the μ this one ended with (a hard problem stays
        // regularised), or afresh after a solve that gave up.
        self.reg = if rep.status == IlqgStatus::RegularisationLimit {
            self.reg_init
        } else {
            rep.reg
        };
        self.last_t = Some(t);
        self.report = Some(rep);
        rep
    }

    /// A cold solve at t run to convergence (up to [`PREPARE_ITER`] iterations), to warm-start
    /// the first timed one.
    pub fn prepare(&mut self, t: f64, x: &[f64]) {
        let keep = self.solver.settings.max_iter;
        self.solver.settings.max_iter = keep.max(PREPARE_ITER);
        self.solve(t, x);
        self.solver.settings.max_iter = keep;
    }

    // The exports serve the CLI only (keeps them out of the page's wasm).
    #[cfg(not(target_arch = "wasm32"))]
    /// The problem solved last and its solution, in `export-ocp`'s form.
    pub fn export(&self, cost_kind: CostKind) -> serde_json::Value {
        use crate::solve::ilqg::Problem;
        use serde_json::json;
        let o = &self.ocp;
        let c = &o.cost;
        let rows = |v: &[DVector<f64>]| v.iter().map(|x| x.as_slice().to_vec()).collect::<Vec<_>>();
        let m = self.solver.us.len();
        let (lo, hi): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (0..m)
            .map(|i| {
                let (l, h) = o.input_bounds(i);
                (l.to_vec(), h.to_vec())
            })
            .unzip();
        let rep = self.report;
        json!({
            "t": self.last_t,
            "x0": self.solver.xs[0].as_slice(),
            "dt": o.dt,
            "N": o.horizon(),
            "substeps": o.substeps,
            "u_min": if lo.windows(2).all(|w| w[0] == w[1]) { json!(lo[0]) } else { json!(lo) },
            "u_max": if hi.windows(2).all(|w| w[0] == w[1]) { json!(hi[0]) } else { json!(hi) },
            "reference": o.refs.iter().map(|r| r.y.clone()).collect::<Vec<_>>(),
            "cost": {
                "kind": cost_kind.as_str(),
                "weights": {"w_theta": c.w_y, "w_rate": c.w_rate, "w_v": c.w_u, "u_ref": c.u_ref, "w_tau": c.w_tau, "w_p": c.w_p, "w_terminal": c.terminal},
                "gamma": c.gamma,
                "p0": c.p0,
                "pressure_states": c.pressure_states,
                "pressure_scale": c.p_scale,
                "pressure_unit": pressure_unit(c.p_scale),
            },
            "U": rows(&self.solver.us),
            "X": rows(&self.solver.xs),
            "objective": rep.map(|r| r.cost),
            "iterations": rep.map(|r| r.iterations),
            "status": rep.map(|r| r.status),
        })
    }

    /// Sample the reference at the N stage times from t.
    pub fn preview(&mut self, t: f64, r: &dyn Reference) {
        let dt = self.ocp.dt;
        for (i, s) in self.ocp.refs.iter_mut().enumerate() {
            r.sample(t + i as f64 * dt, s);
        }
    }
}

/// The cost weights for a model and these parameters; `fast` chooses the fine stage's form
/// (input weights on the fast inputs' deviations, pulled to zero).
pub(crate) fn ocp_cost(
    p: &IlqgMpcParams,
    model: &dyn Plant,
    n_dec_inputs: usize,
    fast: bool,
) -> Result<OcpCost, ConfigError> {
    let info = model.info();
    let w_y = per_item("controller.w_theta", &p.w_theta, info.ny(), "output")?;
    let w_u = per_item(
        "controller.w_v",
        &p.w_v,
        if fast { n_dec_inputs } else { info.nu() },
        "input",
    )?;
    let paper1 = p.cost == CostKind::Paper1;
    let (_, u_op) = model.operating_point();
    let pressure_states: Vec<usize> = if paper1 {
        info.states
            .iter()
            .enumerate()
            .filter(|(_, s)| s.unit == "MPa")
            .map(|(i, _)| i)
            .collect()
    } else {
        vec![]
    };
    if paper1 && pressure_states.is_empty() {
        return Err(ConfigError::new(
            "controller.cost",
            format!(
                "paper1 is paper 1's cost for a PAM actuator; '{}' has no pressure state in MPa",
                info.id
            ),
        ));
    }
    let p0 = model
        .params_json()
        .get("p0")
        .and_then(|v| v.as_f64())
        .unwrap_or(0.0);
    Ok(OcpCost {
        w_y,
        w_rate: if paper1 { 0.0 } else { p.w_rate },
        u_ref: if paper1 || fast {
            vec![0.0; w_u.len()]
        } else {
            u_op
        },
        w_u,
        w_tau: if paper1 { p.w_tau } else { 0.0 },
        w_p: if paper1 { p.w_p } else { 0.0 },
        pressure_states,
        p0,
        gamma: p.gamma,
        p_scale: p.pressure_scale,
        terminal: p.w_terminal,
    })
}

pub(crate) fn settings(p: &IlqgMpcParams) -> IlqgSettings {
    IlqgSettings {
        max_iter: p.max_iter,
        tol: p.tol,
        reg_init: p.reg_init,
        reg_min: p.reg_min,
        reg_max: p.reg_max,
        reg_factor: p.reg_factor,
        ..Default::default()
    }
}

/// Most RK4 steps × iterations one solve may take (N × substeps × max_iter): about a
/// second of work at worst; beyond it a configuration is refused rather than left to stall a
/// run (the page's worker would stop answering for minutes).
pub const MAX_SOLVE_WORK: f64 = 2e6;

pub(crate) fn check_work(
    n: usize,
    substeps: usize,
    max_iter: usize,
    field: &str,
) -> Result<(), ConfigError> {
    let w = (n * substeps * max_iter) as f64;
    if w > MAX_SOLVE_WORK {
        return Err(ConfigError::new(
            field,
            format!("N × substeps × max_iter = {n} × {substeps} × {max_iter} = {w:.0} RK4 steps per solve at worst, over the {MAX_SOLVE_WORK:.0} a control period can afford; lower the horizon, substeps or max_iter"),
        ));
    }
    Ok(())
}

/// The model step and horizon the parameters resolve to.
pub fn grid(p: &IlqgMpcParams) -> (f64, usize) {
    p.strategy.grid().unwrap_or((p.step, p.horizon))
}

/// Input bounds with the `input_off` inputs pinned to 0.
pub(crate) fn bounds(
    p: &IlqgMpcParams,
    model: &dyn Plant,
) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
    let (lo, hi) = model.input_limits();
    let off = per_item("controller.input_off", &p.input_off, lo.len(), "input")?;
    let (mut lo, mut hi) = (lo.to_vec(), hi.to_vec());
    for i in 0..lo.len() {
        if off[i] >= 0.5 {
            if lo[i] > 0.0 || hi[i] < 0.0 {
                return Err(ConfigError::new(
                    "controller.input_off",
                    format!(
                        "input {} cannot be held at 0: its limits are [{}, {}]",
                        model.info().inputs[i].name,
                        lo[i],
                        hi[i]
                    ),
                ));
            }
            lo[i] = 0.0;
            hi[i] = 0.0;
        }
    }
    Ok((lo, hi))
}

pub struct IlqgMpc {
    p: IlqgMpcParams,
    pub stage: IlqgStage,
    lo: Vec<f64>,
    hi: Vec<f64>,
    n: usize,
    nvar: usize,
}

impl Controller for IlqgMpc {
    fn reset(&mut self, _x0: &[f64], u0: &[f64]) {
        let u: Vec<f64> = u0
            .iter()
            .zip(self.lo.iter().zip(&self.hi))
            .map(|(v, (l, h))| v.clamp(*l, *h))
            .collect();
        self.stage.reset(&u);
    }

    fn prepare(&mut self, m: &Measurement, r: &dyn Reference) {
        self.stage.preview(m.t, r);
        self.stage.prepare(m.t, m.x);
    }

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        self.stage.preview(m.t, r);
        let rep = self.stage.solve(m.t, m.x);
        if rep.status == IlqgStatus::NonFinite {
            // Hold the command in force; the trace marks the step.
            return SolveStats {
                iterations: 0,
                unsolved: true,
                work: self.n as f64 * self.nvar as f64,
            };
        }
        u.copy_from_slice(self.stage.solver.us[0].as_slice());
        SolveStats {
            iterations: rep.iterations as u32,
            unsolved: rep.status != IlqgStatus::Converged,
            work: (rep.stage_passes * self.nvar) as f64,
        }
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut j = self.p.to_json();
        j.insert("model_step".into(), self.stage.ocp.dt.into());
        j.insert("N".into(), self.n.into());
        j.insert(
            "horizon_s".into(),
            ((self.n - 1) as f64 * self.stage.ocp.dt).into(),
        );
        j.insert(
            "pressure_unit".into(),
            pressure_unit(self.p.pressure_scale).into(),
        );
        j
    }

    fn signal_names(&self) -> Vec<&'static str> {
        SIGNALS.to_vec()
    }

    fn signals(&self, out: &mut [f64]) {
        report_signals(self.stage.report.as_ref(), out);
    }

    fn running_cost(&mut self, x: &[f64], u: &[f64], r: &RefSample) -> Option<f64> {
        Some(self.stage.ocp.running_cost(x, u, r))
    }

    fn as_any(&self) -> Option<&dyn std::any::Any> {
        Some(self)
    }

    // The exports serve the CLI only (keeps them out of the page's wasm).
    #[cfg(not(target_arch = "wasm32"))]
    fn ocp_exporter(&self) -> Option<&dyn super::OcpExporter> {
        Some(self)
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl super::OcpExporter for IlqgMpc {
    fn ocp_export(&self) -> Option<serde_json::Value> {
        Some(self.stage.export(self.p.cost))
    }
}

/// The iLQG signals every iLQG controller reports.
pub(crate) const SIGNALS: &[&str] = &[
    "ilqg_iterations",
    "ilqg_cost",
    "expected_reduction",
    "actual_reduction",
    "converged",
];

/// A solve whose initial rollout leaves the model's domain (`NonFinite`: the command in force
/// is held and the step marked unsolved) reports zeros, as does the time before any solve: a
/// non-finite number in a finished run's record would claim a divergence that did not happen.
pub(crate) fn report_signals(rep: Option<&IlqgReport>, out: &mut [f64]) {
    let Some(r) = rep.filter(|r| r.status != IlqgStatus::NonFinite) else {
        out.iter_mut().for_each(|v| *v = 0.0);
        return;
    };
    out[0] = r.iterations as f64;
    out[1] = r.cost;
    out[2] = r.expected_reduction;
    out[3] = r.actual_reduction;
    out[4] = (r.status == IlqgStatus::Converged) as u8 as f64;
}

/// The name of the cost's pressure unit.
pub(crate) fn pressure_unit(scale: f64) -> String {
    match scale {
        s if s == 10.0 => "bar".into(),
        s if s == 1.0 => "MPa".into(),
        s if s == 1000.0 => "kPa".into(),
        s => format!("{s} × MPa"),
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = IlqgMpcParams::from_overrides("controller", o)?;
    if p.strategy != Strategy::Custom {
        // The last override of a key wins; a grid set after a named strategy contradicts it.
        let last_strategy = o.iter().rposition(|(k, _)| k == "strategy");
        if let Some((k, _)) = o
            .iter()
            .enumerate()
            .find(|(i, (k, _))| (k == "step" || k == "horizon") && Some(*i) > last_strategy)
            .map(|(_, kv)| kv)
        {
            return Err(ConfigError::new(
                format!("controller.{k}"),
                format!("strategy '{}' fixes the model step and horizon (Table 1); set controller.strategy=custom to choose them", p.strategy.as_str()),
            ));
        }
    }
    let (dt, n) = grid(&p);
    check_work(n, p.substeps, p.max_iter, "controller.horizon")?;
    let model = ctx.model;
    let (lo, hi) = bounds(&p, model.as_ref())?;
    let cost = ocp_cost(&p, model.as_ref(), lo.len(), false)?;
    let info = model.info().clone();
    let nvar = info.nx() + info.nu();
    let ocp = PlantOcp::new(model, dt, p.substeps, n, cost, None, lo.clone(), hi.clone());
    let stage = IlqgStage::new(ocp, settings(&p));
    Ok(Box::new(IlqgMpc {
        p,
        stage,
        lo,
        hi,
        n,
        nvar,
    }))
}
