//! Experiments: the papers' figures and tables as data — which runs to compare, which numbers
//! to summarise, and what the paper reported — so that the CLI, the page and the tests
//! reproduce a figure with one call and show our numbers beside the paper's.
//!
//! An [`Experiment`] lists variants (a label, plant / controller / scenario ids, overrides,
//! optionally several seeds), summary [`Column`]s (a metric selector of [`crate::selector`]
//! or a resolved parameter such as `params.controller.ku.0`, with a display unit and scale),
//! the [`PaperValue`]s with their source, and the charts that suit it. Running one is two
//! pure steps around any evaluator: [`jobs`] turns it into run configurations (every variant's
//! keys checked, errors naming the variant), the caller runs them (threads in the CLI, a pool
//! of workers in the page) and [`summarise`] builds the report from the results in job order.
//!
//! One file per paper holds its experiments; [`EXPERIMENTS`] lists them all.

pub mod claims;
pub mod paper1;
pub mod paper2;
pub mod paper3;
pub mod paper4;
pub mod paper5;
pub mod sweep;

use crate::config::RunConfig;
use crate::metrics::Metrics;
use crate::params::ConfigError;
use crate::report::RunResult;
use crate::selector::Selector;
use serde::Serialize;
use serde_json::{json, Value};

/// One configuration to compare.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Variant {
    pub label: &'static str,
    pub plant: &'static str,
    pub controller: &'static str,
    pub scenario: &'static str,
    /// Overrides on top of the experiment's common ones.
    pub set: &'static [(&'static str, &'static str)],
    /// Seeds to run it with (each a run; the summary shows the mean). Empty: one run with the
    /// configuration's own `sim.seed`.
    pub seeds: &'static [u64],
}

/// One number per variant in the summary table.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Column {
    pub key: &'static str,
    pub label: &'static str,
    /// A metric selector (`overshoot_pct@q1`), or a path into the run's resolved parameters
    /// (`params.controller.ku.0`).
    pub value: &'static str,
    /// Unit shown, after `scale`.
    pub unit: &'static str,
    /// Factor from the SI value to the unit shown (e.g. 180/π for degrees).
    pub scale: f64,
}

/// A value the paper reports, in its column's unit.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PaperValue {
    pub variant: &'static str,
    pub column: &'static str,
    pub value: f64,
    /// How the paper states it when that is not a plain number ("> 40").
    pub text: &'static str,
    /// Where in the paper.
    pub source: &'static str,
    /// What the comparison means (which of the paper's setups this value is from).
    pub note: &'static str,
}

/// Extra charts an experiment asks for, beside angles, commands and solve times.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ChartKind {
    /// θ vs θ̇ per joint.
    Phase,
    /// Tip path in the plane against the reference path.
    Xy,
    /// A controller's named per-step signals.
    Signals,
}

/// A bar chart of one column per variant, with the paper's values and an optional line.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Bars {
    pub column: &'static str,
    /// A reference line: label, path into the first variant's parameters, factor to the
    /// column's unit (the control-period budget: `params.sim.control_period`, 1e6 → µs).
    pub line: Option<(&'static str, &'static str, f64)>,
}

