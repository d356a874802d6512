#![cfg(not(target_arch = "wasm32"))]
//! Paper 2: the hybrid H∞ / SMC design and law, the H2 comparator, the `design` command, the
//! four test cases (`paper2-cases`) and PSO over η — each checked against something the code
//! does not already guarantee: residuals recomputed from the printed matrices, an H∞ norm
//! by frequency sweep, closed-loop eigenvalues, the sliding variable's trajectory.

use control_playground::config::RunConfig;
use control_playground::control::h2;
use control_playground::control::hinf_smc::{self, GammaChoice, SmcDesign};
use control_playground::experiments;
use control_playground::report::{run, RunResult};
use control_playground::tune::{evaluate, objective::Objective, Method, TuneRequest, Tuner};
use nalgebra::{Complex, DMatrix};
use serde_json::Value;
use std::process::Command;

fn pendulum_ab() -> (DMatrix<f64>, DMatrix<f64>) {
    let p = control_playground::plant::build("triple-pendulum", &[]).unwrap();
    control_playground::control::design_linearization(p.as_ref(), 0.0)
}

fn smc_design(gamma: GammaChoice) -> SmcDesign {
    let (a, b) = pendulum_ab();
    let q = hinf_smc::uncertainty_bound(6, &[3, 4, 5], 0.2);
    hinf_smc::design(&a, &b, &q, 1.0, 1.0, gamma).unwrap()
}

fn eig(m: &DMatrix<f64>) -> Vec<Complex<f64>> {
    m.complex_eigenvalues().iter().copied().collect()
}

