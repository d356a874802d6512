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

/// Pixels in a strongly coloured (non-grey) ink: the plotted series, not the grid and text.
fn coloured(c: &web_sys::HtmlCanvasElement) -> usize {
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

#[wasm_bindgen_test]
fn charts_draw_a_run() {
    let ids = ["a", "b", "c"].map(|s| canvas(s));
    let cfg = serde::Serialize::serialize(&serde_json::json!({
        "plant": "direct-drive", "controller": "ctc-pd", "scenario": "multi-step", "set": [["sim.duration", "1"]]
    }), &serde_wasm_bindgen::Serializer::json_compatible())
    .unwrap();
    let mut r = WebRun::new(cfg).unwrap();
    let mut charts = Charts::new("a", "b", "c", r.meta().unwrap()).unwrap();
    charts.draw(true).unwrap();
    let empty = coloured(&ids[0]);
    while r.advance(200) {
        charts.append(r.take_batch().unwrap()).unwrap();
    }
    charts.append(r.take_batch().unwrap()).unwrap();
    assert_eq!(charts.len(), 1001);
    charts.set_log(true);
    charts.draw(false).unwrap();
    for c in &ids {
        assert!(inked(c) > 0.02, "chart {} looks blank", c.id());
    }
    assert!(
        coloured(&ids[0]) > empty + 500,
        "the curves were drawn: {} vs {empty}",
        coloured(&ids[0])
    );
}
