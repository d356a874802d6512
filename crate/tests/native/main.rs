#![cfg(not(target_arch = "wasm32"))]
//! The native integration tests, as one test binary: a binary per file linked the whole crate
//! nine times over in every clean build. Each module is one former file: the CLI's contract,
//! the robustness fuzz, the baselines, and each paper's claims.

mod baselines;
mod claims;
mod cli;
mod fuzz;
mod paper1;
mod paper2;
mod paper3_scara;
mod paper4_king_louie;
mod paper4_models;
mod paper4_tuning;
mod paper5_direct_drive;
