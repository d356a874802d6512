//! Plant models of the five papers.
//!
//! A plant is continuous-time dynamics ẋ = f(x, u, d) with named signals, actuator limits, a
//! default operating point and a physical bound used to detect divergence. Each model is
//! written once, generic over a [`Scalar`] (f64 or a num-dual number), so the same code gives
//! the simulation and exact Jacobians ([`jacobian`]).
//!
//! A plant knows nothing of controllers; controllers build their own nominal copy through
//! [`build`] with their own parameters.

pub mod arm2;
pub mod direct_drive;
pub mod hybrid_pam;
pub mod integrate;
pub mod joint_view;
pub mod scara;
pub mod soft_arm;
pub mod soft_joint;
pub mod triple_pendulum;

use crate::jet::{Jet, JET_DIRS};
use crate::params::{ConfigError, ParamSpec};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// The number types the models are generic over (f64 and dual numbers); see crate::math.
pub use crate::math::Scalar;

/// A named signal with its SI unit and, where the papers use another, a display unit.
#[derive(Clone, Debug, Serialize)]
pub struct Signal {
    pub name: &'static str,
    pub unit: &'static str,
    /// Unit shown on the page, and the factor from SI to it (e.g. rad → deg).
    pub display_unit: &'static str,
    pub display_scale: f64,
}

pub const fn sig(name: &'static str, unit: &'static str) -> Signal {
    Signal {
        name,
        unit,
        display_unit: unit,
        display_scale: 1.0,
    }
}

/// An angle in rad shown in degrees.
pub const fn angle(name: &'static str) -> Signal {
    Signal {
        name,
        unit: "rad",
        display_unit: "deg",
        display_scale: 180.0 / std::f64::consts::PI,
    }
}

/// An angular rate in rad/s shown in deg/s.
pub const fn rate(name: &'static str) -> Signal {
    Signal {
        name,
        unit: "rad/s",
        display_unit: "deg/s",
        display_scale: 180.0 / std::f64::consts::PI,
    }
}

/// Where a mechanical joint lives in the state vector.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Joint {
    /// Index of the joint angle.
    pub pos: usize,
    /// Index of the joint rate.
    pub vel: usize,
}

/// Everything about a plant that does not depend on time.
#[derive(Clone, Debug, Serialize)]
pub struct PlantInfo {
    pub id: &'static str,
    pub name: &'static str,
    /// Source paper and equations.
    pub paper: &'static str,
    pub states: Vec<Signal>,
    pub inputs: Vec<Signal>,
    /// Measured outputs; output i is state `output_states[i]`.
    pub outputs: Vec<Signal>,
    pub output_states: Vec<usize>,
    /// Disturbance inputs d (torques, forces) in f(x, u, d).
    pub disturbances: Vec<Signal>,
    /// One entry per output: the joint it measures.
    pub joints: Vec<Joint>,
    /// States that belong to each joint's own subsystem (for per-joint SISO design such as
    /// Ziegler–Nichols); joint k's loop sees only these states.
    pub joint_states: Vec<Vec<usize>>,
    /// States that any value leaves at rest (hysteresis memory); [`trim`] holds them at their
    /// operating-point value so a steady state is not "held" by a frozen friction state.
    pub trim_hold: Vec<usize>,
    /// The torques the actuators apply (N·m), whatever the inputs are (volts, pressures):
    /// what the torque chart plots and paper 1's torque cost weighs. For torque-input plants
    /// they are the inputs; for the PAM forearm τ_p and τ_m separately (paper 1, Figs. 8–9).
    pub torques: Vec<Signal>,
    /// A slow/fast split for singular-perturbation control (paper 1, eq. (5)), where the
    /// model has one.
    pub time_scales: Option<TimeScales>,
}

