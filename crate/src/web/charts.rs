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

use super::{plain_err, ser, RunMeta};
use crate::chart::{Decimator, Thinner};
use crate::sim::Trace;
use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

/// Tableau 10: distinct on white, and the page's legend uses the same list.
/// Tableau 10 and two more (black, navy) so that paper 2's twelve variants each get their
/// own colour.
const PALETTE: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 0),
    RGBColor(0, 0, 128),
];

/// The palette as CSS colours, for the page's legend swatches.
#[wasm_bindgen]
pub fn palette() -> Vec<String> {
    PALETTE
        .iter()
        .map(|c| format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2))
        .collect()
}

/// Colour `c` lightened towards white by `k` steps (later joints of one layer).
fn shade(c: RGBColor, k: usize) -> RGBColor {
    let f = (0.38 * k as f64).min(0.75);
    let mix = |v: u8| (v as f64 + (255.0 - v as f64) * f).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// Points kept per 2-D path.
const PATH_POINTS: usize = 4000;
/// Columns of the decimation a layer keeps per series (min and max of each): a redraw at
/// another width is decimated from it, exactly where the widths nest (chart::tests). 4096
/// exceeds any plot's width in device pixels (a 1400-px-wide window at 2× is ~2 600) and
/// costs at most 229 KB per series (about 3 MB for a layer of a two-joint arm).
const FINE_COLUMNS: usize = 4096;

/// The fourth chart.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Extra {
    None,
    Phase,
    Xy,
    Signals,
    Commands,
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

/// Time-series charts by index.
const ANGLES: usize = 0;
const INPUTS: usize = 1;
const SOLVE: usize = 2;
const SIGNALS: usize = 3;
/// The actuator commands (volts, pressures), drawn in the fourth canvas when chosen; the
/// second canvas shows the actuator torques.
const COMMANDS: usize = 4;
const SERIES_CHARTS: usize = 5;

struct Layer {
    id: u32,
    label: String,
    color: RGBColor,
    visible: bool,
    meta: RunMeta,
    /// Samples appended so far.
    samples: usize,
    /// Decimators per time-series chart and series, at the width last drawn.
    dec: [Vec<Decimator>; SERIES_CHARTS],
    /// The same at [`FINE_COLUMNS`]: what a redraw at another width is decimated from, so a
    /// layer keeps no samples (an hour at 1 kHz held 3.6 M of them here, ~0.5 GB).
    fine: [Vec<Decimator>; SERIES_CHARTS],
    range: [Range; SERIES_CHARTS],
    /// Phase paths per joint (display units), tip path and reference path.
    phase: Vec<Thinner>,
    tip: Thinner,
    tip_ref: Thinner,
    phase_range: (Range, Range),
    xy_range: (Range, Range),
}

impl Layer {
    fn new(id: u32, label: String, color: RGBColor, meta: RunMeta) -> Self {
        let mut l = Self {
            phase: (0..meta.joints.len())
                .map(|_| Thinner::new(PATH_POINTS))
                .collect(),
            id,
            label,
            color,
            visible: true,
            meta,
            samples: 0,
            dec: std::array::from_fn(|_| Vec::new()),
            fine: std::array::from_fn(|_| Vec::new()),
            range: [Range::EMPTY; SERIES_CHARTS],
            tip: Thinner::new(PATH_POINTS),
            tip_ref: Thinner::new(PATH_POINTS),
            phase_range: (Range::EMPTY, Range::EMPTY),
            xy_range: (Range::EMPTY, Range::EMPTY),
        };
        let dur = l.meta.duration.max(1e-9);
        l.fine = std::array::from_fn(|c| {
            (0..l.series(c))
                .map(|_| Decimator::new(0.0, dur, FINE_COLUMNS))
                .collect()
        });
        l
    }

    fn series(&self, c: usize) -> usize {
        match c {
            ANGLES => 2 * self.meta.outputs.len(),
            INPUTS => self.meta.torques.len(),
            COMMANDS => self.meta.inputs.len(),
            // Solve times, and the readings that were pauses of the machine (drawn apart).
            SOLVE => 2,
            _ => self.meta.signals.len(),
        }
    }

    /// Series s of chart c at sample k of `d`, in display units (NaN where there is no value).
    fn value(&self, d: &Trace, c: usize, s: usize, k: usize) -> f64 {
        match c {
            ANGLES => {
                let no = d.output.len();
                let scale = self
                    .meta
                    .outputs
                    .get(s % no.max(1))
                    .map_or(1.0, |m| m.display_scale);
                if s < no {
                    d.output[s][k] * scale
                } else {
                    d.reference[s - no][k] * scale
                }
            }
            INPUTS => d.torque[s][k],
            COMMANDS => d.input[s][k],
            // Steps where no solve ran (controller busy) are not measurements: gaps.
            SOLVE => {
                let paused = d.paused.get(k).copied().unwrap_or(false);
                if d.iterations[k] > 0 && paused == (s == 1) {
                    d.solve_time_us[k]
                } else {
                    f64::NAN
                }
            }
            _ => d.signals[s][k],
        }
    }

    /// Feed a batch of samples into decimators, ranges and paths.
    fn feed(&mut self, b: &Trace, tip: Option<(Vec<Vec<f64>>, Vec<Vec<f64>>)>) {
        let n = b.t.len();
        self.samples += n;
        for c in 0..SERIES_CHARTS {
            let mut r = self.range[c];
            for s in 0..self.series(c) {
                for k in 0..n {
                    let v = self.value(b, c, s, k);
                    if let Some(d) = self.dec[c].get_mut(s) {
                        d.push(b.t[k], v);
                    }
                    self.fine[c][s].push(b.t[k], v);
                    if c != SOLVE || v > 0.0 {
                        r.add(v);
                    }
                }
            }
            self.range[c] = r;
        }
        for (j, jt) in self.meta.joints.clone().iter().enumerate() {
            let sx = self.meta.states.get(jt[0]).map_or(1.0, |m| m.display_scale);
            let sy = self.meta.states.get(jt[1]).map_or(1.0, |m| m.display_scale);
            for k in 0..n {
                let (x, y) = (b.state[jt[0]][k] * sx, b.state[jt[1]][k] * sy);
                self.phase[j].push(x, y);
                self.phase_range.0.add(x);
                self.phase_range.1.add(y);
            }
        }
        if let Some((tip, tref)) = tip {
            for k in 0..tip[0].len() {
                self.tip.push(tip[0][k], tip[1][k]);
                self.tip_ref.push(tref[0][k], tref[1][k]);
                for (x, y) in [(tip[0][k], tip[1][k]), (tref[0][k], tref[1][k])] {
                    self.xy_range.0.add(x);
                    self.xy_range.1.add(y);
                }
            }
        }
    }

    /// Chart c's series s as a polyline in `buf`, decimators rebuilt once after a resize.
    fn polyline(&mut self, c: usize, s: usize, cols: usize, buf: &mut Vec<(f64, f64)>) {
        if self.dec[c].first().map(|d| d.columns()) != Some(cols) {
            let dur = self.meta.duration.max(1e-9);
            self.dec[c] = (0..self.series(c))
                .map(|_| Decimator::new(0.0, dur, cols))
                .collect();
            for si in 0..self.series(c) {
                self.fine[c][si].polyline(buf);
                for &(t, v) in buf.iter() {
                    self.dec[c][si].push(t, v);
                }
            }
        }
        self.dec[c][s].polyline(buf);
    }
}

#[wasm_bindgen]
pub struct Charts {
    ids: [String; 4],
    layers: Vec<Layer>,
    next_id: u32,
    log: bool,
    extra: Extra,
    buf: Vec<(f64, f64)>,
    dirty: bool,
    solve_drawn: SolveDrawn,
}

/// What the last drawing of the solve-time chart put on it (for the end-to-end tests: that
/// a reading below the clock's resolution is never plotted as a value).
#[derive(Clone, Debug, Default, Serialize)]
struct SolveDrawn {
    /// Points drawn as values (after the chart's min/max decimation).
    plotted: usize,
    /// Points drawn as "below resolution" markers on the axis floor.
    below: usize,
    /// The smallest value drawn as a value, µs (infinite when none).
    min_plotted_us: f64,
    /// The clock resolution the chart used, µs.
    resolution_us: f64,
    /// The legend's entries.
    legend: Vec<String>,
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
        .margin(6)
        .margin_right(18)
        .x_label_area_size(if x_desc.is_empty() { 22 } else { 34 })
        .y_label_area_size(56)
        .build_cartesian_2d(x.0..x.1.max(x.0 + 1e-9), y.0..y.1.max(y.0 + 1e-9))
        .map_err(draw_err)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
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
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], style));
    }
    Ok(())
}

