//! One number per variant as bars, the paper's value beside ours ([`BarChart`]).

use super::super::ser;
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

    /// `{title, unit, bars: [{label, value, color, paper}], line: [label, value] | null}`;
    /// returns `{labels, slot_px}`: the bar labels as drawn — each cut to its bar's slot of
    /// the axis (`slot_px` device px) with "…", so that none runs into the next (the page
    /// puts the full ones in the chart's tooltip; the bars' colours are the shared legend's).
    pub fn draw(&self, spec: JsValue) -> Result<JsValue, JsValue> {
        let s: BarSpec = serde_wasm_bindgen::from_value(spec).map_err(|e| plain_err("chart", e))?;
        let back = backend(&self.id)?;
        let width = back.get_size().0 as f64;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let n = s.bars.len().max(1);
        // The x axis runs over n slots between the y labels and the right margin.
        let slot_px = (width - (px(60.0) + px(6.0) + px(18.0)) as f64) / n as f64;
        let drawn: Vec<String> = s
            .bars
            .iter()
            .map(|b| fit_label(&b.label, slot_px, 12.0 * dpr()))
            .collect();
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
        let labels = drawn.clone();
        let fmt_x = move |v: &f64| {
            let i = v.round();
            if (v - i).abs() < 0.01 && i >= 0.0 {
                labels.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(&s.title, font(14.0))
            .margin(px(6.0))
            .margin_right(px(18.0))
            .x_label_area_size(px(28.0))
            .y_label_area_size(px(60.0))
            .build_cartesian_2d(-0.6..(n as f64 - 0.4), 0.0..hi)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n * 4 + 1)
            .x_label_formatter(&fmt_x)
            .y_desc(s.unit.clone())
            .label_style(font(12.0))
            .axis_desc_style(font(12.0))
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
                        BLACK.stroke_width(px(2.0)),
                    )))
                    .map_err(draw_err)?;
                if !paper_legend {
                    paper_legend = true;
                    series.label("paper").legend(|(x, y)| {
                        Rectangle::new(
                            [
                                (x, y - px(5.0) as i32),
                                (x + px(12.0) as i32, y + px(5.0) as i32),
                            ],
                            BLACK.stroke_width(px(2.0)),
                        )
                    });
                }
            }
        }
        if let Some((label, v)) = &s.line {
            let pts = [(-0.6, *v), (n as f64 - 0.4, *v)];
            line(
                &mut chart,
                &pts,
                PALETTE[1].stroke_width(px(2.0)),
                format!("{label}: {v:.0}"),
            )?;
        }
        finish(&mut chart, &root)?;
        ser(&serde_json::json!({ "labels": drawn, "slot_px": slot_px }))
    }
}

/// `label` cut with "…" to fit `slot` px at a font of `font_px` (sans-serif glyphs average
/// about 0.55 em; 0.62 em is a safe bound for labels of letters, digits and spaces), with a
/// tenth of the slot kept free between neighbours.
fn fit_label(label: &str, slot: f64, font_px: f64) -> String {
    let room = ((0.9 * slot) / (0.62 * font_px)).floor().max(0.0) as usize;
    let n = label.chars().count();
    if n <= room {
        label.to_string()
    } else if room >= 2 {
        label
            .chars()
            .take(room - 1)
            .collect::<String>()
            .trim_end()
            .to_string()
            + "…"
    } else {
        String::new()
    }
}
