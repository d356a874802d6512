#![cfg(not(target_arch = "wasm32"))]
//! Paper 4, chapter 3: the soft joint's identified controller models in `mpc-linear`
//! (`controller.model`), identified on a simulated bench — discretisation, state selection,
//! what was identified, and the closed loop on the step sequence.
//!
//! These tests check mechanisms on one joint: the values picked before calibration
//! (`plant.preset=plausible`: valves of 125 ms, I = 0.025 kg·m²), for which they were
//! sized. What the calibrated joint predicts against the thesis is the claims' business
//! (`paper4-models`' claims and their sweeps over the valve and the inertia).

use control_playground::config::RunConfig;
use control_playground::control::mpc_linear::{
    discretize, learned_model, Discretization, MpcLinearParams,
};
use control_playground::control::soft_models::{
    identify_joint, state_map, Disturbance, ModelKind, SoftModel,
};
use control_playground::control::{design_linearization, linearization_at};
use control_playground::params::Params;
use control_playground::plant::{self, Plant};
use control_playground::report::run;

/// The joint of these tests (see the module docs).
fn plausible() -> Vec<(String, String)> {
    plant::preset_overrides("soft-joint", "plausible").unwrap()
}

fn model(kind: ModelKind) -> SoftModel {
    let joint = plant::build("soft-joint", &plausible()).unwrap();
    let (lo, hi) = joint.input_limits();
    let mut id = identify_joint(joint.as_ref(), 11, 1.0, 1).unwrap();
    if kind == ModelKind::Learned {
        let p = MpcLinearParams::from_overrides("controller", &[]).unwrap();
        id.learned = Some(learned_model(joint.as_ref(), &p).unwrap().0);
    }
    SoftModel::new(kind, id, lo, hi, Disturbance::default()).unwrap()
}

#[test]
fn tustin_exactly_where_a_is_singular() {
    let t = 1.0 / 300.0;
    for (kind, want) in [
        (ModelKind::Impedance2, Discretization::ZeroOrderHold),
        (ModelKind::Impedance4, Discretization::Bilinear),
        (ModelKind::Torque, Discretization::ZeroOrderHold),
        (ModelKind::Learned, Discretization::Bilinear),
    ] {
        let m = model(kind);
        let (a, b) = design_linearization(&m, 0.0);
        let (ad, bd, how) = discretize(kind, &a, &b, t).unwrap();
        assert_eq!(how, want, "{kind:?}");
        // Eq. (3.11)'s A has no θ column: the planar models' A (eqs. 3.11, 3.29) is
        // singular, the others not.
        let theta_col = a.column(0).norm();
        assert_eq!(
            theta_col == 0.0,
            matches!(kind, ModelKind::Impedance4 | ModelKind::Learned),
            "{kind:?}: A = {a}"
        );
        // And the result is the transform it claims: Tustin satisfies
        // (I − AT/2) A_d = I + AT/2; ZOH has A_d = e^{AT} (eigenvalues e^{λT}).
        let n = a.nrows();
        let i = nalgebra::DMatrix::<f64>::identity(n, n);
        if how == Discretization::Bilinear {
            assert!(((&i - &a * (t / 2.0)) * &ad - (&i + &a * (t / 2.0))).norm() < 1e-12);
            assert!(((&i - &a * (t / 2.0)) * &bd - &b * t).norm() < 1e-12);
        } else {
            let ea = a.complex_eigenvalues();
            let ed = ad.complex_eigenvalues();
            for l in ea.iter() {
                let z = (l * t).exp();
                assert!(
                    ed.iter().any(|e| (e - z).norm() < 1e-9),
                    "{kind:?}: e^λT = {z} not in {ed}"
                );
            }
        }
        // A plant Jacobian is never Tustin'd, singular or not.
        let (.., how) = discretize(ModelKind::Plant, &a, &b, t).unwrap();
        assert_eq!(how, Discretization::ZeroOrderHold);
    }
}

