//! The runner owns time. Per control step k (t_k = k T):
//! reference r(t_k) → measurement (true output + seeded noise) → controller → saturation →
//! record → RK4 sub-steps over [t_k, t_k+1) with the command held and d(t) applied →
//! divergence check.
//!
//! Deadline emulation (`sim.deadline`): a solve whose (scaled) time τ exceeds T takes effect
//! only at t_k + τ, the previous command held until then, and the controller, still busy,
//! skips the ticks before that. With `sim.timing = iterations` τ = iterations × cost, so such
//! runs are reproducible.

use super::clock::Stopwatch;
use super::integrate::Rk4;
use super::scenario::{RefSample, Scenario};
use super::settings::{NoiseKind, SimSettings, Timing};
use super::trace::Trace;
use crate::control::{Controller, Measurement};
use crate::plant::Plant;
use rand::{rngs::StdRng, Rng, SeedableRng};

#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    Running,
    Finished,
    /// The run stopped early; samples so far are kept.
    Diverged {
        t: f64,
        reason: String,
    },
}

pub struct Simulation {
    plant: Box<dyn Plant>,
    controller: Box<dyn Controller>,
    scenario: Box<dyn Scenario>,
    s: SimSettings,
    rng: StdRng,
    rk: Rk4,
    x: Vec<f64>,
    /// Command in effect.
    u: Vec<f64>,
    /// Command computed but not yet ready: (time it takes effect, command).
    pending: Option<(f64, Vec<f64>)>,
    busy_until: f64,
    k: usize,
    n_steps: usize,
    status: Status,
    trace: Trace,
    calibrated_solve_us: f64,
    // Buffers reused every step.
    xm: Vec<f64>,
    y: Vec<f64>,
    u_new: Vec<f64>,
    d: Vec<f64>,
    r: RefSample,
    sig: Vec<f64>,
    /// The controller's last command before saturation.
    cmd: Vec<f64>,
}

impl Simulation {
    /// `controller` must have been built for a plant of the same kind as `plant`.
    pub fn new(
        plant: Box<dyn Plant>,
        mut controller: Box<dyn Controller>,
        scenario: Box<dyn Scenario>,
        s: SimSettings,
    ) -> Self {
        let info = plant.info().clone();
        let x = scenario.initial_state().to_vec();
        let u0 = scenario.initial_input().to_vec();
        controller.reset(&x, &u0);
        let n_steps = s.steps();
        let ns = controller.signal_names().len();
        Self {
            rng: StdRng::seed_from_u64(s.seed),
            rk: Rk4::new(info.nx()),
            trace: Trace::with_signals(info.nx(), info.ny(), info.nu(), ns, n_steps + 1),
            sig: vec![0.0; ns],
            cmd: u0.clone(),
            xm: vec![0.0; info.nx()],
            y: vec![0.0; info.ny()],
            u_new: u0.clone(),
            d: vec![0.0; info.nd()],
            r: RefSample::new(info.ny()),
            u: u0,
            x,
            pending: None,
            busy_until: f64::NEG_INFINITY,
            k: 0,
            n_steps,
            status: Status::Running,
            calibrated_solve_us: 0.0,
            plant,
            controller,
            scenario,
            s,
        }
    }

    pub fn status(&self) -> &Status {
        &self.status
    }
    pub fn trace(&self) -> &Trace {
        &self.trace
    }
    pub fn into_trace(self) -> (Trace, Status) {
        (self.trace, self.status)
    }
    pub fn settings(&self) -> &SimSettings {
        &self.s
    }
    pub fn plant(&self) -> &dyn Plant {
        self.plant.as_ref()
    }
    pub fn scenario(&self) -> &dyn Scenario {
        self.scenario.as_ref()
    }
    pub fn controller(&self) -> &dyn Controller {
        self.controller.as_ref()
    }
    /// Fraction of simulated time done.
    pub fn progress(&self) -> f64 {
        (self.k as f64 / self.n_steps.max(1) as f64).min(1.0)
    }
    pub fn time(&self) -> f64 {
        self.k as f64 * self.s.control_period
    }

    fn noise(&mut self) -> f64 {
        if self.s.noise == 0.0 {
            return 0.0;
        }
        match self.s.noise_kind {
            NoiseKind::Gaussian => {
                // Box–Muller with libm (rand_distr's ziggurat uses the platform's exp/ln).
                let u1: f64 = 1.0 - self.rng.random::<f64>(); // (0, 1]
                let u2: f64 = self.rng.random::<f64>();
                let z = f64::sqrt(-2.0 * crate::math::ln(u1))
                    * crate::math::cos(2.0 * std::f64::consts::PI * u2);
                self.s.noise * z
            }
            NoiseKind::Uniform => self.s.noise * self.rng.random_range(-1.0..=1.0),
        }
    }