fn cli(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_control-playground"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn mat(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    let (r, c) = (rows.len(), rows.first().map_or(0, |x| x.len()));
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

fn nominal(controller: &str, set: &[(&str, &str)]) -> RunResult {
    let mut c =
        RunConfig::new("triple-pendulum", controller, "regulate").with("sim.duration", "10");
    for (k, v) in set {
        c = c.with(k, v);
    }
    run(c).unwrap()
}

fn signal(r: &RunResult, name: &str) -> Vec<f64> {
    let j = r.to_json();
    let i = j["names"]["signals"]
        .as_array()
        .unwrap()
        .iter()
        .position(|n| n == name)
        .unwrap();
    j["signals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|row| row[i].as_f64().unwrap())
        .collect()
}

#[test]
fn the_transform_and_the_upper_subsystem_are_what_section_4_says() {
    let d = smc_design(GammaChoice::Smallest { margin: 1.1 });
    // N spans the null space of Bᵀ, orthonormally; H = [N B]ᵀ; B̄ = HB = [0; BᵀB].
    assert!((d.n.transpose() * &d.b).norm() < 1e-12);
    assert!((d.n.transpose() * &d.n - DMatrix::identity(4, 4)).norm() < 1e-12);
    assert!((d.b_bar.rows(0, 4)).norm() < 1e-10);
    assert!((d.b_bar.rows(4, 2) - d.b.transpose() * &d.b).norm() < 1e-9);
    // Ā = H A H⁻¹ has A's eigenvalues (a similarity).
    let mut ea: Vec<f64> = eig(&d.a).iter().map(|e| e.re).collect();
    let mut eb: Vec<f64> = eig(&d.a_bar).iter().map(|e| e.re).collect();
    ea.sort_by(f64::total_cmp);
    eb.sort_by(f64::total_cmp);
    for (x, y) in ea.iter().zip(&eb) {
        assert!((x - y).abs() < 1e-8, "{ea:?} vs {eb:?}");
    }
    // The bound has rank 1, so the LFT is 4×1 / 1×4 / 1×2 and D̃ᵀD̃ is singular: the remedy
    // is what makes O22 invertible.
    assert_eq!(d.lft_b.shape(), (4, 1));
    assert_eq!(d.lft_c.shape(), (1, 4));
    assert_eq!(d.lft_d.shape(), (1, 2));
    let dd = d.lft_d.transpose() * &d.lft_d;
    assert!(dd.determinant().abs() < 1e-12 * dd.norm().powi(2));
    // B̃ [C̃ D̃] reproduces the upper rows of H Q H⁻¹.
    let h_inv = d.h.clone().try_inverse().unwrap();
    let qbar = &d.h * &d.q * &h_inv;
    let mut cd = DMatrix::zeros(1, 6);
    cd.view_mut((0, 0), (1, 4)).copy_from(&d.lft_c);
    cd.view_mut((0, 4), (1, 2)).copy_from(&d.lft_d);
    assert!((&d.lft_b * cd - qbar.rows(0, 4)).norm() < 1e-10 * qbar.norm());
}

/// H∞ norm of the closed upper subsystem from d to the regularised z, by a frequency sweep.
fn hinf_norm_by_sweep(d: &SmcDesign, eps_abs: f64) -> f64 {
    let a11 = d.a_bar.view((0, 0), (4, 4)).into_owned();
    let a12 = d.a_bar.view((0, 4), (4, 2)).into_owned();
    let acl = &a11 - &a12 * &d.k;
    // z = [C̃ q1 + D̃ q2; √ε q1; √ρ q2] with q2 = −K q1 (the O's are zᵀz's blocks).
    let rho_abs = d.rho_abs;
    let mut z = DMatrix::zeros(1 + 4 + 2, 4);
    z.view_mut((0, 0), (1, 4))
        .copy_from(&(&d.lft_c - &d.lft_d * &d.k));
    z.view_mut((1, 0), (4, 4))
        .copy_from(&(DMatrix::identity(4, 4) * eps_abs.sqrt()));
    z.view_mut((5, 0), (2, 4))
        .copy_from(&(-&d.k * rho_abs.sqrt()));
    let zc = z.map(|v| Complex::new(v, 0.0));
    let bc = d.lft_b.map(|v| Complex::new(v, 0.0));
    let mut worst: f64 = 0.0;
    for i in 0..4000 {
        let w = 10f64.powf(-3.0 + 7.0 * i as f64 / 3999.0);
        let m = DMatrix::from_fn(4, 4, |r, c| {
            Complex::new(if r == c { 0.0 } else { 0.0 }, if r == c { w } else { 0.0 })
                - Complex::new(acl[(r, c)], 0.0)
        });
        let x = m.lu().solve(&bc).unwrap();
        let g = &zc * x;
        worst = worst.max(g.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt());
    }
    worst
}

#[test]
fn the_riccati_solution_meets_the_hinf_bound_and_the_smallest_gamma_is_tight() {
    let d = smc_design(GammaChoice::Smallest { margin: 1.1 });
    let gmin = d.gamma_min.unwrap();
    // Residual of eq. (33) relative to its terms.
    assert!(d.residual < 1e-8 * d.p.norm().max(1.0), "{}", d.residual);
    // The sliding dynamics are stable …
    assert!(d.sliding_eigenvalues.iter().all(|(re, _)| *re < 0.0));
    // … and the closed loop from the uncertainty input to z has H∞ norm below γ
    // (independent: a frequency sweep, not the Riccati equation). ε‖C̃‖² was added to O11.
    let eps_abs = d.lft_c.norm_squared();
    let n = hinf_norm_by_sweep(&d, eps_abs);
    assert!(n < d.gamma, "‖T_zd‖∞ ≈ {n} ≥ γ = {}", d.gamma);
    // No stabilising feedback does better than γ*, and the sweep can only underestimate the
    // norm: a sweep at or above γ* says the bisection did not overestimate it (1.019 against
    // γ* = 0.931 and γ = 1.1 γ* = 1.024: the design at γ nearly reaches its bound).
    assert!(
        n >= gmin && n > 0.98 * d.gamma,
        "‖T_zd‖∞ ≈ {n}, γ* = {gmin}, γ = {}",
        d.gamma
    );
    // Below γ* the design is refused, naming the field; just above it works.
    let (a, b) = pendulum_ab();
    let q = hinf_smc::uncertainty_bound(6, &[3, 4, 5], 0.2);
    let e = hinf_smc::design(&a, &b, &q, 1.0, 1.0, GammaChoice::Given(0.98 * gmin)).unwrap_err();
    assert_eq!(e.field, "controller.gamma");
    assert!(e.message.contains("smallest feasible"), "{}", e.message);
    assert!(hinf_smc::design(&a, &b, &q, 1.0, 1.0, GammaChoice::Given(1.01 * gmin)).is_ok());
}

#[test]
fn equivalent_control_plus_a_linear_reaching_law_places_the_sliding_poles() {
    // On the linear model, u = −(GB)⁻¹(GA x + L s) gives ṡ = −L s, so the closed loop's
    // eigenvalues are those of the sliding dynamics Ā11 − Ā12K and −L: an independent check
    // that G = [K I]H, K and the equivalent control belong together.
    let d = smc_design(GammaChoice::Smallest { margin: 1.1 });
    let l = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![7.0, 13.0]));
    let gb_inv = (&d.g * &d.b).try_inverse().unwrap();
    let acl = &d.a - &d.b * &gb_inv * (&d.g * &d.a + &l * &d.g);
    let mut got: Vec<(f64, f64)> = eig(&acl).iter().map(|e| (e.re, e.im.abs())).collect();
    let mut want: Vec<(f64, f64)> = d
        .sliding_eigenvalues
        .iter()
        .map(|&(r, i)| (r, i.abs()))
        .chain([(-7.0, 0.0), (-13.0, 0.0)])
        .collect();
    got.sort_by(|a, b| a.0.total_cmp(&b.0));
    want.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (g, w) in got.iter().zip(&want) {
        assert!(
            (g.0 - w.0).abs() < 1e-6 * w.0.abs().max(1.0),
            "{got:?} vs {want:?}"
        );
    }
}

