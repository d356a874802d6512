//! Paper 1 on our forearm model: the claims of its Figs. 3 and 8 on the documented default
//! parameters (deterministic clock, deadline emulation on), the two-stage method against its
//! own coarse stage, and `export-ocp` against a re-simulation.

use control_playground::config::RunConfig;
use control_playground::experiments::{self, paper1};
use control_playground::report::{self, RunResult};
use control_playground::selector::Selector;
use serde_json::Value;
use std::process::Command;

/// The named variants of an experiment, run on the reproducible clock (two threads).
fn run_variants(exp: &experiments::Experiment, labels: &[&str]) -> Vec<(String, RunResult)> {
    let extra = vec![("sim.timing".to_string(), "iterations".to_string())];
    let jobs = experiments::jobs(exp, &extra).unwrap();
    let picked: Vec<_> = jobs
        .into_iter()
        .filter(|j| labels.contains(&exp.variants[j.variant].label))
        .collect();
    assert_eq!(picked.len(), labels.len(), "every label names a variant");
    let (a, b): (Vec<_>, Vec<_>) = picked
        .into_iter()
        .enumerate()
        .partition(|(i, _)| i % 2 == 0);
    let run = |part: Vec<(usize, experiments::Job)>| {
        part.into_iter()
            .map(|(_, j)| {
                (
                    exp.variants[j.variant].label.to_string(),
                    report::run(j.config).unwrap(),
                )
            })
            .collect::<Vec<_>>()
    };
    let (ra, rb) = std::thread::scope(|s| {
        let h = s.spawn(|| run(b));
        (run(a), h.join().unwrap())
    });
    ra.into_iter().chain(rb).collect()
}

fn value(r: &RunResult, sel: &str) -> f64 {
    let inputs: Vec<&str> = r.names.input.clone();
    Selector::parse(sel)
        .unwrap()
        .value(&r.metrics, &inputs)
        .unwrap()
}

fn get<'a>(rs: &'a [(String, RunResult)], label: &str) -> &'a RunResult {
    &rs.iter().find(|(l, _)| l == label).unwrap().1
}

#[test]
fn the_papers_claims_on_the_default_forearm() {
    let mut labels = vec![];
    for f in ["0.25", "0.5", "1"] {
        for s in ["Coarse 20ms", "Coarse 40ms", "Two-stage"] {
            labels.push(format!("{s} @ {f} Hz"));
        }
    }
    let l: Vec<&str> = labels.iter().map(|s| s.as_str()).collect();
    let rs = run_variants(&paper1::FIG3, &l);
    for (label, r) in &rs {
        assert!(
            r.status_json()["finished"] == true,
            "{label}: {:?}",
            r.status_json()
        );
    }
    let cost = |s: &str, f: &str| value(get(&rs, &format!("{s} @ {f} Hz")), "running_cost");
    for f in ["0.25", "0.5", "1"] {
        // Fig. 3b: the two-stage cost is no worse than Coarse 20 ms at every frequency.
        assert!(
            cost("Two-stage", f) <= cost("Coarse 20ms", f),
            "{f} Hz: {} vs {}",
            cost("Two-stage", f),
            cost("Coarse 20ms", f)
        );
        // Section 5.2 / Fig. 6: and it tracks best.
        let rms = |s: &str| value(get(&rs, &format!("{s} @ {f} Hz")), "rms_error");
        assert!(
            rms("Two-stage") < rms("Coarse 20ms") && rms("Two-stage") < rms("Coarse 40ms"),
            "{f} Hz"
        );
        // Fig. 3a: on our hardware every one of these strategies meets the 4 ms deadline.
        for s in ["Coarse 20ms", "Coarse 40ms", "Two-stage"] {
            assert_eq!(
                value(
                    get(&rs, &format!("{s} @ {f} Hz")),
                    "solve_time.deadline_misses"
                ),
                0.0,
                "{s} @ {f}"
            );
        }
    }
    // Fig. 3b: the coarse costs rise with frequency.
    for s in ["Coarse 20ms", "Coarse 40ms"] {
        assert!(
            cost(s, "0.25") < cost(s, "0.5") && cost(s, "0.5") < cost(s, "1"),
            "{s}"
        );
    }

    // Fig. 4 at the smallest voltage weight, where our model departs from the paper (the
    // experiment's explanation says why): two-stage tracks better than Coarse 20 ms but costs
    // more, because it leans on the PAM.
    let rs4 = run_variants(
        &paper1::FIG4,
        &[
            "Two-stage @ 1 Hz, w_v = 0.0002",
            "Coarse 20ms @ 1 Hz, w_v = 0.0002",
        ],
    );
    let (two, coarse) = (
        get(&rs4, "Two-stage @ 1 Hz, w_v = 0.0002"),
        get(&rs4, "Coarse 20ms @ 1 Hz, w_v = 0.0002"),
    );
    assert!(value(two, "rms_error") < value(coarse, "rms_error"));
    assert!(value(two, "running_cost") > value(coarse, "running_cost"));
    assert!(value(two, "torque_mean_abs@tau_p") > value(coarse, "torque_mean_abs@tau_p"));
    assert!(value(two, "torque_share@tau_m") < value(coarse, "torque_share@tau_m"));

    // Fig. 8: the motor's share of the torque is small, and without it 1 Hz tracks clearly worse.
    let rs8 = run_variants(&paper1::FIG8, &["Two-stage @ 1 Hz", "PAM-only @ 1 Hz"]);
    let hybrid = get(&rs8, "Two-stage @ 1 Hz");
    let pam = get(&rs8, "PAM-only @ 1 Hz");
    let share = value(hybrid, "torque_share@tau_m");
    assert!(share > 0.05 && share < 0.3, "motor share {share}");
    let (e_h, e_p) = (value(hybrid, "rms_error"), value(pam, "rms_error"));
    assert!(e_p > 2.0 * e_h, "PAM-only {e_p} vs hybrid {e_h}");
}

