//! Which number of a run: the metric selectors that tuning objectives and experiment summaries
//! share, so a column in a paper's table and a term of an objective mean the same thing.
//!
//! Grammar: `NAME` or `NAME@WHICH`, where WHICH is an output (or, for `input_energy`, an input)
//! by name (`theta1`, `tm2`) or index (`0`). Without `@`, per-output metrics are summed over
//! the outputs and `input_energy` over the inputs — so `itae,input_energy` is paper 2's
//! eq. (49). Step metrics (paper 4, section 6.1) are first averaged over an output's steps
//! (its `mean_step`), then summed over the outputs that have steps.
//!
//! | name | what |
//! |---|---|
//! | `ise`, `iae`, `itae`, `rms_error`, `max_error`, `mean_abs_error`, `steady_mean_abs_error` | per output (rad, SI; `mean_abs_error` = IAE / duration, `steady_mean_abs_error` the same over the run's second half) |
//! | `rise_time`, `overshoot_pct`, `settling_time`, `steady_state_error`, `oscillations` | per output, mean over steps |
//! | `input_energy` | ∫u² dt per input |
//! | `max_input`, `max_command` | largest \|u\| applied / asked for before the limits, per input (the largest over the inputs without `@`) |
//! | `steady_input` | largest \|u\| applied over the second half of the run, per input (paper 2's "steady torque" amplitude; the largest without `@`) |
//! | `cost` | the run's accumulated cost (`sim.cost_*_weight`) |
//! | `running_cost` | Σ of the controller's own stage cost over the run (paper 1's eq. (12a) accumulated, Fig. 3b) |
//! | `torque_mean_abs`, `torque_share`, `torque_steady_negative_share` | per actuator torque (`tau_p`, `tau_m`): mean \|τ\|, its share of all actuators' ∫\|τ\| (paper 1, Fig. 8a), and the share of the run's second half it is below zero (Fig. 9); summed without `@` |
//! | `signal_mean_abs@NAME`, `signal_max_abs@NAME` | mean / largest \|s\| of a controller signal over the run (paper 4's `P_sum_error`) |
//! | `tip_max_error`, `tip_rms_error` | a planar arm's tip distance to the reference tip (m) |
//! | `solve_time.mean_us`, `.p50_us`, `.p99_us`, `.max_us`, `.deadline_misses` | solve-time statistics |
//! | `solve_time.max_unpaused_us`, `.pauses` | the longest solve that was not a pause of the machine, and how many readings were |
//!
//! Solve times are wall-clock measurements (unless `sim.timing=iterations`), so they are not
//! [`Selector::reproducible`]: summaries may show them, objectives refuse them.

use crate::metrics::{Metrics, StepMeans};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Quantity {
    Ise,
    Iae,
    Itae,
    RmsError,
    MaxError,
    MeanAbsError,
    SteadyMeanAbsError,
    RiseTime,
    OvershootPct,
    SettlingTime,
    SteadyStateError,
    Oscillations,
    InputEnergy,
    MaxInput,
    MaxCommand,
    SteadyInput,
    Cost,
    TipMax,
    TipRms,
    SolveMean,
    SolveP50,
    SolveP99,
    SolveMax,
    SolveMaxUnpaused,
    Pauses,
    DeadlineMisses,
    TorqueMeanAbs,
    TorqueShare,
    TorqueSteadyNegativeShare,
    RunningCost,
    SignalMeanAbs,
    SignalMaxAbs,
}

const NAMES: &[(&str, Quantity)] = &[
    ("ise", Quantity::Ise),
    ("iae", Quantity::Iae),
    ("itae", Quantity::Itae),
    ("rms_error", Quantity::RmsError),
    ("max_error", Quantity::MaxError),
    ("mean_abs_error", Quantity::MeanAbsError),
    ("steady_mean_abs_error", Quantity::SteadyMeanAbsError),
    ("rise_time", Quantity::RiseTime),
    ("overshoot_pct", Quantity::OvershootPct),
    ("settling_time", Quantity::SettlingTime),
    ("steady_state_error", Quantity::SteadyStateError),
    ("oscillations", Quantity::Oscillations),
    ("input_energy", Quantity::InputEnergy),
    ("max_input", Quantity::MaxInput),
    ("max_command", Quantity::MaxCommand),
    ("steady_input", Quantity::SteadyInput),
    ("cost", Quantity::Cost),
    ("tip_max_error", Quantity::TipMax),
    ("tip_rms_error", Quantity::TipRms),
    ("solve_time.mean_us", Quantity::SolveMean),
    ("solve_time.p50_us", Quantity::SolveP50),
    ("solve_time.p99_us", Quantity::SolveP99),
    ("solve_time.max_us", Quantity::SolveMax),
    ("solve_time.max_unpaused_us", Quantity::SolveMaxUnpaused),
    ("solve_time.pauses", Quantity::Pauses),
    ("solve_time.deadline_misses", Quantity::DeadlineMisses),
    ("torque_mean_abs", Quantity::TorqueMeanAbs),
    ("torque_share", Quantity::TorqueShare),
    (
        "torque_steady_negative_share",
        Quantity::TorqueSteadyNegativeShare,
    ),
    ("signal_mean_abs", Quantity::SignalMeanAbs),
    ("signal_max_abs", Quantity::SignalMaxAbs),
    ("running_cost", Quantity::RunningCost),
];

