//! A claim's sweep over two parameters as a heatmap ([`HeatmapChart`]).

use super::*;
use serde::Deserialize;

/// A cell where the claim holds (the palette's green, 3.3:1 on white).
pub(super) const HOLDS: RGBColor = RGBColor(44, 160, 44);
/// A cell where it does not: a light fill, the background of the region's black outline.
const FAILS: RGBColor = RGBColor(235, 235, 235);
/// A cell without a value, crossed by a diagonal in [`NO_VALUE_MARK`].
const NO_VALUE: RGBColor = RGBColor(200, 200, 200);
pub(super) const NO_VALUE_MARK: RGBColor = RGBColor(120, 120, 120);
/// The cross at the default's values.
pub(super) const DEFAULT_MARK: RGBColor = RGBColor(214, 39, 40);

#[derive(Deserialize)]
struct HeatAxis {
    key: String,
    values: Vec<f64>,
    log: bool,
}

#[derive(Deserialize)]
struct HeatSpec {
    title: String,
    params: Vec<HeatAxis>,
    holds: Vec<Vec<bool>>,
    ours: Vec<Vec<Option<f64>>>,
    /// The default's value on each axis (marked with a cross), if known.
    #[serde(default)]
    default: Vec<Option<f64>>,
}

/// Fractional grid index of value `v` on an axis (log or linear between the grid points).
fn grid_index(a: &HeatAxis, v: f64) -> Option<f64> {
    let t = |x: f64| if a.log { x.max(1e-300).log10() } else { x };
    let vs: Vec<f64> = a.values.iter().map(|&x| t(x)).collect();
    let x = t(v);
    if vs.len() < 2 || !x.is_finite() || x < vs[0] || x > *vs.last()? {
        return None;
    }
    let i = vs.windows(2).position(|w| x <= w[1])?;
    Some(i as f64 + (x - vs[i]) / (vs[i + 1] - vs[i]))
}

fn short(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{}", (v * 1e3).round() / 1e3)
    }
}

/// A claim's sweep: one cell per grid point, filled where the claim holds, the boundary of
/// that region outlined, the default marked. Cells are laid out by grid index (log axes are
/// evenly spaced in log), labelled with the parameter's values.
#[wasm_bindgen]
pub struct HeatmapChart {
    id: String,
}

#[wasm_bindgen]
impl HeatmapChart {
    #[wasm_bindgen(constructor)]
    pub fn new(canvas: &str) -> HeatmapChart {
        HeatmapChart { id: canvas.into() }
    }

