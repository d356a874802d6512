#![cfg(not(target_arch = "wasm32"))]
//! Paper 3: predictive computed torque on the SCARA — the error dynamics the gains promise,
//! and the tip line with and without the force (the `paper3-line` experiment).

use control_playground::config::RunConfig;
use control_playground::experiments;
use control_playground::report::run;

/// e(t) of ë + 2ζω ė + ω² e = 0 from e(0) = e0, ė(0) = 0 (ζ < 1).
fn analytic(e0: f64, zeta: f64, omega: f64, t: f64) -> f64 {
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    e0 * (-zeta * omega * t).exp() * ((wd * t).cos() + zeta * omega / wd * (wd * t).sin())
}

#[test]
fn each_joints_error_is_the_second_order_system_of_eq28() {
    // Nominal model (no force, no mismatch); a fine control period so the zero-order hold
    // hardly matters; (ζ, ω) entered, converted to (h, ρ) by eqs. (30)–(31) and back to the
    // gains by eq. (27).
    let (zeta, omega) = (0.8, 15.0);
    let r = run(RunConfig::new("scara", "ctc-predictive", "step")
        .with("plant.tip_force", "0")
        .with("controller.entry", "damping")
        .with("controller.zeta", &zeta.to_string())
        .with("controller.omega", &omega.to_string())
        .with("sim.control_period", "0.0001")
        // Small enough that no torque reaches the ±20 N·m limit.
        .with("scenario.size", "0.05")
        .with("sim.duration", "2"))
    .unwrap();
    let c = &r.params["controller"];
    assert!((c["omega"][0].as_f64().unwrap() - omega).abs() < 1e-9);
    assert!((c["zeta"][1].as_f64().unwrap() - zeta).abs() < 1e-9);
    let t_step = r.params["scenario"]["time"].as_f64().unwrap();
    let k0 = r.trace.t.iter().position(|&t| t >= t_step - 1e-9).unwrap();
    for j in 0..2 {
        let e0 = r.trace.reference[j][k0] - r.trace.state[j][k0];
        assert!(e0.abs() > 0.04, "a real step on joint {j}");
        let mut worst = 0.0f64;
        for k in k0..r.trace.len() {
            let e = r.trace.reference[j][k] - r.trace.state[j][k];
            let a = analytic(e0, zeta, omega, r.trace.t[k] - r.trace.t[k0]);
            worst = worst.max((e - a).abs());
        }
        // Measured: 0.03 % of the step (the zero-order hold at 0.1 ms); a gain off by 1 %
        // already moves the response by more than the bound.
        assert!(
            worst < 0.001 * e0.abs(),
            "joint {j}: error departs from eq. (28) by {worst} of {e0}"
        );
    }
}

#[test]
fn a_lightly_damped_request_is_refused_naming_zeta() {
    let e = RunConfig::new("scara", "ctc-predictive", "line")
        .with("controller.entry", "damping")
        .with("controller.zeta", "0.6")
        .build()
        .err()
        .unwrap();
    assert_eq!(e.field, "controller.zeta");
    assert!(e.message.contains("1/√2"), "{e}");
}

#[test]
fn paper3_line_with_and_without_the_tip_force() {
    let rep = experiments::run_serial(experiments::find("paper3-line").unwrap(), &[]).unwrap();
    let val = |v: usize, k: &str| rep["variants"][v]["values"][k].as_f64().unwrap();
    // No force: the tip is on the line to well under a tenth of a millimetre.
    assert!(val(0, "tip_max") < 0.01, "{}", val(0, "tip_max"));
    // The force unknown to the model: computed torque cannot cancel it; the light second
    // link gives way by about a degree per 0.16 N·m / (M⁻¹)₂₂… here several millimetres.
    assert!(
        val(1, "tip_max") > 5.0 && val(1, "tip_max") < 50.0,
        "{}",
        val(1, "tip_max")
    );
    assert!(val(1, "err_q2") > 1.0);
    // Known to the model (J(θ)ᵀF in T): cancelled again.
    assert!(val(2, "tip_max") < 0.01, "{}", val(2, "tip_max"));
    // The paper's remark: the force needs larger torques.
    for v in [1, 2] {
        assert!(val(v, "energy_tau1") > 2.0 * val(0, "energy_tau1"));
        assert!(val(v, "energy_tau2") > 2.0 * val(0, "energy_tau2"));
    }
}
