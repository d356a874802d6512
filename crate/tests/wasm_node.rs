//! The wasm build in Node: the same runs, errors as `{ field, message }`, no panics.
#![cfg(target_arch = "wasm32")]

use control_playground::web::{catalog, robot_picture, run_to_end, validate, WebRun};
use serde::Serialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

#[derive(Serialize)]
struct Cfg<'a> {
    plant: &'a str,
    controller: &'a str,
    scenario: &'a str,
    set: Vec<(&'a str, &'a str)>,
}

fn cfg(p: &str, c: &str, s: &str, set: Vec<(&str, &str)>) -> JsValue {
    serde_wasm_bindgen::to_value(&Cfg {
        plant: p,
        controller: c,
        scenario: s,
        set,
    })
    .unwrap()
}

fn field(e: &JsValue) -> String {
    js_sys::Reflect::get(e, &"field".into())
        .unwrap()
        .as_string()
        .unwrap()
}

/// Every number of a run but the wall-clock solve times (which differ between any two runs).
fn without_solve_times(v: serde_json::Value) -> serde_json::Value {
    control_playground::report::without_wall_clock(v)
}

#[wasm_bindgen_test]
fn runs_and_matches_the_native_build_bit_for_bit() {
    // The native CLI's output for this run, written by crate/tests/native/cli.rs
    // (`native_reference_run_for_the_wasm_comparison`), which `cargo xtask test` runs first.
    let path = concat!(
        env!("CARGO_TARGET_TMPDIR"),
        "/../../tmp/native-pendulum-lqr.json"
    );
    let native = read_file_sync(path, "utf8").unwrap_or_else(|_| {
        panic!("{path} is missing: run the native tests first (cargo xtask test does)")
    });
    let json = run_to_end(cfg(
        "triple-pendulum",
        "lqr",
        "regulate",
        vec![("sim.duration", "1"), ("sim.noise", "0.0005")],
    ))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["t"].as_array().unwrap().len(), 1001);
    let n: serde_json::Value = serde_json::from_str(&native).unwrap();
    // Shortest round-trip decimal on both sides: equal JSON is equal bits. Noise is seeded,
    // so the comparison also covers the RNG.
    let (v, n) = (without_solve_times(v), without_solve_times(n));
    for k in ["state", "input", "command", "output", "metrics", "params"] {
        assert!(v[k] == n[k], "wasm and native differ in `{k}`");
    }
    assert_eq!(v, n);
}

#[wasm_bindgen_test]
fn bad_input_is_an_error_naming_the_field() {
    for (set, want) in [
        (vec![("plant.i1", "NaN")], "plant.i1"),
        (vec![("sim.duration", "-1")], "sim.duration"),
        (vec![("nonsense", "1")], "nonsense"),
    ] {
        let e = validate(cfg("triple-pendulum", "lqr", "regulate", set));
        assert!(!e.is_null());
        assert_eq!(field(&e), want);
    }
    let e = WebRun::new(cfg("robot", "lqr", "regulate", vec![]))
        .err()
        .unwrap();
    assert_eq!(field(&e), "plant");
    let e = WebRun::new(JsValue::from_str("not a config"))
        .err()
        .unwrap();
    assert_eq!(field(&e), "config");
    assert!(validate(cfg("scara", "ctc-pd", "line", vec![])).is_null());
}

#[wasm_bindgen_test]
fn catalog_lists_every_plant() {
    let c = catalog().unwrap();
    let plants = js_sys::Reflect::get(&c, &"plants".into()).unwrap();
    assert_eq!(js_sys::Array::from(&plants).length(), 6);
}

