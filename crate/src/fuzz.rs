//! Generated run configurations for the robustness tests: the CLI test, the wasm `validate`
//! test and the page's URL test all draw from this one seeded generator, so a failing case is
//! named by `(seed, index)` and reproduces on every target.
//!
//! Half the cases are *in range*: a plant, a controller that supports it (or, rarely, one
//! that does not), a scenario and up to five overrides drawn from the catalogue's own specs
//! (reals log- or linearly uniform in their range, integers favouring small values, vectors
//! of the default length). The other half are *mutated*: one or two of the overrides replaced
//! by NaN, ±inf, ±1e308, out-of-range values, empty strings, garbage, unicode, a 5 000-character
//! string, wrong vector lengths, unknown or ambiguous keys, unknown ids, duplicated keys, and
//! zero/negative/huge durations, periods, horizons and seeds.
//!
//! Every case carries a work budget so that the tests stay bounded: in-range cases get a short
//! `sim.duration`, and [`Case::runnable`] says whether an accepted configuration is cheap
//! enough to run to the end (a valid `sim.duration=3600` is only validated).

use crate::config::RunConfig;
use crate::control::CONTROLLERS;
use crate::params::{ParamKind, ParamSpec, Params};
use crate::plant::PLANTS;
use crate::sim::scenario::SCENARIOS;
use crate::sim::SimSettings;
use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

/// One generated configuration.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Case {
    /// Position in the stream of `seed` (with the seed, reproduces the case).
    pub index: usize,
    pub config: RunConfig,
    /// What was mutated, e.g. `"controller.horizon=0"`; empty for an in-range case.
    pub mutation: String,
}

/// Longest run the robustness tests simulate, in control steps.
pub const MAX_RUN_STEPS: f64 = 400.0;
/// Most control steps × iLQG horizon RK4 steps they simulate: ~1 s of iLQG work at the
/// iteration limit (a hopeless case can take 50 iterations at every step).
pub const MAX_ILQG_WORK: f64 = 10_000.0;
/// Most integration sub-steps they simulate.
pub const MAX_RUN_SUBSTEPS: f64 = 20_000.0;

impl Case {
    /// Whether an accepted configuration fits the tests' work budget. A configuration over it
    /// is valid but only built, not run: a 3 600 s run at 1 kHz is not a hang, just long (a larger
    /// one is refused at build: [`crate::config::MAX_CONTROL_STEPS`]).
    pub fn runnable(&self, sim: &SimSettings) -> bool {
        let steps = sim.duration / sim.control_period;
        steps <= MAX_RUN_STEPS
            && sim.duration / sim.dt <= MAX_RUN_SUBSTEPS
            && sim.slowdown <= 10.0
            && steps * self.ilqg_stage_steps() <= MAX_ILQG_WORK
    }

    /// RK4 steps over the horizon(s) of one solve, for the iLQG controllers (0 for others):
    /// their cost per step grows with N × substeps, unlike the other controllers'.
    fn ilqg_stage_steps(&self) -> f64 {
        let Ok(r) = self.config.resolve() else {
            return 0.0;
        };
        let get = |k: &str, d: f64| {
            r.controller
                .iter()
                .rev()
                .find(|(key, _)| key == k)
                .and_then(|(_, v)| v.parse::<f64>().ok())
                .unwrap_or(d)
        };
        let sub = get("substeps", 1.0);
        match self.config.controller.as_str() {
            // The grid the parameters resolve to (a named strategy's or the custom one).
            "ilqg-mpc" => {
                crate::control::ilqg_mpc::IlqgMpcParams::from_overrides("controller", &r.controller)
                    .map_or(get("horizon", 10.0), |p| {
                        crate::control::ilqg_mpc::grid(&p).1 as f64
                    })
                    * sub
            }
            "two-stage-mpc" => (get("coarse_horizon", 10.0) + get("fine_horizon", 20.0)) * sub,
            _ => 0.0,
        }
    }

    /// [`Self::runnable`] from the configuration's resolved settings, without building it
    /// (a build can be costly: pi-zn runs its Ziegler–Nichols search).
    pub fn fits_budget(&self) -> bool {
        self.config
            .resolve()
            .and_then(|r| SimSettings::from_overrides("sim", &r.sim))
            .is_ok_and(|s| self.runnable(&s))
    }