#[test]
fn the_models_pick_their_states_out_of_the_joints_measurement_by_name() {
    let joint = plant::build("soft-joint", &[]).unwrap();
    assert_eq!(
        state_map(model(ModelKind::Impedance2).info(), joint.info()).unwrap(),
        vec![0, 1]
    );
    assert_eq!(
        state_map(model(ModelKind::Impedance4).info(), joint.info()).unwrap(),
        vec![0, 1, 2, 3]
    );
    // A plant without a soft joint's states cannot be identified: the error names the field.
    let e = RunConfig::new("triple-pendulum", "mpc-linear", "regulate")
        .with("controller.model", "torque")
        .build()
        .err()
        .unwrap();
    assert_eq!(e.field, "controller.model");
}

#[test]
fn the_identified_torque_model_predicts_the_joints_static_torque() {
    // Independent of the fit's own residual: the joint's torque at mid-range pressures and a
    // few angles inside ±15°, against the torque model's prediction with the link fit's
    // stiffness correction (the rig's K_sm is a one-bladder average).
    let joint = plant::soft_joint::SoftJoint::new(
        plant::soft_joint::SoftJointParams::from_overrides("plant", &plausible()).unwrap(),
    )
    .unwrap();
    let m = model(ModelKind::Torque);
    let id = m.identification();
    for th in [-10f64, -4.0, 3.0, 9.0] {
        let th = th.to_radians();
        let truth = joint.actuator().torque(th, 12.5, 12.5);
        let pred = id.torque.torque(th, 12.5, 12.5) - id.link.stiffness_correction * th;
        assert!((pred - truth).abs() < 0.01, "θ = {th}: {pred} vs {truth}");
    }
    // And the tangent plane of the identified map is the joint's: α2 = −α3 ≈ β/K_s at
    // mid-range (the static balance β0 P0 − β1 P1 = K_s θ, plus the pressure stiffness).
    let (a, _) = linearization_at(
        &model(ModelKind::Impedance4),
        &[0.0, 0.0, 12.5, 12.5],
        &[12.5, 12.5],
        0.0,
    );
    let k_over_i = -a[(1, 2)]; // K_s α2 / I with a minus: eq. (3.11)
    let i = id.link.inertia;
    let alpha2 = k_over_i * i / (id.torque.k_sm + id.link.stiffness_correction);
    assert!((alpha2 - 0.09 / 1.2).abs() < 0.15 * 0.075, "α2 = {alpha2}");
}

#[test]
fn every_model_closes_the_loop_on_the_step_sequence() {
    // Paper 4's step sequence (30° steps from −60° to 60° every 10 s) at 300 Hz, horizon 20,
    // Q = 6.5, R = 0.01, S = 0.0005; the planar model re-linearised every step as the thesis
    // updates its tangent plane. Each loop settles every step (one that rings or drifts would
    // not).
    for (kind, relin) in [
        ("impedance2", "false"),
        ("impedance4", "true"),
        ("torque", "false"),
    ] {
        let r = run(RunConfig::new("soft-joint", "mpc-linear", "step-sequence")
            .with("plant.preset", "plausible")
            .with("controller.model", kind)
            .with("controller.relinearize", relin))
        .unwrap();
        let j = r.to_json();
        assert_eq!(j["status"]["finished"], true, "{kind}");
        let ms = &j["metrics"]["outputs"][0]["mean_step"];
        let settle = ms["settling_time"].as_f64().unwrap();
        let sse = ms["steady_state_error"].as_f64().unwrap().to_degrees();
        assert!(settle < 4.0, "{kind}: settling {settle} s");
        if kind == "impedance4" {
            // The planar model's θ enters no derivative (eq. 3.11), so its steady states are
            // a family: any angle holds at any balanced pressures. Without the thesis's
            // pressure targets (eq. 4.3) in the cost nothing picks the pressures that hold
            // the reference, and the loop settles tens of degrees off.
            assert!(sse > 5.0, "{kind}: {sse}°");
        } else {
            assert!(sse < 1.0, "{kind}: steady-state error {sse}°");
        }
        // The identification is in the run's controller info.
        assert_eq!(j["params"]["controller"]["identified"]["kind"], kind);
    }
}

