//! The run record: one column per signal, sampled at every control step.

use serde::Serialize;

#[derive(Clone, Debug, Default, Serialize)]
pub struct Trace {
    /// Time of each control step.
    pub t: Vec<f64>,
    /// True state, one column per state.
    pub state: Vec<Vec<f64>>,
    /// Measured output (with noise), one column per output.
    pub output: Vec<Vec<f64>>,
    /// Reference, one column per output.
    pub reference: Vec<Vec<f64>>,
    /// Command applied from this time on (after saturation), one column per input.
    pub input: Vec<Vec<f64>>,
    /// The controller's own command before the actuator limits clipped it (the last one
    /// computed, where the controller was still busy), one column per input.
    pub command: Vec<Vec<f64>>,
    /// Solve time of the command computed at this step (0 where the controller was still busy
    /// with an earlier solve).
    pub solve_time_us: Vec<f64>,
    /// Solver iterations at this step.
    pub iterations: Vec<u32>,
    /// Whether the solve took longer than the control period.
    pub deadline_miss: Vec<bool>,
    /// Whether the controller's optimisation did not solve at this step (its fallback
    /// command was applied).
    pub unsolved: Vec<bool>,
    /// Whether the wall-clock reading of this step's solve was a pause of the machine (a
    /// garbage collection, a background tab) rather than the controller's work: its time per
    /// unit of work jumped far above the run's typical ([`crate::sim::runner`]). Shown, not
    /// counted as a deadline miss.
    pub paused: Vec<bool>,
    /// The controller's named signals, one column each (the last value is held where the
    /// controller was still busy with an earlier solve).
    pub signals: Vec<Vec<f64>>,
    /// Actuator torques at the true state and the applied command
    /// ([`crate::plant::PlantInfo::torques`]), one column each.
    pub torque: Vec<Vec<f64>>,
    /// The controller's own stage cost of the true state and applied command (paper 1's
    /// eq. (12a) for its MPCs); empty for controllers without one.
    pub running_cost: Vec<f64>,
}

impl Trace {
    pub fn new(nx: usize, ny: usize, nu: usize, capacity: usize) -> Self {
        Self::with_signals(nx, ny, nu, 0, capacity)
    }

    pub fn with_signals(nx: usize, ny: usize, nu: usize, ns: usize, capacity: usize) -> Self {
        let col = |n: usize| (0..n).map(|_| Vec::with_capacity(capacity)).collect();
        Self {
            t: Vec::with_capacity(capacity),
            state: col(nx),
            output: col(ny),
            reference: col(ny),
            input: col(nu),
            command: col(nu),
            solve_time_us: Vec::with_capacity(capacity),
            iterations: Vec::with_capacity(capacity),
            deadline_miss: Vec::with_capacity(capacity),
            unsolved: Vec::with_capacity(capacity),
            paused: Vec::with_capacity(capacity),
            signals: col(ns),
            torque: Vec::new(),
            running_cost: Vec::new(),
        }
    }

    /// Room for `n` more samples in every column.
    pub fn reserve(&mut self, n: usize) {
        self.t.reserve_exact(n);
        for c in [
            &mut self.state,
            &mut self.output,
            &mut self.reference,
            &mut self.input,
            &mut self.command,
            &mut self.signals,
            &mut self.torque,
        ] {
            c.iter_mut().for_each(|v| v.reserve_exact(n));
        }
        self.solve_time_us.reserve_exact(n);
        self.iterations.reserve_exact(n);
        self.deadline_miss.reserve_exact(n);
        self.unsolved.reserve_exact(n);
        self.paused.reserve_exact(n);
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Row `k` of a set of columns.
    pub fn row(cols: &[Vec<f64>], k: usize) -> Vec<f64> {
        cols.iter().map(|c| c[k]).collect()
    }
}

impl Trace {
    /// Samples [from, to), for streaming to the page in batches.
    pub fn slice(&self, from: usize, to: usize) -> Trace {
        let to = to.min(self.len());
        let from = from.min(to);
        let cols = |c: &[Vec<f64>]| c.iter().map(|v| v[from..to].to_vec()).collect();
        Trace {
            t: self.t[from..to].to_vec(),
            state: cols(&self.state),
            output: cols(&self.output),
            reference: cols(&self.reference),
            input: cols(&self.input),
            command: cols(&self.command),
            solve_time_us: self.solve_time_us[from..to].to_vec(),
            iterations: self.iterations[from..to].to_vec(),
            deadline_miss: self.deadline_miss[from..to].to_vec(),
            unsolved: self.unsolved[from..to].to_vec(),
            paused: self.paused[from.min(self.paused.len())..to.min(self.paused.len())].to_vec(),
            signals: cols(&self.signals),
            torque: cols(&self.torque),
            running_cost: self.running_cost
                [from.min(self.running_cost.len())..to.min(self.running_cost.len())]
                .to_vec(),
        }
    }

    /// Append another trace's samples (same signals).
    pub fn extend(&mut self, other: &Trace) {
        self.t.extend_from_slice(&other.t);
        for (dst, src) in [
            (&mut self.state, &other.state),
            (&mut self.output, &other.output),
            (&mut self.reference, &other.reference),
            (&mut self.input, &other.input),
            (&mut self.command, &other.command),
            (&mut self.signals, &other.signals),
            (&mut self.torque, &other.torque),
        ] {
            for (c, s) in dst.iter_mut().zip(src) {
                c.extend_from_slice(s);
            }
        }
        self.solve_time_us.extend_from_slice(&other.solve_time_us);
        self.iterations.extend_from_slice(&other.iterations);
        self.deadline_miss.extend_from_slice(&other.deadline_miss);
        self.unsolved.extend_from_slice(&other.unsolved);
        self.paused.extend_from_slice(&other.paused);
        self.running_cost.extend_from_slice(&other.running_cost);
    }
}
