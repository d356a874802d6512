//! A plain x–y line chart with labelled vertical marks ([`LineChart`]).

use super::*;
use serde::Deserialize;

#[derive(Deserialize)]
struct LineSeriesSpec {
    label: String,
    x: Vec<f64>,
    y: Vec<f64>,
    color: usize,
}

#[derive(Deserialize)]
struct LineSpec {
    title: String,
    x_label: String,
    y_label: String,
    series: Vec<LineSeriesSpec>,
    /// Vertical marks: (x, label).
    #[serde(default)]
    marks: Vec<(f64, String)>,
}

/// A plain x–y line chart for data a controller reports about its design (the
/// Ziegler–Nichols experiment at K_u), with labelled vertical marks.
#[wasm_bindgen]
pub struct LineChart {
    id: String,
}

#[wasm_bindgen]
impl LineChart {
    #[wasm_bindgen(constructor)]
    pub fn new(canvas: &str) -> LineChart {
        LineChart { id: canvas.into() }
    }

    /// `{title, x_label, y_label, series: [{label, x, y, color}], marks: [[x, label]]}`.
    pub fn draw(&self, spec: JsValue) -> Result<(), JsValue> {
        let s: LineSpec =
            serde_wasm_bindgen::from_value(spec).map_err(|e| plain_err("chart", e))?;
        let root = backend(&self.id)?.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (mut rx, mut ry) = (Range::EMPTY, Range::EMPTY);
        for ser in &s.series {
            ser.x.iter().for_each(|&v| rx.add(v));
            ser.y.iter().for_each(|&v| ry.add(v));
        }
        let (x0, x1) = (rx.0.min(rx.1), rx.1.max(rx.0));
        let titled = root.titled(&s.title, font(13.0)).map_err(draw_err)?;
        let mut chart = frame(
            &titled,
            (x0, x1.max(x0 + 1e-9)),
            ry.padded(),
            &s.x_label,
            &s.y_label,
            None,
        )?;
        for ser in &s.series {
            let pts: Vec<(f64, f64)> = ser.x.iter().copied().zip(ser.y.iter().copied()).collect();
            line(
                &mut chart,
                &pts,
                PALETTE[ser.color % PALETTE.len()].stroke_width(px(2.0)),
                ser.label.clone(),
            )?;
        }
        let (lo, hi) = ry.padded();
        for (i, (x, label)) in s.marks.iter().enumerate() {
            let pts = [(*x, lo), (*x, hi)];
            let lab = if i == 0 { label.clone() } else { String::new() };
            dashed(&mut chart, &pts, PALETTE[1], lab)?;
        }
        finish(&mut chart, &titled)
    }
}