/// A tuning problem an experiment solves before its variants run (paper 2's PSO over η,
/// paper 4's Nelder–Mead over the MPC weights, once per disturbed model): the search starts
/// from the `base` variant's configuration, and the variants in `apply_to` run at the optimum
/// found (its assignments appended to their overrides). The report carries each tuner's
/// report (convergence history, best) under `tunings`, in order, and the first under `tuning`.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Tuning {
    /// Which search this is, shown above its convergence chart (an experiment may run several).
    pub label: &'static str,
    /// Label of the variant whose configuration is searched.
    pub base: &'static str,
    /// `pso` or `nelder-mead`.
    pub method: &'static str,
    /// `KEY=LO:HI[:log]` per dimension.
    pub params: &'static [&'static str],
    pub objective: &'static str,
    pub iterations: usize,
    /// Swarm size (PSO).
    pub agents: usize,
    /// Nelder–Mead's initial simplex step, a fraction of each range (0: the default).
    pub initial_step: f64,
    /// The optimiser's seed.
    pub seed: u64,
    /// Overrides of the search's runs only (a calibration of a parameter that the controller's
    /// design reads needs no closed loop: `sim.duration` short), after the base variant's.
    pub set: &'static [(&'static str, &'static str)],
    /// Labels of the variants that run at the optimum.
    pub apply_to: &'static [&'static str],
    /// What the paper reports of its own search (shown beside the convergence chart; its
    /// numbers are also paper values of the summary table).
    pub paper: &'static str,
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct Experiment {
    pub id: &'static str,
    pub title: &'static str,
    /// Which paper ("Paper 5 — …").
    pub paper: &'static str,
    /// The figure or table it reproduces.
    pub reproduces: &'static str,
    pub explanation: &'static str,
    /// Overrides applied to every variant (before the variant's own).
    pub set: &'static [(&'static str, &'static str)],
    pub variants: &'static [Variant],
    pub columns: &'static [Column],
    pub paper_values: &'static [PaperValue],
    pub charts: &'static [ChartKind],
    pub bars: &'static [Bars],
    /// Searches to run first, in order (usually none).
    pub tuning: &'static [Tuning],
    /// The paper's claims that this experiment tests, each with a verdict computed from its
    /// runs (see [`claims`]).
    pub claims: &'static [claims::Claim],
}

/// Every registered experiment.
pub const EXPERIMENTS: &[Experiment] = &[
    paper1::FIG3,
    paper1::FIG4,
    paper1::FIG8,
    paper1::FREQUENCY,
    paper2::CASES,
    paper2::PSO,
    paper2::CALIBRATE,
    paper3::LINE,
    paper4::PID_VS_MPC,
    paper4::MODELS,
    paper4::DRIFT,
    paper4::STIFFNESS,
    paper4::TUNING,
    paper4::KING_LOUIE,
    paper4::CALIBRATE,
    paper5::PI_VS_CTC,
    paper5::PI_VS_MPC,
    paper5::CALIBRATE,
];

pub fn find(id: &str) -> Result<&'static Experiment, ConfigError> {
    EXPERIMENTS.iter().find(|e| e.id == id).ok_or_else(|| {
        let ids: Vec<_> = EXPERIMENTS.iter().map(|e| e.id).collect();
        ConfigError::new(
            "experiment",
            format!("unknown experiment '{id}' (known: {})", ids.join(", ")),
        )
    })
}

/// `experiment list`: one entry per experiment (everything the page needs to show it).
pub fn catalog() -> Value {
    serde_json::to_value(EXPERIMENTS).expect("serialisable")
}

/// One run of an experiment.
#[derive(Clone, Debug)]
pub struct Job {
    pub variant: usize,
    pub seed: Option<u64>,
    pub config: RunConfig,
}

fn for_variant(v: &Variant) -> impl Fn(ConfigError) -> ConfigError + '_ {
    move |e| ConfigError::new(e.field, format!("{} (variant '{}')", e.message, v.label))
}

/// Overrides of an experiment's searches rather than of its runs: `search.iterations=N` caps
/// every search at N iterations (a shorter look at paper 4's two 60-iteration searches).
const SEARCH_PREFIX: &str = "search.";

/// `search.iterations` from `extra`, checked (`None` if not given); any other `search.` key is
/// an error naming it, as is a search override on an experiment without a search.
fn search_iterations(
    exp: &Experiment,
    extra: &[(String, String)],
) -> Result<Option<usize>, ConfigError> {
    let mut out = None;
    for (k, v) in extra.iter().filter(|(k, _)| k.starts_with(SEARCH_PREFIX)) {
        if k != "search.iterations" {
            return Err(ConfigError::new(
                k.as_str(),
                "unknown search override (known: search.iterations)",
            ));
        }
        if exp.tuning.is_empty() {
            return Err(ConfigError::new(
                k.as_str(),
                format!("experiment '{}' runs no search", exp.id),
            ));
        }
        out = Some(match v.trim().parse::<usize>() {
            Ok(n) if (1..=1_000_000).contains(&n) => n,
            _ => {
                return Err(ConfigError::new(
                    k.as_str(),
                    format!("expected an integer in [1, 1000000], got '{v}'"),
                ))
            }
        });
    }
    Ok(out)
}

