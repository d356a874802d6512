//! Run metrics. Step metrics follow paper 4 (thesis section 6.1) exactly:
//! - id_start: the sample closest to the step time (eq. 6.1); θ_step = θ_goal[id_start] − θ[id_start];
//! - percent overshoot (eq. 6.2): the largest excursion past θ_goal before the next step, as a
//!   percentage of |θ_step| (0 if θ never passes the goal). The thesis takes "max θ", which is
//!   the excursion for upward steps; we take the excursion in the step's direction so downward
//!   steps and negative angles are measured the same way;
//! - rise time (eq. 6.3–6.4): T[id95%] − T[id5%], each the sample closest to θ0 + n% θ_step,
//!   id95% searched only up to the peak so later oscillations through 95 % are not caught,
//!   id5% only up to id95% (a limit cycle's swing back through 5 % made it negative);
//! - settling time (eq. 6.5): θ_ss is the mean of the last 50 samples before the next step;
//!   walking back from there, the first sample outside θ_ss ± 2.5 % |θ_step| ends the search
//!   and the next sample is id_ss; T_set = T[id_ss] − T[id_start];
//! - steady-state error (eq. 6.6): |θ_ss − θ_goal[id_start]|;
//! - oscillations: sign changes of θ̇ between k and k+1 with |θ̇[k] − θ̇[k+1]| / T_s above a
//!   threshold.
//!
//! Also integral criteria (ISE, IAE, ITAE — paper 2's cost uses ITAE), ∫u², RMS and maximum
//! error, an accumulated user cost, and solve-time statistics.

