//! Paper 4 (thesis): the soft pneumatic joint's experiments.

use super::claims::{Claim, Expect, Ours, Reason, ReasonKind, Role, SweepAxis, Tolerance};
use super::{Bars, ChartKind, Column, Experiment, PaperValue, Tuning, Variant};

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// PID against the linear MPC on the thesis's step sequence (Tables 4.1–4.4's setting).
pub const PID_VS_MPC: Experiment = Experiment {
    id: "paper4-pid-vs-mpc",
    title: "Soft joint: PID vs linear MPC on the thesis's step sequence",
    paper: "Paper 4 — antagonistic pneumatic soft joint (thesis, chapters 4 and 6)",
    reproduces: "Table 4.1's setting: 30° steps from −60° to 60° every 10 s at 300 Hz, metrics of section 6.1",
    explanation: "The thesis measures its MPC on hardware with the step metrics of section 6.1 (rise 5–95 %, \
overshoot, 5 % settling band, steady-state error, oscillations). It reports no PID and has no counterpart of this \
comparison: both rows are ours (the PID tuned on our simulated joint, mpc-linear on the exact linearisation of the \
joint it controls), so no thesis value stands beside them; the thesis's own models are in paper4-models. The joint's \
unstated valve, inertia and damping are the calibrated ones (paper4-calibrate). The thesis's text calls its rise \
time a 90 % rise time, its chapter 6 defines 5–95 %, which we use.",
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
    // The thesis has no counterpart of this comparison: no thesis column.
    paper_values: &[],
    charts: &[ChartKind::Phase],
    bars: &[
        Bars { column: "overshoot", line: None },
        Bars { column: "solve_max", line: Some(("control period (300 Hz)", "params.sim.control_period", 1e6)) },
    ],
    tuning: &[],
    claims: &[],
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

const RISE: Column = Column {
    key: "rise",
    label: "avg. rise time",
    value: "rise_time",
    unit: "s",
    scale: 1.0,
};
const SETTLING: Column = Column {
    key: "settling",
    label: "avg. settling time",
    value: "settling_time",
    unit: "s",
    scale: 1.0,
};
const OVERSHOOT: Column = Column {
    key: "overshoot",
    label: "avg. overshoot",
    value: "overshoot_pct",
    unit: "%",
    scale: 1.0,
};
const SS_ERROR: Column = Column {
    key: "ss_error",
    label: "avg. steady-state error",
    value: "steady_state_error",
    unit: "deg",
    scale: DEG,
};
const OSCILLATIONS: Column = Column {
    key: "oscillations",
    label: "avg. oscillations",
    value: "oscillations",
    unit: "",
    scale: 1.0,
};
/// Section 6.1's step metrics.
const STEP_COLUMNS: &[Column] = &[RISE, SETTLING, OVERSHOOT, SS_ERROR, OSCILLATIONS];

const fn pv(
    variant: &'static str,
    column: &'static str,
    value: f64,
    source: &'static str,
) -> PaperValue {
    pv_of(
        variant,
        column,
        value,
        source,
        "the thesis's MPC on the hardware Grub",
    )
}

const fn pv_of(
    variant: &'static str,
    column: &'static str,
    value: f64,
    source: &'static str,
    note: &'static str,
) -> PaperValue {
    PaperValue {
        variant,
        column,
        value,
        text: "",
        source,
        note,
    }
}

const TABLE41_2STATE: &[PaperValue] = &[
    pv_of(
        "2-state, calibrated",
        "rise",
        1.191,
        "Table 4.1",
        "the calibration target: the thesis's 2-state MPC on the hardware Grub",
    ),
    pv_of(
        "2-state, calibrated",
        "settling",
        3.3156,
        "Table 4.1",
        "the calibration target: the thesis's 2-state MPC on the hardware Grub",
    ),
    pv_of(
        "2-state, calibrated",
        "overshoot",
        24.106,
        "Table 4.1",
        "the calibration target: the thesis's 2-state MPC on the hardware Grub",
    ),
];

/// The calibration of the joint's unstated valve, inertia and damping on Table 4.1's 2-state
/// row: the only numbers of the thesis fitted. Its optimum is the soft joint's defaults (the
/// `calibrated` preset); `plausible` keeps the values picked before.
pub const CALIBRATE: Experiment = Experiment {
    id: "paper4-calibrate",
    title: "Soft joint: calibrating the valve, inertia and damping on Table 4.1's 2-state row",
    paper: "Paper 4 — antagonistic pneumatic soft joint (thesis, chapters 3–4)",
    reproduces: "Table 4.1's 2-state row (rise 1.191 s, settling 3.3156 s, overshoot 24.106 %), the calibration target",
    explanation: "The thesis identifies its joint on hardware but prints none of the valve's a and b (eq. 3.4), the \
link's inertia I or its damping K_d. This experiment fits those three (a = b, I, K_d: unit static valve gain, as eq. 3.4 \
with b = a) to Table 4.1's 2-state row and to nothing else: Nelder–Mead (our tuner, seeded) from the plausible values \
a = b = 8 s⁻¹, I = 0.025 kg·m², K_d = 0.08 N·m·s/rad, minimising the sum of the three squared log ratios over \
the step sequence, the 2-state model identified anew on the simulated bench for every candidate. Ranges: a = b from \
0.5 to 80 s⁻¹ (pressure lags of 12 ms to 2 s: proportional valves filling bladders of a few hundred millilitres), \
I from 0.005 to 0.1 kg·m² (an inflatable link of 0.2–1 kg and 0.2–0.4 m), K_d from 0.01 to 0.5 N·m·s/rad (damping \
ratios from 0.02 to 1 at K_sm = 1.2 N·m/rad). Its optimum is the joint's default (plant.preset=calibrated); every \
other number of paper 4 is then a prediction. plant.preset=plausible runs any experiment with the old values.",
    set: THESIS_MPC,
    variants: &[
        Variant { label: "2-state, plausible", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "impedance2"), ("plant.preset", "plausible")], seeds: &[] },
        Variant { label: "2-state, calibrated", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "impedance2"), ("plant.preset", "plausible")], seeds: &[] },
    ],
    columns: &[
        RISE, SETTLING, OVERSHOOT, SS_ERROR, OSCILLATIONS,
        Column { key: "a", label: "a = b", value: "params.plant.a", unit: "1/s", scale: 1.0 },
        Column { key: "inertia", label: "I", value: "params.plant.inertia", unit: "kg·m²", scale: 1.0 },
        Column { key: "k_d", label: "K_d", value: "params.plant.k_d", unit: "N·m·s/rad", scale: 1.0 },
    ],
    paper_values: TABLE41_2STATE,
    charts: &[],
    bars: &[Bars { column: "overshoot", line: None }],
    tuning: &[Tuning {
        label: "a = b, I, K_d on Table 4.1's 2-state row",
        base: "2-state, calibrated",
        method: "nelder-mead",
        params: &["plant.a=plant.b=0.5:80:log", "plant.inertia=0.005:0.1:log", "plant.k_d=0.01:0.5:log"],
        // Squared log ratios: scale-free, and a factor too high weighs as much as one too low
        // (with squared relative errors the search stalled 13 % short on the overshoot).
        objective: "rise_time=1.191:log,settling_time=3.3156:log,overshoot_pct=24.106:log",
        iterations: 60,
        agents: 0,
        // 40 % of each log range: the step metrics are piecewise constant and the landscape
        // has many basins; from the plausible start a 5 % simplex stalls at once and a 25 %
        // one stops with the rise time 14 % short.
        initial_step: 0.4,
        seed: 1,
        set: &[],
        apply_to: &["2-state, calibrated"],
        paper: "the thesis identifies its joint on hardware and prints none of a, b, I, K_d",
    }],
    claims: &[],
};