/// A dashed line (references) with its legend entry (none for an empty label).
fn dashed(
    chart: &mut Chart,
    pts: &[(f64, f64)],
    c: RGBColor,
    label: String,
) -> Result<(), JsValue> {
    let style = c.mix(0.7).stroke_width(1);
    let s = chart
        .draw_series(DashedLineSeries::new(pts.iter().copied(), 6, 4, style))
        .map_err(draw_err)?;
    if !label.is_empty() {
        s.label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], c.mix(0.6)));
    }
    Ok(())
}

/// Legend box, then show the frame.
fn finish(chart: &mut Chart, root: &Area) -> Result<(), JsValue> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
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

#[wasm_bindgen]
impl Charts {
    /// Canvas ids of the angle, command, solve-time and extra charts.
    #[wasm_bindgen(constructor)]
    pub fn new(angles: &str, inputs: &str, solve: &str, extra: &str) -> Charts {
        Charts {
            ids: [angles.into(), inputs.into(), solve.into(), extra.into()],
            layers: Vec::new(),
            next_id: 1,
            log: true,
            extra: Extra::None,
            buf: Vec::new(),
            dirty: true,
            solve_drawn: SolveDrawn::default(),
        }
    }

    /// What the last drawing of the solve-time chart showed: `{plotted, below,
    /// min_plotted_us, resolution_us, legend}` (points after decimation).
    pub fn solve_drawn(&self) -> Result<JsValue, JsValue> {
        let mut d = self.solve_drawn.clone();
        if d.plotted == 0 {
            // JSON has no infinity.
            d.min_plotted_us = -1.0;
        }
        ser(&d)
    }

