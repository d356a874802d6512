//! Finite-horizon linear–quadratic problems by the stage-wise Riccati recursion.
//!
//! minimise Σ_{k<N} ½xᵀQ_k x + xᵀS_kᵀu + ½uᵀR_k u + q_kᵀx + r_kᵀu + ½x_NᵀP_N x_N + p_Nᵀx_N
//! subject to x_{k+1} = A_k x_k + B_k u_k + c_k, x_0 given.
//!
//! The backward sweep (Bellman's recursion for a quadratic value function V_k = ½xᵀP_k x +
//! p_kᵀx) gives the affine policy u_k = K_k x_k + k_k, the forward sweep the trajectory:
//! O(N (n + m)³) with no matrix larger than n × n. This is the structured alternative to the
//! condensed dense QP of [`super::qp::active_set`]: it is what an iLQG backward pass (paper 1)
//! runs, and what a stage-wise MPC solver would run per iteration; the `kernels` benchmark
//! prints one sweep against a solve with the condensed Hessian's cached factorisation, which
//! is why the linear MPC condenses (its matrices are fixed, so the factorisation is reused).

use nalgebra::{DMatrix, DVector};

/// One stage: dynamics and cost (S is the m × n cross weight of uᵀS x).
#[derive(Clone, Debug)]
pub struct Stage {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DVector<f64>,
    pub q: DMatrix<f64>,
    pub s: DMatrix<f64>,
    pub r: DMatrix<f64>,
    pub qv: DVector<f64>,
    pub rv: DVector<f64>,
}

/// The optimal policy and trajectory.
#[derive(Clone, Debug)]
pub struct LqSolution {
    /// Feedback gains K_k (m × n) and feedforward terms k_k.
    pub gains: Vec<DMatrix<f64>>,
    pub feedforward: Vec<DVector<f64>>,
    pub x: Vec<DVector<f64>>,
    pub u: Vec<DVector<f64>>,
    /// Optimal cost from x_0.
    pub cost: f64,
}