/// Tables 4.1, 4.2, 4.4: one MPC, four models of the joint, the step sequence.
pub const MODELS: Experiment = Experiment {
    id: "paper4-models",
    title: "Soft joint: the thesis's MPC on each identified model",
    paper: "Paper 4 — antagonistic pneumatic soft joint (thesis, chapters 3–4)",
    reproduces: "Tables 4.1, 4.2 and 4.4: 30° steps from −60° to 60° every 10 s at 300 Hz",
    explanation: "Each model is identified on a simulated bench with seeded sensor noise (drain/fill map, pressure \
steps, load cell, driven link: control::soft_models), never read from the joint's parameters, and drives the same \
MPC (cost 4.1, targets 4.3). The joint's valve (a = b), inertia and damping are calibrated on the 2-state row \
(paper4-calibrate): that row is fitted, every other is a prediction. The torque model runs with the integrator of \
eqs. (4.4)–(4.6) (k_i = 5 /s, K_es = 0.02: ours, the thesis tuned its own by hand), the impedance models without, as \
in the thesis. 'simulated-joint Jacobian' is a yardstick the thesis did not have: the same MPC on the exact \
linearisation of the joint it controls. Why the planar model fails here: eq. (3.9) puts the commanded pressure P_D \
straight into the angular acceleration (K_s α (P_D − P)), while in the joint the torque follows the bladder pressure, \
which lags P_D by 1/a — at the calibrated valve many times the 67 ms horizon. The planar model believes it can stop \
the link at once by reversing P_D; its plans are bang-bang and the joint cycles. The claims' sweeps over the valve and \
the inertia show where it would work. The 'learned' variant (section 3.4) trains a 6-16-16-1 sigmoid network of \
θ[k+1] on 240 s of randomised pressure steps (identify::learned) and puts the slope of the network's own rest-angle \
map into the planar form (3.28)–(3.30) — the slope, not the one-step gradient of eq. (3.27), which is ten to \
thousands of times smaller. It shares eq. (3.29)'s structure, and with it the planar model's fate.",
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
    claims: MODELS_CLAIMS,
};

