//! Simulation: scenarios (references, initial states, disturbances), the fixed-step runner,
//! the recorded trace, and the one wasm-safe clock.

pub mod clock;
pub mod runner;
pub mod scenario;
pub mod settings;
pub mod trace;

pub use runner::{Calibration, Simulation, Status};
pub use scenario::{RefSample, Reference, Scenario};
pub use settings::SimSettings;
pub use trace::Trace;
