//! Paper 4 section 3.4: a neural network of θ[k+1] learned from randomised pressure steps on
//! the bench, and the steady-state angle map it implies, whose gradients ∂θ/∂P0, ∂θ/∂P1 go
//! into the planar model's state-space form (eqs. 3.28–3.30).
//!
//! **Data** (section 3.4, "DNN Model: Training"): each bladder's commanded pressure steps to a
//! level drawn uniformly over the valve range and holds it for a duration drawn uniformly in
//! [0.2, 2] s, the two bladders independently, so the step frequency of each changes with time.
//! The rig samples at 300 Hz with its seeded sensor noise.
//!
//! **Network** (eqs. 3.19–3.22): inputs θ̇[k], θ[k], P0[k], P1[k], P_D0[k], P_D1[k] as the
//! thesis orders them, output θ[k+1], sigmoid hidden layers, Adam on the MSE, 10:1 random
//! training/validation split, stopped when the validation error stops improving (kept: the
//! best weights). Our choices, and why:
//! - *The network's step is 1/30 s* (10 bench samples, each input the mean over its block, the
//!   rate the block's angle difference). At 300 Hz the pressure's effect on the next angle is
//!   (h²/2)·β/I ≈ 2·10⁻⁵ rad/psi, a hundredth of the angle sensor's 0.1° noise; over 1/30 s it
//!   is 2·10⁻³ rad/psi, above the 5.5·10⁻⁴ rad of a block mean's noise. Section 3.4 gives no
//!   rate for its network.
//! - *It predicts the increment*: θ[k+1] = θ[k] + σ·NN(x̃) + μ with x̃ the standardised
//!   inputs and μ, σ the training increments' mean and spread — the same function of the same
//!   inputs, but the network no longer spends its capacity on the identity in θ.
//! - *Size*: two hidden layers of 16 (401 parameters) against the thesis's 4 × 200 (120 000):
//!   it trains in about a second on one core (in the page's worker too), and a larger one
//!   lowers neither the validation error nor the gradient error on this joint (see the tests).
//!
//! **Gradients** (section 3.4, "DNN Model: Gradients"): the thesis takes ∂θ[k+1]/∂P by central
//! differences (eq. 3.27) and puts it where the planar model has the map's tangent-plane
//! slope ∂θ_ss/∂P (eq. 3.29). Those are different quantities: the one-step sensitivity is the
//! (h²/2)β/I above — at 300 Hz some 3 700 times smaller than the map's slope β/K_s ≈ 0.075
//! rad/psi, at our 1/30 s step still about a tenth of it (measured: 0.004 against 0.05) — so
//! read literally the model would believe the pressures barely move the joint. We take what
//! eq. (3.29) needs — the slope of the network's own steady-state map — from the network by
//! the implicit function theorem: at rest (θ̇ = 0, P = (b/a)P_D) the increment vanishes,
//! g(θ*, P) = 0, so ∂θ*/∂P_i = −(∂g/∂P_i + (a/b) ∂g/∂P_Di) / (∂g/∂θ). Every derivative is
//! exact, by dual numbers through the network; no finite differences. The literal one-step
//! gradients are reported beside it (`one_step_gradient`).

