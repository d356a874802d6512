//! Tuning: an optimiser searches controller (or any numeric) parameters for the smallest
//! objective over closed-loop runs — paper 2's PSO over η, paper 4's Nelder–Mead over the MPC
//! weights.
//!
//! The optimisers propose batches of candidates ([`Tuner::ask`]); the caller evaluates them
//! however it likes — threads in the CLI ([`crate::parallel`]), a pool of Web Workers in the
//! page — and hands the costs back in candidate order ([`Tuner::tell`]). The optimiser never
//! sees threads, and every candidate's run uses the base configuration's own seed (common
//! random numbers: candidates are compared under the same noise), so the result is the same
//! for any number of threads or workers, natively and in wasm.
//!
//! A candidate whose run cannot be built (a design that fails for those parameters), that
//! diverges, or whose objective cannot be measured gets a finite penalty, marked in the
//! history, never NaN: 3·10⁹ for an invalid configuration, 2.5·10⁹ for an unmeasurable
//! objective, and 10⁹·(2 − t/T) for a run that diverged at t of T, so that among failures
//! the one that survived longer ranks better (Nelder–Mead needs an ordering to move on).
//! Objectives of working runs must therefore stay below 10⁹ to be told from penalties.

pub mod nelder_mead;
pub mod objective;
pub mod pso;
pub mod space;

use crate::config::RunConfig;
use crate::params::ConfigError;
use crate::sim::{settings::Timing, Status};
use nelder_mead::{NelderMead, NmSettings};
use objective::Objective;
use pso::{Pso, PsoSettings};
use serde_json::{json, Value};
use space::Space;

crate::choice! {
    /// The optimiser.
    pub enum Method {
        /// Particle swarm, paper 2's Algorithm 1.
        Pso = "pso",
        /// Nelder–Mead simplex, as paper 4 section 6.2 (MATLAB's fminsearch).
        NelderMead = "nelder-mead",
    }
}

/// Penalty of a candidate whose configuration is invalid.
pub const PENALTY_INVALID: f64 = 3e9;
/// Penalty of a candidate whose objective cannot be measured (or is not finite).
pub const PENALTY_UNMEASURABLE: f64 = 2.5e9;
/// Scale of the penalty of a diverged run: 10⁹·(2 − t/T).
pub const PENALTY_DIVERGED: f64 = 1e9;

/// The default first step of Nelder–Mead's initial simplex, as a fraction of each unit range
/// (fminsearch steps 5 % of the starting value; here the user gives a range, so 5 % of it).
pub const NM_INITIAL_STEP: f64 = 0.05;

/// What a user asks for.
#[derive(Clone, Debug)]
pub struct TuneRequest {
    pub config: RunConfig,
    pub method: Method,
    /// `KEY=LO:HI[:log]` per searched parameter.
    pub params: Vec<String>,
    pub objective: String,
    /// PSO iterations (default 100) or Nelder–Mead iterations (default 200 per parameter).
    pub iterations: Option<usize>,
    /// PSO swarm size (default 10).
    pub agents: Option<usize>,
    /// Nelder–Mead's initial simplex step as a fraction of each range, (0, 0.5] (default
    /// [`NM_INITIAL_STEP`]). A rugged objective (a limit cycle that some weights break and
    /// others do not) needs a wider first simplex to see past the basin it starts in.
    pub initial_step: Option<f64>,
    /// PSO's random seed (the runs keep the configuration's own `sim.seed`).
    pub seed: u64,
}

/// The cost of one candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub cost: f64,
    /// Why the cost is a penalty, if it is.
    pub penalty: Option<String>,
}

/// Run one candidate to the end and price it (pure: the same configuration gives the same
/// evaluation on any thread and in wasm).
pub fn evaluate(cfg: &RunConfig, objective: &Objective) -> Evaluation {
    let built = cfg.build().map(|mut sim| {
        // The objective reads no wall-clock times: charge work, skip the clock.
        sim.charge_work_unless_deadline();
        sim.run();
        crate::report::RunResult::from_simulation(cfg.clone(), sim)
    });
    let r = match built {
        Ok(r) => r,
        Err(e) => {
            return Evaluation {
                cost: PENALTY_INVALID,
                penalty: Some(format!("invalid: {e}")),
            }
        }
    };
    if let Status::Diverged { t, reason } = &r.status {
        let total = r.params["sim"]["duration"]
            .as_f64()
            .unwrap_or(*t)
            .max(1e-12);
        return Evaluation {
            cost: PENALTY_DIVERGED * (2.0 - (t / total).clamp(0.0, 1.0)),
            penalty: Some(format!("diverged at t = {t:.4} s: {reason}")),
        };
    }
    match objective.value(&r.metrics, &r.names.input, &r.params) {
        Ok(c) if c.is_finite() => Evaluation {
            cost: c,
            penalty: None,
        },
        Ok(c) => Evaluation {
            cost: PENALTY_UNMEASURABLE,
            penalty: Some(format!("objective is {c}")),
        },
        Err(m) => Evaluation {
            cost: PENALTY_UNMEASURABLE,
            penalty: Some(m),
        },
    }
}

