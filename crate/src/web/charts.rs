//! The page's three charts, drawn with plotters-canvas on the main thread, sharing one time
//! axis [0, duration]: joint angles against references, actuator commands, and solve time per
//! control step with the control-period budget as a line (linear or log scale). Series are
//! min/max-decimated to the canvas width (crate::chart), so redraws stay within a frame.

use super::{plain_err, RunMeta};
use crate::chart::decimate;
use crate::sim::trace::TraceSlice;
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
    data: TraceSlice,
    log: bool,
    buf: Vec<(f64, f64)>,
    /// Which charts have new data since their last draw.
    dirty: [bool; 3],
}

fn draw_err<E: std::fmt::Debug>(e: E) -> JsValue {
    plain_err("chart", format!("{e:?}"))
}

/// Range of the finite values over all series, padded by 5 %, never empty.
fn y_range<'a>(series: impl Iterator<Item = &'a Vec<f64>>, scale: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for v in s.iter().filter(|v| v.is_finite()) {
            lo = lo.min(v * scale);
            hi = hi.max(v * scale);
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-6 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

#[wasm_bindgen]
impl Charts {
    /// Canvas ids of the three charts and the run's meta (from `WebRun.meta()`).
    #[wasm_bindgen(constructor)]
    pub fn new(angles: &str, inputs: &str, solve: &str, meta: JsValue) -> Result<Charts, JsValue> {
        let meta: RunMeta =
            serde_wasm_bindgen::from_value(meta).map_err(|e| plain_err("chart", e))?;
        let data = TraceSlice {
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
        })
    }

    /// Add a batch from the worker (`WebRun.take_batch()`).
    pub fn append(&mut self, batch: JsValue) -> Result<(), JsValue> {
        let b = super::batch_from_js(&batch)?;
        if b.t.is_empty() {
            return Ok(());
        }
        let d = &mut self.data;
        d.t.extend_from_slice(&b.t);
        for (dst, src) in [
            (&mut d.state, &b.state),
            (&mut d.output, &b.output),
            (&mut d.reference, &b.reference),
            (&mut d.input, &b.input),
        ] {
            for (c, s) in dst.iter_mut().zip(src) {
                c.extend_from_slice(s);
            }
        }
        d.solve_time_us.extend_from_slice(&b.solve_time_us);
        d.iterations.extend_from_slice(&b.iterations);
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
    fn backend(&self, i: usize) -> Result<CanvasBackend, JsValue> {
        CanvasBackend::new(&self.ids[i])
            .ok_or_else(|| plain_err("chart", format!("no canvas '{}'", self.ids[i])))
    }

    fn draw_angles(&mut self) -> Result<(), JsValue> {
        let back = self.backend(0)?;
        let cols = back.get_size().0 as usize;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let m = &self.meta;
        let scale = m.outputs.first().map_or(1.0, |s| s.display_scale);
        let unit = m
            .outputs
            .first()
            .map_or("", |s| s.display_unit.as_str())
            .to_string();
        let (lo, hi) = y_range(self.data.output.iter().chain(&self.data.reference), scale);
        let mut chart = ChartBuilder::on(&root)
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(52)
            .build_cartesian_2d(0.0..m.duration.max(1e-9), lo..hi)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .y_desc(format!("angle [{unit}]"))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        for (i, s) in m.outputs.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            decimate(
                &self.data.t,
                &self.data.reference[i],
                0.0,
                m.duration,
                cols,
                &mut self.buf,
            );
            let pts: Vec<_> = self.buf.iter().map(|&(t, y)| (t, y * scale)).collect();
            chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, c.mix(0.7).stroke_width(1)))
                .map_err(draw_err)?
                .label(format!("{} ref", s.name))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], c.mix(0.6)));
            decimate(
                &self.data.t,
                &self.data.output[i],
                0.0,
                m.duration,
                cols,
                &mut self.buf,
            );
            let pts: Vec<_> = self.buf.iter().map(|&(t, y)| (t, y * scale)).collect();
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(draw_err)?
                .label(s.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 14, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)
    }

    fn draw_inputs(&mut self) -> Result<(), JsValue> {
        let back = self.backend(1)?;
        let cols = back.get_size().0 as usize;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let m = &self.meta;
        let (lo, hi) = y_range(self.data.input.iter(), 1.0);
        let units: Vec<&str> = m.inputs.iter().map(|s| s.unit.as_str()).collect();
        let mut uniq = units.clone();
        uniq.dedup();
        let mut chart = ChartBuilder::on(&root)
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(52)
            .build_cartesian_2d(0.0..m.duration.max(1e-9), lo..hi)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .y_desc(format!("command [{}]", uniq.join(", ")))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        for (i, s) in m.inputs.iter().enumerate() {
            let c = COLORS[(i + 2) % COLORS.len()];
            decimate(
                &self.data.t,
                &self.data.input[i],
                0.0,
                m.duration,
                cols,
                &mut self.buf,
            );
            chart
                .draw_series(LineSeries::new(self.buf.iter().copied(), c.stroke_width(2)))
                .map_err(draw_err)?
                .label(format!("{} [{}]", s.name, s.unit))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 14, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)
    }

    fn draw_solve(&mut self) -> Result<(), JsValue> {
        let back = self.backend(2)?;
        let cols = back.get_size().0 as usize;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let m = &self.meta;
        // Steps where no solve ran (controller busy) are not measurements: leave gaps.
        let times: Vec<f64> = self
            .data
            .solve_time_us
            .iter()
            .zip(&self.data.iterations)
            .map(|(&s, &i)| if i > 0 { s } else { f64::NAN })
            .collect();
        let tf = |v: f64| if self.log { v.max(1e-3).log10() } else { v };
        let (mut lo, mut hi) = y_range(std::iter::once(&times), 1.0);
        hi = hi.max(m.budget_us * 1.1);
        lo = if self.log {
            (lo.max(2e-3) * 0.5).min(m.budget_us)
        } else {
            0.0
        };
        let (ylo, yhi) = (tf(lo), tf(hi));
        let log = self.log;
        let mut chart = ChartBuilder::on(&root)
            .margin(6)
            .x_label_area_size(34)
            .y_label_area_size(52)
            .build_cartesian_2d(0.0..m.duration.max(1e-9), ylo..yhi.max(ylo + 1e-9))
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
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        decimate(&self.data.t, &times, 0.0, m.duration, cols, &mut self.buf);
        let pts: Vec<_> = self.buf.iter().map(|&(t, y)| (t, tf(y))).collect();
        let blue = COLORS[0];
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 1, blue.filled())))
            .map_err(draw_err)?
            .label(format!("solve time ({})", m.timing))
            .legend(move |(x, y)| Circle::new((x + 7, y), 3, blue.filled()));
        let red = COLORS[1];
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, tf(m.budget_us)), (m.duration, tf(m.budget_us))],
                red.stroke_width(2),
            ))
            .map_err(draw_err)?
            .label(format!("budget: control period {:.0} µs", m.budget_us))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], red.stroke_width(2)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)
    }
}
