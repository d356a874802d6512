//! Sweeps: where in the range of its unstated parameters a claim holds.
//!
//! A claim names the unstated parameters it depends on ([`super::claims::SweepAxis`]: a key,
//! a plausible range and why). A sweep lays an N-point grid over each (one or two axes,
//! log-spaced where the axis says so), runs the variants the claim reads with each cell's
//! values appended to their overrides, and evaluates the claim's verdict per cell. The
//! result is the grid: `{claim, params: [{key, values}], holds: [[bool]], ours: [[number]]}`,
//! rows along the first axis, columns along the second (one row for a 1-D sweep). The page
//! draws it as a heatmap with the region where the claim holds outlined and the default
//! marked.
//!
//! Like an experiment, a sweep is two pure steps around any evaluator: [`cells`] gives every
//! cell's jobs, the caller runs them (threads, workers), and [`assemble`] builds the grid.

use super::claims::{self, Claim, SweepAxis, Verdict};
use super::{Experiment, Job, Outcome};
use crate::params::ConfigError;
use serde_json::{json, Value};

/// The largest grid a sweep may have per axis (a 2-D sweep runs N² cells).
pub const MAX_GRID: usize = 41;

/// The experiment and claim with this id.
pub fn find_claim(id: &str) -> Result<(&'static Experiment, &'static Claim), ConfigError> {
    for e in super::EXPERIMENTS {
        if let Some(c) = e.claims.iter().find(|c| c.id == id) {
            return Ok((e, c));
        }
    }
    Err(ConfigError::new(
        "claim",
        format!("unknown claim '{id}' (control-playground claims lists them)"),
    ))
}

/// The grid's values along one axis: n points from lo to hi, evenly spaced (in log10 for a
/// log axis), the ends exact.
pub fn axis_values(a: &SweepAxis, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![a.lo];
    }
    (0..n)
        .map(|i| {
            // Both ends as given: 10^log10(lo) is not lo in general (0.03 came back as
            // 0.029999999999999995, a grid point just outside the plausible range).
            if i == 0 {
                return a.lo;
            }
            if i == n - 1 {
                return a.hi;
            }
            let u = i as f64 / (n - 1) as f64;
            if a.log {
                let (l, h) = (crate::math::log10(a.lo), crate::math::log10(a.hi));
                crate::math::exp10(l + u * (h - l))
            } else {
                a.lo + u * (a.hi - a.lo)
            }
        })
        .collect()
}

/// One cell of the grid: its indices (row, column) and its overrides.
#[derive(Clone, Debug)]
pub struct Cell {
    pub index: (usize, usize),
    pub set: Vec<(String, String)>,
    pub jobs: Vec<Job>,
}

/// `KEY=value` for an axis (several for tied keys `plant.a=plant.b`).
fn assign(a: &SweepAxis, v: f64) -> Vec<(String, String)> {
    a.key
        .split('=')
        .map(|k| (k.trim().to_string(), format!("{v}")))
        .collect()
}

/// Check a grid size and the claim's axes.
pub fn check(claim: &Claim, grid: usize) -> Result<(), ConfigError> {
    if claim.sweep.is_empty() {
        return Err(ConfigError::new(
            "claim",
            format!("'{}' declares no unstated parameters to sweep", claim.id),
        ));
    }
    if !(2..=MAX_GRID).contains(&grid) {
        return Err(ConfigError::new(
            "--grid",
            format!("expected 2 to {MAX_GRID} points per axis, got {grid}"),
        ));
    }
    Ok(())
}

/// Every cell's jobs: the variants the claim reads, with `extra` overrides (the user's) and
/// then the cell's values. A key a variant does not have is an error naming it.
pub fn cells(
    exp: &Experiment,
    claim: &Claim,
    grid: usize,
    extra: &[(String, String)],
) -> Result<Vec<Cell>, ConfigError> {
    check(claim, grid)?;
    let wanted = claim.ours.variants();
    if let Some(t) = exp
        .tuning
        .iter()
        .find(|t| t.apply_to.iter().any(|l| wanted.contains(l)))
    {
        return Err(ConfigError::new(
            "claim",
            format!(
                "'{}' reads a variant tuned by the search '{}'; a sweep would rerun that search in every cell",
                claim.id, t.label
            ),
        ));
    }
    let axes: Vec<(&SweepAxis, Vec<f64>)> = claim
        .sweep
        .iter()
        .take(2)
        .map(|a| (a, axis_values(a, grid)))
        .collect();
    let (rows, cols) = (axes[0].1.len(), axes.get(1).map_or(1, |a| a.1.len()));
    let mut out = Vec::new();
    for i in 0..rows {
        for j in 0..cols {
            let mut set = assign(axes[0].0, axes[0].1[i]);
            if let Some((a, vs)) = axes.get(1) {
                set.extend(assign(a, vs[j]));
            }
            // Each variant gets the cell's values it has (an MPC's weight is not the PI's).
            let mut jobs = Vec::new();
            for label in &wanted {
                let v = exp
                    .variants
                    .iter()
                    .find(|v| v.label == *label)
                    .ok_or_else(|| {
                        ConfigError::new(
                            "claim",
                            format!("'{}' reads no variant '{label}'", claim.id),
                        )
                    })?;
                let base = super::variant_config(exp, v, extra);
                let own: Vec<(String, String)> = set
                    .iter()
                    .filter(|(k, _)| base.param(k).is_ok())
                    .cloned()
                    .collect();
                let all: Vec<(String, String)> = extra.iter().cloned().chain(own).collect();
                jobs.extend(super::jobs_of(exp, &all, &[], &|w| w.label == *label)?);
            }
            for (k, _) in &set {
                let used = wanted.iter().any(|label| {
                    exp.variants
                        .iter()
                        .find(|v| v.label == *label)
                        .is_some_and(|v| super::variant_config(exp, v, extra).param(k).is_ok())
                });
                if !used {
                    return Err(ConfigError::new(
                        k.as_str(),
                        format!("no variant that '{}' reads has this parameter", claim.id),
                    ));
                }
            }
            jobs.sort_by_key(|j| j.variant);
            out.push(Cell {
                index: (i, j),
                set,
                jobs,
            });
        }
    }
    Ok(out)
}

