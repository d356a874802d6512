#![cfg(not(target_arch = "wasm32"))]
//! The papers' claims as data: their sources, their JSON, their recorded reasons; the
//! calibrations that fit the unstated parameters, rerun; the presets; a run reproduced from
//! its own record.

use control_playground::config::RunConfig;
use control_playground::experiments::{self, claims, EXPERIMENTS};
use control_playground::tune::{evaluate, Tuner};
use serde_json::Value;

/// Every claim's id is unique and names its paper, and its source cites only sections,
/// figures, tables and equations that the paper has (the anchor list is taken from the
/// papers' texts, `claims::ANCHORS`).
#[test]
fn every_claim_cites_what_its_paper_has() {
    let mut ids = std::collections::HashSet::new();
    let mut n = 0;
    for e in EXPERIMENTS {
        let paper = claims::paper_number(e.id).expect("experiment ids start with paperN");
        let anchors = claims::ANCHORS
            .iter()
            .find(|(p, _)| *p == paper)
            .map(|(_, a)| *a)
            .unwrap();
        for c in e.claims {
            n += 1;
            assert!(ids.insert(c.id), "duplicate claim id {}", c.id);
            assert!(c.id.starts_with(&format!("paper{paper}.")), "{}", c.id);
            let cited = claims::cited_anchors(c.source);
            assert!(!cited.is_empty(), "{}: '{}' cites nothing", c.id, c.source);
            for a in cited {
                assert!(
                    anchors.contains(&a.as_str()),
                    "{}: paper {paper} has no '{a}'",
                    c.id
                );
            }
            assert!(
                !c.statement.is_empty() && !c.paper_text.is_empty(),
                "{}",
                c.id
            );
            assert!(
                !c.tolerance.reason.is_empty(),
                "{}: a tolerance needs its reason",
                c.id
            );
            for v in c.ours.variants() {
                assert!(
                    e.variants.iter().any(|x| x.label == v),
                    "{}: no variant '{v}'",
                    c.id
                );
            }
            for a in c.sweep {
                assert!(a.lo < a.hi && !a.why.is_empty(), "{}: {a:?}", c.id);
            }
        }
    }
    assert!(
        n >= 40,
        "papers 4 and 5 register their headline claims ({n})"
    );
}

const KEYS: &[&str] = &[
    "id",
    "experiment",
    "source",
    "statement",
    "paper_value",
    "ours",
    "tolerance",
    "verdict",
    "role",
];

/// Every experiment with claims, run once for the tests below as `control-playground claims`
/// runs it (its defaults, two threads): each paper's evaluated claims, papers 1 to 5.
fn all_claims() -> &'static [Vec<Value>] {
    static ALL: std::sync::OnceLock<Vec<Vec<Value>>> = std::sync::OnceLock::new();
    ALL.get_or_init(|| {
        (1..=5u32)
            .map(|n| {
                let mut cs = Vec::new();
                for e in EXPERIMENTS
                    .iter()
                    .filter(|e| !e.claims.is_empty() && claims::paper_number(e.id) == Some(n))
                {
                    let rep = experiments::run_report(
                        e,
                        &[],
                        false,
                        &control_playground::parallel::Threads(2),
                    )
                    .unwrap();
                    let got = rep["claims"].as_array().unwrap().clone();
                    assert_eq!(got.len(), e.claims.len(), "{}", e.id);
                    cs.extend(got);
                }
                cs
            })
            .collect()
    })
}