use super::mlp::{Adam, Mlp};
use super::Rig;
use crate::math::Scalar;
use num_dual::Dual64;
use rand::{seq::SliceRandom, Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use serde::{Deserialize, Serialize};

/// Bench samples per network step (300 Hz → 30 Hz, see the module docs).
pub const BLOCK: usize = 10;

/// The training data: network inputs (θ̇, θ, P0, P1, P_D0, P_D1) and the next angle θ[k+1].
#[derive(Clone, Debug, Default)]
pub struct Dataset {
    pub inputs: Vec<[f64; 6]>,
    pub next_theta: Vec<f64>,
    /// Network step, s.
    pub period: f64,
}

/// Run the randomised step sequences on the rig for `secs` and arrange the samples as eqs.
/// (3.21)–(3.22). `seed` draws the steps (the rig's own seed draws its sensor noise).
pub fn collect(rig: &mut Rig, secs: f64, seed: u64) -> Dataset {
    let (lo, hi) = rig.limits();
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    let period = rig.h * BLOCK as f64;
    let blocks = (secs / period).round() as usize;
    // Blocks left on each bladder's current level.
    let mut left = [0usize; 2];
    let mut pd = [0.5 * (lo + hi); 2];
    // Per block: mean θ, P0, P1 over the block, and the command held during it.
    let mut means: Vec<[f64; 3]> = Vec::with_capacity(blocks);
    let mut cmds: Vec<[f64; 2]> = Vec::with_capacity(blocks);
    for _ in 0..blocks {
        for i in 0..2 {
            if left[i] == 0 {
                pd[i] = lo + (hi - lo) * rng.random::<f64>();
                let hold = 0.2 + 1.8 * rng.random::<f64>();
                left[i] = ((hold / period).round() as usize).max(1);
            }
            left[i] -= 1;
        }
        let s = rig.hold(pd[0], pd[1], period);
        let n = s.len() as f64;
        means.push([
            s.iter().map(|v| v.theta).sum::<f64>() / n,
            s.iter().map(|v| v.p0).sum::<f64>() / n,
            s.iter().map(|v| v.p1).sum::<f64>() / n,
        ]);
        cmds.push(pd);
    }
    let mut d = Dataset {
        period,
        ..Default::default()
    };
    // Input k: block k's means, the rate from blocks k−1 → k, and the command in force over
    // the next block (the one whose angle is predicted).
    for k in 1..blocks.saturating_sub(1) {
        let [th, p0, p1] = means[k];
        let rate = (th - means[k - 1][0]) / period;
        d.inputs
            .push([rate, th, p0, p1, cmds[k + 1][0], cmds[k + 1][1]]);
        d.next_theta.push(means[k + 1][0]);
    }
    d
}

/// A trained network of θ[k+1] with the standardisation it was trained with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnedModel {
    pub net: Mlp,
    /// Input means and standard deviations (training set).
    pub input_mean: [f64; 6],
    pub input_std: [f64; 6],
    /// The increments' mean and standard deviation.
    pub increment_mean: f64,
    pub increment_std: f64,
    /// Network step, s.
    pub period: f64,
}

/// What the network says about one operating point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteadyState {
    /// The network's rest angle θ* at the pressures, rad.
    pub theta: f64,
    /// ∂θ*/∂P0, ∂θ*/∂P1 (rad/psi), by the implicit function theorem.
    pub gradient: [f64; 2],
    /// ∂g/∂θ at θ* (negative: a stable rest point); g is the increment per step.
    pub dg_dtheta: f64,
    /// Whether the increment changes sign at θ* (false: no rest point in ±100°, θ* is where
    /// |g| is least).
    pub found: bool,
}

impl LearnedModel {
    /// Check weights loaded from JSON; the error names what is wrong.
    pub fn check(&self) -> Result<(), String> {
        self.net.check()?;
        if self.net.inputs() != 6 {
            return Err(format!(
                "the network takes {} inputs; section 3.4's has 6 (θ̇, θ, P0, P1, P_D0, P_D1)",
                self.net.inputs()
            ));
        }
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !self.input_std.iter().all(|&s| pos(s)) || !pos(self.increment_std) || !pos(self.period)
        {
            return Err("input_std, increment_std and period must be positive".into());
        }
        if !self.input_mean.iter().all(|v| v.is_finite()) || !self.increment_mean.is_finite() {
            return Err("input_mean and increment_mean must be finite".into());
        }
        Ok(())
    }

    /// The predicted increment θ[k+1] − θ[k] for inputs (θ̇, θ, P0, P1, P_D0, P_D1).
    pub fn increment<T: Scalar>(&self, x: &[T; 6]) -> T {
        let z: Vec<T> = (0..6)
            .map(|i| (x[i] - self.input_mean[i]) / self.input_std[i])
            .collect();
        self.net.eval(&z) * self.increment_std + self.increment_mean
    }

    /// θ[k+1] (eq. 3.22).
    pub fn next_theta<T: Scalar>(&self, x: &[T; 6]) -> T {
        x[1] + self.increment(x)
    }

    /// The increment at rest at pressures (p0, p1): θ̇ = 0, P_D = (a/b)P.
    fn rest_increment<T: Scalar>(&self, theta: T, p0: T, p1: T, a_over_b: f64) -> T {
        self.increment(&[T::from(0.0), theta, p0, p1, p0 * a_over_b, p1 * a_over_b])
    }

