//! Build, test and benchmark automation: `cargo xtask <command>`.
//!
//! - `test`  — everything CI runs: installs the wasm target (and Chromium) if missing, runs the
//!   native test suite, the wasm tests in Node, Chromium and a worker, the browser end-to-end
//!   tests against the release wasm module, builds the benchmarks; prints the total and the
//!   time of each step.
//! - `bench` — runs the benchmarks: real-time factors, kernel times, the MPC QP solvers, the
//!   tuning throughput natively (1 and 2 threads) and in the page (1 and 2 workers).
//! - `web`   — builds the release wasm module and its JS bindings into `www/pkg`.
//! - `serve` — `web`, then serves `www/` on http://127.0.0.1:8080 (cross-origin isolated).
//! - `docs [--check]` — writes each paper's claims (`claims --paper N --format markdown`)
//!   into docs/paperN.md between its markers; `--check` only compares.
//! - `digests [--write FILE | --check FILE]` — the SHA-256 of every experiment's and every
//!   default run's JSON (see `digests.rs`): a restructuring must leave them unchanged.

mod digests;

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
    // A checkout that has never built (CI's clean clone) has no incremental cache to reuse,
    // and writing one costs: the library builds in 24.0 s without, 32.6 s with (test profile,
    // this 2-core machine). Decided once, before the first build, and kept for every build of
    // this run (mixing the two rebuilt the library for the benchmarks: 78 s). A checkout
    // that has built keeps its incremental builds; an explicit CARGO_INCREMENTAL wins.
    static FRESH: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let fresh = *FRESH.get_or_init(|| !root().join("target/debug").exists());
    if fresh && std::env::var_os("CARGO_INCREMENTAL").is_none() {
        c.env("CARGO_INCREMENTAL", "0");
    }
    c
}

/// Wall-clock time of every step run so far, printed as one table at the end of `test`
/// (so that a slow CI run says which step was slow).
static STEPS: std::sync::Mutex<Vec<(String, f64)>> = std::sync::Mutex::new(Vec::new());

fn step_label(c: &Command) -> String {
    let prog = Path::new(c.get_program())
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let args: Vec<String> = c
        .get_args()
        .map(|a| a.to_string_lossy().into_owned())
        .filter(|a| !a.contains('/'))
        .collect();
    format!("{prog} {}", args.join(" "))
}

fn record_step(c: &Command, t0: std::time::Instant) {
    let secs = t0.elapsed().as_secs_f64();
    eprintln!("xtask: step took {secs:.1} s");
    STEPS.lock().unwrap().push((step_label(c), secs));
}

fn print_steps() {
    let steps = STEPS.lock().unwrap();
    let total: f64 = steps.iter().map(|s| s.1).sum();
    eprintln!("xtask: time per step");
    for (label, secs) in steps.iter() {
        eprintln!("xtask: {secs:>7.1} s  {label}");
    }
    eprintln!("xtask: {total:>7.1} s  in all");
}

const FUZZ_FIGURES: [&str; 3] = [
    "target/tmp/fuzz-library.json",
    "target/tmp/fuzz-cli.json",
    "target/wasm32-unknown-unknown/tmp/fuzz-wasm.json",
];

/// The robustness suites' figures (crate/tests/native/fuzz.rs, crate/tests/wasm_node.rs write
/// them), one line each and their total, so a CI log shows how much was tried.
fn print_fuzz() {
    let mut total = 0;
    for f in FUZZ_FIGURES {
        let Some(v) = std::fs::read_to_string(root().join(f))
            .ok()
            .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
        else {
            eprintln!("xtask: fuzz: {f} missing (its suite did not run)");
            continue;
        };
        let n = |k: &str| v[k].as_u64().unwrap_or(0);
        total += n("cases");
        // The slowest case by name: a creeping cost shows here before it is a hang.
        let slowest = v["slowest"][0]
            .as_array()
            .and_then(|s| Some((s.first()?.as_f64()?, s.get(1)?.as_str()?)))
            .map(|(ms, what)| {
                let case: String = what.chars().take(110).collect();
                format!("; slowest {ms:.0} ms: case {case}")
            })
            .unwrap_or_default();
        // The wasm suite cannot count panics: one traps and fails it.
        let panics = if v["panics_abort"] == true {
            "a panic fails the suite".to_string()
        } else {
            format!("{} panics", n("panics"))
        };
        eprintln!(
            "xtask: fuzz {:<8} {:>5} cases: {} rejected, {} ran ({} diverged), {panics}, {} hangs, {} failures{slowest}",
            v["suite"].as_str().unwrap_or("?"),
            n("cases"),
            n("rejected"),
            n("ran"),
            n("diverged"),
            n("hangs"),
            v["failures"].as_array().map_or(n("failures"), |a| a.len() as u64),
        );
    }
    eprintln!("xtask: fuzz in all {total} cases");
}

