//! One number per variant as bars, the paper's value beside ours ([`BarChart`]).

use super::*;
use serde::Deserialize;

#[derive(Deserialize)]
struct Bar {
    label: String,
    value: Option<f64>,
    color: usize,
    paper: Option<f64>,
}

#[derive(Deserialize)]
struct BarSpec {
    title: String,
    unit: String,
    bars: Vec<Bar>,
    line: Option<(String, f64)>,
}

/// One column of an experiment's summary as bars, one per variant, the paper's value as a
/// black outline beside ours, and an optional reference line (the control period).
#[wasm_bindgen]
pub struct BarChart {
    id: String,
}

#[wasm_bindgen]
impl BarChart {
    #[wasm_bindgen(constructor)]
    pub fn new(canvas: &str) -> BarChart {
        BarChart { id: canvas.into() }
    }

    /// `{title, unit, bars: [{label, value, color, paper}], line: [label, value] | null}`.
    pub fn draw(&self, spec: JsValue) -> Result<(), JsValue> {
        let s: BarSpec = serde_wasm_bindgen::from_value(spec).map_err(|e| plain_err("chart", e))?;
        let root = backend(&self.id)?.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let n = s.bars.len().max(1);
        let mut hi = 0.0f64;
        for b in &s.bars {
            hi = hi
                .max(b.value.unwrap_or(0.0))
                .max(b.paper.filter(|p| p.is_finite()).unwrap_or(0.0));
        }
        if let Some((_, v)) = &s.line {
            hi = hi.max(*v);
        }
        let hi = if hi > 0.0 { hi * 1.12 } else { 1.0 };
        let labels: Vec<String> = s.bars.iter().map(|b| b.label.clone()).collect();
        let fmt_x = move |v: &f64| {
            let i = v.round();
            if (v - i).abs() < 0.01 && i >= 0.0 {
                labels.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(&s.title, ("sans-serif", 14))
            .margin(6)
            .margin_right(18)
            .x_label_area_size(28)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.6..(n as f64 - 0.4), 0.0..hi)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n * 4 + 1)
            .x_label_formatter(&fmt_x)
            .y_desc(s.unit.clone())
            .light_line_style(RGBColor(240, 240, 240))
            .max_light_lines(2)
            .draw()
            .map_err(draw_err)?;
        let mut paper_legend = false;
        for (i, b) in s.bars.iter().enumerate() {
            let x = i as f64;
            let c = PALETTE[b.color % PALETTE.len()];
            if let Some(v) = b.value {
                let w = if b.paper.is_some() { 0.18 } else { 0.3 };
                let xo = if b.paper.is_some() { -0.2 } else { 0.0 };
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x + xo - w, 0.0), (x + xo + w, v)],
                        c.filled(),
                    )))
                    .map_err(draw_err)?;
            }
            if let Some(p) = b.paper.filter(|p| p.is_finite()) {
                let series = chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x + 0.02, 0.0), (x + 0.38, p)],
                        BLACK.stroke_width(2),
                    )))
                    .map_err(draw_err)?;
                if !paper_legend {
                    paper_legend = true;
                    series.label("paper").legend(|(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 12, y + 5)], BLACK.stroke_width(2))
                    });
                }
            }
        }
        if let Some((label, v)) = &s.line {
            let pts = [(-0.6, *v), (n as f64 - 0.4, *v)];
            line(
                &mut chart,
                &pts,
                PALETTE[1].stroke_width(2),
                format!("{label}: {v:.0}"),
            )?;
        }
        finish(&mut chart, &root)
    }
}