use crate::plant::PlantInfo;
use crate::sim::scenario::StepEvent;
use crate::sim::{SimSettings, Trace};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct StepMetrics {
    pub time: f64,
    pub rise_time: f64,
    pub overshoot_pct: f64,
    pub settling_time: f64,
    pub steady_state_error: f64,
    pub oscillations: usize,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct StepMeans {
    pub rise_time: f64,
    pub overshoot_pct: f64,
    pub settling_time: f64,
    pub steady_state_error: f64,
    pub oscillations: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct OutputMetrics {
    pub name: String,
    pub ise: f64,
    pub iae: f64,
    pub itae: f64,
    pub rms_error: f64,
    pub max_error: f64,
    /// IAE / duration: the mean |error| over the run (one reading of paper 2's "average
    /// error", the start-up transient included).
    #[serde(default)]
    pub mean_abs_error: f64,
    /// Mean |error| over the second half of the run, the window of `input_steady_max`: the
    /// other reading of paper 2's "average error", once the start-up transient is over. The
    /// paper does not say over which time it takes its error; paper2-cases shows both.
    #[serde(default)]
    pub steady_mean_abs_error: f64,
    pub steps: Vec<StepMetrics>,
    pub mean_step: Option<StepMeans>,
}

#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
pub struct SolveTimeStats {
    pub solves: usize,
    pub mean_us: f64,
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
    pub deadline_misses: usize,
    pub budget_us: f64,
    /// Steps whose optimisation did not solve (the controller's fallback command applied).
    #[serde(default)]
    pub unsolved: usize,
    /// Wall-clock readings that were pauses of the machine, not the controller's work
    /// (shown; not deadline misses: [`crate::sim::runner`]).
    #[serde(default)]
    pub pauses: usize,
    /// The longest solve that is not a pause: the controller's own worst case, where `max_us`
    /// also holds what stopped the machine (equal to it when there was no pause).
    #[serde(default)]
    pub max_unpaused_us: f64,
}

/// Cartesian tracking of a planar arm's tip (paper 3): the distance between the tip and the
/// reference's tip (both by the true plant's forward kinematics) at every control step.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct TipMetrics {
    /// Largest distance [m].
    pub max_error: f64,
    /// Root mean square distance over the run [m].
    pub rms_error: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Metrics {
    pub outputs: Vec<OutputMetrics>,
    /// ∫u² dt per input.
    pub input_energy: Vec<f64>,
    /// Largest |u| applied, per input.
    pub input_max: Vec<f64>,
    /// Largest |command| the controller asked for before the actuator limits, per input (above
    /// `input_max` when the plant clipped it).
    pub command_max: Vec<f64>,
    /// Largest |u| applied over the second half of the run, per input (paper 2's "steady
    /// torque" amplitude, once the start-up transient is over).
    #[serde(default)]
    pub input_steady_max: Vec<f64>,
    /// cost_error_weight · Σ ISE + cost_input_weight · Σ ∫u².
    pub cost: f64,
    pub solve_time: SolveTimeStats,
    /// Per actuator torque ([`crate::plant::PlantInfo::torques`]).
    #[serde(default)]
    pub torques: Vec<TorqueMetrics>,
    /// Σ over the control steps of the controller's stage cost at the true state and the
    /// applied command (paper 1's accumulated cost, Fig. 3b); absent for controllers
    /// without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub running_cost: Option<f64>,
    /// Tip tracking, for plants with forward kinematics (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip: Option<TipMetrics>,
    /// The controller's named signals' sizes over the run ([`signal_metrics`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub signals: Vec<SignalMetrics>,
}

/// One controller signal's size over the run (paper 4's pressure-sum error while the
/// stiffness pressure moves, section 4.3).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SignalMetrics {
    pub name: String,
    /// Mean |s| over the control steps.
    pub mean_abs: f64,
    /// Largest |s|.
    pub max_abs: f64,
}

/// [`SignalMetrics`] of every named signal column of `trace`.
pub fn signal_metrics(trace: &Trace, names: &[&str]) -> Vec<SignalMetrics> {
    trace
        .signals
        .iter()
        .zip(names)
        .map(|(c, n)| SignalMetrics {
            name: n.to_string(),
            mean_abs: if c.is_empty() {
                0.0
            } else {
                c.iter().map(|v| v.abs()).sum::<f64>() / c.len() as f64
            },
            max_abs: c.iter().fold(0.0f64, |m, v| m.max(v.abs())),
        })
        .collect()
}

/// How much one actuator torque contributed (paper 1, Fig. 8a).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct TorqueMetrics {
    pub name: String,
    /// Mean |τ| over the run (N·m).
    pub mean_abs: f64,
    /// RMS τ (N·m).
    pub rms: f64,
    /// ∫|τ| dt over Σ of all the plant's actuator torques' ∫|τ| dt.
    pub share: f64,
    /// The share of the second half of the run (the window of `input_steady_max`, after the
    /// start-up) at which τ < 0. On paper 1's forearm the PAM only pulls (τ_p ≥ 0), so a
    /// negative motor torque is the motor acting against it, "like antagonistic muscle"
    /// (Fig. 9).
    #[serde(default)]
    pub steady_negative_share: f64,
}

/// Tip distance to the reference tip over a trace, if the plant has forward kinematics.
pub fn tip_metrics(trace: &Trace, plant: &dyn crate::plant::Plant) -> Option<TipMetrics> {
    let info = plant.info();
    let n = trace.len();
    if n == 0 {
        return None;
    }
    let mut q = vec![0.0; info.nx()];
    let (mut max, mut sum) = (0.0f64, 0.0);
    for k in 0..n {
        for (i, c) in trace.state.iter().enumerate() {
            q[i] = c[k];
        }
        let a = plant.forward_kinematics(&q)?;
        for (o, j) in info.joints.iter().enumerate() {
            q[j.pos] = trace.reference[o][k];
        }
        let r = plant.forward_kinematics(&q)?;
        let d = ((a[0] - r[0]).powi(2) + (a[1] - r[1]).powi(2)).sqrt();
        max = max.max(d);
        sum += d * d;
    }
    Some(TipMetrics {
        max_error: max,
        rms_error: (sum / n as f64).sqrt(),
    })
}

