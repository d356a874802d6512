//! The page's three charts, drawn with plotters-canvas on the main thread, sharing one time
//! axis [0, duration]: joint angles against references, actuator commands, and solve time per
//! control step with the control-period budget as a line (linear or log scale). Series are
//! min/max-decimated to the canvas width (crate::chart), so redraws stay within a frame.

use super::{plain_err, RunMeta};
use crate::chart::Decimator;
use crate::sim::Trace;
use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use wasm_bindgen::prelude::*;

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

#[wasm_bindgen]
pub struct Charts {
    ids: [String; 3],
    meta: RunMeta,
    data: Trace,
    log: bool,
    buf: Vec<(f64, f64)>,
    /// Which charts have new data since their last draw.
    dirty: [bool; 3],
    /// Incremental decimators per chart and series, sized to each canvas's width:
    /// [outputs…, references…], [inputs…], [solve time].
    dec: [Vec<Decimator>; 3],
    /// Running value ranges (display units) per chart.
    range: [(f64, f64); 3],
}

type Chart<'a> = ChartContext<
    'a,
    CanvasBackend,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Time axis over the run's duration, value axis [lo, hi] with its label, light grid: the
/// frame the angle and command charts share.
fn axes<'a>(
    root: &'a DrawingArea<CanvasBackend, plotters::coord::Shift>,
    duration: f64,
    lo: f64,
    hi: f64,
    y_desc: String,
) -> Result<Chart<'a>, JsValue> {
    let mut chart = ChartBuilder::on(root)
        .margin(6)
        .margin_right(18)
        .x_label_area_size(22)
        .y_label_area_size(52)
        .build_cartesian_2d(0.0..duration.max(1e-9), lo..hi)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .y_desc(y_desc)
        .light_line_style(RGBColor(240, 240, 240))
        .max_light_lines(2)
        .x_labels(8)
        .y_labels(6)
        .draw()
        .map_err(draw_err)?;
    Ok(chart)
}

/// A solid line with its legend entry.
fn line(
    chart: &mut Chart,
    pts: &[(f64, f64)],
    style: ShapeStyle,
    label: String,
) -> Result<(), JsValue> {
    chart
        .draw_series(LineSeries::new(pts.iter().copied(), style))
        .map_err(draw_err)?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], style));
    Ok(())
}