/// How a caller evaluates a batch of independent jobs, results in job order: threads natively
/// ([`crate::parallel`]), in order where there are none ([`InOrder`]). The core hands out
/// batches and takes results back in order, so the numbers do not depend on it.
pub trait Batch {
    fn map<T: Sync, R: Send>(&self, jobs: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R>;
}

/// Every job in turn on this thread.
pub struct InOrder;

impl Batch for InOrder {
    fn map<T: Sync, R: Send>(&self, jobs: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
        jobs.iter().map(f).collect()
    }
}

/// Several searches side by side: each round asks every unfinished tuner for its candidates,
/// evaluates them all as one batch, and tells each tuner its own costs. Each tuner sees only
/// its candidates' costs, in its order, so every search ends as it would alone (paper 4's
/// two Nelder–Mead searches, one candidate or two a round each, keep two threads busy).
pub fn run_together(tuners: &mut [Tuner], batch: &impl Batch) {
    loop {
        let asks: Vec<(usize, Vec<RunConfig>)> = tuners
            .iter_mut()
            .enumerate()
            .filter_map(|(i, t)| t.ask().map(|c| (i, c)))
            .collect();
        if asks.is_empty() {
            break;
        }
        let jobs: Vec<(usize, &RunConfig)> = asks
            .iter()
            .flat_map(|(i, cs)| cs.iter().map(move |c| (*i, c)))
            .collect();
        let objectives: Vec<Objective> = tuners.iter().map(|t| t.objective().clone()).collect();
        let evals = batch.map(&jobs, |(i, c)| evaluate(c, &objectives[*i]));
        let mut at = 0;
        for (i, cs) in &asks {
            tuners[*i].tell(&evals[at..at + cs.len()]);
            at += cs.len();
        }
    }
}

/// One row of the convergence history.
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryEntry {
    pub iteration: usize,
    pub best_cost: f64,
    pub best_params: Vec<f64>,
    /// Evaluations so far.
    pub evaluations: usize,
    /// Mean cost of this iteration's candidates that were not penalised.
    pub mean_cost: Option<f64>,
    /// This iteration's penalised candidates.
    pub penalized: usize,
    /// Nelder–Mead's step (reflection, expansion, …).
    pub action: Option<String>,
}

enum Opt {
    Pso(Box<Pso>),
    Nm(Box<NelderMead>),
}

/// A tuning run in progress.
pub struct Tuner {
    base: RunConfig,
    space: Space,
    objective: Objective,
    method: Method,
    settings: Value,
    opt: Opt,
    /// Unit-cube points of the last ask.
    pending: Vec<Vec<f64>>,
    history: Vec<HistoryEntry>,
    evaluations: usize,
    iter_costs: Vec<f64>,
    iter_penalized: usize,
    stopped: bool,
}

/// Nelder–Mead works in z with u = (sin z + 1)/2, so any z lies inside the bounds.
fn z_of(u: f64) -> f64 {
    crate::math::asin((2.0 * u - 1.0).clamp(-1.0, 1.0))
}
fn u_of(z: f64) -> f64 {
    (crate::math::sin(z) + 1.0) * 0.5
}

impl Tuner {
    /// Check everything (the base run builds, every range, the objective) and set up.
    pub fn new(req: TuneRequest) -> Result<Self, ConfigError> {
        let objective = Objective::parse(&req.objective)?;
        let sim = req.config.build()?;
        if sim.settings().deadline && sim.settings().timing == Timing::Wall {
            return Err(ConfigError::new(
                "sim.deadline",
                "with sim.timing=wall a late solve depends on this machine's load, so runs are not reproducible; set sim.timing=iterations to tune with deadlines",
            ));
        }
        drop(sim);
        let space = Space::parse(&req.params, &req.config)?;
        let n = space.len();
        let params: Vec<Value> = space
            .dims
            .iter()
            .map(|d| json!({"name": d.name, "key": d.key, "lo": d.lo, "hi": d.hi,
                "scale": if d.log { "log" } else { "linear" }, "integer": d.integer, "start": d.start}))
            .collect();
        let base = json!({"plant": req.config.plant, "controller": req.config.controller,
            "scenario": req.config.scenario, "set": req.config.set});
        let check = |field: &str, v: usize, lo: usize, hi: usize| {
            if v < lo || v > hi {
                Err(ConfigError::new(
                    field,
                    format!("{v} is outside the valid range [{lo}, {hi}]"),
                ))
            } else {
                Ok(v)
            }
        };
        let (opt, settings) = match req.method {
            Method::Pso => {
                if req.initial_step.is_some() {
                    return Err(ConfigError::new(
                        "--initial-step",
                        "the swarm has no simplex; --initial-step is for nelder-mead",
                    ));
                }
                let s = PsoSettings {
                    agents: check("--agents", req.agents.unwrap_or(10), 1, 10_000)?,
                    iterations: check("--iterations", req.iterations.unwrap_or(100), 1, 100_000)?,
                    seed: req.seed,
                    ..Default::default()
                };
                let j = json!({"iterations": s.iterations, "agents": s.agents, "seed": s.seed,
                    "w_max": s.w_max, "w_min": s.w_min, "c1": s.c1, "c2": s.c2,
                    "initial_velocity": 0.0, "velocity_limit": "the full range of each parameter",
                    "bounds": "absorbing: a position leaving the range is put on it and that velocity component zeroed",
                    "params": params, "base": base});
                (Opt::Pso(Box::new(Pso::new(n, s))), j)
            }
            Method::NelderMead => {
                if req.agents.is_some() {
                    return Err(ConfigError::new(
                        "--agents",
                        "Nelder–Mead has no swarm; --agents is for pso",
                    ));
                }
                let s = NmSettings {
                    max_iterations: check(
                        "--iterations",
                        req.iterations.unwrap_or(200 * n),
                        1,
                        1_000_000,
                    )?,
                    ..Default::default()
                };
                let step = match req.initial_step {
                    None => NM_INITIAL_STEP,
                    Some(h) if h > 0.0 && h <= 0.5 => h,
                    Some(h) => {
                        return Err(ConfigError::new(
                            "--initial-step",
                            format!("{h} is outside the valid range (0, 0.5] (a fraction of each parameter's range)"),
                        ))
                    }
                };
                let u0: Vec<f64> = space.dims.iter().map(|d| d.unit(d.start)).collect();
                let mut simplex = vec![u0.iter().map(|&u| z_of(u)).collect::<Vec<f64>>()];
                for i in 0..n {
                    let mut u = u0.clone();
                    u[i] = if u[i] + step <= 1.0 {
                        u[i] + step
                    } else {
                        u[i] - step
                    };
                    simplex.push(u.iter().map(|&u| z_of(u)).collect());
                }
                let j = json!({"iterations": s.max_iterations, "alpha": s.alpha, "gamma": s.gamma,
                    "rho": s.rho, "sigma": s.sigma, "tol_x": s.tol_x, "tol_f": s.tol_f,
                    "initial_step": step,
                    "coordinates": "z with u = (sin z + 1)/2, u the position in each range (log10 for log scales)",
                    "start": "the base configuration's values", "params": params, "base": base});
                (Opt::Nm(Box::new(NelderMead::new(simplex, s))), j)
            }
        };
        Ok(Self {
            base: req.config,
            space,
            objective,
            method: req.method,
            settings,
            opt,
            pending: Vec::new(),
            history: Vec::new(),
            evaluations: 0,
            iter_costs: Vec::new(),
            iter_penalized: 0,
            stopped: false,
        })
    }