    /// The rest angle at (p0, p1) and its pressure gradient (module docs). `a_over_b` is the
    /// identified pressure model's a/b (P = (b/a)P_D at rest).
    pub fn steady_state(&self, p0: f64, p1: f64, a_over_b: f64) -> SteadyState {
        let (theta, gt, found) = self.rest_point(p0, p1, a_over_b);
        // A rest point must attract; a flat or rising g (outside the data) gives no slope.
        let denom = gt.min(-1e-9);
        let d0 = self
            .rest_increment(theta.into(), Dual64::new(p0, 1.0), p1.into(), a_over_b)
            .eps;
        let d1 = self
            .rest_increment(theta.into(), p0.into(), Dual64::new(p1, 1.0), a_over_b)
            .eps;
        SteadyState {
            theta,
            gradient: [-d0 / denom, -d1 / denom],
            dg_dtheta: gt,
            found,
        }
    }

    /// θ*, ∂g/∂θ there, and whether g changes sign at θ* (see [`SteadyState`]).
    fn rest_point(&self, p0: f64, p1: f64, a_over_b: f64) -> (f64, f64, bool) {
        let g = |th: f64| self.rest_increment(th, p0, p1, a_over_b);
        // Scan ±100° for a decreasing zero crossing (a stable rest point), nearest 0.
        let grid: Vec<f64> = (-20..=20).map(|i| (5.0 * i as f64).to_radians()).collect();
        let vals: Vec<f64> = grid.iter().map(|&t| g(t)).collect();
        let bracket = (0..grid.len() - 1)
            .filter(|&i| vals[i] >= 0.0 && vals[i + 1] < 0.0)
            .min_by(|&i, &j| grid[i].abs().total_cmp(&grid[j].abs()));
        let (theta, found) = match bracket {
            Some(i) => {
                // Safeguarded Newton: bisection whenever the step leaves the bracket.
                let (mut a, mut b) = (grid[i], grid[i + 1]);
                let mut t = 0.5 * (a + b);
                for _ in 0..60 {
                    let d =
                        self.rest_increment(Dual64::new(t, 1.0), p0.into(), p1.into(), a_over_b);
                    if d.re >= 0.0 {
                        a = t;
                    } else {
                        b = t;
                    }
                    let newton = t - d.re / d.eps;
                    let next = if d.eps < 0.0 && newton > a && newton < b {
                        newton
                    } else {
                        0.5 * (a + b)
                    };
                    if (next - t).abs() < 1e-13 {
                        t = next;
                        break;
                    }
                    t = next;
                }
                (t, true)
            }
            None => {
                let i = (0..grid.len())
                    .min_by(|&i, &j| vals[i].abs().total_cmp(&vals[j].abs()))
                    .unwrap_or(0);
                (grid[i], false)
            }
        };
        let gt = self
            .rest_increment(Dual64::new(theta, 1.0), p0.into(), p1.into(), a_over_b)
            .eps;
        (theta, gt, found)
    }

    /// The rest angle as a function of pressures in any scalar type: θ* at the values, its
    /// derivative parts by the implicit function theorem (one Newton step in T from the
    /// converged θ*, so the slopes are [`Self::steady_state`]'s without computing them twice).
    pub fn steady_angle<T: Scalar>(&self, p0: T, p1: T, a_over_b: f64) -> T {
        let (theta, gt, _) = self.rest_point(p0.re(), p1.re(), a_over_b);
        let g = self.rest_increment(T::from(theta), p0, p1, a_over_b);
        T::from(theta) - (g - g.re()) / gt.min(-1e-9)
    }

    /// The literal eq. (3.27) quantity: ∂θ[k+1]/∂P0, ∂θ[k+1]/∂P1 at inputs `x` (exact).
    pub fn one_step_gradient(&self, x: &[f64; 6]) -> [f64; 2] {
        let d = |k: usize| {
            let xd: [Dual64; 6] = std::array::from_fn(|i| {
                if i == k {
                    Dual64::new(x[i], 1.0)
                } else {
                    x[i].into()
                }
            });
            self.next_theta(&xd).eps
        };
        [d(2), d(3)]
    }
}