#[test]
fn rho_trades_manifold_speed_for_gain() {
    // The remedy's effect on K (module docs): a cheaper q2 (smaller ρ) gives a steeper
    // manifold and faster sliding dynamics. Slowest sliding mode and ‖K‖ at ρ = 10, 1, 0.1:
    let (a, b) = pendulum_ab();
    let q = hinf_smc::uncertainty_bound(6, &[3, 4, 5], 0.2);
    let at = |rho: f64| {
        let d =
            hinf_smc::design(&a, &b, &q, 1.0, rho, GammaChoice::Smallest { margin: 1.1 }).unwrap();
        let slowest = d
            .sliding_eigenvalues
            .iter()
            .map(|e| e.0)
            .fold(f64::NEG_INFINITY, f64::max);
        (slowest, d.k.norm())
    };
    let (s10, k10) = at(10.0);
    let (s1, k1) = at(1.0);
    let (s01, k01) = at(0.1);
    assert!(s01 < s1 && s1 < s10, "{s01} {s1} {s10}");
    assert!(k01 > k1 && k1 > k10 * 0.99, "{k01} {k1} {k10}");
    // Without the state weight ε the design fails as printed: the two integrator modes of
    // Ā11 (angle directions driven only by q2) are not both seen by the rank-1 C̃, so
    // eq. (33)'s Hamiltonian has an eigenvalue at 0 for every γ.
    let e = hinf_smc::design(&a, &b, &q, 1e-9, 1.0, GammaChoice::Smallest { margin: 1.1 });
    let a11 = hinf_smc::design(&a, &b, &q, 1.0, 1.0, GammaChoice::Smallest { margin: 1.1 })
        .unwrap()
        .a_bar
        .view((0, 0), (4, 4))
        .into_owned();
    let zeros = eig(&a11).iter().filter(|e| e.norm() < 1e-9).count();
    assert_eq!(zeros, 2);
    // At ε = 1e-9 relative (numerically "as printed") no γ is feasible, and the error says
    // so, naming the field.
    let e = e.err().expect("ε = 1e-9 must not design");
    assert_eq!(e.field, "controller.gamma");
    assert!(e.message.contains("no feasible γ"), "{}", e.message);
}

#[test]
fn a_rank_deficient_b_is_a_design_error_naming_the_controller() {
    let (a, b) = pendulum_ab();
    let mut b2 = b.clone();
    let c0 = b.column(0).into_owned();
    b2.set_column(1, &(c0 * 2.0));
    let q = hinf_smc::uncertainty_bound(6, &[3, 4, 5], 0.2);
    let e =
        hinf_smc::design(&a, &b2, &q, 1.0, 1.0, GammaChoice::Smallest { margin: 1.1 }).unwrap_err();
    assert_eq!(e.field, "controller");
    assert!(e.message.contains("G·B"), "{}", e.message);
}