    /// Fields an error for this case may name: the ids, the keys it sets (as written and in
    /// every namespace), and every parameter of its plant, controller, scenario and sim
    /// settings (a cross-field check names a related parameter).
    pub fn nameable_fields(&self) -> Vec<String> {
        let mut f: Vec<String> = ["plant", "controller", "scenario", "config", "set"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        for (k, _) in &self.config.set {
            f.push(k.clone());
        }
        let mut add = |ns: &str, specs: Vec<ParamSpec>| {
            for s in specs {
                f.push(format!("{ns}.{}", s.key));
                f.push(s.key.to_string());
            }
        };
        if let Ok(p) = crate::plant::entry(&self.config.plant) {
            for ns in ["plant", "true", "model"] {
                add(ns, (p.specs)());
            }
        }
        if let Ok(c) = crate::control::entry(&self.config.controller) {
            add("controller", (c.specs)());
        }
        if let Ok(s) = crate::sim::scenario::entry(&self.config.scenario) {
            add("scenario", (s.specs)());
        }
        add("sim", SimSettings::specs());
        f
    }

    /// Whether `field` (from a [`crate::params::ConfigError`]) is one this case may name;
    /// an element index (`plant.kp[1]`) counts as its parameter.
    pub fn names_its_field(&self, field: &str) -> bool {
        let base = field.split('[').next().unwrap_or(field);
        !base.is_empty() && self.nameable_fields().iter().any(|f| f == base)
    }
}

/// `count` cases from `seed`, deterministic on every target.
pub fn cases(seed: u64, count: usize) -> Vec<Case> {
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    (0..count).map(|i| case(&mut rng, i)).collect()
}

fn case(rng: &mut ChaCha12Rng, index: usize) -> Case {
    let plant = PLANTS.choose(rng).expect("plants");
    let info = (plant.build)(&[]).expect("default plant").info().clone();
    let supported: Vec<_> = CONTROLLERS
        .iter()
        .filter(|c| (c.supports)(&info).is_ok())
        .collect();
    let controller = if rng.random_bool(0.05) {
        CONTROLLERS.choose(rng).expect("controllers")
    } else {
        supported.choose(rng).expect("every plant has a controller")
    };
    let scenario = SCENARIOS.choose(rng).expect("scenarios");
    let mut cfg = RunConfig::new(plant.id, controller.id, scenario.id);
    let pools: [(&str, Vec<ParamSpec>); 5] = [
        ("plant", (plant.specs)()),
        ("controller", (controller.specs)()),
        ("scenario", (scenario.specs)()),
        ("sim", sim_specs()),
        ("true", (plant.specs)()),
    ];
    // Short runs: the budget of the tests, not a limit of the playground.
    let duration = rng.random_range(0.005..0.4);
    cfg.set.push(("sim.duration".into(), short(duration)));
    for _ in 0..rng.random_range(0..=5) {
        let (ns, specs) = pools.choose(rng).expect("pools");
        if let Some(spec) = specs.choose(rng) {
            let v = in_range(rng, spec);
            cfg.set.push((format!("{ns}.{}", spec.key), v));
        }
    }
    let mut mutation = String::new();
    if rng.random_bool(0.5) {
        for _ in 0..rng.random_range(1..=2) {
            let m = mutate(rng, &mut cfg, &pools);
            if !mutation.is_empty() {
                mutation.push_str("; ");
            }
            mutation.push_str(&m);
        }
    }
    Case {
        index,
        config: cfg,
        mutation,
    }
}

/// Sim settings the generator draws in range; `duration`, `dt`, `control_period` and
/// `slowdown` are left to the mutations (drawn in range they make most runs long).
fn sim_specs() -> Vec<ParamSpec> {
    SimSettings::specs()
        .into_iter()
        .filter(|s| !["duration", "dt", "control_period", "slowdown"].contains(&s.key))
        .collect()
}

fn short(x: f64) -> String {
    format!("{x:.6}")
}

/// A uniformly random real in [lo, hi]: log-uniform when the range spans decades above 0.
fn real(rng: &mut ChaCha12Rng, lo: f64, hi: f64) -> f64 {
    if lo > 0.0 && hi / lo > 100.0 {
        // libm (crate::math), so a case is the same on every target.
        crate::math::exp(rng.random_range(crate::math::ln(lo)..=crate::math::ln(hi))).clamp(lo, hi)
    } else if lo == 0.0 && hi > 100.0 && rng.random_bool(0.7) {
        // Zero-based wide ranges: mostly log-uniform over [1e-3, hi], sometimes 0.
        if rng.random_bool(0.1) {
            0.0
        } else {
            crate::math::exp(rng.random_range(crate::math::ln(1e-3)..=crate::math::ln(hi))).min(hi)
        }
    } else {
        rng.random_range(lo..=hi)
    }
}

fn in_range(rng: &mut ChaCha12Rng, spec: &ParamSpec) -> String {
    match &spec.kind {
        ParamKind::Real { min, max } => real(rng, *min, *max).to_string(),
        ParamKind::Integer { min, max } => {
            // Favour small integers: horizons and iteration limits set the work per step.
            let hi = max.min(min + 60.0);
            let v = real(rng, min.max(1.0), hi.max(1.0))
                .round()
                .clamp(*min, *max);
            format!("{v}")
        }
        ParamKind::Bool => rng.random_bool(0.5).to_string(),
        ParamKind::Choice { options } => options.choose(rng).expect("options").to_string(),
        ParamKind::Vector { min, max } => {
            let n = spec.default.as_array().map_or(1, |a| a.len().max(1));
            (0..n)
                .map(|_| real(rng, *min, *max).to_string())
                .collect::<Vec<_>>()
                .join(",")
        }
    }
}

const BAD_VALUES: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e400",
    "",
    " ",
    "garbage",
    "0x10",
    "1,2,,3",
    "[1,2",
    "true",
    "-1",
    "0",
    "-0",
    "1e-320",
    "ünïcødé ✓",
    "١٢٣",
    "1;rm -rf /",
    "null",
    "{\"a\":1}",
    "\u{0}",
];