/// The Start-here cards' pictures: every plant of the catalogue has one, with a state of its
/// own size, and the lengths of the plants that have them are the catalogue's defaults.
#[wasm_bindgen_test]
fn every_plant_has_a_picture_with_its_own_lengths() {
    let c: serde_json::Value = serde_wasm_bindgen::from_value(catalog().unwrap()).unwrap();
    for p in c["plants"].as_array().unwrap() {
        let id = p["id"].as_str().unwrap();
        let pic: serde_json::Value =
            serde_wasm_bindgen::from_value(robot_picture(id).unwrap()).unwrap();
        let state = pic["state"].as_array().unwrap();
        assert_eq!(state.len(), p["states"].as_array().unwrap().len(), "{id}");
        assert!(
            state.iter().all(|v| v.as_f64().unwrap().is_finite()),
            "{id}"
        );
        let lengths: Vec<f64> = pic["meta"]["link_lengths"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(lengths.iter().all(|&l| l > 0.0), "{id}: {lengths:?}");
        let default = |k: &str| {
            p["params"]
                .as_array()
                .unwrap()
                .iter()
                .find(|s| s["key"] == k)
                .unwrap()["default"]
                .as_f64()
                .unwrap()
        };
        match id {
            "scara" => assert_eq!(lengths, [default("l1"), default("l2")]),
            "triple-pendulum" => {
                assert_eq!(lengths, [default("l1"), default("l2"), 2.0 * default("h3")])
            }
            _ => {}
        }
    }
    assert_eq!(field(&robot_picture("robot").err().unwrap()), "plant");
}

#[wasm_bindgen_test]
fn diverging_run_reports_and_instance_stays_usable() {
    let mut r = WebRun::new(cfg("triple-pendulum", "pid", "regulate", vec![])).unwrap();
    while r.advance(500) {}
    let s = r.finish().unwrap();
    let st = js_sys::Reflect::get(&s, &"status".into()).unwrap();
    assert_eq!(
        js_sys::Reflect::get(&st, &"diverged".into()).unwrap(),
        JsValue::TRUE
    );
    // The module keeps working after a diverged run.
    let mut r = WebRun::new(cfg(
        "soft-joint",
        "pid",
        "step",
        vec![("sim.duration", "0.5")],
    ))
    .unwrap();
    while r.advance(100) {}
    assert!(r.finish().is_ok());
}

fn js_field(v: &JsValue, k: &str) -> JsValue {
    js_sys::Reflect::get(v, &k.into()).unwrap()
}

#[wasm_bindgen_test]
fn experiments_and_tuning_cross_the_boundary_with_named_errors() {
    use control_playground::web::experiments::{experiment_jobs, experiments};
    use control_playground::web::tuning::{evaluate, WebTuner};
    let list = js_sys::Array::from(&experiments().unwrap());
    assert!(list.length() >= 2);
    // Jobs of a real experiment; an override a variant lacks names the variant.
    let set = serde_wasm_bindgen::to_value(&vec![("sim.duration", "1")]).unwrap();
    let jobs =
        js_sys::Array::from(&experiment_jobs("paper5-pi-vs-ctc", set, JsValue::NULL).unwrap());
    assert_eq!(jobs.length(), 3);
    let bad = serde_wasm_bindgen::to_value(&vec![("controller.q", "1")]).unwrap();
    let e = experiment_jobs("paper5-pi-vs-ctc", bad, JsValue::NULL)
        .err()
        .unwrap();
    assert_eq!(field(&e), "controller.q");
    assert!(js_field(&e, "message")
        .as_string()
        .unwrap()
        .contains("variant '"));
    assert_eq!(
        field(
            &experiment_jobs("nope", JsValue::NULL, JsValue::NULL)
                .err()
                .unwrap()
        ),
        "experiment"
    );
    // paper2-pso searches first: its request builds a WebTuner whose first batch is Table 2's
    // 10 agents; its optimum goes only to the tuned variant's job.
    use control_playground::web::experiments::experiment_tuning;
    assert_eq!(
        js_sys::Array::from(&experiment_tuning("paper5-pi-vs-ctc", JsValue::NULL).unwrap())
            .length(),
        0
    );
    let reqs = js_sys::Array::from(&experiment_tuning("paper2-pso", JsValue::NULL).unwrap());
    assert_eq!(reqs.length(), 1);
    let mut t = WebTuner::new(reqs.get(0)).unwrap();
    assert_eq!(js_sys::Array::from(&t.ask().unwrap()).length(), 10);
    // paper4-tuning's two searches: Nelder–Mead's first simplex (4 vertices for W), with its
    // 20 % initial step carried across; a malformed optimum list is a named error.
    let reqs = js_sys::Array::from(&experiment_tuning("paper4-tuning", JsValue::NULL).unwrap());
    assert_eq!(reqs.length(), 2);
    assert_eq!(js_field(&reqs.get(1), "initial_step").as_f64(), Some(0.2));
    let mut t4 = WebTuner::new(reqs.get(1)).unwrap();
    assert_eq!(js_sys::Array::from(&t4.ask().unwrap()).length(), 4);
    let flat = serde_wasm_bindgen::to_value(&vec![("controller.q", "1")]).unwrap();
    assert_eq!(
        field(
            &experiment_jobs("paper4-tuning", JsValue::NULL, flat)
                .err()
                .unwrap()
        ),
        "tuned"
    );
    let tuned = serde_wasm_bindgen::to_value(&vec![vec![("controller.eta", "150,300")]]).unwrap();
    let jobs = js_sys::Array::from(&experiment_jobs("paper2-pso", JsValue::NULL, tuned).unwrap());
    let set_of = |i: u32| {
        let cfg = js_field(&jobs.get(i), "config");
        format!("{:?}", js_field(&cfg, "set"))
    };
    assert!(set_of(1).contains("150,300") && !set_of(0).contains("150,300"));
    // A tuner: a bad range names the parameter, a malformed request says so, nothing panics.
    #[derive(Serialize)]
    struct Req<'a> {
        plant: &'a str,
        controller: &'a str,
        scenario: &'a str,
        set: Vec<(&'a str, &'a str)>,
        method: &'a str,
        params: Vec<&'a str>,
        objective: &'a str,
        iterations: usize,
        agents: usize,
    }
    let req = |params: Vec<&'static str>, method: &'static str| {
        serde_wasm_bindgen::to_value(&Req {
            plant: "soft-joint",
            controller: "pid",
            scenario: "step",
            set: vec![("sim.duration", "1")],
            method,
            params,
            objective: "ise",
            iterations: 2,
            agents: 3,
        })
        .unwrap()
    };
    assert_eq!(
        field(
            &WebTuner::new(req(vec!["controller.kp=5:1"], "pso"))
                .err()
                .unwrap()
        ),
        "controller.kp"
    );
    assert_eq!(
        field(
            &WebTuner::new(req(vec!["controller.kp=1:5"], "genetic"))
                .err()
                .unwrap()
        ),
        "tune.method"
    );
    assert_eq!(
        field(&WebTuner::new(JsValue::from_str("x")).err().unwrap()),
        "tune"
    );
    // A whole small tuning run through the bindings, evaluated here.
    let mut t = WebTuner::new(req(vec!["controller.kp=1:40:log"], "pso")).unwrap();
    let mut n = 0;
    loop {
        let c = t.ask().unwrap();
        if c.is_null() {
            break;
        }
        let evals: js_sys::Array = js_sys::Array::from(&c)
            .iter()
            .map(|cfg| evaluate(cfg, "ise").unwrap())
            .collect();
        n += evals.length();
        t.tell(evals.into()).unwrap();
    }
    assert_eq!(n, 9);
    let rep = t.report().unwrap();
    assert_eq!(js_field(&rep, "evaluations").as_f64(), Some(9.0));
    // A candidate whose run cannot be built is a finite penalty, not an exception.
    let e = evaluate(
        cfg("soft-joint", "pid", "step", vec![("plant.inertia", "-1")]),
        "ise",
    )
    .unwrap();
    assert_eq!(js_field(&e, "cost").as_f64(), Some(3e9));
    assert!(js_field(&e, "penalty")
        .as_string()
        .unwrap()
        .contains("plant.inertia"));
}