/// Run a command, echoing it; exit with its status on failure.
fn run(mut c: Command) {
    eprintln!("xtask: {:?}", c);
    let t0 = std::time::Instant::now();
    let status = c.status();
    record_step(&c, t0);
    match status {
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
    let t0 = std::time::Instant::now();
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
    record_step(&c, t0);
    if !status.success() {
        print_steps();
        print_fuzz();
        println!("tests: {passed} passed, {failed} failed");
        exit(status.code().unwrap_or(1));
    }
    (passed, failed)
}

/// Chromium and ChromeDriver for the browser tests and, for the benchmarks, cmake, which
/// osqp-sys runs to build OSQP's C sources for the QP benchmark (`crate/qp-bench`):
/// whichever of the Debian packages is missing, in one apt-get run.
fn ensure_tools(for_bench: bool) {
    let cmake = [("/usr/bin/cmake", "cmake")];
    let missing: Vec<&str> = [
        ("/usr/bin/chromium", "chromium"),
        ("/usr/bin/chromedriver", "chromium-driver"),
    ]
    .into_iter()
    .chain(cmake.into_iter().filter(|_| for_bench))
    .filter(|(path, _)| !Path::new(path).exists())
    .map(|(_, package)| package)
    .collect();
    if !missing.is_empty() {
        apt_install(&missing);
    }
}

fn apt_install(packages: &[&str]) {
    eprintln!(
        "xtask: installing {} (Debian packages)",
        packages.join(", ")
    );
    let mut c = Command::new("apt-get");
    c.arg("update").arg("-qq");
    run(c);
    let mut c = Command::new("apt-get");
    c.args(["install", "-y", "-qq"])
        .args(packages)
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
    // The page's pure modules' unit tests (tests/unit, no browser) run in the same node
    // test run, so that one summary counts both.
    let mut units: Vec<String> = std::fs::read_dir(tests.join("unit"))
        .map(|d| {
            d.filter_map(|e| e.ok()?.file_name().into_string().ok())
                .filter(|n| n.ends_with(".test.mjs"))
                .map(|n| format!("unit/{n}"))
                .collect()
        })
        .unwrap_or_default();
    units.sort();
    let mut c = Command::new("node");
    c.args(["--test", "--test-reporter=spec", "e2e.test.mjs"])
        .args(&units)
        .current_dir(&tests)
        .env("CP_CLI", cli)
        .env("CP_XTASK", std::env::current_exe().expect("xtask path"))
        .env("CP_WWW", root().join("www"))
        .env("CP_DOCS", root().join("docs"))
        .env("TMPDIR", scratch_tmp());
    eprintln!("xtask: {:?}", c);
    let t0 = std::time::Instant::now();
    let out = c.output().unwrap_or_else(|e| {
        eprintln!("xtask: could not start node: {e}");
        exit(1)
    });
    record_step(&c, t0);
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
        print_steps();
        print_fuzz();
        println!("tests: {passed} passed, {} failed", failed.max(1));
        exit(1);
    }
    (passed, failed)
}

