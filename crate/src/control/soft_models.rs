//! The soft joint's controller models of paper 4, chapter 3, each identified by the bench
//! experiments of [`crate::identify`] on the controller's own model of the joint (a simulated
//! bench with seeded sensor noise) — never read from the joint's parameters.
//!
//! Each is a [`Plant`] (so `mpc-linear` linearises and condenses it like any other model) with
//! its own, smaller state, named like the joint's so the controller can pick its states out of
//! the measurement:
//! - `impedance2` — eq. (3.3): x = [θ, θ̇], I θ̈ + K_d θ̇ = K_s (θ_e − θ) with the equilibrium
//!   θ_e = θ_ss(P_D0, P_D1) read from the identified steady-state map at the commanded
//!   pressures (pressures as direct inputs; the thesis's SISO sigmoid cross-section of the map
//!   is the one-dimensional special case).
//! - `impedance4` — eqs. (3.9)–(3.12): x = [θ, θ̇, P0, P1], I θ̈ + K_d θ̇ = K_s (θ_ss(P_D0, P_D1)
//!   − θ_ss(P0, P1)), Ṗ = −aP + bP_D; linearised, θ_ss's tangent plane gives α2, α3 and A has
//!   a zero θ column — singular, so it is discretised by the bilinear transform, as the thesis
//!   does.
//! - `torque` — eqs. (3.14)–(3.18): x = [θ, θ̇, P0, P1], I θ̈ + K_d θ̇ = β0 P0 − β1 P1 − K_s(θ) θ
//!   with eq. (3.15)'s stiffening (its max rounded by a softplus over 1°, so it has a
//!   derivative), Ṗ = −aP + bP_D.
//! - `learned` — section 3.4, eqs. (3.28)–(3.30): the planar model with the map replaced by the
//!   rest angle θ*(P0, P1) of a neural network of θ[k+1] trained on randomised pressure steps
//!   (see [`crate::identify::learned`], which says why θ*'s slope and not the one-step
//!   gradient of eq. (3.27) is what eq. (3.29) needs): I θ̈ + K_d θ̇ = K_s (θ*((b/a)P_D) −
//!   θ*(P)), so its tangent plane at the operating point has the network's slopes, exact by
//!   dual numbers.
//!
//! Identified quantities: a, b (pressure steps); the map (drain/fill grid); β0, β1, K_sm, m
//! (load-cell rig); I, K_d and the stiffness at mid-range pressures K_sm + ΔK (driven link
//! response). The impedance models' spring K_s is that mid-range stiffness (their map already
//! holds the pressure dependence); the torque model keeps the rig's K_sm, as the thesis's
//! did — so it carries the rig's stiffness error, which its integrator (`ki`) removes.
//!
//! The thesis's own MPC cost (4.1) with the pressure targets (4.3) and the integrator
//! (4.4)–(4.6) is `controller.cost = thesis` (see [`super::mpc_cost`]). The planar model needs
//! those targets: its θ enters no derivative (eq. 3.11), so its steady states are a family
//! (any angle at any balanced pressures) and nothing else picks the pressures that hold a
//! reference.

use crate::identify::{
    self,
    learned::{Dataset, LearnedModel},
    link::LinkModel,
    pressure::PressureModel,
    steady_map::SmoothMap,
    torque::TorqueModel,
    Noise, Rig,
};
use crate::params::ConfigError;
use crate::plant::{angle, rate, sig, Joint, Plant, PlantInfo, Scalar};
use nalgebra::DMatrix;

crate::choice! {
    /// The MPC's model of the joint.
    pub enum ModelKind {
        /// The Jacobian of the controller's own copy of the plant (no identification).
        Plant = "plant",
        /// Paper 4's 2-state impedance model, eq. (3.3).
        Impedance2 = "impedance2",
        /// Paper 4's 4-state planar impedance model, eqs. (3.10)–(3.12).
        Impedance4 = "impedance4",
        /// Paper 4's torque model, eqs. (3.14)–(3.18).
        Torque = "torque",
        /// Paper 4's neural-network model, section 3.4 (the planar form with a learned map).
        Learned = "learned",
    }
}

/// What the bench found.
#[derive(Clone, Debug)]
pub struct Identification {
    pub pressure: PressureModel,
    pub map: SmoothMap,
    pub torque: TorqueModel,
    pub link: LinkModel,
    /// Section 3.4's network (only for the `learned` model: training takes a second).
    pub learned: Option<LearnedModel>,
}