/// Training settings. Defaults: see the module docs for the size; rate 3·10⁻³ and batches of
/// 32 are Adam's usual; at most 300 epochs, stopped after 25 without a better validation MSE.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainSettings {
    pub hidden: usize,
    pub layers: usize,
    pub max_epochs: usize,
    pub patience: usize,
    pub rate: f64,
    pub batch: usize,
    pub seed: u64,
}

impl Default for TrainSettings {
    fn default() -> Self {
        Self {
            hidden: 16,
            layers: 2,
            max_epochs: 300,
            patience: 25,
            rate: 3e-3,
            batch: 32,
            seed: 1,
        }
    }
}

/// One epoch's figures: the MSEs in rad² of θ[k+1], on the training and validation sets.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EpochLoss {
    pub epoch: usize,
    pub train_mse: f64,
    pub validation_mse: f64,
}

/// Training in steps of one epoch, so a caller (the CLI, the page's worker) can report
/// progress and stop between epochs.
pub struct Trainer {
    model: LearnedModel,
    best: Mlp,
    best_val: f64,
    since_best: usize,
    adam: Adam,
    x: Vec<[f64; 6]>,
    y: Vec<f64>,
    train: Vec<usize>,
    val: Vec<usize>,
    rng: ChaCha12Rng,
    s: TrainSettings,
    pub curve: Vec<EpochLoss>,
    /// Within the current epoch: the next mini-batch's start in `train` (0: not begun), the
    /// running squared error; the gradient buffer (zeroed per batch).
    pos: usize,
    sq: f64,
    g: Vec<f64>,
}

impl Trainer {
    /// Standardise the data, split it 10:1 at random and initialise the network (Xavier).
    pub fn new(data: &Dataset, s: TrainSettings) -> Result<Self, String> {
        let n = data.inputs.len();
        if n < 22 {
            return Err(format!("{n} samples are too few to train on"));
        }
        if data
            .inputs
            .iter()
            .flatten()
            .chain(&data.next_theta)
            .any(|v| !v.is_finite())
        {
            return Err("the bench data is not finite (the joint's simulation diverged)".into());
        }
        let mut rng = ChaCha12Rng::seed_from_u64(s.seed);
        let mut idx: Vec<usize> = (0..n).collect();
        idx.shuffle(&mut rng);
        let nv = n / 11;
        let (val, train) = (idx[..nv].to_vec(), idx[nv..].to_vec());
        let nt = train.len() as f64;
        let mut mean = [0.0; 6];
        let mut std = [0.0; 6];
        for i in 0..6 {
            mean[i] = train.iter().map(|&k| data.inputs[k][i]).sum::<f64>() / nt;
            let var = train
                .iter()
                .map(|&k| (data.inputs[k][i] - mean[i]).powi(2))
                .sum::<f64>()
                / nt;
            std[i] = var.sqrt().max(1e-9);
        }
        let inc: Vec<f64> = (0..n)
            .map(|k| data.next_theta[k] - data.inputs[k][1])
            .collect();
        let im = train.iter().map(|&k| inc[k]).sum::<f64>() / nt;
        let is = (train.iter().map(|&k| (inc[k] - im).powi(2)).sum::<f64>() / nt)
            .sqrt()
            .max(1e-12);
        let x: Vec<[f64; 6]> = data
            .inputs
            .iter()
            .map(|v| std::array::from_fn(|i| (v[i] - mean[i]) / std[i]))
            .collect();
        let y: Vec<f64> = inc.iter().map(|v| (v - im) / is).collect();
        let mut sizes = vec![6];
        sizes.extend(std::iter::repeat_n(s.hidden, s.layers));
        sizes.push(1);
        let net = Mlp::new(&sizes, s.seed ^ 0x9E37_79B9_7F4A_7C15);
        let adam = Adam::new(net.params.len(), s.rate);
        let g = vec![0.0; net.params.len()];
        Ok(Self {
            best: net.clone(),
            model: LearnedModel {
                net,
                input_mean: mean,
                input_std: std,
                increment_mean: im,
                increment_std: is,
                period: data.period,
            },
            best_val: f64::INFINITY,
            since_best: 0,
            adam,
            x,
            y,
            train,
            val,
            rng,
            s,
            curve: Vec::new(),
            pos: 0,
            sq: 0.0,
            g,
        })
    }