/// The thesis's MPC as the paper-4 experiments run it (cost 4.1, |ΔP_D| ≤ 0.5 psi per step,
/// no integrator) on `model`, for `scenario`.
fn thesis_mpc(model: &str, scenario: &str) -> RunConfig {
    RunConfig::new("soft-joint", "mpc-linear", scenario)
        .with("plant.preset", "plausible")
        .with("controller.cost", "thesis")
        .with("controller.slew_max", "0.5")
        .with("controller.ki", "0")
        .with("controller.model", model)
}

fn thesis_step(model: &str, extra: &[(&str, &str)]) -> control_playground::report::RunResult {
    let mut cfg = thesis_mpc(model, "step")
        .with("scenario.size", "0.5235987755982988")
        .with("sim.duration", "3");
    for (k, v) in extra {
        cfg = cfg.with(k, v);
    }
    run(cfg).unwrap()
}

fn overshoot(r: &control_playground::report::RunResult) -> f64 {
    r.metrics.outputs[0]
        .mean_step
        .as_ref()
        .unwrap()
        .overshoot_pct
}

/// The Table 4.1 claim and why it fails on our joint. Eq. (3.9) puts the commanded pressure
/// into the angular acceleration at once; our joint's torque follows the bladder pressure,
/// 1/a = 125 ms behind — longer than the 67 ms horizon. With the lag well inside the horizon
/// (a = b = 80 /s, 12.5 ms; the bench identifies the new a) the planar model's overshoot on a
/// 30° step falls several-fold; at the default it is far above the 2-state model's, the
/// opposite of the thesis's claim. The torque model, whose torque follows P, tracks.
#[test]
fn planar_model_overshoot_is_set_by_the_pressure_lag() {
    let slow = overshoot(&thesis_step("impedance4", &[]));
    let fast = overshoot(&thesis_step(
        "impedance4",
        &[("plant.a", "80"), ("plant.b", "80")],
    ));
    let two = overshoot(&thesis_step("impedance2", &[]));
    let torque = thesis_step(
        "torque",
        &[("controller.ki", "5"), ("controller.kes", "0.02")],
    );
    assert!(
        fast < 0.4 * slow,
        "planar: {fast} % with a fast pressure vs {slow} %"
    );
    assert!(
        slow > 2.0 * two,
        "planar {slow} % vs 2-state {two} %: the claim would hold"
    );
    let tm = torque.metrics.outputs[0].mean_step.as_ref().unwrap();
    assert!(
        tm.overshoot_pct < 40.0 && tm.settling_time < 1.5,
        "torque model: {} %, settles in {} s",
        tm.overshoot_pct,
        tm.settling_time
    );
}

/// Section 3.4's learned model (Table 4.4): its map's slope matches the joint's
/// (identify::learned's tests), yet it cycles like the planar model — it shares eq. (3.29)'s
/// structure, P_D straight into θ̈ — and tracks once the valves are fast (a = b = 80 /s,
/// the network retrained on that joint), as the planar model does.
#[test]
fn learned_model_shares_the_planar_structure_and_its_pressure_lag() {
    let slow = overshoot(&thesis_step("learned", &[]));
    let fast = thesis_step("learned", &[("plant.a", "80"), ("plant.b", "80")]);
    let two = overshoot(&thesis_step("impedance2", &[]));
    let fm = fast.metrics.outputs[0].mean_step.as_ref().unwrap();
    assert!(slow > 2.0 * two, "learned {slow} % vs 2-state {two} %");
    assert!(
        fm.overshoot_pct < 0.4 * slow && fm.settling_time < 1.5,
        "learned with fast valves: {} %, settles in {} s (slow valves {slow} %)",
        fm.overshoot_pct,
        fm.settling_time
    );
}

