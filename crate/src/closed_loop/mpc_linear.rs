//! Closed-loop tests of the linear MPC ([`crate::control::mpc_linear`]): every QP of a run
//! against Clarabel, the control horizon and per-output bounds, the thesis cost (eq. 4.1)
//! against the QP's own pricing, and successive linearisation.

use crate::config::RunConfig;
use crate::control::mpc_linear::condense::Design;
use crate::control::mpc_linear::{discretize, MpcLinear, QpMethod};
use crate::control::Measurement;
use crate::reference::RefSample;
use crate::sim::Status;
use crate::solve::qp::{oracle, QpResult, QpStatus, INF};
use nalgebra::{DMatrix, DVector};

#[test]
fn every_qp_of_a_run_matches_clarabel() {
    for solver in QpMethod::OPTIONS {
        for relin in ["false", "true"] {
            qps_of_a_run_match_clarabel(solver, relin);
        }
    }
}

fn qps_of_a_run_match_clarabel(solver: &str, relin: &str) {
    // Soft joint with slew and (soft) angle bounds active during a 30° step; with
    // re-linearisation every step's QP has new matrices.
    let cfg = RunConfig::new("soft-joint", "mpc-linear", "step")
        .with("controller.solver", solver)
        .with("controller.relinearize", relin)
        .with("controller.slew_max", "0.05")
        .with("controller.y_max", "0.6")
        .with("sim.duration", "0.3");
    let mut sim = cfg.build().unwrap();
    let mut checked = 0;
    while sim.step() {
        let mpc = MpcLinear::of(sim.controller()).unwrap();
        let e = mpc.export().unwrap();
        let dm =
            |rows: &Vec<Vec<f64>>| DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j]);
        let (p, a) = (dm(&e.p), dm(&e.a));
        let (q, l, u) = (
            DVector::from_vec(e.q.clone()),
            DVector::from_vec(e.l.clone()),
            DVector::from_vec(e.u.clone()),
        );
        let (ok, _, obj) = oracle::solve(&p, &q, &a, &l, &u);
        assert!(ok);
        assert_eq!(e.status, QpStatus::Solved);
        assert!(
            (e.objective - obj).abs() <= 1e-6 * obj.abs().max(1.0),
            "{solver}, relinearize {relin}, step {checked}: {} vs {obj}",
            e.objective
        );
        let ax = &a * DVector::from_vec(e.x.clone());
        for i in 0..ax.len() {
            assert!(ax[i] >= l[i] - 1e-7 && ax[i] <= u[i] + 1e-7, "row {i}");
        }
        checked += 1;
    }
    assert!(checked >= 90);
}

fn run(cfg: RunConfig) -> crate::report::RunResult {
    crate::report::run(cfg).unwrap()
}

/// A control horizon N_u < N: the QP has N_u moves (plus the slack), every QP of a run
/// with one output bounded and the other not still matches Clarabel, the bound holds, and
/// the loop still reaches the step.
#[test]
fn control_horizon_and_per_output_bounds() {
    let cfg = RunConfig::new("direct-drive", "mpc-linear", "multi-step")
        .with("sim.control_period", "0.001")
        .with("controller.control_horizon", "4")
        .with("controller.y_max", "1.02,0")
        .with("sim.duration", "1.5");
    let mut sim = cfg.build().unwrap();
    let (mut checked, mut bound_active) = (0, 0);
    while sim.step() {
        let e = MpcLinear::of(sim.controller()).unwrap().export().unwrap();
        assert_eq!(e.q.len(), 4 * 2 + 1, "four moves of two inputs, and ε");
        let dm =
            |rows: &Vec<Vec<f64>>| DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j]);
        let res = QpResult {
            x: DVector::from_vec(e.x.clone()),
            y: DVector::zeros(e.l.len()),
            status: e.status,
            iterations: e.iterations,
            prim_res: e.prim_res,
            dual_res: e.dual_res,
            objective: e.objective,
            polished: false,
        };
        oracle::assert_agrees(
            &res,
            &dm(&e.p),
            &DVector::from_vec(e.q.clone()),
            &dm(&e.a),
            &DVector::from_vec(e.l.clone()),
            &DVector::from_vec(e.u.clone()),
        );
        // Output 2 (q2) has no bound: its rows stay open.
        let lay = &MpcLinear::of(sim.controller()).unwrap().d.layout;
        let (up, lo) = lay.output_rows(3, 1);
        assert!(e.u[up] >= INF && e.l[lo] <= -INF);
        let (up1, _) = lay.output_rows(0, 0);
        bound_active += (e.u[up1] < INF) as usize;
        checked += 1;
    }
    assert!(checked > 1000 && bound_active == checked);
    let (tr, _) = sim.into_trace();
    let q1_max = tr.state[0].iter().fold(f64::MIN, |m, v| m.max(*v));
    assert!(q1_max <= 1.02 + 0.01, "soft bound on q1 held: {q1_max}");
    // Both joints approach their steps (the fixed model's offset: 0.966 rad at 1.5 s) as
    // with a move at every stage.
    let full = run(RunConfig::new("direct-drive", "mpc-linear", "multi-step")
        .with("controller.y_max", "1.02,0")
        .with("sim.duration", "1.5"));
    for j in 0..2 {
        let (a, b) = (
            *tr.state[j].last().unwrap(),
            *full.trace.state[j].last().unwrap(),
        );
        assert!(
            (a - 1.0).abs() < 0.05 && (a - b).abs() < 1e-3,
            "joint {j}: {a} with N_u = 4, {b} with N_u = N"
        );
    }
    // N_u > N is refused, naming the field.
    let e = RunConfig::new("direct-drive", "mpc-linear", "step")
        .with("controller.control_horizon", "30")
        .build()
        .err()
        .unwrap();
    assert_eq!(e.field, "controller.control_horizon");
}

