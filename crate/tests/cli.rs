#![cfg(not(target_arch = "wasm32"))]
//! The CLI's output contract and its errors.

use std::process::Command;

fn cli(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_control-playground"))
        .args(args)
        .output()
        .expect("runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

#[test]
fn list_describes_everything() {
    let (code, out, _) = cli(&["list"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let ids = |k: &str| {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|e| e["id"].as_str().unwrap().to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(
        ids("plants"),
        [
            "hybrid-pam",
            "triple-pendulum",
            "scara",
            "soft-joint",
            "soft-arm",
            "direct-drive"
        ]
    );
    assert_eq!(
        ids("controllers"),
        ["pid", "pi-zn", "ctc-pd", "lqr", "mpc-linear"]
    );
    assert_eq!(
        ids("scenarios"),
        [
            "step",
            "step-sequence",
            "sine",
            "regulate",
            "multi-step",
            "line"
        ]
    );
    let ctc = &v["controllers"][2];
    assert_eq!(ctc["plants"], serde_json::json!(["scara", "direct-drive"]));
    let i1 = v["plants"][1]["params"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["key"] == "i1")
        .unwrap();
    assert_eq!(i1["default"], 0.654);
    assert_eq!(i1["unit"], "kg·m²");
}

#[test]
fn run_json_contract() {
    let (code, out, err) = cli(&[
        "run",
        "--plant",
        "direct-drive",
        "--controller",
        "ctc-pd",
        "--scenario",
        "multi-step",
        "--duration",
        "0.5",
        "--seed",
        "7",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "plant",
        "controller",
        "scenario",
        "params",
        "names",
        "t",
        "state",
        "output",
        "reference",
        "input",
        "solve_time_us",
        "metrics",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    let n = v["t"].as_array().unwrap().len();
    assert_eq!(n, 501);
    for k in ["state", "output", "reference", "input", "solve_time_us"] {
        assert_eq!(v[k].as_array().unwrap().len(), n, "{k}");
    }
    assert_eq!(v["state"][0].as_array().unwrap().len(), 4);
    assert_eq!(v["names"]["input"], serde_json::json!(["tau1", "tau2"]));
    assert_eq!(v["params"]["sim"]["control_period"], 0.001);
    assert_eq!(v["params"]["sim"]["seed"], 7);
    assert!(v["params"]["sim"]["rk4_step"].as_f64().unwrap() <= 0.001);
    assert!(v["metrics"]["outputs"][0]["ise"].as_f64().unwrap() > 0.0);
}

#[test]
fn csv_has_the_same_columns() {
    let (code, out, _) = cli(&[
        "run",
        "--plant",
        "soft-joint",
        "--controller",
        "pid",
        "--scenario",
        "step",
        "--duration",
        "0.1",
        "--format",
        "csv",
    ]);
    assert_eq!(code, 0);
    let mut lines = out.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,theta,theta_dot,P0,P1,z,y_theta,r_theta,P_D0,P_D1,solve_time_us,iterations"
    );
    assert_eq!(lines.filter(|l| !l.is_empty()).count(), 31); // 0.1 s at 300 Hz, both ends
}

#[test]
fn linearize_pendulum_upright() {
    let (code, out, _) = cli(&["linearize", "--plant", "triple-pendulum"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["A"].as_array().unwrap().len(), 6);
    assert_eq!(v["B"][3].as_array().unwrap().len(), 2);
    assert_eq!(v["x"], serde_json::json!([0.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
    let (code, out, _) = cli(&[
        "linearize",
        "--plant",
        "direct-drive",
        "--set",
        "x=0,1.0,0,0",
        "--set",
        "u=0,0",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["x"][1], 1.0);
}

#[test]
fn bad_input_is_one_line_naming_it() {
    let cases: &[(&[&str], &str)] = &[
        (
            &[
                "run",
                "--plant",
                "robot",
                "--controller",
                "pid",
                "--scenario",
                "step",
            ],
            "plant: unknown plant 'robot'",
        ),
        (
            &[
                "run",
                "--plant",
                "scara",
                "--controller",
                "pid",
                "--scenario",
                "step",
                "--set",
                "plant.m1=-2",
            ],
            "plant.m1:",
        ),
        (
            &[
                "run",
                "--plant",
                "scara",
                "--controller",
                "pid",
                "--scenario",
                "step",
                "--set",
                "sim.dt=NaN",
            ],
            "sim.dt:",
        ),
        (
            &[
                "run",
                "--plant",
                "scara",
                "--controller",
                "pid",
                "--scenario",
                "step",
                "--set",
                "wobble=1",
            ],
            "wobble: unknown parameter",
        ),
        (
            &[
                "run",
                "--plant",
                "scara",
                "--controller",
                "pid",
                "--scenario",
                "step",
                "--duration",
                "0",
            ],
            "sim.duration:",
        ),
        (
            &["run", "--plant", "scara", "--controller", "pid"],
            "--scenario: is required",
        ),
        (
            &[
                "run",
                "--plant",
                "scara",
                "--controller",
                "pid",
                "--scenario",
                "step",
                "--format",
                "xml",
            ],
            "--format:",
        ),
        (
            &["linearize", "--plant", "scara", "--set", "x=1,2"],
            "x: expected 4 values",
        ),
        (&["frobnicate"], "command: unknown command"),
    ];
    for (args, want) in cases {
        let (code, out, err) = cli(args);
        assert_eq!(code, 2, "{args:?}");
        assert!(out.is_empty());
        let first = err.lines().next().unwrap_or("");
        assert!(first.contains(want), "{args:?}: {err}");
    }
}

#[test]
fn export_qp_prints_the_step_k_problem_and_its_solution() {
    let (code, out, err) = cli(&[
        "export-qp",
        "--plant",
        "soft-joint",
        "--controller",
        "mpc-linear",
        "--scenario",
        "step",
        "--step",
        "160",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let (p, a) = (v["P"].as_array().unwrap(), v["A"].as_array().unwrap());
    let n = v["q"].as_array().unwrap().len();
    assert_eq!(p.len(), n);
    assert_eq!(v["x"].as_array().unwrap().len(), n);
    assert_eq!(a.len(), v["l"].as_array().unwrap().len());
    // The solution satisfies l ≤ A x ≤ u and the objective is ½xᵀPx + qᵀx.
    let x: Vec<f64> = v["x"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_f64().unwrap())
        .collect();
    let row = |m: &serde_json::Value| {
        m.as_array()
            .unwrap()
            .iter()
            .map(|e| e.as_f64().unwrap())
            .collect::<Vec<f64>>()
    };
    for (i, r) in a.iter().enumerate() {
        let ax: f64 = row(r).iter().zip(&x).map(|(a, x)| a * x).sum();
        assert!(
            ax >= v["l"][i].as_f64().unwrap() - 1e-7 && ax <= v["u"][i].as_f64().unwrap() + 1e-7
        );
    }
    let q = row(&v["q"]);
    let mut obj: f64 = q.iter().zip(&x).map(|(q, x)| q * x).sum();
    for (i, r) in p.iter().enumerate() {
        obj += 0.5 * x[i] * row(r).iter().zip(&x).map(|(p, x)| p * x).sum::<f64>();
    }
    assert!((obj - v["objective"].as_f64().unwrap()).abs() < 1e-9 * obj.abs().max(1.0));
    // Solved to rounding by the (default) active-set solver; a warm start that is already
    // optimal takes zero iterations, so only the field's presence is checked.
    assert_eq!(v["status"], "solved");
    assert!(v["dual_res"].as_f64().unwrap() <= 1e-8 && v["prim_res"].as_f64().unwrap() <= 1e-9);
    assert!(v["iterations"].is_u64() && v["solve_time_us"].as_f64().unwrap() > 0.0);
    // Only the MPC has a QP; a step past the end is named.
    let (code, _, err) = cli(&[
        "export-qp",
        "--plant",
        "soft-joint",
        "--controller",
        "pid",
        "--scenario",
        "step",
        "--step",
        "3",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("controller"), "{err}");
    let (code, _, err) = cli(&[
        "export-qp",
        "--plant",
        "soft-joint",
        "--controller",
        "mpc-linear",
        "--scenario",
        "step",
        "--step",
        "999999",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--step"), "{err}");
}
