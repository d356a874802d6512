//! The runner owns time. Per control step k (t_k = k T):
//! reference r(t_k) → measurement (true output + seeded noise) → controller → saturation →
//! record → RK4 sub-steps over [t_k, t_k+1) with the command held and d(t) applied →
//! divergence check.
//!
//! Pauses (`sim.timing = wall`): a wall-clock reading also contains whatever stopped the
//! process meanwhile — a garbage collection, a background tab's throttling, the OS. A
//! solve whose time per unit of work ([`crate::control::SolveStats::charged`]) is more than
//! [`PAUSE_FACTOR`] times the median of the last [`PAUSE_WINDOW`] solves' and more than
//! [`PAUSE_MIN_US`] above what that median predicts is recorded as a pause: its reading is
//! kept (and drawn apart), but for the deadline it counts as the predicted time, since the
//! controller did not overrun — a solve that takes long because it iterates more is charged
//! more work and stays a miss.
//!
//! Deadline emulation (`sim.deadline`): a solve whose (scaled) time τ exceeds T takes effect
//! only at t_k + τ, the previous command held until then, and the controller, still busy,
//! skips the ticks before that. With `sim.timing = iterations` τ = work × cost, so such
//! runs are reproducible (after [`Simulation::calibrate`], τ = fixed + work × cost); work is
//! the iterations unless the controller sizes them ([`crate::control::SolveStats::work`]).

use super::clock::Stopwatch;
use super::scenario::{RefSample, Scenario};
use super::settings::{NoiseKind, SimSettings, Timing};
use super::trace::Trace;
use crate::control::{Controller, Measurement};
use crate::plant::integrate::Rk4;
use crate::plant::Plant;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

/// A solve this many times slower per unit of work than the recent median is a pause.
pub const PAUSE_FACTOR: f64 = 20.0;
/// …and only if that is at least this much longer than predicted (µs): clock jitter is not.
pub const PAUSE_MIN_US: f64 = 2000.0;
/// Solves the median is taken over (and needed before any is judged).
pub const PAUSE_WINDOW: usize = 32;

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

/// The calibrated model held to the run's own solves, read with a clock too coarse to time
/// one (≈ 100 µs in an iframe that is not cross-origin isolated; 5 µs isolated, for a
/// sub-µs law). A reading of a solve shorter than a tick is 0 or one tick, but with the
/// solve starting at a random phase of the tick its expectation is the solve's duration, so
/// the readings' sum over many solves measures their time without bias, and the model
/// (fixed + work × cost: the shape) is charged at the level Σ readings / Σ model times. Why
/// the model's level needs the run at all: the calibration times repeated solves at the
/// initial state — for an MPC its heaviest problem, the whole step ahead — not the run's
/// typical ones.
///
/// A reading far above its prediction — over [`PREEMPT_FACTOR`] times it and
/// [`PREEMPT_TICKS`] ticks more — is the worker preempted inside the solve (on a loaded
/// machine, some solves of 150 µs read several ms) and is left out: a sum would spread it
/// over every solve. Unless such readings are most of the recent ones: then the level is
/// what is wrong, and they count. The prior, [`PRIOR_TICKS`] ticks of model time at level 1,
/// keeps the calibration until the readings span many ticks, which a sub-µs law's take ~10⁴
/// solves to do. A solve is charged at the level so far when it runs (deadline emulation
/// decides with that) and again at the level when its batch is settled
/// ([`Simulation::settle_clock_scale`], before the page takes a batch).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClockScale {
    pub resolution_us: f64,
    /// Σ readings and Σ model times of the solves counted.
    pub read_us: f64,
    pub model_us: f64,
    /// Of the last 64 solves, a bit per reading left out as preempted.
    recent_out: u64,
    /// (sample, model time) of the solves not yet settled.
    pending: Vec<(usize, f64)>,
}

/// Clock ticks of model time the level starts with at 1 (the calibration).
pub const PRIOR_TICKS: f64 = 20.0;
/// A reading over this many times its prediction…
pub const PREEMPT_FACTOR: f64 = 4.0;
/// …and this many ticks above it is a preempted solve.
pub const PREEMPT_TICKS: f64 = 3.0;