    /// Advance one control step; false once the run has ended.
    pub fn step(&mut self) -> bool {
        if self.status != Status::Running {
            return false;
        }
        if self.k > self.n_steps {
            self.status = Status::Finished;
            return false;
        }
        let period = self.s.control_period;
        let t = self.time();
        self.scenario.sample(t, &mut self.r);

        // Measurement: the full state with noise on the measured outputs.
        self.xm.copy_from_slice(&self.x);
        for i in 0..self.y.len() {
            let s = self.plant.info().output_states[i];
            self.xm[s] += self.noise();
            self.y[i] = self.xm[s];
        }

        let (mut solve_us, mut iters, mut miss) = (0.0, 0, false);
        if t + 1e-12 >= self.busy_until {
            let m = Measurement {
                t,
                x: &self.xm,
                y: &self.y,
            };
            let sw = Stopwatch::start();
            let stats = self
                .controller
                .compute(&m, self.scenario.as_ref(), &mut self.u_new);
            let wall = sw.elapsed_us();
            solve_us = self.s.slowdown
                * match self.s.timing {
                    Timing::Wall => wall,
                    Timing::Iterations => stats.iterations as f64 * self.s.iteration_cost_us,
                };
            iters = stats.iterations;
            self.controller.signals(&mut self.sig);
            if let Some(i) = self.u_new.iter().position(|v| !v.is_finite()) {
                self.status = Status::Diverged {
                    t,
                    reason: format!(
                        "controller produced a non-finite command for {}",
                        self.plant.info().inputs[i].name
                    ),
                };
                return false;
            }
            self.cmd.copy_from_slice(&self.u_new);
            self.plant.saturate(&mut self.u_new);
            miss = solve_us > period * 1e6;
            if self.s.deadline && miss {
                let ready = t + solve_us * 1e-6;
                self.pending = Some((ready, self.u_new.clone()));
                self.busy_until = ready;
            } else {
                self.u.copy_from_slice(&self.u_new);
            }
        }

        self.record(t, solve_us, iters, miss);
        if self.k == self.n_steps {
            self.k += 1;
            self.status = Status::Finished;
            return false;
        }

        // Integrate over the control period, switching to a pending command when it is ready.
        let n_sub = self.s.substeps();
        let h = period / n_sub as f64;
        for j in 0..n_sub {
            let ts = t + j as f64 * h;
            if let Some((ready, _)) = &self.pending {
                if ts + 1e-12 >= *ready {
                    let (_, u) = self.pending.take().unwrap();
                    self.u = u;
                }
            }
            self.s.disturbance_at(ts, &mut self.d);
            self.rk
                .step(self.plant.as_ref(), &mut self.x, &self.u, &self.d, h);
        }
        self.k += 1;
        if let Some(reason) = self.plant.check_state(&self.x) {
            self.status = Status::Diverged {
                t: self.time(),
                reason,
            };
            return false;
        }
        true
    }

    fn record(&mut self, t: f64, solve_us: f64, iters: u32, miss: bool) {
        let tr = &mut self.trace;
        tr.t.push(t);
        for (c, v) in tr.state.iter_mut().zip(&self.x) {
            c.push(*v);
        }
        for (c, v) in tr.output.iter_mut().zip(&self.y) {
            c.push(*v);
        }
        for (c, v) in tr.reference.iter_mut().zip(&self.r.y) {
            c.push(*v);
        }
        for (c, v) in tr.input.iter_mut().zip(&self.u) {
            c.push(*v);
        }
        for (c, v) in tr.command.iter_mut().zip(&self.cmd) {
            c.push(*v);
        }
        for (c, v) in tr.signals.iter_mut().zip(&self.sig) {
            c.push(*v);
        }
        tr.solve_time_us.push(solve_us);
        tr.iterations.push(iters);
        tr.deadline_miss.push(miss);
    }

    /// Calibrate a per-iteration solve cost on this machine: call the controller on the
    /// initial measurement until `budget_us` of wall time has passed, then reset it and switch
    /// the run to the iteration-count clock with that cost. For clocks too coarse to time one
    /// solve (browsers coarsen `performance.now()` to 5–100 µs). Returns the cost in µs.
    pub fn calibrate(&mut self, budget_us: f64) -> f64 {
        let t = self.time();
        self.scenario.sample(t, &mut self.r);
        self.xm.copy_from_slice(&self.x);
        self.plant.output(&self.x, &mut self.y);
        let (mut calls, mut iters) = (0u64, 0u64);
        let sw = Stopwatch::start();
        let mut u = self.u.clone();
        while calls < 1_000_000 && (calls < 10 || sw.elapsed_us() < budget_us) {
            let m = Measurement {
                t,
                x: &self.xm,
                y: &self.y,
            };
            iters += self
                .controller
                .compute(&m, self.scenario.as_ref(), &mut u)
                .iterations
                .max(1) as u64;
            calls += 1;
        }
        let total = sw.elapsed_us();
        let cost = total / iters as f64;
        self.calibrated_solve_us = total / calls as f64;
        let u0 = self.scenario.initial_input().to_vec();
        self.controller.reset(&self.x, &u0);
        self.s.timing = Timing::Iterations;
        self.s.iteration_cost_us = cost;
        cost
    }

    /// Mean duration of one solve seen by the last [`Self::calibrate`].
    pub fn calibrated_solve_us(&self) -> f64 {
        self.calibrated_solve_us
    }

    /// Measure solves with the wall clock (undoes [`Self::calibrate`]'s switch).
    pub fn set_wall_timing(&mut self) {
        self.s.timing = Timing::Wall;
    }

    /// Run at most `n` control steps (for slicing in a worker); returns true while running.
    pub fn advance(&mut self, n: usize) -> bool {
        for _ in 0..n {
            if !self.step() {
                return false;
            }
        }
        self.status == Status::Running
    }

    /// Run to the end.
    pub fn run(&mut self) {
        while self.step() {}
    }
}
