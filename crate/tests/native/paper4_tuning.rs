#![cfg(not(target_arch = "wasm32"))]
//! Paper 4, chapter 6: the disturbed MPC models of section 6.3 and the automatic tuning of
//! W = [Q, R, S] on eq. (6.7) (`paper4-tuning`), on bounded samples of the experiment's own
//! searches (the full searches run in `experiment run paper4-tuning` and `cargo xtask bench`).

use control_playground::control::design_linearization;
use control_playground::control::soft_models::{identify_joint, Disturbance, ModelKind, SoftModel};
use control_playground::experiments;
use control_playground::plant;
use control_playground::tune::{evaluate, Evaluation, Tuner};

fn model(kind: ModelKind, d: Disturbance) -> SoftModel {
    let joint = plant::build("soft-joint", &[]).unwrap();
    let (lo, hi) = joint.input_limits();
    let id = identify_joint(joint.as_ref(), 11, 1.0, 1).unwrap();
    SoftModel::new(kind, id, lo, hi, d).unwrap()
}

/// Section 6.3's disturbances act on the model as eq. (3.9)'s I θ̈ + K_d θ̇ = torque says: the
/// θ̈ row's damping entry is −K_d/I, its torque entries (stiffness, pressures) scale with
/// 1/I, and K_s scales the torque — checked on the linearised models, for both sets and the
/// torque model.
#[test]
fn the_disturbances_scale_the_models_inertia_damping_and_stiffness() {
    for kind in [ModelKind::Impedance4, ModelKind::Torque] {
        let (a0, b0) = design_linearization(&model(kind, Disturbance::default()), 0.0);
        let set1 = Disturbance {
            inertia: 1.5,
            k_d: 1.5,
            k_s: 1.0,
        };
        let set2 = Disturbance {
            inertia: 1.0,
            k_d: 0.5,
            k_s: 1.5,
        };
        let (a1, b1) = design_linearization(&model(kind, set1), 0.0);
        let (a2, b2) = design_linearization(&model(kind, set2), 0.0);
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * (1.0 + y.abs());
        // Set 1: K_d/I unchanged, every torque term over 1.5.
        assert!(close(a1[(1, 1)], a0[(1, 1)]), "{kind:?}: {a1} vs {a0}");
        for j in [0, 2, 3] {
            assert!(close(a1[(1, j)], a0[(1, j)] / 1.5), "{kind:?} A[1,{j}]");
        }
        for j in 0..2 {
            assert!(close(b1[(1, j)], b0[(1, j)] / 1.5), "{kind:?} B[1,{j}]");
        }
        // Set 2: half the damping; the stiffness ×1.5. The planar model's spring multiplies
        // every torque term (eq. 3.9: K_s (θ_ss(P_D) − θ_ss(P))); the torque model's only the
        // −K_s(θ) θ term (its pressures act through β).
        assert!(close(a2[(1, 1)], 0.5 * a0[(1, 1)]), "{kind:?} damping");
        match kind {
            ModelKind::Impedance4 => {
                for j in [2, 3] {
                    assert!(close(a2[(1, j)], 1.5 * a0[(1, j)]), "A[1,{j}]");
                }
                assert!(close(b2[(1, 0)], 1.5 * b0[(1, 0)]));
            }
            _ => {
                assert!(close(a2[(1, 0)], 1.5 * a0[(1, 0)]), "stiffness");
                assert!(close(a2[(1, 2)], a0[(1, 2)]), "β0 untouched");
            }
        }
        // The pressure rows are the valves', not the link's: untouched.
        for i in [2, 3] {
            for j in 0..4 {
                assert_eq!(a1[(i, j)], a0[(i, j)]);
                assert_eq!(a2[(i, j)], a0[(i, j)]);
            }
        }
    }
}

/// The MPC's own copy of the plant is not an identified model: disturbing it is an error that
/// names the factor.
#[test]
fn a_disturbance_of_the_plants_own_copy_is_refused() {
    let cfg = control_playground::config::RunConfig::new("soft-joint", "mpc-linear", "step")
        .with("controller.model_k_s", "1.5");
    let e = cfg.build().err().expect("refused");
    assert_eq!(e.field, "controller.model_k_s");
}