/// A variant's configuration: the experiment's overrides, the variant's, then `extra` (without
/// the search overrides).
fn variant_config(exp: &Experiment, v: &Variant, extra: &[(String, String)]) -> RunConfig {
    let mut c = RunConfig::new(v.plant, v.controller, v.scenario);
    for (k, val) in exp.set.iter().chain(v.set) {
        c = c.with(k, val);
    }
    c.set.extend(
        extra
            .iter()
            .filter(|(k, _)| !k.starts_with(SEARCH_PREFIX))
            .cloned(),
    );
    c
}

/// The experiment's searches as tuner requests (each from its base variant with `extra`
/// applied, `search.iterations` capping its iterations), in order; empty if it has none.
pub fn tune_requests(
    exp: &Experiment,
    extra: &[(String, String)],
) -> Result<Vec<crate::tune::TuneRequest>, ConfigError> {
    let cap = search_iterations(exp, extra)?;
    exp.tuning
        .iter()
        .map(|t| {
            let v = exp
                .variants
                .iter()
                .find(|v| v.label == t.base)
                .ok_or_else(|| {
                    ConfigError::new("experiment", format!("no base variant '{}'", t.base))
                })?;
            let mut config = variant_config(exp, v, extra);
            // The search's own overrides go before the user's, which still win.
            let at = config.set.len()
                - extra
                    .iter()
                    .filter(|(k, _)| !k.starts_with(SEARCH_PREFIX))
                    .count();
            for (k, val) in t.set.iter().rev() {
                config.set.insert(at, (k.to_string(), val.to_string()));
            }
            config.resolve().map_err(for_variant(v))?;
            let method = <crate::tune::Method as crate::params::ParamValue>::parse(t.method)
                .map_err(|m| ConfigError::new("tune.method", m))?;
            Ok(crate::tune::TuneRequest {
                config,
                method,
                params: t.params.iter().map(|s| s.to_string()).collect(),
                objective: t.objective.to_string(),
                iterations: Some(cap.unwrap_or(t.iterations)),
                agents: (t.agents > 0).then_some(t.agents),
                initial_step: (t.initial_step > 0.0).then_some(t.initial_step),
                seed: t.seed,
            })
        })
        .collect()
}

/// The runs of an experiment with `extra` overrides applied to every variant (after the
/// experiment's and the variant's own). Every key is checked for every variant: an override
/// that a variant does not have is an error naming the variant.
pub fn jobs(exp: &Experiment, extra: &[(String, String)]) -> Result<Vec<Job>, ConfigError> {
    jobs_tuned(exp, extra, &[])
}

/// [`jobs`] with the optimum `tuned[i]` of the experiment's i-th search appended to the
/// overrides of the variants it applies to (a search without an entry in `tuned` leaves its
/// variants untuned).
pub fn jobs_tuned(
    exp: &Experiment,
    extra: &[(String, String)],
    tuned: &[Vec<(String, String)>],
) -> Result<Vec<Job>, ConfigError> {
    jobs_of(exp, extra, tuned, &|_| true)
}

/// [`jobs_tuned`] for the variants `keep` accepts only (a sweep runs the variants a claim
/// reads, so an override only they have is fine).
pub fn jobs_of(
    exp: &Experiment,
    extra: &[(String, String)],
    tuned: &[Vec<(String, String)>],
    keep: &dyn Fn(&Variant) -> bool,
) -> Result<Vec<Job>, ConfigError> {
    search_iterations(exp, extra)?;
    let mut out = Vec::new();
    for (i, v) in exp.variants.iter().enumerate() {
        if !keep(v) {
            continue;
        }
        let mut c = variant_config(exp, v, extra);
        for (t, best) in exp.tuning.iter().zip(tuned) {
            if t.apply_to.contains(&v.label) {
                c.set.extend(best.iter().cloned());
            }
        }
        c.resolve().map_err(for_variant(v))?;
        if v.seeds.is_empty() {
            out.push(Job {
                variant: i,
                seed: None,
                config: c,
            });
        } else {
            for &s in v.seeds {
                out.push(Job {
                    variant: i,
                    seed: Some(s),
                    config: c.clone().with("sim.seed", &s.to_string()),
                });
            }
        }
    }
    Ok(out)
}