/// Table 4.3: the same controllers on a joint whose parameters moved.
pub const DRIFT: Experiment = Experiment {
    id: "paper4-drift",
    title: "Soft joint: the same MPC four months later (performance drift)",
    paper: "Paper 4 — antagonistic pneumatic soft joint (thesis, section 4.2.3)",
    reproduces: "Table 4.3: the 4-state planar MPC on the Grub as tuned and four months later",
    explanation: "The thesis blames reseated bladders and a shifted structure, without numbers. We move what reseating \
plausibly changes on the true joint only (true.*), keeping every model identified on the nominal bench: damping \
−30 % and bladder torque +10 % (true.k_d = 0.7 × the calibrated K_d = 0.1039, true.beta0 = true.beta1 = 0.099). The thesis saw a \
faster rise and more overshoot (Table 4.3). Where the planar-model MPC already cycles on the nominal joint (see \
paper4-models) its drift means little; the claims' sweep over the valve shows where it does.",
    set: THESIS_MPC,
    variants: &[
        Variant { label: "4-state planar", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "impedance4")], seeds: &[] },
        Variant { label: "4-state planar, 4 months later", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "impedance4"), ("true.k_d", "0.10390346058546761"), ("true.beta0", "0.099"), ("true.beta1", "0.099")], seeds: &[] },
        Variant { label: "torque", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "torque"), ("controller.ki", "5"), ("controller.kes", "0.02")], seeds: &[] },
        Variant { label: "torque, 4 months later", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: &[("controller.model", "torque"), ("controller.ki", "5"), ("controller.kes", "0.02"),
                   ("true.k_d", "0.10390346058546761"), ("true.beta0", "0.099"), ("true.beta1", "0.099")], seeds: &[] },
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
    claims: DRIFT_CLAIMS,
};

/// Figs. 4.7 and 4.8: ±30° steps while P_S moves, with the thesis's planar model or our
/// torque model.
macro_rules! stepped_stiffness {
    ($model:literal, $dwell:literal, $repeat:literal, $freq:literal) => {
        &[
            ("controller.model", $model),
            ("scenario.from", "-0.5235987755982988"),
            ("scenario.to", "0.5235987755982988"),
            ("scenario.increment", "1.0471975511965976"),
            ("scenario.dwell", $dwell),
            ("scenario.round_trip", "true"),
            ("scenario.repeat", $repeat),
            ("sim.duration", "30"),
            ("controller.p_s_amplitude", "2.5"),
            ("controller.p_s_frequency", $freq),
        ]
    };
}
const FIG47_PLANAR: &[(&str, &str)] = stepped_stiffness!("impedance4", "2.5", "6", "0.13");
const FIG47_TORQUE: &[(&str, &str)] = stepped_stiffness!("torque", "2.5", "6", "0.13");
const FIG48_PLANAR: &[(&str, &str)] =
    stepped_stiffness!("impedance4", "3.8461538461538463", "4", "0.2");
const FIG48_TORQUE: &[(&str, &str)] =
    stepped_stiffness!("torque", "3.8461538461538463", "4", "0.2");

