//! Run configuration: ids plus `key=value` overrides, resolved in layers and validated into a
//! ready [`Simulation`]. Every error names its field.
//!
//! Keys are `plant.K` (true plant and the controller's model alike), `true.K` (true plant
//! only: parameter variation), `model.K` (controller's model only), `controller.K`,
//! `scenario.K`, `sim.K`; a bare `K` is accepted when exactly one namespace has it.
//! Layers, later wins: built-in defaults < the scenario's defaults < the plant's defaults
//! (its paper's settings, e.g. `sim.control_period`) < user overrides.

use crate::control::{self, ControlContext};
use crate::params::{ConfigError, Params};
use crate::plant;
use crate::sim::scenario;
use crate::sim::{SimSettings, Simulation};
use serde::{Deserialize, Serialize};

/// What a user asks for (CLI arguments, URL, worker message).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    pub plant: String,
    pub controller: String,
    pub scenario: String,
    /// Overrides as (key, value) strings, applied in order.
    #[serde(default)]
    pub set: Vec<(String, String)>,
    /// Trained weights for paper 4's `learned` model (`controller.model=learned`), as the CLI's
    /// `train` writes them; without them the controller trains its own network.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learned: Option<crate::identify::learned::LearnedModel>,
}

/// Overrides sorted into namespaces (keys without prefix).
#[derive(Clone, Debug, Default)]
pub struct Resolved {
    pub plant: Vec<(String, String)>,
    pub true_plant: Vec<(String, String)>,
    pub model: Vec<(String, String)>,
    pub controller: Vec<(String, String)>,
    pub scenario: Vec<(String, String)>,
    pub sim: Vec<(String, String)>,
    /// The plant's preset in force (`plant.preset`, or its default), if it has presets.
    pub preset: Option<&'static str>,
}

fn has(specs: &[crate::params::ParamSpec], k: &str) -> bool {
    specs.iter().any(|s| s.key == k)
}

impl RunConfig {
    pub fn new(plant: &str, controller: &str, scenario: &str) -> Self {
        Self {
            plant: plant.into(),
            controller: controller.into(),
            scenario: scenario.into(),
            set: Vec::new(),
            learned: None,
        }
    }

    pub fn with(mut self, key: &str, value: &str) -> Self {
        self.set.push((key.into(), value.into()));
        self
    }

    /// Sort defaults and overrides into namespaces, checking ids and keys.
    pub fn resolve(&self) -> Result<Resolved, ConfigError> {
        let pe = plant::entry(&self.plant)?;
        let ce = control::entry(&self.controller)?;
        let se = scenario::entry(&self.scenario)?;
        let (pspecs, cspecs, sspecs, mspecs) = (
            pe.all_specs(),
            (ce.specs)(),
            (se.specs)(),
            SimSettings::specs(),
        );
        let mut r = Resolved::default();
        // Defaults from the scenario and the plant, by namespace; others' namespaces are skipped.
        for (key, v) in se.defaults.iter().chain(pe.defaults.iter()) {
            let (ns, k) = key.split_once('.').expect("default keys are namespaced");
            let dest = match ns {
                "sim" => &mut r.sim,
                _ if ns == ce.id => &mut r.controller,
                _ if ns == se.id => &mut r.scenario,
                _ => continue,
            };
            dest.push((k.to_string(), v.to_string()));
        }
        // Where a preset's values go: after the defaults, before the user's overrides.
        let at_defaults = (r.controller.len(), r.scenario.len(), r.sim.len());
        let mut preset = pe.presets.first();
        for (key, v) in &self.set {
            if key.trim().is_empty() {
                return Err(ConfigError::new(
                    "set",
                    format!("an override without a parameter name ('={v}')"),
                ));
            }
            let (ns, k) = match key.split_once('.') {
                Some((ns, k)) => (ns.to_string(), k.to_string()),
                None => {
                    let hits: Vec<&str> = [
                        ("plant", &pspecs),
                        ("controller", &cspecs),
                        ("scenario", &sspecs),
                        ("sim", &mspecs),
                    ]
                    .iter()
                    .filter(|(_, s)| has(s, key))
                    .map(|(n, _)| *n)
                    .collect();
                    match hits.as_slice() {
                        [one] => (one.to_string(), key.clone()),
                        [] => return Err(ConfigError::new(key.clone(), "unknown parameter")),
                        many => {
                            return Err(ConfigError::new(
                                key.clone(),
                                format!(
                                    "ambiguous; write one of {}",
                                    many.iter()
                                        .map(|n| format!("{n}.{key}"))
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                ),
                            ))
                        }
                    }
                }
            };
            let (dest, specs) =
                match ns.as_str() {
                    "plant" => (&mut r.plant, &pspecs),
                    "true" => (&mut r.true_plant, &pspecs),
                    "model" => (&mut r.model, &pspecs),
                    "controller" => (&mut r.controller, &cspecs),
                    "scenario" => (&mut r.scenario, &sspecs),
                    "sim" => (&mut r.sim, &mspecs),
                    _ => return Err(ConfigError::new(
                        key.clone(),
                        "unknown namespace (use plant, true, model, controller, scenario or sim)",
                    )),
                };
            if !has(specs, &k) {
                return Err(ConfigError::new(key.clone(), "unknown parameter"));
            }
            if k == "preset" {
                if ns != "plant" {
                    return Err(ConfigError::new(
                        key.clone(),
                        "a preset sets the true plant and the controller's model together: write plant.preset (and true.K or model.K for one of them)",
                    ));
                }
                preset = Some(pe.preset(v).map_err(|m| ConfigError::new(key.clone(), m))?);
                continue;
            }
            dest.push((k, v.clone()));
        }
        if let Some(p) = preset {
            r.preset = Some(p.name);
            let (mut c, mut s, mut m, mut pl) = (at_defaults.0, at_defaults.1, at_defaults.2, 0);
            for (key, v) in p.set {
                let (ns, k) = key.split_once('.').expect("preset keys are namespaced");
                let (dest, at) = match ns {
                    "plant" => (&mut r.plant, &mut pl),
                    "sim" => (&mut r.sim, &mut m),
                    _ if ns == ce.id => (&mut r.controller, &mut c),
                    _ if ns == se.id => (&mut r.scenario, &mut s),
                    _ => continue,
                };
                dest.insert(*at, (k.to_string(), v.to_string()));
                *at += 1;
            }
        }
        Ok(r)
    }

