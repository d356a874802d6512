//! Closed-loop tests of the successive-linearisation NMPC ([`crate::control::nmpc_sl`], paper
//! 5): every QP of a constrained run against Clarabel, the prediction with inputs held after
//! the control horizon, the soft fallback, and the refused horizons.

use crate::config::RunConfig;
use crate::control::mpc_linear::QpMethod;
use crate::control::nmpc_sl::NmpcSl;
use crate::solve::discretize::zoh;
use crate::solve::qp::{QpStatus, INF};
use nalgebra::{DMatrix, DVector};

fn nmpc(sim: &crate::sim::Simulation) -> &NmpcSl {
    sim.controller()
        .as_any()
        .and_then(|a| a.downcast_ref::<NmpcSl>())
        .expect("nmpc-sl")
}

/// Every QP of a constrained run — torque limits binding, an increment bound, output
/// bounds — against Clarabel, for both solvers.
#[cfg(not(target_arch = "wasm32"))]
#[test]
fn every_qp_of_a_constrained_run_matches_clarabel() {
    for solver in QpMethod::OPTIONS {
        // At the 1 ms loop this test was sized for (400 control steps).
        let mut sim = RunConfig::new("direct-drive", "nmpc-sl", "multi-step")
            .with("sim.control_period", "0.001")
            .with("controller.solver", solver)
            .with("controller.max_iter", "20000")
            .with("controller.du_max", "60,10")
            .with("controller.q_bounds", "true")
            .with("controller.q_max", "1.02")
            .with("sim.duration", "0.4")
            .build()
            .unwrap();
        let (mut checked, mut active, mut unsolved) = (0, 0, 0);
        while sim.step() {
            let e = nmpc(&sim).export().unwrap();
            let dm = |r: &Vec<Vec<f64>>| DMatrix::from_fn(r.len(), r[0].len(), |i, j| r[i][j]);
            let res = nmpc(&sim).last.as_ref().unwrap().res.clone();
            // For the interior-point oracle, the same QP in better units (and the oracle to
            // 1e-9: the output rows of consecutive stages are nearly parallel, which stalls
            // an interior point short of 1e-12): variables scaled to a unit Hessian diagonal (x = D x̃), rows to unit
            // norm, the objective to O(1) — same feasible set, same optimum.
            let (p, q, a) = (dm(&e.p), DVector::from_vec(e.q.clone()), dm(&e.a));
            let d = DVector::from_fn(p.nrows(), |i, _| 1.0 / p[(i, i)].sqrt());
            let dd = DMatrix::from_diagonal(&d);
            let (p, q, mut a) = (&dd * p * &dd, &dd * q, a * &dd);
            let (mut l, mut u) = (
                DVector::from_vec(e.l.clone()),
                DVector::from_vec(e.u.clone()),
            );
            for i in 0..a.nrows() {
                let nrm = a.row(i).norm();
                if nrm > 0.0 {
                    a.row_mut(i).unscale_mut(nrm);
                    if l[i] > -INF {
                        l[i] /= nrm;
                    }
                    if u[i] < INF {
                        u[i] /= nrm;
                    }
                }
            }
            let c = 1.0 / p.amax().max(q.amax());
            let mut scaled = res.clone();
            scaled.objective *= c;
            scaled.x = res.x.component_div(&d);
            if *solver == "active-set" {
                crate::solve::qp::oracle::assert_agrees_tol(
                    &scaled,
                    &(p * c),
                    &(q * c),
                    &a,
                    &l,
                    &u,
                    1e-9,
                );
            } else if res.status == QpStatus::Solved {
                // ADMM (the option) stops at its 1e-6 tolerance and its polishing rarely
                // succeeds on these near-parallel rows: its optimum is good to ~1e-5.
                let (ok, _, obj) =
                    crate::solve::qp::oracle::solve_tol(&(&p * c), &(&q * c), &a, &l, &u, 1e-9);
                assert!(ok);
                assert!(
                    (scaled.objective - obj).abs() <= 1e-4 * obj.abs().max(1.0),
                    "{} vs {obj}",
                    scaled.objective
                );
            } else {
                // …and now and then it does not converge at all: the step holds its input
                // and says so.
                assert_eq!(res.status, QpStatus::IterationLimit);
                assert!(nmpc(&sim).held);
                unsolved += 1;
            }
            active += res.y.iter().any(|y| y.abs() > 1e-9) as usize;
            checked += 1;
        }
        assert_eq!(checked, 400);
        assert!(
            active > 50,
            "{solver}: constraints active at {active} steps"
        );
        assert!(unsolved <= 4, "{solver}: {unsolved} of 400 QPs unsolved");
    }
}

