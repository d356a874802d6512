//! The wasm build in Node: the same runs, errors as `{ field, message }`, no panics.
#![cfg(target_arch = "wasm32")]

use control_playground::web::{catalog, run_to_end, validate, WebRun};
use serde::Serialize;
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

#[wasm_bindgen_test]
fn runs_and_matches_the_library() {
    let json = run_to_end(cfg(
        "triple-pendulum",
        "lqr",
        "regulate",
        vec![("sim.duration", "1")],
    ))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["t"].as_array().unwrap().len(), 1001);
    // The JSON carries the exact numbers the library computed (shortest round-trip form).
    let native = control_playground::report::run(
        control_playground::config::RunConfig::new("triple-pendulum", "lqr", "regulate")
            .with("sim.duration", "1"),
    )
    .unwrap();
    assert_eq!(
        v["metrics"]["outputs"][2]["ise"].as_f64().unwrap(),
        native.metrics.outputs[2].ise
    );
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
    let jobs = js_sys::Array::from(&experiment_jobs("paper5-pi-vs-ctc", set).unwrap());
    assert_eq!(jobs.length(), 3);
    let bad = serde_wasm_bindgen::to_value(&vec![("controller.q", "1")]).unwrap();
    let e = experiment_jobs("paper5-pi-vs-ctc", bad).err().unwrap();
    assert_eq!(field(&e), "controller.q");
    assert!(js_field(&e, "message")
        .as_string()
        .unwrap()
        .contains("variant '"));
    assert_eq!(
        field(&experiment_jobs("nope", JsValue::NULL).err().unwrap()),
        "experiment"
    );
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
