#![cfg(not(target_arch = "wasm32"))]
//! Paper 5: PI vs MPC-NSL on the direct-drive arm, without and with the torque limits — the
//! paper's claims checked on our model (`paper5-pi-vs-mpc`), those that hold and those that
//! do not (with the reason in the experiment's explanation).

use control_playground::config::RunConfig;
use control_playground::experiments;
use control_playground::report::run;

fn summary() -> serde_json::Value {
    experiments::run_serial(experiments::find("paper5-pi-vs-mpc").unwrap(), &[]).unwrap()
}

#[test]
fn the_papers_claims_on_our_arm() {
    let rep = summary();
    let v = |i: usize, k: &str| rep["variants"][i]["values"][k].as_f64().unwrap();
    let (pi_u, pi_c, mpc_u, mpc_c) = (0, 1, 2, 3);
    // Holds: the constrained PI overshoots by more than 40 % on both joints …
    assert!(v(pi_c, "overshoot_q1") > 40.0 && v(pi_c, "overshoot_q2") > 40.0);
    // … the MPC far less, and it settles within a fraction of the PI's time.
    for m in [mpc_u, mpc_c] {
        assert!(
            v(m, "overshoot_q1") < 10.0 && v(m, "overshoot_q2") < 10.0,
            "{m}"
        );
        assert!(v(m, "settling_q1") < 0.5 * v(pi_c, "settling_q1"));
    }
    // The constrained MPC asks for no torque beyond eq. (5)'s limits (its own solution, not
    // the plant's clipping: the command is recorded before the plant saturates it).
    assert!(v(mpc_c, "tau1_max") <= 225.4 + 1e-9 && v(mpc_c, "tau2_max") <= 36.2 + 1e-9);
    // Unconstrained, it would use far more.
    assert!(v(mpc_u, "tau1_max") > 1000.0 && v(mpc_u, "tau2_max") > 200.0);
    // Does not hold on our model: the unconstrained PI diverges — PI on this arm is the loop
    // J s³ + f s² + K_p s + K_p/T_i, stable only for T_i > J/f ≈ 3 s (joint 1), and
    // Ziegler–Nichols gives T_i = T_u/1.2 ≈ 0.17 s.
    let st = &rep["variants"][pi_u]["status"];
    assert_eq!(st["diverged"], true, "{st}");
    // Does not hold: the constrained MPC's joint-2 ISE is not below the unconstrained one's
    // (without limits the MPC drives joint 2 with ~1000 N·m and reaches 1 rad in ~50 ms), nor
    // is the MPC's joint-1 ISE larger than the PI's (our PI rises faster but never settles:
    // a saturated limit cycle, overshoot > 50 %).
    assert!(v(mpc_c, "ise_q2") > v(mpc_u, "ise_q2"));
    // … nor could any controller within ±36.2 N·m: the ISE-optimal 1 rad move of joint 2 at
    // that limit (bang-bang, computed on the smallest effective inertia p2 − p3²/p1, friction
    // ignored) has ISE 0.053 rad²·s; the constrained MPC must not beat that bound.
    assert!(v(mpc_c, "ise_q2") >= 0.053, "{}", v(mpc_c, "ise_q2"));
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
