#![cfg(not(target_arch = "wasm32"))]
//! Closed-loop scenario tests of the baseline controllers, and runner behaviour (determinism,
//! deadlines, divergence). Bounds are what the runs must achieve, with margin for tuning.

use control_playground::config::RunConfig;
use control_playground::report::{run, RunResult};
use control_playground::sim::Status;

fn go(p: &str, c: &str, s: &str, set: &[(&str, &str)]) -> RunResult {
    let mut cfg = RunConfig::new(p, c, s);
    for (k, v) in set {
        cfg = cfg.with(k, v);
    }
    run(cfg).expect("valid configuration")
}

fn last(col: &[f64]) -> f64 {
    *col.last().unwrap()
}

fn max_abs(col: &[f64]) -> f64 {
    col.iter().fold(0.0, |m, v| m.max(v.abs()))
}

#[test]
fn lqr_stabilises_triple_pendulum_from_paper2_initial_state() {
    let r = go("triple-pendulum", "lqr", "regulate", &[]);
    assert_eq!(r.status, Status::Finished);
    // Starts at (0.5°, 1°, 2°) …
    assert!((r.trace.state[2][0].to_degrees() - 2.0).abs() < 1e-9);
    for i in 0..3 {
        // … and ends upright and at rest.
        assert!(
            last(&r.trace.state[i]).abs() < 1e-5,
            "theta{} = {}",
            i + 1,
            last(&r.trace.state[i])
        );
        assert!(last(&r.trace.state[3 + i]).abs() < 1e-4);
        // Excursions stay far from falling (paper 2 reports overshoots of 6–12°).
        assert!(max_abs(&r.trace.state[i]).to_degrees() < 20.0);
    }
    // The LQR's own torque (before the actuator clip) stays within the ±20 N·m motor limit
    // with margin (paper: start-up torques of about 2 N·m).
    assert!(max_abs(&r.trace.command[0]) < 10.0 && max_abs(&r.trace.command[1]) < 10.0);
}

#[test]
fn lqr_is_robust_to_paper2_parameter_variation_and_noise() {
    // Section 5.2: I +10 %, C and Cm +15 % on the true plant only; section 5.4: sensor noise.
    let r = go(
        "triple-pendulum",
        "lqr",
        "regulate",
        &[
            ("true.i1", "0.7194"),
            ("true.i2", "0.1287"),
            ("true.i3", "0.5885"),
            ("true.c1", "0.07521"),
            ("true.c2", "0.02668"),
            ("true.c3", "0.01012"),
            ("true.cm1", "0.0025185"),
            ("true.cm2", "0.00082455"),
            ("sim.noise", "0.0005"),
            ("sim.noise_kind", "uniform"),
        ],
    );
    assert_eq!(r.status, Status::Finished);
    for i in 0..3 {
        assert!(
            r.metrics.outputs[i].rms_error < 0.1,
            "{:?}",
            r.metrics.outputs[i]
        );
        let tail = &r.trace.state[i][r.trace.len() - 500..];
        assert!(max_abs(tail) < 0.005);
    }
}

#[test]
fn pid_tracks_paper4_step_sequence_on_soft_joint() {
    // Our PID's gains were chosen on the joint before calibration (valves of 125 ms); on the
    // calibrated joint's 0.73 s valves the same gains overshoot about 6 %.
    let r = go(
        "soft-joint",
        "pid",
        "step-sequence",
        &[("plant.preset", "plausible")],
    );
    assert_eq!(r.status, Status::Finished);
    let o = &r.metrics.outputs[0];
    assert_eq!(o.steps.len(), 4);
    for s in &o.steps {
        assert!(s.overshoot_pct < 5.0, "{s:?}");
        assert!(s.steady_state_error < 0.01, "{s:?}");
        assert!(s.settling_time < 6.0, "{s:?}");
    }
    // The PID asks for pressures within 0–25 psig itself (its anti-windup clamp), so the
    // actuator never has to clip them.
    for c in &r.trace.command {
        assert!(c.iter().all(|&p| (0.0..=25.0).contains(&p)));
    }
}

#[test]
fn pid_tracks_paper1_sine_on_hybrid_actuator() {
    let r = go("hybrid-pam", "pid", "sine", &[]);
    assert_eq!(r.status, Status::Finished);
    assert!(
        r.metrics.outputs[0].rms_error < 0.05,
        "{:?}",
        r.metrics.outputs[0]
    );
    // The valve voltage stays in 0–5 V, the motor in ±5 V.
    assert!(r.trace.input[1].iter().all(|&v| (0.0..=5.0).contains(&v)));
    assert!(max_abs(&r.trace.input[0]) <= 5.0);
}