    pub fn objective(&self) -> &Objective {
        &self.objective
    }

    pub fn space(&self) -> &Space {
        &self.space
    }

    /// The next candidates as runs, or `None` when the search is over.
    pub fn ask(&mut self) -> Option<Vec<RunConfig>> {
        if self.stopped {
            return None;
        }
        let pts = match &mut self.opt {
            Opt::Pso(p) => p.ask()?,
            Opt::Nm(nm) => nm
                .ask()?
                .into_iter()
                .map(|z| z.into_iter().map(u_of).collect())
                .collect(),
        };
        let cfgs = pts
            .iter()
            .map(|u| self.space.config(&self.base, u))
            .collect();
        self.pending = pts;
        Some(cfgs)
    }

    /// Evaluations of the last ask's candidates, in order.
    pub fn tell(&mut self, evals: &[Evaluation]) {
        assert_eq!(
            evals.len(),
            self.pending.len(),
            "one evaluation per candidate"
        );
        self.pending.clear();
        self.evaluations += evals.len();
        for e in evals {
            if e.penalty.is_some() {
                self.iter_penalized += 1;
            } else {
                self.iter_costs.push(e.cost);
            }
        }
        let costs: Vec<f64> = evals.iter().map(|e| e.cost).collect();
        let (done, iteration, action) = match &mut self.opt {
            Opt::Pso(p) => (p.tell(&costs), p.iteration(), None),
            Opt::Nm(nm) => {
                let d = nm.tell(&costs);
                (d, nm.iteration(), Some(format!("{:?}", nm.last_action())))
            }
        };
        if done {
            let (best_params, best_cost) = self.best();
            let n = self.iter_costs.len();
            self.history.push(HistoryEntry {
                iteration,
                best_cost,
                best_params,
                evaluations: self.evaluations,
                mean_cost: (n > 0).then(|| self.iter_costs.iter().sum::<f64>() / n as f64),
                penalized: self.iter_penalized,
                action,
            });
            self.iter_costs.clear();
            self.iter_penalized = 0;
        }
    }

