//! The runner owns time. Per control step k (t_k = k T):
//! reference r(t_k) → measurement (true output + seeded noise) → controller → saturation →
//! record → RK4 sub-steps over [t_k, t_k+1) with the command held and d(t) applied →
//! divergence check.
//!
//! Deadline emulation (`sim.deadline`): a solve whose (scaled) time τ exceeds T takes effect
//! only at t_k + τ, the previous command held until then, and the controller, still busy,
//! skips the ticks before that. With `sim.timing = iterations` τ = work × cost, so such
//! runs are reproducible (after [`Simulation::calibrate`], τ = fixed + work × cost); work is
//! the iterations unless the controller sizes them ([`crate::control::SolveStats::work`]).

use super::clock::Stopwatch;
use super::integrate::Rk4;
use super::scenario::{RefSample, Scenario};
use super::settings::{NoiseKind, SimSettings, Timing};
use super::trace::Trace;
use crate::control::{Controller, Measurement};
use crate::plant::Plant;
use rand::{rngs::StdRng, Rng, SeedableRng};

/// Windows [`Simulation::calibrate`] splits its budget into (half steady, half alternating).
pub const CALIBRATION_WINDOWS: usize = 8;

/// The solve-time model [`Simulation::calibrate`] found: `fixed_us + iterations ×
/// per_iteration_us`, and what it was fitted to.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Calibration {
    pub fixed_us: f64,
    pub per_iteration_us: f64,
    /// µs per solve in each window, in the order taken (even: steady, odd: alternating).
    pub window_us: Vec<f64>,
    /// Iterations per solve in each window.
    pub window_iterations: Vec<f64>,
}

impl Calibration {
    /// Slowest over fastest steady window: how much the machine disturbed the measurement
    /// (1 on a quiet machine; the fit uses the fastest, so a large spread is harmless).
    pub fn spread(&self) -> f64 {
        let hi = self
            .window_us
            .iter()
            .step_by(2)
            .copied()
            .fold(0.0, f64::max);
        let lo = self.steady_us();
        if lo > 0.0 {
            hi / lo
        } else {
            1.0
        }
    }

