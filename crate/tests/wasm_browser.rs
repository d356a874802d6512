//! The page side: plotters-canvas charts drawn on real canvases in headless Chromium.
#![cfg(target_arch = "wasm32")]

use control_playground::web::charts::Charts;
use control_playground::web::WebRun;
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

fn canvas(id: &str) -> web_sys::HtmlCanvasElement {
    let doc = web_sys::window().unwrap().document().unwrap();
    let c: web_sys::HtmlCanvasElement = doc.create_element("canvas").unwrap().dyn_into().unwrap();
    c.set_id(id);
    c.set_width(600);
    c.set_height(200);
    doc.body().unwrap().append_child(&c).unwrap();
    c
}

fn pixels(c: &web_sys::HtmlCanvasElement) -> Vec<u8> {
    let ctx: web_sys::CanvasRenderingContext2d =
        c.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
    ctx.get_image_data(0.0, 0.0, c.width() as f64, c.height() as f64)
        .unwrap()
        .data()
        .to_vec()
}

/// Fraction of pixels that are not white.
fn inked(c: &web_sys::HtmlCanvasElement) -> f64 {
    let img = pixels(c);
    let n = img.len() / 4;
    (0..n)
        .filter(|i| img[4 * i] < 250 || img[4 * i + 1] < 250 || img[4 * i + 2] < 250)
        .count() as f64
        / n as f64
}

/// Pixels in a strongly colougreen (non-grey) ink: the plotted series, not the grid and text.
fn colougreen(c: &web_sys::HtmlCanvasElement) -> usize {
    let img = pixels(c);
    (0..img.len() / 4)
        .filter(|i| {
            let (r, g, b) = (
                img[4 * i] as i32,
                img[4 * i + 1] as i32,
                img[4 * i + 2] as i32,
            );
            r.max(g).max(b) - r.min(g).min(b) > 60
        })
        .count()
}

fn run_cfg(controller: &str) -> wasm_bindgen::JsValue {
    serde::Serialize::serialize(&serde_json::json!({
        // At a 1 ms loop: 1 001 samples.
        "plant": "direct-drive", "controller": controller, "scenario": "multi-step", "set": [["sim.duration", "1"], ["sim.control_period", "0.001"]]
    }), &serde_wasm_bindgen::Serializer::json_compatible())
    .unwrap()
}

/// Pixels close to a palette colour.
fn of_color(c: &web_sys::HtmlCanvasElement, rgb: [i32; 3]) -> usize {
    let img = pixels(c);
    (0..img.len() / 4)
        .filter(|i| (0..3).all(|k| (img[4 * i + k] as i32 - rgb[k]).abs() < 12))
        .count()
}

#[wasm_bindgen_test]
fn charts_draw_a_run_and_overlay_a_second() {
    let ids = ["a", "b", "c", "d"].map(|s| canvas(s));
    let mut r = WebRun::new(run_cfg("ctc-pd")).unwrap();
    let mut charts = Charts::new("a", "b", "c", "d");
    charts.set_extra("phase").unwrap();
    let first = charts.add_layer(r.meta().unwrap(), "ctc", 0).unwrap();
    charts.draw(true).unwrap();
    let empty = colougreen(&ids[0]);
    while r.advance(200) {
        charts.append(first, r.take_batch().unwrap()).unwrap();
    }
    charts.append(first, r.take_batch().unwrap()).unwrap();
    assert_eq!(charts.len(first), 1001);
    charts.set_log(true);
    charts.draw(false).unwrap();
    for c in &ids {
        assert!(inked(c) > 0.02, "chart {} looks blank", c.id());
    }
    assert!(
        colougreen(&ids[0]) > empty + 500,
        "the curves were drawn: {} vs {empty}",
        colougreen(&ids[0])
    );
    // A second layer (another controller) in palette colour 2 (green; a single layer draws
    // its two joints in colours 0 and 1): overlaid, and gone when hidden.
    let green = [44, 160, 44];
    let mut r2 = WebRun::new(run_cfg("pid")).unwrap();
    let second = charts.add_layer(r2.meta().unwrap(), "pid", 2).unwrap();
    while r2.advance(500) {}
    charts.append(second, r2.take_batch().unwrap()).unwrap();
    charts.draw(true).unwrap();
    let shown = of_color(&ids[0], green);
    assert!(shown > 300, "second layer drawn: {shown}");
    charts.set_visible(second, false).unwrap();
    charts.draw(true).unwrap();
    assert!(
        of_color(&ids[0], green) < shown / 10,
        "hidden layer still drawn"
    );
    assert!(charts.set_extra("bogus").is_err());
}

#[wasm_bindgen_test]
fn bar_and_convergence_charts_draw() {
    use control_playground::web::charts::{BarChart, ConvergenceChart};
    let c = canvas("bars");
    let spec = serde::Serialize::serialize(&serde_json::json!({
        "title": "overshoot [%]", "unit": "%", "line": ["budget", 50.0],
        "bars": [{"label": "PID", "value": 12.0, "color": 0, "paper": null}, {"label": "MPC", "value": 30.0, "color": 2, "paper": 3.7}]
    }), &serde_wasm_bindgen::Serializer::json_compatible()).unwrap();
    BarChart::new("bars").draw(spec).unwrap();
    assert!(of_color(&c, [44, 160, 44]) > 300, "the MPC bar");
    assert!(of_color(&c, [31, 119, 180]) > 100, "the PID bar");
    let h = canvas("conv");
    let hist = serde::Serialize::serialize(&serde_json::json!([
        {"iteration": 0, "best_cost": 5.0, "mean_cost": 9.0}, {"iteration": 1, "best_cost": 2.0, "mean_cost": 4.0},
        {"iteration": 2, "best_cost": 1.0, "mean_cost": null}
    ]), &serde_wasm_bindgen::Serializer::json_compatible()).unwrap();
    ConvergenceChart::new("conv").draw(hist, 10.0).unwrap();
    assert!(of_color(&h, [31, 119, 180]) > 50, "the best-cost line");
}