/// Every metric name a selector accepts (for error messages and the page's objective help).
pub fn names() -> Vec<&'static str> {
    NAMES.iter().map(|(n, _)| *n).collect()
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Which {
    All,
    Index(usize),
    Name(String),
}

/// A parsed metric selector.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Selector {
    q: Quantity,
    which: Which,
    text: String,
}

impl Selector {
    /// Parse `NAME[@WHICH]`; the error says what is accepted.
    pub fn parse(s: &str) -> Result<Self, String> {
        let t = s.trim();
        let (name, which) = match t.split_once('@') {
            Some((n, w)) => {
                let w = w.trim();
                if w.is_empty() {
                    return Err(format!("'{t}': expected an output or input after '@'"));
                }
                let which = match w.parse::<usize>() {
                    Ok(i) => Which::Index(i),
                    Err(_) => Which::Name(w.to_string()),
                };
                (n.trim(), which)
            }
            None => (t, Which::All),
        };
        let q = NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, q)| *q)
            .ok_or_else(|| format!("unknown metric '{name}' (known: {})", names().join(", ")))?;
        if which != Which::All && !(q.per_output() || q.per_input()) {
            return Err(format!(
                "'{t}': {name} is one number per run, it takes no '@'"
            ));
        }
        Ok(Self {
            q,
            which,
            text: t.to_string(),
        })
    }

    /// The selector as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// False for wall-clock solve times, which differ from run to run.
    pub fn reproducible(&self) -> bool {
        !matches!(
            self.q,
            Quantity::SolveMean
                | Quantity::SolveP50
                | Quantity::SolveP99
                | Quantity::SolveMax
                | Quantity::SolveMaxUnpaused
                | Quantity::Pauses
                | Quantity::DeadlineMisses
        )
    }

    /// The selected value of a run's metrics; `inputs` names the plant's inputs (for
    /// `input_energy@NAME`). Errors when the run lacks what is asked for (an output that does
    /// not exist, step metrics of a run without steps).
    pub fn value(&self, m: &Metrics, inputs: &[&str]) -> Result<f64, String> {
        let pick = |n: usize, names: &dyn Fn(usize) -> String| -> Result<Vec<usize>, String> {
            match &self.which {
                Which::All => Ok((0..n).collect()),
                Which::Index(i) if *i < n => Ok(vec![*i]),
                Which::Index(i) => {
                    Err(format!("{}: index {i} is out of range (0..{n})", self.text))
                }
                Which::Name(w) => (0..n)
                    .find(|&i| names(i) == *w)
                    .map(|i| vec![i])
                    .ok_or_else(|| {
                        let known: Vec<String> = (0..n).map(names).collect();
                        format!("{}: no '{w}' (known: {})", self.text, known.join(", "))
                    }),
            }
        };
        let st = &m.solve_time;
        Ok(match self.q {
            Quantity::Cost => m.cost,
            Quantity::RunningCost => m.running_cost.ok_or_else(|| {
                format!(
                    "{}: this controller has no stage cost to accumulate",
                    self.text
                )
            })?,
            Quantity::TorqueMeanAbs
            | Quantity::TorqueShare
            | Quantity::TorqueSteadyNegativeShare => {
                let idx = pick(m.torques.len(), &|i| m.torques[i].name.clone())?;
                idx.iter()
                    .map(|&i| match self.q {
                        Quantity::TorqueShare => m.torques[i].share,
                        Quantity::TorqueSteadyNegativeShare => m.torques[i].steady_negative_share,
                        _ => m.torques[i].mean_abs,
                    })
                    .sum()
            }
            Quantity::SignalMeanAbs | Quantity::SignalMaxAbs => {
                if self.which == Which::All {
                    return Err(format!("{}: name the signal after '@'", self.text));
                }
                let idx = pick(m.signals.len(), &|i| m.signals[i].name.clone())?;
                let s = &m.signals[idx[0]];
                if self.q == Quantity::SignalMeanAbs {
                    s.mean_abs
                } else {
                    s.max_abs
                }
            }
            Quantity::TipMax | Quantity::TipRms => {
                let t = m.tip.as_ref().ok_or_else(|| {
                    format!("{}: the plant has no tip (forward kinematics)", self.text)
                })?;
                if self.q == Quantity::TipMax {
                    t.max_error
                } else {
                    t.rms_error
                }
            }
            Quantity::SolveMean => st.mean_us,
            Quantity::SolveP50 => st.p50_us,
            Quantity::SolveP99 => st.p99_us,
            Quantity::SolveMax => st.max_us,
            Quantity::SolveMaxUnpaused => st.max_unpaused_us,
            Quantity::Pauses => st.pauses as f64,
            Quantity::DeadlineMisses => st.deadline_misses as f64,
            Quantity::InputEnergy
            | Quantity::MaxInput
            | Quantity::MaxCommand
            | Quantity::SteadyInput => {
                let col = match self.q {
                    Quantity::InputEnergy => &m.input_energy,
                    Quantity::MaxInput => &m.input_max,
                    Quantity::SteadyInput => &m.input_steady_max,
                    _ => &m.command_max,
                };
                let idx = pick(col.len(), &|i| {
                    inputs.get(i).map_or(i.to_string(), |s| s.to_string())
                })?;
                if self.q == Quantity::InputEnergy {
                    idx.iter().map(|&i| col[i]).sum()
                } else {
                    idx.iter().map(|&i| col[i]).fold(0.0, f64::max)
                }
            }
            q => {
                let idx = pick(m.outputs.len(), &|i| m.outputs[i].name.clone())?;
                if q.per_step() {
                    let with: Vec<&StepMeans> = idx
                        .iter()
                        .filter_map(|&i| m.outputs[i].mean_step.as_ref())
                        .collect();
                    if with.is_empty() {
                        return Err(format!(
                            "{}: the run has no reference steps to measure",
                            self.text
                        ));
                    }
                    with.iter().map(|s| q.of_steps(s)).sum()
                } else {
                    idx.iter()
                        .map(|&i| {
                            let o = &m.outputs[i];
                            match q {
                                Quantity::Ise => o.ise,
                                Quantity::Iae => o.iae,
                                Quantity::Itae => o.itae,
                                Quantity::RmsError => o.rms_error,
                                Quantity::MeanAbsError => o.mean_abs_error,
                                Quantity::SteadyMeanAbsError => o.steady_mean_abs_error,
                                _ => o.max_error,
                            }
                        })
                        .sum()
                }
            }
        })
    }
}

