//! Solve times of the numerical kernels on paper 2's 6-state pendulum model: DARE (structured
//! doubling), CARE and H∞ Riccati (sign function + Newton), ZOH discretisation; then, at paper
//! 4's MPC size, one stage-wise Riccati sweep against the condensed form's per-step solve
//! with a cached factorisation and its re-factorisation. Prints the median over repeated
//! solves.

use control_playground::plant;
use control_playground::solve::{care, discretize, lq, riccati};
use nalgebra::{DMatrix, DVector};
use web_time::Instant;

fn median_us(mut f: impl FnMut(), reps: usize) -> f64 {
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[reps / 2]
}

fn main() {
    let p = plant::build("triple-pendulum", &[]).unwrap();
    let (x0, u0) = p.operating_point();
    let (a, b) = plant::jacobian(p.as_ref(), &x0, &u0, &[0.0; 3]);
    let q = DMatrix::identity(6, 6) * 10.0;
    let r = DMatrix::identity(2, 2);
    let (ad, bd) = discretize::zoh(&a, &b, 1e-3);
    let mut b1 = DMatrix::zeros(6, 3);
    for i in 0..3 {
        b1[(3 + i, i)] = 0.2;
    }
    println!("kernel (triple pendulum, n = 6, m = 2)      median [µs]");
    println!(
        "ZOH discretisation (expm of 8×8)           {:>10.1}",
        median_us(|| drop(discretize::zoh(&a, &b, 1e-3)), 200)
    );
    println!(
        "DARE, structured doubling (T = 1 ms)       {:>10.1}",
        median_us(|| drop(riccati::dare(&ad, &bd, &q, &r).unwrap()), 200)
    );
    println!(
        "CARE, sign function + Newton–Kleinman      {:>10.1}",
        median_us(|| drop(care::lqr(&a, &b, &q, &r).unwrap()), 200)
    );
    println!(
        "H∞ Riccati at γ = 10                        {:>10.1}",
        median_us(|| drop(care::hinf(&a, &b1, &b, &q, &r, 10.0).unwrap()), 200)
    );

    // Structure: stage-wise Riccati vs the condensed dense form, at paper 4's MPC size
    // (soft joint: n = 5 with its hysteresis state, m = 2, N = 20).
    let sj = plant::build("soft-joint", &[]).unwrap();
    let (xs, us) = sj.operating_point();
    let (asj, bsj) = plant::jacobian(sj.as_ref(), &xs, &us, &vec![0.0; sj.info().nd()]);
    let (ad, bd) = discretize::zoh(&asj, &bsj, 1.0 / 300.0);
    let (n, m, horizon) = (sj.info().nx(), 2, 20);
    let qx = DMatrix::identity(n, n) * 6.5;
    let ru = DMatrix::identity(m, m) * 0.01;
    let stage = lq::Stage {
        a: ad.clone(),
        b: bd.clone(),
        c: DVector::zeros(n),
        q: qx.clone(),
        s: DMatrix::zeros(m, n),
        r: ru.clone(),
        qv: DVector::from_element(n, 0.1),
        rv: DVector::zeros(m),
    };
    let stages = vec![stage; horizon];
    let pn = riccati::dare(&ad, &bd, &qx, &ru).unwrap();
    let x0 = DVector::from_element(n, 0.1);
    let pv = DVector::zeros(n);
    // Condensed Hessian H = ΓᵀQ̄Γ + R̄ (the same problem in the inputs alone).
    let mut gamma = DMatrix::zeros(horizon * n, horizon * m);
    for k in 0..horizon {
        let mut ak = DMatrix::identity(n, n);
        for j in (0..=k).rev() {
            gamma
                .view_mut((k * n, j * m), (n, m))
                .copy_from(&(&ak * &bd));
            ak = &ak * &ad;
        }
    }
    let build_h = || {
        let mut qbar = DMatrix::zeros(horizon * n, horizon * n);
        for k in 0..horizon {
            let w = if k + 1 == horizon { &pn } else { &qx };
            qbar.view_mut((k * n, k * n), (n, n)).copy_from(w);
        }
        gamma.transpose() * qbar * &gamma + DMatrix::identity(horizon * m, horizon * m) * 0.01
    };
    let h = build_h();
    let chol = h.clone().cholesky().unwrap();
    let f = DVector::from_element(horizon * m, 0.3);
    let lin = DMatrix::from_element(horizon * m, n + horizon, 0.01);
    let v = DVector::from_element(n + horizon, 1.0);
    println!();
    println!("structure (soft joint, n = {n}, m = 2, N = 20)  median [µs]");
    println!(
        "Riccati sweep, backward + forward          {:>10.1}",
        median_us(|| drop(lq::solve(&stages, &pn, &pv, &x0).unwrap()), 500)
    );
    println!(
        "condensed: q (gemv) + cached Cholesky solve {:>9.1}",
        median_us(|| drop(chol.solve(&(&f + &lin * &v))), 500)
    );
    println!(
        "condensed: build H + factor (per new model) {:>9.1}",
        median_us(|| drop(build_h().cholesky().unwrap()), 200)
    );
}