fn test() {
    // No figures from an earlier run may stand in for a suite that does not run now.
    for f in FUZZ_FIGURES {
        let _ = std::fs::remove_file(root().join(f));
    }
    ensure_wasm_target();
    ensure_tools(false);
    let mut c = cargo();
    // xtask itself has no tests; building it again in the test profile (with the whole
    // wasm-bindgen test runner under it) cost minutes on a clean clone. The QP benchmark has
    // none either, and `cargo xtask bench` builds it (here it cost 55 s on a clean clone:
    // OSQP's C, and the shared dependencies again under its feature set).
    c.args([
        "test",
        "--workspace",
        "--exclude",
        "xtask",
        "--exclude",
        "qp-bench",
    ]);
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
    // The CLI the end-to-end tests compare the page with is the one `cargo test` built
    // (profile `test`, target/debug): floating point does not depend on the optimisation
    // level, and a separate release build cost a minute on a clean clone.
    let (p, f) = run_e2e(&root().join("target/debug/control-playground"));
    passed += p;
    failed += f;
    // The benchmarks must compile; built in the `test` profile they reuse the library that
    // `cargo test` compiled (a `cargo bench --no-run` recompiled everything in release).
    let mut c = cargo();
    c.args([
        "build",
        "-p",
        "control-playground",
        "--profile",
        "test",
        "--benches",
    ]);
    run(c);
    print_steps();
    print_fuzz();
    // One closing line over every suite, so CI reads the total rather than the last binary's.
    println!("tests: {passed} passed, {failed} failed");
}

fn bench() {
    let mut c = cargo();
    c.args(["bench", "-p", "control-playground"]);
    run(c);
    // Paper 4's QP beside Clarabel and OSQP: a workspace member of its own, so that OSQP's C
    // is built here only.
    ensure_tools(true);
    let mut c = cargo();
    c.args(["run", "--release", "-p", "qp-bench"]);
    run(c);
    // The same MPC figures in wasm: the release module in Node.
    build_web("wasm-release");
    let mut c = Command::new("node");
    c.current_dir(root()).arg("tests/bench_wasm_mpc.mjs");
    run(c);
    // Headless Chromium against the project's server (chromium was ensured above).
    let tests = root().join("tests");
    let mut c = Command::new("npm");
    c.args(["ci", "--no-audit", "--no-fund"])
        .current_dir(&tests);
    run(c);
    // Tuning throughput with 1 and 2 workers, paper 1's strategies and paper 4's QP as the
    // page times them; then the coarse clock's solve-time estimates (page not cross-origin
    // isolated) against the isolated page's, every plant × controller; an hour at 1 kHz in
    // the page and its 1.25 GB download.
    for script in [
        "bench_tune_page.mjs",
        "bench_clock_page.mjs",
        "bench_long_run.mjs",
    ] {
        let mut c = Command::new("node");
        c.arg(script)
            .current_dir(&tests)
            .env("CP_XTASK", std::env::current_exe().expect("xtask path"))
            .env("TMPDIR", scratch_tmp());
        run(c);
    }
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
        // No name section: function names are a tenth of the module, and a panic's message
        // and location reach the console without them.
        b.omit_default_module_path(false)
            .remove_name_section(true)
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
///
/// A deliberately small HTTP/1.1 server on `std::net`: one thread per connection, one request
/// per connection (`Connection: close`), every socket read and write bounded by a timeout.
/// A server that cannot be held up by one socket (a speculative preconnect that never sends, a worker
/// terminated mid-fetch) and that drains the request before closing (closing with unread
/// bytes sends a reset, which may discard the response in flight) leaves nothing to stall.
///
/// `isolated = false` (`serve --no-isolation`) leaves the two headers out: the page then runs
/// as it does embedded in a course page's iframe, with the browser's coarse clock
/// (`tests/bench_clock_page.mjs` compares its solve-time estimates with the isolated page's).
pub fn serve_dir(dir: &Path, addr: &str, isolated: bool) {
    let listener = std::net::TcpListener::bind(addr).unwrap_or_else(|e| {
        eprintln!("xtask: cannot listen on {addr}: {e}");
        exit(1)
    });
    println!("Control Playground: http://{addr}/");
    // CP_SERVE_LOG=1: one line per request on stderr (the end-to-end tests print it when a
    // page does not load).
    let log = std::env::var_os("CP_SERVE_LOG").is_some();
    let t0 = std::time::Instant::now();
    let dir = dir.to_path_buf();
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        let dir = dir.clone();
        std::thread::spawn(move || {
            if let Err(e) = serve_connection(stream, &dir, log, t0, isolated) {
                if log {
                    eprintln!(
                        "serve {:>9.3} s connection error: {e}",
                        t0.elapsed().as_secs_f64()
                    );
                }
            }
        });
    }
}

/// The longest request head served (the request line holds the page's link).
const MAX_HEAD: usize = 1024 * 1024;

