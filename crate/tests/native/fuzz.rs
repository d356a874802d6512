//! Robustness over generated configurations ([`control_playground::fuzz`]), natively: in the
//! library (the path the CLI and the page share) and through the real CLI binary, with
//! command-line mutations on top. Each case must end in one of two ways:
//!
//! - rejected with one line naming a field the case may name, or
//! - accepted, and (when within the work budget) run to a status: every number in the output
//!   finite unless the status says `diverged`.
//!
//! Never a panic, never a hang (each case runs on a watched thread or in a child process
//! with a deadline). The figures go to `target/tmp/fuzz-*.json`; `cargo xtask test` prints
//! them with the wasm ones.

use control_playground::fuzz::{self, Case};
use control_playground::report::RunResult;
use serde_json::{json, Value};
use std::io::Read;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Cases per CI run in the library (the CLI adds its own below).
const LIBRARY_CASES: usize = 6000;
/// Config cases given to the CLI binary, and command-line mutations on top of them.
const CLI_CONFIG_CASES: usize = 500;
const CLI_ARG_CASES: usize = 500;
/// A case that takes longer than this is a hang.
const DEADLINE: Duration = Duration::from_secs(60);

#[derive(Default, Debug, serde::Serialize)]
struct Figures {
    suite: &'static str,
    cases: usize,
    rejected: usize,
    ran: usize,
    diverged: usize,
    /// Accepted but over the work budget: built, not run.
    validated_only: usize,
    panics: usize,
    hangs: usize,
    non_finite_without_diverged: usize,
    rejections_not_naming_a_field: usize,
    slowest_case_ms: f64,
    /// The slowest cases (ms, case), for a reader chasing a slow configuration class.
    slowest: Vec<(f64, String)>,
    #[serde(skip)]
    failures: Vec<String>,
}

impl Figures {
    fn fail(&mut self, what: String) {
        if self.failures.len() < 20 {
            self.failures.push(what);
        }
    }

    fn write_and_assert(&self, name: &str) {
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
        let _ = std::fs::write(
            dir.join(format!("fuzz-{name}.json")),
            serde_json::to_string(self).unwrap(),
        );
        assert!(
            self.failures.is_empty()
                && self.panics
                    + self.hangs
                    + self.non_finite_without_diverged
                    + self.rejections_not_naming_a_field
                    == 0,
            "{}\nfirst failures:\n{}",
            serde_json::to_string_pretty(self).unwrap(),
            self.failures.join("\n")
        );
    }
}

/// Where a `null` (how serde_json writes NaN and ±inf) is allowed: optional metrics that a
/// run may not have (no steps in the reference, no tip), and a tuner's per-iteration fields
/// that are absent by design (PSO has no simplex `action`; `mean_cost` over an iteration
/// whose every evaluation was penalised).
const OPTIONAL_KEYS: &[&str] = &["mean_step", "tip", "action", "mean_cost"];

/// Paths of non-finite numbers (nulls outside the optional keys) in a run's JSON.
fn non_finite(v: &Value, path: &str, out: &mut Vec<String>) {
    match v {
        Value::Null => out.push(path.to_string()),
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                non_finite(x, &format!("{path}[{i}]"), out);
                if out.len() > 3 {
                    return;
                }
            }
        }
        Value::Object(o) => {
            for (k, x) in o {
                if !(x.is_null() && OPTIONAL_KEYS.contains(&k.as_str())) {
                    non_finite(x, &format!("{path}.{k}"), out);
                }
            }
        }
        _ => {}
    }
}

enum Outcome {
    Rejected,
    ValidatedOnly,
    Ran { diverged: bool },
}