/// Section 4.3: while P_S follows its sinusoid and θ steps ±30°, the bladders' pressure sum
/// follows the targets' sum (2 P_S + M|θ_goal|) and the angle settles within the thesis's 2°.
#[test]
fn stiffness_pressure_follows_its_reference_while_the_angle_steps() {
    let cfg = thesis_mpc("torque", "step-sequence")
        .with("scenario.from", "-0.5235987755982988")
        .with("scenario.to", "0.5235987755982988")
        .with("scenario.increment", "1.0471975511965976")
        .with("scenario.dwell", "2.5")
        .with("scenario.round_trip", "true")
        .with("scenario.repeat", "2")
        .with("sim.duration", "10")
        .with("controller.p_s_amplitude", "2.5")
        .with("controller.p_s_frequency", "0.13");
    let r = run(cfg).unwrap();
    let sig = |n: &str| {
        r.metrics
            .signals
            .iter()
            .find(|s| s.name == n)
            .unwrap()
            .clone()
    };
    let e = sig("P_sum_error");
    let ps = sig("P_S");
    // P_S really moved (10 ± 2.5 psi), and the sum followed within a fraction of that swing.
    assert!(ps.max_abs > 12.0, "{ps:?}");
    assert!(
        e.mean_abs < 1.0,
        "pressure sum off its reference by {} psi on average",
        e.mean_abs
    );
    let sse = r.metrics.outputs[0]
        .mean_step
        .as_ref()
        .unwrap()
        .steady_state_error;
    assert!(
        sse.abs().to_degrees() < 2.5,
        "steady-state error {}°",
        sse.to_degrees()
    );
}

/// Section 4.3's point, measured: while θ is held at 15°, the joint stiffness follows P_S
/// (the pneumatic spring of eq. 4.7 stiffens with the pressure sum). `K_joint` is checked
/// against central differences of the joint's actuator torque at the recorded states, an
/// independent derivative of the dual-number one the controller reports.
#[test]
fn joint_stiffness_follows_the_stiffness_pressure() {
    let cfg = thesis_mpc("torque", "step")
        .with("scenario.size", "0.2617993877991494")
        .with("sim.duration", "10")
        .with("controller.p_s_amplitude", "5")
        .with("controller.p_s_frequency", "0.2");
    let r = run(cfg).unwrap();
    let col = |n: &str| r.names.signals.iter().position(|s| *s == n).unwrap();
    let (kc, pc) = (col("K_joint"), col("P_S"));
    // The trace is column-major: one column per signal, per state, per input.
    let (k, ps) = (r.trace.signals[kc].clone(), r.trace.signals[pc].clone());
    let joint = plant::build("soft-joint", &plausible()).unwrap();
    let h = 1e-6;
    for i in (0..k.len()).step_by(97) {
        let x: Vec<f64> = r.trace.state.iter().map(|c| c[i]).collect();
        let u: Vec<f64> = r.trace.input.iter().map(|c| c[i]).collect();
        let tau = |dth: f64| {
            let mut xs = x.clone();
            xs[0] += dth;
            let mut out = [0.0];
            joint.torques(&xs, &u, &mut out);
            out[0]
        };
        let fd = -(tau(h) - tau(-h)) / (2.0 * h);
        assert!(
            (k[i] - fd).abs() < 1e-5,
            "step {i}: K_joint {} vs {fd}",
            k[i]
        );
    }
    // After the step has settled (t > 2 s): the stiffness swings with P_S, in phase.
    let from = k.len() / 5;
    let (k, ps) = (&k[from..], &ps[from..]);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mk, mp) = (mean(k), mean(ps));
    let cov: f64 = k.iter().zip(ps).map(|(a, b)| (a - mk) * (b - mp)).sum();
    let var = |v: &[f64], m: f64| v.iter().map(|a| (a - m) * (a - m)).sum::<f64>();
    let corr = cov / (var(k, mk) * var(ps, mp)).sqrt();
    let swing =
        k.iter().cloned().fold(f64::MIN, f64::max) - k.iter().cloned().fold(f64::MAX, f64::min);
    assert!(corr > 0.9, "K_joint against P_S: correlation {corr}");
    assert!(swing > 0.2, "K_joint swings by {swing} N·m/rad");
}
