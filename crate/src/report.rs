//! The CLI's output contract: one JSON object (or CSV with the same columns) per run.

use crate::config::RunConfig;
use crate::metrics::{self, Metrics};
use crate::params::Params;
use crate::sim::{Simulation, Status, Trace};
use serde::Serialize;
use serde_json::{json, Value};

#[derive(Serialize)]
pub struct Names {
    pub state: Vec<&'static str>,
    pub input: Vec<&'static str>,
    pub output: Vec<&'static str>,
    /// Actuator torques (N·m; `PlantInfo::torques`).
    pub torque: Vec<&'static str>,
    /// The controller's per-step signals (absent from the JSON when it reports none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub signals: Vec<&'static str>,
}

/// A finished run: configuration, record and metrics.
pub struct RunResult {
    pub config: RunConfig,
    pub params: Value,
    pub names: Names,
    pub trace: Trace,
    pub status: Status,
    pub metrics: Metrics,
}

impl RunResult {
    /// Collect a run that has ended (finished or diverged).
    pub fn from_simulation(config: RunConfig, mut sim: Simulation) -> Self {
        sim.settle_clock_scale();
        let info = sim.plant().info().clone();
        let s = sim.settings().clone();
        let mut simj = s.to_json();
        simj.insert("substeps".into(), json!(s.substeps()));
        simj.insert(
            "rk4_step".into(),
            json!(s.control_period / s.substeps() as f64),
        );
        // The true plant and the controller's model (they differ under `true.*` / `model.*`
        // overrides: paper 2's parameter variation, paper 3's unknown tip force), each with
        // the preset in force, so that the record says what the controller believed.
        let mut plant = sim.plant().params_json();
        let mut model = plant.clone();
        if let Ok((m, preset)) = config.model_params() {
            model = m;
            if let Some(p) = preset {
                plant.insert("preset".into(), json!(p));
                model.insert("preset".into(), json!(p));
            }
        }
        let params = json!({
            "plant": plant,
            "model": model,
            "controller": sim.controller().info_json(),
            "scenario": sim.scenario().params_json(),
            "sim": simj,
        });
        let steps = sim.scenario().steps().to_vec();
        let signals = sim.controller().signal_names();
        let tip = metrics::tip_metrics(sim.trace(), sim.plant());
        let (trace, status) = sim.into_trace();
        let mut metrics = metrics::compute(&trace, &info, &steps, &s);
        metrics.tip = tip;
        metrics.signals = metrics::signal_metrics(&trace, &signals);
        Self {
            config,
            params,
            names: Names {
                state: info.states.iter().map(|s| s.name).collect(),
                input: info.inputs.iter().map(|s| s.name).collect(),
                output: info.outputs.iter().map(|s| s.name).collect(),
                torque: info.torques.iter().map(|s| s.name).collect(),
                signals,
            },
            trace,
            status,
            metrics,
        }
    }

    fn rows(cols: &[Vec<f64>], n: usize) -> Vec<Vec<f64>> {
        (0..n).map(|k| Trace::row(cols, k)).collect()
    }

    pub fn status_json(&self) -> Value {
        match &self.status {
            Status::Diverged { t, reason } => {
                json!({"finished": false, "diverged": true, "t": t, "reason": reason})
            }
            s => json!({"finished": *s == Status::Finished, "diverged": false}),
        }
    }

    pub fn to_json(&self) -> Value {
        let n = self.trace.len();
        let mut v = json!({
            "plant": self.config.plant,
            "controller": self.config.controller,
            "scenario": self.config.scenario,
            "params": self.params,
            "names": self.names,
            "t": self.trace.t,
            "state": Self::rows(&self.trace.state, n),
            "output": Self::rows(&self.trace.output, n),
            "reference": Self::rows(&self.trace.reference, n),
            "input": Self::rows(&self.trace.input, n),
            "command": Self::rows(&self.trace.command, n),
            "torque": Self::rows(&self.trace.torque, n),
            "solve_time_us": self.trace.solve_time_us,
            "iterations": self.trace.iterations,
            "unsolved": self.trace.unsolved,
            "metrics": self.metrics,
            "status": self.status_json(),
        });
        if !self.trace.signals.is_empty() {
            v["signals"] = json!(Self::rows(&self.trace.signals, n));
        }
        if !self.trace.running_cost.is_empty() {
            v["running_cost"] = json!(self.trace.running_cost);
        }
        v
    }

