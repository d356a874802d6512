//! Paper 4 (thesis): the soft pneumatic joint's experiments.

use super::{Bars, ChartKind, Column, Experiment, PaperValue, Tuning, Variant};

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// PID against the linear MPC on the thesis's step sequence (Tables 4.1–4.4's setting).
pub const PID_VS_MPC: Experiment = Experiment {
    id: "paper4-pid-vs-mpc",
    title: "Soft joint: PID vs linear MPC on the thesis's step sequence",
    paper: "Paper 4 — antagonistic pneumatic soft joint (thesis, chapters 4 and 6)",
    reproduces: "Table 4.1's setting: 30° steps from −60° to 60° every 10 s at 300 Hz, metrics of section 6.1",
    explanation: "The thesis measures its MPC on hardware with the step metrics of section 6.1 (rise 5–95 %, \
overshoot, 5 % settling band, steady-state error, oscillations). It reports no PID; the PID here is our \
baseline, tuned on our simulated joint. Beside our mpc-linear stand the thesis's numbers for its 4-state planar \
impedance MPC (Table 4.1): a model identified from drain/fill experiments on the real joint, while mpc-linear \
uses the Jacobian of the simulated joint itself — a better model than the thesis had — on a joint whose \
parameters the thesis does not give (ours are documented in plant::soft_joint). Differences are therefore \
expected; the thesis's text calls its rise time a 90 % rise time, its chapter 6 defines 5–95 %, which we use.",
    set: &[],
    variants: &[
        Variant { label: "PID", plant: "soft-joint", controller: "pid", scenario: "step-sequence", set: &[], seeds: &[] },
        Variant { label: "Linear MPC", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence", set: &[], seeds: &[] },
    ],
    columns: &[
        RISE, SETTLING, OVERSHOOT, SS_ERROR, OSCILLATIONS,
        Column { key: "ise", label: "ISE", value: "ise", unit: "deg²·s", scale: DEG * DEG },
        Column { key: "solve_p99", label: "solve time p99", value: "solve_time.p99_us", unit: "µs", scale: 1.0 },
        Column { key: "solve_max", label: "solve time max", value: "solve_time.max_us", unit: "µs", scale: 1.0 },
    ],
    paper_values: &[
        PaperValue { variant: "Linear MPC", column: "rise", value: 0.4552, text: "", source: "Table 4.1",
            note: "the thesis's 4-state planar impedance MPC on the hardware joint" },
        PaperValue { variant: "Linear MPC", column: "settling", value: 1.7785, text: "", source: "Table 4.1",
            note: "the thesis's 4-state planar impedance MPC on the hardware joint" },
        PaperValue { variant: "Linear MPC", column: "overshoot", value: 3.711, text: "", source: "Table 4.1",
            note: "the thesis's 4-state planar impedance MPC on the hardware joint" },
    ],
    charts: &[ChartKind::Phase],
    bars: &[
        Bars { column: "overshoot", line: None },
        Bars { column: "solve_max", line: Some(("control period (300 Hz)", "params.sim.control_period", 1e6)) },
    ],
    tuning: &[],
};

/// The thesis's MPC (section 4.1) as every paper-4 experiment below runs it: cost (4.1) with
/// the hand-tuned Q = 6.5, R = 0.01, S = 0.0005 (read in rad, rad/s and psi — the thesis names
/// no units; see control::mpc_cost), horizon 20 at 300 Hz, targets (4.3) with P_S = 10 psig,
/// |ΔP_D| ≤ 0.5 psi per step (150 psi/s, near the valve's own rate: the thesis's slew bound
/// only stops chattering; at the tracking MPC's 0.05 psi per step this short-sighted cost
/// limit-cycles), no integrator unless a variant sets one.
const THESIS_MPC: &[(&str, &str)] = &[
    ("controller.cost", "thesis"),
    ("controller.slew_max", "0.5"),
    ("controller.ki", "0"),
];

const RISE: Column = Column { key: "rise", label: "avg. rise time", value: "rise_time", unit: "s", scale: 1.0 };
const SETTLING: Column = Column { key: "settling", label: "avg. settling time", value: "settling_time", unit: "s", scale: 1.0 };
const OVERSHOOT: Column = Column { key: "overshoot", label: "avg. overshoot", value: "overshoot_pct", unit: "%", scale: 1.0 };
const SS_ERROR: Column = Column { key: "ss_error", label: "avg. steady-state error", value: "steady_state_error", unit: "deg", scale: DEG };
const OSCILLATIONS: Column = Column { key: "oscillations", label: "avg. oscillations", value: "oscillations", unit: "", scale: 1.0 };
/// Section 6.1's step metrics.
const STEP_COLUMNS: &[Column] = &[RISE, SETTLING, OVERSHOOT, SS_ERROR, OSCILLATIONS];

const fn pv(variant: &'static str, column: &'static str, value: f64, source: &'static str) -> PaperValue {
    pv_of(variant, column, value, source, "the thesis's MPC on the hardware Grub")
}

const fn pv_of(variant: &'static str, column: &'static str, value: f64, source: &'static str, note: &'static str) -> PaperValue {
    PaperValue { variant, column, value, text: "", source, note }
}

/// Tables 4.1, 4.2, 4.4: one MPC, four models of the joint, the step sequence.
pub const MODELS: Experiment = Experiment {
    id: "paper4-models",
    title: "Soft joint: the thesis's MPC on each identified model",
    paper: "Paper 4 — antagonistic pneumatic soft joint (thesis, chapters 3–4)",
    reproduces: "Tables 4.1, 4.2 and 4.4: 30° steps from −60° to 60° every 10 s at 300 Hz",
    explanation: "Each model is identified on a simulated bench with seeded sensor noise (drain/fill map, pressure \
steps, load cell, driven link: control::soft_models), never read from the joint's parameters, and drives the same \
MPC (cost 4.1, targets 4.3). The torque model runs with the integrator of eqs. (4.4)–(4.6) (k_i = 5 /s, K_es = 0.02: \
chosen from a handful of runs, as the thesis tuned its own to minimise overshoot); the impedance models without, as \
in the thesis. 'simulated-joint Jacobian' is a yardstick the thesis did not have: the same MPC on the exact \
linearisation of the joint it controls. The thesis's claim that the 4-state models overshoot far less than the \
2-state one does not hold here for the planar model, and we know why: eq. (3.9) puts the commanded pressure P_D \
straight into the angular acceleration (K_s α (P_D − P)), while in the joint torque follows the bladder pressure, \
which lags P_D by 1/a = 125 ms — longer than the 67 ms horizon. The planar model therefore believes it can stop \
the link at once by reversing P_D; its plans are bang-bang and the joint cycles. Its steady state is also a family \
(θ enters no derivative), held only by the low-weight targets. The torque model, whose torque follows P, tracks. \
The 'learned' variant (section 3.4) trains a 6-16-16-1 sigmoid network of θ[k+1] on 240 s of randomised pressure \
steps (identify::learned; about a second) and puts the slope of the network's own rest-angle map into the planar \
form (3.28)–(3.30) — the slope, not the one-step gradient of eq. (3.27), which is ten to thousands of times smaller. \
That slope matches the joint's within 10 %, yet the variant cycles like the planar one: it shares eq. (3.29)'s \
structure, so the map was never the problem. With valves ten times faster (plant.a = plant.b = 80) it tracks \
(19 % overshoot, 0.47 s settling — the thesis's DNN: 18.2 %, 1.19 s).",
    set: THESIS_MPC,
    variants: &[
        Variant { label: "2-state", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "impedance2")], seeds: &[] },
        Variant { label: "4-state planar", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "impedance4")], seeds: &[] },
        Variant { label: "torque", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "torque"), ("controller.ki", "5"), ("controller.kes", "0.02")], seeds: &[] },
        Variant { label: "learned", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "learned")], seeds: &[] },
        Variant { label: "simulated-joint Jacobian", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "plant")], seeds: &[] },
    ],
    columns: STEP_COLUMNS,
    paper_values: &[
        pv("2-state", "rise", 1.191, "Table 4.1"),
        pv("2-state", "settling", 3.3156, "Table 4.1"),
        pv("2-state", "overshoot", 24.106, "Table 4.1"),
        pv("4-state planar", "rise", 0.4552, "Table 4.1"),
        pv("4-state planar", "settling", 1.7785, "Table 4.1"),
        pv("4-state planar", "overshoot", 3.711, "Table 4.1"),
        pv("torque", "rise", 1.320, "Table 4.2"),
        pv("torque", "settling", 2.284, "Table 4.2"),
        pv("torque", "overshoot", 2.610, "Table 4.2"),
        pv("learned", "rise", 0.376, "Table 4.4"),
        pv("learned", "settling", 1.188, "Table 4.4"),
        pv("learned", "overshoot", 18.174, "Table 4.4"),
    ],
    charts: &[ChartKind::Signals],
    bars: &[Bars { column: "overshoot", line: None }, Bars { column: "settling", line: None }],
    tuning: &[],
};

