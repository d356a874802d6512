//! Tests of single controllers through a whole configured run (`RunConfig` → `Simulation`
//! → report). They sit above every layer they exercise, so that no controller module imports
//! the run configuration, the runner or the report; they read the controllers' crate-visible
//! internals (the QP of each step, the design in use).

#[cfg(not(target_arch = "wasm32"))]
mod mpc_linear;
mod nmpc_sl;
mod pi_zn;