/// Section 4.3: the stiffness pressure P_S moves while the angle is held or stepped.
pub const STIFFNESS: Experiment = Experiment {
    id: "paper4-stiffness",
    title: "Soft joint: variable stiffness — P_S follows a sinusoid while θ is controlled",
    paper: "Paper 4 — antagonistic pneumatic soft joint (thesis, section 4.3)",
    reproduces: "Figs. 4.6–4.8: P_S sinusoid about 10 psig while θ is held (Fig. 4.6) or stepped ±30° (Figs. 4.7, 4.8)",
    explanation: "The targets of eq. (4.3) move with P_S, so both bladders rise and fall together and the joint \
stiffens and softens (a pneumatic spring's stiffness grows with pressure, eq. 4.7; ours by 0.016 N·m/rad per psi \
of total pressure) while the angle is controlled. The thesis used its planar model (section 4.3: 'the 4-state linear \
impedance model'), which the claims read; beside each runs our torque model, which the thesis did not use here. \
P_sum_error is the measured P0 + P1 minus the targets' sum, and K_joint the joint's stiffness −∂τ/∂θ at the \
measured state (the signals chart plots both: while θ is held, K_joint swings with P_S; on the ±30° steps the \
stiffening of eq. 3.15 beyond 15° adds to it). The thesis reports the angle within 1° (Fig. 4.6) and within 2° \
once a step has settled (Figs. 4.7, 4.8); we read both as section 6.1's steady-state error. The hold is at 15° after \
a step at 0.5 s (holding 0° would be trivial for a symmetric joint: balanced pressures hold it at any P_S).",
    set: THESIS_MPC,
    variants: &[
        Variant { label: "Fig. 4.6: hold 15°, P_S 10 ± 5 psi at 0.2 Hz (planar, the thesis's)", plant: "soft-joint", controller: "mpc-linear", scenario: "step",
            set: &[("controller.model", "impedance4"), ("scenario.size", "0.2617993877991494"), ("sim.duration", "20"),
                   ("controller.p_s_amplitude", "5"), ("controller.p_s_frequency", "0.2")], seeds: &[] },
        Variant { label: "Fig. 4.6, torque model (ours)", plant: "soft-joint", controller: "mpc-linear", scenario: "step",
            set: &[("controller.model", "torque"), ("scenario.size", "0.2617993877991494"), ("sim.duration", "20"),
                   ("controller.p_s_amplitude", "5"), ("controller.p_s_frequency", "0.2")], seeds: &[] },
        Variant { label: "Fig. 4.7: ±30° at 0.2 Hz, P_S ± 2.5 psi at 0.13 Hz (planar, the thesis's)", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: FIG47_PLANAR, seeds: &[] },
        Variant { label: "Fig. 4.7, torque model (ours)", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: FIG47_TORQUE, seeds: &[] },
        Variant { label: "Fig. 4.8: ±30° at 0.13 Hz, P_S ± 2.5 psi at 0.2 Hz (planar, the thesis's)", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: FIG48_PLANAR, seeds: &[] },
        Variant { label: "Fig. 4.8, torque model (ours)", plant: "soft-joint", controller: "mpc-linear", scenario: "step-sequence",
            set: FIG48_TORQUE, seeds: &[] },
    ],
    columns: &[
        Column { key: "ss_error", label: "avg. steady-state error", value: "steady_state_error", unit: "deg", scale: DEG },
        Column { key: "psum_mean", label: "mean |P0 + P1 − target sum|", value: "signal_mean_abs@P_sum_error", unit: "psi", scale: 1.0 },
        Column { key: "psum_max", label: "max |P0 + P1 − target sum|", value: "signal_max_abs@P_sum_error", unit: "psi", scale: 1.0 },
        Column { key: "k_mean", label: "mean joint stiffness", value: "signal_mean_abs@K_joint", unit: "N·m/rad", scale: 1.0 },
        Column { key: "k_max", label: "max joint stiffness", value: "signal_max_abs@K_joint", unit: "N·m/rad", scale: 1.0 },
    ],
    paper_values: &[
        PaperValue { variant: "Fig. 4.6: hold 15°, P_S 10 ± 5 psi at 0.2 Hz (planar, the thesis's)", column: "ss_error", value: 1.0, text: "< 1",
            source: "Fig. 4.6", note: "the thesis's planar-model MPC on the hardware Grub" },
        PaperValue { variant: "Fig. 4.7: ±30° at 0.2 Hz, P_S ± 2.5 psi at 0.13 Hz (planar, the thesis's)", column: "ss_error", value: 2.0, text: "< 2",
            source: "Fig. 4.7", note: "non-transient tracking error, the thesis's planar-model MPC" },
        PaperValue { variant: "Fig. 4.8: ±30° at 0.13 Hz, P_S ± 2.5 psi at 0.2 Hz (planar, the thesis's)", column: "ss_error", value: 2.0, text: "< 2",
            source: "Fig. 4.8", note: "non-transient tracking error, the thesis's planar-model MPC" },
    ],
    charts: &[ChartKind::Signals],
    bars: &[Bars { column: "psum_mean", line: None }, Bars { column: "ss_error", line: None }],
    tuning: &[],
    claims: STIFFNESS_CLAIMS,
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

const fn tuning_pv(
    variant: &'static str,
    column: &'static str,
    value: f64,
    source: &'static str,
) -> PaperValue {
    pv_of(
        variant,
        column,
        value,
        source,
        "the thesis's 4-state planar MPC with a disturbed model, on the hardware Grub",
    )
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
leave, so the first simplex steps 20 % of each log range. On our joint the hand-tuned W fails on the undisturbed \
model too (the 'hand-tuned' row: the planar model's pressure-lag limit cycle, see paper4-models), which the \
thesis's did not, so what the search repairs here is mostly that limit cycle rather than the disturbance; the \
claims say which of section 6.3's outcomes follow. search.iterations=N caps both searches (60 iterations each by \
default).",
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
            set: &[],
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
            set: &[],
            apply_to: &["set 2, tuned"],
            paper: "fminsearch from W = (6.5, 0.01, 0.0005): it tried negative S several times, each an instability (the spikes of Fig. 6.6)",
        },
    ],
    claims: TUNING_CLAIMS,
};

const fn joint_col(
    key: &'static str,
    label: &'static str,
    value: &'static str,
    unit: &'static str,
    scale: f64,
) -> Column {
    Column {
        key,
        label,
        value,
        unit,
        scale,
    }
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
    claims: KING_LOUIE_CLAIMS,
};

/// Table 4.1's row, calibrated to: the thesis averages four hardware steps.
const CALIBRATED: Tolerance = Tolerance {
    rel: 0.1,
    abs: 0.0,
    reason:
        "a calibration target, fitted; a tenth: the thesis averages four steps of one hardware run",
};

