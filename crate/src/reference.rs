//! The vocabulary a controller and the runner share: a reference trajectory, evaluated at
//! any time (present or previewed, with its first two derivatives). A leaf module, so that
//! controllers (which read a reference) and the simulation (whose scenarios are references)
//! depend on it and not on each other.

/// Reference values and their first two time derivatives, one entry per output.
#[derive(Clone, Debug, Default)]
pub struct RefSample {
    pub y: Vec<f64>,
    pub dy: Vec<f64>,
    pub ddy: Vec<f64>,
}

impl RefSample {
    pub fn new(n: usize) -> Self {
        Self {
            y: vec![0.0; n],
            dy: vec![0.0; n],
            ddy: vec![0.0; n],
        }
    }
}

/// A reference trajectory that can be evaluated at any time (present or previewed).
pub trait Reference {
    fn ny(&self) -> usize;
    fn sample(&self, t: f64, out: &mut RefSample);
}