#[test]
fn the_papers_hardware_factor_makes_only_the_fine_strategies_overrun() {
    // Fig. 3a at every frequency, on the reproducible clock at the paper's hardware factor —
    // the experiments' default.
    let slow = paper1::PAPER_SLOWDOWN.to_string();
    for e in [&paper1::FIG3, &paper1::FIG4, &paper1::FIG8] {
        assert!(
            e.set.contains(&("sim.slowdown", slow.as_str()))
                && e.set.contains(&("sim.timing", "iterations")),
            "{}: {:?}",
            e.id,
            e.set
        );
    }
    let extra = vec![
        ("sim.timing".to_string(), "iterations".to_string()),
        ("sim.slowdown".to_string(), slow),
    ];
    let jobs = experiments::jobs(&paper1::FIG3, &extra).unwrap();
    let (a, b): (Vec<_>, Vec<_>) = jobs.into_iter().enumerate().partition(|(i, _)| i % 2 == 0);
    let run = |part: Vec<(usize, experiments::Job)>| {
        part.into_iter()
            .map(|(_, j)| {
                let label = paper1::FIG3.variants[j.variant].label;
                let r = report::run(j.config).unwrap();
                (
                    label,
                    r.metrics.solve_time.max_us,
                    r.metrics.running_cost.unwrap(),
                )
            })
            .collect::<Vec<_>>()
    };
    let (ra, rb) = std::thread::scope(|s| {
        let h = s.spawn(|| run(b));
        (run(a), h.join().unwrap())
    });
    let all: Vec<_> = ra.into_iter().chain(rb).collect();
    assert_eq!(all.len(), 15);
    for (label, max, _) in &all {
        let fine = label.starts_with("Fine");
        assert_eq!(
            *max > 4000.0,
            fine,
            "{label}: max {max} µs on the paper's hardware"
        );
    }
    // What the experiment's explanation says of Fig. 3b: even late, Fine 4ms costs no more
    // than Coarse 20ms on our forearm (the paper finds it the worst).
    for f in ["0.25", "0.5", "1"] {
        let cost = |s: &str| {
            all.iter()
                .find(|(l, _, _)| *l == format!("{s} @ {f} Hz"))
                .unwrap()
                .2
        };
        assert!(cost("Fine 4ms") <= cost("Coarse 20ms"), "{f} Hz");
    }
    // The experiments' clock is the documented constant.
    let set = paper1::FIG3
        .set
        .iter()
        .find(|(k, _)| *k == "sim.iteration_cost_us")
        .unwrap();
    assert_eq!(set.1.parse::<f64>().unwrap(), paper1::ITERATION_COST_US);
}

