//! Browser bindings (wasm32 only) — the one module that knows about JavaScript.
//!
//! - [`WebRun`]: a run stepped in slices by the Web Worker, streaming [`Trace`] slices as batches
//!   and finishing with the same JSON/CSV as the CLI.
//! - [`Charts`](charts::Charts): the page's three plotters-canvas charts (main thread only:
//!   plotters measures text through the DOM).
//! - [`catalog`]: the schema of every plant, controller and scenario for the page's forms.
//!
//! Every error crosses the boundary as `{ field, message }`. A panic (none is expected: inputs
//! are validated first) aborts the module instance (`panic = "abort"`): its message is kept
//! for [`last_panic`] and written to the console, and the worker that called in reports it
//! with the configuration and is replaced (www/worker.js, www/pool.js).

pub mod charts;
pub mod experiments;
pub mod training;
pub mod tuning;

use crate::config::RunConfig;
use crate::params::ConfigError;
use crate::report::RunResult;
use crate::sim::{Simulation, Status, Trace};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

thread_local! {
    static LAST_PANIC: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

#[wasm_bindgen(start)]
pub fn start() {
    std::panic::set_hook(Box::new(|info| {
        // One line, as every error the page shows: "message (file:line)".
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".into());
        let at = info
            .location()
            .map_or(String::new(), |l| format!(" ({}:{})", l.file(), l.line()));
        LAST_PANIC.with(|p| p.replace(format!("{}{at}", what.replace('\n', " "))));
        console_error_panic_hook::hook(info);
    }));
}

/// The message of the last panic in this instance ("" if none): read by the worker after a
/// call trapped, so the page can say what failed.
#[wasm_bindgen]
pub fn last_panic() -> String {
    LAST_PANIC.with(|p| p.borrow().clone())
}

#[derive(Serialize)]
struct JsErr<'a> {
    field: &'a str,
    message: &'a str,
}

pub(crate) fn to_js_err(e: &ConfigError) -> JsValue {
    serde_wasm_bindgen::to_value(&JsErr {
        field: &e.field,
        message: &e.message,
    })
    .unwrap_or_else(|_| JsValue::from_str(&e.to_string()))
}

pub(crate) fn plain_err(field: &str, message: impl std::fmt::Display) -> JsValue {
    to_js_err(&ConfigError::new(field, message.to_string()))
}

pub(crate) fn ser<T: Serialize>(v: &T) -> Result<JsValue, JsValue> {
    // Maps as plain objects so JSON-shaped values read naturally in JS.
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| plain_err("internal", e))
}

/// The schema of every plant, controller, scenario and simulation setting.
#[wasm_bindgen]
pub fn catalog() -> Result<JsValue, JsValue> {
    ser(&crate::schema::catalog())
}

/// Validate a configuration without running it: `null` if valid, else `{ field, message }`.
#[wasm_bindgen]
pub fn validate(config: JsValue) -> JsValue {
    match parse_config(config).and_then(|c| c.build().map_err(|e| to_js_err(&e))) {
        Ok(_) => JsValue::NULL,
        Err(e) => e,
    }
}

/// A run's or a report's JSON text without its wall-clock figures
/// ([`crate::report::without_wall_clock`]), as JSON text: what the tests compare.
#[wasm_bindgen]
pub fn without_wall_clock(json: &str) -> Result<String, JsValue> {
    let v: serde_json::Value =
        serde_json::from_str(json).map_err(|e| plain_err("json", format!("not JSON: {e}")))?;
    Ok(crate::report::without_wall_clock(v).to_string())
}

/// A clock step in µs as the chart's key says it: "5", "0.1", "100".
fn tick(us: f64) -> String {
    if us >= 1.0 {
        format!("{us:.0}")
    } else {
        format!("{us:.1}")
    }
}