/// Solve the LQ problem; `Err` names the stage whose R + BᵀPB is not positive definite.
pub fn solve(
    stages: &[Stage],
    p_n: &DMatrix<f64>,
    p_vec_n: &DVector<f64>,
    x0: &DVector<f64>,
) -> Result<LqSolution, String> {
    let nstage = stages.len();
    let mut p = p_n.clone();
    let mut pv = p_vec_n.clone();
    // Constant part of the value function, for the optimal cost.
    let mut v0 = 0.0;
    let mut gains = vec![DMatrix::zeros(0, 0); nstage];
    let mut ff = vec![DVector::zeros(0); nstage];
    for k in (0..nstage).rev() {
        let st = &stages[k];
        // Value at the next stage seen from this one: P(Ax + Bu + c) + p.
        let pa = &p * &st.a;
        let pb = &p * &st.b;
        let g = &p * &st.c + &pv;
        let quu = &st.r + st.b.transpose() * &pb;
        let qux = &st.s + st.b.transpose() * &pa;
        let qxx = &st.q + st.a.transpose() * &pa;
        let qu = &st.rv + st.b.transpose() * &g;
        let qx = &st.qv + st.a.transpose() * &g;
        let chol = nalgebra::Cholesky::new(quu)
            .ok_or_else(|| format!("stage {k}: R + BᵀPB is not positive definite"))?;
        let kk = -chol.solve(&qux);
        let kf = -chol.solve(&qu);
        v0 += 0.5 * st.c.dot(&(&p * &st.c)) + pv.dot(&st.c) + 0.5 * qu.dot(&kf);
        p = &qxx + qux.transpose() * &kk;
        p = (&p + p.transpose()) * 0.5;
        pv = &qx + qux.transpose() * &kf;
        gains[k] = kk;
        ff[k] = kf;
    }
    let cost = 0.5 * x0.dot(&(&p * x0)) + pv.dot(x0) + v0;
    let mut x = Vec::with_capacity(nstage + 1);
    let mut u = Vec::with_capacity(nstage);
    x.push(x0.clone());
    for k in 0..nstage {
        let uk = &gains[k] * &x[k] + &ff[k];
        let st = &stages[k];
        x.push(&st.a * &x[k] + &st.b * &uk + &st.c);
        u.push(uk);
    }
    Ok(LqSolution {
        gains,
        feedforward: ff,
        x,
        u,
        cost,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;

    fn rand_mat(rng: &mut ChaCha12Rng, r: usize, c: usize, s: f64) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| rng.random_range(-s..s))
    }

    fn spd(rng: &mut ChaCha12Rng, n: usize, floor: f64) -> DMatrix<f64> {
        let g = rand_mat(rng, n, n, 1.0);
        &g * g.transpose() + DMatrix::identity(n, n) * floor
    }

    /// The same problem condensed (u only) and solved densely: the reference.
    fn condensed(
        stages: &[Stage],
        pn: &DMatrix<f64>,
        pvn: &DVector<f64>,
        x0: &DVector<f64>,
    ) -> (Vec<DVector<f64>>, f64) {
        let (n, m, ns) = (x0.len(), stages[0].b.ncols(), stages.len());
        // x_k = X0_k + Σ_j G_kj u_j, built stage by stage.
        let mut xs = vec![(x0.clone(), DMatrix::zeros(n, ns * m))];
        for k in 0..ns {
            let st = &stages[k];
            let (x, g) = &xs[k];
            let mut g2 = &st.a * g;
            g2.columns_mut(k * m, m).copy_from(&st.b);
            xs.push((&st.a * x + &st.c, g2));
        }
        let mut h = DMatrix::zeros(ns * m, ns * m);
        let mut f = DVector::zeros(ns * m);
        let mut c0 = 0.0;
        for k in 0..=ns {
            let (x, g) = &xs[k];
            let (qq, qv) = if k < ns {
                (&stages[k].q, &stages[k].qv)
            } else {
                (pn, pvn)
            };
            h += g.transpose() * qq * g;
            f += g.transpose() * (qq * x + qv);
            c0 += 0.5 * x.dot(&(qq * x)) + qv.dot(x);
            if k < ns {
                let st = &stages[k];
                // u_kᵀ S x_k + ½ u_kᵀ R u_k + r_kᵀ u_k, with x_k = x + G u.
                let mut e = DMatrix::zeros(m, ns * m);
                e.columns_mut(k * m, m).copy_from(&DMatrix::identity(m, m));
                let sg = &st.s * g;
                h += e.transpose() * &sg + sg.transpose() * &e + e.transpose() * &st.r * &e;
                f += e.transpose() * (&st.s * x + &st.rv);
            }
        }
        let uu = h.clone().cholesky().unwrap().solve(&-&f);
        let cost = 0.5 * uu.dot(&(&h * &uu)) + f.dot(&uu) + c0;
        (
            (0..ns).map(|k| uu.rows(k * m, m).into_owned()).collect(),
            cost,
        )
    }

    #[test]
    fn matches_the_condensed_solution_on_random_time_varying_problems() {
        let mut rng = ChaCha12Rng::seed_from_u64(4);
        for trial in 0..10 {
            let (n, m, ns) = (2 + trial % 4, 1 + trial % 3, 5 + 3 * trial);
            let stages: Vec<Stage> = (0..ns)
                .map(|_| {
                    let q = spd(&mut rng, n, 0.1);
                    let r = spd(&mut rng, m, 0.5);
                    Stage {
                        a: rand_mat(&mut rng, n, n, 0.8) + DMatrix::identity(n, n),
                        b: rand_mat(&mut rng, n, m, 1.0),
                        c: DVector::from_fn(n, |_, _| rng.random_range(-0.1..0.1)),
                        s: rand_mat(&mut rng, m, n, 0.05),
                        qv: DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0)),
                        rv: DVector::from_fn(m, |_, _| rng.random_range(-1.0..1.0)),
                        q,
                        r,
                    }
                })
                .collect();
            let pn = spd(&mut rng, n, 1.0);
            let pvn = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
            let x0 = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
            let sol = solve(&stages, &pn, &pvn, &x0).unwrap();
            let (u_ref, cost_ref) = condensed(&stages, &pn, &pvn, &x0);
            for k in 0..ns {
                let e = (&sol.u[k] - &u_ref[k]).abs().max();
                assert!(
                    e <= 1e-8 * (1.0 + u_ref[k].abs().max()),
                    "trial {trial}, stage {k}: {e:e}"
                );
            }
            assert!(
                (sol.cost - cost_ref).abs() <= 1e-8 * cost_ref.abs().max(1.0),
                "{} vs {cost_ref}",
                sol.cost
            );
        }
    }

    #[test]
    fn long_horizon_gain_converges_to_the_dare_gain() {
        // Double integrator: the first-stage gain of a long horizon with the DARE's P as both
        // running and terminal weight is the infinite-horizon LQR gain.
        let t = 0.1;
        let a = DMatrix::from_row_slice(2, 2, &[1.0, t, 0.0, 1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[t * t / 2.0, t]);
        let q = DMatrix::identity(2, 2);
        let r = DMatrix::identity(1, 1) * 0.1;
        let (k_inf, _) = super::super::riccati::dlqr(&a, &b, &q, &r).unwrap();
        let st = Stage {
            a,
            b,
            c: DVector::zeros(2),
            q: q.clone(),
            s: DMatrix::zeros(1, 2),
            r,
            qv: DVector::zeros(2),
            rv: DVector::zeros(1),
        };
        let sol = solve(
            &vec![st; 200],
            &q,
            &DVector::zeros(2),
            &DVector::from_vec(vec![1.0, 0.0]),
        )
        .unwrap();
        // dlqr's convention u = −Kx.
        assert!(
            (&sol.gains[0] + &k_inf).abs().max() <= 1e-9,
            "{} vs {}",
            sol.gains[0],
            k_inf
        );
    }

    #[test]
    fn a_nonconvex_stage_is_named() {
        let st = Stage {
            a: DMatrix::identity(1, 1),
            b: DMatrix::identity(1, 1),
            c: DVector::zeros(1),
            q: DMatrix::identity(1, 1),
            s: DMatrix::zeros(1, 1),
            r: DMatrix::identity(1, 1) * -2.0,
            qv: DVector::zeros(1),
            rv: DVector::zeros(1),
        };
        let e = solve(
            &[st],
            &DMatrix::identity(1, 1),
            &DVector::zeros(1),
            &DVector::zeros(1),
        )
        .unwrap_err();
        assert!(e.contains("stage 0"), "{e}");
    }
}