#[test]
fn pid_and_ctc_reach_paper5_unit_step_saturating_only_right_after_it() {
    // (controller, most control steps whose own command exceeds a torque limit): the PID
    // clamps itself (anti-windup); computed torque asks for ~1 760 N·m at the step and must
    // fall back inside the limits within ~0.15 s.
    for (c, most_saturated) in [("pid", 0), ("ctc-pd", 150)] {
        let r = go("direct-drive", c, "multi-step", &[]);
        assert_eq!(r.status, Status::Finished, "{c}");
        for j in 0..2 {
            assert!(
                (last(&r.trace.state[j]) - 1.0).abs() < 2e-3,
                "{c} q{} = {}",
                j + 1,
                last(&r.trace.state[j])
            );
        }
        let over: Vec<usize> = (0..r.trace.len())
            .filter(|&k| {
                r.trace.command[0][k].abs() > 225.4 + 1e-9
                    || r.trace.command[1][k].abs() > 36.2 + 1e-9
            })
            .collect();
        assert!(
            over.len() <= most_saturated,
            "{c}: {} saturated steps",
            over.len()
        );
        assert!(
            over.iter().all(|&k| r.trace.t[k] < 0.2),
            "{c}: saturated after the step settled: {:?}",
            over.iter().map(|&k| r.trace.t[k]).find(|&t| t >= 0.2)
        );
    }
}

#[test]
fn ctc_follows_paper3_line_closely() {
    let r = go("scara", "ctc-pd", "line", &[]);
    assert_eq!(r.status, Status::Finished);
    for o in &r.metrics.outputs {
        assert!(o.max_error < 1e-3, "{o:?}");
    }
    // With the tip load unknown to the controller, the error grows but stays bounded.
    let r2 = go("scara", "ctc-pd", "line", &[("model.tip_force", "0")]);
    let e2 = r2
        .metrics
        .outputs
        .iter()
        .map(|o| o.max_error)
        .fold(0.0, f64::max);
    let e1 = r
        .metrics
        .outputs
        .iter()
        .map(|o| o.max_error)
        .fold(0.0, f64::max);
    assert!(e2 > 10.0 * e1 && e2 < 0.15, "{e1} {e2}");
}

#[test]
fn pi_zn_finds_ultimate_gain_and_regulates_soft_joint() {
    let r = go(
        "direct-drive",
        "pi-zn",
        "multi-step",
        &[("sim.control_period", "0.001")],
    );
    let ku = r.params["controller"]["ku"][0].as_f64().unwrap();
    let tu = r.params["controller"]["tu"][0].as_f64().unwrap();
    // Paper 5: K_u = 2080, T_u = 0.2 s. A loop at 1 ms: near 2 f_v / T = 2600.
    assert!((2000.0..3500.0).contains(&ku), "Ku {ku}");
    assert!((0.15..0.3).contains(&tu), "Tu {tu}");
    // (kp = 0.45·K_u restated the code; the ZN rule's inputs are what is checked here, the
    // oscillation at K_u in pi_zn's own tests.)

    let r = go("soft-joint", "pi-zn", "step-sequence", &[]);
    assert_eq!(r.status, Status::Finished);
    for s in &r.metrics.outputs[0].steps {
        assert!(s.steady_state_error < 0.01, "{s:?}");
    }
}

#[test]
fn same_seed_same_trace_other_seed_differs() {
    let set = [("sim.noise", "0.001"), ("sim.duration", "1")];
    let a = go("soft-joint", "pid", "step", &set);
    let b = go("soft-joint", "pid", "step", &set);
    assert_eq!(a.trace.output, b.trace.output);
    assert_eq!(a.trace.state, b.trace.state);
    let mut set2 = set.to_vec();
    set2.push(("sim.seed", "2"));
    let c = go("soft-joint", "pid", "step", &set2);
    assert_ne!(a.trace.output, c.trace.output);
}

