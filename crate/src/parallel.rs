//! Native only: evaluate independent jobs (a tuner's candidates, an experiment's variants) on
//! several threads and return the results in job order. The core never calls this — it hands
//! out jobs and takes results back in order — so results do not depend on the thread count;
//! the CLI and the benchmarks use it, as the page uses its pool of workers.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The machine's available parallelism (at least 1).
pub fn available() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `f` over `jobs` on `threads` threads (1 = on this thread), results in job order. Each
/// thread takes the next unstarted job, so long and short jobs balance.
pub fn map<T: Sync, R: Send>(jobs: &[T], threads: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = threads.clamp(1, jobs.len().max(1));
    if threads == 1 {
        return jobs.iter().map(f).collect();
    }
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<R>>> = Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= jobs.len() {
                    break;
                }
                let r = f(&jobs[i]);
                out.lock().expect("no thread panicked holding it")[i] = Some(r);
            });
        }
    });
    out.into_inner()
        .expect("not poisoned")
        .into_iter()
        .map(|r| r.expect("every job ran"))
        .collect()
}

/// [`map`] on `n` threads, as a [`crate::tune::Batch`].
pub struct Threads(pub usize);

impl crate::tune::Batch for Threads {
    fn map<T: Sync, R: Send>(&self, jobs: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
        map(jobs, self.0, f)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn order_is_kept_whatever_the_thread_count() {
        let jobs: Vec<u64> = (0..57).collect();
        let f =
            |&k: &u64| (0..(k * 1000) % 7919).fold(k, |a, b| a.wrapping_mul(31).wrapping_add(b));
        let one = super::map(&jobs, 1, f);
        for t in [2, 3, 8, 100] {
            assert_eq!(super::map(&jobs, t, f), one);
        }
        assert!(super::map(&Vec::<u64>::new(), 4, f).is_empty());
    }
}
