//! Paper 4, section 5.3 (King Louie): one single-joint MPC per joint of the coupled soft arm,
//! each on a model identified on its own joint's bench experiments.

use control_playground::config::RunConfig;
use control_playground::experiments;
use control_playground::report::run;

fn variant(label: &str) -> RunConfig {
    let exp = experiments::find("paper4-king-louie").unwrap();
    let v = exp.variants.iter().find(|v| v.label == label).unwrap();
    let mut cfg = RunConfig::new(v.plant, v.controller, v.scenario);
    for (k, val) in exp.set.iter().chain(v.set) {
        cfg = cfg.with(k, val);
    }
    cfg
}

#[test]
fn king_louie_reaches_both_targets_with_the_torque_model_and_each_joint_is_identified_alone() {
    let r = run(variant("torque")).unwrap();
    let j = r.to_json();
    assert_eq!(j["status"]["finished"], true);
    for (o, (settle, sse)) in r.metrics.outputs.iter().zip([(2.0, 1.0), (4.0, 7.0)]) {
        let m = o.mean_step.as_ref().unwrap();
        assert!(
            m.settling_time < settle
                && m.steady_state_error.to_degrees() < sse
                && m.oscillations < 10.0,
            "{}: {m:?}",
            o.name
        );
    }
    // Each joint's β comes from its own load-cell experiment (the arm's are 0.2 and 0.15
    // N·m/psi; the bench never reads them).
    let joints = j["params"]["controller"]["independent_joints"]
        .as_array()
        .unwrap();
    assert_eq!(joints.len(), 2);
    for (jj, beta) in joints.iter().zip([0.2, 0.15]) {
        let b = jj["identified"]["torque"]["beta0"].as_f64().unwrap();
        assert!((b - beta).abs() < 0.05 * beta, "β {b} vs {beta}");
    }
}

#[test]
fn the_planar_models_cycle_on_the_arm_as_on_the_single_joint() {
    // Fig. 5.3's ranking (planar best) does not hold on our arm: the planar structure
    // (eq. 3.29, P_D straight into θ̈) cycles on both joints, as in paper4-models.
    for label in ["4-state planar", "learned"] {
        let r = run(variant(label).with("sim.duration", "20")).unwrap();
        for o in &r.metrics.outputs {
            let m = o.mean_step.as_ref().unwrap();
            assert!(
                m.oscillations > 10.0 && m.overshoot_pct > 50.0,
                "{label} {}: {m:?}",
                o.name
            );
        }
    }
}

#[test]
fn independent_joints_are_refused_where_they_cannot_be_built() {
    let Err(e) =
        run(RunConfig::new("scara", "mpc-linear", "step")
            .with("controller.independent_joints", "true"))
    else {
        panic!("built");
    };
    assert_eq!(e.field, "controller.independent_joints", "{e:?}");
}