    /// A new layer for a run (its `WebRun.meta()`), drawn in palette colour `color`;
    /// returns its id.
    pub fn add_layer(&mut self, meta: JsValue, label: &str, color: usize) -> Result<u32, JsValue> {
        let meta: RunMeta =
            serde_wasm_bindgen::from_value(meta).map_err(|e| plain_err("chart", e))?;
        let id = self.next_id;
        self.next_id += 1;
        self.layers.push(Layer::new(
            id,
            label.into(),
            PALETTE[color % PALETTE.len()],
            meta,
        ));
        self.dirty = true;
        Ok(id)
    }

    fn layer(&mut self, id: u32) -> Result<&mut Layer, JsValue> {
        self.layers
            .iter_mut()
            .find(|l| l.id == id)
            .ok_or_else(|| plain_err("chart", format!("no layer {id}")))
    }

    /// Add a batch from the worker (`WebRun.take_batch()`) to layer `id`.
    pub fn append(&mut self, id: u32, batch: JsValue) -> Result<(), JsValue> {
        let b = super::batch_from_js(&batch)?;
        if b.t.is_empty() {
            return Ok(());
        }
        let get = |k: &str| {
            js_sys::Reflect::get(&batch, &k.into())
                .ok()
                .filter(|v| !v.is_undefined())
        };
        let cols = |v: JsValue| {
            js_sys::Array::from(&v)
                .iter()
                .map(|c| super::js_f64(&c))
                .collect::<Vec<_>>()
        };
        let tip = match (get("tip"), get("tip_ref")) {
            (Some(a), Some(b)) => Some((cols(a), cols(b))),
            _ => None,
        };
        self.layer(id)?.feed(&b, tip);
        self.dirty = true;
        Ok(())
    }

    pub fn set_visible(&mut self, id: u32, on: bool) -> Result<(), JsValue> {
        self.layer(id)?.visible = on;
        self.dirty = true;
        Ok(())
    }