impl ClockScale {
    /// Readings per model µs so far (1: the calibration).
    pub fn scale(&self) -> f64 {
        let p = PRIOR_TICKS * self.resolution_us;
        if self.model_us + p > 0.0 {
            (self.read_us + p) / (self.model_us + p)
        } else {
            1.0
        }
    }

    /// Sample `k`'s solve of `model` µs read as `wall` µs: its time at the level so far, or
    /// `None` when the reading is a pause of the machine (the runner's test: drawn apart).
    fn charge(&mut self, k: usize, model: f64, wall: f64) -> Option<f64> {
        let predicted = model * self.scale();
        let pause = wall > PAUSE_FACTOR * predicted && wall - predicted > PAUSE_MIN_US;
        let high = wall > PREEMPT_FACTOR * predicted
            && wall > predicted + PREEMPT_TICKS * self.resolution_us;
        self.recent_out = (self.recent_out << 1) | high as u64;
        if !high || self.recent_out.count_ones() > 32 {
            self.read_us += wall;
            self.model_us += model;
        }
        self.pending.push((k, model));
        (!pause).then_some(predicted)
    }

    /// Charge the solves since the last call at the level now (× `slowdown`).
    fn settle(&mut self, solve_time_us: &mut [f64], slowdown: f64, paused: &[bool]) {
        let level = self.scale();
        for &(k, model) in &self.pending {
            if !paused[k] {
                solve_time_us[k] = slowdown * model * level;
            }
        }
        self.pending.clear();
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
    rng: ChaCha12Rng,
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
    /// The calibration's level measured on the run's own solves ([`Self::use_clock_scale`]).
    clock_scale: Option<ClockScale>,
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
    /// Wall µs per unit of work of the last solves (ring), for pause detection.
    per_work: Vec<f64>,
    per_work_sorted: Vec<f64>,
    per_work_next: usize,
    /// Test hook: busy-wait this long (ms) inside the timed window at this step.
    pause_at: Option<(usize, f64)>,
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
            rng: ChaCha12Rng::seed_from_u64(s.seed),
            rk: Rk4::new(info.nx()),
            // Reserved at the first step (Trace::reserve), not here: a configuration built
            // only to be validated (the page checks every edit so) would hold an hour's record.
            trace: {
                let mut tr = Trace::with_signals(info.nx(), info.ny(), info.nu(), ns, 0);
                tr.torque = vec![Vec::new(); info.ntau()];
                tr
            },
            tau: vec![0.0; info.ntau()],
            per_work: Vec::with_capacity(PAUSE_WINDOW),
            per_work_sorted: vec![0.0; PAUSE_WINDOW],
            per_work_next: 0,
            pause_at: None,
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
            clock_scale: None,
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
            NoiseKind::Gaussian => self.s.noise * crate::math::standard_normal(&mut self.rng),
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
        if self.k == 0 {
            // The whole run's record at once (exactly: growing by doubling would hold up to
            // twice the samples, and copy them).
            self.trace.reserve(self.n_steps + 1);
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

        let (mut solve_us, mut iters, mut miss, mut unsolved, mut paused) =
            (0.0, 0, false, false, false);
        if t + 1e-12 >= self.busy_until {
            let m = Measurement {
                t,
                x: &self.xm,
                y: &self.y,
            };
            if self.k == 0 {
                self.controller.prepare(&m, self.scenario.as_ref());
            }
            // The clock is read only when the reading is used (a wall-clock record, or the
            // pause test hook): on a fast controller two reads cost as much as the solve.
            let clocked = self.pause_at.is_some()
                || (self.calibrated.is_none() && self.s.timing == Timing::Wall)
                || (self.calibrated.is_some() && self.clock_scale.is_some());
            let sw = clocked.then(Stopwatch::start);
            let stats = self
                .controller
                .compute(&m, self.scenario.as_ref(), &mut self.u_new);
            if let (Some((k, ms)), Some(sw)) = (self.pause_at, &sw) {
                // At the first solve from that step on: with deadline emulation the step
                // itself may have no solve (the controller still busy).
                if self.k >= k {
                    while sw.elapsed_us() < ms * 1e3 {}
                    self.pause_at = None;
                }
            }
            let wall = sw.map_or(0.0, |sw| sw.elapsed_us());
            // A pause read by the coarse clock: its reading is kept, the deadline sees the
            // prediction (as on the wall-clock path below).
            let mut coarse_pause = None;
            solve_us = self.s.slowdown
                * match (&self.calibrated, self.s.timing) {
                    (Some(c), _) => {
                        let model = c.solve_us(stats.charged());
                        match self.clock_scale.as_mut() {
                            None => model,
                            Some(cs) => cs.charge(self.k, model, wall).unwrap_or_else(|| {
                                coarse_pause = Some(model * cs.scale());
                                wall
                            }),
                        }
                    }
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
            // The time the deadline sees: a pause counts as what the solve should have taken.
            let mut deadline_us = solve_us;
            if let Some(predicted) = coarse_pause {
                paused = true;
                deadline_us = self.s.slowdown * predicted;
            }
            if self.calibrated.is_none() && self.s.timing == Timing::Wall {
                if let Some(predicted) = self.pause_check(wall, stats.charged()) {
                    paused = true;
                    deadline_us = self.s.slowdown * predicted;
                }
            }
            miss = deadline_us > period * 1e6;
            if self.s.deadline && miss {
                let ready = t + deadline_us * 1e-6;
                self.pending = Some((ready, self.u_new.clone()));
                self.busy_until = ready;
            } else {
                self.u.copy_from_slice(&self.u_new);
            }
        }

        self.record(t, solve_us, iters, miss, unsolved, paused);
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

    /// `Some(predicted µs)` if a solve of `work` that took `wall` µs was a pause (see the
    /// module docs); otherwise its time per unit of work joins the recent ones.
    fn pause_check(&mut self, wall: f64, work: f64) -> Option<f64> {
        let per = wall / work.max(1e-9);
        // A reading within PAUSE_MIN_US cannot be that far above any prediction (≥ 0): no
        // median needed, the common case of a fast controller.
        if self.per_work.len() == PAUSE_WINDOW && wall > PAUSE_MIN_US {
            self.per_work_sorted.copy_from_slice(&self.per_work);
            let (_, median, _) = self
                .per_work_sorted
                .select_nth_unstable_by(PAUSE_WINDOW / 2, f64::total_cmp);
            let predicted = *median * work.max(1e-9);
            if wall > PAUSE_FACTOR * predicted && wall - predicted > PAUSE_MIN_US {
                return Some(predicted);
            }
            self.per_work[self.per_work_next] = per;
            self.per_work_next = (self.per_work_next + 1) % PAUSE_WINDOW;
        } else if self.per_work.len() == PAUSE_WINDOW {
            self.per_work[self.per_work_next] = per;
            self.per_work_next = (self.per_work_next + 1) % PAUSE_WINDOW;
        } else {
            self.per_work.push(per);
        }
        None
    }

    /// Test hook (the page's `debug_pause_at` link parameter and the runner's tests): at
    /// the first solve from control step `step` on, busy-wait `ms` inside the timed window
    /// after the controller has answered, as a garbage collection would.
    pub fn debug_pause_at(&mut self, step: usize, ms: f64) {
        self.pause_at = Some((step, ms));
    }

    fn record(
        &mut self,
        t: f64,
        solve_us: f64,
        iters: u32,
        miss: bool,
        unsolved: bool,
        paused: bool,
    ) {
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
        tr.paused.push(paused);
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

    /// Charge every solve its work instead of reading the clock (`sim.timing =
    /// iterations`), unless the deadline is emulated — then the clock decides when commands
    /// take effect and stays. For runs nobody reads solve times of: a tuner's evaluations
    /// (objectives refuse wall-clock selectors), where the trajectory is the same either way
    /// and the clock reads are a tenth of a fast controller's step.
    pub fn charge_work_unless_deadline(&mut self) {
        if !self.s.deadline {
            self.s.timing = Timing::Iterations;
        }
    }

    /// Hold the calibration to the run's own solves read with a clock of this resolution
    /// ([`ClockScale`]); in force while a calibration is.
    pub fn use_clock_scale(&mut self, resolution_us: f64) {
        self.clock_scale = Some(ClockScale {
            resolution_us: resolution_us.max(0.0),
            ..Default::default()
        });
    }

    /// Give the solves since the last call their share of their batch's clock readings
    /// ([`ClockScale`]); the page calls it before it takes a batch, the report at the end.
    pub fn settle_clock_scale(&mut self) {
        if let Some(cs) = self.clock_scale.as_mut() {
            cs.settle(
                &mut self.trace.solve_time_us,
                self.s.slowdown,
                &self.trace.paused,
            );
        }
    }

    /// The clock scale so far, if one is in force.
    pub fn clock_scale(&self) -> Option<&ClockScale> {
        self.clock_scale
            .as_ref()
            .filter(|_| self.calibrated.is_some())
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

    /// A clock of 100 µs ticks read around solves of 3 µs starting at random phases: each
    /// reading is 0 or 100 µs, yet the scale brings a calibration that said 10 µs to the
    /// solves' true 3 µs (within 10 % after 20 000 solves); until readings span many ticks
    /// it stays near the calibration; a 5 ms pause is no evidence and leaves the sums alone.
    #[test]
    fn a_coarse_clock_s_readings_bring_the_model_to_the_solves_true_level() {
        use rand::{Rng, SeedableRng};
        let (tick, true_us, model_us) = (100.0, 3.0, 10.0);
        let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(3);
        let read = |rng: &mut rand_chacha::ChaCha12Rng| {
            let start: f64 = rng.random_range(0.0..tick);
            ((start + true_us) / tick).floor() * tick
        };
        let mut cs = ClockScale {
            resolution_us: tick,
            ..Default::default()
        };
        let n = 21_000;
        let (mut times, paused) = (vec![0.0; n], vec![false; n]);
        for k in 0..10 {
            let r = read(&mut rng);
            cs.charge(k, model_us, r).unwrap();
        }
        cs.settle(&mut times, 1.0, &paused);
        // Ten solves (0.3 ticks) leave the calibration in force.
        assert!((cs.scale() - 1.0).abs() < 0.06, "{}", cs.scale());
        // Batches of 1 000 solves; one in 50 preempted for 1.5 ms, which a plain sum would
        // spread over all (×11).
        for b in 0..20 {
            for k in 0..1000 {
                let preempted = k % 50 == 7;
                let r = read(&mut rng) + if preempted { 1500.0 } else { 0.0 };
                cs.charge(10 + 1000 * b + k, model_us, r).unwrap();
            }
            cs.settle(&mut times, 1.0, &paused);
        }
        let mean = times[10_010..20_010].iter().sum::<f64>() / 10_000.0;
        assert!(
            (mean - true_us).abs() < 0.1 * true_us,
            "{mean} µs on average"
        );
        // A pause is drawn apart: no charged time.
        assert_eq!(cs.charge(20_010, model_us, 5_000.0), None);
    }

    /// Solves are charged the level in proportion to their model times: a solve the model says
    /// takes three times longer is charged three times more; and a level the calibration put
    /// 5× too low (every reading "preempted") is corrected, not stuck.
    #[test]
    fn solves_are_charged_the_level_in_proportion_to_their_model_time() {
        let mut cs = ClockScale {
            resolution_us: 1.0,
            ..Default::default()
        };
        let (mut times, paused) = (vec![0.0; 4000], vec![false; 4000]);
        for k in 0..4000 {
            let model = if k % 4 == 0 { 30.0 } else { 10.0 };
            cs.charge(k, model, 5.0 * model).unwrap();
        }
        cs.settle(&mut times, 2.0, &paused);
        assert!((times[0] / times[1] - 3.0).abs() < 1e-12);
        assert!(
            (times[1] / (2.0 * 5.0 * 10.0) - 1.0).abs() < 0.05,
            "{}",
            times[1]
        );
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
        // A one-cost model (time / max(iterations, 1)) would put every
        // solve of 6 iterations at 6 × 40 µs; this one is within a quarter of the true 130.
        let six = c.solve_us(ITERS as f64);
        assert!(
            (six - (FIXED + PER * 6.0)).abs() < 0.25 * (FIXED + PER * 6.0),
            "{six}"
        );
    }
}

#[cfg(test)]
mod pause_tests {
    use super::*;
    use crate::control::SolveStats;
    use crate::params::Params;
    use crate::sim::Reference;

    /// Spins 50 µs per unit of work; its work is 1, or `heavy` at step `slow_step`.
    struct Steady {
        k: usize,
        slow_step: usize,
        heavy: f64,
    }

    impl Controller for Steady {
        fn reset(&mut self, _: &[f64], _: &[f64]) {
            self.k = 0;
        }
        fn compute(&mut self, _: &Measurement, _: &dyn Reference, _: &mut [f64]) -> SolveStats {
            let work = if self.k == self.slow_step {
                self.heavy
            } else {
                1.0
            };
            self.k += 1;
            let sw = Stopwatch::start();
            while sw.elapsed_us() < 50.0 * work {}
            SolveStats {
                iterations: work as u32,
                unsolved: false,
                work,
            }
        }
        fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
            Default::default()
        }
    }

    fn sim(heavy: f64) -> Simulation {
        let plant = crate::plant::build("scara", &[]).unwrap();
        let spare = crate::plant::build("scara", &[]).unwrap();
        let scen = (crate::sim::scenario::entry("step").unwrap().build)(plant.as_ref(), spare, &[])
            .unwrap();
        let set = [("duration", "0.1"), ("deadline", "true")]
            .map(|(k, v)| (k.to_string(), v.to_string()));
        let s = SimSettings::from_overrides("sim", &set).unwrap();
        Simulation::new(
            plant,
            Box::new(Steady {
                k: 0,
                slow_step: 60,
                heavy,
            }),
            scen,
            s,
        )
    }

    #[test]
    fn a_pause_of_the_machine_is_shown_but_is_no_deadline_miss() {
        // Step 60 is held up 8 ms after the controller answered: its work was as always.
        let mut s = sim(1.0);
        s.debug_pause_at(60, 8.0);
        s.run();
        let tr = s.trace();
        assert!(
            tr.solve_time_us[60] > 8000.0,
            "the reading is kept: {}",
            tr.solve_time_us[60]
        );
        assert!(tr.paused[60] && !tr.deadline_miss[60]);
        // (Other steps may meet a real pause of a loaded machine: counted, not asserted.)
        let st = crate::metrics::solve_time_stats(tr, 0.001);
        assert!(st.pauses >= 1, "{st:?}");
        // The command computed at step 60 took effect at once: no later step was skipped.
        assert!(tr.iterations[61] > 0);
    }

    #[test]
    fn a_solve_that_works_harder_is_a_miss_not_a_pause() {
        // Step 60 iterates 200 times as much: 10 ms of genuine work against the 1 ms period.
        let mut s = sim(200.0);
        s.run();
        let tr = s.trace();
        // The controller's 61st solve, found by its work: on a loaded machine an earlier
        // real stall can be a miss, which skips solves and moves it to a later step.
        let k = tr
            .iterations
            .iter()
            .position(|&i| i == 200)
            .expect("the heavy solve ran");
        assert!(
            !tr.paused[k] && tr.deadline_miss[k],
            "step {k}: {} µs",
            tr.solve_time_us[k]
        );
        // Deadline emulation: the controller was busy for the next ~9 periods.
        assert_eq!(tr.iterations[k + 1], 0);
        // (Pauses elsewhere on a loaded machine are counted, not asserted.)
    }
}