/// A time of a table row, predicted.
const TIME: Tolerance = Tolerance {
    rel: 0.25,
    abs: 0.0,
    reason: "predicted by a model calibrated on another row, of a hardware average over four steps: within a quarter",
};

/// An overshoot of a table row, predicted (small overshoots get 2 points of slack).
const OVERSHOOT_TOL: Tolerance = Tolerance {
    rel: 0.25,
    abs: 2.0,
    reason: "predicted by a model calibrated on another row, of a hardware average over four steps: within a quarter, or 2 points",
};

const ORDER: Tolerance = Tolerance::EXACT;

/// "Vastly" / "remarkably" read as a factor of two.
const MUCH: Tolerance = Tolerance {
    rel: 0.0,
    abs: 0.0,
    reason: "\"vastly\" / \"remarkably\" read as a factor of two",
};

/// The valve's a = b of eq. (3.4), unstated.
const VALVE: SweepAxis = SweepAxis {
    key: "plant.a=plant.b",
    lo: 0.5,
    hi: 80.0,
    log: true,
    why: "eq. (3.4)'s a = b, unstated: pressure lags of 12 ms to 2 s (proportional valves filling bladders of a few hundred millilitres)",
};

/// The link's inertia, unstated.
const INERTIA: SweepAxis = SweepAxis {
    key: "plant.inertia",
    lo: 0.005,
    hi: 0.1,
    log: true,
    why: "the link's inertia, unstated: an inflatable link of 0.2–1 kg and 0.2–0.4 m",
};

/// The torque model's integrator (eqs. 4.4–4.6): the thesis tuned K_i and K_es by hand and
/// prints neither.
const KI: SweepAxis = SweepAxis {
    key: "controller.ki",
    lo: 0.1,
    hi: 50.0,
    log: true,
    why: "eq. (4.6)'s K_i, unstated (\"The integrator was tuned to minimize percent overshoot\"): from barely any build-up to a full step's error in a few samples",
};
const KES: SweepAxis = SweepAxis {
    key: "controller.kes",
    lo: 0.001,
    hi: 1.0,
    log: true,
    why: "eq. (4.6)'s K_es, unstated: from no freeze while moving (0.001 s/rad) to freezing at 1 rad/s of error rate",
};
const INTEGRATOR: &[SweepAxis] = &[KI, KES];

const fn row(
    id: &'static str,
    source: &'static str,
    statement: &'static str,
    variant: &'static str,
    column: &'static str,
    value: f64,
    text: &'static str,
    unit: &'static str,
    tolerance: Tolerance,
    role: Role,
    reason: Option<Reason>,
    sweep: &'static [SweepAxis],
) -> Claim {
    Claim {
        id,
        source,
        statement,
        paper: Expect::Number(value),
        paper_text: text,
        unit,
        ours: Ours::Value((variant, column)),
        tolerance,
        role,
        reason,
        sweep,
    }
}

const fn order(
    id: &'static str,
    source: &'static str,
    statement: &'static str,
    paper: Expect,
    text: &'static str,
    ours: Ours,
    tolerance: Tolerance,
    reason: Option<Reason>,
    sweep: &'static [SweepAxis],
) -> Claim {
    Claim {
        sweep,
        ..Claim::prediction(
            id, source, statement, paper, text, "", ours, tolerance, reason,
        )
    }
}

const P: Role = Role::Prediction;
const C: Role = Role::Calibration;
const VALVE_AND_INERTIA: &[SweepAxis] = &[VALVE, INERTIA];