    pub fn set_label(&mut self, id: u32, label: &str) -> Result<(), JsValue> {
        self.layer(id)?.label = label.into();
        self.dirty = true;
        Ok(())
    }

    pub fn remove(&mut self, id: u32) {
        self.layers.retain(|l| l.id != id);
        self.dirty = true;
    }

    pub fn clear(&mut self) {
        self.layers.clear();
        self.dirty = true;
    }

    /// The fourth chart: `phase`, `xy`, `signals` or `none`.
    pub fn set_extra(&mut self, kind: &str) -> Result<(), JsValue> {
        self.extra = match kind {
            "phase" => Extra::Phase,
            "xy" => Extra::Xy,
            "signals" => Extra::Signals,
            "commands" => Extra::Commands,
            "none" | "" => Extra::None,
            k => {
                return Err(plain_err(
                    "chart",
                    format!("unknown chart '{k}' (phase, xy, signals, none)"),
                ))
            }
        };
        self.dirty = true;
        Ok(())
    }

    pub fn set_log(&mut self, on: bool) {
        if self.log != on {
            self.log = on;
            self.dirty = true;
        }
    }

    /// Samples held by layer `id`.
    pub fn len(&self, id: u32) -> usize {
        self.layers
            .iter()
            .find(|l| l.id == id)
            .map_or(0, |l| l.samples)
    }

    pub fn layer_count(&self) -> usize {
        self.layers.len()
    }

    /// Redraw if anything changed (always if `force`).
    pub fn draw(&mut self, force: bool) -> Result<(), JsValue> {
        if !force && !self.dirty {
            return Ok(());
        }
        self.draw_time(ANGLES)?;
        self.draw_time(INPUTS)?;
        self.draw_solve()?;
        match self.extra {
            Extra::Phase => self.draw_phase()?,
            Extra::Xy => self.draw_xy()?,
            Extra::Signals => self.draw_time(SIGNALS)?,
            Extra::Commands => self.draw_time(COMMANDS)?,
            Extra::None => {}
        }
        self.dirty = false;
        Ok(())
    }
}

impl Charts {
    fn visible(&self) -> Vec<usize> {
        (0..self.layers.len())
            .filter(|&i| self.layers[i].visible)
            .collect()
    }

    fn duration(&self, vis: &[usize]) -> f64 {
        vis.iter()
            .map(|&i| self.layers[i].meta.duration)
            .fold(1e-9, f64::max)
    }

    fn range(&self, vis: &[usize], c: usize) -> Range {
        vis.iter()
            .fold(Range::EMPTY, |r, &i| r.join(self.layers[i].range[c]))
    }

    /// Angles, commands or signals over time.
    fn draw_time(&mut self, c: usize) -> Result<(), JsValue> {
        let id = if c == SIGNALS || c == COMMANDS {
            &self.ids[3]
        } else {
            &self.ids[c]
        };
        let back = backend(id)?;
        let cols = back.get_size().0 as usize;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let vis = self.visible();
        let dur = self.duration(&vis);
        let first = vis.first().map(|&i| &self.layers[i].meta);
        let y_desc = match c {
            ANGLES => format!(
                "angle [{}]",
                first
                    .and_then(|m| m.outputs.first())
                    .map_or("", |s| s.display_unit.as_str())
            ),
            INPUTS => "actuator torque [N·m]".into(),
            COMMANDS => {
                let mut units: Vec<String> = first.map_or(Vec::new(), |m| {
                    m.inputs.iter().map(|s| s.unit.clone()).collect()
                });
                units.dedup();
                format!("command [{}]", units.join(", "))
            }
            _ => "controller signal".into(),
        };
        let x_desc = if c == SIGNALS || c == COMMANDS {
            "t [s]"
        } else {
            ""
        };
        let mut chart = frame(
            &root,
            (0.0, dur),
            self.range(&vis, c).padded(),
            x_desc,
            &y_desc,
            None,
        )?;
        let single = vis.len() == 1;
        let mut buf = std::mem::take(&mut self.buf);
        for &li in &vis {
            let l = &mut self.layers[li];
            let names: Vec<String> = match c {
                ANGLES => l.meta.outputs.iter().map(|s| s.name.clone()).collect(),
                INPUTS => l.meta.torques.iter().map(|s| s.name.clone()).collect(),
                COMMANDS => l
                    .meta
                    .inputs
                    .iter()
                    .map(|s| format!("{} [{}]", s.name, s.unit))
                    .collect(),
                _ => l.meta.signals.clone(),
            };
            for (i, name) in names.iter().enumerate() {
                let color = if single {
                    PALETTE[(i + if c == INPUTS { 2 } else { 0 }) % PALETTE.len()]
                } else {
                    shade(l.color, i)
                };
                // In an overlay the legend names the layer once, at its first series.
                let label = if single {
                    name.clone()
                } else if i == 0 {
                    l.label.clone()
                } else {
                    String::new()
                };
                if c == ANGLES {
                    l.polyline(c, names.len() + i, cols, &mut buf);
                    let rl = if single {
                        format!("{name} ref")
                    } else {
                        String::new()
                    };
                    dashed(&mut chart, &buf, color, rl)?;
                }
                l.polyline(c, i, cols, &mut buf);
                line(&mut chart, &buf, color.stroke_width(2), label)?;
            }
        }
        self.buf = buf;
        finish(&mut chart, &root)
    }