/// Step metrics over samples [i0, i_end] (inclusive) of one output, paper 4 section 6.1.
/// `rate` is θ̇ (the joint-rate state). `None` if the step has zero size.
pub fn step_metrics(
    t: &[f64],
    y: &[f64],
    goal: &[f64],
    rate: &[f64],
    i0: usize,
    i_end: usize,
    ts: f64,
    threshold: f64,
) -> Option<StepMetrics> {
    let theta0 = y[i0];
    let g = goal[i0];
    let step = g - theta0;
    if step.abs() < 1e-12 || i_end <= i0 {
        return None;
    }
    let dir = step.signum();
    // Peak: largest excursion in the step's direction.
    let mut ipk = i0;
    for k in i0..=i_end {
        if dir * y[k] > dir * y[ipk] {
            ipk = k;
        }
    }
    let excess = dir * (y[ipk] - g);
    let overshoot_pct = if excess > 0.0 {
        excess / step.abs() * 100.0
    } else {
        0.0
    };
    let closest = |frac: f64, last: usize| {
        let target = theta0 + frac * step;
        (i0..=last)
            .min_by(|&a, &b| (y[a] - target).abs().total_cmp(&(y[b] - target).abs()))
            .unwrap()
    };
    // The 5 % sample is sought before the 95 % one: a response that swings back through 5 %
    // on its way to the peak would otherwise give a negative rise time.
    let i95 = closest(0.95, ipk);
    let rise_time = t[i95] - t[closest(0.05, i95)];
    let n_ss = 50.min(i_end - i0 + 1);
    let ss = y[i_end + 1 - n_ss..=i_end].iter().sum::<f64>() / n_ss as f64;
    let band = 0.025 * step.abs();
    let mut iss = i0;
    for k in (i0..=i_end).rev() {
        if (y[k] - ss).abs() > band {
            iss = (k + 1).min(i_end);
            break;
        }
    }
    let mut osc = 0;
    for k in i0..i_end {
        if rate[k] * rate[k + 1] < 0.0 && ((rate[k] - rate[k + 1]) / ts).abs() > threshold {
            osc += 1;
        }
    }
    Some(StepMetrics {
        time: t[i0],
        rise_time,
        overshoot_pct,
        settling_time: t[iss] - t[i0],
        steady_state_error: (ss - g).abs(),
        oscillations: osc,
    })
}

/// The sample at rank round(p/100·(n−1)) in ascending order: the element a full sort would
/// put there, found by selection (O(n); a stopped hour-long run's summary sorted 3.6 M
/// readings). Reorders `v`.
fn percentile(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let idx = (((p / 100.0) * (v.len() - 1) as f64).round() as usize).min(v.len() - 1);
    *v.select_nth_unstable_by(idx, f64::total_cmp).1
}

/// Solve-time statistics over the steps where a solve ran.
pub fn solve_time_stats(trace: &Trace, period: f64) -> SolveTimeStats {
    let mut v: Vec<f64> = trace
        .solve_time_us
        .iter()
        .zip(&trace.iterations)
        .filter(|(_, &i)| i > 0)
        .map(|(&s, _)| s)
        .collect();
    let n = v.len();
    let max_us = v.iter().copied().max_by(f64::total_cmp).unwrap_or(0.0);
    SolveTimeStats {
        solves: n,
        mean_us: if n > 0 {
            v.iter().sum::<f64>() / n as f64
        } else {
            0.0
        },
        p50_us: percentile(&mut v, 50.0),
        p99_us: percentile(&mut v, 99.0),
        max_us,
        deadline_misses: trace.deadline_miss.iter().filter(|&&m| m).count(),
        budget_us: period * 1e6,
        unsolved: trace.unsolved.iter().filter(|&&m| m).count(),
        pauses: trace.paused.iter().filter(|&&m| m).count(),
        max_unpaused_us: (0..trace.solve_time_us.len())
            .filter(|&k| trace.iterations[k] > 0 && !trace.paused.get(k).copied().unwrap_or(false))
            .map(|k| trace.solve_time_us[k])
            .max_by(f64::total_cmp)
            .unwrap_or(0.0),
    }
}