/// Which states are slow (frozen in the fast subsystem, paper 1 eq. (11a)) and which inputs
/// act on the fast states directly (the only ones the fast stage re-optimises).
#[derive(Clone, Debug, Serialize)]
pub struct TimeScales {
    pub slow_states: Vec<usize>,
    pub fast_inputs: Vec<usize>,
    /// ε of eq. (5) for the record: the slow time constant over the fast one.
    pub epsilon: f64,
}

impl PlantInfo {
    pub fn nx(&self) -> usize {
        self.states.len()
    }
    pub fn nu(&self) -> usize {
        self.inputs.len()
    }
    pub fn ny(&self) -> usize {
        self.outputs.len()
    }
    pub fn nd(&self) -> usize {
        self.disturbances.len()
    }
    pub fn ntau(&self) -> usize {
        self.torques.len()
    }
}

/// A plant model. Object-safe: the generic model is reached through `f` and `f_jet`.
pub trait Plant: Send {
    fn info(&self) -> &PlantInfo;
    /// ẋ = f(x, u, d).
    fn f(&self, x: &[f64], u: &[f64], d: &[f64], dx: &mut [f64]);
    /// The same model in multi-direction dual numbers (exact derivatives, a whole Jacobian
    /// chunk per evaluation).
    fn f_jet(
        &self,
        x: &[crate::jet::Jet],
        u: &[crate::jet::Jet],
        d: &[crate::jet::Jet],
        dx: &mut [crate::jet::Jet],
    );
    /// The actuator torques of [`PlantInfo::torques`] at (x, u).
    fn torques(&self, x: &[f64], u: &[f64], out: &mut [f64]);
    /// The same in second-order dual numbers (exact cost Hessians, paper 1's eq. (12)).
    fn torques_dual2(
        &self,
        x: &[num_dual::Dual2_64],
        u: &[num_dual::Dual2_64],
        out: &mut [num_dual::Dual2_64],
    );
    /// The same in [`crate::jet2::Jet2`]s: value, gradient and Hessian in one pass.
    fn torques_jet2(
        &self,
        x: &[crate::jet2::Jet2],
        u: &[crate::jet2::Jet2],
        out: &mut [crate::jet2::Jet2],
    );
    /// Lower and upper actuator limits.
    fn input_limits(&self) -> (&[f64], &[f64]);
    /// Default operating point (x, u): an equilibrium of f with d = 0.
    fn operating_point(&self) -> (Vec<f64>, Vec<f64>);
    /// `Some(reason)` if x has left the physically meaningful region.
    fn check_state(&self, x: &[f64]) -> Option<String>;
    /// Effort allocation for per-joint loops: u = u_op + E v with v one effort per output.
    /// Returns E (nu × ny).
    fn effort_map(&self) -> DMatrix<f64>;
    /// Resolved parameters (for the run record).
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value>;
    /// Tip position of a planar arm, if the plant has one.
    fn forward_kinematics(&self, _q: &[f64]) -> Option<[f64; 2]> {
        None
    }
    /// Joint angles for a tip position (elbow as in the paper), if the plant has one.
    fn inverse_kinematics_dual2(
        &self,
        _p: [num_dual::Dual2_64; 2],
    ) -> Option<Result<[num_dual::Dual2_64; 2], String>> {
        None
    }

    /// The measured output y = x[output_states].
    fn output(&self, x: &[f64], y: &mut [f64]) {
        for (yi, &s) in y.iter_mut().zip(&self.info().output_states) {
            *yi = x[s];
        }
    }

    /// Clamp u to the actuator limits.
    fn saturate(&self, u: &mut [f64]) {
        let (lo, hi) = self.input_limits();
        for i in 0..u.len() {
            u[i] = u[i].clamp(lo[i], hi[i]);
        }
    }
}

/// Implements `f` and `f_jet` of [`Plant`] by calling the type's generic `deriv`.
macro_rules! impl_dynamics {
    () => {
        fn f(&self, x: &[f64], u: &[f64], d: &[f64], dx: &mut [f64]) {
            self.deriv(x, u, d, dx)
        }
        fn f_jet(
            &self,
            x: &[crate::jet::Jet],
            u: &[crate::jet::Jet],
            d: &[crate::jet::Jet],
            dx: &mut [crate::jet::Jet],
        ) {
            self.deriv(x, u, d, dx)
        }
    };
}
pub(crate) use impl_dynamics;