/// The bench sensors' default noise × `scale`.
fn scaled_noise(scale: f64) -> Noise {
    let d = Noise::default();
    Noise {
        theta: d.theta * scale,
        pressure: d.pressure * scale,
        torque: d.torque * scale,
    }
}

/// Section 3.4's training data: `secs` of randomised pressure steps on `bench` (a rig of its
/// own, seeded from `seed`, with `noise_scale` × the default sensors).
pub fn learning_data(
    bench: &dyn Plant,
    secs: f64,
    noise_scale: f64,
    seed: u64,
) -> Result<Dataset, ConfigError> {
    // Another stream than the identification rig's, so the two experiments' noise differs.
    let mut rig = Rig::new(
        bench,
        1.0 / 300.0,
        scaled_noise(noise_scale),
        seed ^ 0x5EC3_4000,
    )?;
    Ok(identify::learned::collect(&mut rig, secs, seed))
}

/// Run the four bench experiments on `bench` (seeded; `noise_scale` × the default sensors).
pub fn identify_joint(
    bench: &dyn Plant,
    map_grid: usize,
    noise_scale: f64,
    seed: u64,
) -> Result<Identification, ConfigError> {
    let mut rig = Rig::new(bench, 1.0 / 300.0, scaled_noise(noise_scale), seed)?;
    let fail =
        |what: &str| ConfigError::new("controller.model", format!("identification failed: {what}"));
    let pressure = identify::pressure::identify(&mut rig).ok_or_else(|| {
        fail("no first-order pressure response (eq. 3.4) fits the pressure steps")
    })?;
    // The other experiments wait for the pressures the rig has just measured to settle.
    rig.pressure_lag = 1.0 / pressure.a;
    let raw = identify::steady_map::identify(&mut rig, map_grid);
    let map =
        SmoothMap::new(&raw).ok_or_else(|| fail("the steady-state map could not be smoothed"))?;
    let torque = identify::torque::identify(&mut rig)
        .ok_or_else(|| fail("the load-cell readings do not determine β0, β1, K_sm"))?;
    let link = identify::link::identify(&mut rig, &torque)
        .ok_or_else(|| fail("the driven response gives no positive inertia"))?;
    Ok(Identification {
        pressure,
        map,
        torque,
        link,
        learned: None,
    })
}

/// Identifications already run, newest last, keyed by everything the bench experiments
/// depend on: the bench plant's id and parameters and the rig's settings. They are a pure
/// function of those (seeded noise), and a tuner's candidates — paper 4's search over the MPC
/// weights, the variants of one experiment on one joint — all identify the same joint: each
/// identification is about half of such a run. A few entries: one search at a time per
/// worker or thread.
static IDENTIFIED: std::sync::Mutex<Vec<(String, Identification)>> =
    std::sync::Mutex::new(Vec::new());
const IDENTIFIED_KEPT: usize = 4;

/// [`identify_joint`], remembered: the same bench gives the same identification, bit for
/// bit. The bench's `params_json` must hold everything its dynamics depend on (the
/// registry's plants record all their parameters, a joint view its held inputs too).
pub fn identify_joint_cached(
    bench: &dyn Plant,
    map_grid: usize,
    noise_scale: f64,
    seed: u64,
) -> Result<Identification, ConfigError> {
    let key = format!(
        "{}|{}|{map_grid}|{:016x}|{seed}",
        bench.info().id,
        serde_json::Value::Object(bench.params_json()),
        noise_scale.to_bits()
    );
    let hit = |c: &mut Vec<(String, Identification)>| {
        let i = c.iter().position(|(k, _)| *k == key)?;
        let e = c.remove(i);
        c.push(e.clone());
        Some(e.1)
    };
    if let Some(id) = IDENTIFIED.lock().ok().as_deref_mut().and_then(hit) {
        return Ok(id);
    }
    let id = identify_joint(bench, map_grid, noise_scale, seed)?;
    if let Ok(mut c) = IDENTIFIED.lock() {
        if c.len() >= IDENTIFIED_KEPT {
            c.remove(0);
        }
        c.push((key, id.clone()));
    }
    Ok(id)
}

