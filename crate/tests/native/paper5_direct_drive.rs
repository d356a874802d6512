#![cfg(not(target_arch = "wasm32"))]
//! Paper 5: PI vs MPC-NSL on the direct-drive arm, without and with the torque limits —
//! outcomes checked against independent criteria (Routh, a bang-bang bound). The paper's
//! claims and their verdicts are the claims' (`paper5-pi-vs-mpc`, tests/native/claims.rs).

use control_playground::config::RunConfig;
use control_playground::experiments;
use control_playground::report::run;

fn summary() -> serde_json::Value {
    experiments::run_serial(experiments::find("paper5-pi-vs-mpc").unwrap(), &[]).unwrap()
}

/// The unconstrained PI's fate follows Routh's criterion on the printed model, independently
/// of the claims' bookkeeping: each joint's loop J s³ + f s² + K_p s + K_p/T_i is stable only
/// for T_i > J/f (J the braked-other-joint inertia p1 + 2p3 = 3.957 and p2 = 0.193 kg·m², f
/// the viscous 1.3 and 0.88 N·m·s/rad). With T_i at twice that on both joints the run
/// settles; at half of it on joint 1 (joint 2 kept stable) it diverges.
#[test]
fn the_unconstrained_pi_is_stable_exactly_where_routh_says() {
    let with_ti = |factor: f64| {
        // T_i = ti_fraction · T_u per joint: pick the fraction from the run's own T_u.
        let probe =
            run(RunConfig::new("direct-drive", "pi-zn", "multi-step").with("sim.duration", "0.01"))
                .unwrap();
        let tu = |j: usize| probe.params["controller"]["tu"][j].as_f64().unwrap();
        let need = [3.957 / 1.3, 0.193 / 0.88];
        // One fraction for both joints: joint 1 at `factor` × its bound, joint 2 at least
        // twice its own.
        let frac = (factor * need[0] / tu(0)).max(2.0 * need[1] / tu(1));
        run(RunConfig::new("direct-drive", "pi-zn", "multi-step")
            .with("plant.torque_limits", "false")
            .with("controller.ti_fraction", &frac.to_string())
            .with("sim.duration", "60"))
        .unwrap()
    };
    let stable = with_ti(2.0);
    assert!(
        stable.status_json()["finished"] == true,
        "{}",
        stable.status_json()
    );
    // It settles, slowly as an integral time of seconds does: the last 10 s stay within
    // 0.05 rad of the 1 rad step.
    let tail = |r: &control_playground::report::RunResult, o: usize| {
        let n = r.trace.len();
        let k = (10.0 / r.params["sim"]["control_period"].as_f64().unwrap()) as usize;
        (n - k..n)
            .map(|i| (r.trace.reference[o][i] - r.trace.state[o][i]).abs())
            .fold(0.0, f64::max)
    };
    assert!(
        tail(&stable, 0) < 0.05 && tail(&stable, 1) < 0.05,
        "{} {}",
        tail(&stable, 0),
        tail(&stable, 1)
    );
    let unstable = with_ti(0.5);
    assert!(
        unstable.status_json()["diverged"] == true,
        "{}",
        unstable.status_json()
    );
}

#[test]
fn the_constrained_mpc_against_the_pi_and_the_limits_own_bound() {
    let rep = summary();
    let v = |i: usize, k: &str| rep["variants"][i]["values"][k].as_f64().unwrap();
    let (pi_c, mpc_u, mpc_c) = (1, 2, 3);
    // Unconstrained, the MPC asks for far more than eq. (5) allows (its command is recorded
    // before the plant would clip it; here nothing clips it).
    assert!(v(mpc_u, "tau1_max") > 1000.0 && v(mpc_u, "tau2_max") > 200.0);
    // No controller within ±36.2 N·m can beat the ISE-optimal 1 rad move of joint 2 at that
    // limit (bang-bang, on the smallest effective inertia p2 − p3²/p1, friction ignored):
    // 0.053 rad²·s. The constrained MPC does not, and the unconstrained one does.
    assert!(v(mpc_c, "ise_q2") >= 0.053, "{}", v(mpc_c, "ise_q2"));
    assert!(v(mpc_u, "ise_q2") < 0.053, "{}", v(mpc_u, "ise_q2"));
    // Within the same limits the MPC's joint 1 errs less than the PI's, which keeps a
    // saturated oscillation.
    assert!(v(mpc_c, "ise_q1") < v(pi_c, "ise_q1"));
}

#[test]
fn the_constrained_mpcs_own_first_move_meets_the_limits() {
    // `bound_excess`: how far the QP's solution lay outside the limits before the command
    // was clamped — rounding only — while the limits are active for a good part of the run.
    let r = run(RunConfig::new("direct-drive", "nmpc-sl", "multi-step").with("sim.duration", "1"))
        .unwrap();
    assert_eq!(
        r.names.signals,
        [
            "qp_objective",
            "active_constraints",
            "soft_fallback",
            "held",
            "bound_excess"
        ]
    );
    let excess = r.trace.signals[4].iter().fold(0.0f64, |m, v| m.max(*v));
    assert!(excess < 1e-9, "{excess}");
    let at_limit = r.trace.command[1]
        .iter()
        .filter(|c| (c.abs() - 36.2).abs() < 1e-6)
        .count();
    assert!(at_limit > 20, "joint 2's limit bound at {at_limit} steps");
    assert!(
        r.trace.signals[3].iter().all(|&h| h == 0.0),
        "every QP solved"
    );
    // The command equals the applied input: nothing for the plant to clip.
    for (c, i) in r.trace.command.iter().zip(&r.trace.input) {
        assert_eq!(c, i);
    }
}
