//! System identification of a soft pneumatic joint by the thesis's bench experiments (paper 4,
//! chapter 3), run on a simulated joint with seeded measurement noise.
//!
//! The controller models of chapter 3 are identified from experiments on the joint, never read
//! from its parameters: that is the point of the chapter. Here the "joint on the bench" is the
//! controller's own model of the plant (a [`Plant`] built with the controller's parameters —
//! the joint a designer has in the lab; the true plant of a run may have drifted from it, as in
//! Table 4.3), driven by a [`Rig`] that commands bladder pressures, clamps the link for the
//! load-cell tests, and reads noisy sensors:
//! - [`pressure`]: eq. (3.4)'s a and b from pressure steps (Fig. 3.3);
//! - [`steady_map`]: the steady-state angle map θ_ss(P0, P1) from drain/fill experiments
//!   (Fig. 3.1) and its smoothed tangent plane (eq. 3.7, Fig. 3.4);
//! - [`torque`]: eq. (3.14)–(3.15)'s β0, β1, K_sm, m from the clamped-link load-cell rig
//!   (Figs. 3.5–3.6);
//! - [`link`]: the link's natural frequency and damping from a ring-down, hence I and K_d
//!   given the identified stiffness (eq. 3.5);
//! - [`learned`]: section 3.4's neural network of θ[k+1] from randomised pressure steps
//!   (the network itself, and Adam, in [`mlp`]), and the steady-state map slope it implies.
//!
//! Sensors (ours; the thesis does not state its sensors' noise): angle ±[`Noise::theta`]
//! (std), pressures ±[`Noise::pressure`], load cell ±[`Noise::torque`], each Gaussian from one
//! seeded generator, so an identification is the same on every run and platform.

pub mod learned;
pub mod link;
pub mod mlp;
pub mod pressure;
pub mod steady_map;
pub mod torque;

use crate::params::ConfigError;
use crate::plant::integrate::Rk4;
use crate::plant::Plant;
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

/// Measurement noise of the bench sensors (standard deviations).
#[derive(Clone, Copy, Debug)]
pub struct Noise {
    /// Joint angle, rad. Default 0.1° — a 12-bit encoder's quantisation and some jitter.
    pub theta: f64,
    /// Bladder pressure, psi. Default 0.05 psi — 0.2 % of the 25 psi range.
    pub pressure: f64,
    /// Load-cell torque, N·m. Default 0.005 N·m — 0.2 % of the ±2.3 N·m the bladders produce.
    pub torque: f64,
}

impl Default for Noise {
    fn default() -> Self {
        Self {
            theta: 0.1f64.to_radians(),
            pressure: 0.05,
            torque: 0.005,
        }
    }
}

impl Noise {
    pub const NONE: Noise = Noise {
        theta: 0.0,
        pressure: 0.0,
        torque: 0.0,
    };
}

/// Where a single soft joint's quantities sit in a plant's state and input vectors (found by
/// name, so any plant that names them so can be identified).
#[derive(Clone, Copy, Debug)]
pub struct JointLayout {
    pub theta: usize,
    pub theta_dot: usize,
    pub p0: usize,
    pub p1: usize,
    pub pd0: usize,
    pub pd1: usize,
}

impl JointLayout {
    /// The layout of a plant with states `theta`, `theta_dot`, `P0`, `P1` and inputs `P_D0`,
    /// `P_D1` (the soft joint); `field` names what asked for it in the error.
    pub fn of(plant: &dyn Plant, field: &str) -> Result<Self, ConfigError> {
        let info = plant.info();
        let st = |n: &str| info.states.iter().position(|s| s.name == n);
        let inp = |n: &str| info.inputs.iter().position(|s| s.name == n);
        match (
            st("theta"),
            st("theta_dot"),
            st("P0"),
            st("P1"),
            inp("P_D0"),
            inp("P_D1"),
        ) {
            (Some(theta), Some(theta_dot), Some(p0), Some(p1), Some(pd0), Some(pd1)) => Ok(Self {
                theta,
                theta_dot,
                p0,
                p1,
                pd0,
                pd1,
            }),
            _ => Err(ConfigError::new(
                field,
                format!(
                    "needs an antagonistic pneumatic joint (states theta, theta_dot, P0, P1; inputs P_D0, P_D1); '{}' has none",
                    info.id
                ),
            )),
        }
    }
}

/// One sample of a bench experiment (measured values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub theta: f64,
    pub p0: f64,
    pub p1: f64,
    /// The commanded pressures in force over the step that follows.
    pub pd0: f64,
    pub pd1: f64,
}

/// A bench: the joint's state, an integrator and the sensors.
pub struct Rig<'a> {
    plant: &'a dyn Plant,
    pub layout: JointLayout,
    x: Vec<f64>,
    u: Vec<f64>,
    d: Vec<f64>,
    rk: Rk4,
    /// Sample period (and RK4 step), s.
    pub h: f64,
    t: f64,
    noise: Noise,
    rng: ChaCha12Rng,
    /// The states held while the link is clamped (load-cell rig): (index, value) — the
    /// link's angle and rate, and on a multi-joint plant every other joint's too.
    clamp: Vec<(usize, f64)>,
    /// The bladders' pressure time constant 1/a the experiments wait for: the design value
    /// [`DESIGN_LAG`] until the pressure experiment has measured it
    /// ([`crate::control::soft_models::identify_joint`] sets it).
    pub pressure_lag: f64,
}

/// The pressure lag the bench's hold times were designed for (a = 8 /s). A slower valve
/// lengthens every wait that needs settled pressures by five of its extra time constants
/// ([`Rig::extra_settle`]); a faster one keeps the design's waits.
pub const DESIGN_LAG: f64 = 0.125;