    /// End the search now (the page's Stop); the best so far stands.
    pub fn stop(&mut self) {
        self.stopped = true;
    }

    /// Best parameter values so far and their cost.
    pub fn best(&self) -> (Vec<f64>, f64) {
        match &self.opt {
            Opt::Pso(p) => {
                let (u, c) = p.best();
                (self.space.values(u), c)
            }
            Opt::Nm(nm) => {
                let (z, c) = nm.best();
                let u: Vec<f64> = z.iter().map(|&z| u_of(z)).collect();
                (self.space.values(&u), c)
            }
        }
    }

    /// The best run's configuration.
    pub fn best_config(&self) -> RunConfig {
        let mut c = self.base.clone();
        c.set.extend(self.space.assignments(&self.best().0));
        c
    }

    pub fn history(&self) -> &[HistoryEntry] {
        &self.history
    }

    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    fn status(&self) -> &'static str {
        match &self.opt {
            _ if self.stopped => "stopped",
            Opt::Nm(nm) if nm.converged() => "converged",
            Opt::Nm(_) => "iteration limit",
            Opt::Pso(_) => "finished",
        }
    }

    /// Ask, evaluate with `eval` (which returns one evaluation per configuration, in order),
    /// tell, until the search ends.
    pub fn run_with(&mut self, mut eval: impl FnMut(&[RunConfig]) -> Vec<Evaluation>) {
        while let Some(cfgs) = self.ask() {
            let e = eval(&cfgs);
            self.tell(&e);
        }
    }

    fn named(&self, x: &[f64]) -> Value {
        Value::Object(
            self.space
                .dims
                .iter()
                .zip(x)
                .map(|(d, v)| (d.name.clone(), json!(v)))
                .collect(),
        )
    }

