//! Controllers. A controller sees the plant only through the [`Plant`] trait, as its own
//! nominal model built with its own parameters; it gets the measurement and a reference it
//! may preview, and returns a command and solve statistics. The runner owns time.

pub mod ctc_pd;
pub mod ctc_predictive;
pub mod h2;
pub mod hinf_smc;
pub mod ilqg_mpc;
pub mod lqr;
pub mod mpc_cost;
pub mod mpc_joints;
pub mod mpc_linear;
pub mod nmpc_sl;
pub mod pi_zn;
pub mod pid;
pub mod plant_ocp;
mod registry;
pub mod soft_models;
pub mod two_stage_mpc;

use crate::params::ConfigError;
use crate::plant::Plant;
use crate::reference::Reference;
pub use registry::{build, entry, ControllerEntry, CONTROLLERS};

/// What the controller measures at time t: the full state with sensor noise on the measured
/// outputs (velocities as an observer would deliver them), and the outputs y.
pub struct Measurement<'a> {
    pub t: f64,
    pub x: &'a [f64],
    pub y: &'a [f64],
}

/// Statistics of one control computation.
#[derive(Clone, Copy, Debug, Default)]
pub struct SolveStats {
    /// Solver iterations (1 for closed-form laws).
    pub iterations: u32,
    /// The controller's optimisation did not solve (an iteration limit, an infeasible or
    /// numerically failed QP): the command is its fallback (it says which), and the trace
    /// and the metrics count the step.
    pub unsolved: bool,
    /// What the deterministic clock (`sim.timing = iterations`) and the calibrated solve-time
    /// model charge, in iteration-equivalents; 0 means `iterations`. Controllers whose
    /// iterations differ in size report it (iLQG: stage passes × variables, so a 50-stage
    /// iteration costs ten times a 5-stage one).
    pub work: f64,
}

impl SolveStats {
    /// The work the clock charges.
    pub fn charged(&self) -> f64 {
        if self.work > 0.0 {
            self.work
        } else {
            self.iterations as f64
        }
    }
}

pub trait Controller: Send {
    /// Prepare for a run starting from (measured) state x0 held by command u0: clear
    /// integrators and warm starts.
    fn reset(&mut self, x0: &[f64], u0: &[f64]);
    /// Command u for the measurement and reference (u is pre-filled with the last command).
    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats;
    /// Untimed work before the first control step, as a real controller does before it is
    /// switched on (an MPC's first, cold solve, run to convergence so that the first timed
    /// solve is warm-started like every later one). The runner calls it once per run with the
    /// first measurement.
    fn prepare(&mut self, _m: &Measurement, _r: &dyn Reference) {}
    /// Resolved settings and derived values (gains found by tuning, Riccati gains).
    fn info_json(&self) -> serde_json::Map<String, serde_json::Value>;
    /// Names of the per-step signals this controller reports (a sliding variable, a QP's
    /// optimum): recorded in the trace as columns beside states and inputs, so the JSON, the
    /// CSV and the page's charts get them.
    fn signal_names(&self) -> Vec<&'static str> {
        Vec::new()
    }
    /// The signals after the last `compute`, one value per name.
    fn signals(&self, _out: &mut [f64]) {}
    /// The controller's own stage cost of a state and an applied command at reference r (the
    /// runner records it with the true state every step; paper 1 accumulates eq. (12a) so).
    fn running_cost(
        &mut self,
        _x: &[f64],
        _u: &[f64],
        _r: &crate::reference::RefSample,
    ) -> Option<f64> {
        None
    }
    /// Downcasting hook for tools that inspect a controller (tests reach a concrete
    /// controller's state through it).
    fn as_any(&self) -> Option<&dyn std::any::Any> {
        None
    }
    /// The controller as a [`QpExporter`], if it solves a QP at every step.
    fn qp_exporter(&self) -> Option<&dyn QpExporter> {
        None
    }
    /// The controller as an [`OcpExporter`], if it solves an optimal control problem by iLQG.
    fn ocp_exporter(&self) -> Option<&dyn OcpExporter> {
        None
    }
    /// The controller as a [`Designer`], if it was designed from matrices.
    fn designer(&self) -> Option<&dyn Designer> {
        None
    }
}

