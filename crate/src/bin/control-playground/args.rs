//! Command-line options. Each command names the options it takes; any other is an error
//! naming it (a stray `--step` on `run` must not be silently ignored).

use control_playground::config::parse_assignment;
use control_playground::params::ConfigError;

#[derive(Default)]
pub struct Args {
    pub plant: Option<String>,
    pub controller: Option<String>,
    pub scenario: Option<String>,
    pub set: Vec<(String, String)>,
    pub format: Option<String>,
    pub step: Option<usize>,
    pub traces: bool,
    pub threads: Option<usize>,
    pub method: Option<String>,
    pub params: Vec<String>,
    pub objective: Option<String>,
    pub iterations: Option<usize>,
    pub agents: Option<usize>,
    pub initial_step: Option<f64>,
    pub seed: Option<String>,
    pub duration: Option<String>,
    /// A paper's number (`claims --paper N`).
    pub paper: Option<usize>,
    /// Grid points per axis (`sweep --grid N`).
    pub grid: Option<usize>,
    /// A weights file for paper 4's learned model (`run --weights`).
    pub weights: Option<String>,
    /// Arguments that are not options (an experiment id).
    pub positional: Vec<String>,
}

fn count(flag: &str, v: &str, min: usize) -> Result<usize, ConfigError> {
    match v.trim().parse::<usize>() {
        Ok(n) if n >= min => Ok(n),
        _ => Err(ConfigError::new(
            flag,
            format!("expected an integer ≥ {min}, got '{v}'"),
        )),
    }
}

/// Parse `args`, accepting only the options in `allowed` (flag names with their dashes).
pub fn parse(cmd: &str, args: &[String], allowed: &[&str]) -> Result<Args, ConfigError> {
    let mut a = Args::default();
    let mut i = 0;
    while i < args.len() {
        let flag = args[i].as_str();
        if !flag.starts_with("--") {
            a.positional.push(flag.to_string());
            i += 1;
            continue;
        }
        if !allowed.contains(&flag) {
            let known = if allowed.is_empty() {
                "it takes no options".to_string()
            } else {
                format!("its options are {}", allowed.join(", "))
            };
            return Err(ConfigError::new(
                flag,
                format!("not an option of '{cmd}' ({known})"),
            ));
        }
        if flag == "--traces" {
            a.traces = true;
            i += 1;
            continue;
        }
        let v = args
            .get(i + 1)
            .cloned()
            .ok_or_else(|| ConfigError::new(flag, "missing value"))?;
        match flag {
            "--plant" => a.plant = Some(v),
            "--controller" => a.controller = Some(v),
            "--scenario" => a.scenario = Some(v),
            "--set" => a.set.push(parse_assignment(&v)?),
            "--step" => a.step = Some(count(flag, &v, 0)?),
            "--threads" => a.threads = Some(count(flag, &v, 1)?),
            "--iterations" => a.iterations = Some(count(flag, &v, 1)?),
            "--grid" => a.grid = Some(count(flag, &v, 1)?),
            "--agents" => a.agents = Some(count(flag, &v, 1)?),
            "--initial-step" => {
                a.initial_step =
                    Some(v.trim().parse::<f64>().map_err(|_| {
                        ConfigError::new(flag, format!("expected a number, got '{v}'"))
                    })?)
            }
            "--seed" => a.seed = Some(v),
            "--duration" => a.duration = Some(v),
            "--weights" => a.weights = Some(v),
            "--method" => a.method = Some(v),
            "--param" => a.params.push(v),
            "--objective" => a.objective = Some(v),
            "--paper" => {
                let n = count(flag, &v, 1)?;
                if n > 5 {
                    return Err(ConfigError::new(
                        flag,
                        format!("expected a paper from 1 to 5, got '{v}'"),
                    ));
                }
                a.paper = Some(n);
            }
            "--format" => {
                // `claims` prints a table (or Markdown, for docs/) where the others print CSV.
                let formats: &[&str] = if cmd == "claims" {
                    &["json", "table", "markdown"]
                } else {
                    &["json", "csv"]
                };
                if !formats.contains(&v.as_str()) {
                    return Err(ConfigError::new(
                        flag,
                        format!("expected {}, got '{v}'", formats.join(" or ")),
                    ));
                }
                a.format = Some(v);
            }
            _ => unreachable!("every allowed flag is handled"),
        }
        i += 2;
    }
    Ok(a)
}

pub fn need(v: &Option<String>, flag: &str) -> Result<String, ConfigError> {
    v.clone()
        .ok_or_else(|| ConfigError::new(flag, "is required"))
}

/// The thread pool of `experiment run` and `tune`. Cargo also builds this binary for wasm
/// (for the wasm integration tests), where there are no threads: there it maps in order.
pub mod threads {
    #[cfg(not(target_arch = "wasm32"))]
    pub use control_playground::parallel::{available, map};

    #[cfg(target_arch = "wasm32")]
    pub fn available() -> usize {
        1
    }

    #[cfg(target_arch = "wasm32")]
    pub fn map<T, R>(jobs: &[T], _threads: usize, f: impl Fn(&T) -> R) -> Vec<R> {
        jobs.iter().map(f).collect()
    }

    /// A batch evaluator on `n` threads (in order on wasm).
    pub struct Batch(pub usize);

    impl control_playground::tune::Batch for Batch {
        fn map<T: Sync, R: Send>(&self, jobs: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
            map(jobs, self.0, f)
        }
    }
}
