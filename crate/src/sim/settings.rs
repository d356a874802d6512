//! Simulation settings: time steps, duration, noise, disturbances, deadline emulation.

crate::choice! {
    /// Distribution of measurement noise.
    pub enum NoiseKind {
        /// Zero-mean Gaussian with standard deviation `noise`.
        Gaussian = "gaussian",
        /// Uniform in ±`noise` (paper 2's ±0.4 V white noise).
        Uniform = "uniform",
    }
}

crate::choice! {
    /// Shape of the external disturbance d(t).
    pub enum DisturbanceKind {
        None = "none",
        /// d = amplitude for t ≥ disturbance_time.
        Step = "step",
        /// d = amplitude · sin(2π f (t − disturbance_time)) for t ≥ disturbance_time.
        Sine = "sine",
    }
}

crate::choice! {
    /// How a solve's duration is measured for the record and the deadline.
    pub enum Timing {
        /// Wall clock (web-time), scaled by `slowdown`.
        Wall = "wall",
        /// Deterministic: iterations × `iteration_cost_us` × `slowdown` (reproducible tests).
        Iterations = "iterations",
    }
}

crate::params! {
    /// Settings of the runner.
    pub struct SimSettings {
        /// Controller period; the command is held (zero-order hold) between updates.
        control_period: f64 = 0.001, "s", [1e-5, 10.0];
        /// Largest RK4 step; each control period is split into equal sub-steps no longer than
        /// this (1 ms or finer keeps the stiffest model, the smoothed Coulomb friction, stable).
        dt: f64 = 0.001, "s", [1e-6, 0.01];
        /// Simulated time.
        duration: f64 = 5.0, "s", [1e-4, 3600.0];
        /// Seed of the random number generator (measurement noise).
        seed: u64 = 1, "", [0, 9007199254740991u64];
        /// Measurement-noise level on every output (std or half-width, see noise_kind).
        noise: f64 = 0.0, "rad", [0.0, 10.0];
        /// Measurement-noise distribution.
        noise_kind: NoiseKind = NoiseKind::Gaussian, "", [0, 0];
        /// External disturbance shape.
        disturbance: DisturbanceKind = DisturbanceKind::None, "", [0, 0];
        /// Disturbance amplitude per disturbance channel (a single value applies to all).
        disturbance_amplitude: Vec<f64> = vec![0.1], "plant units", [-1e4, 1e4];
        /// Disturbance start time.
        disturbance_time: f64 = 0.0, "s", [0.0, 3600.0];
        /// Frequency of a sine disturbance.
        disturbance_frequency: f64 = 1.0, "Hz", [0.0, 1e3];
        /// Emulate real-time deadlines: a command whose solve takes longer than the control
        /// period takes effect only when it would have been ready, the previous one held.
        deadline: bool = false, "", [0, 0];
        /// Factor on solve times, to emulate slower hardware.
        slowdown: f64 = 1.0, "", [1e-3, 1e6];
        /// How solve time is measured.
        timing: Timing = Timing::Wall, "", [0, 0];
        /// Cost of one solver iteration in the deterministic timing model.
        iteration_cost_us: f64 = 100.0, "µs", [0.0, 1e9];
        /// Weight of ∫e² in the accumulated user cost metric.
        cost_error_weight: f64 = 1.0, "", [0.0, 1e9];
        /// Weight of ∫u² in the accumulated user cost metric.
        cost_input_weight: f64 = 0.0, "", [0.0, 1e9];
        /// Slope threshold of the oscillation count (paper 4, section 6.1).
        oscillation_threshold: f64 = 0.5, "rad/s²", [0.0, 1e6];
    }
}

impl SimSettings {
    /// RK4 sub-steps per control period.
    pub fn substeps(&self) -> usize {
        ((self.control_period / self.dt) - 1e-9).ceil().max(1.0) as usize
    }

    /// Number of control steps in the run.
    pub fn steps(&self) -> usize {
        (self.duration / self.control_period + 1e-9).floor() as usize
    }

    /// d(t) into `d`.
    pub fn disturbance_at(&self, t: f64, d: &mut [f64]) {
        let amp = |i: usize| {
            let a = &self.disturbance_amplitude;
            if a.len() == 1 {
                a[0]
            } else {
                a.get(i).copied().unwrap_or(0.0)
            }
        };
        let active = t >= self.disturbance_time;
        for (i, di) in d.iter_mut().enumerate() {
            *di = match (self.disturbance, active) {
                (DisturbanceKind::Step, true) => amp(i),
                (DisturbanceKind::Sine, true) => {
                    amp(i)
                        * crate::math::sin(
                            2.0 * std::f64::consts::PI
                                * self.disturbance_frequency
                                * (t - self.disturbance_time),
                        )
                }
                _ => 0.0,
            };
        }
    }
}