/// The link lengths the robot drawing (www/robot.js) scales its picture by, in m: the
/// plant's own where it has them; the pictures' proportions where it has none (the soft
/// arm's forearm, the direct-drive arm: their models carry inertias, not lengths).
fn drawing_lengths(p: &dyn crate::plant::Plant) -> Vec<f64> {
    let p_json = p.params_json();
    let len = |k: &str| p_json.get(k).and_then(|v| v.as_f64());
    match p.info().id {
        "scara" => vec![len("l1").unwrap_or(0.39), len("l2").unwrap_or(0.156)],
        "soft-arm" => vec![len("l1").unwrap_or(0.36), 0.3],
        "triple-pendulum" => vec![
            len("l1").unwrap_or(0.5),
            len("l2").unwrap_or(0.4),
            2.0 * len("h3").unwrap_or(0.245),
        ],
        "direct-drive" => vec![0.6, 0.4],
        _ => vec![0.3],
    }
}

/// A still picture of a plant with its default parameters at its operating point, for the
/// page's Start-here cards: `{ meta: { plant, link_lengths }, state }`, what the robot
/// drawing takes. An unknown plant is an error naming `plant`.
#[wasm_bindgen]
pub fn robot_picture(plant: &str) -> Result<JsValue, JsValue> {
    let p = crate::plant::build(plant, &[]).map_err(|e| to_js_err(&e))?;
    let (x, _) = p.operating_point();
    ser(&serde_json::json!({
        "meta": { "plant": plant, "link_lengths": drawing_lengths(p.as_ref()) },
        "state": x,
    }))
}

/// Build, run to the end and return the CLI's JSON (for tests and exact comparisons).
#[wasm_bindgen]
pub fn run_to_end(config: JsValue) -> Result<String, JsValue> {
    let cfg = parse_config(config)?;
    let r = crate::report::run(cfg).map_err(|e| to_js_err(&e))?;
    Ok(r.to_json().to_string())
}

pub(crate) fn parse_config(config: JsValue) -> Result<RunConfig, JsValue> {
    serde_wasm_bindgen::from_value(config)
        .map_err(|e| plain_err("config", format!("malformed run request: {e}")))
}

fn set(o: &js_sys::Object, k: &str, v: &JsValue) -> Result<(), JsValue> {
    js_sys::Reflect::set(o, &k.into(), v).map(|_| ())
}

fn cols_to_js(cols: &[Vec<f64>]) -> JsValue {
    cols.iter()
        .map(|c| JsValue::from(js_sys::Float64Array::from(c.as_slice())))
        .collect::<js_sys::Array>()
        .into()
}

/// A trace slice as plain JS typed arrays.
pub(crate) fn batch_to_js(b: &Trace) -> Result<JsValue, JsValue> {
    let o = js_sys::Object::new();
    set(&o, "t", &js_sys::Float64Array::from(b.t.as_slice()).into())?;
    set(&o, "state", &cols_to_js(&b.state))?;
    set(&o, "output", &cols_to_js(&b.output))?;
    set(&o, "reference", &cols_to_js(&b.reference))?;
    set(&o, "input", &cols_to_js(&b.input))?;
    set(&o, "command", &cols_to_js(&b.command))?;
    set(&o, "torque", &cols_to_js(&b.torque))?;
    set(
        &o,
        "solve_time_us",
        &js_sys::Float64Array::from(b.solve_time_us.as_slice()).into(),
    )?;
    set(
        &o,
        "iterations",
        &js_sys::Uint32Array::from(b.iterations.as_slice()).into(),
    )?;
    let miss: Vec<u8> = b.deadline_miss.iter().map(|&m| m as u8).collect();
    set(
        &o,
        "deadline_miss",
        &js_sys::Uint8Array::from(miss.as_slice()).into(),
    )?;
    set(&o, "signals", &cols_to_js(&b.signals))?;
    let paused: Vec<u8> = b.paused.iter().map(|&m| m as u8).collect();
    set(
        &o,
        "paused",
        &js_sys::Uint8Array::from(paused.as_slice()).into(),
    )?;
    let unsolved: Vec<u8> = b.unsolved.iter().map(|&m| m as u8).collect();
    set(
        &o,
        "unsolved",
        &js_sys::Uint8Array::from(unsolved.as_slice()).into(),
    )?;
    Ok(o.into())
}

