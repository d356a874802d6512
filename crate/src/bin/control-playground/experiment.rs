//! `experiment list` and `experiment run ID`: a paper's comparison, its variants run on
//! `--threads` threads (the same numbers for any count: results are collected in job order).

use crate::args::parse;
use crate::args::threads as parallel;
use control_playground::experiments::{self, Outcome};
use control_playground::params::ConfigError;

pub fn command(args: &[String]) -> Result<String, ConfigError> {
    let Some(sub) = args.first() else {
        return Err(ConfigError::new(
            "experiment",
            "expected 'list' or 'run ID'",
        ));
    };
    match sub.as_str() {
        "list" => {
            let a = parse("experiment list", &args[1..], &[])?;
            if let Some(p) = a.positional.first() {
                return Err(ConfigError::new(
                    p.clone(),
                    "unexpected argument to 'experiment list'",
                ));
            }
            Ok(serde_json::to_string_pretty(&experiments::catalog()).expect("serialisable"))
        }
        "run" => {
            let a = parse(
                "experiment run",
                &args[1..],
                &["--set", "--format", "--traces", "--threads"],
            )?;
            let id = match a.positional.as_slice() {
                [id] => id,
                [] => {
                    return Err(ConfigError::new(
                        "experiment",
                        "expected an experiment id after 'run'",
                    ))
                }
                [_, extra, ..] => {
                    return Err(ConfigError::new(
                        extra.clone(),
                        "unexpected argument to 'experiment run'",
                    ))
                }
            };
            let exp = experiments::find(id)?;
            let threads = a.threads.unwrap_or_else(parallel::available);
            let report = run_report(exp, &a.set, threads, a.traces)?;
            Ok(if a.format.as_deref() == Some("csv") {
                experiments::summary_csv(&report).trim_end().to_string()
            } else {
                serde_json::to_string(&report).expect("serialisable")
            })
        }
        other => Err(ConfigError::new(
            "experiment",
            format!("unknown subcommand '{other}' (expected list or run)"),
        )),
    }
}

/// An experiment's report, as `experiment run` prints it (the library's, on `threads`).
pub fn run_report(
    exp: &'static experiments::Experiment,
    set: &[(String, String)],
    threads: usize,
    traces: bool,
) -> Result<serde_json::Value, ConfigError> {
    experiments::run_report(exp, set, traces, &parallel::Batch(threads))
}

/// `claims [--paper N] [--format json|table|markdown] [--threads N] [--set key=value]...`: every
/// experiment with claims (of paper N) run as `experiment run` runs it, and its claims
/// collected: `{claims: [...], summary: {holds, fails, not_comparable, by_reason_kind,
/// predictions, calibration_targets}}`. `--set` applies to every experiment.
pub fn claims(args: &[String]) -> Result<String, ConfigError> {
    let a = parse(
        "claims",
        args,
        &["--paper", "--format", "--threads", "--set"],
    )?;
    if let Some(p) = a.positional.first() {
        return Err(ConfigError::new(
            p.clone(),
            "unexpected argument to 'claims'",
        ));
    }
    let threads = a.threads.unwrap_or_else(parallel::available);
    let mut all = Vec::new();
    for exp in experiments::EXPERIMENTS.iter().filter(|e| {
        !e.claims.is_empty()
            && a.paper
                .is_none_or(|p| experiments::claims::paper_number(e.id) == Some(p as u32))
    }) {
        let report = run_report(exp, &a.set, threads, false)?;
        all.extend(report["claims"].as_array().cloned().unwrap_or_default());
    }
    Ok(if a.format.as_deref() == Some("table") {
        experiments::claims::table(&all)
    } else if a.format.as_deref() == Some("markdown") {
        experiments::claims::markdown(&all).trim_end().to_string()
    } else {
        let summary = experiments::claims::summary(&all);
        serde_json::json!({"claims": all, "summary": summary}).to_string()
    })
}

/// `sweep CLAIM_ID [--grid N] [--threads N] [--set key=value]...`: the claim's verdict over a
/// grid of its unstated parameters, as JSON `{claim, params: [{key, values}], holds: [[bool]],
/// ours: [[number]]}`.
pub fn sweep(args: &[String]) -> Result<String, ConfigError> {
    use control_playground::experiments::sweep;
    let a = parse("sweep", args, &["--grid", "--threads", "--set"])?;
    let id = match a.positional.as_slice() {
        [id] => id,
        [] => {
            return Err(ConfigError::new(
                "claim",
                "expected a claim id after 'sweep'",
            ))
        }
        [_, extra, ..] => {
            return Err(ConfigError::new(
                extra.clone(),
                "unexpected argument to 'sweep'",
            ))
        }
    };
    let (exp, claim) = sweep::find_claim(id)?;
    let grid = a.grid.unwrap_or(9);
    let threads = a.threads.unwrap_or_else(parallel::available);
    let cells = sweep::cells(exp, claim, grid, &a.set)?;
    let flat: Vec<(usize, &experiments::Job)> = cells
        .iter()
        .enumerate()
        .flat_map(|(i, c)| c.jobs.iter().map(move |j| (i, j)))
        .collect();
    let results = parallel::map(&flat, threads, |(_, j)| {
        experiments::run_job(exp, j).map(|r| Outcome::of(&r, false))
    });
    let mut outcomes: Vec<Result<Vec<Outcome>, String>> = vec![Ok(Vec::new()); cells.len()];
    for ((i, _), r) in flat.iter().zip(results) {
        match (&mut outcomes[*i], r) {
            (Ok(v), Ok(o)) => v.push(o),
            (slot @ Ok(_), Err(e)) => *slot = Err(e.to_string()),
            (Err(_), _) => {}
        }
    }
    Ok(sweep::assemble(exp, claim, grid, &a.set, &cells, &outcomes).to_string())
}