/// With a pressure that cannot move (T_p huge), fine and coarse grids equal and no voltage
/// cost, the fine problem is the coarse one restricted to v_m about its own optimum: it has
/// nothing to correct, and two-stage applies the coarse command.
#[test]
fn two_stage_reduces_to_its_coarse_stage_when_the_fine_stage_has_nothing_to_correct() {
    let common = |c: RunConfig| {
        c.with("model.tp", "10000")
            .with("plant.tp", "10000")
            .with("controller.w_v", "0")
            .with("controller.tol", "1e-12")
            .with("controller.max_iter", "200")
            .with("sim.duration", "0.4")
    };
    let two = report::run(common(
        RunConfig::new("hybrid-pam", "two-stage-mpc", "sine")
            .with("controller.fine_step", "0.02")
            .with("controller.fine_horizon", "10"),
    ))
    .unwrap();
    let coarse = report::run(common(
        RunConfig::new("hybrid-pam", "ilqg-mpc", "sine").with("controller.strategy", "coarse-20ms"),
    ))
    .unwrap();
    let corr = two
        .names
        .signals
        .iter()
        .position(|s| *s == "fine_correction")
        .unwrap();
    let vmax = two.trace.signals[corr]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(vmax < 2e-3, "the fine stage corrected by up to {vmax} V");
    for i in 0..2 {
        for (a, b) in two.trace.input[i].iter().zip(&coarse.trace.input[i]) {
            assert!((a - b).abs() < 5e-3, "input {i}: {a} vs {b}");
        }
    }
    // And with a moving pressure it does correct: the fine stage is not idle by construction.
    let moving = report::run(
        RunConfig::new("hybrid-pam", "two-stage-mpc", "sine").with("sim.duration", "0.4"),
    )
    .unwrap();
    let vm = moving.trace.signals[corr]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(vm > 0.05, "{vm}");
}