    /// µs per solve of the fastest steady window: the time of one warm-started solve.
    pub fn steady_us(&self) -> f64 {
        self.window_us
            .iter()
            .step_by(2)
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// The model's time for a solve of `iterations`.
    pub fn solve_us(&self, iterations: f64) -> f64 {
        self.fixed_us + iterations * self.per_iteration_us
    }
}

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
    /// The solve-time model [`Self::calibrate`] found, used instead of `sim.timing` (which
    /// stays as configured, so the run reports the user's settings).
    calibrated: Option<Calibration>,
    // Buffers reused every step.
    xm: Vec<f64>,
    y: Vec<f64>,
    u_new: Vec<f64>,
    d: Vec<f64>,
    r: RefSample,
    sig: Vec<f64>,
    /// The controller's last command before saturation.
    cmd: Vec<f64>,
    tau: Vec<f64>,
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
            trace: {
                let mut tr = Trace::with_signals(info.nx(), info.ny(), info.nu(), ns, n_steps + 1);
                tr.torque = (0..info.ntau())
                    .map(|_| Vec::with_capacity(n_steps + 1))
                    .collect();
                tr
            },
            tau: vec![0.0; info.ntau()],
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
            calibrated: None,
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
    /// The true state now.
    pub fn state(&self) -> &[f64] {
        &self.x
    }
    /// The controller and the reference, for tools that drive the controller directly
    /// (benchmarks, `export-ocp`).
    pub fn controller_and_reference(&mut self) -> (&mut dyn Controller, &dyn Scenario) {
        (self.controller.as_mut(), self.scenario.as_ref())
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

        let (mut solve_us, mut iters, mut miss, mut unsolved) = (0.0, 0, false, false);
        if t + 1e-12 >= self.busy_until {
            let m = Measurement {
                t,
                x: &self.xm,
                y: &self.y,
            };
            if self.k == 0 {
                self.controller.prepare(&m, self.scenario.as_ref());
            }
            let sw = Stopwatch::start();
            let stats = self
                .controller
                .compute(&m, self.scenario.as_ref(), &mut self.u_new);
            let wall = sw.elapsed_us();
            solve_us = self.s.slowdown
                * match (&self.calibrated, self.s.timing) {
                    (Some(c), _) => c.solve_us(stats.charged()),
                    (None, Timing::Wall) => wall,
                    (None, Timing::Iterations) => stats.charged() * self.s.iteration_cost_us,
                };
            iters = stats.iterations;
            unsolved = stats.unsolved;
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

        self.record(t, solve_us, iters, miss, unsolved);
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

    fn record(&mut self, t: f64, solve_us: f64, iters: u32, miss: bool, unsolved: bool) {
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
        self.plant.torques(&self.x, &self.u, &mut self.tau);
        for (c, v) in tr.torque.iter_mut().zip(&self.tau) {
            c.push(*v);
        }
        if let Some(l) = self.controller.running_cost(&self.x, &self.u, &self.r) {
            tr.running_cost.push(l);
        }
        tr.solve_time_us.push(solve_us);
        tr.iterations.push(iters);
        tr.deadline_miss.push(miss);
        tr.unsolved.push(unsolved);
    }

    /// Calibrate the solve-time model `fixed + iterations × per_iteration` on this machine,
    /// then reset the controller and time the run's solves by that model (the configured
    /// `sim.timing` is left as it is in the reported settings). For clocks too coarse to
    /// time one solve (browsers coarsen `performance.now()` to 5–100 µs): whole windows of
    /// repeated solves are timed instead, each long against the clock's step.
    ///
    /// `budget_us` is split into [`CALIBRATION_WINDOWS`] windows that alternate two kinds:
    /// *steady* (the same measurement and reference every call: a warm-started optimiser
    /// finds its answer at once, so this is the fixed cost per solve) and *alternating*
    /// (the reference time flips between now and mid-run every call: a new problem each
    /// time, so more iterations). Of each kind the fastest window counts — a pause of the
    /// machine only ever makes a window slower — and the two points (iterations per solve,
    /// µs per solve) give the line. Where both kinds take the same iterations (closed-form
    /// laws: always one) all the time is fixed cost.
    pub fn calibrate(&mut self, budget_us: f64) -> Calibration {
        let t0 = self.time();
        let t_far = t0 + 0.5 * (self.s.duration - t0).max(0.0);
        self.scenario.sample(t0, &mut self.r);
        self.xm.copy_from_slice(&self.x);
        self.plant.output(&self.x, &mut self.y);
        let mut u = self.u.clone();
        let per_window = budget_us / CALIBRATION_WINDOWS as f64;
        let mut cal = Calibration::default();
        for w in 0..CALIBRATION_WINDOWS {
            let alternating = w % 2 == 1;
            let (mut calls, mut iters) = (0u64, 0.0);
            let sw = Stopwatch::start();
            while calls < 100_000 && (calls < 3 || sw.elapsed_us() < per_window) {
                let m = Measurement {
                    t: if alternating && calls % 2 == 1 {
                        t_far
                    } else {
                        t0
                    },
                    x: &self.xm,
                    y: &self.y,
                };
                iters += self
                    .controller
                    .compute(&m, self.scenario.as_ref(), &mut u)
                    .charged();
                calls += 1;
            }
            cal.window_us.push(sw.elapsed_us() / calls as f64);
            cal.window_iterations.push(iters / calls as f64);
        }
        let fastest = |kind: usize| {
            (kind..CALIBRATION_WINDOWS)
                .step_by(2)
                .map(|w| (cal.window_iterations[w], cal.window_us[w]))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("windows")
        };
        let ((ia, ta), (ib, tb)) = (fastest(0), fastest(1));
        if ib - ia > 0.1 && tb > ta {
            cal.per_iteration_us = (tb - ta) / (ib - ia);
            cal.fixed_us = (ta - cal.per_iteration_us * ia).max(0.0);
        } else {
            // No spread in iterations to separate the two: the time per solve is all fixed,
            // spread over the iterations the solves took (a closed-form law takes one).
            cal.fixed_us = ta.min(tb);
        }
        let u0 = self.scenario.initial_input().to_vec();
        self.controller.reset(&self.x, &u0);
        self.calibrated = Some(cal.clone());
        cal
    }

    /// One warm-started solve as the last [`Self::calibrate`] timed it (its fastest steady
    /// window), in µs; 0 when no calibration is in force.
    pub fn calibrated_solve_us(&self) -> f64 {
        self.calibrated.as_ref().map_or(0.0, Calibration::steady_us)
    }

    /// Measure solves with the wall clock (undoes [`Self::calibrate`]'s switch).
    pub fn set_wall_timing(&mut self) {
        self.s.timing = Timing::Wall;
        self.calibrated = None;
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

#[cfg(test)]
mod calibration_tests {
    use super::*;
    use crate::control::SolveStats;
    use crate::params::Params;
    use crate::sim::Reference;

    /// A controller of known cost: it spins `FIXED + PER × iterations` µs of wall time, and
    /// takes `ITERS` iterations whenever the measurement's time changed since its last call
    /// (a new problem), none otherwise (a warm start already at the optimum) — the shape of
    /// an active-set MPC, whose time is mostly fixed per solve.
    struct Known {
        last_t: f64,
    }
    const FIXED: f64 = 40.0;
    const PER: f64 = 15.0;
    const ITERS: u32 = 6;

    impl Controller for Known {
        fn reset(&mut self, _: &[f64], _: &[f64]) {
            self.last_t = f64::NAN;
        }
        fn compute(&mut self, m: &Measurement, _: &dyn Reference, _: &mut [f64]) -> SolveStats {
            let iterations = if m.t == self.last_t { 0 } else { ITERS };
            self.last_t = m.t;
            let sw = Stopwatch::start();
            while sw.elapsed_us() < FIXED + PER * iterations as f64 {}
            SolveStats {
                iterations,
                unsolved: false,
                work: 0.0,
            }
        }
        fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
            Default::default()
        }
    }

    #[test]
    fn calibration_separates_the_fixed_cost_from_the_per_iteration_cost() {
        let plant = crate::plant::build("soft-joint", &[]).unwrap();
        let spare = crate::plant::build("soft-joint", &[]).unwrap();
        let scen = (crate::sim::scenario::entry("step").unwrap().build)(plant.as_ref(), spare, &[])
            .unwrap();
        let s = SimSettings::from_overrides("sim", &[]).unwrap();
        let mut sim = Simulation::new(plant, Box::new(Known { last_t: f64::NAN }), scen, s);
        let c = sim.calibrate(40_000.0);
        // Busy waits end on the wall clock, so a preemption lengthens a window by at most the
        // time slice it lost; the fastest window of each kind is within a few µs.
        assert!((c.fixed_us - FIXED).abs() < 0.25 * FIXED, "{c:?}");
        assert!((c.per_iteration_us - PER).abs() < 0.25 * PER, "{c:?}");
        assert_eq!(c.window_us.len(), CALIBRATION_WINDOWS);
        // A one-cost model (the old calibration: time / max(iterations, 1)) would put every
        // solve of 6 iterations at 6 × 40 µs; this one is within a quarter of the true 130.
        let six = c.solve_us(ITERS as f64);
        assert!(
            (six - (FIXED + PER * 6.0)).abs() < 0.25 * (FIXED + PER * 6.0),
            "{six}"
        );
    }
}
