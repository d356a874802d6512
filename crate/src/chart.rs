//! Chart data reduction, independent of any drawing backend.
//!
//! Min/max decimation: a long series is reduced to at most two points per pixel column — the
//! smallest and largest sample falling in that column, in the order they occur — so a 60 s
//! run at 1 kHz draws as fast as a short one while every spike stays visible.

/// Append to `out` the decimated polyline of (t, y) over [t0, t1] for `columns` columns.
/// Samples outside [t0, t1] are skipped; non-finite ones break nothing (they are skipped too).
pub fn decimate(t: &[f64], y: &[f64], t0: f64, t1: f64, columns: usize, out: &mut Vec<(f64, f64)>) {
    out.clear();
    let n = t.len().min(y.len());
    if n == 0 || columns == 0 || t1 <= t0 {
        return;
    }
    let width = (t1 - t0) / columns as f64;
    let mut k = 0;
    while k < n {
        if !(t[k] >= t0 && t[k] <= t1) || !y[k].is_finite() {
            k += 1;
            continue;
        }
        let col = (((t[k] - t0) / width) as usize).min(columns - 1);
        let (mut imin, mut imax) = (k, k);
        let mut j = k + 1;
        while j < n && t[j] <= t1 && ((((t[j] - t0) / width) as usize).min(columns - 1)) == col {
            if y[j].is_finite() {
                if y[j] < y[imin] {
                    imin = j;
                }
                if y[j] > y[imax] {
                    imax = j;
                }
            }
            j += 1;
        }
        let (a, b) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((t[a], y[a]));
        if b != a {
            out.push((t[b], y[b]));
        }
        k = j;
    }
}

/// Incremental min/max decimation over a fixed time axis [t0, t1] split into `columns`:
/// each sample updates its column in O(1), so a chart redraw costs O(columns) however long
/// the run. `polyline` gives the same points as [`decimate`] over the samples pushed so far.
/// Columns are allocated as samples reach them: memory grows with the run's progress up to
/// `columns` (56 bytes each), never with its sample count.
#[derive(Clone, Debug)]
pub struct Decimator {
    t0: f64,
    t1: f64,
    width: f64,
    columns: usize,
    /// Per column reached so far: (sample index, t, y) of its min and of its max.
    cols: Vec<Option<[(usize, f64, f64); 2]>>,
    pushed: usize,
}

impl Decimator {
    pub fn new(t0: f64, t1: f64, columns: usize) -> Self {
        let columns = columns.max(1);
        Self {
            t0,
            t1,
            width: ((t1 - t0) / columns as f64).max(f64::MIN_POSITIVE),
            columns,
            cols: Vec::new(),
            pushed: 0,
        }
    }

    pub fn columns(&self) -> usize {
        self.columns
    }

    pub fn push(&mut self, t: f64, y: f64) {
        let k = self.pushed;
        self.pushed += 1;
        if !y.is_finite() || !(t >= self.t0 && t <= self.t1) {
            return;
        }
        let c = (((t - self.t0) / self.width) as usize).min(self.columns - 1);
        if c >= self.cols.len() {
            self.cols.resize(c + 1, None);
        }
        let e = &mut self.cols[c];
        match e {
            None => *e = Some([(k, t, y), (k, t, y)]),
            Some([lo, hi]) => {
                if y < lo.2 {
                    *lo = (k, t, y);
                }
                if y > hi.2 {
                    *hi = (k, t, y);
                }
            }
        }
    }

    /// The decimated polyline, in time order.
    pub fn polyline(&self, out: &mut Vec<(f64, f64)>) {
        out.clear();
        for [lo, hi] in self.cols.iter().flatten() {
            let (a, b) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            out.push((a.1, a.2));
            if b.0 != a.0 {
                out.push((b.1, b.2));
            }
        }
    }
}

/// Keeps at most `cap` points of a long 2-D path (a phase portrait, a tip path) where time
/// decimation does not apply: every k-th point, k doubling (and every other kept point
/// dropped) whenever the buffer fills. O(1) amortised per point, deterministic, and the
/// kept points stay evenly spaced in time.
#[derive(Clone, Debug)]
pub struct Thinner {
    cap: usize,
    stride: usize,
    seen: usize,
    points: Vec<(f64, f64)>,
}

impl Thinner {
    pub fn new(cap: usize) -> Self {
        Self {
            cap: cap.max(2),
            stride: 1,
            seen: 0,
            points: Vec::new(),
        }
    }

