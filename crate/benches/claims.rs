//! The papers' claims, and whether each failing claim's recorded reason agrees with its sweep:
//! `unstated-parameter` needs a cell of the sweep where the claim holds, `unreachable` none.
//! Every experiment with claims runs as `experiment run` runs it (searches included), then
//! every failing claim that declares unstated parameters (and reads no tuned variant) is swept
//! on a 7-point grid per axis (21 points for one axis). Prints one line per claim and the counts;
//! long (the paper 4 searches, ~20 sweeps), so it is a benchmark, not a test.

use control_playground::experiments::{self, claims, sweep, Outcome, EXPERIMENTS};
use control_playground::parallel::Threads;
use control_playground::tune::Batch;
use web_time::Instant;

fn main() {
    let t0 = Instant::now();
    let batch = Threads(control_playground::parallel::available());
    let (mut consistent, mut inconsistent, mut unswept) = (0, 0, 0);
    let mut all = Vec::new();
    for exp in EXPERIMENTS.iter().filter(|e| !e.claims.is_empty()) {
        let report = experiments::run_report(exp, &[], false, &batch).expect("the experiment runs");
        let evaluated = report["claims"].as_array().cloned().unwrap_or_default();
        for (c, j) in exp.claims.iter().zip(&evaluated) {
            all.push(j.clone());
            let verdict = j["verdict"].as_str().unwrap_or("");
            let kind = j["reason_kind"].as_str().unwrap_or("");
            if verdict == "holds" || !(kind == "unstated-parameter" || kind == "unreachable") {
                continue;
            }
            // One axis is cheap: fine enough for a narrow band (paper 5's K_u within a tenth).
            let grid = if c.sweep.len() > 1 { 7 } else { 21 };
            let Ok(cells) = sweep::cells(exp, c, grid, &[]) else {
                println!(
                    "  –  {:<44} {kind}: not swept ({})",
                    c.id,
                    if c.sweep.is_empty() {
                        "no axes"
                    } else {
                        "reads a tuned variant"
                    }
                );
                unswept += 1;
                continue;
            };
            let flat: Vec<(usize, &experiments::Job)> = cells
                .iter()
                .enumerate()
                .flat_map(|(i, cell)| cell.jobs.iter().map(move |jb| (i, jb)))
                .collect();
            let results = batch.map(&flat, |(_, jb)| {
                experiments::run_job(exp, jb).map(|r| Outcome::of(&r, false))
            });
            let mut outs: Vec<Result<Vec<Outcome>, String>> = vec![Ok(Vec::new()); cells.len()];
            for ((i, _), r) in flat.iter().zip(results) {
                match (&mut outs[*i], r) {
                    (Ok(v), Ok(o)) => v.push(o),
                    (slot @ Ok(_), Err(e)) => *slot = Err(e.to_string()),
                    (Err(_), _) => {}
                }
            }
            let g = sweep::assemble(exp, c, grid, &[], &cells, &outs);
            let holds: Vec<bool> = g["holds"]
                .as_array()
                .into_iter()
                .flatten()
                .flat_map(|r| r.as_array().cloned().unwrap_or_default())
                .map(|b| b.as_bool() == Some(true))
                .collect();
            let n = holds.iter().filter(|h| **h).count();
            let ok = (kind == "unstated-parameter") == (n > 0);
            if ok {
                consistent += 1;
            } else {
                inconsistent += 1;
            }
            println!(
                "  {}  {:<44} {kind}: holds in {n} of {} cells{}",
                if ok { "✔" } else { "✘" },
                c.id,
                holds.len(),
                if ok {
                    ""
                } else {
                    " — the reason's kind disagrees with its sweep"
                }
            );
        }
    }
    println!("{}", claims::table(&all));
    println!(
        "reasons against their sweeps: {consistent} consistent, {inconsistent} inconsistent, {unswept} not swept ({:.0} s)",
        t0.elapsed().as_secs_f64()
    );
}