    /// The parameter a key names (`ns.key`, or a bare key that exactly one namespace has),
    /// as `(full key, spec, value in force)`: the value is the last override for it after
    /// the layered defaults, or the spec's default. Tuning reads ranges and starting values
    /// from it.
    pub fn param(
        &self,
        key: &str,
    ) -> Result<(String, crate::params::ParamSpec, String), ConfigError> {
        let probe = RunConfig {
            set: vec![(key.to_string(), String::new())],
            ..self.clone()
        };
        // Resolution finds the namespace (and names unknown or ambiguous keys); the probe's
        // empty value is never parsed.
        let r = probe.resolve()?;
        let (ns, k) = match key.split_once('.') {
            Some((ns, k)) => (ns.to_string(), k.to_string()),
            None => {
                let ns = [
                    ("plant", &r.plant),
                    ("controller", &r.controller),
                    ("scenario", &r.scenario),
                    ("sim", &r.sim),
                ]
                .iter()
                .find(|(_, l)| l.last().is_some_and(|(lk, lv)| lk == key && lv.is_empty()))
                .map(|(n, _)| n.to_string())
                .expect("the probe landed in one namespace");
                (ns, key.to_string())
            }
        };
        let specs = match ns.as_str() {
            "plant" | "true" | "model" => plant::entry(&self.plant)?.all_specs(),
            "controller" => (control::entry(&self.controller)?.specs)(),
            "scenario" => (scenario::entry(&self.scenario)?.specs)(),
            _ => SimSettings::specs(),
        };
        let spec = specs
            .into_iter()
            .find(|s| s.key == k)
            .expect("resolve checked the key");
        let own = self.resolve()?;
        let last = |l: &[(String, String)]| {
            l.iter()
                .rev()
                .find(|(lk, _)| *lk == k)
                .map(|(_, v)| v.clone())
        };
        let value = match ns.as_str() {
            "plant" => last(&own.plant),
            "true" => last(&own.true_plant).or_else(|| last(&own.plant)),
            "model" => last(&own.model).or_else(|| last(&own.plant)),
            "controller" => last(&own.controller),
            "scenario" => last(&own.scenario),
            _ => last(&own.sim),
        }
        .unwrap_or_else(|| match &spec.default {
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Array(a) => a
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(","),
            v => v.to_string(),
        });
        Ok((format!("{ns}.{k}"), spec, value))
    }