#[wasm_bindgen(module = "fs")]
extern "C" {
    /// Node's `fs.writeFileSync`: the fuzz figures go where `cargo xtask test` reads them.
    #[wasm_bindgen(js_name = writeFileSync, catch)]
    fn write_file_sync(path: &str, data: &str) -> Result<(), JsValue>;
    #[wasm_bindgen(js_name = readFileSync, catch)]
    fn read_file_sync(path: &str, encoding: &str) -> Result<String, JsValue>;
}

/// Cases of the shared generator ([`control_playground::fuzz`]) that cross the wasm
/// boundary: every one through `validate` (what the page's URL parser calls), a sample of
/// the accepted and cheap ones through `run_to_end`.
const WASM_CASES: usize = 3100;
/// One accepted case in this many is also run to its end in wasm.
const RUN_EVERY: usize = 8;

#[wasm_bindgen_test]
fn generated_configurations_cross_the_boundary_without_panic_or_unnamed_errors() {
    use control_playground::fuzz;
    // Another seed than the native suites: together they cover more of the surface.
    let cases = fuzz::cases(20261217, WASM_CASES);
    let (mut rejected, mut accepted, mut ran, mut diverged) = (0usize, 0usize, 0usize, 0usize);
    let mut failures = Vec::new();
    // Per-case wall time (validate, and the run when there is one): a case cannot be
    // interrupted in wasm, so the slowest are reported by name before a creeping cost becomes
    // a hang that blocks the suite.
    let mut slowest: Vec<(f64, String)> = Vec::new();
    for case in &cases {
        let t0 = js_sys::Date::now();
        let mut one = || {
            let js = serde_wasm_bindgen::to_value(&case.config).unwrap();
            let e = validate(js.clone());
            if !e.is_null() {
                rejected += 1;
                let f = field(&e);
                let m = js_field(&e, "message").as_string().unwrap_or_default();
                if !case.names_its_field(&f) || m.trim().is_empty() || m.contains('\n') {
                    failures.push(format!("case {}: {f}: {m} ({})", case.index, case.mutation));
                }
                return;
            }
            accepted += 1;
            if accepted % RUN_EVERY != 0 || !case.fits_budget() {
                return;
            }
            let json = match run_to_end(js) {
                Ok(j) => j,
                Err(e) => {
                    failures.push(format!(
                        "case {}: validated but run_to_end failed: {}",
                        case.index,
                        field(&e)
                    ));
                    return;
                }
            };
            ran += 1;
            let v: serde_json::Value = serde_json::from_str(&json).unwrap();
            let div = v["status"]["diverged"] == serde_json::json!(true);
            diverged += div as usize;
            // Nulls are how JSON writes NaN/inf; a finished (not diverged) run has none in its
            // trajectory or metrics (`mean_step`/`tip` are optional by design).
            let text = json
                .replace("\"mean_step\":null", "")
                .replace("\"tip\":null", "");
            if !div && text.contains("null") {
                failures.push(format!(
                    "case {}: null in a run that did not diverge",
                    case.index
                ));
            }
        };
        one();
        let ms = js_sys::Date::now() - t0;
        if slowest.len() < 5 || ms > slowest[4].0 {
            slowest.push((ms, format!("{} {:?}", case.index, case.config)));
            slowest.sort_by(|a, b| b.0.total_cmp(&a.0));
            slowest.truncate(5);
        }
    }
    // Requests that are not configurations at all: the page's own worker messages malformed.
    for (i, bad) in [
        JsValue::NULL,
        JsValue::UNDEFINED,
        JsValue::from_f64(f64::NAN),
        JsValue::from_str(&"x".repeat(5000)),
        js_sys::Array::new().into(),
        js_sys::Object::new().into(),
    ]
    .into_iter()
    .enumerate()
    {
        let e = validate(bad);
        if e.is_null() || field(&e) != "config" {
            failures.push(format!("malformed request {i} accepted or misnamed"));
        }
        rejected += 1;
    }
    let figures = serde_json::json!({
        "suite": "wasm", "cases": cases.len() + 6, "rejected": rejected, "accepted": accepted,
        // No panic count: a panic in wasm traps and fails this test before it gets here, so
        // a count could only ever be a written-in 0.
        "ran": ran, "diverged": diverged, "panics_abort": true, "failures": failures.len(),
        "slowest_case_ms": slowest.first().map_or(0.0, |s| s.0), "slowest": slowest,
    });
    write_file_sync(
        concat!(env!("CARGO_TARGET_TMPDIR"), "/fuzz-wasm.json"),
        &figures.to_string(),
    )
    .expect("the figures are written");
    assert!(
        failures.is_empty(),
        "{} failures, first: {:?}",
        failures.len(),
        &failures[..failures.len().min(10)]
    );
}

