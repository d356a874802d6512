//! Tuning objectives: a weighted sum of run metrics.
//!
//! SPEC is a comma-separated list of terms, each `metric[:weight]` over the selectors of
//! [`crate::selector`] (weight 1 if omitted), or one of the papers' own objectives:
//!
//! - `paper2-eq49[:weight]` — paper 2's eq. (49), Σᵢ ∫ t|eᵢ| dt + Σⱼ ∫ tmⱼ² dt: the ITAE of
//!   the three angle errors plus the integral of the squared motor torques, i.e.
//!   `itae,input_energy`. Errors are in rad (SI); the paper does not say in which unit its
//!   cost of 1488.76 was computed (in degrees the ITAE term would be 57.3× larger — write
//!   `itae:57.2958,input_energy` for that reading).
//! - `paper4-eq6.7[:D=…][:E=…][:F=…][:G=…][:H=…]` — the thesis's eq. (6.7),
//!   D·T_rise + E·P_ovr + F·T_set + G·E_ss + H·OSC# in the thesis's units: seconds, percent,
//!   seconds, degrees, count, each averaged over the steps (section 6.1). The thesis leaves
//!   D…H to the user; the default 1 for each makes 1 s ≈ 1 % ≈ 1° ≈ one oscillation.
//!
//! - `SELECTOR=TARGET[:log][:weight]` — a calibration target: the squared relative error
//!   ((m − TARGET)/TARGET)², or with `log` the squared log ratio (ln(m/TARGET))², of a metric
//!   or of a resolved parameter (`params.controller.ku.0=2080:log`, as an experiment's
//!   columns read them). Paper 4's calibration fits Table 4.1's 2-state row with
//!   `rise_time=1.191,settling_time=3.3156,overshoot_pct=24.106`.
//!
//! Wall-clock solve times are refused: they change from run to run, so an optimiser would
//! chase noise and `best.cost` could not be reproduced.

use crate::metrics::Metrics;
use crate::params::ConfigError;
use crate::selector::Selector;
use serde_json::{json, Value};

/// What a term measures.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    Metric(Selector),
    /// A path into the run's resolved parameters (`params.controller.ku.0`).
    Param(String),
}

impl Source {
    pub fn as_str(&self) -> &str {
        match self {
            Source::Metric(s) => s.as_str(),
            Source::Param(p) => p,
        }
    }
}

/// A calibration target of a term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    pub value: f64,
    /// Squared log ratio instead of squared relative error.
    pub log: bool,
}

/// One weighted metric, or one weighted squared distance to a target.
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    pub source: Source,
    pub weight: f64,
    pub target: Option<Target>,
}

impl Term {
    fn metric(m: &str, weight: f64) -> Self {
        Term {
            source: Source::Metric(Selector::parse(m).expect("known metric")),
            weight,
            target: None,
        }
    }

    /// This term's contribution (before its weight).
    fn measure(&self, m: &Metrics, inputs: &[&str], params: &Value) -> Result<f64, String> {
        let x = match &self.source {
            Source::Metric(s) => s.value(m, inputs)?,
            Source::Param(p) => crate::experiments::param_at(params, p)?
                .ok_or_else(|| format!("{p}: this run has no such parameter"))?,
        };
        Ok(match self.target {
            None => x,
            Some(Target { value, log: true }) => {
                if x <= 0.0 {
                    return Err(format!(
                        "{}: {x} has no logarithm (a log target needs a positive value)",
                        self.source.as_str()
                    ));
                }
                let l = crate::math::ln(x / value);
                l * l
            }
            Some(Target { value, log: false }) => {
                let r = (x - value) / value;
                r * r
            }
        })
    }
}