    fn draw_solve(&mut self) -> Result<(), JsValue> {
        let back = backend(&self.ids[SOLVE])?;
        let cols = back.get_size().0 as usize;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let vis = self.visible();
        let dur = self.duration(&vis);
        let (budget, timing, res) = vis.first().map_or((1e3, String::new(), 0.0), |&i| {
            (
                self.layers[i].meta.budget_us,
                self.layers[i].meta.timing.clone(),
                self.layers[i].meta.resolution_us,
            )
        });
        // A reading below the clock's resolution (0 included) has no value to plot: such
        // solves are marked on the axis floor as a separate, labelled series.
        let below = move |v: f64| v < res || v <= 0.0;
        let log = self.log;
        let tf = move |v: f64| if log { v.max(1e-3).log10() } else { v };
        let (lo, hi) = self.range(&vis, SOLVE).padded();
        let hi = hi.max(budget * 1.1);
        let lo = if log {
            (lo.max(2e-3).max(res) * 0.5).min(budget)
        } else {
            0.0
        };
        let fmt_log = |v: &f64| log_label(v);
        let fmt_lin = |v: &f64| format!("{v:.0}");
        let fmt: &dyn Fn(&f64) -> String = if log { &fmt_log } else { &fmt_lin };
        let mut chart = frame(
            &root,
            (0.0, dur),
            (tf(lo), tf(hi)),
            "t [s]",
            if log {
                "solve [µs, log]"
            } else {
                "solve [µs]"
            },
            Some(fmt),
        )?;
        let single = vis.len() == 1;
        let mut buf = std::mem::take(&mut self.buf);
        let mut drawn = SolveDrawn {
            min_plotted_us: f64::INFINITY,
            resolution_us: res,
            ..Default::default()
        };
        for &li in &vis {
            let l = &mut self.layers[li];
            l.polyline(SOLVE, 0, cols, &mut buf);
            // The two series, and what the chart records of them, from one split.
            let (values, lows): (Vec<(f64, f64)>, Vec<(f64, f64)>) =
                buf.iter().partition(|p| !below(p.1));
            drawn.plotted += values.len();
            drawn.below += lows.len();
            drawn.min_plotted_us = values.iter().fold(drawn.min_plotted_us, |m, p| m.min(p.1));
            let color = if single { PALETTE[0] } else { l.color };
            let label = if single {
                format!("solve time ({timing})")
            } else {
                l.label.clone()
            };
            chart
                .draw_series(
                    values
                        .iter()
                        .map(|&(t, y)| Circle::new((t, tf(y)), 1, color.filled())),
                )
                .map_err(draw_err)?
                .label(label.clone())
                .legend(move |(x, y)| Circle::new((x + 7, y), 3, color.filled()));
            drawn.legend.push(label);
            if !lows.is_empty() {
                let floor = tf(lo);
                let label = if res > 0.0 {
                    format!("below the clock's resolution ({res:.1} µs): not a value")
                } else {
                    "below the clock's resolution: not a value".to_string()
                };
                drawn.legend.push(label.clone());
                chart
                    .draw_series(
                        lows.iter().map(|&(t, _)| {
                            TriangleMarker::new((t, floor), 3, color.mix(0.6).filled())
                        }),
                    )
                    .map_err(draw_err)?
                    .label(label)
                    .legend(move |(x, y)| {
                        TriangleMarker::new((x + 7, y), 3, color.mix(0.6).filled())
                    });
            }
            // Pauses of the machine: measured, shown, not the controller's deadline misses.
            l.polyline(SOLVE, 1, cols, &mut buf);
            if buf.iter().any(|p| p.1.is_finite()) {
                // Outside the palette, so that no layer is mistaken for it.
                let pause_c = RGBColor(190, 0, 190);
                chart
                    .draw_series(
                        buf.iter()
                            .filter(|p| p.1.is_finite() && !below(p.1))
                            .map(|&(t, y)| Cross::new((t, tf(y)), 4, pause_c.stroke_width(2))),
                    )
                    .map_err(draw_err)?
                    .label("pause of the browser or machine: not a deadline miss")
                    .legend(move |(x, y)| Cross::new((x + 7, y), 4, pause_c.stroke_width(2)));
            }
        }
        self.buf = buf;
        self.solve_drawn = drawn;
        let budget_line = [(0.0, tf(budget)), (dur, tf(budget))];
        line(
            &mut chart,
            &budget_line,
            PALETTE[1].stroke_width(2),
            format!("budget: control period {budget:.0} µs"),
        )?;
        finish(&mut chart, &root)
    }