/// Table 4.3: the same controllers on a joint whose parameters moved.
pub const DRIFT: Experiment = Experiment {
    id: "paper4-drift",
    title: "Soft joint: the same MPC four months later (performance drift)",
    paper: "Paper 4 — antagonistic pneumatic soft joint (thesis, section 4.2.3)",
    reproduces: "Table 4.3: the 4-state planar MPC on the Grub as tuned and four months later",
    explanation: "The thesis blames reseated bladders and a shifted structure, without numbers. We move what reseating \
plausibly changes on the true joint only (true.*), keeping every model identified on the nominal bench: damping \
−30 % (true.k_d = 0.056) and bladder torque +10 % (true.beta0 = true.beta1 = 0.099). The thesis saw a faster rise \
and more overshoot; a less damped, stronger joint does the same to our torque-model MPC. Our planar-model MPC \
cycles on the nominal joint already (see paper4-models), so its drift is shown but means little.",
    set: THESIS_MPC,
    variants: &[
        Variant { label: "4-state planar", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "impedance4")], seeds: &[] },
        Variant { label: "4-state planar, 4 months later", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "impedance4"), ("true.k_d", "0.056"), ("true.beta0", "0.099"), ("true.beta1", "0.099")], seeds: &[] },
        Variant { label: "torque", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "torque"), ("controller.ki", "5"), ("controller.kes", "0.02")], seeds: &[] },
        Variant { label: "torque, 4 months later", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "torque"), ("controller.ki", "5"), ("controller.kes", "0.02"),
                   ("true.k_d", "0.056"), ("true.beta0", "0.099"), ("true.beta1", "0.099")], seeds: &[] },
    ],
    columns: STEP_COLUMNS,
    paper_values: &[
        pv("4-state planar", "rise", 0.4552, "Table 4.3"),
        pv("4-state planar", "settling", 1.7785, "Table 4.3"),
        pv("4-state planar", "overshoot", 3.711, "Table 4.3"),
        pv("4-state planar, 4 months later", "rise", 0.3642, "Table 4.3"),
        pv("4-state planar, 4 months later", "settling", 1.0288, "Table 4.3"),
        pv("4-state planar, 4 months later", "overshoot", 17.638, "Table 4.3"),
    ],
    charts: &[],
    bars: &[Bars { column: "overshoot", line: None }, Bars { column: "rise", line: None }],
    tuning: &[],
};

