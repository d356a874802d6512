//! Headless command-line runner (native only).
//!
//! control-playground list
//! control-playground run --plant ID --controller ID --scenario ID [--set key=value]...
//!                        [--seed N] [--duration S] [--format json|csv] [--weights FILE]
//! control-playground linearize --plant ID [--set key=value]... [--set x=.. --set u=..]
//! control-playground export-qp --plant ID --controller mpc-linear|nmpc-sl --scenario ID --step K [--set key=value]...
//! control-playground export-ocp --plant ID --controller ilqg-mpc|two-stage-mpc --scenario ID --step K [--set key=value]...
//! control-playground design --plant ID --controller hinf-smc|h2|lqr [--scenario ID] [--set key=value]...
//! control-playground experiment list
//! control-playground experiment run ID [--set key=value]... [--format json|csv] [--traces] [--threads N]
//! control-playground claims [--paper N] [--format json|table|markdown] [--threads N] [--set key=value]...
//! control-playground sweep CLAIM_ID [--grid N] [--threads N] [--set key=value]...
//! control-playground train --plant soft-joint [--set key=value]...   (weights JSON on stdout)
//! control-playground tune --plant ID --controller ID --scenario ID --method pso|nelder-mead
//!                         --param KEY=LO:HI[:log]... --objective SPEC [--iterations N] [--agents N]
//!                         [--initial-step F] [--seed S] [--threads N] [--set key=value]...
//!
//! Errors print one line naming the offending id, key or value and exit with status 2.

mod args;
mod experiment;
mod tune;

use args::{need, parse, Args};
use control_playground::config::RunConfig;
use control_playground::params::ConfigError;
use control_playground::plant::{self, jacobian};
use control_playground::{export, report, schema};
use std::io::Write;