/// Tables 4.1, 4.2, 4.4.
const MODELS_CLAIMS: &[Claim] = &[
    row("paper4.table4.1.2state.rise", "Table 4.1", "2-State MPC: Avg. Rise Time 1.191 sec", "2-state", "rise", 1.191, "1.191 s", "s", CALIBRATED, C, None, &[]),
    row("paper4.table4.1.2state.settling", "Table 4.1", "2-State MPC: Avg. Settling Time 3.3156 sec", "2-state", "settling", 3.3156, "3.3156 s", "s", CALIBRATED, C, None, &[]),
    row("paper4.table4.1.2state.overshoot", "Table 4.1", "2-State MPC: Avg. % Overshoot 24.106%", "2-state", "overshoot", 24.106, "24.106 %", "%", CALIBRATED, C, None, &[]),
    row("paper4.table4.1.planar.rise", "Table 4.1", "4-State Planar Impedance: Avg. Rise Time 0.4552 sec", "4-state planar", "rise", 0.4552, "0.4552 s", "s", TIME, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in scattered cells of the valve × inertia sweep (a = b = 2.7 s⁻¹ with I ≤ 0.014 kg·m², a few fast-valve cells), where the planar MPC's limit cycle breaks; at the calibrated joint (a = 1.37 s⁻¹, I = 0.067) it cycles: eq. (3.9) puts P_D straight into θ̈ while the joint's torque follows the bladder pressure, 1/a = 0.73 s behind, eleven horizons (67 ms) away" }), VALVE_AND_INERTIA),
    row("paper4.table4.1.planar.settling", "Table 4.1", "4-State Planar Impedance: Avg. Settling Time 1.7785 sec", "4-state planar", "settling", 1.7785, "1.7785 s", "s", TIME, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds only in a few cells of the valve × inertia sweep (slow valves with a light link, or a ≥ 80 s⁻¹ with a heavy one); at the calibrated joint the planar MPC cycles (see paper4.table4.1.planar.rise)" }), VALVE_AND_INERTIA),
    row("paper4.table4.1.planar.overshoot", "Table 4.1", "4-State Planar Impedance: Avg. % Overshoot 3.711%", "4-state planar", "overshoot", 3.711, "3.711 %", "%", OVERSHOOT_TOL, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds only for slow valves on a light link (a = b ≤ 2.7 s⁻¹ with I ≤ 0.022 kg·m², the sweep), not at the calibrated joint (I = 0.067), where the planar MPC cycles (see paper4.table4.1.planar.rise)" }), VALVE_AND_INERTIA),
    order("paper4.table4.1.ranking.overshoot", "§4.2.1",
        "\"the planar impedance model produced … vastly decreasing percent overshoot\" (planar / 2-state)",
        Expect::Below(0.5), "planar / 2-state < 0.5", Ours::Ratio(("4-state planar", "overshoot"), ("2-state", "overshoot")), MUCH, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere in the valve × inertia sweep (planar / 2-state ≥ 0.71 in every cell): where the planar MPC stops cycling, the 2-state MPC overshoots little too" }), VALVE_AND_INERTIA),
    order("paper4.table4.1.ranking.rise", "§4.2.1",
        "\"the planar impedance model produced remarkably faster 90% rise time\" (planar / 2-state)",
        Expect::Below(0.5), "planar / 2-state < 0.5", Ours::Ratio(("4-state planar", "rise"), ("2-state", "rise")), MUCH, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds on the slow-valve side of the valve × inertia sweep (a = b of 1.2–2.7 s⁻¹ with a light link, I ≤ 0.022 kg·m²), not at the calibrated joint, where the planar MPC cycles" }), VALVE_AND_INERTIA),
    order("paper4.table4.1.ranking.settling", "§4.2.1",
        "\"… and 5% settling time\" (planar / 2-state)",
        Expect::Below(0.5), "planar / 2-state < 0.5", Ours::Ratio(("4-state planar", "settling"), ("2-state", "settling")), MUCH, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere in the valve × inertia sweep (planar / 2-state ≥ 0.63): the planar MPC settles no faster than the 2-state one anywhere" }), VALVE_AND_INERTIA),
    row("paper4.table4.2.torque.rise", "Table 4.2", "4-State Torque-based MPC: Avg. Rise Time 1.320 sec", "torque", "rise", 1.32, "1.320 s", "s", TIME, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds only for a strong integrator with a weak freeze (K_i ≥ 18 with K_es ≤ 0.003, the sweep of eq. (4.6)'s unstated K_i × K_es), which 'hurt 90% rise time' as the thesis says; ours (K_i = 5, K_es = 0.02) rises in 2.7 s" }), INTEGRATOR),
    row("paper4.table4.2.torque.settling", "Table 4.2", "4-State Torque-based MPC: Avg. Settling Time 2.284 sec", "torque", "settling", 2.284, "2.284 s", "s", TIME, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in scattered cells of the K_i × K_es sweep (eq. 4.6's integrator, which the thesis tuned by hand and does not print); not at ours (K_i = 5, K_es = 0.02)" }), INTEGRATOR),
    row("paper4.table4.2.torque.overshoot", "Table 4.2", "4-State Torque-based MPC: Avg. % Overshoot 2.610%", "torque", "overshoot", 2.61, "2.610 %", "%", OVERSHOOT_TOL, P, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere in the K_i × K_es sweep (16–120 %, and more where the integrator winds up): the integrator cannot remove the calibrated joint's overshoot, which the torque-model MPC shares with the 2-state one (the calibration target, 24 %)" }), INTEGRATOR),
    row("paper4.table4.4.dnn.rise", "Table 4.4", "4-State DNN MPC: Avg. Rise Time 0.376 sec", "learned", "rise", 0.376, "0.376 s", "s", TIME, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in scattered cells of the valve × inertia sweep (e.g. a = b = 2.7 s⁻¹ with I ≤ 0.014 kg·m²); at the calibrated joint the learned planar form cycles like the planar one (see paper4.table4.1.planar.rise): it shares eq. (3.29)'s structure" }), VALVE_AND_INERTIA),
    row("paper4.table4.4.dnn.settling", "Table 4.4", "4-State DNN MPC: Avg. Settling Time 1.188 sec", "learned", "settling", 1.188, "1.188 s", "s", TIME, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in a few cells of the valve × inertia sweep (slow valves with a light link, fast ones with a heavy link); at the calibrated joint the learned planar form cycles like the planar one (see paper4.table4.1.planar.rise): it shares eq. (3.29)'s structure" }), VALVE_AND_INERTIA),
    row("paper4.table4.4.dnn.overshoot", "Table 4.4", "4-State DNN MPC: Avg. % Overshoot 18.174%", "learned", "overshoot", 18.174, "18.174 %", "%", OVERSHOOT_TOL, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in scattered cells of the valve × inertia sweep (fast valves, a ≥ 15 s⁻¹, or a very light link); at the calibrated joint the learned planar form cycles (see paper4.table4.1.planar.rise)" }), VALVE_AND_INERTIA),
];

/// Table 4.3's direction of the drift.
const DRIFT_CLAIMS: &[Claim] = &[
    order("paper4.table4.3.drift.rise", "Table 4.3",
        "\"Significantly faster rise time\" four months later (later / initial, planar)",
        Expect::Below(1.0), "later / initial < 1", Ours::Ratio(("4-state planar, 4 months later", "rise"), ("4-state planar", "rise")), ORDER, None, &[VALVE]),
    order("paper4.table4.3.drift.overshoot", "Table 4.3",
        "\"but also higher percent overshoot\" four months later (later / initial, planar)",
        Expect::Above(1.0), "later / initial > 1", Ours::Ratio(("4-state planar, 4 months later", "overshoot"), ("4-state planar", "overshoot")), ORDER, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for most of the valve sweep (a = b ≥ 11.9 s⁻¹ and several slower valves), not at the calibrated one, where the planar MPC already cycles before the drift (see paper4.table4.1.planar.rise) and a cycle does not grow with less damping" }), &[VALVE]),
];

const FIG46: &str = "Fig. 4.6: hold 15°, P_S 10 ± 5 psi at 0.2 Hz (planar, the thesis's)";
const FIG47: &str = "Fig. 4.7: ±30° at 0.2 Hz, P_S ± 2.5 psi at 0.13 Hz (planar, the thesis's)";
const FIG48: &str = "Fig. 4.8: ±30° at 0.13 Hz, P_S ± 2.5 psi at 0.2 Hz (planar, the thesis's)";

/// Section 4.3's tracking while the stiffness changes.
const STIFFNESS_CLAIMS: &[Claim] = &[
    order("paper4.fig4.6.hold", "Fig. 4.6",
        "\"angle tracking error remained within 1 degree during changes of up to 200% in pressure\" (section 6.1's steady-state error, deg)",
        Expect::Below(1.0), "< 1°", Ours::Value((FIG46, "ss_error")), ORDER, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for fast valves (a = b ≥ 11.9 s⁻¹, lags under 85 ms: the sweep); at the calibrated joint the planar MPC cycles (see paper4.table4.1.planar.rise). Our torque model holds the angle (the variant 'torque model (ours)')" }), &[VALVE]),
    order("paper4.fig4.7.steps", "Fig. 4.7",
        "\"Once the commanded angle had been reached, tracking error remained less than 2 degrees\" (mean steady-state error over the steps, deg)",
        Expect::Below(2.0), "< 2°", Ours::Value((FIG47, "ss_error")), ORDER, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for valves of a = b = 12–42 s⁻¹ (the sweep) and for the slowest; at the calibrated joint the planar MPC cycles (see paper4.table4.1.planar.rise)" }), &[VALVE]),
    order("paper4.fig4.8.steps", "Fig. 4.8",
        "\"non-transient tracking error remained less than 2 degrees despite large changes in pressures\" (mean steady-state error over the steps, deg)",
        Expect::Below(2.0), "< 2°", Ours::Value((FIG48, "ss_error")), ORDER, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for valves of a = b = 12–42 s⁻¹ (the sweep) and for the slowest; at the calibrated joint the planar MPC cycles (see paper4.table4.1.planar.rise)" }), &[VALVE]),
];

const KL_MODELS: &[&str] = &["2-state", "torque", "learned"];

/// Fig. 5.3's ranking on King Louie.
const KING_LOUIE_CLAIMS: &[Claim] = &[
    order("paper4.fig5.3.planar_best_j0", "Fig. 5.3",
        "\"the controller using the 4-state planar impedance model outperformed the others once again\" (joint 0: its rank by settling time among the four models)",
        Expect::Number(1.0), "rank 1 of 4", Ours::Rank { column: "settling_0", variant: "4-state planar", others: KL_MODELS }, ORDER, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere along King Louie's valve sweep (rank 2–3 of 4): the planar model's eq. (3.29) puts P_D straight into θ̈ and cycles on slow valves, and on fast ones the others settle as fast" }), &[VALVE]),
    order("paper4.fig5.3.planar_best_j1", "Fig. 5.3",
        "\"… outperformed the others once again\" (joint 1: its rank by settling time among the four models)",
        Expect::Number(1.0), "rank 1 of 4", Ours::Rank { column: "settling_1", variant: "4-state planar", others: KL_MODELS }, ORDER, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere along King Louie's valve sweep (rank 2–4 of 4); see paper4.fig5.3.planar_best_j0" }), &[VALVE]),
    order("paper4.fig5.3.torque_beats_2state_j0", "Fig. 5.3",
        "\"the torque based model controller still performed better than the 2-state controller\" (joint 0 settling, torque / 2-state)",
        Expect::Below(1.0), "torque / 2-state < 1", Ours::Ratio(("torque", "settling_0"), ("2-state", "settling_0")), ORDER, None, &[VALVE]),
    order("paper4.fig5.3.torque_beats_2state_j1", "Fig. 5.3",
        "\"… performed better than the 2-state controller\" (joint 1 settling, torque / 2-state)",
        Expect::Below(1.0), "torque / 2-state < 1", Ours::Ratio(("torque", "settling_1"), ("2-state", "settling_1")), ORDER, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for a = b ≈ 2.7 s⁻¹ only (the sweep of King Louie's unstated valve); elsewhere the torque model's joint 1 is left off its 60° target: at 60° the targets of eq. (4.3) ask for less pressure than the stiffened joint and gravity need, and the integrator freezes against the valve limit" }), &[VALVE]),
];

/// Section 6.3's tuning outcomes.
const TUNING_CLAIMS: &[Claim] = &[
    row("paper4.s6.3.set1.overshoot_before", "§6.3", "set 1: \"Percent overshoot, however, was reduced from 59.55%\"",
        "set 1, hand-tuned", "overshoot", 59.55, "59.55 %", "%", OVERSHOOT_TOL, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds near a = b = 0.94 s⁻¹ only (the sweep: 24–150 % elsewhere): our disturbed planar MPC either cycles (well above 59.55 %) or, on fast valves, overshoots far less" }), &[VALVE]),
    row("paper4.s6.3.set1.overshoot_after", "§6.3", "set 1: \"… to 2.38%\"",
        "set 1, tuned", "overshoot", 2.38, "2.38 %", "%", OVERSHOOT_TOL, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "ours is lower (0.02 %): the search on a noise-free simulated joint removes the overshoot that sensor noise leaves on hardware (the thesis filters its IMU with a Kalman filter, §4.1, and states no noise level). A tuned variant: the search would have to run in every cell of a sweep; see paper4.s6.3.set1.overshoot_before for the valve's effect on the starting point" }), &[]),
    order("paper4.s6.3.set1.rise_unchanged", "§6.3", "set 1: overshoot reduced \"without any impact upon rise or settling time\" (rise, tuned / hand-tuned)",
        Expect::Range(0.8, 1.25), "0.8–1.25", Ours::Ratio(("set 1, tuned", "rise"), ("set 1, hand-tuned", "rise")),
        Tolerance { rel: 0.0, abs: 0.0, reason: "\"without any impact\" read as within 25 %" }, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "the tuned weights slow the rise: our search starts from a cycling MPC (see paper4.s6.3.set1.overshoot_before) and trades rise for the cycle's end, where the thesis's started from a working one. A tuned variant: see paper4.s6.3.set1.overshoot_before for the valve's sweep" }), &[]),
    row("paper4.s6.3.set1.oscillations_before", "§6.3", "set 1: \"The number of oscillations was reduced from an average of 4 per step\"",
        "set 1, hand-tuned", "oscillations", 4.0, "4 per step", "", Tolerance { rel: 0.0, abs: 1.0, reason: "a count averaged over steps: within one" }, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for fast valves (a = b ≥ 11.9 s⁻¹, about 4 per step: the sweep); at the calibrated joint the disturbed planar MPC cycles" }), &[VALVE]),
    row("paper4.s6.3.set1.oscillations_after", "§6.3", "set 1: \"… to 0.125\"",
        "set 1, tuned", "oscillations", 0.125, "0.125 per step", "", Tolerance { rel: 0.0, abs: 0.5, reason: "a count averaged over steps: within half of one" }, P, None, &[]),
    row("paper4.s6.3.set2.ss_before", "§6.3", "set 2: \"Steady-state error was reduced from an average of 13.5 degrees per step\"",
        "set 2, hand-tuned", "ss_error", 13.5, "13.5°", "deg", TIME, P, None, &[VALVE]),
    row("paper4.s6.3.set2.ss_after", "§6.3", "set 2: \"… to just 1.03 degrees\"",
        "set 2, tuned", "ss_error", 1.03, "1.03°", "deg", Tolerance { rel: 0.0, abs: 1.0, reason: "a small hardware error: within a degree" }, P, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "ours is lower (0.004°): on a noise-free simulated joint the search removes the error that sensor noise and hysteresis leave on hardware, which the thesis does not quantify. A tuned variant: the search would have to run in every cell of a sweep" }), &[]),
];
