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
    let mut samples = 0;
    while r.advance(50) {
        let b = r.take_batch().unwrap();
        let t = js_sys::Reflect::get(&b, &"t".into()).unwrap();
        samples += js_sys::Array::from(&t).length();
    }
    let b = r.take_batch().unwrap();
    samples += js_sys::Array::from(&js_sys::Reflect::get(&b, &"t".into()).unwrap()).length();
    assert_eq!(samples, 601); // 2 s at 300 Hz, both ends
    let s = r.finish().unwrap();
    let st = js_sys::Reflect::get(&s, &"status".into()).unwrap();
    assert_eq!(
        js_sys::Reflect::get(&st, &"finished".into()).unwrap(),
        JsValue::TRUE
    );
    assert!(r.result_csv().lines().count() == 602);
}
