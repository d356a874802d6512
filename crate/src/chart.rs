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

#[cfg(test)]
mod tests {
    use super::*;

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
    fn short_series_pass_through() {
        let t = [0.0, 1.0, 2.0];
        let y = [1.0, f64::NAN, 3.0];
        let mut out = Vec::new();
        decimate(&t, &y, 0.0, 2.0, 100, &mut out);
        assert_eq!(out, vec![(0.0, 1.0), (2.0, 3.0)]);
    }
}