/// What a controller that solves a QP at every step can show: the last one, exactly as
/// solved (`export-qp`). Asked for through [`Controller::qp_exporter`].
pub trait QpExporter {
    fn qp_export(&self) -> Option<crate::solve::qp::QpExport>;
}

/// What a controller that solves an optimal control problem by iLQG can show: the last
/// problem and its solution (`export-ocp`).
pub trait OcpExporter {
    fn ocp_export(&self) -> Option<serde_json::Value>;
}

/// What a designed controller can show: the matrices it was computed from and the ones it
/// computed (`control-playground design`), for checking against another tool.
pub trait Designer {
    fn design(&self) -> Option<serde_json::Value>;
}

pub fn matrix_json(m: &nalgebra::DMatrix<f64>) -> serde_json::Value {
    let rows: Vec<Vec<f64>> = (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect();
    serde_json::json!(rows)
}

/// The steady state a linear design regulates to when the reference moves the outputs off
/// the operating point: (x_s, u_s) solves [[A, B], [C, 0]] [δx; δu] = [0; r − y_op]
/// (minimum-norm, so an under-actuated plant gets the least-squares target). For a
/// reference at the operating point (paper 2's regulation) it is the operating point.
pub struct SteadyTarget {
    /// Maps r − y_op to [δx; δu].
    map: nalgebra::DMatrix<f64>,
    x_op: nalgebra::DVector<f64>,
    u_op: nalgebra::DVector<f64>,
    y_op: nalgebra::DVector<f64>,
    r: crate::reference::RefSample,
    dr: nalgebra::DVector<f64>,
    s: nalgebra::DVector<f64>,
    /// `dr` holds the last reference (false before the first update).
    fresh: bool,
    /// The target after the last `update`.
    pub x_s: nalgebra::DVector<f64>,
    pub u_s: nalgebra::DVector<f64>,
}

impl SteadyTarget {
    pub fn new(
        model: &dyn Plant,
        x_op: &[f64],
        u_op: &[f64],
        a: &nalgebra::DMatrix<f64>,
        b: &nalgebra::DMatrix<f64>,
    ) -> Result<Self, ConfigError> {
        let info = model.info();
        let (nx, nu, ny) = (info.nx(), info.nu(), info.ny());
        let c = crate::plant::output_matrix(info);
        let mut sys = nalgebra::DMatrix::zeros(nx + ny, nx + nu);
        sys.view_mut((0, 0), (nx, nx)).copy_from(a);
        sys.view_mut((0, nx), (nx, nu)).copy_from(b);
        sys.view_mut((nx, 0), (ny, nx)).copy_from(&c);
        let pinv = crate::solve::dense::pinv(&sys).ok_or_else(|| {
            ConfigError::new("controller", "steady-state target equations are singular")
        })?;
        let mut y_op = vec![0.0; ny];
        model.output(x_op, &mut y_op);
        Ok(Self {
            map: pinv.columns(nx, ny).into_owned(),
            x_op: nalgebra::DVector::from_column_slice(x_op),
            u_op: nalgebra::DVector::from_column_slice(u_op),
            y_op: nalgebra::DVector::from_vec(y_op),
            r: crate::reference::RefSample::new(ny),
            dr: nalgebra::DVector::zeros(ny),
            s: nalgebra::DVector::zeros(nx + nu),
            fresh: false,
            x_s: nalgebra::DVector::from_column_slice(x_op),
            u_s: nalgebra::DVector::from_column_slice(u_op),
        })
    }

    /// Move the target to the reference at time t (no allocation; nothing to do while the
    /// reference holds still, as in a regulation).
    pub fn update(&mut self, t: f64, r: &dyn Reference) {
        r.sample(t, &mut self.r);
        let mut same = self.fresh;
        for i in 0..self.dr.len() {
            let d = self.r.y[i] - self.y_op[i];
            same &= d == self.dr[i];
            self.dr[i] = d;
        }
        self.fresh = true;
        if same {
            return;
        }
        self.s.gemv(1.0, &self.map, &self.dr, 0.0);
        let nx = self.x_op.len();
        for i in 0..nx {
            self.x_s[i] = self.x_op[i] + self.s[i];
        }
        for i in 0..self.u_op.len() {
            self.u_s[i] = self.u_op[i] + self.s[nx + i];
        }
    }

    /// x − x_s.
    pub fn deviation(&self, x: &[f64], out: &mut nalgebra::DVector<f64>) {
        for i in 0..out.len() {
            out[i] = x[i] - self.x_s[i];
        }
    }
}

/// What a controller is built from.
pub struct ControlContext {
    /// The controller's own nominal model.
    pub model: Box<dyn Plant>,
    /// Control period.
    pub period: f64,
    /// RK4 step for any internal simulation of the model (as the runner's `sim.dt`).
    pub dt: f64,
    /// The overrides `model` was built from, for controllers that need another copy of it
    /// (the two stages of `two-stage-mpc` each own one).
    pub model_overrides: Vec<(String, String)>,
    /// A trained network for paper 4's `learned` model (weights loaded by the user); without
    /// one, a controller that needs it trains its own.
    pub learned: Option<crate::identify::learned::LearnedModel>,
}

impl ControlContext {
    /// Another copy of the controller's model.
    pub fn another_model(&self) -> Result<Box<dyn Plant>, ConfigError> {
        crate::plant::build(self.model.info().id, &self.model_overrides)
    }
}

/// Linearisation for controller design at the model's operating point. Friction models that
/// round off a Coulomb term (tanh(q̇/v_s)) have a huge slope at exactly zero rate — a stiction
/// artefact that a design must not rely on, since it vanishes as soon as the joint moves; a
/// hysteresis state is likewise degenerate at rest. With `rate > 0` every column of A but the
/// joint-angle ones is the average of the Jacobians at q̇ = +rate and −rate (all joints): the
/// even friction and hysteresis slopes of a moving joint, while odd terms (Coriolis, linear in
/// q̇ there) cancel as they do at rest. `rate = 0` is the plain Jacobian at rest.
pub fn design_linearization(
    model: &dyn Plant,
    rate: f64,
) -> (nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
    let (x, u) = model.operating_point();
    linearization_at(model, &x, &u, rate)
}

/// [`design_linearization`] about any state and input (x, u), as a successive-linearisation
/// MPC needs at every step: the velocity columns are averaged over q̇ ± `rate` about x's own
/// rates (exact for terms linear in q̇, such as Coriolis' derivatives; it smooths only the
/// rounded Coulomb corner).
pub fn linearization_at(
    model: &dyn Plant,
    x: &[f64],
    u: &[f64],
    rate: f64,
) -> (nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
    let info = model.info();
    let d = vec![0.0; info.nd()];
    let (mut a, b) = crate::plant::jacobian(model, x, u, &d);
    if rate > 0.0 {
        let pos: Vec<usize> = info.joints.iter().map(|j| j.pos).collect();
        let mut avg = nalgebra::DMatrix::zeros(info.nx(), info.nx());
        for s in [rate, -rate] {
            let mut xs = x.to_vec();
            for j in &info.joints {
                xs[j.vel] += s;
            }
            avg += crate::plant::jacobian(model, &xs, u, &d).0 * 0.5;
        }
        for c in (0..info.nx()).filter(|c| !pos.contains(c)) {
            a.set_column(c, &avg.column(c));
        }
    }
    (a, b)
}

/// Expand a per-joint gain vector (one value = all joints).
pub(crate) fn per_joint(field: &str, v: &[f64], n: usize) -> Result<Vec<f64>, ConfigError> {
    per_item(field, v, n, "joint")
}

pub(crate) use crate::params::per_item;