pub(crate) fn js_f64(v: &JsValue) -> Vec<f64> {
    if v.is_instance_of::<js_sys::Float64Array>() {
        js_sys::Float64Array::from(v.clone()).to_vec()
    } else {
        // A plain array of numbers (e.g. a batch built by hand).
        js_sys::Array::from(v)
            .iter()
            .map(|x| x.as_f64().unwrap_or(f64::NAN))
            .collect()
    }
}

/// The inverse of [`batch_to_js`].
pub(crate) fn batch_from_js(v: &JsValue) -> Result<Trace, JsValue> {
    let get = |k: &str| js_sys::Reflect::get(v, &k.into());
    let cols = |k: &str| -> Result<Vec<Vec<f64>>, JsValue> {
        Ok(js_sys::Array::from(&get(k)?)
            .iter()
            .map(|c| js_f64(&c))
            .collect())
    };
    let iters = get("iterations")?;
    let miss = get("deadline_miss")?;
    let t = js_f64(&get("t")?);
    Ok(Trace {
        deadline_miss: if miss.is_undefined() {
            vec![false; t.len()]
        } else {
            js_f64(&miss).into_iter().map(|x| x != 0.0).collect()
        },
        t,
        state: cols("state")?,
        output: cols("output")?,
        reference: cols("reference")?,
        input: cols("input")?,
        command: if get("command")?.is_undefined() {
            Vec::new()
        } else {
            cols("command")?
        },
        solve_time_us: js_f64(&get("solve_time_us")?),
        iterations: js_f64(&iters).into_iter().map(|x| x as u32).collect(),
        unsolved: {
            let v = get("unsolved")?;
            if v.is_undefined() {
                vec![false; js_f64(&get("t")?).len()]
            } else {
                js_f64(&v).into_iter().map(|x| x != 0.0).collect()
            }
        },
        signals: if get("signals")?.is_undefined() {
            Vec::new()
        } else {
            cols("signals")?
        },
        paused: {
            let v = get("paused")?;
            if v.is_undefined() {
                Vec::new()
            } else {
                js_f64(&v).into_iter().map(|x| x != 0.0).collect()
            }
        },
        torque: if get("torque")?.is_undefined() {
            Vec::new()
        } else {
            cols("torque")?
        },
        running_cost: Vec::new(),
    })
}

/// Signal description for the page (names, units, display scaling).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SignalMeta {
    pub name: String,
    pub unit: String,
    pub display_unit: String,
    pub display_scale: f64,
}

/// What the page needs to draw a run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunMeta {
    pub plant: String,
    pub states: Vec<SignalMeta>,
    pub outputs: Vec<SignalMeta>,
    pub inputs: Vec<SignalMeta>,
    /// Actuator torques (N·m), the torque chart's series.
    #[serde(default)]
    pub torques: Vec<SignalMeta>,
    pub duration: f64,
    pub control_period: f64,
    /// The control-period budget in µs.
    pub budget_us: f64,
    /// How the solve times are measured (the note under the chart).
    pub timing: String,
    /// The same in a few words, for the chart's key ("wall clock, 5 µs ticks", "estimated
    /// (coarse clock)").
    #[serde(default)]
    pub timing_short: String,
    /// The wall clock's resolution in µs when solves are timed by it (readings below it are
    /// drawn as "below resolution", not as values); 0 otherwise.
    #[serde(default)]
    pub resolution_us: f64,
    /// Tip position of a planar arm at the initial state, if any (robot drawing scale).
    pub link_lengths: Vec<f64>,
    /// The controller's per-step signals (see `Controller::signal_names`).
    #[serde(default)]
    pub signals: Vec<String>,
    /// Whether batches carry the tip's Cartesian path (`tip`, `tip_ref`): planar arms with
    /// forward kinematics.
    #[serde(default)]
    pub has_tip: bool,
    /// (angle, rate) state indices of each joint, for phase portraits.
    #[serde(default)]
    pub joints: Vec<[usize; 2]>,
}