    /// CSV with the JSON's columns: t, states, outputs (y_), references (r_), inputs, the
    /// controller's commands before saturation (cmd_), the actuator torques (torque_), solve time, iterations, unsolved (1 where the controller's
    /// optimisation did not solve), the controller's signals, then its running cost if any.
    pub fn to_csv(&self) -> String {
        let mut out = self.csv_header();
        self.csv_rows(0, self.trace.len(), &mut out);
        out
    }

    /// The CSV's header line (with its newline).
    pub fn csv_header(&self) -> String {
        let mut head = vec!["t".to_string()];
        head.extend(self.names.state.iter().map(|s| s.to_string()));
        head.extend(self.names.output.iter().map(|s| format!("y_{s}")));
        head.extend(self.names.output.iter().map(|s| format!("r_{s}")));
        head.extend(self.names.input.iter().map(|s| s.to_string()));
        head.extend(self.names.input.iter().map(|s| format!("cmd_{s}")));
        head.extend(self.names.torque.iter().map(|s| format!("torque_{s}")));
        head.push("solve_time_us".into());
        head.push("iterations".into());
        head.push("unsolved".into());
        head.extend(self.names.signals.iter().map(|s| s.to_string()));
        if !self.trace.running_cost.is_empty() {
            head.push("running_cost".into());
        }
        let mut out = head.join(",");
        out.push('\n');
        out
    }

    /// CSV rows of samples [from, to), appended to `out`.
    pub fn csv_rows(&self, from: usize, to: usize, out: &mut String) {
        use std::fmt::Write;
        let tr = &self.trace;
        let has_cost = !tr.running_cost.is_empty();
        for k in from..to {
            let _ = write!(out, "{}", tr.t[k]);
            for cols in [
                &tr.state,
                &tr.output,
                &tr.reference,
                &tr.input,
                &tr.command,
                &tr.torque,
            ] {
                for c in cols {
                    let _ = write!(out, ",{}", c[k]);
                }
            }
            let _ = write!(
                out,
                ",{},{},{}",
                tr.solve_time_us[k], tr.iterations[k], tr.unsolved[k] as u8
            );
            for c in &tr.signals {
                let _ = write!(out, ",{}", c[k]);
            }
            if has_cost {
                let v = tr.running_cost.get(k).copied().unwrap_or(f64::NAN);
                let _ = write!(out, ",{v}");
            }
            out.push('\n');
        }
    }
}

/// A run's or an experiment report's JSON without its wall-clock figures, which differ
/// between any two runs of one configuration (unless `sim.timing=iterations`): every
/// `solve_time_us` series and `solve_time` statistics block, and the solve-time columns of a
/// summary (their row cells blanked, their entries in each variant's `values` removed). What
/// is left is deterministic: the tests compare it across runs, thread counts and targets.
pub fn without_wall_clock(mut v: Value) -> Value {
    let mut solve_columns: Vec<String> = Vec::new();
    if let Some(cols) = v["summary"]["columns"].as_array().cloned() {
        let idx: Vec<usize> = (0..cols.len())
            .filter(|&i| cols[i]["key"].as_str().unwrap_or("").starts_with("solve"))
            .collect();
        solve_columns = idx
            .iter()
            .filter_map(|&i| cols[i]["key"].as_str().map(str::to_string))
            .collect();
        for row in v["summary"]["rows"].as_array_mut().into_iter().flatten() {
            for &i in &idx {
                row[i] = Value::Null;
            }
        }
    }
    fn strip(v: &mut Value, columns: &[String]) {
        match v {
            Value::Object(o) => {
                o.remove("solve_time");
                o.remove("solve_time_us");
                if let Some(Value::Object(values)) = o.get_mut("values") {
                    for c in columns {
                        values.remove(c);
                    }
                }
                o.values_mut().for_each(|x| strip(x, columns));
            }
            Value::Array(a) => a.iter_mut().for_each(|x| strip(x, columns)),
            _ => {}
        }
    }
    strip(&mut v, &solve_columns);
    v
}

/// Build, run to the end and collect.
pub fn run(config: RunConfig) -> Result<RunResult, crate::params::ConfigError> {
    let mut sim = config.build()?;
    sim.run();
    Ok(RunResult::from_simulation(config, sim))
}
