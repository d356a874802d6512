//! Experiments in the page: the catalogue, the jobs of an experiment for the worker pool, and
//! the report from the workers' results — the same core functions as the CLI, so the page's
//! summary table is the CLI's.

use super::{plain_err, ser, to_js_err};
use crate::experiments::{self, Outcome};
use crate::metrics::Metrics;
use serde::Deserialize;
use wasm_bindgen::prelude::*;

/// Every registered experiment (as `experiment list` prints them).
#[wasm_bindgen]
pub fn experiments() -> Result<JsValue, JsValue> {
    ser(&experiments::catalog())
}

/// A JavaScript value as `T`, null or undefined as `T`'s empty value; a malformed one is an
/// error naming `field` with what was `expected`.
fn or_empty<T: serde::de::DeserializeOwned + Default>(
    v: JsValue,
    field: &str,
    expected: &str,
) -> Result<T, JsValue> {
    if v.is_undefined() || v.is_null() {
        return Ok(T::default());
    }
    serde_wasm_bindgen::from_value(v)
        .map_err(|e| plain_err(field, format!("expected {expected}: {e}")))
}

/// Overrides: `[[key, value], …]`, or null for none.
fn extra(set: JsValue) -> Result<Vec<(String, String)>, JsValue> {
    or_empty(set, "set", "[[key, value], …]")
}

/// The searches' optima: one `[[key, value], …]` per search, or null for none.
fn optima(tuned: JsValue) -> Result<Vec<Vec<(String, String)>>, JsValue> {
    or_empty(tuned, "tuned", "one [[key, value], …] per search")
}

/// The searches experiment `id` runs before its variants, in order, as `WebTuner` requests
/// (`[{label, plant, controller, scenario, set, method, params, objective, iterations,
/// agents, initial_step, seed}]`; empty if it has none).
#[wasm_bindgen]
pub fn experiment_tuning(id: &str, set: JsValue) -> Result<JsValue, JsValue> {
    let exp = experiments::find(id).map_err(|e| to_js_err(&e))?;
    let reqs = experiments::tune_requests(exp, &extra(set)?).map_err(|e| to_js_err(&e))?;
    ser(&exp
        .tuning
        .iter()
        .zip(reqs)
        .map(|(t, r)| {
            serde_json::json!({
                "label": t.label, "plant": r.config.plant, "controller": r.config.controller,
                "scenario": r.config.scenario, "set": r.config.set, "method": r.method.as_str(),
                "params": r.params, "objective": r.objective, "iterations": r.iterations,
                "agents": r.agents, "initial_step": r.initial_step, "seed": r.seed,
            })
        })
        .collect::<Vec<_>>())
}

/// The runs of experiment `id` with overrides `set` for every variant and the optima `tuned`
/// of its searches (one `[[key, value], …]` per search, in order, or null) for the variants
/// each applies to: `[{variant, seed, config}]`, or `{field, message}` naming the variant
/// whose keys do not fit.
#[wasm_bindgen]
pub fn experiment_jobs(id: &str, set: JsValue, tuned: JsValue) -> Result<JsValue, JsValue> {
    let exp = experiments::find(id).map_err(|e| to_js_err(&e))?;
    let jobs =
        experiments::jobs_tuned(exp, &extra(set)?, &optima(tuned)?).map_err(|e| to_js_err(&e))?;
    ser(&jobs
        .iter()
        .map(|j| serde_json::json!({"variant": j.variant, "seed": j.seed, "config": j.config}))
        .collect::<Vec<_>>())
}

#[derive(Deserialize)]
struct JsOutcome {
    metrics: Metrics,
    params: serde_json::Value,
    status: serde_json::Value,
    inputs: Vec<String>,
}