/// One request on one connection: read the head, answer, close.
fn serve_connection(
    mut stream: std::net::TcpStream,
    dir: &Path,
    log: bool,
    t0: std::time::Instant,
    isolated: bool,
) -> std::io::Result<()> {
    use std::io::{Read, Write};
    use std::time::Duration;
    stream.set_nodelay(true)?;
    stream.set_read_timeout(Some(Duration::from_secs(20)))?;
    stream.set_write_timeout(Some(Duration::from_secs(20)))?;
    let mut head = Vec::new();
    let mut buf = [0u8; 4096];
    while !head.windows(4).any(|w| w == b"\r\n\r\n") {
        let n = stream.read(&mut buf)?;
        if n == 0 {
            return Ok(()); // a preconnect closed without a request
        }
        head.extend_from_slice(&buf[..n]);
        // A link holds a whole configuration, tuning ranges included: room for 1 MiB (Chromium
        // takes URLs up to 2 MB); beyond, a 414 that says why instead of a dropped connection.
        if head.len() > MAX_HEAD {
            let body = format!("the link is over {} KiB: shorten it", MAX_HEAD / 1024);
            let answer = format!(
                "HTTP/1.1 414 URI Too Long\r\nContent-Type: text/plain\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
                body.len()
            );
            stream.write_all(answer.as_bytes())?;
            stream.shutdown(std::net::Shutdown::Write)?;
            stream.set_read_timeout(Some(Duration::from_secs(5)))?;
            while matches!(stream.read(&mut buf), Ok(n) if n > 0) {}
            return Ok(());
        }
    }
    let text = String::from_utf8_lossy(&head);
    let mut first = text.lines().next().unwrap_or("").split_whitespace();
    let (method, target) = (first.next().unwrap_or(""), first.next().unwrap_or("/"));
    if log {
        eprintln!(
            "serve {:>9.3} s {method} {target}",
            t0.elapsed().as_secs_f64()
        );
    }
    let url = target.split('?').next().unwrap_or("/");
    let rel = url.trim_start_matches('/');
    let rel = if rel.is_empty() { "index.html" } else { rel };
    let path = dir.join(rel);
    // No escaping the served folder.
    let ok = !rel.split('/').any(|p| p == "..") && path.is_file();
    let (status, ctype, body) = match (method, ok) {
        ("GET" | "HEAD", true) => ("200 OK", mime(&path), std::fs::read(&path)?),
        ("GET" | "HEAD", false) => ("404 Not Found", "text/plain", b"not found".to_vec()),
        _ => ("405 Method Not Allowed", "text/plain", b"GET only".to_vec()),
    };
    let isolation = if isolated {
        "Cross-Origin-Opener-Policy: same-origin\r\nCross-Origin-Embedder-Policy: require-corp\r\n"
    } else {
        ""
    };
    let header = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {ctype}\r\nContent-Length: {}\r\n{isolation}\
         Cache-Control: no-cache\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(header.as_bytes())?;
    if method != "HEAD" {
        stream.write_all(&body)?;
    }
    stream.flush()?;
    stream.shutdown(std::net::Shutdown::Write)?;
    // Drain until the client closes (bounded by the read timeout) so that the close is a FIN,
    // not a reset that could cut the response short.
    stream.set_read_timeout(Some(Duration::from_secs(5)))?;
    while matches!(stream.read(&mut buf), Ok(n) if n > 0) {}
    if log {
        eprintln!(
            "serve {:>9.3} s sent {} bytes for {target}",
            t0.elapsed().as_secs_f64(),
            body.len()
        );
    }
    Ok(())
}

/// The markers around a paper's generated claims in docs/paperN.md (the library's
/// `experiments::claims::DOCS_BEGIN` / `DOCS_END`, which the staleness test reads).
const DOCS_BEGIN: &str = "<!-- claims: generated by `cargo xtask docs` from `control-playground claims --paper N --format markdown`; do not edit -->";
const DOCS_END: &str = "<!-- end of generated claims -->";

/// The CLI, built with the release profile (the experiments' speed), and its path.
fn release_cli() -> PathBuf {
    let mut c = cargo();
    c.args([
        "build",
        "--release",
        "-p",
        "control-playground",
        "--bin",
        "control-playground",
    ]);
    run(c);
    root().join("target/release/control-playground")
}

