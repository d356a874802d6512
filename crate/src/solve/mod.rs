//! Numerical kernels that know nothing of plants: discretisation, Riccati equations (algebraic
//! and finite-horizon LQ), and the MPC QP solvers (dual active set, ADMM).
//! Each file holds one kernel and its tests.

pub mod care;
pub mod dense;
pub mod discretize;
pub mod expm;
pub mod lq;
pub mod qp;
pub mod qp_active_set;
pub mod riccati;
