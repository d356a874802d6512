//! Numerical kernels that know nothing of plants: discretisation and Riccati equations.
//! Each file holds one kernel and its tests.

pub mod care;
pub mod dense;
pub mod discretize;
pub mod expm;
pub mod qp;
pub mod qp_active_set;
pub mod riccati;