/// An experiment's report as `experiment run` prints it: its searches first (side by side:
/// [`crate::tune::run_together`]; each optimum goes to the variants its search applies to,
/// each report — the convergence history — into the experiment's), then every run, each
/// batch evaluated by `batch`, results in job order.
pub fn run_report(
    exp: &Experiment,
    set: &[(String, String)],
    traces: bool,
    batch: &impl crate::tune::Batch,
) -> Result<Value, ConfigError> {
    let mut tuners = tune_requests(exp, set)?
        .into_iter()
        .map(crate::tune::Tuner::new)
        .collect::<Result<Vec<_>, _>>()?;
    crate::tune::run_together(&mut tuners, batch);
    let tuned: Vec<Vec<(String, String)>> = tuners
        .iter()
        .map(|t| t.space().assignments(&t.best().0))
        .collect();
    let tunings: Vec<Value> = tuners.iter().map(|t| t.report()).collect();
    let jobs = jobs_tuned(exp, set, &tuned)?;
    let outcomes = batch
        .map(&jobs, |j| run_job(exp, j).map(|r| Outcome::of(&r, traces)))
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let mut report = summarise(exp, &jobs, &outcomes);
    attach_tunings(&mut report, exp, tunings);
    Ok(report)
}

/// Run one job to the end (errors name the variant).
pub fn run_job(exp: &Experiment, job: &Job) -> Result<RunResult, ConfigError> {
    crate::report::run(job.config.clone()).map_err(for_variant(&exp.variants[job.variant]))
}

/// Every job of `exp` (with `extra` overrides) run in turn on this thread and summarised —
/// the report `experiment run` prints, without traces, for callers without threads (tests).
/// The experiment's searches, if it has any, are not run: their tuned variants run untuned.
pub fn run_serial(exp: &Experiment, extra: &[(String, String)]) -> Result<Value, ConfigError> {
    let js = jobs(exp, extra)?;
    let outs = js
        .iter()
        .map(|j| run_job(exp, j).map(|r| Outcome::of(&r, false)))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(summarise(exp, &js, &outs))
}

/// What the summary needs of a finished run (all of it travels as JSON from a worker).
#[derive(Clone, Debug)]
pub struct Outcome {
    pub metrics: Metrics,
    pub params: Value,
    pub status: Value,
    pub inputs: Vec<String>,
    /// The run as `run` prints it, when the caller wants traces in the report.
    pub run: Option<Value>,
}

impl Outcome {
    pub fn of(r: &RunResult, with_run: bool) -> Self {
        Self {
            metrics: r.metrics.clone(),
            params: r.params.clone(),
            status: r.status_json(),
            inputs: r.names.input.iter().map(|s| s.to_string()).collect(),
            run: with_run.then(|| r.to_json()),
        }
    }
}

/// A path such as `params.controller.ku.0` into a run's parameters; `None` if the run has
/// no such parameter (a PI's K_u on a computed-torque run: not applicable, not an error).
pub fn param_at(params: &Value, path: &str) -> Result<Option<f64>, String> {
    let rest = path.strip_prefix("params.").unwrap_or(path);
    let mut v = params;
    for part in rest.split('.') {
        let next = match v {
            Value::Array(a) => part.parse::<usize>().ok().and_then(|i| a.get(i)),
            Value::Object(o) => o.get(part),
            _ => None,
        };
        match next {
            Some(n) => v = n,
            None => return Ok(None),
        }
    }
    v.as_f64()
        .map(Some)
        .ok_or_else(|| format!("{path}: not a number ({v})"))
}

