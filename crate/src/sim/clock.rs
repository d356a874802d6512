//! The only wall clock in the crate. `web_time::Instant` is `std::time::Instant` natively and
//! `performance.now()` in a browser, so nothing else needs to know which target it runs on.

/// A running stopwatch.
pub struct Stopwatch(web_time::Instant);

impl Stopwatch {
    pub fn start() -> Self {
        Self(web_time::Instant::now())
    }
    /// Elapsed microseconds.
    pub fn elapsed_us(&self) -> f64 {
        self.0.elapsed().as_secs_f64() * 1e6
    }
}