    /// The trainer mpc-linear's `learned` model would use in this run (paper 4, section 3.4):
    /// the bench is the controller's model of the plant (`plant.*` and `model.*` keys), the
    /// settings its `controller.nn_*` and `controller.id_*` keys, whatever controller the
    /// configuration names. For the CLI's `train` and the page's training panel, which step it
    /// themselves.
    pub fn learned_trainer(&self) -> Result<crate::identify::learned::Trainer, ConfigError> {
        let cfg = RunConfig {
            controller: "mpc-linear".into(),
            ..self.clone()
        };
        let r = cfg.resolve()?;
        let model_o: Vec<_> = r.plant.iter().chain(&r.model).cloned().collect();
        let bench = plant::build(&cfg.plant, &model_o)?;
        let p = control::mpc_linear::MpcLinearParams::from_overrides("controller", &r.controller)?;
        control::mpc_linear::learned_trainer(bench.as_ref(), &p)
    }

    /// The controller's model as the run resolves it (the plant's overrides, then `model.*`),
    /// and the preset in force: what the controller believes, for the run's record.
    pub fn model_params(
        &self,
    ) -> Result<
        (
            serde_json::Map<String, serde_json::Value>,
            Option<&'static str>,
        ),
        ConfigError,
    > {
        let r = self.resolve()?;
        let model_o: Vec<_> = r.plant.iter().chain(&r.model).cloned().collect();
        Ok((plant::build(&self.plant, &model_o)?.params_json(), r.preset))
    }

    /// Validate everything and build the simulation.
    pub fn build(&self) -> Result<Simulation, ConfigError> {
        let r = self.resolve()?;
        let sim = SimSettings::from_overrides("sim", &r.sim)?;
        check_run_size(&sim)?;
        let true_o: Vec<_> = r.plant.iter().chain(&r.true_plant).cloned().collect();
        let model_o: Vec<_> = r.plant.iter().chain(&r.model).cloned().collect();
        let tag = |prefix: &'static str| {
            move |mut e: ConfigError| {
                if let Some(rest) = e.field.strip_prefix("plant") {
                    e.field = format!("{prefix}{rest}");
                }
                e
            }
        };
        let truth =
            plant::build(&self.plant, &true_o).map_err(tag(if r.true_plant.is_empty() {
                "plant"
            } else {
                "true"
            }))?;
        let model = plant::build(&self.plant, &model_o).map_err(tag(if r.model.is_empty() {
            "plant"
        } else {
            "model"
        }))?;
        let spare = plant::build(&self.plant, &true_o)?;
        let scen = (scenario::entry(&self.scenario)?.build)(truth.as_ref(), spare, &r.scenario)?;
        if let Some(net) = &self.learned {
            net.check().map_err(|e| ConfigError::new("learned", e))?;
            if self.controller != "mpc-linear" {
                return Err(ConfigError::new(
                    "learned",
                    format!("weights for paper 4's learned model, which '{}' has no use for (only mpc-linear with controller.model=learned)", self.controller),
                ));
            }
        }
        let ctx = ControlContext {
            model,
            period: sim.control_period,
            dt: sim.dt,
            model_overrides: model_o,
            learned: self.learned.clone(),
        };
        let ctrl = control::build(&self.controller, ctx, &r.controller)?;
        Ok(Simulation::new(truth, ctrl, scen, sim))
    }
}

/// Control steps a run may have. Every step is recorded (about 120–200 bytes a sample, by the
/// plant's signal count: 0.5–0.8 GB here), and the page's worker holds the trace in wasm32
/// memory (at most 4 GB): an hour at 1 kHz (3.6 M) fits, with room.
pub const MAX_CONTROL_STEPS: usize = 4_000_000;
/// RK4 steps a run may take: 10⁸ is a minute or two natively for our plants (0.3–1 µs per
/// step), so a run is bounded in time however its settings combine.
pub const MAX_INTEGRATION_STEPS: f64 = 1e8;

