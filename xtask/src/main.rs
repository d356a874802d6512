//! Build, test and benchmark automation: `cargo xtask <command>`.
//!
//! - `test`  — everything CI runs: installs the wasm target if missing, runs the native test
//!   suite, builds the library for wasm32, and builds the benchmark.
//! - `bench` — prints simulated seconds per wall second for each plant's baseline run.

use std::path::{Path, PathBuf};
use std::process::{exit, Command};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(root());
    c
}

/// Run a command, echoing it; exit with its status on failure.
fn run(mut c: Command) {
    eprintln!("xtask: {:?}", c);
    match c.status() {
        Ok(s) if s.success() => {}
        Ok(s) => {
            eprintln!("xtask: command failed with {s}");
            exit(s.code().unwrap_or(1));
        }
        Err(e) => {
            eprintln!("xtask: could not start command: {e}");
            exit(1);
        }
    }
}

/// Install the wasm32 target through rustup if it is not there yet.
fn ensure_wasm_target() {
    let out = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output();
    match out {
        Ok(o)
            if String::from_utf8_lossy(&o.stdout)
                .lines()
                .any(|l| l.trim() == "wasm32-unknown-unknown") => {}
        Ok(_) => {
            let mut c = Command::new("rustup");
            c.args(["target", "add", "wasm32-unknown-unknown"]);
            run(c);
        }
        Err(e) => {
            eprintln!("xtask: rustup not found ({e}); assuming the wasm32 target is installed");
        }
    }
}

/// Run `cargo test`, passing its output through, and return (passed, failed) summed over
/// every test binary's "test result" line.
fn run_counting(mut c: Command) -> (usize, usize) {
    use std::io::{BufRead, BufReader};
    eprintln!("xtask: {:?}", c);
    c.stdout(std::process::Stdio::piped());
    let mut child = c.spawn().unwrap_or_else(|e| {
        eprintln!("xtask: could not start command: {e}");
        exit(1)
    });
    let (mut passed, mut failed) = (0, 0);
    for line in BufReader::new(child.stdout.take().expect("piped"))
        .lines()
        .map_while(Result::ok)
    {
        println!("{line}");
        if let Some(rest) = line.strip_prefix("test result: ") {
            let num = |key: &str| {
                rest.split(';').find_map(|p| {
                    p.trim()
                        .strip_suffix(key)
                        .and_then(|n| n.split_whitespace().last()?.parse::<usize>().ok())
                })
            };
            passed += num("passed").unwrap_or(0);
            failed += num("failed").unwrap_or(0);
        }
    }
    let status = child.wait().expect("cargo test ran");
    if !status.success() {
        println!("tests: {passed} passed, {failed} failed");
        exit(status.code().unwrap_or(1));
    }
    (passed, failed)
}

fn test() {
    ensure_wasm_target();
    let mut c = cargo();
    c.args(["test", "--workspace"]);
    let (passed, failed) = run_counting(c);
    let mut c = cargo();
    c.args([
        "build",
        "-p",
        "control-playground",
        "--lib",
        "--target",
        "wasm32-unknown-unknown",
    ]);
    run(c);
    let mut c = cargo();
    c.args(["bench", "-p", "control-playground", "--no-run"]);
    run(c);
    // One closing line over every suite, so CI reads the total rather than the last binary's.
    println!("tests: {passed} passed, {failed} failed");
}

fn bench() {
    let mut c = cargo();
    c.args(["bench", "-p", "control-playground", "--bench", "realtime"]);
    run(c);
}

fn main() {
    let cmd = std::env::args().nth(1).unwrap_or_default();
    match cmd.as_str() {
        "test" => test(),
        "bench" => bench(),
        _ => {
            eprintln!("usage: cargo xtask <test|bench>");
            exit(2);
        }
    }
}
