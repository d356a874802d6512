//! Scenarios: the reference each output should follow (with exact derivatives and any future
//! value, so MPC can preview it), the initial state, and where steps happen (for metrics).
//!
//! - `step` — a step of every (or one) output; `step-sequence` — paper 4's 30° steps from −60°
//!   to 60° every 10 s (thesis Tables 4.1–4.4); `sine` — paper 1's ±30° sinusoids at
//!   0.25 / 0.5 / 1 Hz; `regulate` — return to the operating point from an offset (paper 2's
//!   (0.5°, 1°, 2°)); `multi-step` — all joints from one pose to another (paper 4 King Louie,
//!   paper 5 unit step); `line` — the tip follows a straight Cartesian line, joint references
//!   by inverse kinematics (paper 3, eq. 2).

use crate::params::{ConfigError, ParamSpec, Params};
use crate::plant::{trim, Plant};
use num_dual::Dual2_64;
use std::f64::consts::PI;

pub use crate::reference::{RefSample, Reference};

/// A step in one output's reference, for step metrics.
#[derive(Clone, Copy, Debug)]
pub struct StepEvent {
    pub output: usize,
    pub time: f64,
}

pub trait Scenario: Reference + Send {
    fn initial_state(&self) -> &[f64];
    /// The command that holds the initial state (what the actuators did before t = 0).
    fn initial_input(&self) -> &[f64];
    /// Steps of the reference after t = 0 (empty for non-step scenarios).
    fn steps(&self) -> &[StepEvent];
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value>;
}

/// Small tolerance so a step at t = 10 s is seen at the sample whose time is 9.999999….
const T_EPS: f64 = 1e-9;

/// Piecewise-constant references (step, step-sequence, multi-step) share this.
struct Piecewise {
    /// Per output: (time, value) with times ascending; first time is −∞.
    levels: Vec<Vec<(f64, f64)>>,
    x0: Vec<f64>,
    u0: Vec<f64>,
    steps: Vec<StepEvent>,
    params: serde_json::Map<String, serde_json::Value>,
}

impl Piecewise {
    fn new(
        plant: &dyn Plant,
        levels: Vec<Vec<(f64, f64)>>,
        params: serde_json::Map<String, serde_json::Value>,
        prefix: &str,
    ) -> Result<Self, ConfigError> {
        let y0: Vec<f64> = levels.iter().map(|l| l[0].1).collect();
        let (x0, u0) = trim(plant, &y0)
            .map_err(|e| ConfigError::new(prefix, format!("cannot start at rest: {e}")))?;
        let mut steps = Vec::new();
        for (o, l) in levels.iter().enumerate() {
            for w in l.windows(2) {
                if w[1].1 != w[0].1 {
                    steps.push(StepEvent {
                        output: o,
                        time: w[1].0,
                    });
                }
            }
        }
        steps.sort_by(|a, b| a.time.total_cmp(&b.time));
        Ok(Self {
            levels,
            x0,
            u0,
            steps,
            params,
        })
    }
}

impl Reference for Piecewise {
    fn ny(&self) -> usize {
        self.levels.len()
    }
    fn sample(&self, t: f64, out: &mut RefSample) {
        for (o, l) in self.levels.iter().enumerate() {
            let v = l
                .iter()
                .take_while(|(ts, _)| t + T_EPS >= *ts)
                .last()
                .map_or(l[0].1, |p| p.1);
            out.y[o] = v;
            out.dy[o] = 0.0;
            out.ddy[o] = 0.0;
        }
    }
}

impl Scenario for Piecewise {
    fn initial_state(&self) -> &[f64] {
        &self.x0
    }
    fn initial_input(&self) -> &[f64] {
        &self.u0
    }
    fn steps(&self) -> &[StepEvent] {
        &self.steps
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.params.clone()
    }
}

/// The plant's outputs at its operating point.
fn op_output(plant: &dyn Plant) -> Vec<f64> {
    let (x, _) = plant.operating_point();
    let mut y = vec![0.0; plant.info().ny()];
    plant.output(&x, &mut y);
    y
}