/// One library case: build; run if within budget; check the output.
fn library_case(case: &Case) -> Result<Outcome, String> {
    let mut sim = match case.config.build() {
        Err(e) => {
            if e.message.contains('\n') || e.message.trim().is_empty() {
                return Err(format!("rejection not one line: {e:?}"));
            }
            if !case.names_its_field(&e.field) {
                return Err(format!("rejection names '{}' : {e}", e.field));
            }
            return Ok(Outcome::Rejected);
        }
        Ok(sim) => sim,
    };
    if !case.runnable(sim.settings()) {
        return Ok(Outcome::ValidatedOnly);
    }
    sim.run();
    let r = RunResult::from_simulation(case.config.clone(), sim);
    let j = r.to_json();
    let diverged = j["status"]["diverged"]
        .as_bool()
        .ok_or("no status.diverged")?;
    if !diverged && j["status"]["finished"] != json!(true) {
        return Err("neither finished nor diverged".into());
    }
    let mut bad = Vec::new();
    non_finite(&j, "", &mut bad);
    if !bad.is_empty() && !diverged {
        return Err(format!("non-finite without diverged at {bad:?}"));
    }
    Ok(Outcome::Ran { diverged })
}

impl Figures {
    fn timed(&mut self, ms: f64, what: impl FnOnce() -> String) {
        self.slowest_case_ms = self.slowest_case_ms.max(ms);
        if self.slowest.len() < 5 || ms > self.slowest[4].0 {
            self.slowest.push((ms, what()));
            self.slowest.sort_by(|a, b| b.0.total_cmp(&a.0));
            self.slowest.truncate(5);
        }
    }
}

fn tally(f: &mut Figures, case: &Case, res: Result<Outcome, String>, took: Duration) {
    f.cases += 1;
    f.timed(took.as_secs_f64() * 1e3, || {
        format!("{} {:?}", case.index, case.config)
    });
    match res {
        Ok(Outcome::Rejected) => f.rejected += 1,
        Ok(Outcome::ValidatedOnly) => f.validated_only += 1,
        Ok(Outcome::Ran { diverged }) => {
            f.ran += 1;
            f.diverged += diverged as usize;
        }
        Err(why) => {
            if why.starts_with("non-finite") {
                f.non_finite_without_diverged += 1;
            } else if why.starts_with("rejection") {
                f.rejections_not_naming_a_field += 1;
            }
            f.fail(format!(
                "case {} {:?} [{}]: {why}",
                case.index, case.config, case.mutation
            ));
        }
    }
}

/// The library cases on two watched threads (this machine's cores); a panic is caught and
/// counted, a case that outlives [`DEADLINE`] is reported as a hang with its configuration.
#[test]
fn generated_configurations_in_the_library_never_panic_hang_or_lie() {
    let cases = fuzz::cases(20261216, LIBRARY_CASES);
    let (tx, rx) = mpsc::channel();
    for part in 0..2 {
        let tx = tx.clone();
        let mine: Vec<Case> = cases.iter().skip(part).step_by(2).cloned().collect();
        std::thread::spawn(move || {
            for case in mine {
                let _ = tx.send((case.index, None, Instant::now()));
                let t0 = Instant::now();
                let res = std::panic::catch_unwind(|| library_case(&case));
                let _ = tx.send((case.index, Some(res), t0));
            }
        });
    }
    drop(tx);
    let prev = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {})); // counted below, with the case
    let mut f = Figures {
        suite: "library",
        ..Default::default()
    };
    let mut started = std::collections::HashMap::new();
    loop {
        match rx.recv_timeout(Duration::from_secs(1)) {
            Ok((i, None, t0)) => {
                started.insert(i, t0);
            }
            Ok((i, Some(res), t0)) => {
                started.remove(&i);
                let took = t0.elapsed();
                match res {
                    Ok(r) => tally(&mut f, &cases[i], r, took),
                    Err(p) => {
                        f.cases += 1;
                        f.panics += 1;
                        let msg = p
                            .downcast_ref::<String>()
                            .cloned()
                            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                            .unwrap_or_default();
                        f.fail(format!("case {i} {:?}: panic {msg}", cases[i].config));
                    }
                }
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
        if let Some((i, _)) = started.iter().find(|(_, t)| t.elapsed() > DEADLINE) {
            f.hangs += 1;
            f.failures.insert(0, String::new());
            f.failures[0] = format!(
                "case {i} {:?}: still running after {DEADLINE:?}",
                cases[*i].config
            );
            break;
        }
    }
    std::panic::set_hook(prev);
    f.write_and_assert("library");
}

/// Run the CLI with a deadline; `(exit code, stdout, stderr, elapsed)`, `None` on a hang.
fn cli(args: &[String]) -> Option<(i32, String, String, Duration)> {
    let t0 = Instant::now();
    // A command line cannot carry a NUL byte (the OS rejects it before the CLI sees it);
    // U+0001 keeps the mutation a control character the CLI must still reject.
    let args: Vec<String> = args.iter().map(|a| a.replace('\0', "\u{1}")).collect();
    let mut child = Command::new(env!("CARGO_BIN_EXE_control-playground"))
        .args(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the CLI starts");
    // Readers on their own threads: a large JSON must not block the child on a full pipe.
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = so.read_to_string(&mut s);
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = se.read_to_string(&mut s);
        s
    });
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            return Some((
                status.code().unwrap_or(-1),
                out.join().unwrap(),
                err.join().unwrap(),
                t0.elapsed(),
            ));
        }
        if t0.elapsed() > DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// The `run` command line of a case, with its overrides as `--set` and sometimes as the