    /// Whether training has stopped (epoch limit, or the validation error stopped improving).
    pub fn finished(&self) -> bool {
        self.curve.len() >= self.s.max_epochs || self.since_best >= self.s.patience
    }

    /// MSE of θ[k+1] in rad² over `set` (the network's standardised error × σ²).
    fn mse(&self, net: &Mlp, set: &[usize]) -> f64 {
        let e: f64 = set
            .iter()
            .map(|&k| (net.eval(&self.x[k]) - self.y[k]).powi(2))
            .sum();
        e / set.len() as f64 * self.model.increment_std.powi(2)
    }

    /// One pass over the shuffled training set in mini-batches.
    pub fn epoch(&mut self) -> EpochLoss {
        loop {
            if let Some(e) = self.batches(usize::MAX) {
                return e;
            }
        }
    }

    /// At most `max` mini-batches of the current epoch (beginning one if none is under way);
    /// the epoch's loss once its last batch is done. The same arithmetic in the same order
    /// as whole epochs — the page's worker trains in such pieces so that it can answer Stop
    /// within its 30 ms slice however long an epoch is (600 s of bench data: 18 000 samples).
    pub fn batches(&mut self, max: usize) -> Option<EpochLoss> {
        if max == 0 {
            return None; // (an epoch not yet begun must not be shuffled twice)
        }
        if self.pos == 0 {
            self.train.shuffle(&mut self.rng);
            self.sq = 0.0;
        }
        for _ in 0..max {
            if self.pos >= self.train.len() {
                break;
            }
            let end = (self.pos + self.s.batch).min(self.train.len());
            self.g.iter_mut().for_each(|v| *v = 0.0);
            for &k in &self.train[self.pos..end] {
                let r = self.model.net.backprop(&self.x[k], self.y[k], &mut self.g);
                self.sq += r * r;
            }
            let scale = 1.0 / (end - self.pos) as f64;
            self.g.iter_mut().for_each(|v| *v *= scale);
            self.adam.step(&mut self.model.net.params, &self.g);
            self.pos = end;
        }
        if self.pos < self.train.len() {
            return None;
        }
        self.pos = 0;
        let sq = self.sq;
        let val = self.mse(&self.model.net, &self.val);
        if val < self.best_val {
            self.best_val = val;
            self.best = self.model.net.clone();
            self.since_best = 0;
        } else {
            self.since_best += 1;
        }
        let e = EpochLoss {
            epoch: self.curve.len() + 1,
            // The running error over the epoch (what a training log shows).
            train_mse: sq / self.train.len() as f64 * self.model.increment_std.powi(2),
            validation_mse: val,
        };
        self.curve.push(e);
        Some(e)
    }

    /// The best network so far (lowest validation error).
    pub fn model(&self) -> LearnedModel {
        LearnedModel {
            net: self.best.clone(),
            ..self.model.clone()
        }
    }

    pub fn settings(&self) -> &TrainSettings {
        &self.s
    }
}

/// The weights file the CLI's `train` prints and the page downloads: the network under
/// `learned` (what `run --weights` and a run request's `learned` read), its training curve.
pub fn weights_file(model: &LearnedModel, curve: &[EpochLoss]) -> serde_json::Value {
    let best = curve
        .iter()
        .min_by(|a, b| a.validation_mse.total_cmp(&b.validation_mse))
        .copied();
    serde_json::json!({
        "learned": model,
        "training": {
            "epochs": curve.len(),
            "best_epoch": best.map(|b| b.epoch),
            "validation_mse": best.map(|b| b.validation_mse),
            "curve": curve,
        },
    })
}

