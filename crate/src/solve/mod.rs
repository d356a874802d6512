//! Numerical kernels that know nothing of plants: discretisation, Riccati equations (algebraic
//! and finite-horizon LQ), the MPC QP solvers (dual active set, ADMM), and iLQG / box-DDP for
//! nonlinear optimal control with its per-stage box QP.
//! Each file holds one kernel and its tests.

pub mod box_qp;
pub mod care;
pub mod dense;
pub mod discretize;
pub mod expm;
pub mod ilqg;
pub mod lq;
pub mod qp;
pub mod riccati;