#[test]
fn late_solves_take_effect_late() {
    // Deterministic timing: 1 iteration × 8 ms on a 3.33 ms loop. Each command then takes
    // effect 8 ms after its measurement, and the busy controller skips the ticks in between.
    let base = [
        ("sim.duration", "2"),
        ("sim.timing", "iterations"),
        ("sim.iteration_cost_us", "8000"),
    ];
    let mut set = base.to_vec();
    set.push(("sim.deadline", "true"));
    let late = go("soft-joint", "pid", "step", &set);
    let on_time = go("soft-joint", "pid", "step", &base);
    let tr = &late.trace;
    let solves: Vec<usize> = (0..tr.len()).filter(|&k| tr.iterations[k] > 0).collect();
    // Solves at ticks 0, 3, 6, … (8 ms / 3.33 ms → ready during tick 2, next free tick 3).
    assert!(
        solves.windows(2).all(|w| w[1] - w[0] == 3),
        "{:?}",
        &solves[..6]
    );
    assert_eq!(late.metrics.solve_time.deadline_misses, solves.len());
    assert_eq!(on_time.metrics.solve_time.deadline_misses, tr.len());
    // The input recorded at a solve tick is still the previous command.
    let k = solves[10];
    assert_eq!(tr.input[0][k], tr.input[0][k - 1]);
    assert!(late.metrics.outputs[0].ise > on_time.metrics.outputs[0].ise);
}

#[test]
fn divergence_stops_with_reason_and_keeps_samples() {
    // Per-joint PID cannot hold the underactuated upright pendulum.
    let r = go("triple-pendulum", "pid", "regulate", &[]);
    match &r.status {
        Status::Diverged { t, reason } => {
            assert!(reason.contains("fell"), "{reason}");
            assert!(*t > 0.0 && *t < 5.0);
        }
        s => panic!("expected divergence, got {s:?}"),
    }
    assert!(r.trace.len() > 10);
    assert_eq!(r.trace.t.len(), r.trace.input[0].len());
}

#[test]
fn disturbances_are_applied_and_rejected() {
    // Paper 2 section 5.3: a 0.1 N·m sine on every link; the LQR keeps the pendulum up and
    // the angles small.
    let r = go(
        "triple-pendulum",
        "lqr",
        "regulate",
        &[
            ("sim.disturbance", "sine"),
            ("sim.disturbance_amplitude", "0.1"),
            ("sim.disturbance_frequency", "1"),
        ],
    );
    assert_eq!(r.status, Status::Finished);
    let tail = r.trace.len() - 2000;
    for i in 0..3 {
        let m = max_abs(&r.trace.state[i][tail..]);
        assert!(m > 1e-5 && m < 0.03, "theta{} tail {m}", i + 1);
    }
    // A step load torque on the soft joint: the PID's integral removes the offset.
    let r = go(
        "soft-joint",
        "pid",
        "step",
        &[
            ("sim.disturbance", "step"),
            ("sim.disturbance_amplitude", "0.3"),
            ("sim.disturbance_time", "3"),
            ("sim.duration", "15"),
        ],
    );
    let y = &r.trace.state[0];
    let goal = last(&r.trace.reference[0]);
    let k3 = (3.2 / r.params["sim"]["control_period"].as_f64().unwrap()) as usize;
    assert!((y[k3] - goal).abs() > 0.01, "the load must push the joint");
    assert!(
        (last(y) - goal).abs() < 2e-3,
        "integral action removes the offset: {}",
        last(y) - goal
    );
}

#[test]
fn mpc_linear_stabilises_pendulum_and_tracks_arm_within_limits() {
    let r = go("triple-pendulum", "mpc-linear", "regulate", &[]);
    assert_eq!(r.status, Status::Finished);
    for i in 0..3 {
        assert!(last(&r.trace.state[i]).abs() < 1e-4, "theta{}", i + 1);
        assert!(max_abs(&r.trace.state[i]).to_degrees() < 20.0);
    }
    // The QP's own solution respects the ±20 N·m bounds: the controller's final clamp (which
    // makes the command meet them exactly) never had to move it.
    assert!(
        max_abs(&r.trace.signals[3]) < 1e-6,
        "clamped {}",
        max_abs(&r.trace.signals[3])
    );
    assert_eq!(r.metrics.solve_time.solves, r.trace.len());
    let r = go("direct-drive", "mpc-linear", "multi-step", &[]);
    assert_eq!(r.status, Status::Finished);
    for j in 0..2 {
        assert!(
            (last(&r.trace.state[j]) - 1.0).abs() < 0.02,
            "q{} = {}",
            j + 1,
            last(&r.trace.state[j])
        );
    }
    assert!(
        max_abs(&r.trace.signals[3]) < 1e-6,
        "clamped {}",
        max_abs(&r.trace.signals[3])
    );
}