/// A run's size (its recorded samples and integration steps) within the limits above.
fn check_run_size(sim: &SimSettings) -> Result<(), ConfigError> {
    let steps = sim.steps();
    if steps > MAX_CONTROL_STEPS {
        return Err(ConfigError::new(
            "sim.duration",
            format!(
                "{} s at a control period of {} s is {steps} control steps, over the {MAX_CONTROL_STEPS} a run may record (an hour at 1 kHz is 3 600 000); shorten sim.duration or lengthen sim.control_period",
                sim.duration, sim.control_period
            ),
        ));
    }
    let rk4 = steps as f64 * sim.substeps() as f64;
    if rk4 > MAX_INTEGRATION_STEPS {
        return Err(ConfigError::new(
            "sim.dt",
            format!(
                "{} s in RK4 steps of at most {} s is {rk4:.3e} integration steps, over the {MAX_INTEGRATION_STEPS:.0e} a run may take; lengthen sim.dt or shorten sim.duration",
                sim.duration, sim.dt
            ),
        ));
    }
    Ok(())
}

/// Parse `key=value` (CLI `--set`, URL query) into a pair.
pub fn parse_assignment(s: &str) -> Result<(String, String), ConfigError> {
    match s.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_string(), v.trim().to_string())),
        _ => Err(ConfigError::new(s, "expected key=value")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run over the recorded-sample or the integration-step limit is refused at build,
    /// naming the field to change; an hour at 1 kHz (the largest run the page is measured
    /// with) builds.
    #[test]
    fn a_run_too_large_to_record_or_integrate_is_refused_naming_its_field() {
        let with = |set: &[(&str, &str)]| {
            let mut c = RunConfig::new("direct-drive", "pid", "step");
            c.set = set
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            c.build().map(|s| s.settings().steps())
        };
        assert_eq!(
            with(&[("sim.duration", "3600"), ("sim.control_period", "0.001")]).unwrap(),
            3_600_000
        );
        let e = with(&[("sim.duration", "3600"), ("sim.control_period", "1e-5")]).unwrap_err();
        assert_eq!(e.field, "sim.duration");
        assert!(e.message.contains("360000000 control steps"), "{e}");
        let e = with(&[
            ("sim.duration", "3000"),
            ("sim.control_period", "0.001"),
            ("sim.dt", "1e-5"),
        ])
        .unwrap_err();
        assert_eq!(e.field, "sim.dt");
        assert!(e.message.contains("3.000e8 integration steps"), "{e}");
        // Just inside both limits.
        assert!(with(&[
            ("sim.duration", "1000"),
            ("sim.dt", "1e-5"),
            ("sim.control_period", "0.001")
        ])
        .is_ok());
    }

    #[test]
    fn errors_name_the_field() {
        let e = RunConfig::new("nope", "pid", "step").build().err().unwrap();
        assert_eq!(e.field, "plant");
        assert!(e.message.contains("direct-drive"));
        assert_eq!(
            RunConfig::new("scara", "zzz", "step")
                .build()
                .err()
                .unwrap()
                .field,
            "controller"
        );
        assert_eq!(
            RunConfig::new("scara", "pid", "zzz")
                .build()
                .err()
                .unwrap()
                .field,
            "scenario"
        );
        let e = RunConfig::new("scara", "pid", "step")
            .with("plant.m1", "-3")
            .build()
            .err()
            .unwrap();
        assert_eq!(e.field, "plant.m1");
        let e = RunConfig::new("scara", "pid", "step")
            .with("true.m1", "NaN")
            .build()
            .err()
            .unwrap();
        assert_eq!(e.field, "true.m1");
        let e = RunConfig::new("scara", "pid", "step")
            .with("bogus", "1")
            .build()
            .err()
            .unwrap();
        assert_eq!(e.to_string(), "bogus: unknown parameter");
        let e = RunConfig::new("scara", "pid", "step")
            .with("sim.duration", "0")
            .build()
            .err()
            .unwrap();
        assert_eq!(e.field, "sim.duration");
        let e = RunConfig::new("triple-pendulum", "ctc-pd", "regulate")
            .build()
            .err()
            .unwrap();
        assert_eq!(e.field, "controller");
        // A bare key resolves when unique.
        assert!(RunConfig::new("scara", "pid", "step")
            .with("tip_force", "0")
            .resolve()
            .is_ok());
    }

    #[test]
    fn plant_defaults_apply_and_user_wins() {
        let r = RunConfig::new("soft-joint", "pid", "step")
            .resolve()
            .unwrap();
        assert!(r
            .sim
            .iter()
            .any(|(k, v)| k == "control_period" && v.starts_with("0.00333")));
        let sim = RunConfig::new("soft-joint", "pid", "step")
            .with("sim.control_period", "0.01")
            .build()
            .unwrap();
        assert_eq!(sim.settings().control_period, 0.01);
    }
}