/// `docs [--check]`: each paper's claims, from the release CLI, written between the markers
/// of docs/paperN.md; with `--check`, compared instead (exit 1 naming the stale files).
fn docs(check: bool) {
    let cli = release_cli();
    let mut stale = Vec::new();
    for n in 1..=5 {
        let path = root().join(format!("docs/paper{n}.md"));
        let doc = std::fs::read_to_string(&path).expect("read docs/paperN.md");
        let out = Command::new(&cli)
            .args(["claims", "--paper", &n.to_string(), "--format", "markdown"])
            .output()
            .expect("run the CLI");
        if !out.status.success() {
            eprintln!(
                "docs: claims --paper {n}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            exit(1);
        }
        let body = String::from_utf8_lossy(&out.stdout);
        // The end marker after the begin marker, as the staleness test reads them.
        let from = doc.find(DOCS_BEGIN).map(|b| b + DOCS_BEGIN.len());
        let Some((from, e)) = from.and_then(|f| doc[f..].find(DOCS_END).map(|e| (f, f + e))) else {
            eprintln!("docs: {} has no generated-claims markers", path.display());
            exit(1);
        };
        let new = format!("{}\n\n{}\n{}", &doc[..from], body.trim_end(), &doc[e..]);
        if new != doc {
            stale.push(path.display().to_string());
            if !check {
                std::fs::write(&path, new).expect("write docs/paperN.md");
            }
        }
    }
    if check && !stale.is_empty() {
        eprintln!(
            "docs: out of date (run `cargo xtask docs`): {}",
            stale.join(", ")
        );
        exit(1);
    }
    eprintln!(
        "docs: {}",
        if stale.is_empty() {
            "up to date".to_string()
        } else {
            format!("wrote {}", stale.join(", "))
        }
    );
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
        "digests" => {
            let text = digests::compute(&release_cli());
            let file = |flag: &str| {
                args.iter()
                    .position(|a| a == flag)
                    .and_then(|i| args.get(i + 1))
                    .map(PathBuf::from)
            };
            if let Some(f) = file("--write") {
                std::fs::write(&f, &text).expect("write the digests");
            } else if let Some(f) = file("--check") {
                let want = std::fs::read_to_string(&f).expect("read the digests");
                let differ: Vec<_> = want
                    .lines()
                    .zip(text.lines())
                    .filter(|(a, b)| a != b)
                    .collect();
                for (a, b) in &differ {
                    eprintln!("digests: was {a}\ndigests: now {b}");
                }
                if !differ.is_empty() || want.lines().count() != text.lines().count() {
                    eprintln!(
                        "digests: {} of {} differ",
                        differ.len(),
                        text.lines().count()
                    );
                    exit(1);
                }
                eprintln!("digests: all {} match", text.lines().count());
            } else {
                print!("{text}");
            }
        }
        // The generated tables of docs/ (today each paper's claims in docs/paperN.md; the
        // native test `docs_claims_are_current` fails when they are out of date).
        "docs" => docs(args.iter().any(|a| a == "--check")),
        "web" => {
            build_web("wasm-release");
        }
        // The documentation's screenshots (docs/screenshots/), each from a real run.
        "screenshots" => {
            ensure_tools(false);
            build_web("wasm-release");
            let tests = root().join("tests");
            let mut c = Command::new("npm");
            c.args(["ci", "--no-audit", "--no-fund"])
                .current_dir(&tests);
            run(c);
            let mut c = Command::new("node");
            c.arg("screenshots.mjs")
                .current_dir(&tests)
                .env("CP_XTASK", std::env::current_exe().expect("xtask path"))
                .env("CP_DOCS", root().join("docs"))
                .env("TMPDIR", scratch_tmp());
            run(c);
        }
        "serve" => {
            // `--no-build` serves what www/pkg holds (the end-to-end tests use it).
            if !args.iter().any(|a| a == "--no-build") {
                build_web("wasm-release");
            }
            let isolated = !args.iter().any(|a| a == "--no-isolation");
            serve_dir(&root().join("www"), &format!("127.0.0.1:{port}"), isolated);
        }
        _ => {
            eprintln!(
                "usage: cargo xtask <serve [--port N] [--no-build] [--no-isolation] | test | bench | web | screenshots | docs [--check] | digests [--write FILE | --check FILE]>"
            );
            exit(2);
        }
    }
}