impl<'a> Rig<'a> {
    /// A rig on `plant` at rest at its operating point, sampling every `h` seconds.
    pub fn new(plant: &'a dyn Plant, h: f64, noise: Noise, seed: u64) -> Result<Self, ConfigError> {
        let layout = JointLayout::of(plant, "controller.model")?;
        let (x, u) = plant.operating_point();
        let info = plant.info();
        Ok(Self {
            plant,
            layout,
            rk: Rk4::new(x.len()),
            x,
            u,
            d: vec![0.0; info.nd()],
            h,
            t: 0.0,
            noise,
            rng: ChaCha12Rng::seed_from_u64(seed),
            clamp: Vec::new(),
            pressure_lag: DESIGN_LAG,
        })
    }

    /// Seconds to add to a wait designed for [`DESIGN_LAG`] so that the pressures settle as
    /// far on this rig's valves: five time constants of the excess lag.
    pub fn extra_settle(&self) -> f64 {
        5.0 * (self.pressure_lag - DESIGN_LAG).max(0.0)
    }

    fn gauss(&mut self, std: f64) -> f64 {
        if std == 0.0 {
            return 0.0;
        }
        std * crate::math::standard_normal(&mut self.rng)
    }

    /// The pressure limits of the valves.
    pub fn limits(&self) -> (f64, f64) {
        let (lo, hi) = self.plant.input_limits();
        (lo[self.layout.pd0], hi[self.layout.pd0])
    }

    /// Clamp the link at θ (at rest) for the load-cell tests, or release it.
    /// On a joint of an arm (a [`crate::plant::joint_view::JointView`]) the whole arm is
    /// held where it is: clamping one joint alone would leave its bladders' torque to swing
    /// the free joints through the coupled inertia, which no load-cell rig does.
    pub fn clamp(&mut self, theta: Option<f64>) {
        self.clamp.clear();
        if let Some(th) = theta {
            self.x[self.layout.theta] = th;
            self.clamp.push((self.layout.theta, th));
            self.clamp.push((self.layout.theta_dot, 0.0));
            // Every other joint: its angle (unit rad) held, its rate (rad/s) zero.
            for (i, s) in self.plant.info().states.iter().enumerate() {
                if i == self.layout.theta || i == self.layout.theta_dot {
                    continue;
                }
                match s.unit {
                    "rad" => self.clamp.push((i, self.x[i])),
                    "rad/s" => self.clamp.push((i, 0.0)),
                    _ => {}
                }
            }
            for &(i, v) in &self.clamp {
                self.x[i] = v;
            }
        }
    }

    /// Command (P_D0, P_D1) for `secs`; the measured samples, one per period.
    pub fn hold(&mut self, pd0: f64, pd1: f64, secs: f64) -> Vec<Sample> {
        let n = (secs / self.h).round().max(1.0) as usize;
        let mut out = Vec::with_capacity(n);
        self.u[self.layout.pd0] = pd0;
        self.u[self.layout.pd1] = pd1;
        self.plant.saturate(&mut self.u);
        for _ in 0..n {
            let s = Sample {
                t: self.t,
                theta: self.x[self.layout.theta] + self.gauss(self.noise.theta),
                p0: self.x[self.layout.p0] + self.gauss(self.noise.pressure),
                p1: self.x[self.layout.p1] + self.gauss(self.noise.pressure),
                pd0: self.u[self.layout.pd0],
                pd1: self.u[self.layout.pd1],
            };
            out.push(s);
            // RK4 sub-steps of at most 1 ms, as the runner's default `sim.dt`: at the 3.3 ms
            // sample period the joint's Dahl hysteresis state goes unstable once the link
            // moves fast (10 rad/s with 80 /s valves).
            let m = (self.h / 1e-3).ceil().max(1.0) as usize;
            for _ in 0..m {
                self.rk
                    .step(self.plant, &mut self.x, &self.u, &self.d, self.h / m as f64);
                for &(i, v) in &self.clamp {
                    self.x[i] = v;
                }
            }
            self.t += self.h;
        }
        out
    }

    /// Empty both bladders (the thesis drains between map points so each is approached alike).
    pub fn drain(&mut self, secs: f64) {
        let (lo, _) = self.limits();
        self.hold(lo, lo, secs);
    }

    /// The load cell's reading: the bladders' torque on the clamped link (the plant's
    /// actuator torque), with the sensor's noise.
    pub fn load_cell(&mut self) -> f64 {
        let mut tau = vec![0.0; self.plant.info().torques.len().max(1)];
        self.plant.torques(&self.x, &self.u, &mut tau);
        tau[0] + self.gauss(self.noise.torque)
    }

    /// The true state (for tests of the identification, never for the identification).
    pub fn state(&self) -> &[f64] {
        &self.x
    }
}

/// Ordinary least squares min ‖X β − y‖ (rows of X are samples); `None` if rank-deficient.
pub fn least_squares(x: &[Vec<f64>], y: &[f64]) -> Option<Vec<f64>> {
    let n = x.first()?.len();
    let mut xtx = nalgebra::DMatrix::<f64>::zeros(n, n);
    let mut xty = nalgebra::DVector::<f64>::zeros(n);
    for (row, &yi) in x.iter().zip(y) {
        for i in 0..n {
            xty[i] += row[i] * yi;
            for j in 0..n {
                xtx[(i, j)] += row[i] * row[j];
            }
        }
    }
    let sol = xtx.cholesky()?.solve(&xty);
    sol.iter()
        .all(|v| v.is_finite())
        .then(|| sol.iter().copied().collect())
}