    /// The CLI's output: `{method, settings, objective, best: {params, set, cost}, history,
    /// evaluations, status}`.
    pub fn report(&self) -> Value {
        let (bx, bc) = self.best();
        json!({
            "method": self.method.as_str(),
            "settings": self.settings,
            "objective": self.objective.to_json(),
            "best": {"params": self.named(&bx), "set": self.space.assignments(&bx), "cost": bc},
            "history": self.history.iter().map(|h| json!({
                "iteration": h.iteration, "best_cost": h.best_cost, "best_params": self.named(&h.best_params),
                "evaluations": h.evaluations, "mean_cost": h.mean_cost, "penalized": h.penalized, "action": h.action,
            })).collect::<Vec<_>>(),
            "evaluations": self.evaluations,
            "status": self.status(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(method: Method, params: &[&str], objective: &str, iterations: usize) -> TuneRequest {
        TuneRequest {
            config: RunConfig::new("soft-joint", "pid", "step").with("sim.duration", "2"),
            method,
            params: params.iter().map(|s| s.to_string()).collect(),
            objective: objective.into(),
            iterations: Some(iterations),
            agents: (method == Method::Pso).then_some(4),
            initial_step: None,
            seed: 7,
        }
    }

    fn serial(t: &mut Tuner) {
        let obj = t.objective().clone();
        t.run_with(|cfgs| cfgs.iter().map(|c| evaluate(c, &obj)).collect());
    }

    #[test]
    fn best_cost_is_the_objective_of_a_plain_run_with_best_set() {
        for m in [Method::Pso, Method::NelderMead] {
            let mut t = Tuner::new(req(
                m,
                &["controller.kp=0.5:40:log", "controller.kd=0:2"],
                "ise,input_energy:0.001",
                6,
            ))
            .unwrap();
            serial(&mut t);
            let rep = t.report();
            let cfg = t.best_config();
            let r = crate::report::run(cfg).unwrap();
            let again = t
                .objective()
                .value(&r.metrics, &r.names.input, &r.params)
                .unwrap();
            assert_eq!(rep["best"]["cost"].as_f64().unwrap(), again, "{m:?}");
            // The history's best never increases and ends at best.
            let h = t.history();
            assert!(h.windows(2).all(|w| w[1].best_cost <= w[0].best_cost));
            assert_eq!(h.last().unwrap().best_cost, again);
            // And tuning improved on where it started: Nelder–Mead starts at the configured
            // gains, the swarm at its random initial agents.
            let start = match m {
                Method::NelderMead => {
                    evaluate(
                        &RunConfig::new("soft-joint", "pid", "step").with("sim.duration", "2"),
                        t.objective(),
                    )
                    .cost
                }
                Method::Pso => h[0].best_cost,
            };
            assert!(again < start, "{m:?}: {again} vs start {start}");
        }
    }

    #[test]
    fn failures_get_finite_marked_penalties() {
        // Per-joint PID cannot hold the upright pendulum: every candidate falls.
        let base = RunConfig::new("triple-pendulum", "pid", "regulate").with("sim.duration", "2");
        let mut t = Tuner::new(TuneRequest {
            config: base.clone(),
            method: Method::Pso,
            params: vec!["controller.kp=0.1:100:log".into()],
            objective: "itae".into(),
            iterations: Some(2),
            agents: Some(3),
            initial_step: None,
            seed: 3,
        })
        .unwrap();
        serial(&mut t);
        let h = t.history();
        assert_eq!(
            h.iter().map(|e| e.penalized).sum::<usize>(),
            9,
            "every candidate fell"
        );
        assert!(h.iter().all(|e| e.mean_cost.is_none()));
        let best = t.report()["best"]["cost"].as_f64().unwrap();
        assert!(
            best > PENALTY_DIVERGED && best < 2.0 * PENALTY_DIVERGED,
            "{best}"
        );
        // The penalty ranks by survival: falling at t = 1.721 s of 2 s.
        let e = evaluate(&base, &Objective::parse("itae").unwrap());
        assert!(
            e.penalty
                .as_deref()
                .unwrap_or("")
                .contains("diverged at t = 1.7210 s"),
            "{e:?}"
        );
        assert_eq!(e.cost, PENALTY_DIVERGED * (2.0 - 1.721 / 2.0));
        // An invalid candidate configuration is priced too.
        let bad = evaluate(
            &base.clone().with("plant.i1", "-1"),
            &Objective::parse("itae").unwrap(),
        );
        assert_eq!(bad.cost, PENALTY_INVALID);
        assert!(bad.penalty.unwrap().contains("plant.i1"));
    }

    #[test]
    fn bad_requests_name_the_field() {
        let mut r = req(Method::Pso, &["controller.kp=1:10"], "ise", 2);
        r.config = r.config.with("sim.deadline", "true");
        assert_eq!(Tuner::new(r).err().unwrap().field, "sim.deadline");
        let r = req(Method::Pso, &["controller.kp=1:10"], "rise", 2);
        assert_eq!(Tuner::new(r).err().unwrap().field, "objective");
        let mut r = req(Method::NelderMead, &["controller.kp=1:10"], "ise", 2);
        r.agents = Some(3);
        assert_eq!(Tuner::new(r).err().unwrap().field, "--agents");
        let mut r = req(Method::NelderMead, &["controller.kp=1:10"], "ise", 2);
        r.initial_step = Some(0.6);
        assert_eq!(Tuner::new(r).err().unwrap().field, "--initial-step");
        let mut r = req(Method::Pso, &["controller.kp=1:10"], "ise", 2);
        r.initial_step = Some(0.1);
        assert_eq!(Tuner::new(r).err().unwrap().field, "--initial-step");
        let r = req(Method::Pso, &[], "ise", 2);
        assert_eq!(Tuner::new(r).err().unwrap().field, "--param");
        let r = req(Method::Pso, &["controller.kp=1:10"], "ise", 0);
        assert_eq!(Tuner::new(r).err().unwrap().field, "--iterations");
    }
}