/// `--seed` / `--duration` shorthands or CSV output.
fn run_args(case: &Case, rng: &mut u64) -> Vec<String> {
    let mut next = || {
        *rng ^= *rng << 13;
        *rng ^= *rng >> 7;
        *rng ^= *rng << 17;
        *rng
    };
    let c = &case.config;
    let mut a: Vec<String> = ["run", "--plant", &c.plant, "--controller", &c.controller]
        .iter()
        .map(|s| s.to_string())
        .collect();
    a.extend(["--scenario".into(), c.scenario.clone()]);
    for (k, v) in &c.set {
        if k == "sim.duration" && next() % 4 == 0 {
            a.extend(["--duration".into(), v.clone()]);
        } else {
            a.extend(["--set".into(), format!("{k}={v}")]);
        }
    }
    if next() % 4 == 0 {
        a.extend(["--format".into(), "csv".into()]);
    }
    a
}

/// Command-line mutations: every command with missing, unknown, duplicated and malformed
/// options, `--step` past the end (export-qp and export-ocp), malformed `linearize` points, unknown experiments.
fn arg_cases(n: usize) -> Vec<Vec<String>> {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<String>>();
    let base_run = s(&[
        "run",
        "--plant",
        "scara",
        "--controller",
        "pid",
        "--scenario",
        "step",
        "--set",
        "sim.duration=0.05",
    ]);
    let base_qp = s(&[
        "export-qp",
        "--plant",
        "soft-joint",
        "--controller",
        "mpc-linear",
        "--scenario",
        "step",
        "--set",
        "sim.duration=0.05",
    ]);
    let base_ocp = s(&[
        "export-ocp",
        "--plant",
        "hybrid-pam",
        "--controller",
        "two-stage-mpc",
        "--scenario",
        "sine",
        "--set",
        "sim.duration=0.05",
    ]);
    let weird = [
        "",
        "-",
        "--",
        "---x",
        "--plant",
        "ünïcødé",
        "1e308",
        "NaN",
        "-1",
        "18446744073709551616",
        "=",
        "a=b=c",
        "sim.duration",
        "x=",
        "--set=sim.duration=1",
    ];
    let points = [
        "",
        "nan",
        "inf",
        "1e300",
        "1e300,1e300,1e300,1e300,1e300,1e300",
        "0,0",
        "0,0,0,0,0,0,0,0,0,0,0,0,0",
        "a,b",
        ",",
        "0;0",
        "1e-320,0,0,0,0,0",
    ];
    let plants = [
        "hybrid-pam",
        "triple-pendulum",
        "scara",
        "soft-joint",
        "soft-arm",
        "direct-drive",
        "nope",
    ];
    let mut out = Vec::new();
    let mut k: u64 = 0x9e3779b97f4a7c15;
    let mut next = || {
        k ^= k << 13;
        k ^= k >> 7;
        k ^= k << 17;
        k as usize
    };
    while out.len() < n {
        let w = weird[next() % weird.len()].to_string();
        let case = match next() % 12 {
            0 => {
                let mut a = base_run.clone();
                a.push(w);
                a
            }
            1 => {
                let mut a = base_run.clone();
                a.extend(["--step".into(), "3".into()]);
                a
            }
            2 => {
                let mut a = base_run.clone();
                let i = 1 + 2 * (next() % 3);
                a.truncate(i + 1);
                a
            }
            3 => {
                let mut a = base_run.clone();
                a.extend(["--seed".into(), w]);
                a
            }
            4 => {
                let mut a = if next() % 2 == 0 {
                    base_qp.clone()
                } else {
                    base_ocp.clone()
                };
                a.extend([
                    "--step".into(),
                    [
                        "0",
                        "49",
                        "50",
                        "51",
                        "1000000",
                        "18446744073709551615",
                        "-1",
                        "x",
                        "",
                    ][next() % 9]
                        .into(),
                ]);
                a
            }
            5 => s(&[
                "linearize",
                "--plant",
                plants[next() % plants.len()],
                "--set",
                &format!("x={}", points[next() % points.len()]),
                "--set",
                &format!("u={}", points[next() % points.len()]),
            ]),
            6 => s(&[
                "linearize",
                "--plant",
                plants[next() % plants.len()],
                "--set",
                &format!(
                    "{}={}",
                    ["m", "plant.m", "l1", "x", "u", "k_d"][next() % 6],
                    weird[next() % weird.len()]
                ),
            ]),
            7 => s(&[
                "experiment",
                "run",
                ["nope", "", "paper5-pi-vs-ctc", "paper3-line"][next() % 4],
                ["--threads", "--format", "--set", "--traces", "--step"][next() % 5],
                &w,
            ]),
            8 => s(&[
                [
                    "list",
                    "help",
                    "nope",
                    "",
                    "experiment",
                    "tune",
                    "linearize",
                    "export-qp",
                    "export-ocp",
                ][next() % 9],
                &w,
            ]),
            9 => s(&[
                "tune",
                "--plant",
                "soft-joint",
                "--controller",
                "pid",
                "--scenario",
                "step",
                "--method",
                ["pso", "nelder-mead", "x", ""][next() % 4],
                "--param",
                [
                    "controller.kp=1:10",
                    "controller.kp=10:1",
                    "controller.kp=0:1:log",
                    "nope=1:2",
                    "controller.kp",
                    "controller.kp=a:b",
                    "controller.kp=1:nan",
                ][next() % 7],
                "--objective",
                ["ise", "", "nope", "ise+", "rise_time"][next() % 5],
                "--iterations",
                ["1", "0", "x"][next() % 3],
                "--agents",
                "2",
                "--set",
                "sim.duration=0.05",
            ]),
            10 => {
                let mut a = base_run.clone();
                a.extend([
                    "--set".into(),
                    "sim.duration=0.02".into(),
                    "--set".into(),
                    "sim.duration=0.03".into(),
                ]);
                a.push(["--format", "--plant"][next() % 2].into());
                a.push(w);
                a
            }
            _ => {
                let mut a = base_run.clone();
                let j = next() % a.len();
                a.remove(j);
                a
            }
        };
        out.push(case);
    }
    out
}