/// Section 4.3: the stiffness pressure P_S moves while the angle is held or stepped.
pub const STIFFNESS: Experiment = Experiment {
    id: "paper4-stiffness",
    title: "Soft joint: variable stiffness — P_S follows a sinusoid while θ is controlled",
    paper: "Paper 4 — antagonistic pneumatic soft joint (thesis, section 4.3)",
    reproduces: "Figs. 4.6–4.8: P_S sinusoid about 10 psig while θ is held (Fig. 4.6) or stepped ±30° (Figs. 4.7, 4.8)",
    explanation: "The targets of eq. (4.3) move with P_S, so both bladders rise and fall together and the joint \
stiffens and softens (a pneumatic spring's stiffness grows with pressure, eq. 4.7; ours by 0.016 N·m/rad per psi \
of total pressure) while the angle is controlled. The thesis used its planar model; we run the torque model, \
which tracks on our joint (the planar one cycles, see paper4-models), and show the planar one on Fig. 4.6. \
P_sum_error is the measured P0 + P1 minus the targets' sum, and K_joint the joint's stiffness −∂τ/∂θ at the \
measured state (the signals chart plots both: while θ is held, K_joint swings with P_S, 1.13–1.45 N·m/rad; \
on the ±30° steps the stiffening of eq. 3.15 beyond 15° dominates, up to 2.6 N·m/rad). The thesis reports the angle within 1° (Fig. 4.6) and \
within 2° once a step has settled (Figs. 4.7, 4.8). The hold is at 15° after a step at 0.5 s (holding 0° would be \
trivial for a symmetric joint: balanced pressures hold it at any P_S).",
    set: THESIS_MPC,
    variants: &[
        Variant { label: "Fig. 4.6: hold 15°, P_S 10 ± 5 psi at 0.2 Hz", plant: "soft-joint", controller: "mpc-linear", scenario: "step",
            set: &[("controller.model", "torque"), ("scenario.size", "0.2617993877991494"), ("sim.duration", "20"),
                   ("controller.p_s_amplitude", "5"), ("controller.p_s_frequency", "0.2")], seeds: &[] },
        Variant { label: "Fig. 4.6, planar model", plant: "soft-joint", controller: "mpc-linear", scenario: "step",
            set: &[("controller.model", "impedance4"), ("scenario.size", "0.2617993877991494"), ("sim.duration", "20"),
                   ("controller.p_s_amplitude", "5"), ("controller.p_s_frequency", "0.2")], seeds: &[] },
        Variant { label: "Fig. 4.7: ±30° at 0.2 Hz, P_S ± 2.5 psi at 0.13 Hz", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "torque"), ("scenario.from", "-0.5235987755982988"), ("scenario.to", "0.5235987755982988"),
                   ("scenario.increment", "1.0471975511965976"), ("scenario.dwell", "2.5"), ("scenario.round_trip", "true"),
                   ("scenario.repeat", "6"), ("sim.duration", "30"),
                   ("controller.p_s_amplitude", "2.5"), ("controller.p_s_frequency", "0.13")], seeds: &[] },
        Variant { label: "Fig. 4.8: ±30° at 0.13 Hz, P_S ± 2.5 psi at 0.2 Hz", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "torque"), ("scenario.from", "-0.5235987755982988"), ("scenario.to", "0.5235987755982988"),
                   ("scenario.increment", "1.0471975511965976"), ("scenario.dwell", "3.8461538461538463"), ("scenario.round_trip", "true"),
                   ("scenario.repeat", "4"), ("sim.duration", "30"),
                   ("controller.p_s_amplitude", "2.5"), ("controller.p_s_frequency", "0.2")], seeds: &[] },
    ],
    columns: &[
        Column { key: "ss_error", label: "avg. steady-state error", value: "steady_state_error", unit: "deg", scale: DEG },
        Column { key: "psum_mean", label: "mean |P0 + P1 − target sum|", value: "signal_mean_abs@P_sum_error", unit: "psi", scale: 1.0 },
        Column { key: "psum_max", label: "max |P0 + P1 − target sum|", value: "signal_max_abs@P_sum_error", unit: "psi", scale: 1.0 },
        Column { key: "k_mean", label: "mean joint stiffness", value: "signal_mean_abs@K_joint", unit: "N·m/rad", scale: 1.0 },
        Column { key: "k_max", label: "max joint stiffness", value: "signal_max_abs@K_joint", unit: "N·m/rad", scale: 1.0 },
    ],
    paper_values: &[
        PaperValue { variant: "Fig. 4.6: hold 15°, P_S 10 ± 5 psi at 0.2 Hz", column: "ss_error", value: 1.0, text: "< 1",
            source: "Fig. 4.6", note: "the thesis's planar-model MPC on the hardware Grub" },
        PaperValue { variant: "Fig. 4.7: ±30° at 0.2 Hz, P_S ± 2.5 psi at 0.13 Hz", column: "ss_error", value: 2.0, text: "< 2",
            source: "Fig. 4.7", note: "non-transient tracking error, the thesis's planar-model MPC" },
        PaperValue { variant: "Fig. 4.8: ±30° at 0.13 Hz, P_S ± 2.5 psi at 0.2 Hz", column: "ss_error", value: 2.0, text: "< 2",
            source: "Fig. 4.8", note: "non-transient tracking error, the thesis's planar-model MPC" },
    ],
    charts: &[ChartKind::Signals],
    bars: &[Bars { column: "psum_mean", line: None }, Bars { column: "ss_error", line: None }],
    tuning: &[],
};