/// A column's value for one run, in the column's unit (`None`: not applicable to this run).
pub fn column_value(c: &Column, o: &Outcome) -> Result<Option<f64>, String> {
    let si = if c.value.starts_with("params.") {
        param_at(&o.params, c.value)?
    } else if let Some(spec) = c.value.strip_prefix("objective:") {
        // A tuning objective (paper 2's eq. (49)) evaluated on the run.
        let obj = crate::tune::objective::Objective::parse(spec).map_err(|e| e.message)?;
        let inputs: Vec<&str> = o.inputs.iter().map(|s| s.as_str()).collect();
        Some(obj.value(&o.metrics, &inputs, &o.params)?)
    } else {
        let inputs: Vec<&str> = o.inputs.iter().map(|s| s.as_str()).collect();
        Some(Selector::parse(c.value)?.value(&o.metrics, &inputs)?)
    };
    Ok(si.map(|v| v * c.scale))
}

/// Element-wise mean of JSON values of the same shape (numbers averaged); where the shapes
/// differ between seeds (a run that diverged has fewer steps) the first seed's value stands.
fn mean_json(vs: &[&Value]) -> Value {
    if vs.len() == 1 {
        return vs[0].clone();
    }
    match vs[0] {
        Value::Number(_) if vs.iter().all(|v| v.is_number()) => {
            json!(vs.iter().map(|v| v.as_f64().unwrap_or(0.0)).sum::<f64>() / vs.len() as f64)
        }
        Value::Array(a0)
            if vs
                .iter()
                .all(|v| v.as_array().is_some_and(|a| a.len() == a0.len())) =>
        {
            Value::Array(
                (0..a0.len())
                    .map(|i| mean_json(&vs.iter().map(|v| &v[i]).collect::<Vec<_>>()))
                    .collect(),
            )
        }
        Value::Object(o0) if vs.iter().all(|v| v.is_object()) => Value::Object(
            o0.keys()
                .map(|k| {
                    let parts: Vec<&Value> = vs.iter().filter_map(|v| v.get(k)).collect();
                    let m = if parts.len() == vs.len() {
                        mean_json(&parts)
                    } else {
                        o0[k].clone()
                    };
                    (k.clone(), m)
                })
                .collect(),
        ),
        v => v.clone(),
    }
}

fn fmt_status(s: &Value) -> String {
    if s["diverged"].as_bool() == Some(true) {
        format!(
            "diverged at t = {} s: {}",
            s["t"].as_f64().map_or("?".into(), |t| format!("{t:.3}")),
            s["reason"].as_str().unwrap_or("")
        )
    } else if s["finished"].as_bool() == Some(true) {
        "finished".into()
    } else {
        "stopped".into()
    }
}