/// Every paper's claims: each has the keys the issue fixes, a verdict other than `holds`
/// comes with a recorded reason (none is a `defect`), and the summary counts them.
#[test]
fn claims_json_has_its_keys_and_no_failure_is_unexplained() {
    let all: Vec<Value> = all_claims().concat();
    for c in &all {
        for k in KEYS {
            assert!(c.get(*k).is_some(), "{}: no '{k}'", c["id"]);
        }
        let verdict = c["verdict"].as_str().unwrap();
        assert!(["holds", "fails", "not-comparable"].contains(&verdict));
        assert!(["calibration", "prediction"].contains(&c["role"].as_str().unwrap()));
        if verdict != "holds" {
            let kind = c["reason_kind"].as_str().unwrap();
            assert_ne!(kind, "defect", "{}: {}", c["id"], c["reason"]);
            assert!(!c["reason"].as_str().unwrap().is_empty());
        } else {
            assert!(c.get("reason_kind").is_none(), "{c}");
        }
        // `ours` is computed: a number, or null with the reason in ours_note.
        assert!(c["ours"].is_number() || c["ours_note"].is_string(), "{c}");
    }
    let s = claims::summary(&all);
    let n = |k: &str| s[k].as_u64().unwrap() as usize;
    assert_eq!(n("holds") + n("fails") + n("not_comparable"), all.len());
    let by_kind: u64 = s["by_reason_kind"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(by_kind as usize, n("fails") + n("not_comparable"));
    // The calibration targets, per paper: Fig. 3a's fifteen statements (paper 1), the H2
    // index (2), none (3), Table 4.1's 2-state row (4), Fig. 2's K_u and T_u (5).
    let targets: Vec<u64> = all_claims()
        .iter()
        .map(|cs| claims::summary(cs)["calibration_targets"].as_u64().unwrap())
        .collect();
    assert_eq!(targets, [15, 1, 0, 3, 4]);
}

/// Papers 1–3: Fig. 3a's statement — paper 1's calibration target — holds at every
/// frequency, and so do the claims the papers' texts support on our models. The claims
/// whose verdict holds carry no reason, so a change that breaks one (the SCARA leaving its
/// line, the motor no longer helping the PAM) shows as a defect in the test above.
#[test]
fn papers_1_to_3_calibration_holds_and_their_supported_claims_hold() {
    let all: Vec<Value> = all_claims()[..3].concat();
    let by_id = |id: &str| {
        all.iter()
            .find(|c| c["id"] == id)
            .unwrap_or_else(|| panic!("{id}"))
    };
    for c in all.iter().filter(|c| c["role"] == "calibration") {
        assert_eq!(c["verdict"], "holds", "{}: ours {}", c["id"], c["ours"]);
    }
    for id in [
        "paper1.fig3b.two_stage_below_coarse20_1hz",
        "paper1.fig6.two_stage_least_error_1hz",
        "paper1.fig8b.motor_improves_1hz",
        "paper2.s6.stable_noisy",
        "paper3.fig4.tracks_with_force",
    ] {
        assert_eq!(by_id(id)["verdict"], "holds", "{id}: {}", by_id(id)["ours"]);
    }
}

/// The value of the parameter `key` (`plant.a`, `sim.control_period`) in a default run of
/// that plant: what the code stores as the calibrated default.
fn stored(plant: &str, controller: &str, scenario: &str, key: &str) -> f64 {
    let r = control_playground::report::run(
        RunConfig::new(plant, controller, scenario).with("sim.duration", "0.01"),
    )
    .unwrap();
    experiments::param_at(&r.params, &format!("params.{key}"))
        .unwrap()
        .unwrap()
}

/// Run an experiment's calibration search as `experiment run` does and return its optimum.
fn calibrate(id: &str) -> Vec<(String, String)> {
    let e = experiments::find(id).unwrap();
    let req = experiments::tune_requests(e, &[]).unwrap().remove(0);
    let mut t = Tuner::new(req).unwrap();
    let obj = t.objective().clone();
    t.run_with(|cfgs| control_playground::parallel::map(cfgs, 2, |c| evaluate(c, &obj)));
    t.space().assignments(&t.best().0)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * b.abs()
}

/// Rerunning paper 5's calibration gives the stored default sample time; it starts from the
/// plausible 1 ms, so a stored value that is not the search's optimum fails here.
#[test]
fn paper5_calibration_reproduces_the_stored_sample_time() {
    let best = calibrate("paper5-calibrate");
    assert_eq!(best.len(), 1);
    assert_eq!(best[0].0, "sim.control_period");
    let fitted: f64 = best[0].1.parse().unwrap();
    let stored = stored("direct-drive", "pi-zn", "multi-step", "sim.control_period");
    assert!(close(fitted, stored), "fitted {fitted}, stored {stored}");
    assert!(
        (fitted - 0.001).abs() > 1e-4,
        "the search moved from the plausible 1 ms"
    );
}

/// Rerunning paper 2's calibration (Nelder–Mead over H2's control weight on the paper's
/// performance index 6.102, from w_u = 1) gives the pendulum's stored default, whose design
/// has that index.
#[test]
fn paper2_calibration_reproduces_the_stored_h2_weight() {
    let best = calibrate("paper2-calibrate");
    assert_eq!(best.len(), 1);
    assert_eq!(best[0].0, "controller.w_u");
    let fitted: f64 = best[0].1.parse().unwrap();
    let stored_w = stored("triple-pendulum", "h2", "regulate", "controller.w_u");
    assert!(
        close(fitted, stored_w),
        "fitted {fitted}, stored {stored_w}"
    );
    assert!((fitted - 1.0).abs() > 0.1, "the search moved from w_u = 1");
    let norm = stored("triple-pendulum", "h2", "regulate", "controller.h2_norm");
    assert!(
        (norm / 6.102 - 1.0).abs() < 1e-4,
        "H2 norm {norm} at the stored weight"
    );
}

/// Rerunning paper 4's calibration (Nelder–Mead over a = b, I, K_d on Table 4.1's 2-state
/// row) gives the soft joint's stored defaults.
#[test]
fn paper4_calibration_reproduces_the_stored_joint() {
    let best = calibrate("paper4-calibrate");
    let keys: Vec<&str> = best.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(keys, ["plant.a", "plant.b", "plant.inertia", "plant.k_d"]);
    for (k, v) in &best {
        let fitted: f64 = v.parse().unwrap();
        let stored = stored("soft-joint", "pid", "step", k);
        assert!(
            close(fitted, stored),
            "{k}: fitted {fitted}, stored {stored}"
        );
    }
}

/// `plant.preset=plausible` is exactly the values picked before calibration: the same run,
/// bit for bit, as those values given one by one; and the preset in force is recorded.
#[test]
fn the_plausible_preset_is_the_old_values_and_is_recorded() {
    let base = RunConfig::new("soft-joint", "mpc-linear", "step").with("sim.duration", "1");
    let by_preset =
        control_playground::report::run(base.clone().with("plant.preset", "plausible")).unwrap();
    let mut by_hand = base.clone();
    for (k, v) in [
        ("plant.a", "8"),
        ("plant.b", "8"),
        ("plant.inertia", "0.025"),
        ("plant.k_d", "0.08"),
    ] {
        by_hand = by_hand.with(k, v);
    }
    let by_hand = control_playground::report::run(by_hand).unwrap();
    assert_eq!(by_preset.trace.state, by_hand.trace.state);
    assert_eq!(by_preset.params["plant"]["preset"], "plausible");
    assert_eq!(by_hand.params["plant"]["preset"], "calibrated");
    // An override after the preset still wins.
    let r = control_playground::report::run(
        base.with("plant.preset", "plausible").with("plant.a", "3"),
    )
    .unwrap();
    assert_eq!(r.params["plant"]["a"], 3.0);
    assert_eq!(r.params["plant"]["b"], 8.0);
}

/// The `--set` value of a recorded parameter (vectors comma-separated).
fn text(v: &Value) -> String {
    match v {
        Value::Array(a) => a.iter().map(text).collect::<Vec<_>>().join(","),
        Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}

/// A run whose true plant and model differ (paper 2's parameter variation, paper 3's unknown
/// tip force) records both, and its recorded plant, model, scenario and simulation settings
/// fed back through `--set` reproduce it bit for bit.
#[test]
fn a_run_is_reproducible_from_its_own_record() {
    // The deterministic clock: wall-clock solve times differ between any two runs.
    for base in [
        RunConfig::new("scara", "ctc-predictive", "line")
            .with("true.tip_force", "2")
            .with("sim.timing", "iterations"),
        RunConfig::new("triple-pendulum", "hinf-smc", "regulate")
            .with("true.i1", "0.0115")
            .with("sim.timing", "iterations")
            .with("sim.duration", "2"),
        RunConfig::new("soft-joint", "pid", "step")
            .with("plant.preset", "plausible")
            .with("model.k_d", "0.1")
            .with("sim.timing", "iterations")
            .with("sim.duration", "2"),
    ] {
        let first = control_playground::report::run(base.clone()).unwrap();
        let p = &first.params;
        assert_ne!(
            p["plant"], p["model"],
            "{}: the model's beliefs are recorded",
            base.plant
        );
        let mut again = RunConfig::new(&base.plant, &base.controller, &base.scenario);
        for (ns, block) in [
            ("true", "plant"),
            ("model", "model"),
            ("scenario", "scenario"),
            ("sim", "sim"),
        ] {
            for (k, v) in p[block].as_object().unwrap() {
                match (ns, k.as_str()) {
                    (_, "preset") => again = again.with("plant.preset", &text(v)),
                    ("sim", "substeps" | "rk4_step") => {}
                    _ => again = again.with(&format!("{ns}.{k}"), &text(v)),
                }
            }
        }
        for (k, v) in &base.set {
            if k.starts_with("controller.") {
                again = again.with(k, v);
            }
        }
        let second = control_playground::report::run(again).unwrap();
        assert_eq!(first.to_json(), second.to_json(), "{}", base.plant);
    }
}

/// The claims tables of docs/paperN.md are what the claims give today: each paper's
/// experiments run as `control-playground claims --paper N` runs them, rendered as
/// `--format markdown`, equal to the text between the markers that `cargo xtask docs`
/// writes. A change that moves any verdict or number of ours fails here until the docs are
/// regenerated.
#[test]
fn docs_claims_are_current() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs");
    let mut stale = Vec::new();
    for (i, all) in all_claims().iter().enumerate() {
        let want = claims::markdown(all);
        let path = root.join(format!("paper{}.md", i + 1));
        let doc = std::fs::read_to_string(&path).unwrap();
        let b = doc
            .find(claims::DOCS_BEGIN)
            .unwrap_or_else(|| panic!("{}: no DOCS_BEGIN marker", path.display()))
            + claims::DOCS_BEGIN.len();
        let e = doc[b..]
            .find(claims::DOCS_END)
            .unwrap_or_else(|| panic!("{}: no DOCS_END marker", path.display()))
            + b;
        if doc[b..e].trim() != want.trim() {
            stale.push(format!("docs/paper{}.md", i + 1));
        }
    }
    assert!(
        stale.is_empty(),
        "out of date, run `cargo xtask docs`: {}",
        stale.join(", ")
    );
}