/// W = [Q, R, S] searched in log ranges of five decades each around the hand-tuned
/// 6.5 / 0.01 / 0.0005: positive by construction (the thesis's fminsearch tried negative S).
const W_RANGES: &[&str] = &[
    "controller.q=0.01:1000:log",
    "controller.r=1e-5:10:log",
    "controller.s=1e-7:1:log",
];

const SET1: &[(&str, &str)] = &[
    ("controller.model", "impedance4"),
    ("controller.model_inertia", "1.5"),
    ("controller.model_k_d", "1.5"),
];
const SET2: &[(&str, &str)] = &[
    ("controller.model", "impedance4"),
    ("controller.model_k_s", "1.5"),
    ("controller.model_k_d", "0.5"),
];

const fn tuning_pv(variant: &'static str, column: &'static str, value: f64, source: &'static str) -> PaperValue {
    pv_of(variant, column, value, source, "the thesis's 4-state planar MPC with a disturbed model, on the hardware Grub")
}

/// Section 6.3: Nelder–Mead over the MPC weights on two disturbed models (Figs. 6.4–6.7).
pub const TUNING: Experiment = Experiment {
    id: "paper4-tuning",
    title: "Soft joint: automatic tuning of the MPC weights W = [Q, R, S] by Nelder–Mead",
    paper: "Paper 4 — antagonistic pneumatic soft joint (thesis, chapter 6)",
    reproduces: "Section 6.3, Figs. 6.4–6.7: the 4-state planar MPC with two disturbed models, hand-tuned and tuned on eq. (6.7)",
    explanation: "The thesis disturbs the MPC's model, not the joint: set 1 multiplies the model's I and K_d by 1.5, \
set 2 its K_s by 1.5 and K_d by 0.5 (controller.model_inertia, _k_d, _k_s on the identified planar model). Starting \
from the hand-tuned W = (6.5, 0.01, 0.0005), Nelder–Mead (fminsearch's coefficients) minimises eq. (6.7) with \
D = E = F = G = H = 1 (the thesis leaves them to the user) over the whole step sequence, one closed-loop run per \
candidate; W lives in log ranges of five decades, so a negative weight cannot be proposed. The thesis's fminsearch \
steps 5 % of each weight; on our joint the hand-tuned W sits in a limit cycle whose basin a 5 % simplex does not \
leave (40 iterations: eq. 6.7 from 218 to 206), so the first simplex steps 20 % of each log range. The thesis's \
claims hold in direction: tuning removes set 1's overshoot and oscillations and cuts set 2's steady-state error. \
But on our joint the hand-tuned W fails on the undisturbed model too (the 'hand-tuned' row: the planar model's \
pressure-lag limit cycle, see paper4-models), which the thesis's did not, so what the search repairs here is mostly \
that limit cycle rather than the disturbance; and our tuned set 2 does not oscillate, where the thesis's did \
(5 per step). search.iterations=N caps both searches (60 iterations each by default).",
    set: THESIS_MPC,
    variants: &[
        Variant { label: "hand-tuned", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "impedance4")], seeds: &[] },
        Variant { label: "set 1, hand-tuned", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence", set: SET1, seeds: &[] },
        Variant { label: "set 1, tuned", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence", set: SET1, seeds: &[] },
        Variant { label: "set 2, hand-tuned", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence", set: SET2, seeds: &[] },
        Variant { label: "set 2, tuned", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence", set: SET2, seeds: &[] },
    ],
    columns: &[
        Column { key: "eq6_7", label: "eq. (6.7)", value: "objective:paper4-eq6.7", unit: "", scale: 1.0 },
        RISE, SETTLING, OVERSHOOT, SS_ERROR, OSCILLATIONS,
        Column { key: "q", label: "Q", value: "params.controller.q", unit: "", scale: 1.0 },
        Column { key: "r", label: "R", value: "params.controller.r", unit: "", scale: 1.0 },
        Column { key: "s", label: "S", value: "params.controller.s", unit: "", scale: 1.0 },
    ],
    paper_values: &[
        tuning_pv("set 1, hand-tuned", "overshoot", 59.55, "section 6.3"),
        tuning_pv("set 1, hand-tuned", "oscillations", 4.0, "section 6.3"),
        tuning_pv("set 1, tuned", "overshoot", 2.38, "section 6.3"),
        tuning_pv("set 1, tuned", "oscillations", 0.125, "section 6.3"),
        tuning_pv("set 2, hand-tuned", "ss_error", 13.5, "section 6.3"),
        tuning_pv("set 2, tuned", "ss_error", 1.03, "section 6.3"),
        tuning_pv("set 2, tuned", "oscillations", 5.0, "section 6.3"),
    ],
    charts: &[],
    bars: &[Bars { column: "eq6_7", line: None }, Bars { column: "overshoot", line: None }, Bars { column: "ss_error", line: None }],
    tuning: &[
        Tuning {
            label: "set 1: the model's I and K_d +50 %",
            base: "set 1, tuned",
            method: "nelder-mead",
            params: W_RANGES,
            objective: "paper4-eq6.7",
            iterations: 60,
            agents: 0,
            initial_step: 0.2,
            seed: 1,
            apply_to: &["set 1, tuned"],
            paper: "fminsearch from W = (6.5, 0.01, 0.0005): eq. (6.7) down by over 60 % within 10 iterations, stopped by hand after 97 (Fig. 6.5)",
        },
        Tuning {
            label: "set 2: the model's K_s +50 %, K_d −50 %",
            base: "set 2, tuned",
            method: "nelder-mead",
            params: W_RANGES,
            objective: "paper4-eq6.7",
            iterations: 60,
            agents: 0,
            initial_step: 0.2,
            seed: 1,
            apply_to: &["set 2, tuned"],
            paper: "fminsearch from W = (6.5, 0.01, 0.0005): it tried negative S several times, each an instability (the spikes of Fig. 6.6)",
        },
    ],
};

const fn joint_col(key: &'static str, label: &'static str, value: &'static str, unit: &'static str, scale: f64) -> Column {
    Column { key, label, value, unit, scale }
}

/// The King Louie move (section 5.3): joints 0 and 1 from (−5°, 0°) to (−25°, 60°) at 15 s.
const KING_LOUIE_MOVE: &[(&str, &str)] = &[
    ("controller.cost", "thesis"),
    ("controller.slew_max", "0.5"),
    ("controller.ki", "0"),
    ("scenario.from", "-0.08726646259971647,0"),
    ("scenario.to", "-0.4363323129985824,1.0471975511965976"),
    ("scenario.time", "15"),
    ("sim.duration", "30"),
];

/// Section 5.3 (Fig. 5.3): King Louie's joints 0 and 1, one single-joint MPC per joint.
pub const KING_LOUIE: Experiment = Experiment {
    id: "paper4-king-louie",
    title: "Soft arm (King Louie): one single-joint MPC per joint, each model",
    paper: "Paper 4 — King Louie, joints 0 and 1 (thesis, chapter 5)",
    reproduces: "Section 5.3, Fig. 5.3: joints 0 and 1 from (−5°, 0°) to (−25°, 60°) at 15 s, 30 s in all",
    explanation: "As the thesis does, each joint runs its own copy of the chapter-4 MPC (cost 4.1, targets 4.3, \
horizon 20 at 300 Hz), blind to the other joint: mpc-linear with controller.independent_joints = true. Each joint's \
model is identified on its own bench experiments with the other joint's pressures held (plant::joint_view; the \
load-cell rig holds the whole arm), while the simulated arm couples the joints by inertia and by gravity in a \
vertical plane. The learned variant trains one network per joint, where the thesis's chapter-5 network took both \
joints' states (eq. 5.3) — its section 5.3 proposes separate networks as the remedy for joint 0's oscillations. \
The thesis gives no numbers for Fig. 5.3, only its ranking: the planar model best, the torque model \
next with oscillations, the 2-state worst, the DNN good on joint 1 and oscillating on joint 0. On our arm the ranking \
is not reproduced, for the reason paper4-models shows on the single joint: the planar and the learned models share \
eq. (3.29)'s structure, which puts P_D straight into θ̈ while the joint's torque follows the bladder pressure 125 ms \
behind, and both cycle on both joints; the torque model (with the integrator of paper4-models) settles both \
joints, joint 0 without offset, joint 1 within 6° — at 60° the targets (4.3), M = 12 psi/rad, ask for less pressure \
than the stiffened joint and gravity need, and the integrator freezes against the valve limit; the 2-state model \
rings on joint 0 (29 oscillations). The coupling is not what breaks the planar models: 'coupled Jacobian', one MPC \
on the exact linearisation of the whole arm at its operating point, settles both joints within a second but leaves \
12.6° on joint 1, where gravity at 60° is far from that linearisation.",
    set: KING_LOUIE_MOVE,
    variants: &[
        Variant { label: "2-state", plant: "soft-arm", controller: "mpc-linear", scenario: "multi-step",
            set: &[("controller.independent_joints", "true"), ("controller.model", "impedance2")], seeds: &[] },
        Variant { label: "4-state planar", plant: "soft-arm", controller: "mpc-linear", scenario: "multi-step",
            set: &[("controller.independent_joints", "true"), ("controller.model", "impedance4")], seeds: &[] },
        Variant { label: "torque", plant: "soft-arm", controller: "mpc-linear", scenario: "multi-step",
            set: &[("controller.independent_joints", "true"), ("controller.model", "torque"), ("controller.ki", "5"), ("controller.kes", "0.02")], seeds: &[] },
        Variant { label: "learned", plant: "soft-arm", controller: "mpc-linear", scenario: "multi-step",
            set: &[("controller.independent_joints", "true"), ("controller.model", "learned")], seeds: &[] },
        Variant { label: "coupled Jacobian", plant: "soft-arm", controller: "mpc-linear", scenario: "multi-step",
            set: &[("controller.model", "plant")], seeds: &[] },
    ],
    columns: &[
        joint_col("settling_0", "joint 0 settling time", "settling_time@q0", "s", 1.0),
        joint_col("settling_1", "joint 1 settling time", "settling_time@q1", "s", 1.0),
        joint_col("overshoot_0", "joint 0 overshoot", "overshoot_pct@q0", "%", 1.0),
        joint_col("overshoot_1", "joint 1 overshoot", "overshoot_pct@q1", "%", 1.0),
        joint_col("ss_error_0", "joint 0 steady-state error", "steady_state_error@q0", "deg", DEG),
        joint_col("ss_error_1", "joint 1 steady-state error", "steady_state_error@q1", "deg", DEG),
        joint_col("oscillations_0", "joint 0 oscillations", "oscillations@q0", "", 1.0),
        joint_col("oscillations_1", "joint 1 oscillations", "oscillations@q1", "", 1.0),
    ],
    paper_values: &[],
    charts: &[ChartKind::Phase],
    bars: &[Bars { column: "settling_0", line: None }, Bars { column: "settling_1", line: None }],
    tuning: &[],
};