/// sRGB channel to linear light.
fn linear(v: u8) -> f64 {
    let v = v as f64 / 255.0;
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// WCAG 2 contrast of `#rrggbb` against white.
fn contrast_on_white(rgb: [u8; 3]) -> f64 {
    let l = 0.2126 * linear(rgb[0]) + 0.7152 * linear(rgb[1]) + 0.0722 * linear(rgb[2]);
    1.05 / (l + 0.05)
}

/// CIE76 ΔE between two colours (CIELAB, D65).
fn delta_e(a: [u8; 3], b: [u8; 3]) -> f64 {
    let lab = |c: [u8; 3]| {
        let (r, g, b) = (linear(c[0]), linear(c[1]), linear(c[2]));
        let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
        let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
        let f = |t: f64| {
            if t > 0.008856 {
                t.cbrt()
            } else {
                7.787 * t + 16.0 / 116.0
            }
        };
        [
            116.0 * f(y) - 16.0,
            500.0 * (f(x) - f(y)),
            200.0 * (f(y) - f(z)),
        ]
    };
    let (a, b) = (lab(a), lab(b));
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn rgb(hex: &str) -> [u8; 3] {
    let h = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).unwrap();
    [h(1), h(3), h(5)]
}

/// Every colour a chart draws data in — each run's colour and its darker shades for later
/// joints (the references are drawn opaque in those), the muted references, pause marks,
/// limit lines and the sweep heatmap's marks — is at least 3:1 on white (WCAG 2.1 1.4.11).
/// The lighter shades and the 70 % references drawn before fail it (the green's second joint
/// was 2.1:1, its reference 2.3:1).
#[wasm_bindgen_test]
fn every_mark_colour_is_at_least_3_to_1_on_white() {
    let marks: Vec<(String, String)> =
        serde_wasm_bindgen::from_value(control_playground::web::charts::mark_colours().unwrap())
            .unwrap();
    assert!(marks.len() >= 16 * 4 + 5, "{} marks", marks.len());
    for (what, hex) in &marks {
        let k = contrast_on_white(rgb(hex));
        assert!(k >= 3.0, "{what} {hex}: {k:.2}:1 on white");
    }
    // The old lighter shade of the green (38 % of the way to white), for comparison.
    assert!(contrast_on_white([124, 196, 124]) < 3.0);
    // Shades of one run stay apart from each other.
    let green: Vec<[u8; 3]> = marks
        .iter()
        .filter(|(w, _)| w.starts_with("run colour 2,"))
        .map(|(_, h)| rgb(h))
        .collect();
    assert_eq!(green.len(), 4);
    assert!(delta_e(green[0], green[1]) >= 10.0, "{green:?}");
}

/// The charts' palette: sixteen colours (paper 2's twelve variants and more each get one),
/// each at least 3:1 on white (WCAG's minimum for graphics) and at least 25 apart in CIELAB
/// from every other, from the pause marks' magenta and from the axes' black.
#[wasm_bindgen_test]
fn palette_has_sixteen_colours_each_3_to_1_on_white_and_apart() {
    // The formulas against known values: black on white 21:1; Tableau's orange (the old
    // palette's) under 3:1.
    assert!((contrast_on_white([0, 0, 0]) - 21.0).abs() < 1e-9);
    assert!(contrast_on_white(rgb("#ff7f0e")) < 3.0);
    assert!(delta_e([0, 0, 0], [255, 255, 255]) > 99.9);
    let p: Vec<[u8; 3]> = control_playground::web::charts::palette()
        .iter()
        .map(|h| rgb(h))
        .collect();
    assert!(p.len() >= 16, "{} colours", p.len());
    for (i, &c) in p.iter().enumerate() {
        let k = contrast_on_white(c);
        assert!(k >= 3.0, "colour {i} {c:?}: {k:.2}:1 on white");
        assert!(
            delta_e(c, [190, 0, 190]) >= 25.0,
            "colour {i} {c:?} is close to the pause marks"
        );
        assert!(
            delta_e(c, [0, 0, 0]) >= 25.0,
            "colour {i} {c:?} is close to the axes' black"
        );
        for (j, &d) in p.iter().enumerate().skip(i + 1) {
            let de = delta_e(c, d);
            assert!(de >= 25.0, "colours {i} {c:?} and {j} {d:?}: ΔE {de:.1}");
        }
    }
}