    pub fn push(&mut self, x: f64, y: f64) {
        let k = self.seen;
        self.seen += 1;
        if !k.is_multiple_of(self.stride) || !x.is_finite() || !y.is_finite() {
            return;
        }
        self.points.push((x, y));
        if self.points.len() >= self.cap {
            let mut i = 0;
            self.points.retain(|_| {
                i += 1;
                (i - 1) % 2 == 0
            });
            self.stride *= 2;
        }
    }

    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinner_keeps_evenly_spaced_points_within_its_cap() {
        let mut t = Thinner::new(100);
        for k in 0..100_000 {
            t.push(k as f64, 0.0);
        }
        let p = t.points();
        assert!(p.len() < 100 && p.len() >= 50, "{}", p.len());
        assert_eq!(p[0].0, 0.0);
        let d = p[1].0 - p[0].0;
        assert!(p.windows(2).all(|w| w[1].0 - w[0].0 == d), "even spacing");
        // The kept points reach (almost) the end of the path.
        assert!(p.last().unwrap().0 >= 100_000.0 - d);
    }

    #[test]
    fn keeps_extremes_and_bounds_point_count() {
        let n = 60_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let mut y: Vec<f64> = t.iter().map(|t| (t * 3.0).sin()).collect();
        y[12_345] = 50.0; // a one-sample spike
        y[40_000] = -50.0;
        let mut out = Vec::new();
        decimate(&t, &y, 0.0, 60.0, 800, &mut out);
        assert!(out.len() <= 1600, "{}", out.len());
        assert!(out.iter().any(|p| p.1 == 50.0) && out.iter().any(|p| p.1 == -50.0));
        assert!(out.windows(2).all(|w| w[0].0 <= w[1].0), "time order");
        // Every column's true min and max appear.
        let col = 400;
        let (lo, hi) = (col as f64 * 0.075, (col + 1) as f64 * 0.075);
        let inside: Vec<f64> = t
            .iter()
            .zip(&y)
            .filter(|(t, _)| **t >= lo && **t < hi)
            .map(|(_, y)| *y)
            .collect();
        let mx = inside.iter().cloned().fold(f64::MIN, f64::max);
        assert!(out.iter().any(|p| p.1 == mx));
    }

    #[test]
    fn incremental_equals_batch() {
        let n = 20_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| {
                (t * 7.0).sin()
                    + if (t * 100.0) as i64 % 97 == 0 {
                        3.0
                    } else {
                        0.0
                    }
            })
            .collect();
        let mut d = Decimator::new(0.0, 20.0, 640);
        for k in 0..n {
            d.push(t[k], y[k]);
        }
        let (mut a, mut b) = (Vec::new(), Vec::new());
        d.polyline(&mut a);
        decimate(&t, &y, 0.0, 20.0, 640, &mut b);
        assert_eq!(a, b);
    }

    #[test]
    fn short_series_pass_through() {
        let t = [0.0, 1.0, 2.0];
        let y = [1.0, f64::NAN, 3.0];
        let mut out = Vec::new();
        decimate(&t, &y, 0.0, 2.0, 100, &mut out);
        assert_eq!(out, vec![(0.0, 1.0), (2.0, 3.0)]);
    }

    /// A chart re-decimated from a finer decimator's points (as the page's charts do after a
    /// resize, holding no samples) draws the same polyline as decimating the samples, where
    /// the fine columns nest in the coarse ones; and memory follows the columns reached.
    #[test]
    fn redecimating_a_finer_decimation_equals_decimating_the_samples() {
        let n = 200_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(k, t)| (t * 2.3).sin() + if k % 7919 == 0 { 3.0 } else { 0.0 })
            .collect();
        let mut fine = Decimator::new(0.0, 256.0, 4096);
        for k in 0..n {
            fine.push(t[k], y[k]);
        }
        // 200 of 256 s pushed: the columns past t = 200 s are not allocated.
        assert_eq!(fine.cols.len(), 3200);
        let mut pts = Vec::new();
        fine.polyline(&mut pts);
        for cols in [512, 1024, 4096] {
            let mut coarse = Decimator::new(0.0, 256.0, cols);
            for &(tk, yk) in &pts {
                coarse.push(tk, yk);
            }
            let (mut a, mut b) = (Vec::new(), Vec::new());
            coarse.polyline(&mut a);
            decimate(&t, &y, 0.0, 256.0, cols, &mut b);
            assert_eq!(a, b, "{cols} columns");
        }
    }
}