/// The grid from each cell's outcomes (in the cells' job order), or the error that kept a
/// cell's runs from being built (a design that fails there: the claim does not hold there, and
/// the cell is listed under `errors`).
pub fn assemble(
    exp: &Experiment,
    claim: &Claim,
    grid: usize,
    extra: &[(String, String)],
    cells: &[Cell],
    outcomes: &[Result<Vec<Outcome>, String>],
) -> Value {
    let axes: Vec<Value> = claim
        .sweep
        .iter()
        .take(2)
        .map(|a| {
            json!({"key": a.key, "values": axis_values(a, grid), "log": a.log, "why": a.why,
                   "default": default_value(exp, claim, a, extra)})
        })
        .collect();
    let cols = if axes.len() > 1 { grid } else { 1 };
    let rows = grid;
    let mut holds = vec![vec![false; cols]; rows];
    let mut ours = vec![vec![Value::Null; cols]; rows];
    let mut errors = Vec::new();
    for (c, outs) in cells.iter().zip(outcomes) {
        let outs = match outs {
            Ok(o) => o,
            Err(e) => {
                errors.push(json!({"cell": [c.index.0, c.index.1], "set": c.set, "error": e}));
                continue;
            }
        };
        let report = super::summarise(exp, &c.jobs, outs);
        let (v, x, _) = claims::verdict(claim, &report);
        holds[c.index.0][c.index.1] = v == Verdict::Holds;
        ours[c.index.0][c.index.1] = json!(x);
    }
    // A 1-D sweep is one row along its axis.
    let (holds, ours): (Value, Value) = if cols == 1 {
        (
            json!([holds.iter().map(|r| r[0]).collect::<Vec<_>>()]),
            json!([ours.iter().map(|r| r[0].clone()).collect::<Vec<_>>()]),
        )
    } else {
        (json!(holds), json!(ours))
    };
    json!({
        "claim": claim.id,
        "experiment": exp.id,
        "statement": claim.statement,
        "paper_text": claim.paper_text,
        "unit": claim.unit,
        "params": axes,
        "holds": holds,
        "ours": ours,
        "errors": errors,
    })
}

/// The value an axis's parameter has in the run the claim reads (its first variant that has
/// it, with `extra`), where the page marks the default.
fn default_value(
    exp: &Experiment,
    claim: &Claim,
    a: &SweepAxis,
    extra: &[(String, String)],
) -> Option<f64> {
    let key = a.key.split('=').next()?.trim();
    claim.ours.variants().iter().find_map(|label| {
        let v = exp.variants.iter().find(|v| v.label == *label)?;
        let (_, _, value) = super::variant_config(exp, v, extra).param(key).ok()?;
        value.split(',').next()?.trim().parse::<f64>().ok()
    })
}

/// A sweep run on this thread (tests and callers without threads).
pub fn run_serial(
    exp: &Experiment,
    claim: &Claim,
    grid: usize,
    extra: &[(String, String)],
) -> Result<Value, ConfigError> {
    let cs = cells(exp, claim, grid, extra)?;
    let mut outs = Vec::new();
    for c in &cs {
        outs.push(
            c.jobs
                .iter()
                .map(|j| super::run_job(exp, j).map(|r| Outcome::of(&r, false)))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| e.to_string()),
        );
    }
    Ok(assemble(exp, claim, grid, extra, &cs, &outs))
}

#[cfg(test)]
mod tests {
    use super::super::claims::{Expect, Ours, Role, Tolerance};
    use super::super::{Column, Variant};
    use super::*;

