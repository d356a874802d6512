//! Tuning in the page: a [`WebTuner`] on the main thread proposes candidates, the worker pool
//! runs them through [`evaluate`], and the costs come back in candidate order — the CLI's
//! optimiser and evaluation, so the same request gives the same result as `tune`.

use super::{parse_config, plain_err, ser, to_js_err};
use crate::config::RunConfig;
use crate::tune::{self, objective::Objective, Evaluation, Method, TuneRequest, Tuner};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Request {
    plant: String,
    controller: String,
    scenario: String,
    #[serde(default)]
    set: Vec<(String, String)>,
    method: String,
    params: Vec<String>,
    objective: String,
    #[serde(default)]
    iterations: Option<usize>,
    #[serde(default)]
    agents: Option<usize>,
    #[serde(default)]
    initial_step: Option<f64>,
    #[serde(default)]
    seed: Option<u64>,
}

#[derive(Serialize, Deserialize)]
struct JsEval {
    cost: f64,
    penalty: Option<String>,
}

/// A tuning run driven from JavaScript.
#[wasm_bindgen]
pub struct WebTuner {
    t: Tuner,
}

#[wasm_bindgen]
impl WebTuner {
    /// `{plant, controller, scenario, set, method, params: ["KEY=LO:HI[:log]", …], objective,
    /// iterations?, agents?, initial_step?, seed?}`; errors as `{field, message}`.
    #[wasm_bindgen(constructor)]
    pub fn new(request: JsValue) -> Result<WebTuner, JsValue> {
        let r: Request = serde_wasm_bindgen::from_value(request)
            .map_err(|e| plain_err("tune", format!("malformed tune request: {e}")))?;
        let method = <Method as crate::params::ParamValue>::parse(&r.method)
            .map_err(|m| plain_err("tune.method", m))?;
        let t = Tuner::new(TuneRequest {
            config: RunConfig {
                plant: r.plant,
                controller: r.controller,
                scenario: r.scenario,
                set: r.set,
                learned: None,
            },
            method,
            params: r.params,
            objective: r.objective,
            iterations: r.iterations,
            agents: r.agents,
            initial_step: r.initial_step,
            seed: r.seed.unwrap_or(1),
        })
        .map_err(|e| to_js_err(&e))?;
        Ok(WebTuner { t })
    }

    /// The next candidates (run configurations), or `null` when the search is over.
    pub fn ask(&mut self) -> Result<JsValue, JsValue> {
        match self.t.ask() {
            Some(c) => ser(&c),
            None => Ok(JsValue::NULL),
        }
    }

    /// The candidates' evaluations (`[{cost, penalty}]`, in the order `ask` gave them).
    pub fn tell(&mut self, evals: JsValue) -> Result<(), JsValue> {
        let e: Vec<JsEval> =
            serde_wasm_bindgen::from_value(evals).map_err(|e| plain_err("tune", e))?;
        let e: Vec<Evaluation> = e
            .into_iter()
            .map(|e| Evaluation {
                cost: e.cost,
                penalty: e.penalty,
            })
            .collect();
        self.t.tell(&e);
        Ok(())
    }

    pub fn stop(&mut self) {
        self.t.stop();
    }

    /// The report, as the CLI's `tune` prints it.
    pub fn report(&self) -> Result<JsValue, JsValue> {
        ser(&self.t.report())
    }

    /// The best candidate's run configuration.
    pub fn best_config(&self) -> Result<JsValue, JsValue> {
        ser(&self.t.best_config())
    }

    /// Iterations recorded so far.
    pub fn iterations_done(&self) -> usize {
        self.t.history().len()
    }

    pub fn evaluations(&self) -> usize {
        self.t.evaluations()
    }

    /// The objective as the core parsed it (spec and terms).
    pub fn objective(&self) -> Result<JsValue, JsValue> {
        ser(&self.t.objective().to_json())
    }
}

/// Run one candidate to the end and price it with `objective` (in a worker).
#[wasm_bindgen]
pub fn evaluate(config: JsValue, objective: &str) -> Result<JsValue, JsValue> {
    let cfg = parse_config(config)?;
    let obj = Objective::parse(objective).map_err(|e| to_js_err(&e))?;
    let e = tune::evaluate(&cfg, &obj);
    ser(&JsEval {
        cost: e.cost,
        penalty: e.penalty,
    })
}

/// The metric names objectives accept (for the page's help text).
#[wasm_bindgen]
pub fn metric_names() -> Result<JsValue, JsValue> {
    ser(&crate::selector::names())
}