/// Implements `torques`, `torques_dual2` and `torques_jet2` of [`Plant`] by the type's generic
/// `actuator_torques`.
macro_rules! impl_torques {
    () => {
        fn torques(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
            self.actuator_torques(x, u, out)
        }
        fn torques_dual2(
            &self,
            x: &[num_dual::Dual2_64],
            u: &[num_dual::Dual2_64],
            out: &mut [num_dual::Dual2_64],
        ) {
            self.actuator_torques(x, u, out)
        }
        fn torques_jet2(
            &self,
            x: &[crate::jet2::Jet2],
            u: &[crate::jet2::Jet2],
            out: &mut [crate::jet2::Jet2],
        ) {
            self.actuator_torques(x, u, out)
        }
    };
}
pub(crate) use impl_torques;

/// Continuous-time Jacobians A = ∂f/∂x, B = ∂f/∂u at (x, u, d), exact (forward-mode duals,
/// [`crate::jet::JET_DIRS`] columns per evaluation).
pub fn jacobian(p: &dyn Plant, x: &[f64], u: &[f64], d: &[f64]) -> (DMatrix<f64>, DMatrix<f64>) {
    let (nx, nu) = (x.len(), u.len());
    let mut a = DMatrix::zeros(nx, nx);
    let mut b = DMatrix::zeros(nx, nu);
    let dd: Vec<Jet> = d.iter().map(|&v| Jet::constant(v)).collect();
    let mut out = vec![Jet::constant(0.0); nx];
    let mut first = 0;
    while first < nx + nu {
        let last = (first + JET_DIRS).min(nx + nu);
        let mut xd: Vec<Jet> = x.iter().map(|&v| Jet::constant(v)).collect();
        let mut ud: Vec<Jet> = u.iter().map(|&v| Jet::constant(v)).collect();
        for j in first..last {
            if j < nx {
                xd[j].eps[j - first] = 1.0;
            } else {
                ud[j - nx].eps[j - first] = 1.0;
            }
        }
        p.f_jet(&xd, &ud, &dd, &mut out);
        for i in 0..nx {
            for j in first..last {
                let e = out[i].eps[j - first];
                if j < nx {
                    a[(i, j)] = e;
                } else {
                    b[(i, j - nx)] = e;
                }
            }
        }
        first = last;
    }
    (a, b)
}

/// Buffers for [`InputJacobian::eval`], so a controller can take B = ∂f/∂u every step
/// without allocating.
pub struct InputJacobian {
    x: Vec<Jet>,
    u: Vec<Jet>,
    d: Vec<Jet>,
    out: Vec<Jet>,
    /// B, column-major (nx × nu).
    pub b: Vec<f64>,
}

impl InputJacobian {
    pub fn new(info: &PlantInfo) -> Self {
        let z = Jet::constant(0.0);
        Self {
            x: vec![z; info.nx()],
            u: vec![z; info.nu()],
            d: vec![z; info.nd()],
            out: vec![z; info.nx()],
            b: vec![0.0; info.nx() * info.nu()],
        }
    }

    /// B = ∂f/∂u at (x, u, d), up to [`JET_DIRS`] inputs per evaluation.
    pub fn eval(&mut self, p: &dyn Plant, x: &[f64], u: &[f64], d: &[f64]) -> &[f64] {
        let nx = x.len();
        for (a, &v) in self.x.iter_mut().zip(x) {
            *a = Jet::constant(v);
        }
        for (a, &v) in self.d.iter_mut().zip(d) {
            *a = Jet::constant(v);
        }
        let mut first = 0;
        while first < u.len() {
            let last = (first + JET_DIRS).min(u.len());
            for (j, (a, &v)) in self.u.iter_mut().zip(u).enumerate() {
                *a = Jet::constant(v);
                if (first..last).contains(&j) {
                    a.eps[j - first] = 1.0;
                }
            }
            p.f_jet(&self.x, &self.u, &self.d, &mut self.out);
            for j in first..last {
                for i in 0..nx {
                    self.b[j * nx + i] = self.out[i].eps[j - first];
                }
            }
            first = last;
        }
        &self.b
    }
}