/// Factors on an identified model's inertia I, damping K_d and stiffness K_s: paper 4
/// section 6.3 disturbs the MPC's model this way (set 1: I and K_d ×1.5; set 2: K_s ×1.5,
/// K_d ×0.5) to show what automatic tuning recovers. The torque model's K_s(θ) of eq. (3.15)
/// is scaled whole (K_sm and m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disturbance {
    pub inertia: f64,
    pub k_d: f64,
    pub k_s: f64,
}

impl Default for Disturbance {
    fn default() -> Self {
        Self {
            inertia: 1.0,
            k_d: 1.0,
            k_s: 1.0,
        }
    }
}

/// One identified model of the joint, as a plant.
pub struct SoftModel {
    kind: ModelKind,
    id: Identification,
    info: PlantInfo,
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// The impedance models' spring: the stiffness at mid-range pressures.
    k_s: f64,
    x_op: Vec<f64>,
    u_op: Vec<f64>,
    disturbance: Disturbance,
}

impl SoftModel {
    /// The model `kind` identified as `id`, with the valve limits `lo`, `hi`, its I, K_d and
    /// K_s multiplied by `dist`.
    pub fn new(
        kind: ModelKind,
        mut id: Identification,
        lo: &[f64],
        hi: &[f64],
        dist: Disturbance,
    ) -> Result<Self, ConfigError> {
        id.link.inertia *= dist.inertia;
        id.link.k_d *= dist.k_d;
        id.torque.k_sm *= dist.k_s;
        id.torque.m *= dist.k_s;
        id.link.stiffness_correction *= dist.k_s;
        let states = match kind {
            ModelKind::Impedance2 => vec![angle("theta"), rate("theta_dot")],
            ModelKind::Impedance4 | ModelKind::Torque | ModelKind::Learned => {
                vec![
                    angle("theta"),
                    rate("theta_dot"),
                    sig("P0", "psi"),
                    sig("P1", "psi"),
                ]
            }
            ModelKind::Plant => {
                return Err(ConfigError::new(
                    "controller.model",
                    "'plant' is not an identified model",
                ))
            }
        };
        let nx = states.len();
        let info = PlantInfo {
            id: "soft-joint-model",
            name: "Identified soft-joint model (paper 4, chapter 3)",
            paper: "Paper 4, eqs. (3.3), (3.10)–(3.18)",
            states,
            inputs: vec![sig("P_D0", "psi"), sig("P_D1", "psi")],
            outputs: vec![angle("theta")],
            output_states: vec![0],
            disturbances: vec![],
            joints: vec![Joint { pos: 0, vel: 1 }],
            joint_states: vec![(0..nx).collect()],
            trim_hold: vec![],
            torques: vec![sig("tau", "N·m")],
            time_scales: None,
        };
        let k_s = id.torque.k_sm + id.link.stiffness_correction;
        let mid = 0.5 * (lo[0] + hi[0]);
        let p_ss = mid * id.pressure.b / id.pressure.a;
        let theta_op = match kind {
            ModelKind::Torque => (id.torque.beta0 - id.torque.beta1) * p_ss / id.torque.k_sm,
            ModelKind::Learned => {
                let net = id.learned.as_ref().ok_or_else(|| {
                    ConfigError::new("controller.model", "the learned model has no network")
                })?;
                let s = net.steady_state(p_ss, p_ss, id.pressure.a / id.pressure.b);
                if !s.found {
                    return Err(ConfigError::new(
                        "controller.model",
                        format!("the learned network has no rest angle at mid-range pressures ({p_ss:.1} psi): retrain it (more data or epochs)"),
                    ));
                }
                s.theta
            }
            _ => id.map.eval(mid, mid),
        };
        let x_op = if nx == 2 {
            vec![theta_op, 0.0]
        } else {
            vec![theta_op, 0.0, p_ss, p_ss]
        };
        Ok(Self {
            kind,
            id,
            info,
            lo: lo.to_vec(),
            hi: hi.to_vec(),
            k_s,
            x_op,
            u_op: vec![mid, mid],
            disturbance: dist,
        })
    }

    pub fn identification(&self) -> &Identification {
        &self.id
    }

    /// K_s(θ) of eq. (3.15), its max rounded over 1° (softplus).
    fn stiffness<T: Scalar>(&self, theta: T) -> T {
        crate::plant::soft_joint::degrees_beyond_15(theta) * self.id.torque.m + self.id.torque.k_sm
    }

