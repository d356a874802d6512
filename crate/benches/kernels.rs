//! Solve times of the numerical kernels on paper 2's 6-state pendulum model: DARE (structured
//! doubling), CARE and H∞ Riccati (sign function + Newton), ZOH discretisation. Prints the
//! median over repeated solves.

use control_playground::plant;
use control_playground::solve::{care, discretize, riccati};
use nalgebra::DMatrix;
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
}