/// The tip's path (x, y columns) and the reference's, through the plant's forward kinematics;
/// `None` for plants without it.
fn tip_paths(sim: &Simulation, b: &Trace) -> Option<(Vec<Vec<f64>>, Vec<Vec<f64>>)> {
    let p = sim.plant();
    let info = p.info();
    p.forward_kinematics(&vec![0.0; info.nx()])?;
    let n = b.t.len();
    let mut tip = vec![Vec::with_capacity(n), Vec::with_capacity(n)];
    let mut tref = vec![Vec::with_capacity(n), Vec::with_capacity(n)];
    let mut q = vec![0.0; info.nx()];
    for k in 0..n {
        for (i, c) in b.state.iter().enumerate() {
            q[i] = c[k];
        }
        let a = p.forward_kinematics(&q)?;
        // The reference is in joint angles (one per output): place it on the joints.
        for (o, j) in info.joints.iter().enumerate() {
            q[j.pos] = b.reference[o][k];
        }
        let r = p.forward_kinematics(&q)?;
        for d in 0..2 {
            tip[d].push(a[d]);
            tref[d].push(r[d]);
        }
    }
    Some((tip, tref))
}

/// A run stepped by the worker.
#[wasm_bindgen]
pub struct WebRun {
    config: RunConfig,
    sim: Option<Simulation>,
    result: Option<RunResult>,
    sent: usize,
    timing: String,
    timing_short: String,
    resolution_us: f64,
    /// [`Self::debug_panic_at`]'s step.
    panic_at: Option<usize>,
    /// The download being written ([`Self::export_begin`]).
    export: Option<crate::export::Export>,
    /// The calibration's measured level at the end ([`Self::use_clock_scale`]).
    clock_scale: Option<f64>,
}

#[wasm_bindgen]
impl WebRun {
    /// `config`: `{ plant, controller, scenario, set: [[key, value], …] }`.
    #[wasm_bindgen(constructor)]
    pub fn new(config: JsValue) -> Result<WebRun, JsValue> {
        let config = parse_config(config)?;
        let sim = config.build().map_err(|e| to_js_err(&e))?;
        let timing = match sim.settings().timing {
            crate::sim::settings::Timing::Wall => "wall clock per solve".to_string(),
            crate::sim::settings::Timing::Iterations => {
                format!(
                    "work × {} µs (work: iterations; iLQG: stage passes × variables)",
                    sim.settings().iteration_cost_us
                )
            }
        };
        let timing_short = match sim.settings().timing {
            crate::sim::settings::Timing::Wall => "wall clock".to_string(),
            crate::sim::settings::Timing::Iterations => "deterministic: work model".to_string(),
        };
        Ok(WebRun {
            config,
            sim: Some(sim),
            result: None,
            sent: 0,
            timing,
            timing_short,
            resolution_us: 0.0,
            panic_at: None,
            export: None,
            clock_scale: None,
        })
    }

    /// Switch solve timing to `fixed + work × cost` (work: iterations, or a controller's own
    /// measure, [`crate::control::SolveStats::work`]), calibrated now on this machine
    /// ([`crate::sim::Simulation::calibrate`]); returns the fixed cost per solve in µs. Used
    /// when the page's clock is too coarse to time single solves. The timing note states the
    /// model and the spread of its windows.
    pub fn calibrate(&mut self, budget_ms: f64) -> f64 {
        match self.sim.as_mut() {
            // `sim.timing=iterations` asked for the deterministic clock: it is kept.
            Some(s) if s.settings().timing == crate::sim::settings::Timing::Iterations => 0.0,
            Some(s) => {
                let c = s.calibrate(budget_ms * 1e3);
                self.resolution_us = 0.0;
                self.timing_short = "estimated (calibrated model)".into();
                self.timing = format!(
                    "calibrated: {:.3} µs + work × {:.3} µs (work: iterations; iLQG: stage passes × variables; fastest of {} windows; slowest steady window ×{:.1})",
                    c.fixed_us,
                    c.per_iteration_us,
                    c.window_us.len(),
                    c.spread()
                );
                c.fixed_us
            }
            None => 0.0,
        }
    }

