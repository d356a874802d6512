//! Paper 1: the PAM + motor forearm's strategies (Table 1) on ±30° sinusoids, 10 s.
//!
//! Fig. 3 (maximum solve time against the 4 ms period, accumulated cost eq. (12)), Fig. 4
//! (three voltage weights w_v at 1 Hz), Figs. 6 and 8 (tracking error; torque split and
//! PAM-only vs hybrid). Every run emulates the real-time deadline (`sim.deadline = true`):
//! a solve that overruns the 4 ms period takes effect late, the previous command held.
//!
//! Solve times: by default the reproducible clock at the paper's hardware factor (issue 25:
//! two runs of the same link must agree, and a loaded machine's pauses must not enter
//! Fig. 3a) — each solve charged its work (stage passes × variables,
//! [`crate::control::SolveStats::work`]) × [`ITERATION_COST_US`], the µs per unit measured on
//! our machine (`cargo bench --bench ilqg`), × `sim.slowdown` = [`PAPER_SLOWDOWN`], which
//! emulates the paper's hardware (see its docs). `sim.timing=wall sim.slowdown=1` times this
//! machine's solver instead; the max-solve column then leaves the machine's pauses out and
//! the pauses column counts them.

use super::claims::{Claim, Expect, Ours, Reason, ReasonKind, Role, SweepAxis, Tolerance};
use super::{Bars, ChartKind, Column, Experiment, PaperValue, Variant};

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// µs per unit of solver work on our machine (`cargo bench --bench ilqg`, "work clock"): the
/// deterministic clock's `sim.iteration_cost_us` for these experiments. It was 0.13–0.16 over
/// runs of all six strategies on this 2-core machine; the solver of 2026-12-21 (one-pass
/// torque Hessian, sized backward pass, the forearm's written-out Jet model) took 0.66 of
/// the time per unit, so 0.14 × 0.66 ≈ 0.09; that of 2026-12-22 (our own tanh, the box QP's
/// boundary solution, products for divisions in the forearm) 0.66 again (0.047–0.059 against
/// 0.074–0.078, three back-to-back runs of each), so 0.09 × 0.66 ≈ 0.06. The machine's own
/// speed varies about 2× from hour to hour; this is a model of our solver's cost, not a
/// measurement of one run.
pub const ITERATION_COST_US: f64 = 0.06;

/// `sim.slowdown` that stands for the paper's hardware (a 2.6 GHz Xeon E5-2697 v3, ten
/// OpenMP threads, C). Fig. 3a's bar heights are not in the text; what it states is that the
/// maximum solve time of both fine strategies exceeded the 4 ms period at every frequency and
/// that of the coarse and two-stage strategies did not. On the work clock (deterministic:
/// `sim.timing = iterations`), the smallest of Fine 8 ms's maxima over the three frequencies
/// is 4 750 units (1 Hz; Fine 4 ms's are larger) and the largest of Coarse 20 ms's,
/// Coarse 40 ms's and Two-stage's is 3 910 (Two-stage at 0.25 Hz; Coarse 20 ms's there is
/// 3 550, the hardest problems being those at a velocity reversal, where the rounded Coulomb
/// friction makes them stiff). Any factor in (4000 / (4 750 c), 4000 / (3 910 c)) = (14.0,
/// 17.1), c = [`ITERATION_COST_US`], reproduces the statement at every frequency; we take the
/// bracket's geometric mean. Its upper end moves with the solver's rounding, the maxima being
/// single solves: the changes of 2026-12-22 perturbed every trajectory in the last bits (tanh
/// within 1.5 ulp instead of 2, products for divisions, another order of summation in the
/// torque cost's Hessian) and the largest of those maxima went from 3 750 (Coarse 20 ms at
/// 0.25 Hz) to 4 400 and back to 3 910 as they landed. The factor was 6.7 at c = 0.14 and
/// 10.5 at c = 0.09; their product, the paper's µs per unit of work, was 0.94 and is 0.93
/// now. The test `the_papers_hardware_factor…` watches it.
pub const PAPER_SLOWDOWN: f64 = 15.5;

/// The strategies of Table 1 and the PAM-only baseline, as the benchmark runs them.
pub struct Strategy {
    pub name: &'static str,
    pub controller: &'static str,
    pub set: &'static [(&'static str, &'static str)],
}

pub const STRATEGIES: &[Strategy] = &[
    Strategy {
        name: "Fine 4ms",
        controller: "ilqg-mpc",
        set: &[("controller.strategy", "fine-4ms")],
    },
    Strategy {
        name: "Fine 8ms",
        controller: "ilqg-mpc",
        set: &[("controller.strategy", "fine-8ms")],
    },
    Strategy {
        name: "Coarse 20ms",
        controller: "ilqg-mpc",
        set: &[("controller.strategy", "coarse-20ms")],
    },
    Strategy {
        name: "Coarse 40ms",
        controller: "ilqg-mpc",
        set: &[("controller.strategy", "coarse-40ms")],
    },
    Strategy {
        name: "Two-stage",
        controller: "two-stage-mpc",
        set: &[],
    },
    Strategy {
        name: "PAM-only",
        controller: "ilqg-mpc",
        set: &[
            ("controller.strategy", "coarse-20ms"),
            ("controller.input_off", "1,0"),
        ],
    },
];

const COMMON: &[(&str, &str)] = &[
    ("sim.duration", "10"),
    ("sim.deadline", "true"),
    ("sim.iteration_cost_us", "0.06"),
    ("sim.timing", "iterations"),
    // PAPER_SLOWDOWN (crate/tests/native/paper1.rs checks that they agree).
    ("sim.slowdown", "15.5"),
];

const MODEL_NOTE: &str = "Our forearm's parameters are not the paper's (it gives none of I, the PAM force law, \
k_vp, T_p or the motor constant; ours are in plant::hybrid_pam), so only the comparisons can be checked.";