    fn joint_torque<T: Scalar>(&self, x: &[T], u: &[T]) -> T {
        match self.kind {
            ModelKind::Impedance2 => (self.id.map.eval(u[0], u[1]) - x[0]) * self.k_s,
            ModelKind::Impedance4 => {
                (self.id.map.eval(u[0], u[1]) - self.id.map.eval(x[2], x[3])) * self.k_s
            }
            ModelKind::Learned => {
                let net = self.id.learned.as_ref().expect("checked in new");
                let r = self.id.pressure.a / self.id.pressure.b;
                let held = net.steady_angle(u[0] / r, u[1] / r, r);
                (held - net.steady_angle(x[2], x[3], r)) * self.k_s
            }
            _ => {
                x[2] * self.id.torque.beta0
                    - x[3] * self.id.torque.beta1
                    - self.stiffness(x[0]) * x[0]
            }
        }
    }

    fn deriv<T: Scalar>(&self, x: &[T], u: &[T], _d: &[T], dx: &mut [T]) {
        let l = &self.id.link;
        let tau = self.joint_torque(x, u) - x[1] * l.k_d;
        dx[0] = x[1];
        dx[1] = tau / l.inertia;
        if x.len() == 4 {
            let p = &self.id.pressure;
            dx[2] = u[0] * p.b - x[2] * p.a;
            dx[3] = u[1] * p.b - x[3] * p.a;
        }
    }

    fn actuator_torques<T: Scalar>(&self, x: &[T], u: &[T], out: &mut [T]) {
        out[0] = self.joint_torque(x, u);
    }

    /// The model's JSON for the run's controller info: what was identified.
    pub fn to_json(&self) -> serde_json::Value {
        let (t, l, p) = (&self.id.torque, &self.id.link, &self.id.pressure);
        let learned = self.id.learned.as_ref().map(|net| {
            let (x, u) = (&self.x_op, &self.u_op);
            let s = net.steady_state(x[2], x[3], p.a / p.b);
            serde_json::json!({
                "layers": net.net.sizes,
                "period": net.period,
                "rest_angle": s.theta,
                "slope": s.gradient,
                "one_step_gradient": net.one_step_gradient(&[0.0, x[0], x[2], x[3], u[0], u[1]]),
            })
        });
        serde_json::json!({
            "learned": learned,
            "kind": self.kind.as_str(),
            "pressure": {"a": p.a, "b": p.b},
            "torque": {"beta0": t.beta0, "beta1": t.beta1, "k_sm": t.k_sm, "m": t.m},
            "link": {"inertia": l.inertia, "k_d": l.k_d, "stiffness_correction": l.stiffness_correction},
            "k_s_mid": self.k_s,
            "disturbance": {"inertia": self.disturbance.inertia, "k_d": self.disturbance.k_d, "k_s": self.disturbance.k_s},
            "operating_point": {"x": self.x_op, "u": self.u_op},
        })
    }
}

impl Plant for SoftModel {
    crate::plant::impl_dynamics!();
    crate::plant::impl_torques!();
    fn info(&self) -> &PlantInfo {
        &self.info
    }
    fn input_limits(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }
    fn operating_point(&self) -> (Vec<f64>, Vec<f64>) {
        (self.x_op.clone(), self.u_op.clone())
    }
    fn check_state(&self, x: &[f64]) -> Option<String> {
        x.iter()
            .any(|v| !v.is_finite())
            .then(|| "model state not finite".to_string())
    }
    fn effort_map(&self) -> DMatrix<f64> {
        DMatrix::from_column_slice(2, 1, &[1.0, -1.0])
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        match self.to_json() {
            serde_json::Value::Object(m) => m,
            _ => serde_json::Map::new(),
        }
    }
}

/// Indices of the model's states in the plant's state vector, matched by name.
pub fn state_map(model: &PlantInfo, plant: &PlantInfo) -> Result<Vec<usize>, ConfigError> {
    model
        .states
        .iter()
        .map(|s| {
            plant
                .states
                .iter()
                .position(|p| p.name == s.name)
                .ok_or_else(|| {
                    ConfigError::new(
                        "controller.model",
                        format!("the plant has no state '{}' for the model", s.name),
                    )
                })
        })
        .collect()
}