/// One CLI invocation's outcome, checked: exit 0 with parseable, finite-or-diverged output,
/// or exit 2 with one line `error: FIELD: message` naming a field it may name.
fn check_cli(args: &[String], case: Option<&Case>, f: &mut Figures) {
    f.cases += 1;
    let Some((code, out, err, took)) = cli(args) else {
        f.hangs += 1;
        f.fail(format!("{args:?}: hang"));
        return;
    };
    f.timed(took.as_secs_f64() * 1e3, || format!("{args:?}"));
    if err.contains("panicked") || code == 101 {
        f.panics += 1;
        f.fail(format!("{args:?}: panic {err}"));
        return;
    }
    match code {
        0 => {
            let csv = args.windows(2).any(|w| w[0] == "--format" && w[1] == "csv");
            let diverged = if csv {
                let data = out.split_once('\n').map_or("", |(_, d)| d);
                if data.contains("NaN") || data.contains("inf") {
                    // CSV has no status column: the same run as JSON says whether it diverged.
                    let mut j: Vec<String> = args.to_vec();
                    let i = j.iter().position(|a| a == "--format").unwrap();
                    j.drain(i..i + 2);
                    let (_, o, _, _) = cli(&j).unwrap_or_default();
                    let diverged = serde_json::from_str::<Value>(&o)
                        .is_ok_and(|v| v["status"]["diverged"] == json!(true));
                    if !diverged {
                        f.non_finite_without_diverged += 1;
                        f.fail(format!("{args:?}: non-finite in the CSV"));
                        return;
                    }
                    true
                } else {
                    false
                }
            } else if args
                .first()
                .is_some_and(|c| ["help", "--help", "-h"].contains(&c.as_str()))
            {
                // The one command whose output is text, not JSON.
                if !out.starts_with("usage:") {
                    f.fail(format!("{args:?}: help does not print the usage"));
                }
                return;
            } else {
                let Ok(v) = serde_json::from_str::<Value>(&out) else {
                    f.fail(format!(
                        "{args:?}: output is not JSON: {}",
                        &out[..out.len().min(200)]
                    ));
                    return;
                };
                let diverged = v["status"]["diverged"] == json!(true);
                let mut bad = Vec::new();
                non_finite(&v, "", &mut bad);
                if !bad.is_empty() && !diverged {
                    f.non_finite_without_diverged += 1;
                    f.fail(format!("{args:?}: non-finite at {bad:?}"));
                    return;
                }
                diverged
            };
            f.ran += 1;
            f.diverged += diverged as usize;
        }
        2 => {
            let line = err.trim_end();
            let field = line
                .strip_prefix("error: ")
                .and_then(|r| r.split_once(": "))
                .map(|(f, _)| f.to_string());
            let ok_field = field.as_deref().is_some_and(|fl| {
                case.is_some_and(|c| c.names_its_field(fl))
                    || fl.starts_with("--")
                    || [
                        "command",
                        "x",
                        "u",
                        "controller",
                        "plant",
                        "scenario",
                        "experiment",
                        "objective",
                        "param",
                    ]
                    .contains(&fl)
                    || fl.starts_with("controller.")
                    || fl.starts_with("plant.")
                    || fl.starts_with("sim.")
                    || fl.starts_with("scenario.")
                    || args
                        .iter()
                        .any(|a| a == fl || a.split('=').next() == Some(fl))
            });
            if line.contains('\n') || !ok_field {
                f.rejections_not_naming_a_field += 1;
                f.fail(format!("{args:?}: rejection {line:?}"));
            } else {
                f.rejected += 1;
            }
        }
        c => f.fail(format!("{args:?}: exit code {c}: {err}")),
    }
}

#[test]
fn generated_command_lines_never_panic_hang_or_lie() {
    let mut f = Figures {
        suite: "cli",
        ..Default::default()
    };
    let mut rng = 0x2545F4914F6CDD1Du64;
    for case in fuzz::cases(4_2026, CLI_CONFIG_CASES) {
        // Within the work budget only: the library test covers validation of the rest.
        let over = case.config.set.iter().any(|(k, v)| {
            (k == "sim.duration" && v.parse::<f64>().is_ok_and(|d| d > 2.0))
                || (k == "sim.control_period" || k == "sim.dt" || k == "sim.slowdown")
        });
        if over {
            continue;
        }
        let args = run_args(&case, &mut rng);
        check_cli(&args, Some(&case), &mut f);
    }
    for args in arg_cases(CLI_ARG_CASES) {
        check_cli(&args, None, &mut f);
    }
    f.write_and_assert("cli");
}
