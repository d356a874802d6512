//! Build, test and benchmark automation: `cargo xtask <command>`.
//!
//! - `test`  — everything CI runs: installs the wasm target (and Chromium) if missing, runs the
//!   native test suite, the wasm tests in Node, Chromium and a worker, builds the benchmarks
//!   and the release CLI, and runs the browser end-to-end tests; prints the total.
//! - `bench` — runs the benchmarks: real-time factors, kernel times, the MPC QP solvers, the
//!   tuning throughput natively (1 and 2 threads) and in the page (1 and 2 workers).
//! - `web`   — builds the release wasm module and its JS bindings into `www/pkg`.
//! - `serve` — `web`, then serves `www/` on http://127.0.0.1:8080 (cross-origin isolated).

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

/// Chromium and chromedriver from Debian's packages, for the browser tests.
fn ensure_chromium() {
    if Path::new("/usr/bin/chromium").exists() && Path::new("/usr/bin/chromedriver").exists() {
        return;
    }
    eprintln!("xtask: installing chromium and chromium-driver (Debian packages)");
    let mut c = Command::new("apt-get");
    c.arg("update").arg("-qq");
    run(c);
    let mut c = Command::new("apt-get");
    c.args(["install", "-y", "-qq", "chromium", "chromium-driver"])
        .env("DEBIAN_FRONTEND", "noninteractive");
    run(c);
}

/// A scratch TMPDIR for browser profiles, emptied before use.
fn scratch_tmp() -> PathBuf {
    let d = root().join("target/tmp-browser");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// Run node's test runner on the end-to-end tests; returns (passed, failed).
fn run_e2e(cli: &Path) -> (usize, usize) {
    let tests = root().join("tests");
    let mut c = Command::new("npm");
    c.args(["ci", "--no-audit", "--no-fund"])
        .current_dir(&tests);
    run(c);
    let mut c = Command::new("node");
    c.args(["--test", "--test-reporter=spec", "e2e.test.mjs"])
        .current_dir(&tests)
        .env("CP_CLI", cli)
        .env("CP_XTASK", std::env::current_exe().expect("xtask path"))
        .env("CP_WWW", root().join("www"))
        .env("CP_DOCS", root().join("docs"))
        .env("TMPDIR", scratch_tmp());
    eprintln!("xtask: {:?}", c);
    let out = c.output().unwrap_or_else(|e| {
        eprintln!("xtask: could not start node: {e}");
        exit(1)
    });
    let text = String::from_utf8_lossy(&out.stdout);
    print!("{text}");
    eprint!("{}", String::from_utf8_lossy(&out.stderr));
    let count = |key: &str| {
        text.lines()
            .filter_map(|l| {
                l.trim_start_matches(|ch: char| !ch.is_ascii_alphabetic())
                    .strip_prefix(key)
            })
            .filter_map(|r| r.trim().parse::<usize>().ok())
            .last()
            .unwrap_or(0)
    };
    let (passed, failed) = (count("pass "), count("fail "));
    if !out.status.success() || passed == 0 {
        println!("tests: {passed} passed, {} failed", failed.max(1));
        exit(1);
    }
    (passed, failed)
}

fn test() {
    ensure_wasm_target();
    ensure_chromium();
    let mut c = cargo();
    c.args(["test", "--workspace"]);
    let (mut passed, mut failed) = run_counting(c);

    // wasm-bindgen-test in Node, headless Chromium and a dedicated worker, through this
    // binary acting as the pinned test runner.
    let me = std::env::current_exe().expect("xtask path");
    let mut c = cargo();
    c.args([
        "test",
        "-p",
        "control-playground",
        "--target",
        "wasm32-unknown-unknown",
    ])
    .args([
        "--test",
        "wasm_node",
        "--test",
        "wasm_browser",
        "--test",
        "wasm_worker",
    ])
    .env(
        "CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER",
        format!("{} wasm-test-runner", me.display()),
    )
    .env("TMPDIR", scratch_tmp());
    let (p, f) = run_counting(c);
    passed += p;
    failed += f;

    build_web("wasm-release");
    let mut c = cargo();
    c.args([
        "build",
        "-p",
        "control-playground",
        "--bin",
        "control-playground",
        "--release",
    ]);
    run(c);
    let (p, f) = run_e2e(&root().join("target/release/control-playground"));
    passed += p;
    failed += f;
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
    c.args(["bench", "-p", "control-playground"]);
    run(c);
    // The same MPC figures in wasm: the release module in Node.
    build_web("wasm-release");
    let mut c = Command::new("node");
    c.current_dir(root()).arg("tests/bench_wasm_mpc.mjs");
    run(c);
    // Tuning throughput in the page with 1 and 2 workers (headless Chromium).
    ensure_chromium();
    let tests = root().join("tests");
    let mut c = Command::new("npm");
    c.args(["ci", "--no-audit", "--no-fund"])
        .current_dir(&tests);
    run(c);
    let mut c = Command::new("node");
    c.arg("bench_tune_page.mjs")
        .current_dir(&tests)
        .env("CP_XTASK", std::env::current_exe().expect("xtask path"))
        .env("TMPDIR", scratch_tmp());
    run(c);
}

/// Build the wasm module (size-optimised profile) and generate its bindings into www/pkg.
/// Returns the path of the generated .wasm.
fn build_web(profile: &str) -> PathBuf {
    ensure_wasm_target();
    let mut c = cargo();
    c.args([
        "build",
        "-p",
        "control-playground",
        "--lib",
        "--target",
        "wasm32-unknown-unknown",
        "--profile",
        profile,
    ]);
    run(c);
    let dir = if profile == "dev" { "debug" } else { profile };
    let input = root()
        .join("target/wasm32-unknown-unknown")
        .join(dir)
        .join("control_playground.wasm");
    let out = root().join("www/pkg");
    let _ = std::fs::remove_dir_all(&out);
    // wasm-bindgen as a library, at the version Cargo.lock pins for the crate.
    let mut b = wasm_bindgen_cli_support::Bindgen::new();
    let res = b.input_path(&input).web(true).and_then(|b| {
        b.omit_default_module_path(false)
            .typescript(false)
            .generate(&out)
    });
    if let Err(e) = res {
        eprintln!("xtask: wasm-bindgen failed: {e}");
        exit(1);
    }
    let wasm = out.join("control_playground_bg.wasm");
    let bytes = std::fs::read(&wasm).expect("generated wasm");
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    std::io::Write::write_all(&mut gz, &bytes).expect("gzip");
    let gz = gz.finish().expect("gzip");
    eprintln!(
        "xtask: www/pkg/control_playground_bg.wasm: {} KB raw, {} KB gzipped",
        bytes.len() / 1024,
        gz.len() / 1024
    );
    wasm
}

fn mime(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "wasm" => "application/wasm",
        "json" => "application/json",
        "png" => "image/png",
        "svg" => "image/svg+xml",
        _ => "application/octet-stream",
    }
}

