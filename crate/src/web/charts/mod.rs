//! The page's charts, drawn with plotters-canvas on the main thread.
//!
//! [`Charts`] holds layers — the run streaming now, runs the student kept, an experiment's
//! variants — and draws them over one another on four canvases: joint angles against their
//! references, actuator torques (τ_p and τ_m apart for the PAM forearm, paper 1's Fig. 9), solve time per control step against the control-period
//! budget (linear or log), and one chart of the student's choice: a phase plane (θ vs θ̇ per
//! joint, paper 2's Fig. 9), the tip's Cartesian path against the reference path (paper 3's
//! Fig. 4), the controller's named signals, or the actuator commands (volts, pressures). One visible layer is drawn in per-signal
//! colours; several are drawn one colour per layer (later joints in lighter shades of it).
//! Time series are min/max-decimated to the canvas width ([`crate::chart::Decimator`]) and
//! 2-D paths thinned ([`crate::chart::Thinner`]), so redraws stay within a frame.
//!
//! [`BarChart`] draws one number per variant with the paper's value beside it and an optional
//! reference line; [`ConvergenceChart`] a tuner's best and mean cost per iteration (log).

mod bars;
mod convergence;
mod heatmap;
mod layer;
mod lines;
mod series;

pub use bars::BarChart;
pub use convergence::ConvergenceChart;
pub use heatmap::HeatmapChart;
pub use lines::LineChart;
pub use series::Charts;

use super::plain_err;
use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// Sixteen colours, one per variant of the largest experiment (paper 2's twelve, paper 1's
/// frequency sweep): each at least 3:1 against white (WCAG's minimum for graphics) and at
/// least 25 apart in CIELAB from every other, from the pause marks' magenta and from the
/// axes' black (crate/tests/wasm_node.rs computes all three). Tableau's blue, red, green and purple first,
/// then each the farthest from those before it.
const PALETTE: [RGBColor; 16] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0xb8, 0x86, 0x0b),
    RGBColor(0xff, 0x14, 0x93),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0x00, 0x00, 0x80),
    RGBColor(0x46, 0x99, 0x90),
    RGBColor(0x55, 0x6b, 0x2f),
    RGBColor(0x2f, 0x4f, 0x4f),
    RGBColor(0xc4, 0x5a, 0x00),
    RGBColor(0x1e, 0x90, 0xff),
    RGBColor(0x7b, 0x3f, 0x00),
    RGBColor(0x80, 0x00, 0x00),
    RGBColor(0xcd, 0x5c, 0x5c),
];

/// The solve-time chart's pause marks: outside the palette, so that no run is mistaken for
/// them.
const PAUSE: RGBColor = RGBColor(190, 0, 190);
/// Marks that stand for no run (references, notes): the page's muted text colour.
const MUTED: RGBColor = RGBColor(0x5b, 0x64, 0x75);

/// Device pixels per CSS pixel. The page sizes every chart canvas at the screen's pixel ratio
/// (www/app.js `sizeCanvas`), so every size here — text, margins, strokes, marks — is a CSS
/// size times this: text stays 12 CSS px on a phone at 3× (it was 4).
fn dpr() -> f64 {
    web_sys::window()
        .map(|w| w.device_pixel_ratio())
        .filter(|r| r.is_finite() && *r > 0.0)
        .map_or(1.0, |r| r.min(4.0))
}

/// `css` CSS px in device px (at least 1).
fn px(css: f64) -> u32 {
    (css * dpr()).round().max(1.0) as u32
}

/// The charts' font at `css` CSS px.
fn font(css: f64) -> (&'static str, f64) {
    ("sans-serif", css * dpr())
}

/// `#rrggbb`.
fn css(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// One entry of a chart's key, which the page draws under the chart (www/app.js), never
/// inside it: what the mark looks like (`line`, `dash`, `dot`, `triangle`, `cross`), its
/// colour and what it stands for. The runs themselves are keyed once, in the page's shared
/// legend, in the colours [`palette`] gives.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub(crate) struct Key {
    pub label: String,
    pub color: String,
    pub mark: &'static str,
}

impl Key {
    fn new(label: impl Into<String>, color: RGBColor, mark: &'static str) -> Self {
        Self {
            label: label.into(),
            color: css(color),
            mark,
        }
    }
}

/// A chart with nothing to show: no axes (they would be made up), one line of what will be
/// here.
fn empty(root: &Area, what: &str) -> Result<(), JsValue> {
    let (w, h) = root.dim_in_pixel();
    let style = font(14.0)
        .into_font()
        .color(&MUTED)
        .pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ));
    root.draw_text(what, &style, ((w / 2) as i32, (h / 2) as i32))
        .map_err(draw_err)?;
    root.present().map_err(draw_err)
}

/// The palette as CSS colours, for the page's legend swatches.
#[wasm_bindgen]
pub fn palette() -> Vec<String> {
    PALETTE.iter().map(|&c| css(c)).collect()
}