/// The report (the CLI's `experiment run` JSON) from the jobs' results in job order, each
/// the `{metrics, params, status, inputs}` of `WebRun.finish()`; `tuned` as for
/// [`experiment_jobs`], and `tuning` the searches' `WebTuner.report()`s in order (an array,
/// or null), which the report carries with their labels as the CLI's does.
#[wasm_bindgen]
pub fn experiment_report(
    id: &str,
    set: JsValue,
    outcomes: JsValue,
    tuned: JsValue,
    tuning: JsValue,
) -> Result<JsValue, JsValue> {
    let exp = experiments::find(id).map_err(|e| to_js_err(&e))?;
    let jobs =
        experiments::jobs_tuned(exp, &extra(set)?, &optima(tuned)?).map_err(|e| to_js_err(&e))?;
    let outs: Vec<JsOutcome> =
        serde_wasm_bindgen::from_value(outcomes).map_err(|e| plain_err("outcomes", e))?;
    if outs.len() != jobs.len() {
        return Err(plain_err(
            "outcomes",
            format!("expected {} results, got {}", jobs.len(), outs.len()),
        ));
    }
    let outs: Vec<Outcome> = outs
        .into_iter()
        .map(|o| Outcome {
            metrics: o.metrics,
            params: o.params,
            status: o.status,
            inputs: o.inputs,
            run: None,
        })
        .collect();
    let mut rep = experiments::summarise(exp, &jobs, &outs);
    let reps: Vec<serde_json::Value> = or_empty(tuning, "tuning", "the searches' reports")?;
    experiments::attach_tunings(&mut rep, exp, reps);
    ser(&rep)
}

/// The report's summary table as CSV.
#[wasm_bindgen]
pub fn experiment_csv(report: JsValue) -> Result<String, JsValue> {
    let v: serde_json::Value =
        serde_wasm_bindgen::from_value(report).map_err(|e| plain_err("report", e))?;
    Ok(experiments::summary_csv(&v))
}

/// The cells of claim `claim`'s sweep on a `grid`-point grid per axis, with overrides `set`:
/// `[{index: [row, column], set, jobs: [{variant, seed, config}]}]`, row-major (the order
/// [`sweep_grid`] takes the results in).
#[wasm_bindgen]
pub fn sweep_cells(claim: &str, grid: usize, set: JsValue) -> Result<JsValue, JsValue> {
    use crate::experiments::sweep;
    let (exp, c) = sweep::find_claim(claim).map_err(|e| to_js_err(&e))?;
    let cells = sweep::cells(exp, c, grid, &extra(set)?).map_err(|e| to_js_err(&e))?;
    ser(&cells
        .iter()
        .map(|cell| {
            serde_json::json!({
                "index": [cell.index.0, cell.index.1],
                "set": cell.set,
                "jobs": cell.jobs.iter().map(|j| serde_json::json!({"variant": j.variant, "seed": j.seed, "config": j.config})).collect::<Vec<_>>(),
            })
        })
        .collect::<Vec<_>>())
}

/// A cell's result from the workers: its jobs' `{metrics, params, status, inputs}` in order,
/// or the error that kept them from running.
#[derive(Deserialize)]
#[serde(untagged)]
enum JsCell {
    Ran(Vec<JsOutcome>),
    Failed { error: String },
}

/// The sweep's grid (`control-playground sweep`'s JSON) from the cells' results, in the order
/// of [`sweep_cells`].
#[wasm_bindgen]
pub fn sweep_grid(
    claim: &str,
    grid: usize,
    set: JsValue,
    results: JsValue,
) -> Result<JsValue, JsValue> {
    use crate::experiments::sweep;
    let (exp, c) = sweep::find_claim(claim).map_err(|e| to_js_err(&e))?;
    let set = extra(set)?;
    let cells = sweep::cells(exp, c, grid, &set).map_err(|e| to_js_err(&e))?;
    let rs: Vec<JsCell> =
        serde_wasm_bindgen::from_value(results).map_err(|e| plain_err("results", e))?;
    if rs.len() != cells.len() {
        return Err(plain_err(
            "results",
            format!("expected {} cells, got {}", cells.len(), rs.len()),
        ));
    }
    let outs: Vec<Result<Vec<Outcome>, String>> = rs
        .into_iter()
        .map(|r| match r {
            JsCell::Failed { error } => Err(error),
            JsCell::Ran(v) => Ok(v
                .into_iter()
                .map(|o| Outcome {
                    metrics: o.metrics,
                    params: o.params,
                    status: o.status,
                    inputs: o.inputs,
                    run: None,
                })
                .collect()),
        })
        .collect();
    ser(&sweep::assemble(exp, c, grid, &set, &cells, &outs))
}