/// The experiment's report from its jobs' outcomes (in job order): `{id, title, paper,
/// reproduces, explanation, variants: [{label, plant, controller, scenario, set, seeds,
/// params, metrics, values, status, run?}], summary: {columns, rows}, paper_values, charts,
/// bars, claims}`, `claims` as [`claims::to_json`] gives each. A column that a run cannot give (no steps to measure) is `null` with the reason
/// in `notes`.
pub fn summarise(exp: &Experiment, jobs: &[Job], outcomes: &[Outcome]) -> Value {
    assert_eq!(jobs.len(), outcomes.len(), "one outcome per job");
    let mut variants = Vec::new();
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    for (vi, v) in exp.variants.iter().enumerate() {
        let mine: Vec<(&Job, &Outcome)> = jobs
            .iter()
            .zip(outcomes)
            .filter(|(j, _)| j.variant == vi)
            .collect();
        if mine.is_empty() {
            continue;
        }
        let mut values = serde_json::Map::new();
        let mut row = vec![json!(v.label)];
        for c in exp.columns {
            let per: Vec<Result<Option<f64>, String>> =
                mine.iter().map(|(_, o)| column_value(c, o)).collect();
            let val = match per.iter().find_map(|r| r.as_ref().err()) {
                Some(e) => {
                    notes.push(json!({"variant": v.label, "column": c.key, "note": e}));
                    Value::Null
                }
                None => {
                    let xs: Option<Vec<f64>> =
                        per.into_iter().map(|r| r.expect("checked")).collect();
                    xs.map_or(Value::Null, |xs| {
                        json!(xs.iter().sum::<f64>() / xs.len() as f64)
                    })
                }
            };
            values.insert(c.key.into(), val.clone());
            row.push(val);
            if exp.paper_values.iter().any(|p| p.column == c.key) {
                row.push(
                    exp.paper_values
                        .iter()
                        .find(|p| p.column == c.key && p.variant == v.label)
                        .map_or(Value::Null, |p| {
                            if p.text.is_empty() {
                                json!(p.value)
                            } else {
                                json!(p.text)
                            }
                        }),
                );
            }
        }
        let bad = mine
            .iter()
            .find(|(_, o)| o.status["finished"].as_bool() != Some(true));
        let status = bad.map_or(&mine[0].1.status, |(_, o)| &o.status).clone();
        row.push(json!(match bad {
            Some((j, o)) => match j.seed {
                Some(s) => format!("{} (seed {s})", fmt_status(&o.status)),
                None => fmt_status(&o.status),
            },
            None => "finished".into(),
        }));
        rows.push(Value::Array(row));
        let metrics: Vec<Value> = mine
            .iter()
            .map(|(_, o)| serde_json::to_value(&o.metrics).expect("serialisable"))
            .collect();
        let mut entry = json!({
            "label": v.label,
            "plant": v.plant,
            "controller": v.controller,
            "scenario": v.scenario,
            "set": mine[0].0.config.set,
            "seeds": mine.iter().filter_map(|(j, _)| j.seed).collect::<Vec<_>>(),
            "params": mine[0].1.params,
            "metrics": mean_json(&metrics.iter().collect::<Vec<_>>()),
            "values": values,
            "status": status,
        });
        if mine.len() > 1 {
            entry["per_seed"] = Value::Array(
                mine.iter()
                    .zip(&metrics)
                    .map(|((j, o), m)| json!({"seed": j.seed, "metrics": m, "status": o.status}))
                    .collect(),
            );
        }
        if let Some(r) = &mine[0].1.run {
            entry["run"] = r.clone();
            if mine.len() > 1 {
                entry["runs"] =
                    Value::Array(mine.iter().filter_map(|(_, o)| o.run.clone()).collect());
            }
        }
        variants.push(entry);
    }
    let mut columns =
        vec![json!({"key": "variant", "label": "variant", "unit": "", "kind": "variant"})];
    for c in exp.columns {
        columns.push(json!({"key": c.key, "label": c.label, "unit": c.unit, "kind": "ours"}));
        if exp.paper_values.iter().any(|p| p.column == c.key) {
            columns.push(json!({"key": format!("paper:{}", c.key), "label": format!("paper: {}", c.label), "unit": c.unit, "kind": "paper"}));
        }
    }
    columns.push(json!({"key": "status", "label": "status", "unit": "", "kind": "status"}));
    let mut report = json!({
        "id": exp.id,
        "title": exp.title,
        "paper": exp.paper,
        "reproduces": exp.reproduces,
        "explanation": exp.explanation,
        "variants": variants,
        "summary": {"columns": columns, "rows": rows, "notes": notes},
        "paper_values": exp.paper_values,
        "charts": exp.charts,
        "bars": exp.bars,
    });
    report["claims"] = Value::Array(claims::evaluate(exp, &report));
    report
}

/// Put the searches' reports (tuners' reports, in search order) into the experiment's
/// report, each with its search's `label`: all under `tunings`, the first also under `tuning`
/// (paper 2's single search, which scripts read as `tuning.best`).
pub fn attach_tunings(report: &mut Value, exp: &Experiment, mut tunings: Vec<Value>) {
    for (rep, t) in tunings.iter_mut().zip(exp.tuning) {
        rep["label"] = t.label.into();
    }
    if let Some(first) = tunings.first() {
        report["tuning"] = first.clone();
        report["tunings"] = Value::Array(tunings);
    }
}