#[test]
fn the_switching_term_drives_s_toward_zero() {
    // At any state, the law's ṡ on the nominal linear model is −(ρ + η)∘sgn(s): each s_i
    // moves toward 0 at least at η_i. Checked through the controller itself (its command
    // at a measured state), so a flipped sign in u_d fails.
    let cfg = RunConfig::new("triple-pendulum", "hinf-smc", "regulate");
    let sim = cfg.build().unwrap();
    let d: Value = sim
        .controller()
        .designer()
        .and_then(|d| d.design())
        .unwrap();
    let (a, b, g) = (mat(&d["A"]), mat(&d["B"]), mat(&d["G"]));
    let eta = [168.4755, 1017.3];
    for x in [
        [0.01, -0.02, 0.03, 0.1, 0.0, -0.2],
        [-0.05, 0.04, 0.0, -0.3, 0.2, 0.1],
        [0.0, 0.0, 0.02, 0.0, 0.0, 0.0],
    ] {
        let mut sim = RunConfig::new("triple-pendulum", "hinf-smc", "regulate")
            .with("scenario.initial", &format!("{},{},{}", x[0], x[1], x[2]))
            .build()
            .unwrap();
        // Velocities cannot be set by the scenario: check the first step (x rates = 0) and
        // the algebra at x with the controller's own gains.
        sim.step();
        let u0 = control_playground::sim::trace::Trace::row(&sim.trace().input, 0);
        let x0 = nalgebra::DVector::from_vec(vec![x[0], x[1], x[2], 0.0, 0.0, 0.0]);
        let s = &g * &x0;
        let sdot = &g * (&a * &x0 + &b * nalgebra::DVector::from_vec(u0.clone()));
        for i in 0..2 {
            assert!(s[i] * sdot[i] < 0.0, "s {s} ṡ {sdot}");
            assert!(
                sdot[i].abs() >= eta[i] * 0.999,
                "|ṡ_{i}| = {} < η",
                sdot[i].abs()
            );
        }
    }
}