fn cli(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_control-playground"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// RK4 of the forearm model over `h` in `n` steps (an independent integration of the plant).
fn rk4(
    p: &dyn control_playground::plant::Plant,
    x: &[f64],
    u: &[f64],
    h: f64,
    n: usize,
    frozen: &[usize],
) -> Vec<f64> {
    let mut x = x.to_vec();
    let d = vec![0.0; p.info().nd()];
    let dt = h / n as f64;
    let f = |x: &[f64]| {
        let mut dx = vec![0.0; x.len()];
        p.f(x, u, &d, &mut dx);
        for &s in frozen {
            dx[s] = 0.0;
        }
        dx
    };
    for _ in 0..n {
        let k1 = f(&x);
        let k2 = f(&x
            .iter()
            .zip(&k1)
            .map(|(a, b)| a + 0.5 * dt * b)
            .collect::<Vec<_>>());
        let k3 = f(&x
            .iter()
            .zip(&k2)
            .map(|(a, b)| a + 0.5 * dt * b)
            .collect::<Vec<_>>());
        let k4 = f(&x
            .iter()
            .zip(&k3)
            .map(|(a, b)| a + dt * b)
            .collect::<Vec<_>>());
        for i in 0..x.len() {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    x
}

/// Eq. (12a)/(12b) written out again: w_θ e² + w_p smin(c(P − P0), 0)² + w_τ(τ_p² + τ_m²) + w_v Σ v².
fn paper1_cost(
    x: &[f64],
    u: Option<&[f64]>,
    r: f64,
    j: &Value,
    plant: &dyn control_playground::plant::Plant,
) -> f64 {
    let c = &j["cost"];
    let w = &c["weights"];
    let (g, c_p, p0) = (
        c["gamma"].as_f64().unwrap(),
        c["pressure_scale"].as_f64().unwrap(),
        c["p0"].as_f64().unwrap(),
    );
    let a = c_p * (x[2] - p0);
    let smin = -(((a * a + g * g).sqrt()) - a) / 2.0;
    let mut l = w["w_theta"][0].as_f64().unwrap() * (x[0] - r).powi(2)
        + w["w_p"].as_f64().unwrap() * smin * smin;
    if let Some(u) = u {
        let mut tau = [0.0; 2];
        plant.torques(x, u, &mut tau);
        l += w["w_tau"].as_f64().unwrap() * (tau[0] * tau[0] + tau[1] * tau[1]);
        l += u
            .iter()
            .zip(w["w_v"].as_array().unwrap())
            .map(|(v, wv)| wv.as_f64().unwrap() * v * v)
            .sum::<f64>();
    }
    l
}

#[test]
fn export_ocp_matches_a_resimulation_and_the_written_out_cost() {
    let plant = control_playground::plant::build("hybrid-pam", &[]).unwrap();
    for ctl in ["ilqg-mpc", "two-stage-mpc"] {
        let j = cli(&[
            "export-ocp",
            "--plant",
            "hybrid-pam",
            "--controller",
            ctl,
            "--scenario",
            "sine",
            "--step",
            "137",
            "--set",
            "scenario.frequency=1",
        ]);
        let (x, u) = (rows(&j["X"]), rows(&j["U"]));
        let n = j["N"].as_u64().unwrap() as usize;
        let (dt, sub) = (
            j["dt"].as_f64().unwrap(),
            j["substeps"].as_u64().unwrap() as usize,
        );
        assert_eq!((x.len(), u.len()), (n, n - 1));
        assert_eq!(j["status"], "converged", "{ctl}");
        assert_eq!(j["cost"]["pressure_unit"], "bar");
        let reference: Vec<f64> = rows(&j["reference"]).iter().map(|r| r[0]).collect();
        let mut xs = j["x0"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect::<Vec<_>>();
        let mut obj = 0.0;
        for i in 0..n - 1 {
            for (a, b) in xs.iter().zip(&x[i]) {
                assert!(
                    (a - b).abs() < 1e-9,
                    "{ctl}: state {i}: {xs:?} vs {:?}",
                    x[i]
                );
            }
            let lo = j["u_min"].as_array().unwrap();
            for (r, v) in u[i].iter().enumerate() {
                assert!(
                    *v >= lo[r].as_f64().unwrap() - 1e-12
                        && *v <= j["u_max"][r].as_f64().unwrap() + 1e-12
                );
            }
            obj += paper1_cost(&xs, Some(&u[i]), reference[i], &j, plant.as_ref());
            xs = rk4(plant.as_ref(), &xs, &u[i], dt, sub, &[]);
        }
        obj += paper1_cost(&xs, None, reference[n - 1], &j, plant.as_ref());
        let o = j["objective"].as_f64().unwrap();
        assert!(
            (obj - o).abs() < 1e-9 * o.abs().max(1.0),
            "{ctl}: objective {o} vs {obj}"
        );

        if ctl == "two-stage-mpc" {
            // The fine problem: fast states (θ, θ̇) with P frozen per stage, inputs v on top of
            // the held coarse inputs; and eq. (9) as applied.
            let f = &j["fine"];
            let (fx, fu) = (rows(&f["X"]), rows(&f["U"]));
            let (frozen, base) = (rows(&f["frozen"]), rows(&f["base_u"]));
            let fdt = f["dt"].as_f64().unwrap();
            for i in 0..fx.len() - 1 {
                let full = vec![fx[i][0], fx[i][1], frozen[i][2]];
                let uu = vec![base[i][0] + fu[i][0], base[i][1]];
                let next = rk4(plant.as_ref(), &full, &uu, fdt, 1, &[2]);
                assert!(
                    (next[0] - fx[i + 1][0]).abs() < 1e-9 && (next[1] - fx[i + 1][1]).abs() < 1e-9,
                    "fine stage {i}"
                );
            }
            let applied: Vec<f64> = j["applied"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            assert!(
                (applied[0] - (u[0][0] + fu[0][0])).abs() < 1e-12
                    && (applied[1] - u[0][1]).abs() < 1e-12,
                "eq. (9)"
            );
            // Eq. (6): coarse stage ⌊j Δt_f / Δt_c⌋ held over M = 5 fine steps.
            for (k, b) in base.iter().enumerate() {
                assert_eq!(b, &u[k / 5], "fine stage {k} holds coarse input {}", k / 5);
            }
        }
    }
    // The wrong controller or a step past the end are one-line errors naming the field.
    let out = Command::new(env!("CARGO_BIN_EXE_control-playground"))
        .args([
            "export-ocp",
            "--plant",
            "hybrid-pam",
            "--controller",
            "pid",
            "--scenario",
            "sine",
            "--step",
            "3",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: controller:"));
    let out = Command::new(env!("CARGO_BIN_EXE_control-playground"))
        .args([
            "export-ocp",
            "--plant",
            "hybrid-pam",
            "--controller",
            "ilqg-mpc",
            "--scenario",
            "sine",
            "--step",
            "99999",
            "--set",
            "sim.duration=0.1",
        ])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: --step:"));
}

#[test]
fn ilqg_mpc_tracks_on_plants_of_other_papers_with_the_tracking_cost() {
    // The SCARA's unit-free joint steps and the direct-drive arm's: the generic quadratic cost.
    for (plant, scen, bound) in [
        ("scara", "step", 0.05),
        ("direct-drive", "multi-step", 0.05),
    ] {
        let r = report::run(
            RunConfig::new(plant, "ilqg-mpc", scen)
                .with("sim.duration", "3")
                .with("controller.w_theta", "1e4")
                .with("controller.w_rate", "1")
                .with("controller.w_v", "1e-6"),
        )
        .unwrap();
        assert_eq!(r.status_json()["finished"], true, "{plant}");
        // The last second: settled on the reference.
        let n = r.trace.len();
        for (o, (y, rf)) in r.trace.output.iter().zip(&r.trace.reference).enumerate() {
            let e = (n - n / 3..n)
                .map(|k| (y[k] - rf[k]).abs())
                .fold(0.0, f64::max);
            assert!(
                e < bound,
                "{plant} output {o}: error {e} rad in the last second"
            );
        }
    }
}
