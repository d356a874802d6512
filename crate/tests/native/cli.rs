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
        [
            "pid",
            "pi-zn",
            "ctc-pd",
            "ctc-predictive",
            "lqr",
            "hinf-smc",
            "h2",
            "mpc-linear",
            "ilqg-mpc",
            "two-stage-mpc",
            "nmpc-sl"
        ]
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
        "--set",
        "sim.control_period=0.001",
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
        "t,theta,theta_dot,P0,P1,z,y_theta,r_theta,P_D0,P_D1,cmd_P_D0,cmd_P_D1,torque_tau,solve_time_us,iterations,unsolved"
    );
    assert_eq!(lines.filter(|l| !l.is_empty()).count(), 31); // 0.1 s at 300 Hz, both ends
}

#[test]
fn linearize_pendulum_upright() {
    let (code, out, _) = cli(&["linearize", "--plant", "triple-pendulum"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let up = v.clone();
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
    // The exact Jacobians against central differences of the plant's own f (an independent
    // method: a wrong dual-number path or a transposed export shows here, not in the shapes).
    for (plant, v) in [("triple-pendulum", &up), ("direct-drive", &v)] {
        let p = (control_playground::plant::entry(plant).unwrap().build)(&[]).unwrap();
        let num = |k: &str| -> Vec<f64> {
            v[k].as_array()
                .unwrap()
                .iter()
                .map(|e| e.as_f64().unwrap())
                .collect()
        };
        let (x, u) = (num("x"), num("u"));
        let d = vec![0.0; p.info().nd()];
        let n = x.len();
        let f = |x: &[f64], u: &[f64]| {
            let mut dx = vec![0.0; n];
            p.f(x, u, &d, &mut dx);
            dx
        };
        for (name, at, len) in [("A", &x, n), ("B", &u, u.len())] {
            for j in 0..len {
                let h = 1e-6 * (1.0 + at[j].abs());
                let (mut lo, mut hi) = (at.clone(), at.clone());
                lo[j] -= h;
                hi[j] += h;
                let (fl, fh) = if name == "A" {
                    (f(&lo, &u), f(&hi, &u))
                } else {
                    (f(&x, &lo), f(&x, &hi))
                };
                for i in 0..n {
                    let fd = (fh[i] - fl[i]) / (2.0 * h);
                    let exact = v[name][i][j].as_f64().unwrap();
                    assert!(
                        (fd - exact).abs() <= 1e-5 * (1.0 + exact.abs()),
                        "{plant}: {name}[{i}][{j}] = {exact}, central difference {fd}"
                    );
                }
            }
        }
    }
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

/// A report with every wall-clock solve-time figure removed (they differ run to run).
fn without_solve_times(v: serde_json::Value) -> serde_json::Value {
    control_playground::report::without_wall_clock(v)
}

/// Equal JSON, or a panic naming the first path where they differ (not both documents).
fn assert_same(a: &serde_json::Value, b: &serde_json::Value, path: &str) {
    use serde_json::Value::{Array, Object};
    match (a, b) {
        (Object(x), Object(y)) => {
            let (mut kx, mut ky): (Vec<_>, Vec<_>) = (x.keys().collect(), y.keys().collect());
            kx.sort();
            ky.sort();
            assert_eq!(kx, ky, "keys at {path}");
            for k in kx {
                assert_same(&x[k], &y[k], &format!("{path}.{k}"));
            }
        }
        (Array(x), Array(y)) => {
            assert_eq!(x.len(), y.len(), "length at {path}");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                assert_same(p, q, &format!("{path}[{i}]"));
            }
        }
        _ => assert_eq!(a, b, "at {path}"),
    }
}

#[test]
fn experiment_list_and_run_with_traces_and_any_thread_count() {
    let (code, out, _) = cli(&["experiment", "list"]);
    assert_eq!(code, 0);
    let list: serde_json::Value = serde_json::from_str(&out).unwrap();
    let ids: Vec<&str> = list
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    assert!(
        ids.contains(&"paper4-pid-vs-mpc") && ids.contains(&"paper5-pi-vs-ctc"),
        "{ids:?}"
    );
    for e in list.as_array().unwrap() {
        for k in ["id", "title", "paper", "reproduces", "variants"] {
            assert!(e.get(k).is_some(), "{k}");
        }
    }
    let args = |threads: &'static str| {
        vec![
            "experiment",
            "run",
            "paper4-pid-vs-mpc",
            "--set",
            "sim.duration=20",
            "--traces",
            "--threads",
            threads,
        ]
    };
    let (code, one, err) = cli(&args("1"));
    assert_eq!(code, 0, "{err}");
    let (_, two, _) = cli(&args("2"));
    let (one, two): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&one).unwrap(),
        serde_json::from_str(&two).unwrap(),
    );
    for k in [
        "id",
        "title",
        "paper",
        "reproduces",
        "variants",
        "summary",
        "paper_values",
    ] {
        assert!(one.get(k).is_some(), "{k}");
    }
    // Same numbers for any thread count (solve times are measurements and vary).
    assert_same(
        &without_solve_times(one.clone()),
        &without_solve_times(two),
        "",
    );
    // Each variant carries its run exactly as `run` prints it.
    let v1 = &one["variants"][1];
    assert_eq!(v1["label"], "Linear MPC");
    let (_, run, _) = cli(&[
        "run",
        "--plant",
        "soft-joint",
        "--controller",
        "mpc-linear",
        "--scenario",
        "step-sequence",
        "--set",
        "sim.duration=20",
    ]);
    let run: serde_json::Value = serde_json::from_str(&run).unwrap();
    assert_same(
        &without_solve_times(v1["run"].clone()),
        &without_solve_times(run.clone()),
        "run",
    );
    assert_eq!(v1["metrics"]["outputs"], run["metrics"]["outputs"]);
    // The summary row: our overshoot, as the run has it.
    let cols: Vec<&str> = one["summary"]["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["key"].as_str().unwrap())
        .collect();
    let at = |k: &str| cols.iter().position(|c| *c == k).unwrap();
    let row = &one["summary"]["rows"][1];
    // The thesis has no counterpart of this comparison: no thesis column beside it.
    assert!(cols.iter().all(|c| !c.starts_with("paper:")), "{cols:?}");
    assert_eq!(
        row[at("overshoot")],
        run["metrics"]["outputs"][0]["mean_step"]["overshoot_pct"]
    );
    // CSV: the summary table.
    let (code, csv, _) = cli(&[
        "experiment",
        "run",
        "paper4-pid-vs-mpc",
        "--set",
        "sim.duration=20",
        "--format",
        "csv",
    ]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(
        lines[0].starts_with("variant,avg. rise time [s],avg. settling time [s],"),
        "{}",
        lines[0]
    );
    assert!(lines[2].starts_with("Linear MPC,"));
}

#[test]
fn experiment_errors_name_the_variant_or_the_id() {
    for (args, want) in [
        (
            vec![
                "experiment",
                "run",
                "paper4-pid-vs-mpc",
                "--set",
                "controller.q=3",
            ],
            "controller.q: unknown parameter (variant 'PID')",
        ),
        (
            vec!["experiment", "run", "nope"],
            "experiment: unknown experiment 'nope'",
        ),
        (vec!["experiment", "run"], "expected an experiment id"),
        (
            vec!["experiment", "run", "paper4-pid-vs-mpc", "--threads", "0"],
            "--threads: expected an integer ≥ 1",
        ),
        (
            vec![
                "experiment",
                "run",
                "paper4-pid-vs-mpc",
                "--set",
                "sim.duration=-1",
            ],
            "sim.duration",
        ),
        (vec!["experiment", "frob"], "unknown subcommand 'frob'"),
    ] {
        let (code, out, err) = cli(&args);
        assert_eq!(code, 2, "{args:?}");
        assert!(out.is_empty());
        assert!(
            err.lines().next().unwrap_or("").contains(want),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn tune_is_thread_count_independent_and_its_best_cost_is_a_plain_runs() {
    let args = |threads: &'static str| {
        vec![
            "tune",
            "--plant",
            "soft-joint",
            "--controller",
            "pid",
            "--scenario",
            "step",
            "--set",
            "sim.duration=2",
            "--method",
            "pso",
            "--param",
            "controller.kp=1:40:log",
            "--param",
            "controller.kd=0:2",
            "--objective",
            "ise,input_energy:0.001",
            "--iterations",
            "3",
            "--agents",
            "5",
            "--seed",
            "4",
            "--threads",
            threads,
        ]
    };
    let (code, one, err) = cli(&args("1"));
    assert_eq!(code, 0, "{err}");
    let (_, two, _) = cli(&args("2"));
    assert_eq!(one, two, "bit for bit");
    let v: serde_json::Value = serde_json::from_str(&one).unwrap();
    for k in [
        "method",
        "settings",
        "objective",
        "best",
        "history",
        "evaluations",
        "status",
    ] {
        assert!(v.get(k).is_some(), "{k}");
    }
    assert_eq!(v["evaluations"], 20);
    assert_eq!(v["history"].as_array().unwrap().len(), 4);
    // `run` with best.set gives the same objective, exactly.
    let mut run = vec![
        "run",
        "--plant",
        "soft-joint",
        "--controller",
        "pid",
        "--scenario",
        "step",
        "--set",
        "sim.duration=2",
    ];
    let sets: Vec<String> = v["best"]["set"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| format!("{}={}", p[0].as_str().unwrap(), p[1].as_str().unwrap()))
        .collect();
    for s in &sets {
        run.extend(["--set", s.as_str()]);
    }
    let (code, out, _) = cli(&run);
    assert_eq!(code, 0);
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let m = &r["metrics"];
    let want = m["outputs"][0]["ise"].as_f64().unwrap()
        + 0.001 * (m["input_energy"][0].as_f64().unwrap() + m["input_energy"][1].as_f64().unwrap());
    assert_eq!(v["best"]["cost"].as_f64().unwrap(), want);
    assert_eq!(
        r["params"]["controller"]["kp"][0],
        v["best"]["params"]["controller.kp"]
    );
}

#[test]
fn tune_errors_name_the_option() {
    let base = [
        "tune",
        "--plant",
        "soft-joint",
        "--controller",
        "pid",
        "--scenario",
        "step",
    ];
    for (extra, want) in [
        (
            vec!["--param", "controller.kp=1:2", "--objective", "ise"],
            "--method: is required",
        ),
        (
            vec![
                "--method",
                "genetic",
                "--param",
                "controller.kp=1:2",
                "--objective",
                "ise",
            ],
            "--method: expected one of pso, nelder-mead",
        ),
        (
            vec!["--method", "pso", "--objective", "ise"],
            "--param: give at least one",
        ),
        (
            vec!["--method", "pso", "--param", "controller.kp=1:2"],
            "--objective: is required",
        ),
        (
            vec![
                "--method",
                "pso",
                "--param",
                "controller.kp=3:2",
                "--objective",
                "ise",
            ],
            "controller.kp: LO 3 must be below HI 2",
        ),
        (
            vec![
                "--method",
                "pso",
                "--param",
                "controller.kp=1:2",
                "--objective",
                "isee",
            ],
            "objective: unknown metric 'isee'",
        ),
        (
            vec![
                "--method",
                "pso",
                "--param",
                "controller.kp=1:2",
                "--objective",
                "ise",
                "--step",
                "3",
            ],
            "--step: not an option of 'tune'",
        ),
        (
            vec![
                "--method",
                "pso",
                "--param",
                "controller.kp=1:2",
                "--objective",
                "ise",
                "--seed",
                "-1",
            ],
            "--seed: expected a non-negative integer",
        ),
    ] {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(extra);
        let (code, out, err) = cli(&args);
        assert_eq!(code, 2, "{args:?}");
        assert!(out.is_empty());
        assert!(
            err.lines().next().unwrap_or("").contains(want),
            "{args:?}: {err}"
        );
    }
}

/// Paper 4 section 3.4: `train` prints the network it trained (progress on stderr), and a run
/// given those weights is the run that trains the same network itself, bit for bit.
#[test]
fn train_writes_weights_that_run_reads_back_exactly() {
    let small = [
        "--set",
        "controller.nn_data=40",
        "--set",
        "controller.nn_epochs=6",
    ];
    let mut args = vec!["train", "--plant", "soft-joint"];
    args.extend(small);
    let (code, out, err) = cli(&args);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("epoch 6: training MSE"), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let curve = v["training"]["curve"].as_array().unwrap();
    assert_eq!(curve.len(), 6);
    // Adam lowers the validation error from the first epoch to the best.
    let first = curve[0]["validation_mse"].as_f64().unwrap();
    assert!(v["training"]["validation_mse"].as_f64().unwrap() < first);
    assert_eq!(
        v["learned"]["net"]["sizes"],
        serde_json::json!([6, 16, 16, 1])
    );
    let dir = std::env::temp_dir().join(format!("cp-weights-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("w.json");
    std::fs::write(&file, &out).unwrap();
    let path = file.to_str().unwrap();
    let base = [
        "run",
        "--plant",
        "soft-joint",
        "--controller",
        "mpc-linear",
        "--scenario",
        "step",
        "--duration",
        "0.5",
        "--set",
        "controller.model=learned",
    ];
    let mut trained_here: Vec<&str> = base.to_vec();
    trained_here.extend(small);
    let (c1, own, e1) = cli(&trained_here);
    let mut loaded: Vec<&str> = base.to_vec();
    loaded.extend(["--weights", path]);
    let (c2, given, e2) = cli(&loaded);
    assert_eq!((c1, c2), (0, 0), "{e1}{e2}");
    let (own, given): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&own).unwrap(),
        serde_json::from_str(&given).unwrap(),
    );
    assert_same(
        &without_solve_times(own["output"].clone()),
        &without_solve_times(given["output"].clone()),
        "output",
    );
    assert_same(
        &own["params"]["controller"]["identified"],
        &given["params"]["controller"]["identified"],
        "identified",
    );

    // Errors name the option or the field.
    let bad = dir.join("bad.json");
    std::fs::write(
        &bad,
        r#"{"learned": {"net": {"sizes": [6, 1], "params": [1.0]}}}"#,
    )
    .unwrap();
    for (extra, field) in [
        (vec!["--weights", "/nonexistent/w.json"], "--weights"),
        (vec!["--weights", bad.to_str().unwrap()], "--weights"),
        (
            vec!["--weights", path, "--set", "controller.model=torque"],
            "controller.model",
        ),
    ] {
        let mut a: Vec<&str> = base.to_vec();
        a.extend(extra);
        let (code, _, err) = cli(&a);
        assert_eq!(code, 2, "{err}");
        assert!(err.starts_with(&format!("error: {field}:")), "{err}");
    }
    let (code, _, err) = cli(&[
        "run",
        "--plant",
        "soft-joint",
        "--controller",
        "pid",
        "--scenario",
        "step",
        "--weights",
        path,
    ]);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: learned:"), "{err}");
    let (code, _, err) = cli(&["train", "--plant", "scara"]);
    assert_eq!(code, 2);
    assert!(err.contains("antagonistic"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn export_qp_of_paper5s_nmpc_sl() {
    let (code, out, err) = cli(&[
        "export-qp",
        "--plant",
        "direct-drive",
        "--controller",
        "nmpc-sl",
        "--scenario",
        "multi-step",
        "--step",
        "40",
        "--set",
        "controller.du_max=60,10",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // N_u = 5 moves of two inputs; rows: ΔU bounds (10), input bounds (10) and eq. (7)'s
    // predicted-angle bounds (N_p = 20 steps × 2 joints, on by default for paper 5's arm).
    assert_eq!(v["q"].as_array().unwrap().len(), 10);
    assert_eq!(v["A"].as_array().unwrap().len(), 60);
    assert_eq!(v["status"], "solved");
    assert_eq!(v["step"], 40);
    // The solution meets its rows.
    let x: Vec<f64> = v["x"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_f64().unwrap())
        .collect();
    for (i, row) in v["A"].as_array().unwrap().iter().enumerate() {
        let ax: f64 = row
            .as_array()
            .unwrap()
            .iter()
            .zip(&x)
            .map(|(a, x)| a.as_f64().unwrap() * x)
            .sum();
        assert!(
            ax >= v["l"][i].as_f64().unwrap() - 1e-7 && ax <= v["u"][i].as_f64().unwrap() + 1e-7,
            "row {i}"
        );
    }
}

/// Every command line README.md and docs/*.md show (their `cargo run … --` lines, any
/// section) runs as written and prints what the text says it prints; every link they show is
/// a valid configuration. A renamed option or id in the code breaks this test, not a reader.
#[test]
fn every_readme_command_and_link_works_as_written() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut pages = vec![root.join("README.md")];
    let mut docs: Vec<_> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    // One text, page after page: a command may read a file an earlier one of its page wrote.
    let readme: String = pages
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap() + "\n")
        .collect();
    let readme = readme.as_str();
    const PREFIX: &str = "cargo run --release -p control-playground -- ";
    let mut commands = 0;
    // `> FILE` writes stdout to FILE (in a scratch directory), which later commands may read.
    let dir = std::env::temp_dir().join(format!("cp-readme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut written: Vec<(String, String)> = Vec::new();
    for line in readme.lines().map(str::trim) {
        let Some(rest) = line.strip_prefix(PREFIX) else {
            continue;
        };
        let (rest, to) = match rest.split_once(" > ") {
            Some((r, f)) => (r, Some(f.trim())),
            None => (rest, None),
        };
        let args: Vec<String> = rest
            .split_whitespace()
            .map(|a| {
                written
                    .iter()
                    .find(|(name, _)| name == a)
                    .map_or(a.to_string(), |(_, path)| path.clone())
            })
            .collect();
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out, err) = cli(&args);
        assert_eq!(code, 0, "README: `{line}` failed: {err}");
        if let Some(f) = to {
            let path = dir.join(f).to_string_lossy().into_owned();
            std::fs::write(&path, &out).unwrap();
            written.push((f.to_string(), path));
        }
        if args.contains(&"csv") {
            let header = out.lines().next().unwrap_or_default();
            assert!(
                header.split(',').count() > 2 && out.lines().count() > 1,
                "`{line}`: not CSV"
            );
        } else if args.contains(&"table") {
            // One line per claim, marked, then the count.
            let marked = out
                .lines()
                .filter(|l| l.starts_with(['✔', '✘', '–']))
                .count();
            assert!(
                marked > 0 && out.lines().last().is_some_and(|l| l.contains(" claims: ")),
                "`{line}`: not a claims table"
            );
        } else {
            let v: serde_json::Value =
                serde_json::from_str(&out).unwrap_or_else(|e| panic!("`{line}`: not JSON ({e})"));
            if args[0] == "run" {
                assert_eq!(v["status"]["finished"], true, "`{line}`: {}", v["status"]);
            }
        }
        commands += 1;
    }
    assert!(
        commands >= 15,
        "found only {commands} README and docs commands"
    );
    assert!(
        !written.is_empty(),
        "the README's `train … > weights.json` was not run"
    );
    std::fs::remove_dir_all(&dir).ok();

    // Links: `?plant=…&controller=…&scenario=…&key=value…` as the page reads them (the page's
    // own flags dropped); the configuration they name must build.
    let page_flags = ["autorun", "embed", "chart", "tune"];
    let mut links = 0;
    for (i, _) in readme.match_indices('?').filter(|(i, _)| {
        readme[i + 1..].starts_with("plant=") || readme[i + 1..].starts_with("experiment=")
    }) {
        let query: String = readme[i + 1..]
            .chars()
            .take_while(|c| !c.is_whitespace() && !"\"`)".contains(*c))
            .collect();
        // An embed code's link is HTML-escaped (docs/page.md shows one).
        let query = query.replace("&amp;", "&");
        let mut cfg = control_playground::config::RunConfig::default();
        let mut experiment = None;
        for kv in query.split('&') {
            let (k, v) = kv.split_once('=').unwrap_or((kv, ""));
            match k {
                "plant" => cfg.plant = v.into(),
                "controller" => cfg.controller = v.into(),
                "scenario" => cfg.scenario = v.into(),
                "experiment" => experiment = Some(v.to_string()),
                k if page_flags.contains(&k) || k.starts_with("tune.") => {}
                k => cfg.set.push((k.into(), v.into())),
            }
        }
        match experiment {
            // A paper's headline link, at its full length: the experiment and its overrides
            // resolve (the full runs are `cargo xtask bench`'s).
            Some(id) if !cfg.set.iter().any(|(k, _)| k == "sim.duration") => {
                let exp = control_playground::experiments::find(&id)
                    .unwrap_or_else(|e| panic!("README link ?{query}: {e}"));
                if let Err(e) = control_playground::experiments::jobs(exp, &cfg.set) {
                    panic!("README link ?{query}: {e}");
                }
            }
            Some(id) => {
                let mut args = vec!["experiment".to_string(), "run".into(), id];
                for (k, v) in &cfg.set {
                    args.push("--set".into());
                    args.push(format!("{k}={v}"));
                }
                let args: Vec<&str> = args.iter().map(String::as_str).collect();
                let (code, _, err) = cli(&args);
                assert_eq!(code, 0, "README link ?{query}: {err}");
            }
            None => {
                if let Err(e) = cfg.build() {
                    panic!("README link ?{query}: {e}");
                }
            }
        }
        links += 1;
    }
    assert!(links >= 8, "found only {links} README and docs links");
}

/// The native half of "wasm gives the same numbers, bit for bit": this run's JSON goes to
/// `target/tmp/native-pendulum-lqr.json`, which the Node test (crate/tests/wasm_node.rs)
/// compares with what the wasm build computes (`cargo xtask test` runs this suite first).
/// Here: two processes give the identical output (determinism across runs).
#[test]
fn native_reference_run_for_the_wasm_comparison() {
    let args = [
        "run",
        "--plant",
        "triple-pendulum",
        "--controller",
        "lqr",
        "--scenario",
        "regulate",
        "--set",
        "sim.duration=1",
        "--set",
        "sim.noise=0.0005",
    ];
    let (code, a, err) = cli(&args);
    assert_eq!(code, 0, "{err}");
    let (_, b, _) = cli(&args);
    let strip = |s: &str| without_solve_times(serde_json::from_str(s).unwrap());
    assert_eq!(strip(&a), strip(&b));
    std::fs::write(
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("native-pendulum-lqr.json"),
        &a,
    )
    .unwrap();
}

/// Paper 1's Fig. 3 experiment on its default, reproducible clock: the same JSON, byte for
/// byte, from two runs and from one and two threads — solve times, deadline misses and the
/// claims' verdicts included (issue 25: a loaded machine's pauses must not enter Fig. 3a).
#[test]
fn paper1_fig3_is_byte_identical_across_runs_and_thread_counts() {
    let run = |threads: &'static str| {
        let (code, out, err) = cli(&["experiment", "run", "paper1-fig3", "--threads", threads]);
        assert_eq!(code, 0, "{err}");
        out
    };
    let (a, b, one) = (run("2"), run("2"), run("1"));
    assert_eq!(a, b, "two runs");
    assert_eq!(a, one, "one thread against two");
    let v: serde_json::Value = serde_json::from_str(&a).unwrap();
    // Not vacuous: the solve times are in it, and they differ between strategies.
    let cols: Vec<&str> = v["summary"]["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["key"].as_str().unwrap())
        .collect();
    let k = cols.iter().position(|c| *c == "solve_max").unwrap();
    let maxima: Vec<f64> = v["summary"]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r[k].as_f64().unwrap())
        .collect();
    assert_eq!(maxima.len(), 15);
    assert!(maxima.iter().any(|&m| m > 4000.0) && maxima.iter().any(|&m| m < 4000.0));
}