/// Fig. 3: the five strategies at 0.25, 0.5 and 1 Hz.
pub const FIG3: Experiment = Experiment {
    id: "paper1-fig3",
    title: "PAM forearm: Table 1's strategies — maximum solve time and accumulated cost",
    paper: "Paper 1 — PAM + electric motor hybrid forearm, two-stage iLQG MPC",
    reproduces: "Fig. 3a (maximum solve time vs the 4 ms period), Fig. 3b (accumulated cost, eq. (12)) and Fig. 6 (tracking error)",
    explanation: "Each strategy solves paper 1's optimal control problem (eq. (12)–(13), w_θ = 40, w_p = 30, w_τ = 0.1, \
w_v = 0.002, γ = 0.1 in bar) by iLQG every 4 ms over a 200 ms horizon: Fine 4ms (N = 50) and Fine 8ms (N = 25) on \
fine model steps, Coarse 20ms (N = 10) and Coarse 40ms (N = 5) on coarse ones, and Two-stage, the coarse 20 ms problem \
followed by a fine 4 ms problem (N_f = 20) over the fast subsystem eq. (11) only — θ and θ̇ with the pressure frozen \
at the coarse optimum, the motor's correction v as the only input — applied as eq. (9). A solve longer than 4 ms \
takes effect late (deadline emulation). The cost column is eq. (12a) summed over the 2 500 control steps at the \
true state and the applied input. Solve times are on the reproducible clock (sim.timing=iterations: each solve \
charged its work × 0.06 µs, our measured cost) at sim.slowdown=15.5, which stands for the paper's 10-thread Xeon \
(derived in experiments::paper1 from Fig. 3a's statement that both fine strategies overran 4 ms and the others did \
not: the calibration target); sim.timing=wall sim.slowdown=1 times this machine's solver instead, with the machine's \
pauses counted apart and left out of the longest solve. What holds on our model: the two-stage cost is below Coarse 20ms's at every frequency, the coarse costs rise \
with frequency, the two-stage tracking error is the smallest. What does not: the paper finds Fine 4ms the worst \
because its late solves ruin its tracking; on our forearm, even at the paper's slowdown (1–104 late solves per run, \
taking effect up to 17 ms late) Fine 4ms costs no more than Coarse 20ms — a command 4–17 ms late barely matters to a joint whose \
pressure answers in 150 ms and whose motor torque is a fifth of the total. The paper's overruns must have been far \
longer, or its hardware far more delay-sensitive, for the fine strategies to fail as in its Figs. 5 and 7.",
    set: COMMON,
    variants: &[
        Variant { label: "Fine 4ms @ 0.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Fine 8ms @ 0.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 0.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 0.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Two-stage @ 0.25 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Fine 4ms @ 0.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Fine 8ms @ 0.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 0.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 0.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Two-stage @ 0.5 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Fine 4ms @ 1 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "1")], seeds: &[] },
        Variant { label: "Fine 8ms @ 1 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "1")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 1 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "1")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 1 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "1")], seeds: &[] },
        Variant { label: "Two-stage @ 1 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "1")], seeds: &[] },
    ],
    columns: &[
        Column { key: "solve_max", label: "longest solve (pauses left out)", value: "solve_time.max_unpaused_us", unit: "µs", scale: 1.0 },
        Column { key: "pauses", label: "pauses", value: "solve_time.pauses", unit: "", scale: 1.0 },
        Column { key: "misses", label: "deadline misses", value: "solve_time.deadline_misses", unit: "", scale: 1.0 },
        Column { key: "cost", label: "accumulated cost (12)", value: "running_cost", unit: "", scale: 1.0 },
        Column { key: "rms", label: "RMS tracking error", value: "rms_error", unit: "deg", scale: DEG },
        Column { key: "share_m", label: "motor torque share", value: "torque_share@tau_m", unit: "", scale: 1.0 },
    ],
    paper_values: &[
        PaperValue { variant: "Fine 4ms @ 1 Hz", column: "solve_max", value: 4000.0, text: "> 4000", source: "Fig. 3a, section 5.1",
            note: "both fine strategies exceeded the 4 ms period at every frequency on the paper's 10-thread Xeon" },
        PaperValue { variant: "Fine 8ms @ 1 Hz", column: "solve_max", value: 4000.0, text: "> 4000", source: "Fig. 3a, section 5.1",
            note: "both fine strategies exceeded the 4 ms period at every frequency" },
        PaperValue { variant: "Coarse 20ms @ 1 Hz", column: "solve_max", value: 4000.0, text: "< 4000", source: "Fig. 3a, section 5.1",
            note: "the coarse and two-stage strategies stayed within the period" },
        PaperValue { variant: "Coarse 40ms @ 1 Hz", column: "solve_max", value: 4000.0, text: "< 4000", source: "Fig. 3a, section 5.1",
            note: "the coarse and two-stage strategies stayed within the period" },
        PaperValue { variant: "Two-stage @ 1 Hz", column: "solve_max", value: 4000.0, text: "< 4000", source: "Fig. 3a, section 5.1",
            note: "the coarse and two-stage strategies stayed within the period" },
        PaperValue { variant: "Fine 4ms @ 1 Hz", column: "cost", value: f64::NAN, text: "largest at every frequency", source: "Fig. 3b",
            note: "because its solves miss the deadline on the paper's hardware; on ours they miss only with sim.slowdown=15.5, and even then by at most 17 ms (4.1 periods), which costs little (see the explanation)" },
        PaperValue { variant: "Two-stage @ 1 Hz", column: "cost", value: f64::NAN, text: "below Coarse 20ms at every frequency", source: "Fig. 3b, section 5.1",
            note: MODEL_NOTE },
        PaperValue { variant: "Coarse 20ms @ 1 Hz", column: "cost", value: f64::NAN, text: "rises with frequency", source: "Fig. 3b",
            note: "coarse strategies: similar to two-stage at 0.25 Hz, worse at higher frequencies" },
    ],
    charts: &[ChartKind::Signals],
    bars: &[
        Bars { column: "solve_max", line: Some(("control period (4 ms)", "params.sim.control_period", 1e6)) },
        Bars { column: "cost", line: None },
    ],
    tuning: &[],
    claims: FIG3_CLAIMS,
};

/// Fig. 4: the voltage weight w_v at 1 Hz.
pub const FIG4: Experiment = Experiment {
    id: "paper1-fig4",
    title: "PAM forearm: the voltage weight w_v ∈ {0.02, 0.002, 0.0002} at 1 Hz",
    paper: "Paper 1 — PAM + electric motor hybrid forearm, two-stage iLQG MPC",
    reproduces: "Fig. 4 (accumulated cost of the five strategies for three voltage weights, 1 Hz)",
    explanation: "The strategies of paper1-fig3 on the 1 Hz sinusoid with w_v = 0.02, 0.002 and 0.0002 in eq. (12a); each \
run's accumulated cost is computed with its own weights, as the paper compares them. The paper: the two-stage strategy \
has the lowest cost at every weight. On our forearm it has the smallest tracking error at w_v = 0.002 and 0.0002 \
(Coarse 40ms's is smaller at 0.02) and a cost below Coarse 20ms's at 0.02 and 0.002 — but not the lowest cost: Coarse 40ms is cheaper at 0.02, the fine \
strategies at 0.002 (they meet the deadline on our hardware), and at 0.0002 two-stage costs the most. Split into \
eq. (12a)'s terms (1 Hz, w_v = 0.0002), Coarse 20ms pays 46 for the angle error, 292 for τ_p², 47 for τ_m² and 10 for \
the voltages; Two-stage 32, 374, 23 and 5: it tracks better by leaning on the PAM — the motor's share of the torque \
falls from 29 % to 20 %. Its fine stage re-optimises only the motor, with the pressure frozen (eq. (11a)) and only the \
deviation v priced, so it does not weigh the PAM torque its corrections leave the coarse stage to supply. Deadline \
emulation on; sim.slowdown and sim.timing as in paper1-fig3.",
    set: COMMON,
    variants: &[
        Variant { label: "Fine 4ms @ 1 Hz, w_v = 0.02", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.02")], seeds: &[] },
        Variant { label: "Fine 8ms @ 1 Hz, w_v = 0.02", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.02")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 1 Hz, w_v = 0.02", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.02")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 1 Hz, w_v = 0.02", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.02")], seeds: &[] },
        Variant { label: "Two-stage @ 1 Hz, w_v = 0.02", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "1"), ("controller.w_v", "0.02")], seeds: &[] },
        Variant { label: "Fine 4ms @ 1 Hz, w_v = 0.002", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.002")], seeds: &[] },
        Variant { label: "Fine 8ms @ 1 Hz, w_v = 0.002", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.002")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 1 Hz, w_v = 0.002", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.002")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 1 Hz, w_v = 0.002", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.002")], seeds: &[] },
        Variant { label: "Two-stage @ 1 Hz, w_v = 0.002", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "1"), ("controller.w_v", "0.002")], seeds: &[] },
        Variant { label: "Fine 4ms @ 1 Hz, w_v = 0.0002", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.0002")], seeds: &[] },
        Variant { label: "Fine 8ms @ 1 Hz, w_v = 0.0002", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.0002")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 1 Hz, w_v = 0.0002", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.0002")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 1 Hz, w_v = 0.0002", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "1"), ("controller.w_v", "0.0002")], seeds: &[] },
        Variant { label: "Two-stage @ 1 Hz, w_v = 0.0002", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "1"), ("controller.w_v", "0.0002")], seeds: &[] },
    ],
    columns: &[
        Column { key: "cost", label: "accumulated cost (12)", value: "running_cost", unit: "", scale: 1.0 },
        Column { key: "rms", label: "RMS tracking error", value: "rms_error", unit: "deg", scale: DEG },
        Column { key: "solve_max", label: "longest solve (pauses left out)", value: "solve_time.max_unpaused_us", unit: "µs", scale: 1.0 },
        Column { key: "pauses", label: "pauses", value: "solve_time.pauses", unit: "", scale: 1.0 },
        Column { key: "share_m", label: "motor torque share", value: "torque_share@tau_m", unit: "", scale: 1.0 },
    ],
    paper_values: &[
        PaperValue { variant: "Two-stage @ 1 Hz, w_v = 0.02", column: "cost", value: f64::NAN, text: "lowest of the five", source: "Fig. 4", note: MODEL_NOTE },
        PaperValue { variant: "Two-stage @ 1 Hz, w_v = 0.002", column: "cost", value: f64::NAN, text: "lowest of the five", source: "Fig. 4", note: MODEL_NOTE },
        PaperValue { variant: "Two-stage @ 1 Hz, w_v = 0.0002", column: "cost", value: f64::NAN, text: "lowest of the five", source: "Fig. 4",
            note: "not on our forearm: the highest cost of the five, with the lowest tracking error; the explanation splits the cost into its terms" },
    ],
    charts: &[],
    bars: &[Bars { column: "cost", line: None }],
    tuning: &[],
    claims: FIG4_CLAIMS,
};

