//! Real-time factor of each plant with its baseline controller: simulated seconds per wall
//! second, natively. Goal: ≥ 1000× real time. Prints one line per plant.

use control_playground::config::RunConfig;
use web_time::Instant;

fn main() {
    let cases = [
        ("hybrid-pam", "pid", "sine"),
        ("triple-pendulum", "lqr", "regulate"),
        ("scara", "ctc-pd", "line"),
        ("soft-joint", "pid", "step-sequence"),
        ("soft-arm", "pid", "multi-step"),
        ("direct-drive", "ctc-pd", "multi-step"),
    ];
    println!(
        "{:<16} {:<8} {:<14} {:>10} {:>10} {:>14}",
        "plant", "control", "scenario", "sim [s]", "wall [ms]", "x real time"
    );
    for (p, c, s) in cases {
        let cfg = RunConfig::new(p, c, s);
        // Build outside the timed region (controller design, trim), then time the run.
        let mut best = f64::INFINITY;
        let mut simulated = 0.0;
        for _ in 0..3 {
            let mut sim = cfg.build().expect("baseline configuration is valid");
            let t0 = Instant::now();
            sim.run();
            best = best.min(t0.elapsed().as_secs_f64());
            simulated = sim.time();
        }
        println!(
            "{:<16} {:<8} {:<14} {:>10.1} {:>10.2} {:>14.0}",
            p,
            c,
            s,
            simulated,
            best * 1e3,
            simulated / best
        );
    }
}