/// Broadcast a one-element vector to n, or check it has n elements.
fn per_output(field: &str, v: &[f64], n: usize) -> Result<Vec<f64>, ConfigError> {
    crate::params::per_item(field, v, n, "output")
}

/// Which outputs a scenario moves: 0 = all, k = output k only (1-based).
fn moves(field: &str, joint: usize, n: usize) -> Result<Vec<bool>, ConfigError> {
    if joint > n {
        return Err(ConfigError::new(
            field,
            format!("the plant has {n} outputs; use 0 (all) or 1..{n}"),
        ));
    }
    Ok((0..n).map(|o| joint == 0 || joint == o + 1).collect())
}

crate::params! {
    /// A step of every output (or one) away from the operating point.
    pub struct StepParams {
        /// Step size added to the operating-point output.
        size: f64 = 0.5, "rad", [-10.0, 10.0];
        /// Time of the step.
        time: f64 = 0.5, "s", [0.0, 3600.0];
        /// Output that steps: 0 = all, k = output k only.
        joint: usize = 0, "", [0, 16];
    }
}

crate::params! {
    /// Paper 4: steps of `increment` from `from` to `to` every `dwell` seconds.
    pub struct StepSequenceParams {
        /// First level (thesis: −60°).
        from: f64 = -1.0471975511965976, "rad", [-10.0, 10.0];
        /// Last level (thesis: 60°).
        to: f64 = 1.0471975511965976, "rad", [-10.0, 10.0];
        /// Step size (thesis: 30°).
        increment: f64 = 0.5235987755982988, "rad", [1e-6, 10.0];
        /// Time at each level (thesis: 10 s).
        dwell: f64 = 10.0, "s", [1e-3, 3600.0];
        /// Come back down to `from` after reaching `to`.
        round_trip: bool = false, "", [0, 0];
        /// Times the sequence runs (with `round_trip` and one increment from `from` to `to`, a
        /// square wave: the thesis's ±30° at 0.2 Hz, Figs. 4.7–4.8).
        repeat: usize = 1, "", [1, 1000];
        /// Output that steps: 0 = all, k = output k only.
        joint: usize = 0, "", [0, 16];
    }
}

crate::params! {
    /// Sinusoid y = offset + A sin(2π f t) (paper 1: ±30° at 0.25, 0.5, 1 Hz).
    pub struct SineParams {
        /// Amplitude.
        amplitude: f64 = 0.5235987755982988, "rad", [0.0, 10.0];
        /// Frequency.
        frequency: f64 = 0.5, "Hz", [0.0, 100.0];
        /// Centre per output; empty = the operating point.
        offset: Vec<f64> = vec![], "rad", [-10.0, 10.0];
        /// Output that moves: 0 = all, k = output k only.
        joint: usize = 0, "", [0, 16];
    }
}

crate::params! {
    /// Regulation to the operating point from offset joint angles (paper 2: 0.5°, 1°, 2°).
    pub struct RegulateParams {
        /// Initial offset of each output from the operating point (one value = all).
        initial: Vec<f64> = vec![0.05], "rad", [-10.0, 10.0];
    }
}

crate::params! {
    /// All joints from one pose to another (paper 4 King Louie, paper 5 unit step).
    pub struct MultiStepParams {
        /// Start pose, one value per output (one value = all).
        from: Vec<f64> = vec![0.0], "rad", [-10.0, 10.0];
        /// Target pose, one value per output (one value = all).
        to: Vec<f64> = vec![0.5], "rad", [-10.0, 10.0];
        /// Time of the step.
        time: f64 = 0.5, "s", [0.0, 3600.0];
    }
}

crate::params! {
    /// Straight tip line (paper 3) with a quintic (rest-to-rest) time law.
    pub struct LineParams {
        /// Start point (paper 3: (0.438, 0.315) m).
        start: Vec<f64> = vec![0.438, 0.315], "m", [-10.0, 10.0];
        /// End point (paper 3: (0.168, 0.491) m).
        end: Vec<f64> = vec![0.168, 0.491], "m", [-10.0, 10.0];
        /// Time the motion starts.
        time: f64 = 0.5, "s", [0.0, 3600.0];
        /// Duration of the motion. Not in the paper: 2 s.
        move_time: f64 = 2.0, "s", [1e-3, 3600.0];
    }
}