    fn draw_phase(&mut self) -> Result<(), JsValue> {
        let root = backend(&self.ids[3])?.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let vis = self.visible();
        let (rx, ry) = vis.iter().fold((Range::EMPTY, Range::EMPTY), |(a, b), &i| {
            (
                a.join(self.layers[i].phase_range.0),
                b.join(self.layers[i].phase_range.1),
            )
        });
        let units = vis.first().map_or(("", ""), |&i| {
            let m = &self.layers[i].meta;
            let j = m.joints.first().copied().unwrap_or([0, 0]);
            (
                m.states.get(j[0]).map_or("", |s| s.display_unit.as_str()),
                m.states.get(j[1]).map_or("", |s| s.display_unit.as_str()),
            )
        });
        let (xd, yd) = (
            format!("angle θ [{}]", units.0),
            format!("rate θ̇ [{}]", units.1),
        );
        let mut chart = frame(&root, rx.padded(), ry.padded(), &xd, &yd, None)?;
        let single = vis.len() == 1;
        for &li in &vis {
            let l = &self.layers[li];
            for (j, path) in l.phase.iter().enumerate() {
                let color = if single {
                    PALETTE[j % PALETTE.len()]
                } else {
                    shade(l.color, j)
                };
                let name = l
                    .meta
                    .outputs
                    .get(j)
                    .map_or(format!("joint {j}"), |s| s.name.clone());
                let label = if single {
                    name
                } else if j == 0 {
                    l.label.clone()
                } else {
                    String::new()
                };
                line(&mut chart, path.points(), color.stroke_width(1), label)?;
            }
        }
        finish(&mut chart, &root)
    }