/// The experiment's first search (set 1) on a bounded sample — 20 s of the sequence (one
/// 30° step), six Nelder–Mead iterations: the hand-tuned W leaves the disturbed planar
/// MPC in a limit cycle (overshoot over 100 %, tens of oscillations), and the first simplex
/// steps already find a W that settles the step, as the thesis's first iterations did.
#[test]
fn a_few_simplex_steps_break_the_hand_tuned_limit_cycle() {
    let exp = experiments::find("paper4-tuning").unwrap();
    let short = [("sim.duration".to_string(), "20".to_string())];
    let mut reqs = experiments::tune_requests(exp, &short).unwrap();
    assert_eq!(reqs.len(), 2);
    let mut req = reqs.remove(0);
    req.iterations = Some(6);
    let base = req.config.clone();
    let mut t = Tuner::new(req).unwrap();
    let obj = t.objective().clone();
    let hand = control_playground::report::run(base.clone()).unwrap();
    let hm = hand.metrics.outputs[0].mean_step.clone().unwrap();
    assert!(
        hm.overshoot_pct > 100.0 && hm.oscillations > 10.0,
        "hand-tuned on set 1: {hm:?}"
    );
    let start = evaluate(&base, &obj).cost;
    t.run_with(|cfgs| cfgs.iter().map(|c| evaluate(c, &obj)).collect());
    let (_, best) = t.best();
    assert!(best < 0.2 * start, "eq. (6.7): {start} → {best}");
    let tuned = control_playground::report::run(t.best_config()).unwrap();
    let tm = tuned.metrics.outputs[0].mean_step.clone().unwrap();
    assert!(
        tm.overshoot_pct < 30.0 && tm.oscillations <= 2.0,
        "tuned on set 1: {tm:?}"
    );
}

/// Negative weights are impossible by construction: every weight is searched in a log range,
/// and whatever costs the optimiser is told, it proposes only values inside the ranges. Here
/// it is told costs that fall as the weights do (the direction that took the thesis's
/// fminsearch to negative S), for 150 iterations without a single closed-loop run.
#[test]
fn the_search_never_proposes_a_weight_outside_its_positive_range() {
    let exp = experiments::find("paper4-tuning").unwrap();
    for (tuning, mut req) in exp
        .tuning
        .iter()
        .zip(experiments::tune_requests(exp, &[]).unwrap())
    {
        assert!(
            tuning.params.iter().all(|p| p.ends_with(":log")),
            "{:?}",
            tuning.params
        );
        req.iterations = Some(150);
        let mut t = Tuner::new(req).unwrap();
        let dims = t.space().dims.clone();
        let mut lowest = vec![f64::INFINITY; dims.len()];
        while let Some(cfgs) = t.ask() {
            let evals: Vec<Evaluation> = cfgs
                .iter()
                .map(|c| {
                    let w: Vec<f64> = dims
                        .iter()
                        .map(|d| {
                            let v: f64 = c
                                .set
                                .iter()
                                .rev()
                                .find(|(k, _)| *k == d.key)
                                .unwrap()
                                .1
                                .parse()
                                .unwrap();
                            assert!(v >= d.lo && v <= d.hi && v > 0.0, "{} = {v}", d.key);
                            v
                        })
                        .collect();
                    for (l, v) in lowest.iter_mut().zip(&w) {
                        *l = l.min(*v);
                    }
                    Evaluation {
                        cost: w.iter().sum(),
                        penalty: None,
                    }
                })
                .collect();
            t.tell(&evals);
        }
        // And it did press against the lower bounds.
        for (d, l) in dims.iter().zip(&lowest) {
            assert!(*l < 1.01 * d.lo, "{}: lowest {l}", d.key);
        }
    }
}

/// Each search's optimum goes to its own variant only.
#[test]
fn each_searchs_optimum_goes_to_its_own_variant() {
    let exp = experiments::find("paper4-tuning").unwrap();
    let w = |q: &str| vec![("controller.q".to_string(), q.to_string())];
    let jobs = experiments::jobs_tuned(exp, &[], &[w("1.25"), w("2.5")]).unwrap();
    for j in &jobs {
        let r = j.config.resolve().unwrap();
        let q = r
            .controller
            .iter()
            .rev()
            .find(|(k, _)| k == "q")
            .map(|(_, v)| v.clone());
        let label = exp.variants[j.variant].label;
        let want = match label {
            "set 1, tuned" => Some("1.25".to_string()),
            "set 2, tuned" => Some("2.5".to_string()),
            _ => None,
        };
        assert_eq!(q, want, "{label}");
    }
}

/// `search.iterations` caps every search of an experiment, and is refused where it means
/// nothing, naming itself.
#[test]
fn search_overrides_cap_the_searches_and_name_their_field() {
    let exp = experiments::find("paper4-tuning").unwrap();
    let set = |k: &str, v: &str| vec![(k.to_string(), v.to_string())];
    let reqs = experiments::tune_requests(exp, &set("search.iterations", "4")).unwrap();
    assert!(reqs.iter().all(|r| r.iterations == Some(4)));
    // The run configurations never see it.
    let jobs = experiments::jobs(exp, &set("search.iterations", "4")).unwrap();
    assert!(jobs
        .iter()
        .all(|j| j.config.set.iter().all(|(k, _)| !k.starts_with("search."))));
    for (k, v) in [
        ("search.iterations", "0"),
        ("search.iterations", "x"),
        ("search.agents", "3"),
    ] {
        let e = experiments::tune_requests(exp, &set(k, v)).err().unwrap();
        assert_eq!(e.field, k);
    }
    let other = experiments::find("paper4-models").unwrap();
    let e = experiments::jobs(other, &set("search.iterations", "4"))
        .err()
        .unwrap();
    assert_eq!(e.field, "search.iterations");
}