/// Legend box, then show the frame.
fn finish(
    chart: &mut Chart,
    root: &DrawingArea<CanvasBackend, plotters::coord::Shift>,
) -> Result<(), JsValue> {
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

#[wasm_bindgen]
impl Charts {
    /// Canvas ids of the three charts and the run's meta (from `WebRun.meta()`).
    #[wasm_bindgen(constructor)]
    pub fn new(angles: &str, inputs: &str, solve: &str, meta: JsValue) -> Result<Charts, JsValue> {
        let meta: RunMeta =
            serde_wasm_bindgen::from_value(meta).map_err(|e| plain_err("chart", e))?;
        let data = Trace {
            state: vec![Vec::new(); meta.states.len()],
            output: vec![Vec::new(); meta.outputs.len()],
            reference: vec![Vec::new(); meta.outputs.len()],
            input: vec![Vec::new(); meta.inputs.len()],
            ..Default::default()
        };
        Ok(Charts {
            ids: [angles.into(), inputs.into(), solve.into()],
            meta,
            data,
            log: false,
            buf: Vec::new(),
            dirty: [true; 3],
            dec: [Vec::new(), Vec::new(), Vec::new()],
            range: [(f64::INFINITY, f64::NEG_INFINITY); 3],
        })
    }

    /// Add a batch from the worker (`WebRun.take_batch()`).
    pub fn append(&mut self, batch: JsValue) -> Result<(), JsValue> {
        let b = super::batch_from_js(&batch)?;
        if b.t.is_empty() {
            return Ok(());
        }
        let start = self.data.t.len();
        self.data.extend(&b);
        self.feed(start);
        self.dirty = [true; 3];
        Ok(())
    }

    pub fn set_log(&mut self, on: bool) {
        if self.log != on {
            self.log = on;
            self.dirty[2] = true;
        }
    }

    /// Number of samples held.
    pub fn len(&self) -> usize {
        self.data.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.data.t.is_empty()
    }

    /// Redraw the charts that changed (all of them if `force`).
    pub fn draw(&mut self, force: bool) -> Result<(), JsValue> {
        if force || self.dirty[0] {
            self.draw_angles()?;
        }
        if force || self.dirty[1] {
            self.draw_inputs()?;
        }
        if force || self.dirty[2] {
            self.draw_solve()?;
        }
        self.dirty = [false; 3];
        Ok(())
    }
}

impl Charts {
    /// Series of chart `c` at sample k, in display units (NaN where there is no value).
    fn value(&self, c: usize, s: usize, k: usize) -> f64 {
        let d = &self.data;
        match c {
            0 => {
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
            1 => d.input[s][k],
            // Steps where no solve ran (controller busy) are not measurements: gaps.
            _ => {
                if d.iterations[k] > 0 {
                    d.solve_time_us[k]
                } else {
                    f64::NAN
                }
            }
        }
    }

    fn series(&self, c: usize) -> usize {
        match c {
            0 => 2 * self.data.output.len(),
            1 => self.data.input.len(),
            _ => 1,
        }
    }

    /// Push samples from `start` on into the decimators and running ranges.
    fn feed(&mut self, start: usize) {
        let n = self.data.t.len();
        for c in 0..3 {
            for s in 0..self.dec[c].len() {
                for k in start..n {
                    let v = self.value(c, s, k);
                    self.dec[c][s].push(self.data.t[k], v);
                }
            }
            let (mut lo, mut hi) = self.range[c];
            for s in 0..self.series(c) {
                for k in start..n {
                    let v = self.value(c, s, k);
                    if v.is_finite() && (c < 2 || v > 0.0) {
                        lo = lo.min(v);
                        hi = hi.max(v);
                    }
                }
            }
            self.range[c] = (lo, hi);
        }
    }

    /// Make chart c's decimators match `cols` pixel columns (rebuilt from the data once
    /// after a resize), then write series s's polyline into `self.buf`.
    fn polyline(&mut self, c: usize, s: usize, cols: usize) {
        if self.dec[c].first().map(|d| d.columns()) != Some(cols) {
            let dur = self.meta.duration.max(1e-9);
            self.dec[c] = (0..self.series(c))
                .map(|_| Decimator::new(0.0, dur, cols))
                .collect();
            let n = self.data.t.len();
            for si in 0..self.series(c) {
                for k in 0..n {
                    let v = self.value(c, si, k);
                    self.dec[c][si].push(self.data.t[k], v);
                }
            }
        }
        self.dec[c][s].polyline(&mut self.buf);
    }

    /// Chart c's value range padded by 5 %, never empty.
    fn padded(&self, c: usize) -> (f64, f64) {
        let (lo, hi) = self.range[c];
        if !(lo <= hi) {
            return (-1.0, 1.0);
        }
        let pad = ((hi - lo) * 0.05).max(1e-6 * hi.abs().max(1.0));
        (lo - pad, hi + pad)
    }

    fn backend(&self, i: usize) -> Result<CanvasBackend, JsValue> {
        CanvasBackend::new(&self.ids[i])
            .ok_or_else(|| plain_err("chart", format!("no canvas '{}'", self.ids[i])))
    }

    fn draw_angles(&mut self) -> Result<(), JsValue> {
        let back = self.backend(0)?;
        let cols = back.get_size().0 as usize;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let unit = self
            .meta
            .outputs
            .first()
            .map_or(String::new(), |s| s.display_unit.clone());
        let names: Vec<String> = self.meta.outputs.iter().map(|s| s.name.clone()).collect();
        let (lo, hi) = self.padded(0);
        let mut chart = axes(&root, self.meta.duration, lo, hi, format!("angle [{unit}]"))?;
        let no = names.len();
        for (i, name) in names.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            self.polyline(0, no + i, cols);
            chart
                .draw_series(DashedLineSeries::new(
                    self.buf.iter().copied(),
                    6,
                    4,
                    c.mix(0.7).stroke_width(1),
                ))
                .map_err(draw_err)?
                .label(format!("{name} ref"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], c.mix(0.6)));
            self.polyline(0, i, cols);
            line(&mut chart, &self.buf, c.stroke_width(2), name.clone())?;
        }
        finish(&mut chart, &root)
    }

    fn draw_inputs(&mut self) -> Result<(), JsValue> {
        let back = self.backend(1)?;
        let cols = back.get_size().0 as usize;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let inputs: Vec<(String, String)> = self
            .meta
            .inputs
            .iter()
            .map(|s| (s.name.clone(), s.unit.clone()))
            .collect();
        let mut units: Vec<String> = inputs.iter().map(|(_, u)| u.clone()).collect();
        units.dedup();
        let (lo, hi) = self.padded(1);
        let y_desc = format!("command [{}]", units.join(", "));
        let mut chart = axes(&root, self.meta.duration, lo, hi, y_desc)?;
        for (i, (name, unit)) in inputs.iter().enumerate() {
            let c = COLORS[(i + 2) % COLORS.len()];
            self.polyline(1, i, cols);
            line(
                &mut chart,
                &self.buf,
                c.stroke_width(2),
                format!("{name} [{unit}]"),
            )?;
        }
        finish(&mut chart, &root)
    }

    fn draw_solve(&mut self) -> Result<(), JsValue> {
        let back = self.backend(2)?;
        let cols = back.get_size().0 as usize;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (budget, timing) = (self.meta.budget_us, self.meta.timing.clone());
        let dur = self.meta.duration.max(1e-9);
        let log = self.log;
        let tf = move |v: f64| if log { v.max(1e-3).log10() } else { v };
        let (lo, hi) = self.padded(2);
        let hi = hi.max(budget * 1.1);
        let lo = if log {
            (lo.max(2e-3) * 0.5).min(budget)
        } else {
            0.0
        };
        let (ylo, yhi) = (tf(lo), tf(hi));
        let mut chart = ChartBuilder::on(&root)
            .margin(6)
            .margin_right(18)
            .x_label_area_size(34)
            .y_label_area_size(52)
            .build_cartesian_2d(0.0..dur, ylo..yhi.max(ylo + 1e-9))
            .map_err(draw_err)?;
        let fmt = move |v: &f64| {
            let x = if log { 10f64.powf(*v) } else { *v };
            if x >= 10.0 || x == 0.0 {
                format!("{x:.0}")
            } else if x >= 1.0 {
                format!("{x:.1}")
            } else {
                format!("{x:.2}")
            }
        };
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(if log {
                "solve [µs, log]"
            } else {
                "solve [µs]"
            })
            .y_label_formatter(&fmt)
            .light_line_style(RGBColor(240, 240, 240))
            .max_light_lines(2)
            .x_labels(8)
            .y_labels(6)
            .draw()
            .map_err(draw_err)?;
        self.polyline(2, 0, cols);
        let blue = COLORS[0];
        chart
            .draw_series(
                self.buf
                    .iter()
                    .map(|&(t, y)| Circle::new((t, tf(y)), 1, blue.filled())),
            )
            .map_err(draw_err)?
            .label(format!("solve time ({timing})"))
            .legend(move |(x, y)| Circle::new((x + 7, y), 3, blue.filled()));
        let budget_line = [(0.0, tf(budget)), (dur, tf(budget))];
        line(
            &mut chart,
            &budget_line,
            COLORS[1].stroke_width(2),
            format!("budget: control period {budget:.0} µs"),
        )?;
        finish(&mut chart, &root)
    }
}