    /// `{title, params: [{key, values, log}], holds: [[bool]], ours: [[number|null]],
    /// default: [number|null]}` — the sweep's JSON with a title and the defaults.
    pub fn draw(&self, spec: JsValue) -> Result<(), JsValue> {
        let s: HeatSpec =
            serde_wasm_bindgen::from_value(spec).map_err(|e| plain_err("chart", e))?;
        if s.params.is_empty() || s.holds.is_empty() {
            return Err(plain_err(
                "chart",
                "a sweep needs one or two axes and a grid",
            ));
        }
        let root = backend(&self.id)?.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let two = s.params.len() > 1;
        let nx = s.params[0].values.len();
        let ny = if two { s.params[1].values.len() } else { 1 };
        // Rows run along the first axis: it is the x axis; the second is y.
        let cell = |i: usize, j: usize| -> (bool, Option<f64>) {
            let (r, c) = if two { (i, j) } else { (0, i) };
            (
                s.holds
                    .get(r)
                    .and_then(|row| row.get(c))
                    .copied()
                    .unwrap_or(false),
                s.ours.get(r).and_then(|row| row.get(c)).copied().flatten(),
            )
        };
        let xs = s.params[0].values.clone();
        let ys = if two {
            s.params[1].values.clone()
        } else {
            vec![]
        };
        let fx = move |v: &f64| {
            let i = v.round();
            if (v - i).abs() < 0.01 && i >= 0.0 {
                xs.get(i as usize).map(|x| short(*x)).unwrap_or_default()
            } else {
                String::new()
            }
        };
        let fy = move |v: &f64| {
            let i = v.round();
            if (v - i).abs() < 0.01 && i >= 0.0 {
                ys.get(i as usize).map(|x| short(*x)).unwrap_or_default()
            } else {
                String::new()
            }
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(&s.title, font(14.0))
            .margin(px(8.0))
            .x_label_area_size(px(36.0))
            .y_label_area_size(px(if two { 64.0 } else { 12.0 }))
            .build_cartesian_2d(-0.5..(nx as f64 - 0.5), -0.5..(ny as f64 - 0.5))
            .map_err(draw_err)?;
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh()
            .label_style(font(12.0))
            .axis_desc_style(font(12.0))
            .x_labels(nx * 2 + 1)
            .x_label_formatter(&fx)
            .x_desc(format!(
                "{}{}",
                s.params[0].key,
                if s.params[0].log { " (log)" } else { "" }
            ));
        if two {
            mesh.y_labels(ny * 2 + 1)
                .y_label_formatter(&fy)
                .y_desc(format!(
                    "{}{}",
                    s.params[1].key,
                    if s.params[1].log { " (log)" } else { "" }
                ));
        } else {
            mesh.y_labels(0);
        }
        mesh.draw().map_err(draw_err)?;
        let (hold, fail, none) = (HOLDS, FAILS, NO_VALUE);
        for i in 0..nx {
            for j in 0..ny {
                let (h, v) = cell(i, j);
                let c = if h {
                    hold
                } else if v.is_some() {
                    fail
                } else {
                    none
                };
                let (x, y) = (i as f64, j as f64);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                        c.filled(),
                    )))
                    .map_err(draw_err)?;
                if v.is_none() {
                    // No value: a diagonal, so it is not mistaken for a failing cell.
                    chart
                        .draw_series(LineSeries::new(
                            [(x - 0.4, y - 0.4), (x + 0.4, y + 0.4)],
                            NO_VALUE_MARK.stroke_width(px(1.0)),
                        ))
                        .map_err(draw_err)?;
                }
            }
        }
        // The region's outline: every edge between a holding cell and one that does not hold
        // (or the grid's border).
        let holds_at = |i: isize, j: isize| -> bool {
            i >= 0
                && j >= 0
                && (i as usize) < nx
                && (j as usize) < ny
                && cell(i as usize, j as usize).0
        };
        let edge = BLACK.stroke_width(px(3.0));
        for i in 0..nx as isize {
            for j in 0..ny as isize {
                if !holds_at(i, j) {
                    continue;
                }
                let (x, y) = (i as f64, j as f64);
                for (di, dj, a, b) in [
                    (-1, 0, (x - 0.5, y - 0.5), (x - 0.5, y + 0.5)),
                    (1, 0, (x + 0.5, y - 0.5), (x + 0.5, y + 0.5)),
                    (0, -1, (x - 0.5, y - 0.5), (x + 0.5, y - 0.5)),
                    (0, 1, (x - 0.5, y + 0.5), (x + 0.5, y + 0.5)),
                ] {
                    if !holds_at(i + di, j + dj) {
                        chart
                            .draw_series(LineSeries::new([a, b], edge))
                            .map_err(draw_err)?;
                    }
                }
            }
        }
        // The default: a cross where the run's own values lie.
        let dx = s
            .default
            .first()
            .copied()
            .flatten()
            .and_then(|v| grid_index(&s.params[0], v));
        let dy = if two {
            s.default
                .get(1)
                .copied()
                .flatten()
                .and_then(|v| grid_index(&s.params[1], v))
        } else {
            Some(0.0)
        };
        if let (Some(x), Some(y)) = (dx, dy) {
            let red = DEFAULT_MARK.stroke_width(px(3.0));
            for (a, b) in [
                ((x - 0.3, y - 0.3), (x + 0.3, y + 0.3)),
                ((x - 0.3, y + 0.3), (x + 0.3, y - 0.3)),
            ] {
                chart
                    .draw_series(LineSeries::new([a, b], red))
                    .map_err(draw_err)?;
            }
        }
        root.present().map_err(draw_err)
    }
}
