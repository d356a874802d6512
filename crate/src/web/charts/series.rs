//! The time-series charts ([`Charts`]): layers of runs over joint angles, actuator torques,
//! solve times and the student's fourth chart (see the module above).

use super::super::{ser, RunMeta};
use super::layer::{Layer, ANGLES, COMMANDS, INPUTS, SIGNALS, SOLVE};
use super::*;
use serde::Serialize;

/// The fourth chart.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Extra {
    None,
    Phase,
    Xy,
    Signals,
    Commands,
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
    /// Each canvas's key as last drawn (angles, inputs, solve, extra): the page draws it
    /// under the chart.
    keys: [Vec<Key>; 4],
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
            keys: Default::default(),
        }
    }

    /// The chart model's keys as last drawn, `{angles, inputs, solve, extra}`, each a list of
    /// `{label, color, mark}` ([`Key`]): what each chart shows besides the runs, which the
    /// page's shared legend keys in their own colours ([`palette`]).
    pub fn keys(&self) -> Result<JsValue, JsValue> {
        let [a, i, s, e] = &self.keys;
        ser(&serde_json::json!({ "angles": a, "inputs": i, "solve": s, "extra": e }))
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
        let b = super::super::batch_from_js(&batch)?;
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
                .map(|c| super::super::js_f64(&c))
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
            Extra::None => self.keys[3].clear(),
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

    /// One run on the charts and nothing else: its series in palette colours, each keyed
    /// under its chart. With several runs (kept ones, an experiment's variants), each run
    /// keeps its own colour even when it is the only one shown, so that it always matches
    /// its key in the shared legend.
    fn single(&self, vis: &[usize]) -> bool {
        vis.len() == 1 && self.layers.len() == 1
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
        let canvas = c.min(3);
        let back = backend(id)?;
        let cols = back.get_size().0 as usize;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let vis = self.visible();
        let mut keys = Vec::new();
        if vis.is_empty() {
            self.keys[canvas] = keys;
            return empty(
                &root,
                match c {
                    ANGLES => "Joint angles and their references: press Run",
                    INPUTS => "Actuator torques: press Run",
                    COMMANDS => "Actuator commands: press Run",
                    _ => "The controller's signals: press Run",
                },
            );
        }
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
        let single = self.single(&vis);
        let mut most = 0;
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
            most = most.max(names.len());
            for (i, name) in names.iter().enumerate() {
                let color = if single {
                    PALETTE[(i + if c == INPUTS { 2 } else { 0 }) % PALETTE.len()]
                } else {
                    shade(l.color, i)
                };
                // One run: a key per series. An overlay: the shared legend keys the runs.
                if single {
                    keys.push(Key::new(name.clone(), color, "line"));
                }
                if c == ANGLES {
                    l.polyline(c, names.len() + i, cols, &mut buf);
                    dashed(&mut chart, &buf, color, String::new())?;
                }
                l.polyline(c, i, cols, &mut buf);
                line(&mut chart, &buf, color.stroke_width(px(2.0)), String::new())?;
            }
        }
        if c == ANGLES {
            keys.push(Key::new("dashed: its reference", MUTED, "dash"));
        }
        if !single && most > 1 {
            keys.push(Key::new(
                "later joints or actuators: darker shades of the run's colour",
                shade(MUTED, 1),
                "line",
            ));
        }
        self.keys[canvas] = keys;
        self.buf = buf;
        root.present().map_err(draw_err)
    }

    fn draw_solve(&mut self) -> Result<(), JsValue> {
        let back = backend(&self.ids[SOLVE])?;
        let cols = back.get_size().0 as usize;
        let root = back.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let vis = self.visible();
        if vis.is_empty() {
            self.keys[SOLVE].clear();
            self.solve_drawn = SolveDrawn::default();
            return empty(&root, "Solve time of every control step: press Run");
        }
        let dur = self.duration(&vis);
        let (budget, method, res) = vis.first().map_or((1e3, String::new(), 0.0), |&i| {
            let m = &self.layers[i].meta;
            let method = if m.timing_short.is_empty() {
                m.timing.clone()
            } else {
                m.timing_short.clone()
            };
            (m.budget_us, method, m.resolution_us)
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
        let single = self.single(&vis);
        // Pauses above the scale are drawn at its top, inside the frame.
        let top = tf(hi);
        let mut keys = vec![Key::new(
            if single {
                format!("solve time ({method})")
            } else {
                format!("each run's solve times ({method})")
            },
            if single { PALETTE[0] } else { MUTED },
            "dot",
        )];
        let (mut any_low, mut any_pause) = (false, false);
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
            chart
                .draw_series(
                    values
                        .iter()
                        .map(|&(t, y)| Circle::new((t, tf(y)), px(1.0), color.filled())),
                )
                .map_err(draw_err)?;
            if !lows.is_empty() {
                any_low = true;
                let floor = tf(lo);
                chart
                    .draw_series(
                        lows.iter().map(|&(t, _)| {
                            TriangleMarker::new((t, floor), px(3.0), color.filled())
                        }),
                    )
                    .map_err(draw_err)?;
            }
            // Pauses of the machine: measured, shown, not the controller's deadline misses.
            l.polyline(SOLVE, 1, cols, &mut buf);
            let pauses: Vec<(f64, f64)> = buf
                .iter()
                .filter(|p| p.1.is_finite() && !below(p.1))
                .map(|&(t, y)| (t, tf(y).min(top)))
                .collect();
            if !pauses.is_empty() {
                any_pause = true;
                chart
                    .draw_series(
                        pauses
                            .iter()
                            .map(|&p| Cross::new(p, px(4.0), PAUSE.stroke_width(px(2.0)))),
                    )
                    .map_err(draw_err)?;
            }
        }
        if any_low {
            keys.push(Key::new(
                if res > 0.0 {
                    format!("below the clock's resolution ({res:.1} µs): not a value")
                } else {
                    "below the clock's resolution: not a value".to_string()
                },
                MUTED,
                "triangle",
            ));
        }
        if any_pause {
            keys.push(Key::new(
                "pause of the browser or machine, not a deadline miss (at the top when above the scale)",
                PAUSE,
                "cross",
            ));
        }
        let budget_line = [(0.0, tf(budget)), (dur, tf(budget))];
        line(
            &mut chart,
            &budget_line,
            PALETTE[1].stroke_width(px(2.0)),
            String::new(),
        )?;
        keys.push(Key::new(
            format!("budget: control period {budget:.0} µs"),
            PALETTE[1],
            "line",
        ));
        drawn.legend = keys.iter().map(|k| k.label.clone()).collect();
        self.keys[SOLVE] = keys;
        self.buf = buf;
        self.solve_drawn = drawn;
        root.present().map_err(draw_err)
    }

    fn draw_phase(&mut self) -> Result<(), JsValue> {
        let root = backend(&self.ids[3])?.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let vis = self.visible();
        let mut keys = Vec::new();
        if vis.is_empty() {
            self.keys[3] = keys;
            return empty(
                &root,
                "Phase plane, each joint's angle against its rate: press Run",
            );
        }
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
        let single = self.single(&vis);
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
                if single {
                    keys.push(Key::new(name, color, "line"));
                }
                line(
                    &mut chart,
                    path.points(),
                    color.stroke_width(px(1.0)),
                    String::new(),
                )?;
            }
            if !single && l.phase.len() > 1 && keys.is_empty() {
                keys.push(Key::new(
                    "later joints: darker shades of the run's colour",
                    shade(MUTED, 1),
                    "line",
                ));
            }
        }
        self.keys[3] = keys;
        root.present().map_err(draw_err)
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
        if vis.is_empty() {
            self.keys[3].clear();
            return empty(&root, "The tip's path in the plane: press Run");
        }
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
        let single = self.single(&vis);
        for &li in &vis {
            let l = &self.layers[li];
            let color = if single { PALETTE[0] } else { l.color };
            dashed(
                &mut chart,
                l.tip_ref.points(),
                if single { PALETTE[1] } else { color },
                String::new(),
            )?;
            line(
                &mut chart,
                l.tip.points(),
                color.stroke_width(px(2.0)),
                String::new(),
            )?;
        }
        self.keys[3] = if single {
            vec![
                Key::new("tip", PALETTE[0], "line"),
                Key::new("reference path", PALETTE[1], "dash"),
            ]
        } else {
            vec![Key::new("dashed: each run's reference path", MUTED, "dash")]
        };
        root.present().map_err(draw_err)
    }
}