/// All metrics of a run.
pub fn compute(trace: &Trace, info: &PlantInfo, steps: &[StepEvent], s: &SimSettings) -> Metrics {
    let ts = s.control_period;
    let n = trace.len();
    let mut outputs = Vec::new();
    let mut cost = 0.0;
    for o in 0..info.ny() {
        let (y, r) = (&trace.state[info.output_states[o]], &trace.reference[o]);
        let (mut ise, mut iae, mut itae, mut emax) = (0.0, 0.0, 0.0, 0.0f64);
        let mut late = 0.0;
        for k in 0..n {
            let e = r[k] - y[k];
            ise += e * e * ts;
            iae += e.abs() * ts;
            itae += trace.t[k] * e.abs() * ts;
            emax = emax.max(e.abs());
            if k >= n / 2 {
                late += e.abs();
            }
        }
        let rate = &trace.state[info.joints[o].vel];
        let mine: Vec<&StepEvent> = steps.iter().filter(|e| e.output == o).collect();
        let mut sm = Vec::new();
        for (j, ev) in mine.iter().enumerate() {
            let Some(i0) = first_at(&trace.t, ev.time) else {
                continue;
            };
            let i_end = match mine.get(j + 1) {
                Some(next) => first_at(&trace.t, next.time).map_or(n - 1, |i| i.saturating_sub(1)),
                None => n - 1,
            };
            // A step the run did not reach (diverged or shorter) is not measured.
            if ev.time > trace.t[n - 1] {
                continue;
            }
            if let Some(m) =
                step_metrics(&trace.t, y, r, rate, i0, i_end, ts, s.oscillation_threshold)
            {
                sm.push(m);
            }
        }
        let mean_step = (!sm.is_empty()).then(|| {
            let k = sm.len() as f64;
            StepMeans {
                rise_time: sm.iter().map(|m| m.rise_time).sum::<f64>() / k,
                overshoot_pct: sm.iter().map(|m| m.overshoot_pct).sum::<f64>() / k,
                settling_time: sm.iter().map(|m| m.settling_time).sum::<f64>() / k,
                steady_state_error: sm.iter().map(|m| m.steady_state_error).sum::<f64>() / k,
                oscillations: sm.iter().map(|m| m.oscillations as f64).sum::<f64>() / k,
            }
        });
        cost += s.cost_error_weight * ise;
        outputs.push(OutputMetrics {
            name: info.outputs[o].name.to_string(),
            ise,
            iae,
            itae,
            rms_error: if n > 0 {
                (ise / (n as f64 * ts)).sqrt()
            } else {
                0.0
            },
            max_error: emax,
            mean_abs_error: if n > 0 { iae / (n as f64 * ts) } else { 0.0 },
            steady_mean_abs_error: if n > 0 {
                late / (n - n / 2) as f64
            } else {
                0.0
            },
            steps: sm,
            mean_step,
        });
    }
    let input_energy: Vec<f64> = trace
        .input
        .iter()
        .map(|c| c.iter().map(|u| u * u * ts).sum())
        .collect();
    cost += s.cost_input_weight * input_energy.iter().sum::<f64>();
    let absmax = |c: &Vec<f64>| c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mean = |c: &Vec<f64>, f: &dyn Fn(f64) -> f64| {
        if c.is_empty() {
            0.0
        } else {
            c.iter().map(|v| f(*v)).sum::<f64>() / c.len() as f64
        }
    };
    let abs_means: Vec<f64> = trace.torque.iter().map(|c| mean(c, &|v| v.abs())).collect();
    let total: f64 = abs_means.iter().sum();
    let torques = trace
        .torque
        .iter()
        .zip(&info.torques)
        .zip(&abs_means)
        .map(|((c, sig), &m)| TorqueMetrics {
            name: sig.name.to_string(),
            mean_abs: m,
            rms: mean(c, &|v| v * v).sqrt(),
            share: if total > 0.0 { m / total } else { 0.0 },
            steady_negative_share: {
                let late = &c[c.len() / 2..];
                let below = late.iter().filter(|&&v| v < 0.0).count();
                if late.is_empty() {
                    0.0
                } else {
                    below as f64 / late.len() as f64
                }
            },
        })
        .collect();
    Metrics {
        torques,
        running_cost: (!trace.running_cost.is_empty()).then(|| trace.running_cost.iter().sum()),
        outputs,
        input_max: trace.input.iter().map(absmax).collect(),
        input_steady_max: trace
            .input
            .iter()
            .map(|c| c[c.len() / 2..].iter().fold(0.0f64, |m, v| m.max(v.abs())))
            .collect(),
        command_max: if trace.command.is_empty() {
            trace.input.iter().map(absmax).collect()
        } else {
            trace.command.iter().map(absmax).collect()
        },
        input_energy,
        cost,
        solve_time: solve_time_stats(trace, ts),
        tip: None,
        signals: vec![],
    }
}