/// Colour `c` darkened towards black by `k` steps (a run's later joints or actuators):
/// darker, never lighter, so that every shade keeps the palette's 3:1 against the white
/// background. The lighter shades drawn before (38 % and 75 % of the way to white) fell to
/// 2.1:1 and 1.3:1 for the green; [`mark_colours`] lists every shade for the test that checks them.
fn shade(c: RGBColor, k: usize) -> RGBColor {
    let f = (0.3 * k as f64).min(0.6);
    let mix = |v: u8| (v as f64 * (1.0 - f)).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// The most joints or actuators one run draws (the triple pendulum's three angles; a fourth
/// shade is the cap of [`shade`]).
const MOST_JOINTS: usize = 4;

/// Every colour a chart draws data in — each run's colour and its shades, the references
/// (drawn opaque in those colours, or muted), the pause marks, the bars' limit lines, the
/// sweep heatmap's marks — as `[what, #rrggbb]`, for the accessibility test that each is at
/// least 3:1 against the white background (WCAG 2.1's 1.4.11 for graphics).
#[wasm_bindgen]
pub fn mark_colours() -> Result<JsValue, JsValue> {
    let mut v: Vec<(String, String)> = Vec::new();
    for (i, &c) in PALETTE.iter().enumerate() {
        for k in 0..MOST_JOINTS {
            v.push((
                format!("run colour {i}, joint {k} (and its reference)"),
                css(shade(c, k)),
            ));
        }
    }
    v.push(("references and marks of no run".into(), css(MUTED)));
    v.push(("later joints' key".into(), css(shade(MUTED, 1))));
    v.push(("pause marks".into(), css(PAUSE)));
    v.push(("bars' limit line".into(), css(BLACK)));
    v.push(("heatmap: holds".into(), css(heatmap::HOLDS)));
    v.push((
        "heatmap: no-value diagonal".into(),
        css(heatmap::NO_VALUE_MARK),
    ));
    v.push(("heatmap: default marker".into(), css(heatmap::DEFAULT_MARK)));
    serde_wasm_bindgen::to_value(&v).map_err(|e| JsValue::from_str(&e.to_string()))
}

/// Running (min, max).
#[derive(Clone, Copy)]
struct Range(f64, f64);

impl Range {
    const EMPTY: Range = Range(f64::INFINITY, f64::NEG_INFINITY);
    fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.0 = self.0.min(v);
            self.1 = self.1.max(v);
        }
    }
    fn join(self, o: Range) -> Range {
        Range(self.0.min(o.0), self.1.max(o.1))
    }
    /// Padded by 5 %, never empty.
    fn padded(self) -> (f64, f64) {
        if !(self.0 <= self.1) {
            return (-1.0, 1.0);
        }
        let pad = ((self.1 - self.0) * 0.05).max(1e-6 * self.1.abs().max(1.0));
        (self.0 - pad, self.1 + pad)
    }
}

type Chart<'a> = ChartContext<
    'a,
    CanvasBackend,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;
type Area = DrawingArea<CanvasBackend, plotters::coord::Shift>;

/// x range, value range, labels, light grid: the frame every chart here shares.
fn frame<'a>(
    root: &'a Area,
    x: (f64, f64),
    y: (f64, f64),
    x_desc: &str,
    y_desc: &str,
    y_fmt: Option<&dyn Fn(&f64) -> String>,
) -> Result<Chart<'a>, JsValue> {
    let mut chart = ChartBuilder::on(root)
        .margin(px(6.0))
        .margin_right(px(18.0))
        .x_label_area_size(px(if x_desc.is_empty() { 22.0 } else { 34.0 }))
        .y_label_area_size(px(56.0))
        .build_cartesian_2d(x.0..x.1.max(x.0 + 1e-9), y.0..y.1.max(y.0 + 1e-9))
        .map_err(draw_err)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(font(12.0))
        .axis_desc_style(font(12.0))
        .light_line_style(RGBColor(240, 240, 240))
        .max_light_lines(2)
        .x_labels(8)
        .y_labels(6);
    if let Some(f) = y_fmt {
        mesh.y_label_formatter(f);
    }
    mesh.draw().map_err(draw_err)?;
    Ok(chart)
}

/// A solid line with its legend entry (none for an empty label).
fn line(
    chart: &mut Chart,
    pts: &[(f64, f64)],
    style: ShapeStyle,
    label: String,
) -> Result<(), JsValue> {
    let s = chart
        .draw_series(LineSeries::new(pts.iter().copied(), style))
        .map_err(draw_err)?;
    if !label.is_empty() {
        s.label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + px(14.0) as i32, y)], style));
    }
    Ok(())
}

/// A dashed line (references) with its legend entry (none for an empty label), in `c` itself.
fn dashed(
    chart: &mut Chart,
    pts: &[(f64, f64)],
    c: RGBColor,
    label: String,
) -> Result<(), JsValue> {
    // Opaque: at 70 % the green's reference was 2.3:1 on white (under WCAG's 3:1).
    let style = c.stroke_width(px(1.0));
    let s = chart
        .draw_series(DashedLineSeries::new(pts.iter().copied(), 6, 4, style))
        .map_err(draw_err)?;
    if !label.is_empty() {
        s.label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + px(14.0) as i32, y)], c));
    }
    Ok(())
}

/// Legend box, then show the frame.
fn finish(chart: &mut Chart, root: &Area) -> Result<(), JsValue> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .label_font(font(12.0))
        .border_style(RGBColor(200, 200, 200))
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)
}

fn draw_err<E: std::fmt::Debug>(e: E) -> JsValue {
    plain_err("chart", format!("{e:?}"))
}

fn backend(id: &str) -> Result<CanvasBackend, JsValue> {
    CanvasBackend::new(id).ok_or_else(|| plain_err("chart", format!("no canvas '{id}'")))
}

/// Log-axis label: the value the position stands for.
fn log_label(v: &f64) -> String {
    let x = 10f64.powf(*v);
    if x >= 10.0 || x == 0.0 {
        format!("{x:.0}")
    } else if x >= 1.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.2}")
    }
}