const USAGE: &str = "usage:
  control-playground list
  control-playground run --plant ID --controller ID --scenario ID [--set key=value]... [--seed N] [--duration S] [--format json|csv] [--weights FILE]
  control-playground linearize --plant ID [--set key=value]... [--set x=v1,v2,.. --set u=v1,..]
  control-playground export-qp --plant ID --controller mpc-linear|nmpc-sl --scenario ID --step K [--set key=value]...
  control-playground export-ocp --plant ID --controller ilqg-mpc|two-stage-mpc --scenario ID --step K [--set key=value]...
  control-playground design --plant ID --controller hinf-smc|h2|lqr [--scenario ID] [--set key=value]...
  control-playground experiment list
  control-playground experiment run ID [--set key=value]... [--format json|csv] [--traces] [--threads N]
  control-playground claims [--paper N] [--format json|table|markdown] [--threads N] [--set key=value]...   (runs the experiments that test the papers' claims and prints each claim's verdict)
  control-playground sweep CLAIM_ID [--grid N] [--threads N] [--set key=value]...   (the claim's verdict over a grid of the unstated parameters it depends on)
  control-playground train --plant soft-joint [--set key=value]... [--scenario ID]   (paper 4's learned model; weights JSON on stdout, progress on stderr)
  control-playground tune --plant ID --controller ID --scenario ID --method pso|nelder-mead --param KEY=LO:HI[:log]... --objective SPEC [--iterations N] [--agents N] [--initial-step F] [--seed S] [--threads N] [--set key=value]...";

const RUN_OPTS: &[&str] = &["--plant", "--controller", "--scenario", "--set"];

/// The run named by --plant, --controller, --scenario and the --set overrides (with
/// `--seed` / `--duration` as `sim.seed` / `sim.duration`).
fn run_config(a: &Args) -> Result<RunConfig, ConfigError> {
    let mut set = a.set.clone();
    if let Some(s) = &a.seed {
        set.push(("sim.seed".into(), s.clone()));
    }
    if let Some(d) = &a.duration {
        set.push(("sim.duration".into(), d.clone()));
    }
    let learned = match &a.weights {
        Some(path) => Some(read_weights(path)?),
        None => None,
    };
    Ok(RunConfig {
        plant: need(&a.plant, "--plant")?,
        controller: need(&a.controller, "--controller")?,
        scenario: need(&a.scenario, "--scenario")?,
        set,
        learned,
    })
}

/// The network in a weights file `train` wrote (its `learned` member).
fn read_weights(
    path: &str,
) -> Result<control_playground::identify::learned::LearnedModel, ConfigError> {
    let bad = |e: String| ConfigError::new("--weights", e);
    let text =
        std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read '{path}': {e}")))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("'{path}' is not JSON: {e}")))?;
    let net = v.get("learned").cloned().unwrap_or(v);
    let net: control_playground::identify::learned::LearnedModel = serde_json::from_value(net)
        .map_err(|e| bad(format!("'{path}' holds no learned model ({e})")))?;
    net.check().map_err(bad)?;
    Ok(net)
}

/// `train`: section 3.4's network for the joint, as `mpc-linear` with
/// `controller.model=learned` would train it; progress every 10 epochs on stderr.
fn train(tail: &[String]) -> Result<String, ConfigError> {
    let rest = parse("train", tail, &["--plant", "--set", "--scenario"])?;
    no_positional(&rest, "train")?;
    let cfg = RunConfig {
        plant: need(&rest.plant, "--plant")?,
        controller: "mpc-linear".into(),
        scenario: rest.scenario.clone().unwrap_or_else(|| "regulate".into()),
        set: rest.set.clone(),
        learned: None,
    };
    let mut t = cfg.learned_trainer()?;
    let mut err = std::io::stderr().lock();
    while !t.finished() {
        let e = t.epoch();
        if e.epoch % 10 == 0 || t.finished() {
            let _ = writeln!(
                err,
                "epoch {}: training MSE {:.3e} rad², validation MSE {:.3e} rad²",
                e.epoch, e.train_mse, e.validation_mse
            );
        }
    }
    Ok(control_playground::identify::learned::weights_file(&t.model(), &t.curve).to_string())
}

fn no_positional(a: &Args, cmd: &str) -> Result<(), ConfigError> {
    match a.positional.first() {
        Some(p) => Err(ConfigError::new(
            p.clone(),
            format!("unexpected argument to '{cmd}'"),
        )),
        None => Ok(()),
    }
}

/// `export-qp` / `export-ocp`: the run of the arguments, stepped through control step
/// `--step` K, for one of the `controllers` that can export (`what` says why others cannot).
fn run_to_step(
    cmd: &str,
    tail: &[String],
    controllers: &[&str],
    what: &str,
) -> Result<(control_playground::sim::Simulation, usize), ConfigError> {
    let allowed: Vec<&str> = RUN_OPTS.iter().copied().chain(["--step"]).collect();
    let rest = parse(cmd, tail, &allowed)?;
    no_positional(&rest, cmd)?;
    let cfg = run_config(&rest)?;
    let k = rest
        .step
        .ok_or_else(|| ConfigError::new("--step", "is required"))?;
    if !controllers.contains(&cfg.controller.as_str()) {
        return Err(ConfigError::new(
            "controller",
            format!(
                "'{}' {what}; {cmd} needs {}",
                cfg.controller,
                controllers.join(" or ")
            ),
        ));
    }
    let mut sim = cfg.build()?;
    for i in 0..=k {
        if !sim.step() && i < k {
            return Err(ConfigError::new(
                "--step",
                format!("the run ended after {} control steps", sim.trace().len()),
            ));
        }
    }
    Ok((sim, k))
}

/// What a command prints: text, or a run's JSON/CSV (written in parts, never held whole: an
/// hour at 1 kHz is about a gigabyte of text).
enum Output {
    Text(String),
    Run(Box<report::RunResult>, export::Format),
}

fn run(args: &[String]) -> Result<Output, ConfigError> {
    let Some(cmd) = args.first() else {
        return Err(ConfigError::new(
            "command",
            "missing (control-playground help lists the commands)",
        ));
    };
    let tail = &args[1..];
    let opts = |extra: &[&'static str]| -> Vec<&'static str> {
        RUN_OPTS.iter().chain(extra).copied().collect()
    };
    let text: Result<String, ConfigError> = match cmd.as_str() {
        "list" => {
            no_positional(&parse(cmd, tail, &[])?, cmd)?;
            Ok(serde_json::to_string_pretty(&schema::catalog()).expect("serialisable"))
        }
        "run" => {
            let rest = parse(
                cmd,
                tail,
                &opts(&["--seed", "--duration", "--format", "--weights"]),
            )?;
            no_positional(&rest, cmd)?;
            let cfg = run_config(&rest)?;
            let r = report::run(cfg)?;
            let format = if rest.format.as_deref() == Some("csv") {
                export::Format::Csv
            } else {
                export::Format::Json
            };
            return Ok(Output::Run(Box::new(r), format));
        }
        "linearize" => {
            let rest = parse(cmd, tail, &["--plant", "--set"])?;
            no_positional(&rest, cmd)?;
            let id = need(&rest.plant, "--plant")?;
            let (mut x, mut u) = (None, None);
            let mut o = Vec::new();
            for (k, v) in rest.set {
                let parse_vec = |v: &str| -> Result<Vec<f64>, ConfigError> {
                    v.split(',')
                        .map(|s| {
                            s.trim()
                                .parse::<f64>()
                                .ok()
                                .filter(|f| f.is_finite())
                                .ok_or_else(|| {
                                    ConfigError::new(
                                        k.clone(),
                                        format!("expected finite numbers, got '{v}'"),
                                    )
                                })
                        })
                        .collect()
                };
                match k.as_str() {
                    "x" => x = Some(parse_vec(&v)?),
                    "u" => u = Some(parse_vec(&v)?),
                    _ => o.push((k.strip_prefix("plant.").unwrap_or(&k).to_string(), v)),
                }
            }
            let p = plant::build(&id, &o)?;
            let (x0, u0) = p.operating_point();
            let (x, u) = (x.unwrap_or(x0), u.unwrap_or(u0));
            let info = p.info();
            if x.len() != info.nx() {
                return Err(ConfigError::new(
                    "x",
                    format!("expected {} values, got {}", info.nx(), x.len()),
                ));
            }
            if u.len() != info.nu() {
                return Err(ConfigError::new(
                    "u",
                    format!("expected {} values, got {}", info.nu(), u.len()),
                ));
            }
            let (a, b) = jacobian(p.as_ref(), &x, &u, &vec![0.0; info.nd()]);
            // A point where the model overflows (x = 1e300) has no Jacobian to print: say so
            // rather than print null where a number belongs.
            if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
                return Err(ConfigError::new(
                    "x",
                    "the model is not finite at this point (its Jacobian overflows); give a physically meaningful x and u",
                ));
            }
            let rows = |m: &nalgebra::DMatrix<f64>| {
                (0..m.nrows())
                    .map(|i| m.row(i).iter().copied().collect::<Vec<_>>())
                    .collect::<Vec<_>>()
            };
            Ok(serde_json::json!({ "A": rows(&a), "B": rows(&b), "x": x, "u": u }).to_string())
        }
        "export-qp" => {
            let (sim, k) = run_to_step(cmd, tail, &["mpc-linear", "nmpc-sl"], "solves no QP")?;
            let e = sim
                .controller()
                .qp_exporter()
                .and_then(|e| e.qp_export())
                .ok_or_else(|| ConfigError::new("--step", "no QP was solved at that step"))?;
            let mut j = serde_json::to_value(&e).expect("serialisable");
            j["solve_time_us"] = serde_json::json!(sim.trace().solve_time_us[k]);
            j["step"] = serde_json::json!(k);
            j["t"] = serde_json::json!(sim.trace().t[k]);
            Ok(j.to_string())
        }
        "export-ocp" => {
            let (sim, k) = run_to_step(
                cmd,
                tail,
                &["ilqg-mpc", "two-stage-mpc"],
                "solves no optimal control problem by iLQG",
            )?;
            let mut j = sim
                .controller()
                .ocp_exporter()
                .and_then(|e| e.ocp_export())
                .ok_or_else(|| ConfigError::new("--step", "no problem was solved at that step"))?;
            j["solve_time_us"] = serde_json::json!(sim.trace().solve_time_us[k]);
            j["step"] = serde_json::json!(k);
            Ok(j.to_string())
        }
        "design" => {
            let rest = parse(cmd, tail, RUN_OPTS)?;
            no_positional(&rest, cmd)?;
            // The design does not depend on the scenario; `regulate` (every plant has it)
            // unless one is named, so that scenario-specific keys can still be given.
            let cfg = RunConfig {
                plant: need(&rest.plant, "--plant")?,
                controller: need(&rest.controller, "--controller")?,
                scenario: rest.scenario.clone().unwrap_or_else(|| "regulate".into()),
                set: rest.set.clone(),
                learned: None,
            };
            let sim = cfg.build()?;
            let d = sim
                .controller()
                .designer()
                .and_then(|d| d.design())
                .ok_or_else(|| {
                    ConfigError::new(
                        "controller",
                        format!(
                            "'{}' has no design to print (design: hinf-smc, h2, lqr)",
                            cfg.controller
                        ),
                    )
                })?;
            Ok(d.to_string())
        }
        "experiment" => experiment::command(tail),
        "claims" => experiment::claims(tail),
        "sweep" => experiment::sweep(tail),
        "tune" => tune::command(tail),
        "train" => train(tail),
        "help" | "--help" | "-h" => Ok(USAGE.to_string()),
        other => Err(ConfigError::new(
            "command",
            format!("unknown command '{other}' (control-playground help lists the commands)"),
        )),
    };
    text.map(Output::Text)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(out) => {
            let mut so = std::io::BufWriter::new(std::io::stdout().lock());
            let _ = match out {
                Output::Text(t) => so.write_all(t.as_bytes()),
                Output::Run(r, format) => export::write_all(&r, format, &mut so),
            };
            let _ = so.write_all(b"\n");
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