#[test]
fn the_sliding_variable_enters_a_boundary_layer_and_stays() {
    let r = nominal("hinf-smc", &[]);
    assert!(r.status_json()["finished"] == true);
    let t: Vec<f64> = r.to_json()["t"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let ts = 1e-3;
    for (i, (name, eta)) in [("s1", 168.4755), ("s2", 1017.3)].iter().enumerate() {
        let s = signal(&r, name);
        // The sampled sign law moves s by about (ρ + η)·T per step: the layer is a few η·T.
        let band = 2.0 * eta * ts;
        assert!(s[0].abs() > 50.0 * band, "s{} starts at {}", i + 1, s[0]);
        let reach = (0..s.len())
            .find(|&k| s[k..].iter().all(|v| v.abs() <= band))
            .map(|k| t[k])
            .unwrap_or(f64::INFINITY);
        // Reached in finite time (under a second) and never left.
        assert!(reach < 1.0, "{name} reaches |s| ≤ {band} at {reach}");
    }
    // The angles settle: the last second within 0.05° of the upright.
    let x = r.to_json()["state"].clone();
    let rows = x.as_array().unwrap();
    for row in &rows[rows.len() - 1000..] {
        for j in 0..3 {
            assert!(row[j].as_f64().unwrap().abs() < 0.05f64.to_radians());
        }
    }
}

#[test]
fn a_boundary_layer_bounds_the_chattering_frequency() {
    // Reversals of the command per second over the last 5 s: the sign law flips every
    // control period (1 kHz); sat(s/φ) with φ = 2 (η22 T/φ ≈ 0.5, inside the sampled layer's
    // stability limit 2) does not flip at all once inside.
    let reversals = |r: &RunResult| {
        let j = r.to_json();
        let u = j["input"].as_array().unwrap();
        let n = u.len();
        let mut c = 0;
        for k in n - 5000..n {
            let d1 = u[k][1].as_f64().unwrap() - u[k - 1][1].as_f64().unwrap();
            let d0 = u[k - 1][1].as_f64().unwrap() - u[k - 2][1].as_f64().unwrap();
            if d1 * d0 < 0.0 {
                c += 1;
            }
        }
        c as f64 / 5.0
    };
    let sign = reversals(&nominal("hinf-smc", &[]));
    let sat = reversals(&nominal(
        "hinf-smc",
        &[("controller.switching", "sat"), ("controller.phi", "2")],
    ));
    assert!(sign > 400.0, "sign: {sign} /s");
    assert!(sat < 20.0, "sat: {sat} /s");
}

#[test]
fn the_h2_weights_realise_the_printed_filters() {
    // C (jωI − A)⁻¹ B + D against k (a2 s² + a1 s + a0)/(b2 s² + b1 s + b0) at s = jω.
    for w in [
        vec![10.0, 51.123, 94.763, 10.0, 10.0, 100.0, 10.0],
        vec![39.14, 17.412, 10.0, 10.0, 53.782, 55.429, 14.368],
        vec![10.0, 53.8, 100.0, 100.0, 100.0, 100.0, 73.998],
    ] {
        let f = h2::filter("controller.ws1", &w).unwrap();
        for om in [0.0, 0.1, 1.0, 7.0, 100.0] {
            let s = Complex::new(0.0, om);
            let tf = Complex::new(w[0], 0.0) * (s * s * w[1] + s * w[2] + w[3])
                / (s * s * w[4] + s * w[5] + w[6]);
            let m = DMatrix::from_fn(2, 2, |r, c| {
                (if r == c { s } else { Complex::new(0.0, 0.0) }) - Complex::new(f.a[(r, c)], 0.0)
            });
            let x = m.lu().solve(&f.b.map(|v| Complex::new(v, 0.0))).unwrap();
            let ss = (f.c.map(|v| Complex::new(v, 0.0)) * x)[(0, 0)] + f.d;
            assert!((ss - tf).norm() < 1e-10 * tf.norm(), "ω {om}: {ss} vs {tf}");
        }
    }
    // An unstable weight is refused, naming its field.
    let e = h2::filter("controller.ws2", &[1.0, 1.0, 1.0, 1.0, 1.0, -1.0, 1.0]).unwrap_err();
    assert_eq!(e.field, "controller.ws2");
    let (code, _, err) = cli(&[
        "design",
        "--plant",
        "triple-pendulum",
        "--controller",
        "h2",
        "--set",
        "controller.ws3=10,1,1,1,0,1,1",
    ]);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: controller.ws3:"), "{err}");
}

#[test]
fn design_prints_all_three_designs_and_they_check_out() {
    // hinf-smc: recompute eq. (33)'s residual from the printed matrices.
    let (code, out, err) = cli(&[
        "design",
        "--plant",
        "triple-pendulum",
        "--controller",
        "hinf-smc",
    ]);
    assert_eq!(code, 0, "{err}");
    let d: Value = serde_json::from_str(&out).unwrap();
    for k in [
        "A", "B", "Q", "N", "H", "A_bar", "B_bar", "lft", "O11", "O12", "O22", "gamma", "P", "K",
        "G", "eta",
    ] {
        assert!(!d[k].is_null(), "hinf-smc design lacks {k}");
    }
    let (a_bar, o11, o12, o22, p, k) = (
        mat(&d["A_bar"]),
        mat(&d["O11"]),
        mat(&d["O12"]),
        mat(&d["O22"]),
        mat(&d["P"]),
        mat(&d["K"]),
    );
    let bt = mat(&d["lft"]["B"]);
    let gamma = d["gamma"].as_f64().unwrap();
    let a11 = a_bar.view((0, 0), (4, 4)).into_owned();
    let a12 = a_bar.view((0, 4), (4, 2)).into_owned();
    let o22i = o22.clone().try_inverse().unwrap();
    let ar = &a11 - &a12 * &o22i * o12.transpose();
    let res = &p * &ar + ar.transpose() * &p
        - &p * (&a12 * &o22i * a12.transpose() - &bt * bt.transpose() / (gamma * gamma)) * &p
        + &o11
        - &o12 * &o22i * o12.transpose();
    assert!(
        res.norm() < 1e-7 * p.norm(),
        "eq. (33) residual {}",
        res.norm()
    );
    assert!((&k - &o22i * (a12.transpose() * &p + o12.transpose())).norm() < 1e-8 * k.norm());
    let g = mat(&d["G"]);
    let b = mat(&d["B"]);
    assert!(
        (&g * &b).determinant().abs() > 1.0,
        "G·B must be invertible"
    );
    // P ⪰ 0.
    assert!(p
        .clone()
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .all(|&e| e > -1e-9 * p.norm()));

    // h2: the generalised plant and X; the CARE residual and a stable closed loop.
    let (code, out, err) = cli(&["design", "--plant", "triple-pendulum", "--controller", "h2"]);
    assert_eq!(code, 0, "{err}");
    let d: Value = serde_json::from_str(&out).unwrap();
    for k in ["A", "B1", "B2", "C1", "D11", "D12", "C2", "D21", "D22", "K"] {
        assert!(!d[k].is_null(), "h2 design lacks {k}");
    }
    let (a, b2, c1, d12, x, k) = (
        mat(&d["A"]),
        mat(&d["B2"]),
        mat(&d["C1"]),
        mat(&d["D12"]),
        mat(&d["riccati"]["X"]),
        mat(&d["K"]),
    );
    assert_eq!(a.shape(), (12, 12));
    let r = d12.transpose() * &d12;
    let ri = r.clone().try_inverse().unwrap();
    let res =
        a.transpose() * &x + &x * &a - &x * &b2 * &ri * b2.transpose() * &x + c1.transpose() * &c1;
    assert!(
        res.norm() < 1e-7 * x.norm(),
        "H2 CARE residual {}",
        res.norm()
    );
    assert!((&k - &ri * b2.transpose() * &x).norm() < 1e-9 * k.norm());
    assert!(eig(&(&a - &b2 * &k)).iter().all(|e| e.re < 0.0));
    let b1 = mat(&d["B1"]);
    let norm = (b1.transpose() * &x * &b1).trace().sqrt();
    assert!((norm - d["h2_norm"].as_f64().unwrap()).abs() < 1e-9 * norm);

    // lqr: the DARE residual and a Schur-stable closed loop.
    let (code, out, err) = cli(&[
        "design",
        "--plant",
        "triple-pendulum",
        "--controller",
        "lqr",
    ]);
    assert_eq!(code, 0, "{err}");
    let d: Value = serde_json::from_str(&out).unwrap();
    let (a, b, q, r, k, p) = (
        mat(&d["A"]),
        mat(&d["B"]),
        mat(&d["Q"]),
        mat(&d["R"]),
        mat(&d["K"]),
        mat(&d["P"]),
    );
    let s = &r + b.transpose() * &p * &b;
    let res = a.transpose() * &p * &a
        - &p
        - a.transpose() * &p * &b * s.clone().try_inverse().unwrap() * b.transpose() * &p * &a
        + &q;
    assert!(res.norm() < 1e-7 * p.norm(), "DARE residual {}", res.norm());
    assert!(eig(&(&a - &b * &k)).iter().all(|e| e.norm() < 1.0));

    // Errors: a controller without a design, an infeasible γ — one line naming the field.
    let (code, _, err) = cli(&[
        "design",
        "--plant",
        "triple-pendulum",
        "--controller",
        "pid",
    ]);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: controller:"), "{err}");
    let (code, _, err) = cli(&[
        "design",
        "--plant",
        "triple-pendulum",
        "--controller",
        "hinf-smc",
        "--set",
        "controller.gamma=0.1",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.starts_with("error: controller.gamma:") && err.lines().count() == 1,
        "{err}"
    );
}

fn cases() -> Value {
    experiments::run_serial(experiments::find("paper2-cases").unwrap(), &[]).unwrap()
}

#[test]
fn the_four_cases_claims_on_our_pendulum() {
    let rep = cases();
    let row = |label: &str| {
        rep["variants"]
            .as_array()
            .unwrap()
            .iter()
            .find(|v| v["label"] == label)
            .unwrap_or_else(|| panic!("no variant {label}"))
            .clone()
    };
    let val = |label: &str, k: &str| row(label)["values"][k].as_f64().unwrap();
    let suffixes = ["", ", varied", ", disturbed", ", noisy"];
    for s in suffixes {
        let smc = format!("H∞/SMC{s}");
        // Holds: H∞/SMC stabilises every case (runs to the end, angles back near the
        // upright: a mean error of a fraction of the initial 2° tilt).
        assert_eq!(row(&smc)["status"]["finished"], true, "{smc}");
        assert!(
            val(&smc, "mean_err") < 1.0,
            "{smc}: {}",
            val(&smc, "mean_err")
        );
        // Does not hold at H2's calibrated control weight (w_u fitted to the paper's index
        // 6.102, paper2-calibrate): the dearer input makes H2's start-up torques the smaller,
        // on both motors, in every case.
        let h2 = format!("H2{s}");
        for k in ["startup1", "startup2"] {
            assert!(
                val(&smc, k) > val(&h2, k),
                "{smc} {k}: {} vs {}",
                val(&smc, k),
                val(&h2, k)
            );
        }
    }
    // It held at the weight used before the calibration, w_u = 1: the unstated weight, not
    // the SMC, decides the comparison (paper2-calibrate's first variant is that H2).
    let cal = experiments::run_serial(experiments::find("paper2-calibrate").unwrap(), &[]).unwrap();
    let before = &cal["variants"][0]["values"];
    assert_eq!(cal["variants"][0]["label"], "H2, w_u = 1 (before)");
    for (k, c) in [("startup1", "startup_tm1"), ("startup2", "startup_tm2")] {
        let h2_before = before[c].as_f64().unwrap();
        assert!(
            val("H∞/SMC", k) < h2_before,
            "{k}: SMC {} vs H2 at w_u = 1 {h2_before}",
            val("H∞/SMC", k)
        );
    }
    // Does not hold on our model: under parameter variation LQR does not degrade — its
    // mean error moves by under 5 % while H∞/SMC's grows more. The +10 % inertias and
    // +15 % damping change A's rate rows by far more than the bound Q = 0.2 the SMC was
    // designed for (next test), and the LQR's own margins absorb a change of that size.
    let lqr_change = val("LQR, varied", "mean_err") / val("LQR", "mean_err") - 1.0;
    let smc_change = val("H∞/SMC, varied", "mean_err") / val("H∞/SMC", "mean_err") - 1.0;
    assert!(lqr_change.abs() < 0.05, "LQR changes by {lqr_change}");
    assert!(
        smc_change > lqr_change,
        "SMC {smc_change} vs LQR {lqr_change}"
    );
}

#[test]
fn the_parameter_variation_exceeds_the_papers_uncertainty_bound() {
    // Why the SMC's robustness guarantee does not cover section 5.2's case: the change of A.
    let nom = control_playground::plant::build("triple-pendulum", &[]).unwrap();
    let o: Vec<(String, String)> = [
        ("i1", "0.7194"),
        ("i2", "0.1287"),
        ("i3", "0.5885"),
        ("c1", "0.07521"),
        ("c2", "0.02668"),
        ("c3", "0.01012"),
        ("cm1", "0.0025185"),
        ("cm2", "0.00082455"),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    let var = control_playground::plant::build("triple-pendulum", &o).unwrap();
    let (a0, _) = control_playground::control::design_linearization(nom.as_ref(), 0.0);
    let (a1, _) = control_playground::control::design_linearization(var.as_ref(), 0.0);
    let da = (&a1 - &a0).rows(3, 3).abs().max();
    assert!(da > 5.0 * 0.2, "max |ΔA| on the rate rows = {da}");
}

#[test]
fn pso_finds_no_worse_than_the_papers_eta() {
    // A short swarm (the experiment's full 10 × 100 runs in `cargo xtask bench`).
    let base = RunConfig::new("triple-pendulum", "hinf-smc", "regulate").with("sim.duration", "10");
    let mut t = Tuner::new(TuneRequest {
        config: base.clone(),
        method: Method::Pso,
        params: vec![
            "controller.eta[0]=100:2000".into(),
            "controller.eta[1]=100:2000".into(),
        ],
        objective: "paper2-eq49".into(),
        iterations: Some(4),
        agents: Some(5),
        initial_step: None,
        seed: 1,
    })
    .unwrap();
    let obj = t.objective().clone();
    t.run_with(|c| c.iter().map(|c| evaluate(c, &obj)).collect());
    let (_, best) = t.best();
    let paper = evaluate(
        &base.with("controller.eta", "168.4755,1017.3"),
        &Objective::parse("paper2-eq49").unwrap(),
    );
    assert!(paper.penalty.is_none());
    assert!(best <= paper.cost, "PSO {best} vs paper's η {}", paper.cost);
}

#[test]
fn the_pso_experiment_applies_its_optimum_to_the_tuned_variant_only() {
    let exp = experiments::find("paper2-pso").unwrap();
    let reqs = experiments::tune_requests(exp, &[]).unwrap();
    assert_eq!(reqs.len(), 1);
    let req = &reqs[0];
    assert_eq!(req.params.len(), 2);
    assert_eq!(req.iterations, Some(100));
    assert_eq!(req.agents, Some(10));
    let tuned = vec![("controller.eta".to_string(), "111,222".to_string())];
    let jobs = experiments::jobs_tuned(exp, &[], &[tuned]).unwrap();
    let eta = |i: usize| {
        jobs[i]
            .config
            .resolve()
            .unwrap()
            .controller
            .iter()
            .rev()
            .find(|(k, _)| k == "eta")
            .map(|(_, v)| v.clone())
    };
    assert_eq!(eta(1).as_deref(), Some("111,222"));
    assert_ne!(eta(0).as_deref(), Some("111,222"));
}

#[test]
fn the_pso_optimum_and_the_papers_eta_both_hold_the_pendulum_up() {
    // From paper 2's initial state, at the paper's η and at the corner our PSO finds.
    for eta in ["168.4755,1017.3", "100,100"] {
        let r = nominal("hinf-smc", &[("controller.eta", eta)]);
        assert_eq!(r.status_json()["finished"], true, "η = {eta}");
        let j = r.to_json();
        let last = j["state"].as_array().unwrap().last().unwrap().clone();
        for k in 0..3 {
            assert!(
                last[k].as_f64().unwrap().abs() < 0.05f64.to_radians(),
                "η = {eta}: {last}"
            );
        }
    }
}

#[test]
fn the_h2_weights_are_21_tunable_dimensions() {
    // Paper 2 tuned W_s's 21 numbers in [10, 100] by PSO: the tuner accepts every element.
    let base = RunConfig::new("triple-pendulum", "h2", "regulate").with("sim.duration", "2");
    let params: Vec<String> = (1..=3)
        .flat_map(|f| (0..7).map(move |i| format!("controller.ws{f}[{i}]=10:100")))
        .collect();
    let mut t = Tuner::new(TuneRequest {
        config: base,
        method: Method::Pso,
        params,
        objective: "paper2-eq49".into(),
        iterations: Some(1),
        agents: Some(3),
        initial_step: None,
        seed: 2,
    })
    .unwrap();
    let obj = t.objective().clone();
    let cands = t.ask().unwrap();
    // What each agent's run is built with (the resolved W_s, not the tuner's own record):
    // every element inside [10, 100], and none left at its default by all three agents.
    let ws: Vec<Vec<f64>> = cands
        .iter()
        .map(|c| {
            let r =
                control_playground::report::run(c.clone().with("sim.duration", "0.01")).unwrap();
            (1..=3)
                .flat_map(|f| {
                    r.params["controller"][format!("ws{f}")]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|v| v.as_f64().unwrap())
                        .collect::<Vec<_>>()
                })
                .collect()
        })
        .collect();
    let default = RunConfig::new("triple-pendulum", "h2", "regulate").with("sim.duration", "0.01");
    let d = control_playground::report::run(default).unwrap().params["controller"].clone();
    let dflt: Vec<f64> = (1..=3)
        .flat_map(|f| {
            d[format!("ws{f}")]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(dflt.len(), 21);
    for i in 0..21 {
        assert!(
            ws.iter().all(|w| (10.0..=100.0).contains(&w[i])),
            "element {i}: {ws:?}"
        );
        assert!(
            ws.iter().any(|w| w[i] != dflt[i]),
            "element {i} never drawn: {ws:?}"
        );
    }
    let evals: Vec<_> = cands.iter().map(|c| evaluate(c, &obj)).collect();
    // Every W_s in [10, 100]⁷ is a stable weight with a solvable H2 design: no candidate is
    // refused as invalid (one may still let the pendulum fall, a diverged run's penalty).
    for e in &evals {
        assert!(
            !e.penalty.as_deref().unwrap_or("").starts_with("invalid"),
            "{e:?}"
        );
    }
    assert!(evals.iter().any(|e| e.penalty.is_none()), "{evals:?}");
    t.tell(&evals);
}