    /// One warm-started solve as `calibrate` timed it, in µs (0 without a calibration).
    pub fn calibrated_solve_us(&self) -> f64 {
        self.sim.as_ref().map_or(0.0, |s| s.calibrated_solve_us())
    }

    /// Hold the calibration to the run's own solves read with the page's clock of
    /// `resolution_us` ([`crate::sim::runner::ClockScale`]): the page uses the model because
    /// its clock cannot time one solve, and the readings' sum still measures many.
    pub fn use_clock_scale(&mut self, resolution_us: f64) {
        if let Some(s) = self.sim.as_mut().filter(|s| s.calibrated_solve_us() > 0.0) {
            s.use_clock_scale(resolution_us);
            self.timing_short = "estimated (coarse clock)".into();
            self.timing += &format!(
                "; its level held to this run's solves as the {resolution_us:.1} µs clock sums them"
            );
        }
    }

    /// Time each solve with the wall clock after all (the page found its clock fine enough);
    /// `resolution_us` is shown on the chart.
    pub fn use_wall_timing(&mut self, resolution_us: f64) {
        if let Some(s) = self
            .sim
            .as_mut()
            .filter(|s| s.settings().timing == crate::sim::settings::Timing::Wall)
        {
            s.set_wall_timing();
            self.timing = format!("wall clock per solve, resolution {resolution_us:.1} µs");
            self.timing_short = format!("wall clock, {} µs ticks", tick(resolution_us));
            self.resolution_us = resolution_us.max(0.0);
        }
    }

    /// Run at most `max_steps` control steps; true while the run goes on.
    pub fn advance(&mut self, max_steps: u32) -> bool {
        if let Some(k) = self.panic_at {
            if self.sim.as_ref().is_some_and(|s| s.trace().len() >= k) {
                panic!("forced by the test hook at control step {k}");
            }
        }
        self.sim
            .as_mut()
            .is_some_and(|s| s.advance(max_steps as usize))
    }

    /// Test hook (the end-to-end tests' `debug_pause_at` link parameter): hold the worker up
    /// `ms` inside the timed window of the first solve from control step `step` on, as a
    /// garbage collection would.
    pub fn debug_pause_at(&mut self, step: u32, ms: f64) {
        if let Some(s) = self.sim.as_mut() {
            s.debug_pause_at(step as usize, ms);
        }
    }

    /// Test hook (the end-to-end tests' `debug_panic_at` link parameter): panic once the run
    /// has recorded `step` control steps, to check that the page reports a panic and
    /// recovers from it.
    pub fn debug_panic_at(&mut self, step: u32) {
        self.panic_at = Some(step as usize);
    }

    pub fn progress(&self) -> f64 {
        self.sim.as_ref().map_or(1.0, |s| s.progress())
    }

    pub fn sim_time(&self) -> f64 {
        self.sim.as_ref().map_or(0.0, |s| s.time())
    }

    /// Description of signals, duration and timing for the charts.
    pub fn meta(&self) -> Result<JsValue, JsValue> {
        let s = self
            .sim
            .as_ref()
            .ok_or_else(|| plain_err("run", "already finished"))?;
        let info = s.plant().info();
        let sig = |v: &[crate::plant::Signal]| {
            v.iter()
                .map(|s| SignalMeta {
                    name: s.name.into(),
                    unit: s.unit.into(),
                    display_unit: s.display_unit.into(),
                    display_scale: s.display_scale,
                })
                .collect()
        };
        let st = s.settings();
        let link_lengths = drawing_lengths(s.plant());
        ser(&RunMeta {
            plant: info.id.into(),
            states: sig(&info.states),
            outputs: sig(&info.outputs),
            inputs: sig(&info.inputs),
            torques: sig(&info.torques),
            duration: st.steps() as f64 * st.control_period,
            control_period: st.control_period,
            budget_us: st.control_period * 1e6 / st.slowdown,
            timing: self.timing.clone(),
            timing_short: self.timing_short.clone(),
            resolution_us: self.resolution_us,
            link_lengths,
            signals: s
                .controller()
                .signal_names()
                .iter()
                .map(|n| n.to_string())
                .collect(),
            has_tip: s
                .plant()
                .forward_kinematics(&vec![0.0; info.nx()])
                .is_some(),
            joints: info.joints.iter().map(|j| [j.pos, j.vel]).collect(),
        })
    }