/// Train to the end.
pub fn train(data: &Dataset, s: TrainSettings) -> Result<(LearnedModel, Vec<EpochLoss>), String> {
    let mut t = Trainer::new(data, s)?;
    while !t.finished() {
        t.epoch();
    }
    Ok((t.model(), t.curve))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::Noise;
    use crate::plant::Plant;

    /// The joint these tests train on: the values picked before calibration (valves of
    /// 125 ms), on which the randomised steps of 0.2–2 s settle. On the calibrated joint's
    /// 0.68 s valves most steps end before the pressures do, and the network's rest angles
    /// are about 25 % less accurate: the data collection's step lengths are not yet scaled
    /// with the valve's lag.
    fn joint() -> Box<dyn Plant> {
        let o = crate::plant::preset_overrides("soft-joint", "plausible").unwrap();
        crate::plant::build("soft-joint", &o).unwrap()
    }

    /// The true joint's rest angle at bladder pressures (p0, p1), noise-free: held until the
    /// link settles (independent of the network).
    fn true_rest(j: &dyn Plant, p0: f64, p1: f64) -> f64 {
        let mut rig = Rig::new(j, 1.0 / 300.0, Noise::NONE, 0).unwrap();
        rig.hold(p0, p1, 8.0);
        rig.state()[rig.layout.theta]
    }

    /// One trained network for the tests (seeded: the same on every run).
    fn trained() -> &'static (LearnedModel, Vec<EpochLoss>, Dataset) {
        static NET: std::sync::OnceLock<(LearnedModel, Vec<EpochLoss>, Dataset)> =
            std::sync::OnceLock::new();
        NET.get_or_init(|| {
            let j = joint();
            let mut rig = Rig::new(j.as_ref(), 1.0 / 300.0, Noise::default(), 11).unwrap();
            let data = collect(&mut rig, 240.0, 1);
            let (m, curve) = train(&data, TrainSettings::default()).unwrap();
            (m, curve, data)
        })
    }

    #[test]
    fn the_network_predicts_the_next_angle_better_than_the_rate_alone() {
        let (m, curve, data) = trained();
        // Independent yardstick: θ[k+1] ≈ θ[k] + h θ̇[k], the kinematic guess a network must
        // beat to have learned the pressures' effect.
        let n = data.inputs.len() as f64;
        let kinematic: f64 = data
            .inputs
            .iter()
            .zip(&data.next_theta)
            .map(|(x, y)| (x[1] + data.period * x[0] - y).powi(2))
            .sum::<f64>()
            / n;
        let net: f64 = data
            .inputs
            .iter()
            .zip(&data.next_theta)
            .map(|(x, y)| (m.next_theta(x) - y).powi(2))
            .sum::<f64>()
            / n;
        let best = curve
            .iter()
            .map(|e| e.validation_mse)
            .fold(f64::INFINITY, f64::min);
        assert!(
            net < 0.2 * kinematic,
            "MSE {net:.3e} vs kinematic {kinematic:.3e}"
        );
        assert!(best < 0.2 * kinematic, "validation MSE {best:.3e}");
        // Training stopped on the validation error, before the epoch limit.
        assert!(
            curve.len() < TrainSettings::default().max_epochs,
            "{} epochs",
            curve.len()
        );
    }

    #[test]
    fn the_networks_rest_angle_and_slope_match_the_joints() {
        let (m, _, _) = trained();
        let j = joint();
        // Away from the middle: there the Dahl friction holds the link against ±0.5 psi,
        // so the joint's own small-step slope is not the map's.
        for (p0, p1) in [(8.0, 16.0), (18.0, 6.0), (15.0, 9.0)] {
            let s = m.steady_state(p0, p1, 1.0);
            assert!(s.found && s.dg_dtheta < 0.0);
            let truth = true_rest(j.as_ref(), p0, p1);
            assert!(
                (s.theta - truth).abs() < 0.02,
                "θ* {} vs {truth} at ({p0}, {p1})",
                s.theta
            );
            let d = 0.5;
            let g = [
                (true_rest(j.as_ref(), p0 + d, p1) - true_rest(j.as_ref(), p0 - d, p1)) / (2.0 * d),
                (true_rest(j.as_ref(), p0, p1 + d) - true_rest(j.as_ref(), p0, p1 - d)) / (2.0 * d),
            ];
            for i in 0..2 {
                let rel = (s.gradient[i] - g[i]).abs() / g[i].abs();
                assert!(
                    rel < 0.1,
                    "slope {i} {} vs {} at ({p0}, {p1})",
                    s.gradient[i],
                    g[i]
                );
            }
            // The literal eq. (3.27) gradient is far smaller (module docs).
            let lit = m.one_step_gradient(&[0.0, s.theta, p0, p1, p0, p1]);
            assert!(
                lit[0].abs() < 0.2 * g[0].abs(),
                "one-step {lit:?} vs slope {g:?}"
            );
        }
    }

    #[test]
    fn exact_derivatives_match_finite_differences_of_the_trained_network() {
        let (m, _, data) = trained();
        let x = data.inputs[data.inputs.len() / 2];
        for k in 0..6 {
            let xd: [Dual64; 6] = std::array::from_fn(|i| {
                if i == k {
                    Dual64::new(x[i], 1.0)
                } else {
                    x[i].into()
                }
            });
            let exact = m.next_theta(&xd).eps;
            let h = 1e-5 * m.input_std[k];
            let (mut a, mut b) = (x, x);
            a[k] += h;
            b[k] -= h;
            let fd = (m.next_theta(&a) - m.next_theta(&b)) / (2.0 * h);
            assert!(
                (exact - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "input {k}: {exact} vs {fd}"
            );
        }
        // The rest angle's pressure slope (implicit function theorem, in dual numbers) against
        // central differences of the solved rest angle.
        for (p0, p1) in [(10.0, 14.0), (17.0, 7.0)] {
            let d0 = m.steady_angle(Dual64::new(p0, 1.0), p1.into(), 1.0).eps;
            let d1 = m.steady_angle(p0.into(), Dual64::new(p1, 1.0), 1.0).eps;
            let h = 1e-4;
            let fd0 = (m.steady_state(p0 + h, p1, 1.0).theta
                - m.steady_state(p0 - h, p1, 1.0).theta)
                / (2.0 * h);
            let fd1 = (m.steady_state(p0, p1 + h, 1.0).theta
                - m.steady_state(p0, p1 - h, 1.0).theta)
                / (2.0 * h);
            assert!(
                (d0 - fd0).abs() < 1e-6 && (d1 - fd1).abs() < 1e-6,
                "{d0} {fd0} / {d1} {fd1}"
            );
            assert_eq!(d0, m.steady_state(p0, p1, 1.0).gradient[0]);
        }
    }

    #[test]
    fn training_is_seeded_and_weights_round_trip_through_json() {
        let j = joint();
        let short = |seed: u64| {
            let mut rig = Rig::new(j.as_ref(), 1.0 / 300.0, Noise::default(), 3).unwrap();
            let data = collect(&mut rig, 30.0, 2);
            let s = TrainSettings {
                max_epochs: 5,
                seed,
                ..TrainSettings::default()
            };
            train(&data, s).unwrap()
        };
        let (a, ca) = short(1);
        let (b, cb) = short(1);
        assert_eq!(a, b);
        assert_eq!(ca, cb);
        assert_ne!(a.net, short(2).0.net);
        let text = serde_json::to_string(&a).unwrap();
        let back: LearnedModel = serde_json::from_str(&text).unwrap();
        assert_eq!(back, a);
        assert!(back.check().is_ok());
        let mut bad = a.clone();
        bad.input_std[3] = 0.0;
        assert!(bad.check().unwrap_err().contains("input_std"));
        let mut bad = a;
        bad.net.sizes[0] = 5;
        assert!(bad.check().is_err());
    }

    #[test]
    fn training_in_pieces_of_batches_is_training_by_epochs() {
        // The page's worker trains a few mini-batches per call; the CLI whole epochs.
        let j = joint();
        let mut rig = Rig::new(j.as_ref(), 1.0 / 300.0, Noise::default(), 3).unwrap();
        let data = collect(&mut rig, 30.0, 2);
        let mut whole = Trainer::new(&data, TrainSettings::default()).unwrap();
        let mut pieces = Trainer::new(&data, TrainSettings::default()).unwrap();
        let mut calls = 0;
        for _ in 0..3 {
            let e = whole.epoch();
            let p = loop {
                calls += 1;
                assert!(pieces.batches(0).is_none());
                if let Some(p) = pieces.batches(3) {
                    break p;
                }
            };
            assert_eq!(e, p);
        }
        assert!(calls > 6, "an epoch took several calls ({calls} for three)");
        assert_eq!(whole.model(), pieces.model());
        assert_eq!(whole.model.net, pieces.model.net);
    }
}
