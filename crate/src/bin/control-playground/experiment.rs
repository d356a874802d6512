//! `experiment list` and `experiment run ID`: a paper's comparison, its variants run on
//! `--threads` threads (the same numbers for any count: results are collected in job order).

use crate::args::parse;
use crate::args::threads as parallel;
use control_playground::experiments::{self, Outcome};
use control_playground::params::ConfigError;
use control_playground::tune::{evaluate, Tuner};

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
            // An experiment with searches runs them first, in order; each optimum goes to the
            // variants its search applies to, and each report (convergence history) into the
            // experiment's.
            let mut tunings = Vec::new();
            let mut tuned = Vec::new();
            for req in experiments::tune_requests(exp, &a.set)? {
                let mut tuner = Tuner::new(req)?;
                let objective = tuner.objective().clone();
                tuner.run_with(|cfgs| parallel::map(cfgs, threads, |c| evaluate(c, &objective)));
                tuned.push(tuner.space().assignments(&tuner.best().0));
                tunings.push(tuner.report());
            }
            let jobs = experiments::jobs_tuned(exp, &a.set, &tuned)?;
            let results = parallel::map(&jobs, threads, |j| {
                experiments::run_job(exp, j).map(|r| Outcome::of(&r, a.traces))
            });
            let outcomes = results.into_iter().collect::<Result<Vec<_>, _>>()?;
            let mut report = experiments::summarise(exp, &jobs, &outcomes);
            experiments::attach_tunings(&mut report, exp, tunings);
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
