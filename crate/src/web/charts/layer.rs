//! One run on the time-series charts ([`super::Charts`]): its meta, its series decimated to
//! the canvas width (and kept finer for redraws at another width), its value ranges and its
//! 2-D paths (phase planes, the tip).

use super::super::RunMeta;
use super::Range;
use crate::chart::{Decimator, Thinner};
use crate::sim::Trace;
use plotters::style::RGBColor;

/// Points kept per 2-D path.
const PATH_POINTS: usize = 4000;
/// Columns of the decimation a layer keeps per series (min and max of each): a redraw at
/// another width is decimated from it, exactly where the widths nest (chart::tests). 4096
/// exceeds any plot's width in device pixels (a 1400-px-wide window at 2× is ~2 600) and
/// costs at most 229 KB per series (about 3 MB for a layer of a two-joint arm).
const FINE_COLUMNS: usize = 4096;

/// Time-series charts by index.
pub(super) const ANGLES: usize = 0;
pub(super) const INPUTS: usize = 1;
pub(super) const SOLVE: usize = 2;
pub(super) const SIGNALS: usize = 3;
/// The actuator commands (volts, pressures), drawn in the fourth canvas when chosen; the
/// second canvas shows the actuator torques.
pub(super) const COMMANDS: usize = 4;
pub(super) const SERIES_CHARTS: usize = 5;

pub(super) struct Layer {
    pub(super) id: u32,
    pub(super) label: String,
    pub(super) color: RGBColor,
    pub(super) visible: bool,
    pub(super) meta: RunMeta,
    /// Samples appended so far.
    pub(super) samples: usize,
    /// Decimators per time-series chart and series, at the width last drawn.
    pub(super) dec: [Vec<Decimator>; SERIES_CHARTS],
    /// The same at [`FINE_COLUMNS`]: what a redraw at another width is decimated from, so a
    /// layer keeps no samples (an hour at 1 kHz held 3.6 M of them here, ~0.5 GB).
    pub(super) fine: [Vec<Decimator>; SERIES_CHARTS],
    pub(super) range: [Range; SERIES_CHARTS],
    /// Phase paths per joint (display units), tip path and reference path.
    pub(super) phase: Vec<Thinner>,
    pub(super) tip: Thinner,
    pub(super) tip_ref: Thinner,
    pub(super) phase_range: (Range, Range),
    pub(super) xy_range: (Range, Range),
}

impl Layer {
    pub(super) fn new(id: u32, label: String, color: RGBColor, meta: RunMeta) -> Self {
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
    pub(super) fn feed(&mut self, b: &Trace, tip: Option<(Vec<Vec<f64>>, Vec<Vec<f64>>)>) {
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
    pub(super) fn polyline(&mut self, c: usize, s: usize, cols: usize, buf: &mut Vec<(f64, f64)>) {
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