    /// Samples recorded since the last call, as `{ t, state: [..], output: [..], reference:
    /// [..], input: [..], solve_time_us, iterations }` of Float64Arrays (copied, not boxed
    /// number by number: batches stay cheap at any rate).
    pub fn take_batch(&mut self) -> Result<JsValue, JsValue> {
        if let Some(s) = self.sim.as_mut() {
            s.settle_clock_scale();
        }
        let slice = match (&self.sim, &self.result) {
            (Some(s), _) => s.trace().slice(self.sent, usize::MAX),
            (None, Some(r)) => r.trace.slice(self.sent, usize::MAX),
            _ => Trace::default(),
        };
        self.sent += slice.t.len();
        let b = batch_to_js(&slice)?;
        if let Some(sim) = &self.sim {
            if let Some((tip, tip_ref)) = tip_paths(sim, &slice) {
                set(&js_sys::Object::from(b.clone()), "tip", &cols_to_js(&tip))?;
                set(
                    &js_sys::Object::from(b.clone()),
                    "tip_ref",
                    &cols_to_js(&tip_ref),
                )?;
            }
        }
        Ok(b)
    }

    /// Finish (also after a stop): metrics and status as `{ metrics, status, params }`.
    pub fn finish(&mut self) -> Result<JsValue, JsValue> {
        if let Some(sim) = self.sim.take() {
            self.clock_scale = sim.clock_scale().map(|c| c.scale());
            // A stopped run still gets metrics over what was simulated.
            self.result = Some(RunResult::from_simulation(self.config.clone(), sim));
        }
        let r = self
            .result
            .as_ref()
            .ok_or_else(|| plain_err("run", "no result"))?;
        ser(
            &serde_json::json!({ "metrics": r.metrics, "status": r.status_json(), "params": r.params,
                "stopped": r.status == Status::Running, "inputs": r.names.input,
                "clock_scale": self.clock_scale }),
        )
    }

    /// Start writing the run's download (after `finish`) as the CLI prints it, `format`
    /// "json" or "csv", in parts of `rows` samples ([`crate::export`]): a long run's text
    /// is longer than a browser's longest string.
    pub fn export_begin(&mut self, format: &str, rows: u32) -> Result<(), JsValue> {
        let r = self
            .result
            .as_ref()
            .ok_or_else(|| plain_err("export", "the run has not finished"))?;
        let f = match format {
            "json" => crate::export::Format::Json,
            "csv" => crate::export::Format::Csv,
            _ => return Err(plain_err("export", "format: expected json or csv")),
        };
        self.export = Some(crate::export::Export::new(r, f, rows as usize));
        Ok(())
    }

    /// The download's next part; `undefined` after the last.
    pub fn export_next(&mut self) -> Option<String> {
        let (e, r) = (self.export.as_mut()?, self.result.as_ref()?);
        let p = e.next(r);
        if p.is_none() {
            self.export = None;
        }
        p
    }

    /// The whole run as the CLI prints it (after `finish`).
    pub fn result_json(&self) -> String {
        self.result
            .as_ref()
            .map_or_else(String::new, |r| r.to_json().to_string())
    }

    /// The whole run as CSV (after `finish`).
    pub fn result_csv(&self) -> String {
        self.result
            .as_ref()
            .map_or_else(String::new, |r| r.to_csv())
    }
}