/// Output matrix C (ny × nx) of the selection y = x[output_states].
pub fn output_matrix(info: &PlantInfo) -> DMatrix<f64> {
    let mut c = DMatrix::zeros(info.ny(), info.nx());
    for (i, &s) in info.output_states.iter().enumerate() {
        c[(i, s)] = 1.0;
    }
    c
}

/// Trim: a steady state (x, u) with f(x, u, 0) = 0 and y = `y_target`, found by damped
/// Gauss–Newton (Levenberg–Marquardt) from the operating point; among solutions it stays
/// close to the operating point. Used to start a run at rest on its first reference value.
pub fn trim(p: &dyn Plant, y_target: &[f64]) -> Result<(Vec<f64>, Vec<f64>), String> {
    let info = p.info();
    let (nx, nu, ny) = (info.nx(), info.nu(), info.ny());
    let (mut x, mut u) = p.operating_point();
    let d = vec![0.0; info.nd()];
    let (lo, hi) = p.input_limits();
    let residual = |x: &[f64], u: &[f64]| {
        let mut r = DVector::zeros(nx + ny);
        let mut dx = vec![0.0; nx];
        p.f(x, u, &d, &mut dx);
        for i in 0..nx {
            r[i] = dx[i];
        }
        for (i, &s) in info.output_states.iter().enumerate() {
            r[nx + i] = x[s] - y_target[i];
        }
        r
    };
    let mut r = residual(&x, &u);
    let mut lambda = 1e-6;
    for _ in 0..200 {
        if r.norm() < 1e-11 {
            break;
        }
        let (a, b) = jacobian(p, &x, &u, &d);
        let mut jm = DMatrix::zeros(nx + ny, nx + nu);
        jm.view_mut((0, 0), (nx, nx)).copy_from(&a);
        jm.view_mut((0, nx), (nx, nu)).copy_from(&b);
        for (i, &s) in info.output_states.iter().enumerate() {
            jm[(nx + i, s)] = 1.0;
        }
        for &h in &info.trim_hold {
            jm.column_mut(h).fill(0.0);
        }
        // Inputs pinned at a limit that the step would push past are held there (active set).
        let mut pinned = vec![false; nu];
        let mut improved = false;
        for _ in 0..30 {
            let mut jmp = jm.clone();
            for (i, &p) in pinned.iter().enumerate() {
                if p {
                    jmp.column_mut(nx + i).fill(0.0);
                }
            }
            let jt = jmp.transpose();
            let h = &jt * &jmp + DMatrix::identity(nx + nu, nx + nu) * lambda;
            let Some(step) = h.lu().solve(&(&jt * &r)) else {
                break;
            };
            let mut newly = false;
            for i in 0..nu {
                let v = u[i] - step[nx + i];
                if !pinned[i] && (v < lo[i] || v > hi[i]) && (u[i] <= lo[i] || u[i] >= hi[i]) {
                    pinned[i] = true;
                    newly = true;
                }
            }
            if newly {
                continue;
            }
            let xn: Vec<f64> = (0..nx).map(|i| x[i] - step[i]).collect();
            let un: Vec<f64> = (0..nu)
                .map(|i| (u[i] - step[nx + i]).clamp(lo[i], hi[i]))
                .collect();
            let rn = residual(&xn, &un);
            if rn.norm() < r.norm() {
                x = xn;
                u = un;
                r = rn;
                lambda = (lambda * 0.3).max(1e-12);
                improved = true;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    if r.norm() > 1e-6 * (1.0 + y_target.iter().map(|v| v.abs()).fold(0.0, f64::max)) {
        return Err(format!(
            "no steady state holds the outputs at {:?} within the actuator limits (residual {:.3e})",
            y_target,
            r.norm()
        ));
    }
    Ok((x, u))
}

/// A registry entry: one per plant id.
pub struct PlantEntry {
    pub id: &'static str,
    pub name: &'static str,
    pub paper: &'static str,
    pub specs: fn() -> Vec<ParamSpec>,
    pub build: fn(&[(String, String)]) -> Result<Box<dyn Plant>, ConfigError>,
    /// Per-plant defaults for other namespaces (`sim.*`, `<controller>.*`, `<scenario>.*`):
    /// the paper's settings for that plant, applied before user overrides.
    pub defaults: &'static [(&'static str, &'static str)],
    /// Named alternatives to the values of the parameters its paper does not state, chosen
    /// with `plant.preset=NAME` (empty: the plant has no unstated parameter that was
    /// calibrated). The first is the default and sets nothing: it names the values in the
    /// code, which a calibration fitted (`paperN-calibrate`).
    pub presets: &'static [Preset],
}

/// A named set of values for a plant's unstated parameters. Keys are namespaced as in
/// [`PlantEntry::defaults`], plus `plant.K` for the plant's own parameters (applied to the
/// true plant and the controller's model alike); they sit between the plant's defaults and
/// the user's overrides, so an override still wins.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Preset {
    pub name: &'static str,
    pub doc: &'static str,
    pub set: &'static [(&'static str, &'static str)],
}

impl PlantEntry {
    /// The plant's parameters, with `preset` among them when it has presets.
    pub fn all_specs(&self) -> Vec<ParamSpec> {
        let mut s = (self.specs)();
        if let Some(first) = self.presets.first() {
            let mut doc = String::from("Values of the parameters the paper does not state:");
            for p in self.presets {
                doc.push_str(&format!(" '{}': {}", p.name, p.doc));
            }
            s.push(ParamSpec {
                key: "preset",
                kind: crate::params::ParamKind::Choice {
                    options: self.presets.iter().map(|p| p.name).collect(),
                },
                default: serde_json::Value::String(first.name.into()),
                unit: "",
                doc,
            });
        }
        s
    }

    /// The preset called `name`; the error lists the plant's presets.
    pub fn preset(&self, name: &str) -> Result<&'static Preset, String> {
        let name = name.trim().trim_matches('"');
        self.presets.iter().find(|p| p.name == name).ok_or_else(|| {
            if self.presets.is_empty() {
                format!("'{}' has no presets", self.id)
            } else {
                format!(
                    "expected one of {}, got '{name}'",
                    self.presets
                        .iter()
                        .map(|p| p.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        })
    }
}

/// The plant registry: adding a plant is one file plus one line here.
pub const PLANTS: &[PlantEntry] = &[
    hybrid_pam::ENTRY,
    triple_pendulum::ENTRY,
    scara::ENTRY,
    soft_joint::ENTRY,
    soft_arm::ENTRY,
    direct_drive::ENTRY,
];

pub fn entry(id: &str) -> Result<&'static PlantEntry, ConfigError> {
    PLANTS.iter().find(|e| e.id == id).ok_or_else(|| {
        let ids: Vec<_> = PLANTS.iter().map(|e| e.id).collect();
        ConfigError::new(
            "plant",
            format!("unknown plant '{id}' (known: {})", ids.join(", ")),
        )
    })
}

/// The plant parameters a preset sets (keys without the `plant.` prefix; its other
/// namespaces are the run configuration's business), for building a plant directly.
pub fn preset_overrides(id: &str, preset: &str) -> Result<Vec<(String, String)>, ConfigError> {
    let e = entry(id)?;
    let p = e
        .preset(preset)
        .map_err(|m| ConfigError::new("plant.preset", m))?;
    Ok(p.set
        .iter()
        .filter_map(|(k, v)| {
            k.strip_prefix("plant.")
                .map(|k| (k.to_string(), v.to_string()))
        })
        .collect())
}

/// Build a plant by id with parameter overrides (keys without the `plant.` prefix).
pub fn build(id: &str, overrides: &[(String, String)]) -> Result<Box<dyn Plant>, ConfigError> {
    (entry(id)?.build)(overrides)
}

/// Solve M a = b for a small symmetric positive-definite M (generic, for the models' mass
/// matrices); Cholesky without pivoting, which SPD matrices do not need.
pub(crate) fn solve_spd<T: Scalar, const N: usize>(m: [[T; N]; N], b: [T; N]) -> [T; N] {
    let zero = T::from(0.0);
    let mut l = [[zero; N]; N];
    for i in 0..N {
        for j in 0..=i {
            let mut s = m[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            if i == j {
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = [zero; N];
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [zero; N];
    for i in (0..N).rev() {
        let mut s = y[i];
        for k in i + 1..N {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    x
}

/// Common divergence check: finite and every joint angle and rate within bounds.
pub(crate) fn check_joints(
    info: &PlantInfo,
    x: &[f64],
    max_angle: f64,
    max_rate: f64,
) -> Option<String> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Some(format!("state {} is not finite", info.states[i].name));
    }
    for j in &info.joints {
        if x[j.pos].abs() > max_angle {
            return Some(format!(
                "{} = {:.1}° is beyond ±{:.0}°",
                info.states[j.pos].name,
                x[j.pos].to_degrees(),
                max_angle.to_degrees()
            ));
        }
        if x[j.vel].abs() > max_rate {
            return Some(format!(
                "{} = {:.1} rad/s is beyond ±{:.0} rad/s",
                info.states[j.vel].name, x[j.vel], max_rate
            ));
        }
    }
    None
}

#[cfg(test)]
pub(crate) mod testutil {
    use super::*;

    /// Max abs difference between the exact Jacobian and central finite differences.
    pub fn jacobian_fd_error(p: &dyn Plant, x: &[f64], u: &[f64]) -> f64 {
        let d = vec![0.0; p.info().nd()];
        let (a, b) = jacobian(p, x, u, &d);
        let nx = x.len();
        let mut err: f64 = 0.0;
        let f = |x: &[f64], u: &[f64]| {
            let mut dx = vec![0.0; nx];
            p.f(x, u, &d, &mut dx);
            dx
        };
        for j in 0..nx + u.len() {
            let h = 1e-6;
            let (mut xp, mut xm, mut up, mut um) = (x.to_vec(), x.to_vec(), u.to_vec(), u.to_vec());
            if j < nx {
                xp[j] += h;
                xm[j] -= h;
            } else {
                up[j - nx] += h;
                um[j - nx] -= h;
            }
            let (fp, fm) = (f(&xp, &up), f(&xm, &um));
            for i in 0..nx {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let ex = if j < nx { a[(i, j)] } else { b[(i, j - nx)] };
                err = err.max((fd - ex).abs() / (1.0 + ex.abs()));
            }
        }
        err
    }

    /// Integrate with RK4 at step h for time t (inputs and disturbances held).
    pub fn integrate(p: &dyn Plant, x0: &[f64], u: &[f64], t: f64, h: f64) -> Vec<f64> {
        let d = vec![0.0; p.info().nd()];
        let mut x = x0.to_vec();
        let n = (t / h).round() as usize;
        let mut ws = integrate::Rk4::new(x.len());
        for _ in 0..n {
            ws.step(p, &mut x, u, &d, h);
        }
        x
    }

    /// ‖f(x_op, u_op, 0)‖∞: the operating point must be an equilibrium.
    pub fn op_residual(p: &dyn Plant) -> f64 {
        let (x, u) = p.operating_point();
        let mut dx = vec![0.0; x.len()];
        p.f(&x, &u, &vec![0.0; p.info().nd()], &mut dx);
        dx.iter().fold(0.0, |m, v| m.max(v.abs()))
    }
}