    const V: &[Variant] = &[
        Variant {
            label: "pid",
            plant: "soft-joint",
            controller: "pid",
            scenario: "step",
            set: &[],
            seeds: &[],
        },
        Variant {
            label: "other",
            plant: "soft-joint",
            controller: "pid",
            scenario: "step",
            set: &[],
            seeds: &[],
        },
    ];
    const COLS: &[Column] = &[
        Column {
            key: "kp",
            label: "kp",
            value: "params.controller.kp.0",
            unit: "",
            scale: 1.0,
        },
        Column {
            key: "ki",
            label: "ki",
            value: "params.controller.ki.0",
            unit: "",
            scale: 1.0,
        },
    ];
    const AX_KP: SweepAxis = SweepAxis {
        key: "controller.kp",
        lo: 1.0,
        hi: 10.0,
        log: false,
        why: "test",
    };
    const AX_KI: SweepAxis = SweepAxis {
        key: "controller.ki",
        lo: 1.0,
        hi: 10.0,
        log: false,
        why: "test",
    };
    const ABOVE: Claim = Claim {
        id: "test.kp_above",
        source: "Fig. 1",
        statement: "kp above 5.5",
        paper: Expect::Above(5.5),
        paper_text: "> 5.5",
        unit: "",
        ours: Ours::Value(("pid", "kp")),
        tolerance: Tolerance::EXACT,
        role: Role::Prediction,
        reason: None,
        sweep: &[AX_KP],
    };
    const BELOW: Claim = Claim {
        id: "test.kp_below_ki",
        ours: Ours::Ratio(("pid", "kp"), ("pid", "ki")),
        paper: Expect::Below(1.0),
        sweep: &[AX_KP, AX_KI],
        ..ABOVE
    };
    const EXP: Experiment = Experiment {
        id: "test-sweep",
        title: "",
        paper: "",
        reproduces: "",
        explanation: "",
        set: &[("sim.duration", "0.01")],
        variants: V,
        columns: COLS,
        paper_values: &[],
        charts: &[],
        bars: &[],
        tuning: &[],
        claims: &[ABOVE, BELOW],
    };

    /// A synthetic claim whose region is known exactly: kp > 5.5 on kp = 1, 2, …, 10 holds
    /// from 6 on; kp / ki < 1 on the 10 × 10 grid holds strictly above the diagonal. Only
    /// the variant the claim reads runs.
    #[test]
    fn a_sweep_marks_the_known_region_exactly() {
        let cs = cells(&EXP, &ABOVE, 10, &[]).unwrap();
        assert!(cs.iter().all(|c| c.jobs.len() == 1), "only 'pid' runs");
        let g = run_serial(&EXP, &ABOVE, 10, &[]).unwrap();
        assert_eq!(
            g["params"][0]["values"],
            json!([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0])
        );
        let want: Vec<bool> = (1..=10).map(|k| k >= 6).collect();
        assert_eq!(g["holds"], json!([want]));
        assert_eq!(g["ours"][0][3], json!(4.0));
        // The default is the value the unswept run has (the PID's own kp).
        let kp = super::super::variant_config(&EXP, &V[0], &[])
            .param("controller.kp")
            .unwrap()
            .2;
        assert_eq!(
            g["params"][0]["default"],
            json!(kp.split(',').next().unwrap().parse::<f64>().unwrap())
        );

        let g = run_serial(&EXP, &BELOW, 10, &[]).unwrap();
        for i in 0..10 {
            for j in 0..10 {
                assert_eq!(
                    g["holds"][i][j],
                    json!(i < j),
                    "kp = {}, ki = {}",
                    i + 1,
                    j + 1
                );
            }
        }
    }

    #[test]
    fn axes_and_bad_grids() {
        let log = SweepAxis {
            key: "plant.a=plant.b",
            lo: 1.0,
            hi: 100.0,
            log: true,
            why: "",
        };
        let v = axis_values(&log, 3);
        assert_eq!(v[0], 1.0);
        assert!((v[1] - 10.0).abs() < 1e-12);
        assert_eq!(v[2], 100.0);
        // Ends whose log10 does not round-trip (paper 1's motor axis) are still the ends.
        let motor = SweepAxis {
            lo: 0.03,
            hi: 0.3,
            ..log
        };
        let v = axis_values(&motor, 5);
        assert_eq!((v[0], v[4]), (0.03, 0.3));
        assert!(v.windows(2).all(|w| w[0] < w[1]), "{v:?}");
        assert_eq!(
            assign(&log, 2.5),
            vec![
                ("plant.a".into(), "2.5".into()),
                ("plant.b".into(), "2.5".into())
            ]
        );
        assert_eq!(cells(&EXP, &ABOVE, 1, &[]).unwrap_err().field, "--grid");
        assert_eq!(cells(&EXP, &ABOVE, 1000, &[]).unwrap_err().field, "--grid");
        let none = Claim {
            sweep: &[],
            ..ABOVE
        };
        assert_eq!(cells(&EXP, &none, 5, &[]).unwrap_err().field, "claim");
        assert_eq!(find_claim("nope").unwrap_err().field, "claim");
    }
}
