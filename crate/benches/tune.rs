//! Tuning throughput natively: closed-loop evaluations per second of a PSO run with 1 and 2
//! threads (`tune` evaluates each iteration's candidates in parallel). Goal: 2 threads at
//! least 1.6× faster than 1 on a 2-core machine. The page's figures (1 and 2 workers) come
//! from `tests/bench_tune_page.mjs`, which `cargo xtask bench` runs after this.

use control_playground::config::RunConfig;
use control_playground::parallel;
use control_playground::tune::{evaluate, Method, TuneRequest, Tuner};
use web_time::Instant;

fn main() {
    let cases = [
        (
            "soft-joint PID, paper 4 step sequence (20 s)",
            RunConfig::new("soft-joint", "pid", "step-sequence").with("sim.duration", "20"),
            vec!["controller.kp=1:50:log", "controller.kd=0:3"],
            "paper4-eq6.7",
        ),
        (
            "triple-pendulum LQR, paper 2 regulation (5 s)",
            RunConfig::new("triple-pendulum", "lqr", "regulate"),
            vec!["controller.q_pos=1:1e4:log", "controller.r=1e-3:10:log"],
            "paper2-eq49",
        ),
    ];
    println!("tuning throughput (PSO, 10 agents × 10 iterations = 110 closed-loop runs, best of 3), native");
    for (name, cfg, params, objective) in cases {
        let mut rates = Vec::new();
        let mut results = Vec::new();
        for threads in [1usize, 2] {
            // Best of three: this machine's other load only ever slows a repetition down.
            let mut best_rate = 0.0f64;
            for _ in 0..3 {
                let mut tuner = Tuner::new(TuneRequest {
                    config: cfg.clone(),
                    method: Method::Pso,
                    params: params.iter().map(|s| s.to_string()).collect(),
                    objective: objective.into(),
                    iterations: Some(10),
                    agents: Some(10),
                    initial_step: None,
                    seed: 1,
                })
                .expect("valid tuning request");
                let obj = tuner.objective().clone();
                let t0 = Instant::now();
                tuner.run_with(|c| parallel::map(c, threads, |c| evaluate(c, &obj)));
                let secs = t0.elapsed().as_secs_f64();
                best_rate = best_rate.max(tuner.evaluations() as f64 / secs);
                results.push(tuner.report()["best"].clone());
            }
            rates.push(best_rate);
        }
        assert!(
            results.windows(2).all(|w| w[0] == w[1]),
            "the thread count changed the result"
        );
        let speedup = rates[1] / rates[0];
        println!(
            "  {name}: 1 thread {:.1} runs/s, 2 threads {:.1} runs/s, speed-up {speedup:.2}× (goal ≥ 1.6×: {})",
            rates[0],
            rates[1],
            if speedup >= 1.6 { "met" } else { "NOT met" }
        );
    }

    paper2_pso();
    paper4_tuning();
}

/// Paper 2's whole PSO (`paper2-pso`: Table 2's 10 agents × 100 iterations = 1 010 runs of
/// 10 s of the pendulum under H∞/SMC) with 1 and 2 threads. Goal: under 10 s on this 2-core
/// machine (the page's figure, with 1 and 2 workers, is `tests/bench_tune_page.mjs`'s).
fn paper2_pso() {
    let exp = control_playground::experiments::find("paper2-pso").expect("registered");
    println!("paper 2's PSO of η (paper2-pso: 10 agents × 100 iterations = 1 010 closed-loop runs), native");
    let mut secs = Vec::new();
    let mut best = Vec::new();
    for threads in [1usize, 2] {
        let req = control_playground::experiments::tune_requests(exp, &[])
            .expect("valid")
            .remove(0);
        let mut tuner = Tuner::new(req).expect("valid tuning request");
        let obj = tuner.objective().clone();
        let t0 = Instant::now();
        tuner.run_with(|c| parallel::map(c, threads, |c| evaluate(c, &obj)));
        secs.push(t0.elapsed().as_secs_f64());
        best.push(tuner.report()["best"].clone());
        println!(
            "  {threads} thread{}: {:.2} s ({} runs, {:.0} runs/s; goal < 10 s: {})",
            if threads > 1 { "s" } else { "" },
            secs[secs.len() - 1],
            tuner.evaluations(),
            tuner.evaluations() as f64 / secs[secs.len() - 1],
            if secs[secs.len() - 1] < 10.0 {
                "met"
            } else {
                "NOT met"
            }
        );
    }
    assert_eq!(best[0], best[1], "the thread count changed the result");
    println!(
        "  speed-up {:.2}× over one thread; best {}",
        secs[0] / secs[1],
        best[0]
    );
}

/// Paper 4's two Nelder–Mead searches over W (`paper4-tuning`, section 6.3) in full, on 2
/// threads: eq. (6.7) at the hand-tuned W and at the optimum, runs and time per search.
fn paper4_tuning() {
    let exp = control_playground::experiments::find("paper4-tuning").expect("registered");
    println!("paper 4's automatic tuning (paper4-tuning: Nelder–Mead over W = [Q, R, S] on eq. 6.7, 50 s step sequence per run), native, 2 threads");
    for (t, req) in exp
        .tuning
        .iter()
        .zip(control_playground::experiments::tune_requests(exp, &[]).expect("valid"))
    {
        let base = req.config.clone();
        let mut tuner = Tuner::new(req).expect("valid tuning request");
        let obj = tuner.objective().clone();
        let start = evaluate(&base, &obj).cost;
        let t0 = Instant::now();
        tuner.run_with(|c| parallel::map(c, 2, |c| evaluate(c, &obj)));
        let secs = t0.elapsed().as_secs_f64();
        let rep = tuner.report();
        let reached = rep["history"]
            .as_array()
            .and_then(|h| h.iter().find(|e| e["best_cost"] == rep["best"]["cost"]))
            .map_or(serde_json::Value::Null, |e| e["iteration"].clone());
        println!(
            "  {}: eq. (6.7) {start:.2} at the hand-tuned W → {:.2} (reached at iteration {reached}) at {}; {} runs in {secs:.1} s",
            t.label,
            rep["best"]["cost"].as_f64().unwrap_or(f64::NAN),
            rep["best"]["params"],
            tuner.evaluations()
        );
    }
}