/// The prediction with N_u < N_p: an independent step-by-step simulation of the discrete
/// linear model, inputs held after the N_u-th move, gives the same outputs as
/// Y_free + G ΔU; and for a few steps it is close to the nonlinear arm itself.
#[test]
fn the_prediction_holds_inputs_after_the_control_horizon() {
    let sim = RunConfig::new("direct-drive", "nmpc-sl", "multi-step")
        .with("controller.np", "12")
        .with("controller.nu", "3")
        .build()
        .unwrap();
    let c = nmpc(&sim);
    let x = [0.3, -0.2, 1.5, -2.0];
    let u0 = [20.0, -5.0];
    let (yfree, g) = c.predict(&x, &u0);
    assert_eq!(g.shape(), (12 * 2, 3 * 2));
    let du = DVector::from_vec(vec![5.0, 1.0, -3.0, 2.0, 4.0, -1.0]);
    let y = &yfree + &g * &du;
    // Independent: linearise, discretise, step.
    let model = c.model.as_ref();
    let (ac, bc) = crate::control::linearization_at(model, &x, &u0, c.p.friction_rate);
    let mut f = vec![0.0; 4];
    model.f(&x, &u0, &[0.0, 0.0], &mut f);
    let mut baug = DMatrix::zeros(4, 3);
    baug.columns_mut(0, 2).copy_from(&bc);
    baug.set_column(2, &DVector::from_vec(f));
    let (a, bd) = zoh(&ac, &baug, c.step);
    let mut dx = DVector::zeros(4);
    let mut dus = DVector::zeros(2);
    let mut xs = x.to_vec();
    let mut nl_err = 0.0f64;
    for j in 0..12 {
        if j < 3 {
            dus += du.rows(2 * j, 2);
        }
        let mut inp = DVector::zeros(3);
        inp.rows_mut(0, 2).copy_from(&dus);
        inp[2] = 1.0;
        dx = &a * &dx + &bd * inp;
        for o in 0..2 {
            let lin = x[o] + dx[o];
            assert!(
                (lin - y[2 * j + o]).abs() < 1e-9,
                "step {j}, output {o}: {lin} vs {}",
                y[2 * j + o]
            );
        }
        // The nonlinear arm under the same held inputs (RK4, 0.5 ms sub-steps).
        let uu = [u0[0] + dus[0], u0[1] + dus[1]];
        for _ in 0..20 {
            let mut k = [[0.0; 4]; 4];
            let mut tmp = xs.clone();
            for s in 0..4 {
                let h = [0.0, 0.5, 0.5, 1.0][s] * 0.0005;
                for i in 0..4 {
                    tmp[i] = xs[i] + if s == 0 { 0.0 } else { h * k[s - 1][i] };
                }
                model.f(&tmp, &uu, &[0.0, 0.0], &mut k[s]);
            }
            for i in 0..4 {
                xs[i] += 0.0005 / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
            }
        }
        if j < 3 {
            nl_err = nl_err
                .max((xs[0] - y[2 * j]).abs())
                .max((xs[1] - y[2 * j + 1]).abs());
        }
    }
    assert!(
        nl_err < 2e-3,
        "Taylor model off the arm by {nl_err} rad within 30 ms"
    );
}

#[test]
fn infeasible_output_bounds_fall_back_to_soft_and_the_trace_says_so() {
    // The arm starts at 0 with q ≤ −0.5 required: no input can satisfy that at once.
    let r = crate::report::run(
        RunConfig::new("direct-drive", "nmpc-sl", "multi-step")
            .with("controller.q_bounds", "true")
            .with("controller.q_max", "-0.5")
            .with("scenario.to", "-1,-1")
            .with("sim.duration", "1"),
    )
    .unwrap();
    let soft = &r.trace.signals[2];
    let first = soft
        .iter()
        .position(|&s| s == 1.0)
        .expect("the fallback was used");
    assert_eq!(first, 0);
    assert!(
        soft.contains(&0.0),
        "once below the bound the hard QP is feasible again"
    );
    assert!(
        r.trace.signals[3].iter().all(|&h| h == 0.0),
        "never held: the soft QP always solved"
    );
    assert!(r.trace.state[0].last().unwrap() < &-0.5);
}

#[test]
fn a_control_horizon_beyond_the_prediction_is_refused() {
    let e = RunConfig::new("direct-drive", "nmpc-sl", "multi-step")
        .with("controller.nu", "30")
        .build()
        .err()
        .unwrap();
    assert_eq!(e.field, "controller.nu");
    let e = RunConfig::new("direct-drive", "nmpc-sl", "multi-step")
        .with("controller.q_min", "1")
        .with("controller.q_max", "0")
        .build()
        .err()
        .unwrap();
    assert_eq!(e.field, "controller.q_max");
}