/// Section 5.2's last statement: the strategies from 0.25 to 2 Hz (and at 1.8 Hz).
pub const FREQUENCY: Experiment = Experiment {
    id: "paper1-frequency",
    title: "PAM forearm: Table 1's strategies from 0.25 to 2 Hz",
    paper: "Paper 1 — PAM + electric motor hybrid forearm, two-stage iLQG MPC",
    reproduces: "Section 5.2: \"similar tracking performances were observed up to a target trajectory with 1.8-Hz frequency\"",
    explanation: "The five strategies of paper1-fig3 on the ±30° sinusoid from 0.25 to 2 Hz in 0.25 Hz steps and at 1.8 Hz, \
the highest frequency the paper says the two-stage method tracks (it shows only 0.25–1 Hz). Same clock, deadline \
emulation and cost as paper1-fig3. On our forearm Two-stage tracks best up to 1 Hz, trails Coarse 20ms from 1.25 Hz \
(2.24° against 1.87° RMS) and breaks down from 1.75 Hz (35° at 1.8 Hz against 6.4°). At 1.8 Hz our forearm is at its \
actuator limits (the PAM slack and the motor saturated near the top of each cycle) and the fine strategies fail too \
(21–23°). What decides Two-stage's breakdown is Table 1's 80 ms fine horizon (N_f = 20): with controller.fine_horizon=50 \
(200 ms) it tracks 1.25, 1.5 and 1.8 Hz at 1.80°, 2.77° and 6.1°, each below Coarse 20ms.",
    set: COMMON,
    variants: &[
        Variant { label: "Fine 4ms @ 0.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Fine 8ms @ 0.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 0.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 0.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Two-stage @ 0.25 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Fine 4ms @ 0.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Fine 8ms @ 0.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 0.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 0.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Two-stage @ 0.5 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Fine 4ms @ 0.75 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "0.75")], seeds: &[] },
        Variant { label: "Fine 8ms @ 0.75 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "0.75")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 0.75 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "0.75")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 0.75 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "0.75")], seeds: &[] },
        Variant { label: "Two-stage @ 0.75 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "0.75")], seeds: &[] },
        Variant { label: "Fine 4ms @ 1 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "1")], seeds: &[] },
        Variant { label: "Fine 8ms @ 1 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "1")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 1 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "1")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 1 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "1")], seeds: &[] },
        Variant { label: "Two-stage @ 1 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "1")], seeds: &[] },
        Variant { label: "Fine 4ms @ 1.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "1.25")], seeds: &[] },
        Variant { label: "Fine 8ms @ 1.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "1.25")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 1.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "1.25")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 1.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "1.25")], seeds: &[] },
        Variant { label: "Two-stage @ 1.25 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "1.25")], seeds: &[] },
        Variant { label: "Fine 4ms @ 1.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "1.5")], seeds: &[] },
        Variant { label: "Fine 8ms @ 1.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "1.5")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 1.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "1.5")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 1.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "1.5")], seeds: &[] },
        Variant { label: "Two-stage @ 1.5 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "1.5")], seeds: &[] },
        Variant { label: "Fine 4ms @ 1.75 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "1.75")], seeds: &[] },
        Variant { label: "Fine 8ms @ 1.75 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "1.75")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 1.75 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "1.75")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 1.75 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "1.75")], seeds: &[] },
        Variant { label: "Two-stage @ 1.75 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "1.75")], seeds: &[] },
        Variant { label: "Fine 4ms @ 1.8 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "1.8")], seeds: &[] },
        Variant { label: "Fine 8ms @ 1.8 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "1.8")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 1.8 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "1.8")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 1.8 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "1.8")], seeds: &[] },
        Variant { label: "Two-stage @ 1.8 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "1.8")], seeds: &[] },
        Variant { label: "Fine 4ms @ 2 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-4ms"), ("scenario.frequency", "2")], seeds: &[] },
        Variant { label: "Fine 8ms @ 2 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "fine-8ms"), ("scenario.frequency", "2")], seeds: &[] },
        Variant { label: "Coarse 20ms @ 2 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("scenario.frequency", "2")], seeds: &[] },
        Variant { label: "Coarse 40ms @ 2 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-40ms"), ("scenario.frequency", "2")], seeds: &[] },
        Variant { label: "Two-stage @ 2 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "2")], seeds: &[] },
    ],
    columns: &[
        Column { key: "rms", label: "RMS tracking error", value: "rms_error", unit: "deg", scale: DEG },
        Column { key: "max_err", label: "largest tracking error", value: "max_error", unit: "deg", scale: DEG },
        Column { key: "cost", label: "accumulated cost (12)", value: "running_cost", unit: "", scale: 1.0 },
        Column { key: "misses", label: "deadline misses", value: "solve_time.deadline_misses", unit: "", scale: 1.0 },
    ],
    paper_values: &[],
    charts: &[],
    bars: &[Bars { column: "rms", line: None }],
    tuning: &[],
    claims: FREQUENCY_CLAIMS,
};

/// Section 5.2's 1.8 Hz statement.
const FREQUENCY_CLAIMS: &[Claim] = &[Claim {
    id: "paper1.s5.2.two_stage_1p8hz",
    source: "§5.2",
    statement: "\"Although we evaluated our approach on the 0.25-, 0.5- and 1.0-Hz sinusoidal trajectories, similar tracking performances were observed up to a target trajectory with 1.8-Hz frequency\" (1.8 Hz: RMS error Two-stage / Coarse 20ms)",
    paper: Expect::Below(1.2),
    paper_text: "≤ 1.2",
    unit: "",
    ours: Ours::Ratio(("Two-stage @ 1.8 Hz", "rms"), ("Coarse 20ms @ 1.8 Hz", "rms")),
    tolerance: Tolerance {
        rel: 0.0,
        abs: 0.0,
        reason: "\"similar tracking performances\" to those at 0.25–1 Hz, where Two-stage tracks best: read as an RMS error at most 1.2 times Coarse 20ms's, the best standard strategy (issue 25)",
    },
    role: Role::Prediction,
    reason: Some(Reason {
        kind: ReasonKind::UnstatedParameter,
        text: "at 1.8 Hz our forearm is at its actuator limits: near the top of each cycle the PAM goes slack (P < P0) and the motor saturates at ±0.5 N·m, and the ±30° sine asks 67 rad/s² of downward acceleration where gravity and the motor give at most 51 (I = 0.035 kg·m², m g l_c = 1.47 N·m, k_m = 0.1 N·m/V, all unstated). No strategy tracks it (Fine 4ms and 8ms 21–23°, Coarse 20ms 6.4°, Two-stage 35° RMS); which degrades least is decided by where each iLQG plan settles. It holds in 7 of 25 cells of the valve × motor sweep, 5 of them with a stronger motor (k_m ≥ 0.17 N·m/V). With Table 1's fine horizon (N_f = 20, 80 ms) the fine stage is myopic at these limits: with a 200 ms one (controller.fine_horizon=50) Two-stage tracks 1.8 Hz at 6.1°, below Coarse 20ms's 6.4°. Two-stage already trails Coarse 20ms from 1.25 Hz, where the target is within reach: that is open (issue 25)",
    }),
    sweep: FOREARM,
}];

/// Fig. 8: torque split, and PAM-only against the hybrid two-stage control.
pub const FIG8: Experiment = Experiment {
    id: "paper1-fig8",
    title: "PAM forearm: torque split between PAM and motor, and PAM-only vs hybrid",
    paper: "Paper 1 — PAM + electric motor hybrid forearm, two-stage iLQG MPC",
    reproduces: "Fig. 8a (each actuator's contribution to the joint torque), Fig. 8b (tracking error, PAM-only vs hybrid), Fig. 9 (torque profiles)",
    explanation: "Two-stage MPC drives both actuators; PAM-only is Coarse 20ms with the motor held at v_m = 0 (the paper's \
baseline: the coarse stage of the two-stage method alone). The torque chart shows τ_p and τ_m separately (Fig. 9). The \
share is each actuator's ∫|τ| dt over both actuators'. The paper: the motor's contribution is much smaller than the \
PAM's, yet it greatly improves tracking; it peaks earlier than the PAM in each upward movement at 1 Hz; and it \
sometimes pushes against the PAM (Fig. 9), which the column \"time the motor pushes down\" measures over the run's \
second half: on our forearm it never does once the start-up is over (the claim's sweep finds it with a lighter \
forearm). Deadline emulation on.",
    set: COMMON,
    variants: &[
        Variant { label: "Two-stage @ 0.25 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "PAM-only @ 0.25 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("controller.input_off", "1,0"), ("scenario.frequency", "0.25")], seeds: &[] },
        Variant { label: "Two-stage @ 0.5 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "PAM-only @ 0.5 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("controller.input_off", "1,0"), ("scenario.frequency", "0.5")], seeds: &[] },
        Variant { label: "Two-stage @ 1 Hz", plant: "hybrid-pam", controller: "two-stage-mpc", scenario: "sine", set: &[("scenario.frequency", "1")], seeds: &[] },
        Variant { label: "PAM-only @ 1 Hz", plant: "hybrid-pam", controller: "ilqg-mpc", scenario: "sine", set: &[("controller.strategy", "coarse-20ms"), ("controller.input_off", "1,0"), ("scenario.frequency", "1")], seeds: &[] },
    ],
    columns: &[
        Column { key: "rms", label: "RMS tracking error", value: "rms_error", unit: "deg", scale: DEG },
        Column { key: "share_p", label: "PAM torque share", value: "torque_share@tau_p", unit: "", scale: 1.0 },
        Column { key: "share_m", label: "motor torque share", value: "torque_share@tau_m", unit: "", scale: 1.0 },
        Column { key: "tau_p", label: "mean |τ_p|", value: "torque_mean_abs@tau_p", unit: "N·m", scale: 1.0 },
        Column { key: "tau_m", label: "mean |τ_m|", value: "torque_mean_abs@tau_m", unit: "N·m", scale: 1.0 },
        Column { key: "neg_m", label: "time the motor pushes down, second half (τ_m < 0)", value: "torque_steady_negative_share@tau_m", unit: "", scale: 1.0 },
        Column { key: "cost", label: "accumulated cost (12)", value: "running_cost", unit: "", scale: 1.0 },
    ],
    paper_values: &[
        PaperValue { variant: "Two-stage @ 1 Hz", column: "share_m", value: f64::NAN, text: "much smaller than the PAM's", source: "Fig. 8a, section 5.3", note: MODEL_NOTE },
        PaperValue { variant: "PAM-only @ 1 Hz", column: "rms", value: f64::NAN, text: "clearly worse than the hybrid", source: "Fig. 8b", note: MODEL_NOTE },
    ],
    charts: &[],
    bars: &[Bars { column: "rms", line: None }, Bars { column: "share_m", line: None }],
    tuning: &[],
    claims: FIG8_CLAIMS,
};

/// The valve's pressure time constant T_p / k_vp, unstated.
const VALVE: SweepAxis = SweepAxis {
    key: "plant.tp",
    lo: 0.42,
    hi: 4.2,
    log: true,
    why: "T_p of eq. (10), unstated: pressure time constants T_p / k_vp of 0.05–0.5 s, a proportional valve on a short tube to a slow one on a long tube",
};

/// The motor's torque constant, unstated.
const MOTOR: SweepAxis = SweepAxis {
    key: "plant.km",
    lo: 0.03,
    hi: 0.3,
    log: true,
    why: "the motor's torque per volt, unstated (\"small and lightweight\"): 0.15–1.5 N·m at 5 V against the PAM's few N·m",
};

/// The forearm's moving mass, unstated.
const MASS: SweepAxis = SweepAxis {
    key: "plant.m",
    lo: 0.3,
    hi: 2.7,
    log: true,
    why: "the forearm's moving mass at l_c = 0.15 m, unstated: from a light link to the whole robot's 2.7 kg (§4: \"The forearm robot weighed 2.7 kg\")",
};

/// The two unstated forearm parameters that set how much a late or coarse command costs.
const FOREARM: &[SweepAxis] = &[VALVE, MOTOR];

/// Fig. 3a against the 4 ms period, as stated: the bound read exactly.
const PERIOD: Tolerance = Tolerance {
    rel: 0.0,
    abs: 0.0,
    reason: "the paper states only which side of the 4 ms period each maximum lies",
};

/// Fig. 3a's statement for a fine strategy: its longest solve (pauses left out) over 4 ms.
const fn overran(id: &'static str, variant: &'static str, statement: &'static str) -> Claim {
    Claim {
        id,
        source: "Fig. 3a, §5.1",
        statement,
        paper: Expect::Above(4000.0),
        paper_text: "> 4 000 µs",
        unit: "µs",
        ours: Ours::Value((variant, "solve_max")),
        tolerance: PERIOD,
        role: Role::Calibration,
        reason: None,
        sweep: &[],
    }
}

/// Fig. 3a's statement for a coarse or the two-stage strategy: within 4 ms.
const fn within(id: &'static str, variant: &'static str, statement: &'static str) -> Claim {
    Claim {
        paper: Expect::Below(4000.0),
        paper_text: "< 4 000 µs",
        ..overran(id, variant, statement)
    }
}

/// An ordering (a rank or a ratio against 1), read as stated.
const fn order(
    id: &'static str,
    source: &'static str,
    statement: &'static str,
    paper: Expect,
    paper_text: &'static str,
    ours: Ours,
    reason: Option<Reason>,
) -> Claim {
    Claim::prediction(
        id,
        source,
        statement,
        paper,
        paper_text,
        "",
        ours,
        Tolerance::EXACT,
        reason,
    )
}

/// "Similar" read as within a tenth: a ratio in [0.9, 1.1].
const fn similar(id: &'static str, statement: &'static str, ours: Ours) -> Claim {
    Claim {
        tolerance: Tolerance {
            rel: 0.0,
            abs: 0.0,
            reason: "\"similar\" read as within a tenth",
        },
        ..order(
            id,
            "§5.1, Fig. 3b",
            statement,
            Expect::Range(0.9, 1.1),
            "0.9–1.1",
            ours,
            None,
        )
    }
}

/// "Sometimes" read as at least 1 % of the run.
const SOMETIMES: Tolerance = Tolerance {
    rel: 0.0,
    abs: 0.0,
    reason: "\"sometimes\" read as at least 1 % of the run once the start-up is over (13 control steps of the second half's 1 250)",
};

/// "Much smaller" / "greatly improved" read as a factor of two (as for papers 4 and 5).
const fn much(
    id: &'static str,
    source: &'static str,
    statement: &'static str,
    ours: Ours,
) -> Claim {
    Claim {
        tolerance: Tolerance {
            rel: 0.0,
            abs: 0.0,
            reason: "\"much\" / \"greatly\" read as a factor of two",
        },
        ..order(
            id,
            source,
            statement,
            Expect::Below(0.5),
            "< 0.5",
            ours,
            None,
        )
    }
}

/// Fig. 3a's statement per strategy and frequency: the calibration target of [`PAPER_SLOWDOWN`].
const FIG3_CLAIMS: &[Claim] = &[
    overran("paper1.fig3a.fine4_overran_0p25hz", "Fine 4ms @ 0.25 Hz", "\"all of the maximum computational times of the fine strategies exceeded the threshold\" (Fine 4ms, 0.25 Hz)"),
    overran("paper1.fig3a.fine8_overran_0p25hz", "Fine 8ms @ 0.25 Hz", "\"all of the maximum computational times of the fine strategies exceeded the threshold\" (Fine 8ms, 0.25 Hz)"),
    within("paper1.fig3a.coarse20_within_0p25hz", "Coarse 20ms @ 0.25 Hz", "\"… but not the coarse and proposed strategies\" (Coarse 20ms, 0.25 Hz)"),
    within("paper1.fig3a.coarse40_within_0p25hz", "Coarse 40ms @ 0.25 Hz", "\"… but not the coarse and proposed strategies\" (Coarse 40ms, 0.25 Hz)"),
    within("paper1.fig3a.two_stage_within_0p25hz", "Two-stage @ 0.25 Hz", "\"… but not the coarse and proposed strategies\" (Two-stage, 0.25 Hz)"),
    overran("paper1.fig3a.fine4_overran_0p5hz", "Fine 4ms @ 0.5 Hz", "\"all of the maximum computational times of the fine strategies exceeded the threshold\" (Fine 4ms, 0.5 Hz)"),
    overran("paper1.fig3a.fine8_overran_0p5hz", "Fine 8ms @ 0.5 Hz", "\"all of the maximum computational times of the fine strategies exceeded the threshold\" (Fine 8ms, 0.5 Hz)"),
    within("paper1.fig3a.coarse20_within_0p5hz", "Coarse 20ms @ 0.5 Hz", "\"… but not the coarse and proposed strategies\" (Coarse 20ms, 0.5 Hz)"),
    within("paper1.fig3a.coarse40_within_0p5hz", "Coarse 40ms @ 0.5 Hz", "\"… but not the coarse and proposed strategies\" (Coarse 40ms, 0.5 Hz)"),
    within("paper1.fig3a.two_stage_within_0p5hz", "Two-stage @ 0.5 Hz", "\"… but not the coarse and proposed strategies\" (Two-stage, 0.5 Hz)"),
    overran("paper1.fig3a.fine4_overran_1hz", "Fine 4ms @ 1 Hz", "\"all of the maximum computational times of the fine strategies exceeded the threshold\" (Fine 4ms, 1 Hz)"),
    overran("paper1.fig3a.fine8_overran_1hz", "Fine 8ms @ 1 Hz", "\"all of the maximum computational times of the fine strategies exceeded the threshold\" (Fine 8ms, 1 Hz)"),
    within("paper1.fig3a.coarse20_within_1hz", "Coarse 20ms @ 1 Hz", "\"… but not the coarse and proposed strategies\" (Coarse 20ms, 1 Hz)"),
    within("paper1.fig3a.coarse40_within_1hz", "Coarse 40ms @ 1 Hz", "\"… but not the coarse and proposed strategies\" (Coarse 40ms, 1 Hz)"),
    within("paper1.fig3a.two_stage_within_1hz", "Two-stage @ 1 Hz", "\"… but not the coarse and proposed strategies\" (Two-stage, 1 Hz)"),
    Claim { sweep: FOREARM, ..order("paper1.fig3b.fine4_largest_0p25hz", "Fig. 3b, §5.1", "\"Fine 4ms strategy resulted in the largest total cost for all the target frequencies\" (0.25 Hz: its rank by cost, smallest first)",
        Expect::Number(5.0), "rank 5 of 5", Ours::Rank { column: "cost", variant: "Fine 4ms @ 0.25 Hz", others: &["Fine 8ms @ 0.25 Hz", "Coarse 20ms @ 0.25 Hz", "Coarse 40ms @ 0.25 Hz", "Two-stage @ 0.25 Hz"] }, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for a slow valve with a weak motor (T_p/k_vp ≥ 0.28 s with k_m ≤ 0.053 N·m/V: 4 of 25 cells of the valve × motor sweep); on our forearm (0.15 s, 0.1 N·m/V) Fine 4ms ranks 3rd of 5. Eq. (12a)'s sum is dominated by the PAM torque that holds the arm against gravity and the five strategies' costs lie within 3 % of each other; a fine solve that overruns (by at most four periods at the calibrated hardware factor) takes effect late and costs little on a joint whose pressure answers in 150 ms, so the fine strategies do not fail as in the paper's Figs. 5 and 7. We keep eq. (12a)'s torque term as printed, w_τ(τ_p² + τ_m²)" })) },
    order("paper1.fig3b.fine8_below_fine4_0p25hz", "§5.1", "\"Fine 8ms strategy shows better performance than Fine 4ms\" (0.25 Hz, cost Fine 8ms / Fine 4ms)",
        Expect::Below(1.0), "< 1", Ours::Ratio(("Fine 8ms @ 0.25 Hz", "cost"), ("Fine 4ms @ 0.25 Hz", "cost")), None),
    Claim { sweep: FOREARM, ..order("paper1.fig3b.coarse20_best_standard_0p25hz", "§5.1", "\"Coarse 20ms strategy shows the best performance in all the standard MPC implementations\" (0.25 Hz: its rank by cost among the four)",
        Expect::Number(1.0), "rank 1 of 4", Ours::Rank { column: "cost", variant: "Coarse 20ms @ 0.25 Hz", others: &["Fine 4ms @ 0.25 Hz", "Fine 8ms @ 0.25 Hz", "Coarse 40ms @ 0.25 Hz"] }, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in one corner of the valve × motor sweep (T_p/k_vp = 0.5 s with k_m = 0.03 N·m/V); elsewhere a fine strategy is cheaper (rank 2–4 of 4). Eq. (12a)'s sum is dominated by the PAM torque that holds the arm against gravity and the five strategies' costs lie within 3 % of each other; a fine solve that overruns (by at most four periods at the calibrated hardware factor) takes effect late and costs little on a joint whose pressure answers in 150 ms, so the fine strategies do not fail as in the paper's Figs. 5 and 7. We keep eq. (12a)'s torque term as printed, w_τ(τ_p² + τ_m²)" })) },
    order("paper1.fig3b.two_stage_below_coarse20_0p25hz", "§5.1, Fig. 3b", "\"our proposed approach shows even better performance than Coarse 20ms for all the target frequencies\" (0.25 Hz, cost Two-stage / Coarse 20ms)",
        Expect::Below(1.0), "< 1", Ours::Ratio(("Two-stage @ 0.25 Hz", "cost"), ("Coarse 20ms @ 0.25 Hz", "cost")), None),
    Claim { sweep: FOREARM, ..order("paper1.fig3b.fine4_largest_0p5hz", "Fig. 3b, §5.1", "\"Fine 4ms strategy resulted in the largest total cost for all the target frequencies\" (0.5 Hz: its rank by cost, smallest first)",
        Expect::Number(5.0), "rank 5 of 5", Ours::Rank { column: "cost", variant: "Fine 4ms @ 0.5 Hz", others: &["Fine 8ms @ 0.5 Hz", "Coarse 20ms @ 0.5 Hz", "Coarse 40ms @ 0.5 Hz", "Two-stage @ 0.5 Hz"] }, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds only for the slowest valve with a weak motor (T_p/k_vp = 0.5 s, k_m ≤ 0.053 N·m/V: 2 of 25 cells of the sweep); on our forearm Fine 4ms ranks 2nd of 5. Eq. (12a)'s sum is dominated by the PAM torque that holds the arm against gravity and the five strategies' costs lie within 3 % of each other; a fine solve that overruns (by at most four periods at the calibrated hardware factor) takes effect late and costs little on a joint whose pressure answers in 150 ms, so the fine strategies do not fail as in the paper's Figs. 5 and 7. We keep eq. (12a)'s torque term as printed, w_τ(τ_p² + τ_m²)" })) },
    Claim { sweep: FOREARM, ..order("paper1.fig3b.fine8_below_fine4_0p5hz", "§5.1", "\"Fine 8ms strategy shows better performance than Fine 4ms\" (0.5 Hz, cost Fine 8ms / Fine 4ms)",
        Expect::Below(1.0), "< 1", Ours::Ratio(("Fine 8ms @ 0.5 Hz", "cost"), ("Fine 4ms @ 0.5 Hz", "cost")), Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in 6 of 25 scattered cells of the valve × motor sweep: Fine 8ms and Fine 4ms cost the same to within 0.6 % over the whole sweep, so the sign of their difference is not a property of either strategy on our forearm" })) },
    Claim { sweep: FOREARM, ..order("paper1.fig3b.coarse20_best_standard_0p5hz", "§5.1", "\"Coarse 20ms strategy shows the best performance in all the standard MPC implementations\" (0.5 Hz: its rank by cost among the four)",
        Expect::Number(1.0), "rank 1 of 4", Ours::Rank { column: "cost", variant: "Coarse 20ms @ 0.5 Hz", others: &["Fine 4ms @ 0.5 Hz", "Fine 8ms @ 0.5 Hz", "Coarse 40ms @ 0.5 Hz"] }, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere in the valve × motor sweep (rank 2–4 of 4). Eq. (12a)'s sum is dominated by the PAM torque that holds the arm against gravity and the five strategies' costs lie within 3 % of each other; a fine solve that overruns (by at most four periods at the calibrated hardware factor) takes effect late and costs little on a joint whose pressure answers in 150 ms, so the fine strategies do not fail as in the paper's Figs. 5 and 7. We keep eq. (12a)'s torque term as printed, w_τ(τ_p² + τ_m²)" })) },
    order("paper1.fig3b.two_stage_below_coarse20_0p5hz", "§5.1, Fig. 3b", "\"our proposed approach shows even better performance than Coarse 20ms for all the target frequencies\" (0.5 Hz, cost Two-stage / Coarse 20ms)",
        Expect::Below(1.0), "< 1", Ours::Ratio(("Two-stage @ 0.5 Hz", "cost"), ("Coarse 20ms @ 0.5 Hz", "cost")), None),
    Claim { sweep: FOREARM, ..order("paper1.fig3b.fine4_largest_1hz", "Fig. 3b, §5.1", "\"Fine 4ms strategy resulted in the largest total cost for all the target frequencies\" (1 Hz: its rank by cost, smallest first)",
        Expect::Number(5.0), "rank 5 of 5", Ours::Rank { column: "cost", variant: "Fine 4ms @ 1 Hz", others: &["Fine 8ms @ 1 Hz", "Coarse 20ms @ 1 Hz", "Coarse 40ms @ 1 Hz", "Two-stage @ 1 Hz"] }, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere in the valve × motor sweep (rank 1–4; 1, the cheapest, on our forearm), nor across the hardware factors that reproduce Fig. 3a (14.0–17.1). Eq. (12a)'s sum is dominated by the PAM torque that holds the arm against gravity and the five strategies' costs lie within 3 % of each other; a fine solve that overruns (by at most four periods at the calibrated hardware factor) takes effect late and costs little on a joint whose pressure answers in 150 ms, so the fine strategies do not fail as in the paper's Figs. 5 and 7. We keep eq. (12a)'s torque term as printed, w_τ(τ_p² + τ_m²)" })) },
    Claim { sweep: FOREARM, ..order("paper1.fig3b.fine8_below_fine4_1hz", "§5.1", "\"Fine 8ms strategy shows better performance than Fine 4ms\" (1 Hz, cost Fine 8ms / Fine 4ms)",
        Expect::Below(1.0), "< 1", Ours::Ratio(("Fine 8ms @ 1 Hz", "cost"), ("Fine 4ms @ 1 Hz", "cost")), Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in 5 of 25 cells of the valve × motor sweep, mostly slow valves with weak motors: Fine 8ms and Fine 4ms cost the same to within 0.6 % over the whole sweep, so the sign of their difference is not a property of either strategy on our forearm" })) },
    Claim { sweep: FOREARM, ..order("paper1.fig3b.coarse20_best_standard_1hz", "§5.1", "\"Coarse 20ms strategy shows the best performance in all the standard MPC implementations\" (1 Hz: its rank by cost among the four)",
        Expect::Number(1.0), "rank 1 of 4", Ours::Rank { column: "cost", variant: "Coarse 20ms @ 1 Hz", others: &["Fine 4ms @ 1 Hz", "Fine 8ms @ 1 Hz", "Coarse 40ms @ 1 Hz"] }, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere in the valve × motor sweep (rank 2–4 of 4). Eq. (12a)'s sum is dominated by the PAM torque that holds the arm against gravity and the five strategies' costs lie within 3 % of each other; a fine solve that overruns (by at most four periods at the calibrated hardware factor) takes effect late and costs little on a joint whose pressure answers in 150 ms, so the fine strategies do not fail as in the paper's Figs. 5 and 7. We keep eq. (12a)'s torque term as printed, w_τ(τ_p² + τ_m²)" })) },
    order("paper1.fig3b.two_stage_below_coarse20_1hz", "§5.1, Fig. 3b", "\"our proposed approach shows even better performance than Coarse 20ms for all the target frequencies\" (1 Hz, cost Two-stage / Coarse 20ms)",
        Expect::Below(1.0), "< 1", Ours::Ratio(("Two-stage @ 1 Hz", "cost"), ("Coarse 20ms @ 1 Hz", "cost")), None),
    similar("paper1.fig3b.coarse20_similar_0p25hz", "\"The coarse strategies and proposed strategy showed similar tracking performance for the target sinusoidal trajectory of 0.25 Hz\" (cost Coarse 20ms / Two-stage)",
        Ours::Ratio(("Coarse 20ms @ 0.25 Hz", "cost"), ("Two-stage @ 0.25 Hz", "cost"))),
    order("paper1.fig3b.coarse20_rises_0p25hz_0p5hz", "§5.1, Fig. 3b", "\"for the coarse strategies, the total cost gradually increased for the target trajectories with higher frequencies\" (Coarse 20ms, cost at 0.5 Hz / at 0.25 Hz)",
        Expect::Above(1.0), "> 1", Ours::Ratio(("Coarse 20ms @ 0.5 Hz", "cost"), ("Coarse 20ms @ 0.25 Hz", "cost")), None),
    order("paper1.fig3b.coarse20_rises_0p5hz_1hz", "§5.1, Fig. 3b", "\"for the coarse strategies, the total cost gradually increased for the target trajectories with higher frequencies\" (Coarse 20ms, cost at 1 Hz / at 0.5 Hz)",
        Expect::Above(1.0), "> 1", Ours::Ratio(("Coarse 20ms @ 1 Hz", "cost"), ("Coarse 20ms @ 0.5 Hz", "cost")), None),
    similar("paper1.fig3b.coarse40_similar_0p25hz", "\"The coarse strategies and proposed strategy showed similar tracking performance for the target sinusoidal trajectory of 0.25 Hz\" (cost Coarse 40ms / Two-stage)",
        Ours::Ratio(("Coarse 40ms @ 0.25 Hz", "cost"), ("Two-stage @ 0.25 Hz", "cost"))),
    order("paper1.fig3b.coarse40_rises_0p25hz_0p5hz", "§5.1, Fig. 3b", "\"for the coarse strategies, the total cost gradually increased for the target trajectories with higher frequencies\" (Coarse 40ms, cost at 0.5 Hz / at 0.25 Hz)",
        Expect::Above(1.0), "> 1", Ours::Ratio(("Coarse 40ms @ 0.5 Hz", "cost"), ("Coarse 40ms @ 0.25 Hz", "cost")), None),
    order("paper1.fig3b.coarse40_rises_0p5hz_1hz", "§5.1, Fig. 3b", "\"for the coarse strategies, the total cost gradually increased for the target trajectories with higher frequencies\" (Coarse 40ms, cost at 1 Hz / at 0.5 Hz)",
        Expect::Above(1.0), "> 1", Ours::Ratio(("Coarse 40ms @ 1 Hz", "cost"), ("Coarse 40ms @ 0.5 Hz", "cost")), None),
    order("paper1.fig6.two_stage_least_error_0p25hz", "Fig. 6, §5.2", "\"our proposed approach outperformed the standard MPC implementations\" (0.25 Hz: Two-stage's rank by RMS error among it, Fine 4ms and Coarse 20ms, the three of Figs. 5–6)",
        Expect::Number(1.0), "rank 1 of 3", Ours::Rank { column: "rms", variant: "Two-stage @ 0.25 Hz", others: &["Fine 4ms @ 0.25 Hz", "Coarse 20ms @ 0.25 Hz"] }, None),
    order("paper1.fig6.two_stage_least_error_1hz", "Fig. 6, §5.2", "\"our proposed approach outperformed the standard MPC implementations\" (1 Hz: Two-stage's rank by RMS error among it, Fine 4ms and Coarse 20ms, the three of Figs. 5–6)",
        Expect::Number(1.0), "rank 1 of 3", Ours::Rank { column: "rms", variant: "Two-stage @ 1 Hz", others: &["Fine 4ms @ 1 Hz", "Coarse 20ms @ 1 Hz"] }, None),
];

/// Fig. 4: the two-stage cost the lowest at every voltage weight.
const FIG4_CLAIMS: &[Claim] = &[
    Claim { sweep: FOREARM, ..order("paper1.fig4.two_stage_lowest_wv0p02", "Fig. 4, §5.1", "\"The proposed approach shows the best control performance regardless of the weight settings\" (w_v = 0.02: Two-stage's rank by cost, smallest first)",
        Expect::Number(1.0), "rank 1 of 5", Ours::Rank { column: "cost", variant: "Two-stage @ 1 Hz, w_v = 0.02", others: &["Fine 4ms @ 1 Hz, w_v = 0.02", "Fine 8ms @ 1 Hz, w_v = 0.02", "Coarse 20ms @ 1 Hz, w_v = 0.02", "Coarse 40ms @ 1 Hz, w_v = 0.02"] }, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for a stronger motor (k_m ≥ 0.17 N·m/V for most valves: 10 of 25 cells of the valve × motor sweep); with ours (0.1 N·m/V) Coarse 40ms is cheaper" })) },
    Claim { sweep: FOREARM, ..order("paper1.fig4.two_stage_lowest_wv0p002", "Fig. 4, §5.1", "\"The proposed approach shows the best control performance regardless of the weight settings\" (w_v = 0.002: Two-stage's rank by cost, smallest first)",
        Expect::Number(1.0), "rank 1 of 5", Ours::Rank { column: "cost", variant: "Two-stage @ 1 Hz, w_v = 0.002", others: &["Fine 4ms @ 1 Hz, w_v = 0.002", "Fine 8ms @ 1 Hz, w_v = 0.002", "Coarse 20ms @ 1 Hz, w_v = 0.002", "Coarse 40ms @ 1 Hz, w_v = 0.002"] }, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere in the valve × motor sweep (rank 2–5 of 5): the fine strategies, whose late solves cost little here, are cheaper. Eq. (12a)'s sum is dominated by the PAM torque that holds the arm against gravity and the five strategies' costs lie within 3 % of each other; a fine solve that overruns (by at most four periods at the calibrated hardware factor) takes effect late and costs little on a joint whose pressure answers in 150 ms, so the fine strategies do not fail as in the paper's Figs. 5 and 7. We keep eq. (12a)'s torque term as printed, w_τ(τ_p² + τ_m²)" })) },
    Claim { sweep: FOREARM, ..order("paper1.fig4.two_stage_lowest_wv0p0002", "Fig. 4, §5.1", "\"The proposed approach shows the best control performance regardless of the weight settings\" (w_v = 0.0002: Two-stage's rank by cost, smallest first)",
        Expect::Number(1.0), "rank 1 of 5", Ours::Rank { column: "cost", variant: "Two-stage @ 1 Hz, w_v = 0.0002", others: &["Fine 4ms @ 1 Hz, w_v = 0.0002", "Fine 8ms @ 1 Hz, w_v = 0.0002", "Coarse 20ms @ 1 Hz, w_v = 0.0002", "Coarse 40ms @ 1 Hz, w_v = 0.0002"] }, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere in the valve × motor sweep (rank 4–5 of 5): the fine stage re-optimises only the motor with the pressure frozen (eq. (11a)) and prices only the deviation v, so at a cheap voltage it tracks better by leaving the PAM more torque to supply, and w_τ τ_p² outweighs what it saves (the experiment's explanation splits the cost)" })) },
];

/// Fig. 9: the motor against the PAM, at both frequencies the figure shows.
const ANTAGONIST: Reason = Reason {
    kind: ReasonKind::UnstatedParameter,
    text: "on our forearm (1 kg at l_c = 0.15 m: 1.47 N·m of gravity against the motor's 0.5 N·m) the motor shares the holding torque and never pushes down after the start: eq. (12a)'s w_τ(τ_p² + τ_m²) splits a static load between the two rather than setting them against each other. It holds for a lighter forearm (m ≤ 0.9 kg at 1 Hz, m ≤ 0.4 kg at 0.25 Hz: the sweep of plant.m), where the load no longer needs the motor's help",
};

/// Fig. 8: the motor's small share, and its large effect on tracking.
const FIG8_CLAIMS: &[Claim] = &[
    Claim {
        sweep: &[MASS],
        ..Claim::prediction("paper1.fig9.motor_antagonistic_0p25hz", "Fig. 9",
            "\"the electric motor sometimes acted like antagonistic muscle in both cases … by properly generating force to opposite direction of force generated by PAM\" (0.25 Hz, Two-stage: the share of the run's second half with τ_m < 0; the PAM only pulls)",
            Expect::Above(0.01), "> 1 % of the second half", "", Ours::Value(("Two-stage @ 0.25 Hz", "neg_m")), SOMETIMES, Some(ANTAGONIST))
    },
    Claim {
        sweep: &[MASS],
        ..Claim::prediction("paper1.fig9.motor_antagonistic_1hz", "Fig. 9",
            "\"… in both cases\" (1 Hz, Two-stage: the share of the run's second half with τ_m < 0)",
            Expect::Above(0.01), "> 1 % of the second half", "", Ours::Value(("Two-stage @ 1 Hz", "neg_m")), SOMETIMES, Some(ANTAGONIST))
    },
    much("paper1.fig8a.motor_much_smaller_0p25hz", "Fig. 8a, §5.3", "\"the contribution of the electric motor was much smaller than that of the PAM in terms of the amount of generated torque\" (0.25 Hz, Two-stage: motor share / PAM share)",
        Ours::Ratio(("Two-stage @ 0.25 Hz", "share_m"), ("Two-stage @ 0.25 Hz", "share_p"))),
    much("paper1.fig8a.motor_much_smaller_0p5hz", "Fig. 8a, §5.3", "\"the contribution of the electric motor was much smaller than that of the PAM in terms of the amount of generated torque\" (0.5 Hz, Two-stage: motor share / PAM share)",
        Ours::Ratio(("Two-stage @ 0.5 Hz", "share_m"), ("Two-stage @ 0.5 Hz", "share_p"))),
    much("paper1.fig8a.motor_much_smaller_1hz", "Fig. 8a, §5.3", "\"the contribution of the electric motor was much smaller than that of the PAM in terms of the amount of generated torque\" (1 Hz, Two-stage: motor share / PAM share)",
        Ours::Ratio(("Two-stage @ 1 Hz", "share_m"), ("Two-stage @ 1 Hz", "share_p"))),
    much("paper1.fig8b.motor_improves_0p25hz", "Fig. 8b, §5.3", "\"The electric motor greatly improved the tracking performances\" (0.25 Hz, RMS error hybrid Two-stage / PAM-only)",
        Ours::Ratio(("Two-stage @ 0.25 Hz", "rms"), ("PAM-only @ 0.25 Hz", "rms"))),
    much("paper1.fig8b.motor_improves_0p5hz", "Fig. 8b, §5.3", "\"The electric motor greatly improved the tracking performances\" (0.5 Hz, RMS error hybrid Two-stage / PAM-only)",
        Ours::Ratio(("Two-stage @ 0.5 Hz", "rms"), ("PAM-only @ 0.5 Hz", "rms"))),
    much("paper1.fig8b.motor_improves_1hz", "Fig. 8b, §5.3", "\"The electric motor greatly improved the tracking performances\" (1 Hz, RMS error hybrid Two-stage / PAM-only)",
        Ours::Ratio(("Two-stage @ 1 Hz", "rms"), ("PAM-only @ 1 Hz", "rms"))),
];
