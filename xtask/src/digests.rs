//! `cargo xtask digests [--write FILE | --check FILE]`: the SHA-256 of the JSON of every
//! experiment (`sim.timing=iterations`, `--threads 1`) and of every plant × controller ×
//! scenario default run (`sim.timing=iterations`), one line each.
//!
//! A restructuring must leave every line unchanged: record the file before, `--check` it
//! after. A combination the CLI refuses is recorded by its error text, so a change in what is
//! accepted shows too.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

fn sha256(bytes: &[u8]) -> String {
    let mut c = Command::new("sha256sum")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("sha256sum (coreutils)");
    c.stdin.take().unwrap().write_all(bytes).unwrap();
    let out = c.wait_with_output().unwrap();
    String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .next()
        .unwrap_or("")
        .to_string()
}

/// One case: its name and the CLI arguments that print its JSON.
fn cases(cli: &Path) -> Vec<(String, Vec<String>)> {
    let json = |args: &[&str]| -> serde_json::Value {
        let out = Command::new(cli).args(args).output().expect("run the CLI");
        serde_json::from_slice(&out.stdout).expect("the CLI prints JSON")
    };
    let mut out = Vec::new();
    for e in json(&["experiment", "list"]).as_array().unwrap() {
        let id = e["id"].as_str().unwrap();
        out.push((
            format!("experiment {id}"),
            [
                "experiment",
                "run",
                id,
                "--set",
                "sim.timing=iterations",
                "--threads",
                "1",
            ]
            .map(String::from)
            .to_vec(),
        ));
    }
    let cat = json(&["list"]);
    for p in cat["plants"].as_array().unwrap() {
        let plant = p["id"].as_str().unwrap();
        for c in cat["controllers"].as_array().unwrap() {
            let ctrl = c["id"].as_str().unwrap();
            if !c["plants"].as_array().unwrap().iter().any(|x| x == plant) {
                continue;
            }
            for s in cat["scenarios"].as_array().unwrap() {
                let sc = s["id"].as_str().unwrap();
                out.push((
                    format!("run {plant} {ctrl} {sc}"),
                    [
                        "run",
                        "--plant",
                        plant,
                        "--controller",
                        ctrl,
                        "--scenario",
                        sc,
                        "--set",
                        "sim.timing=iterations",
                    ]
                    .map(String::from)
                    .to_vec(),
                ));
            }
        }
    }
    out
}

/// The digest lines, computed on two threads (in case order).
pub fn compute(cli: &Path) -> String {
    let cases = cases(cli);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let lines: Vec<std::sync::Mutex<String>> = cases.iter().map(|_| Default::default()).collect();
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some((name, args)) = cases.get(i) else {
                    break;
                };
                let t0 = std::time::Instant::now();
                let out = Command::new(cli).args(args).output().expect("run the CLI");
                let digest = if out.status.success() {
                    sha256(&out.stdout)
                } else {
                    format!("error: {}", String::from_utf8_lossy(&out.stderr).trim())
                };
                eprintln!("digests: {:>6.1} s  {name}", t0.elapsed().as_secs_f64());
                *lines[i].lock().unwrap() = format!("{digest}  {name}");
            });
        }
    });
    let mut text: String = lines
        .into_iter()
        .map(|l| l.into_inner().unwrap() + "\n")
        .collect();
    if text.is_empty() {
        text.push('\n');
    }
    text
}