/// A parsed objective.
#[derive(Clone, Debug, PartialEq)]
pub struct Objective {
    spec: String,
    terms: Vec<Term>,
    /// Named objectives used, with their resolved weights (for the report).
    named: Vec<Value>,
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

fn weight(field: &str, text: &str) -> Result<f64, ConfigError> {
    match text.trim().parse::<f64>() {
        Ok(w) if w.is_finite() && w >= 0.0 => Ok(w),
        _ => Err(ConfigError::new(
            field,
            format!("weight '{text}' must be a finite number ≥ 0"),
        )),
    }
}

impl Objective {
    /// Parse SPEC; errors name `objective` and the term.
    pub fn parse(spec: &str) -> Result<Self, ConfigError> {
        let field = "objective";
        let mut terms = Vec::new();
        let mut named = Vec::new();
        if spec.trim().is_empty() {
            return Err(ConfigError::new(field, "is empty; e.g. itae,input_energy"));
        }
        for raw in spec.split(',') {
            let t = raw.trim();
            let mut parts = t.split(':');
            let name = parts.next().unwrap_or("").trim();
            let opts: Vec<&str> = parts.collect();
            match name {
                "paper2-eq49" => {
                    let w = match opts.as_slice() {
                        [] => 1.0,
                        [w] => weight(field, w)?,
                        _ => {
                            return Err(ConfigError::new(
                                field,
                                format!("'{t}': paper2-eq49 takes one weight"),
                            ))
                        }
                    };
                    for m in ["itae", "input_energy"] {
                        terms.push(Term::metric(m, w));
                    }
                    named.push(json!({"name": "paper2-eq49", "weight": w}));
                }
                "paper4-eq6.7" => {
                    let mut w = [("D", 1.0), ("E", 1.0), ("F", 1.0), ("G", 1.0), ("H", 1.0)];
                    for o in opts {
                        let (k, v) = o.split_once('=').ok_or_else(|| {
                            ConfigError::new(
                                field,
                                format!("'{t}': expected D=…, E=…, F=…, G=… or H=…, got '{o}'"),
                            )
                        })?;
                        let slot = w.iter_mut().find(|(n, _)| *n == k.trim()).ok_or_else(|| {
                            ConfigError::new(
                                field,
                                format!("'{t}': unknown weight '{k}' (eq. 6.7 has D, E, F, G, H)"),
                            )
                        })?;
                        slot.1 = weight(field, v)?;
                    }
                    let metrics = [
                        ("rise_time", 1.0),
                        ("overshoot_pct", 1.0),
                        ("settling_time", 1.0),
                        ("steady_state_error", DEG),
                        ("oscillations", 1.0),
                    ];
                    for ((m, scale), (_, wi)) in metrics.iter().zip(w.iter()) {
                        terms.push(Term::metric(m, wi * scale));
                    }
                    named.push(json!({"name": "paper4-eq6.7",
                        "weights": w.iter().map(|(k, v)| (k.to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
                        "units": "T_rise s, P_ovr %, T_set s, E_ss deg, OSC count"}));
                }
                _ if name.contains('=') => terms.push(target_term(t, name, &opts)?),
                _ => {
                    let selector = Selector::parse(name).map_err(|m| ConfigError::new(field, m))?;
                    if !selector.reproducible() {
                        return Err(ConfigError::new(
                            field,
                            format!("'{name}' is a wall-clock measurement that changes from run to run; objectives use closed-loop metrics"),
                        ));
                    }
                    let w = match opts.as_slice() {
                        [] => 1.0,
                        [w] => weight(field, w)?,
                        _ => {
                            return Err(ConfigError::new(
                                field,
                                format!("'{t}': expected metric[:weight]"),
                            ))
                        }
                    };
                    terms.push(Term {
                        source: Source::Metric(selector),
                        weight: w,
                        target: None,
                    });
                }
            }
        }
        Ok(Self {
            spec: spec.trim().to_string(),
            terms,
            named,
        })
    }

    pub fn spec(&self) -> &str {
        &self.spec
    }

    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// Σ weight · term over a run's metrics and resolved parameters (`params`, as the run's
    /// record has them); an error if a term cannot be measured on this run.
    pub fn value(&self, m: &Metrics, inputs: &[&str], params: &Value) -> Result<f64, String> {
        let mut sum = 0.0;
        for t in &self.terms {
            sum += t.weight * t.measure(m, inputs, params)?;
        }
        Ok(sum)
    }

    pub fn to_json(&self) -> Value {
        json!({
            "spec": self.spec,
            "terms": self.terms.iter().map(|t| {
                let mut j = json!({"metric": t.source.as_str(), "weight": t.weight});
                if let Some(g) = t.target {
                    j["target"] = json!(g.value);
                    j["log"] = json!(g.log);
                }
                j
            }).collect::<Vec<_>>(),
            "named": self.named,
        })
    }
}

/// `SELECTOR=TARGET[:log][:weight]`.
fn target_term(t: &str, name: &str, opts: &[&str]) -> Result<Term, ConfigError> {
    let field = "objective";
    let (sel, target) = name.split_once('=').expect("caller checked");
    let (sel, target) = (sel.trim(), target.trim());
    let value = match target.parse::<f64>() {
        Ok(v) if v.is_finite() && v != 0.0 => v,
        _ => {
            return Err(ConfigError::new(
                field,
                format!("'{t}': the target '{target}' must be a finite, non-zero number"),
            ))
        }
    };
    let (mut log, mut w) = (false, 1.0);
    for o in opts {
        if o.trim() == "log" && !log {
            log = true;
        } else {
            w = weight(field, o)?;
        }
    }
    if log && value < 0.0 {
        return Err(ConfigError::new(
            field,
            format!("'{t}': a log target must be positive"),
        ));
    }
    let source = if sel.starts_with("params.") {
        Source::Param(sel.to_string())
    } else {
        let s = Selector::parse(sel).map_err(|m| ConfigError::new(field, m))?;
        if !s.reproducible() {
            return Err(ConfigError::new(
                field,
                format!("'{sel}' is a wall-clock measurement that changes from run to run; objectives use closed-loop metrics"),
            ));
        }
        Source::Metric(s)
    };
    Ok(Term {
        source,
        weight: w,
        target: Some(Target { value, log }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RunConfig;

    #[test]
    fn paper2_eq49_is_itae_plus_torque_energy_of_a_real_run() {
        let r = crate::report::run(
            RunConfig::new("triple-pendulum", "lqr", "regulate").with("sim.duration", "2"),
        )
        .unwrap();
        let o = Objective::parse("paper2-eq49").unwrap();
        let got = o.value(&r.metrics, &r.names.input, &r.params).unwrap();
        // Independently from the trace: ∫ t |e| dt over three angles + ∫ u² dt over two inputs.
        let ts = r.trace.t[1] - r.trace.t[0];
        let mut want = 0.0;
        for o in 0..3 {
            for k in 0..r.trace.len() {
                let e = r.trace.reference[o][k] - r.trace.state[o][k];
                want += r.trace.t[k] * e.abs() * ts;
            }
        }
        for i in 0..2 {
            want += r.trace.input[i].iter().map(|u| u * u * ts).sum::<f64>();
        }
        assert!((got - want).abs() <= 1e-12 * want.abs(), "{got} vs {want}");
        assert!(want > 0.0);
        let doubled = Objective::parse("paper2-eq49:2").unwrap();
        assert_eq!(
            doubled
                .value(&r.metrics, &r.names.input, &r.params)
                .unwrap(),
            2.0 * got
        );
    }

    #[test]
    fn paper4_eq67_weights_metrics_in_the_thesis_units() {
        let r = crate::report::run(
            RunConfig::new("soft-joint", "pid", "step-sequence").with("sim.duration", "20"),
        )
        .unwrap();
        let o = Objective::parse("paper4-eq6.7:D=2:G=0.5").unwrap();
        let got = o.value(&r.metrics, &r.names.input, &r.params).unwrap();
        let s = r.metrics.outputs[0].mean_step.as_ref().unwrap();
        let want = 2.0 * s.rise_time
            + s.overshoot_pct
            + s.settling_time
            + 0.5 * s.steady_state_error * 180.0 / std::f64::consts::PI
            + s.oscillations;
        assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
    }

    /// Target terms against values computed here from the run's own record: a metric's
    /// squared relative error, a resolved parameter's squared log ratio.
    #[test]
    fn calibration_targets_are_squared_distances() {
        let r = crate::report::run(
            RunConfig::new("soft-joint", "pid", "step-sequence").with("sim.duration", "20"),
        )
        .unwrap();
        let rise = r.metrics.outputs[0].mean_step.as_ref().unwrap().rise_time;
        let kp = r.params["controller"]["kp"][0].as_f64().unwrap();
        assert!(rise > 0.0 && kp > 0.0);
        let o = Objective::parse("rise_time=1.191,params.controller.kp.0=2080:log:3").unwrap();
        let got = o.value(&r.metrics, &r.names.input, &r.params).unwrap();
        let want = ((rise - 1.191) / 1.191).powi(2) + 3.0 * (kp / 2080.0).ln().powi(2);
        assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
        // A parameter the run lacks cannot be measured.
        let o = Objective::parse("params.controller.ku.0=1").unwrap();
        assert!(o.value(&r.metrics, &r.names.input, &r.params).is_err());
    }

    #[test]
    fn bad_specs_name_the_objective() {
        for (spec, want) in [
            ("", "is empty"),
            ("itae:-1", "≥ 0"),
            ("itae:NaN", "≥ 0"),
            ("ise,bogus", "unknown metric 'bogus'"),
            ("solve_time.max_us", "wall-clock"),
            ("paper4-eq6.7:Z=1", "unknown weight 'Z'"),
            ("paper4-eq6.7:D", "expected D=…"),
            ("ise:1:2", "metric[:weight]"),
            ("rise_time=0", "non-zero"),
            ("rise_time=x", "non-zero"),
            ("rise_time=-1:log", "log target must be positive"),
            ("rise_time=1:-2", "≥ 0"),
            ("bogus=1", "unknown metric 'bogus'"),
            ("solve_time.max_us=1", "wall-clock"),
        ] {
            let e = Objective::parse(spec).unwrap_err();
            assert_eq!(e.field, "objective");
            assert!(e.message.contains(want), "{spec}: {e}");
        }
    }
}