/// Serve `dir` on `addr` until killed. COOP/COEP make the page cross-origin isolated, which
/// gives `performance.now()` its finest resolution for solve-time measurements.
pub fn serve_dir(dir: &Path, addr: &str) {
    let server = tiny_http::Server::http(addr).unwrap_or_else(|e| {
        eprintln!("xtask: cannot listen on {addr}: {e}");
        exit(1)
    });
    println!("Control Playground: http://{addr}/");
    // CP_SERVE_LOG=1: one line per request on stderr (the end-to-end tests print it when a
    // page does not load).
    let log = std::env::var_os("CP_SERVE_LOG").is_some();
    let t0 = std::time::Instant::now();
    for req in server.incoming_requests() {
        if log {
            eprintln!(
                "serve {:>9.3} s {} {}",
                t0.elapsed().as_secs_f64(),
                req.method(),
                req.url()
            );
        }
        let url = req.url().split('?').next().unwrap_or("/").to_string();
        let rel = url.trim_start_matches('/');
        let rel = if rel.is_empty() { "index.html" } else { rel };
        let path = dir.join(rel);
        // No escaping the served folder.
        let ok = !rel.split('/').any(|p| p == "..") && path.is_file();
        let header = |k: &str, v: &str| {
            tiny_http::Header::from_bytes(k.as_bytes(), v.as_bytes()).expect("valid header")
        };
        let resp = if ok {
            let body = std::fs::read(&path).unwrap_or_default();
            tiny_http::Response::from_data(body).with_header(header("Content-Type", mime(&path)))
        } else {
            tiny_http::Response::from_string("not found").with_status_code(404)
        };
        let resp = resp
            .with_header(header("Cross-Origin-Opener-Policy", "same-origin"))
            .with_header(header("Cross-Origin-Embedder-Policy", "require-corp"))
            .with_header(header("Cache-Control", "no-cache"))
            // One request per connection: with keep-alive, a connection left half-used by a
            // page that navigated away (or a worker terminated mid-fetch) sometimes held up a
            // later page's module imports until the browser gave up (seen in the end-to-end
            // tests, about one run in four). Fresh connections cost nothing on loopback.
            .with_header(header("Connection", "close"));
        // Each response on its own thread: a client that stops reading half-way (a page
        // that navigated away, a worker terminated mid-fetch) must not stall the others.
        std::thread::spawn(move || {
            let _ = req.respond(resp);
        });
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let cmd = args.first().cloned().unwrap_or_default();
    let port = args
        .iter()
        .position(|a| a == "--port")
        .and_then(|i| args.get(i + 1))
        .cloned()
        .unwrap_or_else(|| "8080".into());
    match cmd.as_str() {
        "test" => test(),
        "wasm-test-runner" => {
            // cargo calls `xtask wasm-test-runner <file.wasm> [args]`.
            let mut a: Vec<std::ffi::OsString> = vec!["wasm-bindgen-test-runner".into()];
            a.extend(std::env::args_os().skip(2));
            if let Err(e) = wasm_bindgen_cli::wasm_bindgen_test_runner::run_cli_with_args(a) {
                eprintln!("wasm-bindgen-test-runner: {e:#}");
                exit(1);
            }
        }
        "bench" => bench(),
        "web" => {
            build_web("wasm-release");
        }
        "serve" => {
            // `--no-build` serves what www/pkg holds (the end-to-end tests use it).
            if !args.iter().any(|a| a == "--no-build") {
                build_web("wasm-release");
            }
            serve_dir(&root().join("www"), &format!("127.0.0.1:{port}"));
        }
        _ => {
            eprintln!("usage: cargo xtask <serve [--port N] | test | bench | web>");
            exit(2);
        }
    }
}