    fn draw_xy(&mut self) -> Result<(), JsValue> {
        let back = backend(&self.ids[3])?;
        let (w, h) = back.get_size();
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let vis: Vec<usize> = self
            .visible()
            .into_iter()
            .filter(|&i| self.layers[i].meta.has_tip)
            .collect();
        let (rx, ry) = vis.iter().fold((Range::EMPTY, Range::EMPTY), |(a, b), &i| {
            (
                a.join(self.layers[i].xy_range.0),
                b.join(self.layers[i].xy_range.1),
            )
        });
        // Equal scales on both axes (a straight line must look straight): widen the
        // narrower range to the plotting area's aspect ratio.
        let ((x0, x1), (y0, y1)) = (rx.padded(), ry.padded());
        let aspect = (w.saturating_sub(80).max(1)) as f64 / (h.saturating_sub(40).max(1)) as f64;
        let (cx, cy, sx, sy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0, x1 - x0, y1 - y0);
        let (sx, sy) = if sx / sy > aspect {
            (sx, sx / aspect)
        } else {
            (sy * aspect, sy)
        };
        let mut chart = frame(
            &root,
            (cx - sx / 2.0, cx + sx / 2.0),
            (cy - sy / 2.0, cy + sy / 2.0),
            "x [m]",
            "y [m]",
            None,
        )?;
        let single = vis.len() == 1;
        for &li in &vis {
            let l = &self.layers[li];
            let color = if single { PALETTE[0] } else { l.color };
            dashed(
                &mut chart,
                l.tip_ref.points(),
                if single { PALETTE[1] } else { color },
                if single {
                    "reference path".into()
                } else {
                    String::new()
                },
            )?;
            line(
                &mut chart,
                l.tip.points(),
                color.stroke_width(2),
                if single {
                    "tip".into()
                } else {
                    l.label.clone()
                },
            )?;
        }
        finish(&mut chart, &root)
    }
}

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

#[derive(Deserialize)]
struct Point {
    iteration: f64,
    best_cost: f64,
    mean_cost: Option<f64>,
}

/// A tuner's convergence: best cost so far and the iteration's mean cost, log scale.
#[wasm_bindgen]
pub struct ConvergenceChart {
    id: String,
}

#[wasm_bindgen]
impl ConvergenceChart {
    #[wasm_bindgen(constructor)]
    pub fn new(canvas: &str) -> ConvergenceChart {
        ConvergenceChart { id: canvas.into() }
    }

    /// `history`: `[{iteration, best_cost, mean_cost}]` (the tune report's); `total`: the
    /// iteration limit, for the axis.
    pub fn draw(&self, history: JsValue, total: f64) -> Result<(), JsValue> {
        let h: Vec<Point> =
            serde_wasm_bindgen::from_value(history).map_err(|e| plain_err("chart", e))?;
        let root = backend(&self.id)?.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let lg = |v: f64| v.max(1e-12).log10();
        let mut r = Range::EMPTY;
        for p in &h {
            r.add(lg(p.best_cost));
            if let Some(m) = p.mean_cost {
                r.add(lg(m));
            }
        }
        let (lo, hi) = r.padded();
        let fmt = |v: &f64| {
            let x = 10f64.powf(*v);
            if (1e-2..1e5).contains(&x.abs()) {
                format!("{}", (x * 1000.0).round() / 1000.0)
            } else {
                format!("{x:.1e}")
            }
        };
        let mut chart = frame(
            &root,
            (0.0, total.max(1.0)),
            (lo, hi),
            "iteration",
            "cost [log]",
            Some(&fmt),
        )?;
        let best: Vec<(f64, f64)> = h.iter().map(|p| (p.iteration, lg(p.best_cost))).collect();
        let mean: Vec<(f64, f64)> = h
            .iter()
            .filter_map(|p| p.mean_cost.map(|m| (p.iteration, lg(m))))
            .collect();
        line(
            &mut chart,
            &mean,
            PALETTE[8].stroke_width(1),
            "mean of the iteration's candidates".into(),
        )?;
        line(
            &mut chart,
            &best,
            PALETTE[0].stroke_width(2),
            "best so far".into(),
        )?;
        finish(&mut chart, &root)
    }
}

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
        let titled = root
            .titled(&s.title, ("sans-serif", 13))
            .map_err(draw_err)?;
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
                PALETTE[ser.color % PALETTE.len()].stroke_width(2),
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
            .caption(&s.title, ("sans-serif", 14))
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(if two { 64 } else { 12 })
            .build_cartesian_2d(-0.5..(nx as f64 - 0.5), -0.5..(ny as f64 - 0.5))
            .map_err(draw_err)?;
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh()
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
        let hold = RGBColor(44, 160, 44);
        let fail = RGBColor(235, 235, 235);
        let none = RGBColor(200, 200, 200);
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
                            RGBColor(120, 120, 120).stroke_width(1),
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
        let edge = BLACK.stroke_width(3);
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
            let red = RGBColor(214, 39, 40).stroke_width(3);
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