struct Sine {
    p: SineParams,
    centre: Vec<f64>,
    mask: Vec<bool>,
    x0: Vec<f64>,
    u0: Vec<f64>,
}

impl Reference for Sine {
    fn ny(&self) -> usize {
        self.centre.len()
    }
    fn sample(&self, t: f64, out: &mut RefSample) {
        let w = 2.0 * PI * self.p.frequency;
        let (s, c) = (crate::math::sin(w * t), crate::math::cos(w * t));
        for o in 0..self.centre.len() {
            let a = if self.mask[o] { self.p.amplitude } else { 0.0 };
            out.y[o] = self.centre[o] + a * s;
            out.dy[o] = a * w * c;
            out.ddy[o] = -a * w * w * s;
        }
    }
}

impl Scenario for Sine {
    fn initial_state(&self) -> &[f64] {
        &self.x0
    }
    fn initial_input(&self) -> &[f64] {
        &self.u0
    }
    fn steps(&self) -> &[StepEvent] {
        &[]
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
}

struct Regulate {
    p: RegulateParams,
    y_op: Vec<f64>,
    x0: Vec<f64>,
    u0: Vec<f64>,
}

impl Reference for Regulate {
    fn ny(&self) -> usize {
        self.y_op.len()
    }
    fn sample(&self, _t: f64, out: &mut RefSample) {
        out.y.copy_from_slice(&self.y_op);
        out.dy.fill(0.0);
        out.ddy.fill(0.0);
    }
}

impl Scenario for Regulate {
    fn initial_state(&self) -> &[f64] {
        &self.x0
    }
    fn initial_input(&self) -> &[f64] {
        &self.u0
    }
    fn steps(&self) -> &[StepEvent] {
        &[]
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
}

/// Tip line: p(t) = start + s(τ)(end − start), τ = (t − t0)/T, s = 10τ³ − 15τ⁴ + 6τ⁵; joint
/// references by the plant's inverse kinematics evaluated in second-order dual numbers, so
/// q̇_d and q̈_d are exact.
struct Line {
    p: LineParams,
    plant: Box<dyn Plant>,
    x0: Vec<f64>,
    u0: Vec<f64>,
}

impl Line {
    fn tip(&self, t: f64) -> [Dual2_64; 2] {
        let tau = ((t - self.p.time) / self.p.move_time).clamp(0.0, 1.0);
        let moving = t > self.p.time && t < self.p.time + self.p.move_time;
        // τ as a dual number in t: dτ/dt = 1/T while moving.
        let td = Dual2_64::new(tau, if moving { 1.0 / self.p.move_time } else { 0.0 }, 0.0);
        let s = td * td * td * (td * (td * 6.0 - 15.0) + 10.0);
        let (a, b) = (&self.p.start, &self.p.end);
        [s * (b[0] - a[0]) + a[0], s * (b[1] - a[1]) + a[1]]
    }
}

impl Reference for Line {
    fn ny(&self) -> usize {
        2
    }
    fn sample(&self, t: f64, out: &mut RefSample) {
        // Reachability of the whole line was checked at construction.
        if let Some(Ok(q)) = self.plant.inverse_kinematics_dual2(self.tip(t)) {
            for o in 0..2 {
                out.y[o] = q[o].re;
                out.dy[o] = q[o].v1;
                out.ddy[o] = q[o].v2;
            }
        }
    }
}

impl Scenario for Line {
    fn initial_state(&self) -> &[f64] {
        &self.x0
    }
    fn initial_input(&self) -> &[f64] {
        &self.u0
    }
    fn steps(&self) -> &[StepEvent] {
        &[]
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.p.to_json()
    }
}

/// A registry entry: one per scenario id.
pub struct ScenarioEntry {
    pub id: &'static str,
    pub name: &'static str,
    pub specs: fn() -> Vec<ParamSpec>,
    /// Settings this scenario implies (e.g. its natural duration), before plant and user ones.
    pub defaults: &'static [(&'static str, &'static str)],
    /// Build on the true plant (its operating point and, for `line`, its kinematics). The
    /// second plant is a spare copy a scenario may keep (the line keeps one for IK).
    pub build: fn(
        &dyn Plant,
        Box<dyn Plant>,
        &[(String, String)],
    ) -> Result<Box<dyn Scenario>, ConfigError>,
}

fn build_step(
    plant: &dyn Plant,
    _: Box<dyn Plant>,
    o: &[(String, String)],
) -> Result<Box<dyn Scenario>, ConfigError> {
    let p = StepParams::from_overrides("scenario", o)?;
    let y0 = op_output(plant);
    let mask = moves("scenario.joint", p.joint, y0.len())?;
    let levels = y0
        .iter()
        .zip(&mask)
        .map(|(&y, &m)| {
            vec![
                (f64::NEG_INFINITY, y),
                (p.time, if m { y + p.size } else { y }),
            ]
        })
        .collect();
    Ok(Box::new(Piecewise::new(
        plant,
        levels,
        p.to_json(),
        "scenario",
    )?))
}

fn build_step_sequence(
    plant: &dyn Plant,
    _: Box<dyn Plant>,
    o: &[(String, String)],
) -> Result<Box<dyn Scenario>, ConfigError> {
    let p = StepSequenceParams::from_overrides("scenario", o)?;
    let y0 = op_output(plant);
    let mask = moves("scenario.joint", p.joint, y0.len())?;
    let dir = if p.to >= p.from { 1.0 } else { -1.0 };
    let n = ((p.to - p.from).abs() / p.increment + 1e-9).floor() as usize;
    if n > 1000 {
        return Err(ConfigError::new(
            "scenario.increment",
            "gives more than 1000 steps",
        ));
    }
    let mut vals: Vec<f64> = (0..=n)
        .map(|k| p.from + dir * p.increment * k as f64)
        .collect();
    if p.round_trip {
        let back: Vec<f64> = vals.iter().rev().skip(1).copied().collect();
        vals.extend(back);
    }
    if vals.len() * p.repeat > 10_000 {
        return Err(ConfigError::new(
            "scenario.repeat",
            "gives more than 10000 levels",
        ));
    }
    // A round trip ends where it began, so the next run continues from its second level.
    let once: Vec<f64> = vals.iter().skip(p.round_trip as usize).copied().collect();
    for _ in 1..p.repeat {
        vals.extend(&once);
    }
    let levels = y0
        .iter()
        .zip(&mask)
        .map(|(&y, &m)| {
            vals.iter()
                .enumerate()
                .map(|(k, &v)| {
                    (
                        if k == 0 {
                            f64::NEG_INFINITY
                        } else {
                            k as f64 * p.dwell
                        },
                        if m { v } else { y },
                    )
                })
                .collect()
        })
        .collect();
    Ok(Box::new(Piecewise::new(
        plant,
        levels,
        p.to_json(),
        "scenario",
    )?))
}

fn build_multi_step(
    plant: &dyn Plant,
    _: Box<dyn Plant>,
    o: &[(String, String)],
) -> Result<Box<dyn Scenario>, ConfigError> {
    let p = MultiStepParams::from_overrides("scenario", o)?;
    let n = plant.info().ny();
    let from = per_output("scenario.from", &p.from, n)?;
    let to = per_output("scenario.to", &p.to, n)?;
    let levels = (0..n)
        .map(|i| vec![(f64::NEG_INFINITY, from[i]), (p.time, to[i])])
        .collect();
    Ok(Box::new(Piecewise::new(
        plant,
        levels,
        p.to_json(),
        "scenario",
    )?))
}

fn build_sine(
    plant: &dyn Plant,
    _: Box<dyn Plant>,
    o: &[(String, String)],
) -> Result<Box<dyn Scenario>, ConfigError> {
    let p = SineParams::from_overrides("scenario", o)?;
    let n = plant.info().ny();
    let centre = if p.offset.is_empty() {
        op_output(plant)
    } else {
        per_output("scenario.offset", &p.offset, n)?
    };
    let mask = moves("scenario.joint", p.joint, n)?;
    let (x0, u0) = trim(plant, &centre)
        .map_err(|e| ConfigError::new("scenario.offset", format!("cannot start at rest: {e}")))?;
    // The peaks must be reachable steady states too, or the task is infeasible by design.
    for sign in [1.0, -1.0] {
        let peak: Vec<f64> = (0..n)
            .map(|i| centre[i] + if mask[i] { sign * p.amplitude } else { 0.0 })
            .collect();
        trim(plant, &peak).map_err(|e| {
            ConfigError::new("scenario.amplitude", format!("peak not reachable: {e}"))
        })?;
    }
    Ok(Box::new(Sine {
        p,
        centre,
        mask,
        x0,
        u0,
    }))
}

fn build_regulate(
    plant: &dyn Plant,
    _: Box<dyn Plant>,
    o: &[(String, String)],
) -> Result<Box<dyn Scenario>, ConfigError> {
    let p = RegulateParams::from_overrides("scenario", o)?;
    let info = plant.info();
    let offs = per_output("scenario.initial", &p.initial, info.ny())?;
    let (mut x0, _) = plant.operating_point();
    let y_op = op_output(plant);
    for (i, &s) in info.output_states.iter().enumerate() {
        x0[s] += offs[i];
    }
    if let Some(r) = plant.check_state(&x0) {
        return Err(ConfigError::new("scenario.initial", r));
    }
    let (_, u0) = plant.operating_point();
    Ok(Box::new(Regulate { p, y_op, x0, u0 }))
}

fn build_line(
    plant: &dyn Plant,
    spare: Box<dyn Plant>,
    o: &[(String, String)],
) -> Result<Box<dyn Scenario>, ConfigError> {
    let p = LineParams::from_overrides("scenario", o)?;
    crate::params::check_len("scenario.start", &p.start, 2)?;
    crate::params::check_len("scenario.end", &p.end, 2)?;
    if plant
        .inverse_kinematics_dual2([Dual2_64::from(0.0); 2])
        .is_none()
    {
        return Err(ConfigError::new(
            "scenario",
            format!(
                "'line' needs a planar arm with inverse kinematics; '{}' has none",
                plant.info().id
            ),
        ));
    }
    let line = Line {
        p,
        plant: spare,
        x0: Vec::new(),
        u0: Vec::new(),
    };
    // Every point of the line must be reachable.
    for k in 0..=100 {
        let t = line.p.time + line.p.move_time * k as f64 / 100.0;
        if let Some(Err(e)) = line.plant.inverse_kinematics_dual2(line.tip(t)) {
            return Err(ConfigError::new(
                if k == 0 {
                    "scenario.start"
                } else {
                    "scenario.end"
                },
                e,
            ));
        }
    }
    let mut r = RefSample::new(2);
    line.sample(0.0, &mut r);
    let (x0, u0) = trim(plant, &r.y)
        .map_err(|e| ConfigError::new("scenario.start", format!("cannot start at rest: {e}")))?;
    Ok(Box::new(Line { x0, u0, ..line }))
}

/// The scenario registry.
pub const SCENARIOS: &[ScenarioEntry] = &[
    ScenarioEntry {
        id: "step",
        name: "Step",
        specs: StepParams::specs,
        defaults: &[("sim.duration", "5")],
        build: build_step,
    },
    ScenarioEntry {
        id: "step-sequence",
        name: "Step sequence (paper 4)",
        specs: StepSequenceParams::specs,
        defaults: &[("sim.duration", "50")],
        build: build_step_sequence,
    },
    ScenarioEntry {
        id: "sine",
        name: "Sinusoid (paper 1)",
        specs: SineParams::specs,
        defaults: &[("sim.duration", "10")],
        build: build_sine,
    },
    ScenarioEntry {
        id: "regulate",
        name: "Regulation from an initial offset (paper 2)",
        specs: RegulateParams::specs,
        defaults: &[("sim.duration", "5")],
        build: build_regulate,
    },
    ScenarioEntry {
        id: "multi-step",
        name: "Multi-joint step (papers 4, 5)",
        specs: MultiStepParams::specs,
        defaults: &[("sim.duration", "5")],
        build: build_multi_step,
    },
    ScenarioEntry {
        id: "line",
        name: "Cartesian straight line (paper 3)",
        specs: LineParams::specs,
        defaults: &[("sim.duration", "3")],
        build: build_line,
    },
];

pub fn entry(id: &str) -> Result<&'static ScenarioEntry, ConfigError> {
    SCENARIOS.iter().find(|e| e.id == id).ok_or_else(|| {
        let ids: Vec<_> = SCENARIOS.iter().map(|e| e.id).collect();
        ConfigError::new(
            "scenario",
            format!("unknown scenario '{id}' (known: {})", ids.join(", ")),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant;

    fn scen(
        plant_id: &str,
        id: &str,
        o: &[(&str, &str)],
    ) -> Result<Box<dyn Scenario>, ConfigError> {
        let p = plant::build(plant_id, &[]).unwrap();
        let spare = plant::build(plant_id, &[]).unwrap();
        let o: Vec<(String, String)> = o
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        (entry(id)?.build)(p.as_ref(), spare, &o)
    }

    #[test]
    fn step_sequence_levels_and_events() {
        let s = scen("soft-joint", "step-sequence", &[]).unwrap();
        let mut r = RefSample::new(1);
        let expect = [
            (0.0, -60.0),
            (9.99, -60.0),
            (10.0, -30.0),
            (25.0, 0.0),
            (45.0, 60.0),
        ];
        for (t, deg) in expect {
            s.sample(t, &mut r);
            assert!(
                (r.y[0].to_degrees() - deg).abs() < 1e-9,
                "t={t}: {}",
                r.y[0].to_degrees()
            );
        }
        assert_eq!(s.steps().len(), 4);
        // Starts at rest at −60°.
        assert!((s.initial_state()[0].to_degrees() + 60.0).abs() < 1e-9);
    }

    #[test]
    fn line_reference_derivatives_are_exact() {
        let s = scen("scara", "line", &[]).unwrap();
        let (mut r0, mut rp, mut rm) = (RefSample::new(2), RefSample::new(2), RefSample::new(2));
        let (t, h) = (1.3, 1e-5);
        s.sample(t, &mut r0);
        s.sample(t + h, &mut rp);
        s.sample(t - h, &mut rm);
        for o in 0..2 {
            let d1 = (rp.y[o] - rm.y[o]) / (2.0 * h);
            let d2 = (rp.dy[o] - rm.dy[o]) / (2.0 * h);
            assert!((d1 - r0.dy[o]).abs() < 1e-6, "{d1} {}", r0.dy[o]);
            assert!((d2 - r0.ddy[o]).abs() < 1e-5, "{d2} {}", r0.ddy[o]);
        }
        // The tip stays on the straight line.
        let p = plant::build("scara", &[]).unwrap();
        for k in 0..=10 {
            s.sample(0.5 + 0.2 * k as f64, &mut r0);
            let tip = p.forward_kinematics(&r0.y).unwrap();
            let (a, b) = ([0.438, 0.315], [0.168, 0.491]);
            let cross = (b[0] - a[0]) * (tip[1] - a[1]) - (b[1] - a[1]) * (tip[0] - a[0]);
            assert!(cross.abs() < 1e-12);
        }
    }

    #[test]
    fn errors_name_fields() {
        assert_eq!(
            scen("direct-drive", "line", &[]).err().unwrap().field,
            "scenario"
        );
        assert_eq!(
            scen("scara", "line", &[("end", "1.0,1.0")])
                .err()
                .unwrap()
                .field,
            "scenario.end"
        );
        assert_eq!(
            scen("direct-drive", "multi-step", &[("to", "1,2,3")])
                .err()
                .unwrap()
                .field,
            "scenario.to"
        );
        assert_eq!(
            scen("soft-joint", "step", &[("joint", "2")])
                .err()
                .unwrap()
                .field,
            "scenario.joint"
        );
        assert!(entry("nope").is_err());
        // The soft joint cannot hold 100°.
        assert_eq!(
            scen("soft-joint", "sine", &[("amplitude", "1.75")])
                .err()
                .unwrap()
                .field,
            "scenario.amplitude"
        );
    }
}
