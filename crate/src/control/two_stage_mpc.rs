//! `two-stage-mpc`: paper 1's two-stage MPC by singular perturbation (section 3, eqs. (4)–(11)).
//!
//! Every control period, two iLQG problems ([`super::ilqg_mpc::IlqgStage`]):
//! 1. Coarse (eq. (4)): the full model over N_c states of Δt_c (paper 1: 20 ms, N_c = 10),
//!    cost eq. (12), from the measured state.
//! 2. Fine (eq. (7)): the fast subsystem eq. (11) over N_f states of Δt_f (4 ms, N_f = 20).
//!    The coarse optimum is held over M = Δt_c/Δt_f fine steps (eq. (6)): fine stage j uses
//!    coarse stage ⌊j Δt_f / Δt_c⌋'s state and input. The slow states (the pressure) are
//!    frozen at it (Ṗ = 0, eq. (11a)), the slow input (v_p) is held at it, and the decision
//!    variables are the fast states (θ, θ̇) from their measured values and the deviation
//!    v = v_m − ṽ_m* of the fast input, bounded so that ṽ_m* + v stays within ±5 V. Its cost is
//!    eq. (12)'s with the voltage term on v instead of the voltages (section 4: "the
//!    immediate cost includes the deviation of the fast control input").
//!
//! The applied input is eq. (9): u = [ṽ_m,0* + v_0*, ṽ_p,0*]. Which states are slow and which
//! inputs fast comes from the plant ([`crate::plant::PlantInfo::time_scales`]); only the PAM
//! forearm declares a split.

use super::ilqg_mpc::{self, IlqgMpcParams, IlqgStage};
use super::plant_ocp::{FastSpec, PlantOcp};
use super::{ControlContext, Controller, Measurement, SolveStats};
use crate::params::{ConfigError, ParamSpec, Params};
use crate::plant::PlantInfo;
use crate::reference::{RefSample, Reference};
use crate::solve::ilqg::IlqgStatus;

crate::params! {
    /// The two grids (paper 1, Table 1: Δt_f = 4 ms, N_f = 20, Δt_c = 20 ms, N_c = 10).
    pub struct TwoStageGrid {
        /// Coarse model step Δt_c.
        coarse_step: f64 = 0.02, "s", [1e-4, 1.0];
        /// Coarse states N_c.
        coarse_horizon: usize = 10, "states", [2, 500];
        /// Fine model step Δt_f.
        fine_step: f64 = 0.004, "s", [1e-4, 1.0];
        /// Fine states N_f.
        fine_horizon: usize = 20, "states", [2, 500];
    }
}

/// The cost and solver settings shared with `ilqg-mpc` (its strategy, grid and `input_off`
/// do not apply here).
const NOT_SHARED: &[&str] = &["strategy", "step", "horizon", "input_off"];

/// Both parameter sets, as the schema lists them.
pub fn specs() -> Vec<ParamSpec> {
    let mut v = TwoStageGrid::specs();
    v.extend(
        IlqgMpcParams::specs()
            .into_iter()
            .filter(|s| !NOT_SHARED.contains(&s.key)),
    );
    v
}

pub fn supports(info: &PlantInfo) -> Result<(), String> {
    match &info.time_scales {
        Some(_) => Ok(()),
        None => Err(format!(
            "needs a slow/fast split of the model (singular perturbation, paper 1 eq. (5)); '{}' declares none",
            info.id
        )),
    }
}

pub struct TwoStageMpc {
    grid: TwoStageGrid,
    p: IlqgMpcParams,
    pub coarse: IlqgStage,
    pub fine: IlqgStage,
    fast_states: Vec<usize>,
    fast_inputs: Vec<usize>,
    /// Fine stage j → coarse stage.
    hold: Vec<usize>,
    nx: usize,
    z0: Vec<f64>,
    v0: Vec<f64>,
    /// The last input by eq. (9).
    applied: Vec<f64>,
}