/// The thesis's cost as the QP prices it is eq. (4.1) written out here on the model's own
/// discrete prediction: for random moves U, ½UᵀHU + qᵀU equals J(U) − J(0) with
/// J = Σ_{k=1..N} Q(θ_goal − θ_k)² + R θ̇_k² + S Σ_i (P_{i,k} − P_{T,i})² (a model without
/// pressure states: S on the commanded P_D over k = 0..N−1), P_T by eq. (4.3), on both
/// sides of the joint and for a model with and without pressure states.
#[test]
fn thesis_cost_is_eq_4_1_on_the_models_prediction() {
    let (p_s, m_t, qw, rw, sw) = (9.0, 11.0, 6.5, 0.01, 0.0005);
    for (model, scenario) in [
        ("impedance2", "step"),
        ("impedance4", "step-sequence"),
        ("plant", "step"),
        ("torque", "step-sequence"),
    ] {
        let cfg = RunConfig::new("soft-joint", "mpc-linear", scenario)
            .with("controller.cost", "thesis")
            .with("controller.model", model)
            .with("controller.ki", "0")
            .with("controller.p_s", &p_s.to_string())
            .with("controller.p_m", &m_t.to_string());
        let mut sim = cfg.build().unwrap();
        let x = [0.2, -0.5, 14.0, 9.0, 0.01];
        let t = 1.0;
        let (c, scen) = sim.controller_and_reference();
        c.reset(&x, &[12.0, 11.0]);
        let mut u = [0.0; 2];
        c.compute(
            &Measurement {
                t,
                x: &x,
                y: &x[..1],
            },
            scen,
            &mut u,
        );
        let mut rs = RefSample::new(1);
        scen.sample(t, &mut rs);
        let goal = rs.y[0];
        let pt = if goal >= 0.0 {
            [m_t * goal.abs() + p_s, p_s]
        } else {
            [p_s, m_t * goal.abs() + p_s]
        };
        let mpc = MpcLinear::of(c).unwrap();
        let e = mpc.export().unwrap();
        let d = &mpc.d;
        let md = mpc.model.as_ref();
        let (nx, nu, n) = (md.info().nx(), 2, mpc.n);
        let xm: Vec<f64> = match &mpc.state_map {
            Some(map) => map.iter().map(|&i| x[i]).collect(),
            None => x.to_vec(),
        };
        let (ac, bc) = crate::control::linearization_at(
            md,
            d.x_lin.as_slice(),
            d.u_lin.as_slice(),
            mpc.p.friction_rate,
        );
        let mut f = vec![0.0; nx];
        md.f(
            d.x_lin.as_slice(),
            d.u_lin.as_slice(),
            &vec![0.0; md.info().nd()],
            &mut f,
        );
        let mut baug = DMatrix::zeros(nx, nu + 1);
        baug.columns_mut(0, nu).copy_from(&bc);
        baug.set_column(nu, &DVector::from_vec(f));
        let (a, bd, _) = discretize(mpc.p.model, &ac, &baug, mpc.period_s).unwrap();
        let names: Vec<&str> = md.info().states.iter().map(|s| s.name).collect();
        let idx = |n: &str| names.iter().position(|s| *s == n);
        let (ip0, ip1) = (idx("P0"), idx("P1"));
        // Eq. (4.1) along the prediction from the measured state with moves dU.
        let cost = |du: &[f64]| -> f64 {
            let mut dx = DVector::from_fn(nx, |i, _| xm[i] - d.x_lin[i]);
            let mut j = 0.0;
            for k in 0..n {
                let uk: Vec<f64> = (0..nu).map(|i| d.u_lin[i] + du[k * nu + i]).collect();
                if ip0.is_none() {
                    j += sw * ((uk[0] - pt[0]).powi(2) + (uk[1] - pt[1]).powi(2));
                }
                let mut ua = DVector::from_element(nu + 1, 1.0);
                for i in 0..nu {
                    ua[i] = du[k * nu + i];
                }
                dx = &a * &dx + &bd * ua;
                let xk = &dx + &d.x_lin;
                j += qw * (goal - xk[0]).powi(2) + rw * xk[1].powi(2);
                if let (Some(i0), Some(i1)) = (ip0, ip1) {
                    j += sw * ((xk[i0] - pt[0]).powi(2) + (xk[i1] - pt[1]).powi(2));
                }
            }
            j
        };
        let nz = e.q.len();
        let mut rng = <rand_chacha::ChaCha12Rng as rand::SeedableRng>::seed_from_u64(7);
        let j0 = cost(&vec![0.0; n * nu]);
        for _ in 0..5 {
            let mut z = vec![0.0; nz];
            for v in z.iter_mut().take(n * nu) {
                *v = rand::Rng::random_range(&mut rng, -3.0..3.0);
            }
            let qp: f64 = (0..nz)
                .map(|i| {
                    e.q[i] * z[i] + 0.5 * z[i] * (0..nz).map(|j| e.p[i][j] * z[j]).sum::<f64>()
                })
                .sum();
            let dj = cost(&z[..n * nu]) - j0;
            assert!(
                (qp - dj).abs() <= 1e-6 * dj.abs().max(1e-3),
                "{model}: QP prices {qp}, eq. (4.1) {dj} (goal {goal})"
            );
        }
    }
}

