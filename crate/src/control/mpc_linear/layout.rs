//! Where every variable and row of the condensed QP sits.

/// The condensed QP's variables and constraint rows — the one description that the matrix
/// (`Design::new`), the bounds (`MpcLinear::vectors`), the warm start's shift and the export
/// all follow. Variables: the moves δu_0 … δu_{N_u−1} (stage k uses move min(k, N_u − 1)),
/// then the output bounds' slack ε. Rows, in blocks: one per move and input (input bounds),
/// one per move and slew-bounded input (rate bounds), two per stage and output when any
/// output has a bound (upper, lower; relaxed by ε), and ε ≥ 0 (ε = 0 without output bounds).
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    pub(crate) n: usize,
    pub(crate) nc: usize,
    pub(crate) nu: usize,
    pub(crate) ny: usize,
    /// Inputs with a rate bound.
    pub(crate) rated: Vec<usize>,
    /// Whether output-bound rows are present.
    pub(crate) outputs: bool,
}

impl Layout {
    pub(crate) fn new(
        n: usize,
        nc: usize,
        nu: usize,
        ny: usize,
        slew: &[f64],
        y_max: &[f64],
    ) -> Self {
        Self {
            n,
            nc,
            nu,
            ny,
            rated: (0..nu).filter(|&j| slew[j] > 0.0).collect(),
            outputs: y_max.iter().any(|&y| y > 0.0),
        }
    }
    /// Decision variables: moves, then the slack.
    pub(crate) fn nz(&self) -> usize {
        self.nc * self.nu + 1
    }
    pub(crate) fn slack(&self) -> usize {
        self.nc * self.nu
    }
    /// The move stage k uses.
    pub(crate) fn move_of(&self, k: usize) -> usize {
        k.min(self.nc - 1)
    }
    pub(crate) fn input_row(&self, i: usize, j: usize) -> usize {
        i * self.nu + j
    }
    pub(crate) fn rate_row(&self, i: usize, r: usize) -> usize {
        self.nc * self.nu + i * self.rated.len() + r
    }
    pub(crate) fn output_rows(&self, k: usize, o: usize) -> (usize, usize) {
        let base = self.nc * (self.nu + self.rated.len()) + 2 * (k * self.ny + o);
        (base, base + 1)
    }
    pub(crate) fn slack_row(&self) -> usize {
        self.nc * (self.nu + self.rated.len())
            + if self.outputs {
                2 * self.n * self.ny
            } else {
                0
            }
    }
    pub(crate) fn rows(&self) -> usize {
        self.slack_row() + 1
    }
    /// (first row, rows per stage, stages) of each block that shifts with time.
    pub(crate) fn blocks(&self) -> [(usize, usize, usize); 3] {
        [
            (0, self.nu, self.nc),
            (self.nc * self.nu, self.rated.len(), self.nc),
            (
                self.nc * (self.nu + self.rated.len()),
                if self.outputs { 2 * self.ny } else { 0 },
                self.n,
            ),
        ]
    }
}