impl TwoStageMpc {
    /// Hold the coarse plan on the fine grid (eq. (6)) and hand it to the fine problem.
    fn refresh_fine(&mut self) {
        let (xs, us) = (&self.coarse.solver.xs, &self.coarse.solver.us);
        self.fine.ocp.refreeze(&self.hold, xs, us);
    }
}

impl Controller for TwoStageMpc {
    fn reset(&mut self, _x0: &[f64], u0: &[f64]) {
        self.coarse.reset(u0);
        self.fine.reset(&vec![0.0; self.fast_inputs.len()]);
    }

    fn prepare(&mut self, m: &Measurement, r: &dyn Reference) {
        self.coarse.preview(m.t, r);
        self.coarse.prepare(m.t, m.x);
        self.refresh_fine();
        self.fine.preview(m.t, r);
        let z0: Vec<f64> = self.fast_states.iter().map(|&s| m.x[s]).collect();
        self.fine.prepare(m.t, &z0);
    }

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        self.coarse.preview(m.t, r);
        let rc = self.coarse.solve(m.t, m.x);
        if rc.status == IlqgStatus::NonFinite {
            return SolveStats {
                iterations: 0,
                unsolved: true,
                work: 1.0,
            };
        }
        self.refresh_fine();
        self.fine.preview(m.t, r);
        for (z, &s) in self.z0.iter_mut().zip(&self.fast_states) {
            *z = m.x[s];
        }
        let z0 = self.z0.clone();
        let rf = self.fine.solve(m.t, &z0);
        // Eq. (9): the coarse first input, its fast entries corrected by the fine v*_0.
        u.copy_from_slice(self.coarse.solver.us[0].as_slice());
        let v_ok = rf.status != IlqgStatus::NonFinite;
        for (k, &i) in self.fast_inputs.iter().enumerate() {
            self.v0[k] = if v_ok { self.fine.solver.us[0][k] } else { 0.0 };
            u[i] += self.v0[k];
        }
        self.applied.clear();
        self.applied.extend_from_slice(u);
        let nf = self.fast_states.len() + self.fast_inputs.len();
        SolveStats {
            iterations: (rc.iterations + rf.iterations) as u32,
            unsolved: rc.status != IlqgStatus::Converged || rf.status != IlqgStatus::Converged,
            work: (rc.stage_passes * (self.nx + u.len()) + rf.stage_passes * nf) as f64,
        }
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut j = self.grid.to_json();
        j.extend(
            self.p
                .to_json()
                .into_iter()
                .filter(|(k, _)| !NOT_SHARED.contains(&k.as_str())),
        );
        j.insert(
            "M".into(),
            (self.grid.coarse_step / self.grid.fine_step).into(),
        );
        j.insert(
            "pressure_unit".into(),
            ilqg_mpc::pressure_unit(self.p.pressure_scale).into(),
        );
        j
    }

    fn signal_names(&self) -> Vec<&'static str> {
        vec![
            "coarse_iterations",
            "coarse_cost",
            "coarse_expected_reduction",
            "coarse_actual_reduction",
            "coarse_converged",
            "fine_iterations",
            "fine_cost",
            "fine_expected_reduction",
            "fine_actual_reduction",
            "fine_converged",
            "fine_correction",
        ]
    }

    fn signals(&self, out: &mut [f64]) {
        ilqg_mpc::report_signals(self.coarse.report.as_ref(), &mut out[0..5]);
        ilqg_mpc::report_signals(self.fine.report.as_ref(), &mut out[5..10]);
        out[10] = self.v0.first().copied().unwrap_or(0.0);
    }

    fn running_cost(&mut self, x: &[f64], u: &[f64], r: &RefSample) -> Option<f64> {
        Some(self.coarse.ocp.running_cost(x, u, r))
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
impl super::OcpExporter for TwoStageMpc {
    /// The coarse problem, with the fine one under `fine` (its states are the fast ones, its
    /// inputs the deviations v, `frozen` the full state each stage's slow entries come from and
    /// `base_u` the coarse input it corrects).
    fn ocp_export(&self) -> Option<serde_json::Value> {
        let mut j = self.coarse.export(self.p.cost);
        let mut f = self.fine.export(self.p.cost);
        if let Some(spec) = self.fine.ocp.fast() {
            f["fast_states"] = serde_json::json!(spec.states);
            f["fast_inputs"] = serde_json::json!(spec.inputs);
            f["frozen"] = serde_json::json!(spec.frozen);
            f["base_u"] = serde_json::json!(spec.base_u);
        }
        j["fine"] = f;
        j["applied"] = serde_json::json!(self.applied);
        Some(j)
    }
}

pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let grid_keys: Vec<&str> = TwoStageGrid::specs().iter().map(|s| s.key).collect();
    let (go, po): (Vec<_>, Vec<_>) = o
        .iter()
        .cloned()
        .partition(|(k, _)| grid_keys.contains(&k.as_str()));
    if let Some((k, _)) = po.iter().find(|(k, _)| NOT_SHARED.contains(&k.as_str())) {
        return Err(ConfigError::new(
            format!("controller.{k}"),
            "not a two-stage-mpc parameter (its grids are coarse_step, coarse_horizon, fine_step, fine_horizon)",
        ));
    }
    let grid = TwoStageGrid::from_overrides("controller", &go)?;
    let p = IlqgMpcParams::from_overrides("controller", &po)?;
    ilqg_mpc::check_work(
        grid.coarse_horizon,
        p.substeps,
        p.max_iter,
        "controller.coarse_horizon",
    )?;
    ilqg_mpc::check_work(
        grid.fine_horizon,
        p.substeps,
        p.max_iter,
        "controller.fine_horizon",
    )?;
    let ratio = grid.coarse_step / grid.fine_step;
    if ratio < 1.0 - 1e-9 {
        return Err(ConfigError::new(
            "controller.fine_step",
            format!(
                "the fine step ({} s) must not exceed the coarse step ({} s)",
                grid.fine_step, grid.coarse_step
            ),
        ));
    }
    let fine_model = ctx.another_model()?;
    let model = ctx.model;
    let info = model.info().clone();
    let ts = info
        .time_scales
        .clone()
        .ok_or_else(|| ConfigError::new("controller", supports(&info).unwrap_err()))?;
    let (lo, hi) = model.input_limits();
    let (lo, hi) = (lo.to_vec(), hi.to_vec());
    let fast_states: Vec<usize> = (0..info.nx())
        .filter(|s| !ts.slow_states.contains(s))
        .collect();
    let coarse_cost = ilqg_mpc::ocp_cost(&p, model.as_ref(), lo.len(), false)?;
    let fine_cost = ilqg_mpc::ocp_cost(&p, model.as_ref(), ts.fast_inputs.len(), true)?;
    let coarse_ocp = PlantOcp::new(
        model,
        grid.coarse_step,
        p.substeps,
        grid.coarse_horizon,
        coarse_cost,
        None,
        lo.clone(),
        hi.clone(),
    );
    let hold: Vec<usize> = (0..grid.fine_horizon)
        .map(|j| ((j as f64 * grid.fine_step / grid.coarse_step) + 1e-9).floor() as usize)
        .collect();
    let (x_op, u_op) = coarse_ocp.model.operating_point();
    let spec = FastSpec {
        states: fast_states.clone(),
        inputs: ts.fast_inputs.clone(),
        slow: ts.slow_states.clone(),
        frozen: vec![x_op; grid.fine_horizon],
        base_u: vec![u_op; grid.fine_horizon],
    };
    let fine_ocp = PlantOcp::new(
        fine_model,
        grid.fine_step,
        p.substeps,
        grid.fine_horizon,
        fine_cost,
        Some(spec),
        lo,
        hi,
    );
    let s = ilqg_mpc::settings(&p);
    Ok(Box::new(TwoStageMpc {
        coarse: IlqgStage::new(coarse_ocp, s),
        fine: IlqgStage::new(fine_ocp, s),
        z0: vec![0.0; fast_states.len()],
        v0: vec![0.0; ts.fast_inputs.len()],
        applied: vec![],
        nx: info.nx(),
        fast_states,
        fast_inputs: ts.fast_inputs,
        hold,
        grid,
        p,
    }))
}