#[test]
fn relinearised_design_at_the_operating_point_is_the_fixed_design() {
    // At (x_op, u_op) with the operating point as anchor, every matrix is the same.
    let cfg = RunConfig::new("direct-drive", "mpc-linear", "multi-step");
    let sim = cfg.build().unwrap();
    let m = MpcLinear::of(sim.controller()).unwrap();
    let (x, u) = m.model.operating_point();
    let d = Design::new(
        m.model.as_ref(),
        &m.p,
        &m.op.layout,
        &m.cost,
        m.period_s,
        &x,
        &u,
        Some(&m.op),
    )
    .unwrap();
    let close =
        |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b).abs().max() <= 1e-9 * b.abs().max().max(1.0);
    assert!(close(&d.h, &m.op.h) && close(&d.am, &m.op.am) && close(&d.cgt, &m.op.cgt));
    assert!(d.cdrift.abs().max() <= 1e-12 && (&d.sx - &m.op.sx).abs().max() <= 1e-12);
}

#[test]
fn relinearising_removes_the_fixed_models_offset() {
    // The PAM force (hybrid forearm) and the pressure-to-torque map (soft joint, no
    // integral action) are nonlinear, so the design linearised at the operating point
    // leaves a steady-state error after each step; successive linearisation removes it.
    let sse = |r: &crate::report::RunResult| {
        r.metrics.outputs[0]
            .mean_step
            .as_ref()
            .unwrap()
            .steady_state_error
            .abs()
    };
    for (plant, extra) in [
        ("hybrid-pam", &[][..]),
        ("soft-joint", &[("controller.ki", "0")][..]),
    ] {
        let mut base = RunConfig::new(plant, "mpc-linear", "step");
        for (k, v) in extra {
            base = base.with(k, v);
        }
        let fixed = run(base.clone());
        let relin = run(base.with("controller.relinearize", "true"));
        assert!(fixed.status == Status::Finished && relin.status == Status::Finished);
        assert!(
            sse(&relin) < 0.1 * sse(&fixed) && sse(&relin) < 1e-3,
            "{plant}: steady-state error {} (re-linearised) vs {} (fixed)",
            sse(&relin),
            sse(&fixed)
        );
        assert!(relin.metrics.cost < fixed.metrics.cost, "{plant}");
    }
}

#[test]
fn relinearised_pendulum_holds_about_the_target_input_not_the_last_command() {
    // Paper 2's initial state. Linearised about the measured state and the holding input
    // the pendulum stays up; about its transient first commands (−4/−5 N·m, where M(q)⁻¹τ
    // changes A by ~20%) the loop falls — the reason `relin_input` defaults to target.
    let base = RunConfig::new("triple-pendulum", "mpc-linear", "regulate")
        .with("controller.relinearize", "true")
        .with("sim.duration", "5");
    let ok = run(base.clone());
    assert_eq!(ok.status, Status::Finished);
    let th = &ok.trace.state;
    let n = ok.trace.len();
    for j in 0..3 {
        assert!(
            th[j][n - 1].abs() < 0.01,
            "θ{} ends at {}",
            j + 1,
            th[j][n - 1]
        );
    }
    let last = run(base.with("controller.relin_input", "last"));
    assert!(
        matches!(&last.status, Status::Diverged { reason, .. } if reason.contains("fell")),
        "{:?}",
        last.status
    );
}