/// Apply one mutation; returns what it did.
fn mutate(
    rng: &mut ChaCha12Rng,
    cfg: &mut RunConfig,
    pools: &[(&str, Vec<ParamSpec>); 5],
) -> String {
    let pick_key = |rng: &mut ChaCha12Rng| -> (String, Option<ParamSpec>) {
        let all_sim = SimSettings::specs();
        let (ns, specs) = if rng.random_bool(0.2) {
            ("sim", &all_sim)
        } else {
            let (ns, s) = pools.choose(rng).expect("pools");
            (*ns, s)
        };
        match specs.choose(rng) {
            Some(s) => (format!("{ns}.{}", s.key), Some(s.clone())),
            None => ("sim.duration".into(), None),
        }
    };
    match rng.random_range(0..12) {
        0..=4 => {
            let (k, _) = pick_key(rng);
            let v = BAD_VALUES.choose(rng).expect("values").to_string();
            cfg.set.push((k.clone(), v.clone()));
            format!("{k}={v:?}")
        }
        5 => {
            // Out of range, just past either end or far beyond.
            let (k, spec) = pick_key(rng);
            let v = match spec.map(|s| s.kind) {
                Some(ParamKind::Real { min, max })
                | Some(ParamKind::Integer { min, max })
                | Some(ParamKind::Vector { min, max }) => match rng.random_range(0..4) {
                    0 => format!("{}", max * 10.0 + 1.0),
                    1 => format!("{}", min - 1.0),
                    2 => format!("{}", -max.abs() - 1.0),
                    _ => format!("{}", f64::MAX),
                },
                _ => "maybe".into(),
            };
            cfg.set.push((k.clone(), v.clone()));
            format!("{k}={v}")
        }
        6 => {
            // Wrong vector length.
            let (k, _) = pick_key(rng);
            let n = *[0usize, 1, 2, 3, 7, 64].choose(rng).expect("lengths");
            let v = (0..n)
                .map(|i| format!("{}", 0.1 * i as f64))
                .collect::<Vec<_>>()
                .join(",");
            cfg.set.push((k.clone(), v.clone()));
            format!("{k}=[{n} elements]")
        }
        7 => {
            // Unknown, ambiguous, unnamespaced or malformed keys.
            let k = [
                "plant.nope",
                "controller.",
                ".kp",
                "kp",
                "duration",
                "seed",
                "i1",
                "x.y.z",
                "",
                "sim",
                "ünï.cødé",
                "plant..m",
                "SIM.DURATION",
                "sim.duration ",
            ]
            .choose(rng)
            .expect("keys")
            .to_string();
            cfg.set.push((k.clone(), "1".into()));
            format!("key {k:?}")
        }
        8 => {
            // Unknown or malformed ids.
            let v = ["", "nope", "PID", "pid ", "ünïcødé", "../etc", "mpc_linear"]
                .choose(rng)
                .expect("ids")
                .to_string();
            let which = rng.random_range(0..3);
            match which {
                0 => cfg.plant = v.clone(),
                1 => cfg.controller = v.clone(),
                _ => cfg.scenario = v.clone(),
            }
            format!("{}={v:?}", ["plant", "controller", "scenario"][which])
        }
        9 => {
            // A duplicated key, the second value in range (later wins).
            match cfg.set.last().cloned() {
                Some((k, v)) => {
                    cfg.set.push((k.clone(), v));
                    format!("duplicate {k}")
                }
                None => String::from("nothing to duplicate"),
            }
        }
        10 => {
            // Durations, periods, steps, horizons and seeds at and past their ends.
            let (k, v) = [
                ("sim.duration", "0"),
                ("sim.duration", "-1"),
                ("sim.duration", "3600"),
                ("sim.duration", "1e9"),
                ("sim.control_period", "0"),
                ("sim.control_period", "-0.001"),
                ("sim.control_period", "10"),
                ("sim.control_period", "1e-5"),
                ("sim.dt", "0"),
                ("sim.dt", "1e-6"),
                ("sim.dt", "0.01"),
                ("sim.seed", "-1"),
                ("sim.seed", "18446744073709551616"),
                ("sim.seed", "9007199254740991"),
                ("sim.slowdown", "1e6"),
                ("controller.horizon", "0"),
                ("controller.horizon", "200"),
                ("controller.np", "400"),
                ("controller.nu", "0"),
                ("controller.max_iter", "1"),
            ]
            .choose(rng)
            .expect("edges");
            cfg.set.push((k.to_string(), v.to_string()));
            format!("{k}={v}")
        }
        _ => {
            // A very long value.
            let (k, _) = pick_key(rng);
            let v = "9".repeat(5000);
            cfg.set.push((k.clone(), v));
            format!("{k}=[5000 digits]")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shortcut the wasm test takes must agree with the settings a build resolves.
    #[test]
    fn fits_budget_agrees_with_the_built_settings() {
        let mut both = 0;
        for c in cases(11, 600)
            .iter()
            .filter(|c| c.config.controller != "pi-zn")
        {
            if let Ok(sim) = c.config.build() {
                assert_eq!(
                    c.fits_budget(),
                    c.runnable(sim.settings()),
                    "{:?}",
                    c.config
                );
                both += 1;
            }
        }
        assert!(both > 100, "{both} buildable cases");
    }

    #[test]
    fn the_stream_is_deterministic_and_covers_every_plant_and_controller() {
        let a = cases(7, 400);
        let b = cases(7, 400);
        assert_eq!(
            serde_json::to_string(&a).unwrap(),
            serde_json::to_string(&b).unwrap()
        );
        for p in PLANTS {
            assert!(a.iter().any(|c| c.config.plant == p.id), "{}", p.id);
        }
        for c in CONTROLLERS {
            assert!(a.iter().any(|k| k.config.controller == c.id), "{}", c.id);
        }
        let mutated = a.iter().filter(|c| !c.mutation.is_empty()).count();
        assert!((120..280).contains(&mutated), "{mutated} of 400 mutated");
    }

    #[test]
    fn in_range_values_parse_and_lie_in_their_range() {
        let mut rng = ChaCha12Rng::seed_from_u64(3);
        for spec in (crate::control::entry("mpc-linear").unwrap().specs)() {
            for _ in 0..50 {
                let v = in_range(&mut rng, &spec);
                // A short training for the draws of controller.model=learned (each would
                // otherwise train for a second and a half): the value under test comes last.
                let cfg = RunConfig::new("soft-joint", "mpc-linear", "step")
                    .with("controller.nn_data", "10")
                    .with("controller.nn_epochs", "2")
                    .with(&format!("controller.{}", spec.key), &v);
                // Building may fail for cross-field reasons, never for this value's range.
                if let Err(e) = cfg.build() {
                    assert!(
                        !e.message.contains("outside the valid range"),
                        "{} = {v}: {e}",
                        spec.key
                    );
                }
            }
        }
    }
}