impl Quantity {
    fn per_input(self) -> bool {
        matches!(
            self,
            Quantity::InputEnergy
                | Quantity::MaxInput
                | Quantity::MaxCommand
                | Quantity::SteadyInput
                | Quantity::TorqueMeanAbs
                | Quantity::TorqueShare
                | Quantity::TorqueSteadyNegativeShare
                | Quantity::SignalMeanAbs
                | Quantity::SignalMaxAbs
        )
    }
    fn per_step(self) -> bool {
        matches!(
            self,
            Quantity::RiseTime
                | Quantity::OvershootPct
                | Quantity::SettlingTime
                | Quantity::SteadyStateError
                | Quantity::Oscillations
        )
    }
    fn per_output(self) -> bool {
        self.per_step()
            || matches!(
                self,
                Quantity::Ise
                    | Quantity::Iae
                    | Quantity::Itae
                    | Quantity::RmsError
                    | Quantity::MaxError
                    | Quantity::MeanAbsError
                    | Quantity::SteadyMeanAbsError
            )
    }
    fn of_steps(self, s: &StepMeans) -> f64 {
        match self {
            Quantity::RiseTime => s.rise_time,
            Quantity::OvershootPct => s.overshoot_pct,
            Quantity::SettlingTime => s.settling_time,
            Quantity::SteadyStateError => s.steady_state_error,
            _ => s.oscillations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{OutputMetrics, SolveTimeStats};

    fn out(name: &str, ise: f64, steps: Option<(f64, f64)>) -> OutputMetrics {
        OutputMetrics {
            name: name.into(),
            ise,
            iae: 10.0 * ise,
            itae: 100.0 * ise,
            rms_error: 0.5,
            max_error: 2.0,
            mean_abs_error: 0.25 * ise,
            steady_mean_abs_error: 0.125 * ise,
            steps: vec![],
            mean_step: steps.map(|(rise, os)| StepMeans {
                rise_time: rise,
                overshoot_pct: os,
                settling_time: 1.0,
                steady_state_error: 0.01,
                oscillations: 2.0,
            }),
        }
    }

    fn metrics() -> Metrics {
        Metrics {
            outputs: vec![out("q1", 1.0, Some((0.3, 10.0))), out("q2", 3.0, None)],
            input_energy: vec![4.0, 6.0],
            input_max: vec![1.0, 3.0],
            command_max: vec![1.0, 5.0],
            input_steady_max: vec![0.5, 0.25],
            cost: 7.5,
            solve_time: SolveTimeStats {
                max_us: 12.0,
                max_unpaused_us: 9.0,
                pauses: 2,
                deadline_misses: 3,
                ..Default::default()
            },
            torques: vec![
                crate::metrics::TorqueMetrics {
                    name: "tau_p".into(),
                    mean_abs: 1.5,
                    rms: 2.0,
                    share: 0.75,
                    steady_negative_share: 0.0,
                },
                crate::metrics::TorqueMetrics {
                    name: "tau_m".into(),
                    mean_abs: 0.5,
                    rms: 0.6,
                    share: 0.25,
                    steady_negative_share: 0.125,
                },
            ],
            running_cost: None,
            tip: None,
            signals: vec![],
        }
    }

    #[test]
    fn torque_and_running_cost_selectors() {
        let mut m = metrics();
        let v = |m: &Metrics, s: &str| Selector::parse(s).unwrap().value(m, &["tm1", "tm2"]);
        assert_eq!(v(&m, "torque_share@tau_m").unwrap(), 0.25);
        assert_eq!(v(&m, "torque_steady_negative_share@tau_m").unwrap(), 0.125);
        assert_eq!(v(&m, "torque_mean_abs@1").unwrap(), 0.5);
        assert_eq!(v(&m, "torque_mean_abs").unwrap(), 2.0);
        assert!(v(&m, "torque_share@tau_x")
            .unwrap_err()
            .contains("tau_p, tau_m"));
        assert!(v(&m, "running_cost").unwrap_err().contains("no stage cost"));
        m.running_cost = Some(12.5);
        assert_eq!(v(&m, "running_cost").unwrap(), 12.5);
        // Paper 2's columns: mean |e| per output (summed without @), steady torque per input
        // (the largest without @).
        assert_eq!(v(&m, "mean_abs_error@q2").unwrap(), 0.75);
        assert_eq!(v(&m, "mean_abs_error").unwrap(), 1.0);
        // Its second-half reading, from its own field (not the whole run's).
        assert_eq!(v(&m, "steady_mean_abs_error@q2").unwrap(), 0.375);
        assert_eq!(v(&m, "steady_input@tm2").unwrap(), 0.25);
        assert_eq!(v(&m, "steady_input").unwrap(), 0.5);
    }

    #[test]
    fn sums_over_outputs_and_inputs_or_picks_one() {
        let m = metrics();
        let v = |s: &str| Selector::parse(s).unwrap().value(&m, &["tm1", "tm2"]);
        assert_eq!(v("ise"), Ok(4.0));
        assert_eq!(v("itae@q2"), Ok(300.0));
        assert_eq!(v("iae@1"), Ok(30.0));
        assert_eq!(v("input_energy"), Ok(10.0));
        assert_eq!(v("input_energy@tm2"), Ok(6.0));
        assert_eq!(v("max_command"), Ok(5.0), "the largest, not the sum");
        assert_eq!(v("max_input@tm1"), Ok(1.0));
        assert_eq!(v("cost"), Ok(7.5));
        assert_eq!(v("solve_time.deadline_misses"), Ok(3.0));
        assert_eq!(v("solve_time.max_unpaused_us"), Ok(9.0));
        assert_eq!(v("solve_time.pauses"), Ok(2.0));
        // Step metrics: only outputs with steps count.
        assert_eq!(v("overshoot_pct"), Ok(10.0));
        assert!(v("rise_time@q2")
            .unwrap_err()
            .contains("no reference steps"));
        assert!(v("ise@q3").unwrap_err().contains("known: q1, q2"));
        assert!(v("ise@5").unwrap_err().contains("out of range"));
        assert!(v("tip_rms_error").unwrap_err().contains("no tip"));
    }

    #[test]
    fn parse_errors_say_what_is_accepted() {
        assert!(Selector::parse("isee")
            .unwrap_err()
            .contains("known: ise, iae"));
        assert!(Selector::parse("cost@q1")
            .unwrap_err()
            .contains("takes no '@'"));
        assert!(Selector::parse("ise@").is_err());
        assert!(!Selector::parse("solve_time.max_us").unwrap().reproducible());
        assert!(Selector::parse(" itae ").unwrap().reproducible());
    }
}