#[test]
fn mpc_linear_tracks_paper4_step_sequence_with_the_slew_limit_active() {
    let r = go("soft-joint", "mpc-linear", "step-sequence", &[]);
    assert_eq!(r.status, Status::Finished);
    let slew = r.params["controller"]["slew_max"][0].as_f64().unwrap();
    assert!(slew > 0.0);
    // The rate bound holds at every step and is reached (active) at some.
    // The controller's own signal counts binding constraints: wherever a move reached the
    // rate bound, the QP of that step had at least one active row.
    assert_eq!(
        r.names.signals,
        ["qp_objective", "active_constraints", "held", "clamped"]
    );
    let binding = &r.trace.signals[1];
    // The QP's own first move meets the rate and pressure bounds (the controller's final
    // clamp, which makes the applied moves meet them exactly, had nothing to do).
    let clamped = max_abs(&r.trace.signals[3]);
    assert!(
        clamped < 1e-6,
        "the QP's move violated its bounds by {clamped}"
    );
    let mut active = 0;
    for c in &r.trace.input {
        for (k, w) in c.windows(2).enumerate() {
            let du = (w[1] - w[0]).abs();
            assert!(du <= slew + 1e-6, "|Δu| = {du} > {slew}");
            if du >= 0.999 * slew {
                active += 1;
                assert!(
                    binding[k + 1] >= 1.0,
                    "step {}: |Δu| at the bound, no active row",
                    k + 1
                );
            }
        }
    }
    assert!(active > 50, "slew limit active at {active} steps");
    for s in &r.metrics.outputs[0].steps {
        assert!(s.steady_state_error < 0.01, "{s:?}");
        assert!(s.settling_time < 8.0, "{s:?}");
    }
    assert!(r
        .trace
        .input
        .iter()
        .all(|c| c.iter().all(|&p| (0.0..=25.0).contains(&p))));
}

/// A run must not depend on what the controller did before its reset: the page calls the
/// controller on the initial state for a while (clock calibration), resets it, then runs.
#[test]
fn calibrating_first_changes_nothing_in_the_run() {
    for (p, c, s, set) in [
        (
            "soft-joint",
            "mpc-linear",
            "step-sequence",
            vec![("sim.duration", "12")],
        ),
        (
            "soft-joint",
            "mpc-linear",
            "step",
            vec![("controller.solver", "admm")],
        ),
        (
            "direct-drive",
            "mpc-linear",
            "multi-step",
            vec![("controller.relinearize", "true"), ("sim.duration", "1")],
        ),
        (
            "direct-drive",
            "pi-zn",
            "multi-step",
            vec![("sim.duration", "1")],
        ),
        ("soft-joint", "pid", "step", vec![]),
        ("triple-pendulum", "lqr", "regulate", vec![]),
        ("scara", "ctc-pd", "line", vec![]),
    ] {
        let cfg = |cfg: RunConfig| set.iter().fold(cfg, |c, (k, v)| c.with(k, v));
        let mut a = cfg(RunConfig::new(p, c, s)).build().unwrap();
        a.run();
        let mut b = cfg(RunConfig::new(p, c, s)).build().unwrap();
        b.calibrate(3000.0);
        b.set_wall_timing();
        b.run();
        let (ta, tb) = (a.trace(), b.trace());
        assert_eq!(ta.len(), tb.len());
        for (what, x, y) in [
            ("state", &ta.state, &tb.state),
            ("input", &ta.input, &tb.input),
        ] {
            for (i, (cx, cy)) in x.iter().zip(y).enumerate() {
                if let Some(k) = (0..cx.len()).find(|&k| cx[k].to_bits() != cy[k].to_bits()) {
                    panic!(
                        "{p}/{c}: {what} {i} differs after calibration from step {k}: {} vs {}",
                        cx[k], cy[k]
                    );
                }
            }
        }
    }
}

/// A QP that does not solve is not applied: with one active-set change allowed per solve, the
/// steps after a reference step stop at the iteration limit; there the controller holds its
/// last command, marks the step, and the metrics count it.
#[test]
fn an_unsolved_mpc_step_holds_the_last_command_and_is_counted() {
    let r = go(
        "soft-joint",
        "mpc-linear",
        "step",
        &[("controller.max_iter", "1"), ("sim.duration", "2")],
    );
    let held: Vec<usize> = (1..r.trace.len())
        .filter(|&k| r.trace.unsolved[k])
        .collect();
    assert!(!held.is_empty(), "some QP stopped at the iteration limit");
    assert_eq!(r.metrics.solve_time.unsolved, held.len());
    for &k in &held {
        for c in &r.trace.input {
            assert_eq!(
                c[k],
                c[k - 1],
                "step {k}: an unsolved QP's move was applied"
            );
        }
        assert_eq!(r.trace.signals[2][k], 1.0);
    }
    // Solved steps do move the input (so the check above is not vacuous).
    assert!((1..r.trace.len())
        .any(|k| !r.trace.unsolved[k] && r.trace.input[0][k] != r.trace.input[0][k - 1]));
}
