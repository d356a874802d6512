//! `tune`: PSO or Nelder–Mead over closed-loop runs, each batch of candidates evaluated on
//! `--threads` threads and handed back in candidate order (so any count gives the same result).

use crate::args::threads as parallel;
use crate::args::{need, parse};
use control_playground::config::RunConfig;
use control_playground::params::{ConfigError, ParamValue};
use control_playground::tune::{evaluate, Method, TuneRequest, Tuner};

pub fn command(args: &[String]) -> Result<String, ConfigError> {
    let a = parse(
        "tune",
        args,
        &[
            "--plant",
            "--controller",
            "--scenario",
            "--set",
            "--method",
            "--param",
            "--objective",
            "--iterations",
            "--agents",
            "--initial-step",
            "--seed",
            "--threads",
        ],
    )?;
    if let Some(p) = a.positional.first() {
        return Err(ConfigError::new(p.clone(), "unexpected argument to 'tune'"));
    }
    let config = RunConfig {
        plant: need(&a.plant, "--plant")?,
        controller: need(&a.controller, "--controller")?,
        scenario: need(&a.scenario, "--scenario")?,
        set: a.set.clone(),
        learned: None,
    };
    let method = Method::parse(&need(&a.method, "--method")?)
        .map_err(|m| ConfigError::new("--method", m))?;
    let seed = match &a.seed {
        Some(s) => u64::parse(s).map_err(|m| ConfigError::new("--seed", m))?,
        None => 1,
    };
    let mut tuner = Tuner::new(TuneRequest {
        config,
        method,
        params: a.params.clone(),
        objective: need(&a.objective, "--objective")?,
        iterations: a.iterations,
        agents: a.agents,
        initial_step: a.initial_step,
        seed,
    })?;
    let threads = a.threads.unwrap_or_else(parallel::available);
    let objective = tuner.objective().clone();
    tuner.run_with(|cfgs| parallel::map(cfgs, threads, |c| evaluate(c, &objective)));
    Ok(serde_json::to_string(&tuner.report()).expect("serialisable"))
}
