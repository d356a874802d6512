//! The worker side of the page: a WebRun stepped in slices inside a dedicated worker.
#![cfg(target_arch = "wasm32")]

use control_playground::web::WebRun;
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_dedicated_worker);

#[wasm_bindgen_test]
fn steps_in_slices_streams_batches_and_finishes() {
    let cfg = serde::Serialize::serialize(&serde_json::json!({
        "plant": "soft-joint", "controller": "pid", "scenario": "step", "set": [["sim.duration", "2"]]
    }), &serde_wasm_bindgen::Serializer::json_compatible())
    .unwrap();
    let mut r = WebRun::new(cfg).unwrap();
    let cost = r.calibrate(5.0);
    assert!(
        cost > 0.0 && cost.is_finite(),
        "calibrated fixed cost {cost}"
    );
    // Every sample streamed once, in order: the batches, joined, are the run's own record
    // (its JSON), state for state, and the same run in one go (run_to_end) gives it too.
    let field = |b: &JsValue, k: &str| js_sys::Reflect::get(b, &k.into()).unwrap();
    let floats = |v: JsValue| js_sys::Float64Array::from(v).to_vec();
    let (mut t, mut theta, mut batches) = (Vec::new(), Vec::new(), 0);
    let mut take = |r: &mut WebRun| {
        let b = r.take_batch().unwrap();
        t.extend(floats(field(&b, "t")));
        theta.extend(floats(js_sys::Array::from(&field(&b, "state")).get(0)));
        batches += 1;
    };
    while r.advance(50) {
        take(&mut r);
    }
    take(&mut r);
    let s = r.finish().unwrap();
    let st = js_sys::Reflect::get(&s, &"status".into()).unwrap();
    assert_eq!(
        js_sys::Reflect::get(&st, &"finished".into()).unwrap(),
        JsValue::TRUE
    );
    let rec: serde_json::Value = serde_json::from_str(&r.result_json()).unwrap();
    let col = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    // The JSON's state is one row per sample.
    let first = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|row| row[0].as_f64().unwrap())
            .collect()
    };
    assert!(
        batches > 3,
        "{batches} batches: the run was not streamed in slices"
    );
    assert_eq!(t, col(&rec["t"]));
    assert_eq!(theta, first(&rec["state"]));
    let whole: serde_json::Value = serde_json::from_str(
        &control_playground::web::run_to_end(
            serde::Serialize::serialize(
                &serde_json::json!({"plant": "soft-joint", "controller": "pid", "scenario": "step", "set": [["sim.duration", "2"]]}),
                &serde_wasm_bindgen::Serializer::json_compatible(),
            )
            .unwrap(),
        )
        .unwrap(),
    )
    .unwrap();
    assert_eq!(theta, first(&whole["state"]));
    // The CSV download is the same record: one line per sample, θ in its second column.
    let csv = r.result_csv();
    let csv_theta: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(csv_theta, theta);
}