/// The summary table as CSV (header: labels with units).
pub fn summary_csv(report: &Value) -> String {
    let cols = report["summary"]["columns"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    let quote = |s: &str| {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    let head: Vec<String> = cols
        .iter()
        .map(|c| {
            let (l, u) = (
                c["label"].as_str().unwrap_or(""),
                c["unit"].as_str().unwrap_or(""),
            );
            quote(&if u.is_empty() {
                l.to_string()
            } else {
                format!("{l} [{u}]")
            })
        })
        .collect();
    let mut out = head.join(",");
    out.push('\n');
    for row in report["summary"]["rows"].as_array().into_iter().flatten() {
        let cells: Vec<String> = row
            .as_array()
            .into_iter()
            .flatten()
            .map(|v| match v {
                Value::Null => String::new(),
                Value::String(s) => quote(s),
                v => v.to_string(),
            })
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_registered_experiment_resolves_and_its_data_is_consistent() {
        let mut ids = std::collections::HashSet::new();
        for e in EXPERIMENTS {
            assert!(ids.insert(e.id), "duplicate id {}", e.id);
            let js = jobs(e, &[]).unwrap();
            assert!(js.len() >= 2, "{}: a comparison needs two runs", e.id);
            for j in &js {
                j.config
                    .build()
                    .unwrap_or_else(|err| panic!("{}: {err}", e.id));
            }
            for p in e.paper_values {
                assert!(
                    e.variants.iter().any(|v| v.label == p.variant),
                    "{}: {p:?}",
                    e.id
                );
                assert!(
                    e.columns.iter().any(|c| c.key == p.column),
                    "{}: {p:?}",
                    e.id
                );
                assert!(!p.source.is_empty());
            }
            for c in e.columns {
                if let Some(spec) = c.value.strip_prefix("objective:") {
                    crate::tune::objective::Objective::parse(spec).unwrap();
                } else if !c.value.starts_with("params.") {
                    Selector::parse(c.value).unwrap();
                }
            }
            for (t, req) in e.tuning.iter().zip(tune_requests(e, &[]).unwrap()) {
                crate::tune::Tuner::new(req).unwrap_or_else(|err| panic!("{}: {err}", e.id));
                for l in t.apply_to {
                    assert!(e.variants.iter().any(|v| v.label == *l), "{}: {l}", e.id);
                }
            }
            for b in e.bars {
                assert!(e.columns.iter().any(|c| c.key == b.column));
            }
        }
    }

    /// Every registered experiment runs, and every metric column has a value for every
    /// variant (a selector naming an output the plant lacks would show up as a note).
    #[test]
    fn every_registered_experiment_runs_and_fills_its_columns() {
        for e in EXPERIMENTS {
            // Shortened where the columns fill sooner: paper 1's 36 ten-second iLQG runs
            // within 2 s; paper 4's 50 s step sequences within two of its steps (12 s), King
            // Louie's move at 15 s within 2 s of it. (This test runs every variant serially.)
            let secs = match e.id {
                id if id.starts_with("paper1") => Some("2"),
                "paper4-king-louie" => Some("17"),
                id if id.starts_with("paper4") => Some("12"),
                _ => None,
            };
            let extra: Vec<(String, String)> = secs
                .map(|s| vec![("sim.duration".to_string(), s.to_string())])
                .unwrap_or_default();
            let js = jobs(e, &extra).unwrap();
            let outs: Vec<Outcome> = js
                .iter()
                .map(|j| Outcome::of(&run_job(e, j).unwrap(), false))
                .collect();
            let rep = summarise(e, &js, &outs);
            assert_eq!(rep["summary"]["notes"], json!([]), "{}", e.id);
            assert_eq!(
                rep["summary"]["rows"].as_array().unwrap().len(),
                e.variants.len()
            );
            for (v, var) in e.variants.iter().enumerate() {
                for c in e.columns.iter().filter(|c| !c.value.starts_with("params.")) {
                    let x = &rep["variants"][v]["values"][c.key];
                    assert!(
                        x.as_f64().is_some_and(f64::is_finite),
                        "{} / {} / {}: {x}",
                        e.id,
                        var.label,
                        c.key
                    );
                }
            }
        }
    }

    #[test]
    fn unknown_keys_name_the_variant() {
        let e = find("paper5-pi-vs-ctc").unwrap();
        let err = jobs(e, &[("controller.q".into(), "1".into())]).unwrap_err();
        assert_eq!(err.field, "controller.q");
        assert!(err.message.contains("variant '"), "{err}");
        // A key every variant has is fine.
        assert!(jobs(e, &[("sim.duration".into(), "1".into())]).is_ok());
        assert_eq!(find("nope").unwrap_err().field, "experiment");
    }

    const TWO_SEEDS: Experiment = Experiment {
        id: "test-seeds",
        title: "noise over seeds",
        paper: "test",
        reproduces: "",
        explanation: "",
        set: &[("sim.duration", "1"), ("sim.noise", "0.002")],
        variants: &[
            Variant {
                label: "one",
                plant: "soft-joint",
                controller: "pid",
                scenario: "step",
                set: &[],
                seeds: &[],
            },
            Variant {
                label: "three",
                plant: "soft-joint",
                controller: "pid",
                scenario: "step",
                set: &[],
                seeds: &[1, 2, 3],
            },
        ],
        columns: &[
            Column {
                key: "ise",
                label: "ISE",
                value: "ise",
                unit: "deg²·s",
                scale: 3282.806350011744,
            },
            Column {
                key: "rise",
                label: "rise",
                value: "rise_time",
                unit: "s",
                scale: 1.0,
            },
            Column {
                key: "kp",
                label: "kp",
                value: "params.controller.kp.0",
                unit: "",
                scale: 1.0,
            },
        ],
        paper_values: &[PaperValue {
            variant: "three",
            column: "ise",
            value: 1.5,
            text: "",
            source: "test",
            note: "",
        }],
        charts: &[],
        bars: &[],
        tuning: &[],
        claims: &[],
    };

    #[test]
    fn several_seeds_average_and_columns_read_metrics_and_params() {
        let js = jobs(&TWO_SEEDS, &[]).unwrap();
        assert_eq!(js.len(), 4);
        let outs: Vec<Outcome> = js
            .iter()
            .map(|j| Outcome::of(&run_job(&TWO_SEEDS, j).unwrap(), false))
            .collect();
        let rep = summarise(&TWO_SEEDS, &js, &outs);
        let rows = rep["summary"]["rows"].as_array().unwrap();
        // Columns: variant, ISE, paper: ISE, rise, kp, status.
        assert_eq!(rep["summary"]["columns"].as_array().unwrap().len(), 6);
        let ise = |o: &Outcome| o.metrics.outputs[0].ise * 3282.806350011744;
        let mean = (ise(&outs[1]) + ise(&outs[2]) + ise(&outs[3])) / 3.0;
        assert_eq!(rows[1][1].as_f64().unwrap(), mean);
        assert_ne!(ise(&outs[1]), ise(&outs[2]), "seeds give different noise");
        assert_eq!(rows[1][2], json!(1.5));
        assert_eq!(rows[0][2], Value::Null, "no paper value for 'one'");
        assert_eq!(rows[0][4], json!(10.0), "kp from the resolved parameters");
        assert_eq!(rows[0][5], json!("finished"));
        assert_eq!(rep["variants"][1]["seeds"], json!([1, 2, 3]));
        assert_eq!(rep["variants"][1]["per_seed"].as_array().unwrap().len(), 3);
        // The variant's metrics are the element-wise mean over seeds.
        let m = rep["variants"][1]["metrics"]["outputs"][0]["ise"]
            .as_f64()
            .unwrap();
        assert!((m * 3282.806350011744 - mean).abs() <= 1e-12 * mean);
        let csv = summary_csv(&rep);
        assert!(
            csv.starts_with("variant,ISE [deg²·s],paper: ISE [deg²·s],rise [s],kp,status\n"),
            "{csv}"
        );
        assert_eq!(csv.lines().count(), 3);
    }
}