/// Index of the sample closest to time `t` (eq. 6.1).
/// The first sample at or after `t` (to the scenarios' 1e-9 s tolerance): the first whose
/// reference holds a step's new level. (The nearest sample can precede a step that falls
/// between samples, and would measure the step against its old level.)
fn first_at(times: &[f64], t: f64) -> Option<usize> {
    let i = times.partition_point(|&x| x + 1e-9 < t);
    (i < times.len()).then_some(i)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trace of `n` control steps of `ts` on `plant`'s layout, every column at rest (zero
    /// states, references, inputs and torques; one iteration, a 1 µs solve, no deadline
    /// miss), for a test to overwrite the columns it is about; and its metrics.
    fn at_rest(plant: &str, n: usize, ts: f64) -> (Trace, PlantInfo, SimSettings) {
        let info = crate::plant::build(plant, &[]).unwrap().info().clone();
        let mut tr = Trace::new(info.nx(), info.ny(), info.nu(), n);
        let zeros = || vec![0.0; n];
        tr.t = (0..n).map(|k| k as f64 * ts).collect();
        tr.state.iter_mut().for_each(|c| *c = zeros());
        tr.output.iter_mut().for_each(|c| *c = zeros());
        tr.reference.iter_mut().for_each(|c| *c = zeros());
        tr.input.iter_mut().for_each(|c| *c = zeros());
        tr.torque = info.torques.iter().map(|_| zeros()).collect();
        tr.solve_time_us = vec![1.0; n];
        tr.iterations = vec![1; n];
        tr.deadline_miss = vec![false; n];
        let s = SimSettings {
            control_period: ts,
            ..Default::default()
        };
        (tr, info, s)
    }

    /// A step between two samples is measured from the first sample that has its new level.
    #[cfg(not(target_arch = "wasm32"))]
    #[test]
    fn a_step_between_samples_is_measured_against_its_new_level() {
        let r = crate::report::run(
            crate::config::RunConfig::new("soft-joint", "pid", "step")
                .with("scenario.time", &(0.5 + 0.4 / 300.0).to_string())
                .with("sim.duration", "4"),
        )
        .unwrap();
        let st = &r.metrics.outputs[0].steps[0];
        assert!(st.steady_state_error < 0.05, "{st:?}");
        assert!(st.rise_time > 0.05 && st.overshoot_pct < 30.0, "{st:?}");
    }

    /// Unit step response of ω²/(s² + 2ζωs + ω²) and its rate.
    fn second_order(t: f64, z: f64, w: f64) -> (f64, f64) {
        let wd = w * (1.0 - z * z).sqrt();
        let s = z * w;
        let e = (-s * t).exp();
        (
            1.0 - e * ((wd * t).cos() + s / wd * (wd * t).sin()),
            w * w / wd * e * (wd * t).sin(),
        )
    }

    #[test]
    fn second_order_step_matches_analytic_values() {
        let (z, w, ts) = (0.3, 6.0, 1e-4);
        let n = 100_000; // 10 s
        let t: Vec<f64> = (0..n).map(|k| k as f64 * ts).collect();
        let (y, rate): (Vec<f64>, Vec<f64>) = t.iter().map(|&t| second_order(t, z, w)).unzip();
        let goal = vec![1.0; n];
        let m = step_metrics(&t, &y, &goal, &rate, 0, n - 1, ts, 1.0).unwrap();
        // Overshoot exp(−πζ/√(1−ζ²)).
        let os = (-std::f64::consts::PI * z / (1.0 - z * z).sqrt()).exp() * 100.0;
        assert!(
            (m.overshoot_pct - os).abs() < 1e-3,
            "{} vs {os}",
            m.overshoot_pct
        );
        // Rise 5–95 %: crossing times by bisection on the analytic response (before the peak).
        let cross = |lvl: f64| {
            let (mut a, mut b) = (0.0, std::f64::consts::PI / (w * (1.0 - z * z).sqrt()));
            for _ in 0..100 {
                let c = 0.5 * (a + b);
                if second_order(c, z, w).0 < lvl {
                    a = c
                } else {
                    b = c
                }
            }
            a
        };
        assert!((m.rise_time - (cross(0.95) - cross(0.05))).abs() < 2.0 * ts);
        // Settling: last exit from the ±2.5 % band about the (essentially final) value.
        let ss = y[n - 50..].iter().sum::<f64>() / 50.0;
        let last_out = (0..n).rev().find(|&k| (y[k] - ss).abs() > 0.025).unwrap();
        assert!((m.settling_time - t[last_out + 1]).abs() < 1e-12);
        assert!(
            m.settling_time > 1.5 && m.settling_time < 2.5,
            "{}",
            m.settling_time
        );
        assert!(m.steady_state_error < 1e-6);
        // Oscillations: extrema at kπ/ω_d with |ÿ| = ω² e^{−ζω t_k} above the threshold.
        let wd = w * (1.0 - z * z).sqrt();
        let expected = (1..)
            .map(|k| k as f64 * std::f64::consts::PI / wd)
            .take_while(|&tk| tk < 10.0)
            .filter(|&tk| w * w * (-z * w * tk).exp() > 1.0)
            .count();
        assert_eq!(m.oscillations, expected);
    }

    #[test]
    fn downward_step_and_no_overshoot() {
        // First-order fall from 1 to 0: no overshoot, rise 5–95 % = τ ln(19).
        let (tau, ts) = (0.5, 1e-3);
        let t: Vec<f64> = (0..5000).map(|k| k as f64 * ts).collect();
        let y: Vec<f64> = t.iter().map(|&t| (-t / tau).exp()).collect();
        let rate: Vec<f64> = t.iter().map(|&t| -(-t / tau).exp() / tau).collect();
        let goal = vec![0.0; t.len()];
        let m = step_metrics(&t, &y, &goal, &rate, 0, t.len() - 1, ts, 0.1).unwrap();
        assert_eq!(m.overshoot_pct, 0.0);
        assert!(
            (m.rise_time - tau * 19f64.ln()).abs() < 2e-3,
            "{}",
            m.rise_time
        );
        assert_eq!(m.oscillations, 0);
    }

    #[test]
    fn a_swing_back_through_five_percent_does_not_make_the_rise_negative() {
        // Up through 95 % (y = t + 0.0005, nearest samples 5·10⁻⁴ from 5 % and 95 %), a drop to
        // 0.3 and a slow swing back through 5 % (a sample within 1.5·10⁻⁴ of it), then a jump
        // to the 1.5 peak: over the whole rise the sample nearest 5 % is on the swing back,
        // after the pass through 95 %. The rise is the first pass: 0.90 s.
        let ts = 1e-3;
        let t: Vec<f64> = (0..5000).map(|k| k as f64 * ts).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| match t {
                0.0 => 0.0,
                t if t < 1.0 => t + 0.0005,
                t if t < 2.0 => 0.3 - 0.3 * (t - 1.0),
                _ => 1.5,
            })
            .collect();
        let rate = vec![0.0; t.len()];
        let goal = vec![1.0; t.len()];
        let m = step_metrics(&t, &y, &goal, &rate, 0, t.len() - 1, ts, 0.1).unwrap();
        assert!((m.rise_time - 0.90).abs() < 2.0 * ts, "{}", m.rise_time);
        assert!((m.overshoot_pct - 50.0).abs() < 0.1);
    }

    #[test]
    fn integral_criteria() {
        // e = e^{−t/τ}: ISE = τ/2, IAE = τ, ITAE = τ² (left sums, O(T) error).
        let (tau, ts) = (0.2, 1e-4);
        let n = 50_000;
        let (mut tr, info, s) = at_rest("soft-joint", n, ts);
        let decay: Vec<f64> = tr.t.iter().map(|&t| -(-t / tau).exp()).collect();
        tr.state[0] = decay.clone();
        tr.input[0] = vec![2.0; n];
        // A decaying second input: its steady amplitude is its value at mid-run.
        tr.input[1] = decay;
        tr.solve_time_us = (0..n).map(|k| k as f64).collect();
        let m = compute(&tr, &info, &[], &s);
        let o = &m.outputs[0];
        assert!((o.ise - tau / 2.0).abs() < 1e-3 * tau);
        assert!((o.iae - tau).abs() < 1e-3 * tau);
        assert!((o.itae - tau * tau).abs() < 1e-3 * tau * tau);
        assert!((o.max_error - 1.0).abs() < 1e-12);
        // Mean |e| = ∫|e|/T = τ/T for T ≫ τ.
        let dur = n as f64 * ts;
        assert!((o.mean_abs_error - tau / dur).abs() < 1e-3 * tau / dur);
        // Its mean over the second half: (2τ/T)(e^(−T/2τ) − e^(−T/τ)).
        let late = 2.0 * tau / dur * ((-dur / (2.0 * tau)).exp() - (-dur / tau).exp());
        assert!(
            (o.steady_mean_abs_error - late).abs() < 1e-3 * late,
            "{} vs {late}",
            o.steady_mean_abs_error
        );
        // Largest |u| over the second half: e^(−(T/2)/τ) of the decaying input.
        let half = (n / 2) as f64 * ts;
        assert!((m.input_steady_max[1] - (-half / tau).exp()).abs() < 1e-12);
        assert_eq!(m.input_steady_max[0], 2.0);
        assert!((m.input_energy[0] - 4.0 * n as f64 * ts).abs() < 1e-9);
        assert!((m.solve_time.p50_us - 25_000.0).abs() <= 1.0);
        assert_eq!(m.solve_time.max_us, (n - 1) as f64);
    }

    /// Paper 2's two readings of its "average error" on a regulation's kind of trace: a start-up
    /// transient of 2° decaying in 0.3 s, then a 50 Hz chatter of 0.05° amplitude. Over the whole
    /// 10 s the mean |e| is the transient's area over T plus the chatter's mean, 2A/π; over the
    /// second half it is the chatter's alone (the transient has died out by then).
    #[test]
    fn the_two_readings_of_an_average_error_separate_transient_and_chatter() {
        let (ts, n) = (1e-3, 10_000);
        let (a0, tau, a, w) = (
            2.0f64.to_radians(),
            0.3,
            0.05f64.to_radians(),
            2.0 * std::f64::consts::PI * 50.0,
        );
        let (mut tr, info, s) = at_rest("soft-joint", n, ts);
        // The chatter is phase-shifted off the samples' zeros, so |sin| is not aliased.
        tr.state[0] =
            tr.t.iter()
                .map(|&t| -(a0 * (-t / tau).exp() + a * (w * t + 0.3).sin()))
                .collect();
        let o = &compute(&tr, &info, &[], &s).outputs[0];
        let chatter = 2.0 * a / std::f64::consts::PI;
        let dur = n as f64 * ts;
        // |transient + chatter| ≈ transient + chatter·sign while the transient dominates; the
        // whole-run mean is within the chatter's amplitude of transient-area/T + 2A/π.
        let whole = a0 * tau / dur + chatter;
        assert!(
            (o.mean_abs_error - whole).abs() < a,
            "{} vs {whole}",
            o.mean_abs_error
        );
        assert!(
            (o.steady_mean_abs_error - chatter).abs() < 0.01 * chatter,
            "{} vs {chatter}",
            o.steady_mean_abs_error
        );
        // In degrees: the whole run's reading is 2.6 times the steady one here.
        assert!(o.mean_abs_error > 2.0 * o.steady_mean_abs_error);
    }

    /// Each actuator torque's share of the run's second half below zero: a sine of a known
    /// offset is negative for a known fraction of its period (acos(offset)/π), and a
    /// start-up below zero before mid-run does not count.
    #[test]
    fn steady_negative_share_is_the_fraction_of_time_below_zero() {
        let (ts, n) = (1e-4, 100_000);
        let (mut tr, info, s) = at_rest("hybrid-pam", n, ts);
        // τ_p pulls only; τ_m = 0.3 + sin(2π t): negative for acos(0.3)/π of each period,
        // after a start-up far below zero that ends before mid-run.
        tr.torque[0] = vec![1.0; n];
        tr.torque[1] = tr
            .t
            .iter()
            .map(|&t| if t < 3.0 { -10.0 } else { 0.0 } + 0.3 + (2.0 * std::f64::consts::PI * t).sin())
            .collect();
        let m = compute(&tr, &info, &[], &s);
        let want = 0.3f64.acos() / std::f64::consts::PI;
        assert_eq!(m.torques[0].steady_negative_share, 0.0);
        assert!(
            (m.torques[1].steady_negative_share - want).abs() < 1e-3,
            "{} vs {want}",
            m.torques[1].steady_negative_share
        );
    }

    /// Quantiles by selection equal the sorted readings at rank round(p(n−1)), on readings in
    /// shuffled order with repeats and steps where no solve ran (iterations 0: not counted).
    #[test]
    fn solve_time_quantiles_are_the_sorted_readings_at_their_rank() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(7);
        for n in [1usize, 2, 3, 100, 1001] {
            let mut tr = Trace::default();
            for _ in 0..n {
                tr.solve_time_us
                    .push((rng.random_range(0.0..50.0f64) * 4.0).floor() / 4.0);
                tr.iterations.push(rng.random_range(0..3));
                // A pause now and then, and its long reading.
                let pause = rng.random_range(0..10) == 0;
                tr.paused.push(pause);
                if pause {
                    *tr.solve_time_us.last_mut().unwrap() += 5000.0;
                }
            }
            let unpaused = (0..n)
                .filter(|&k| tr.iterations[k] > 0 && !tr.paused[k])
                .map(|k| tr.solve_time_us[k])
                .fold(0.0, f64::max);
            let mut sorted: Vec<f64> = (0..n)
                .filter(|&k| tr.iterations[k] > 0)
                .map(|k| tr.solve_time_us[k])
                .collect();
            sorted.sort_by(f64::total_cmp);
            let st = solve_time_stats(&tr, 0.001);
            assert_eq!(st.solves, sorted.len());
            if sorted.is_empty() {
                assert_eq!((st.p50_us, st.p99_us, st.max_us), (0.0, 0.0, 0.0));
                continue;
            }
            let at = |p: f64| sorted[((p * (sorted.len() - 1) as f64).round()) as usize];
            assert_eq!(st.p50_us, at(0.5), "n = {n}");
            assert_eq!(st.p99_us, at(0.99), "n = {n}");
            assert_eq!(st.max_us, *sorted.last().unwrap());
            assert_eq!(st.max_unpaused_us, unpaused, "n = {n}");
            assert!(st.max_unpaused_us < 50.0, "a pause's reading is left out");
            let mean = sorted.iter().sum::<f64>() / sorted.len() as f64;
            assert!((st.mean_us - mean).abs() < 1e-12 * mean.max(1.0));
        }
    }
}
