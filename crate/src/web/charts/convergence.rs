//! A tuner's best and mean cost per iteration, log scale ([`ConvergenceChart`]).

use super::*;
use serde::Deserialize;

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
            MUTED.stroke_width(px(1.0)),
            "mean of the iteration's candidates".into(),
        )?;
        line(
            &mut chart,
            &best,
            PALETTE[0].stroke_width(px(2.0)),
            "best so far".into(),
        )?;
        finish(&mut chart, &root)
    }
}
