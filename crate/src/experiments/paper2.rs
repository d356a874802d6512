//! Paper 2: the triple inverted pendulum's four test cases (section 5, Figs. 8–22) and the
//! PSO tuning of η (section 4, Table 2, Fig. 7).
//!
//! Choices the paper leaves open, here and in the controllers' docs
//! ([`crate::control::hinf_smc`], [`crate::control::h2`]):
//! - t_f of eq. (49) and the length of every run: [`T_FINAL`] = 10 s (`sim.duration`);
//! - the disturbance's frequency: [`DISTURBANCE_HZ`];
//! - the potentiometers' volts-to-angle scale: [`POT_V_PER_RAD`].

use super::{Bars, ChartKind, Column, Experiment, PaperValue, Tuning, Variant};

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// t_f of eq. (49) and the length of every run, s. Not in the paper. The slowest mode of our
/// H∞/SMC sliding dynamics is −0.92 /s (`design`): 10 s is nine of its time constants, so
/// the ITAE sees the tail, and 1 000 runs of one PSO stay within seconds.
pub const T_FINAL: &str = "10";

/// Frequency of the 0.1 N·m sine disturbance on each link (section 5.3), Hz. Not in the
/// paper. 1 Hz (6.3 rad/s) lies above the closed loops' dominant modes (0.9–4 rad/s) and
/// below the fast sliding mode (~35 rad/s), where a disturbance is least rejected by
/// either mechanism — the informative case.
pub const DISTURBANCE_HZ: &str = "1";

/// Volts per radian of the potentiometer readings (section 5.4's ±0.4 V noise). Not in the
/// paper. We assume the usual signal conditioning that maps a link's working range, ±15°
/// about the upright, onto a ±10 V converter: 10 V / 15° = 38.2 V/rad, so ±0.4 V is ±0.6°
/// (`sim.noise` = 0.4 / 38.2 rad, uniform).
pub const POT_V_PER_RAD: f64 = 10.0 / (15.0 * std::f64::consts::PI / 180.0);

/// ±0.4 V in rad at [`POT_V_PER_RAD`] (as text for the overrides: 0.4 / 38.197…).
const NOISE_RAD: &str = "0.010471975511965976";

const COMMON: &[(&str, &str)] = &[("sim.duration", T_FINAL)];

/// Section 5.2: I_i + 10 %, C_i and Cm_i + 15 % in the true plant only (the controllers keep
/// the nominal model).
const VARIED: &[(&str, &str)] = &[
    ("true.i1", "0.7194"),
    ("true.i2", "0.1287"),
    ("true.i3", "0.5885"),
    ("true.c1", "0.07521"),
    ("true.c2", "0.02668"),
    ("true.c3", "0.01012"),
    ("true.cm1", "0.0025185"),
    ("true.cm2", "0.00082455"),
];

const DISTURBED: &[(&str, &str)] = &[
    ("sim.disturbance", "sine"),
    ("sim.disturbance_amplitude", "0.1"),
    ("sim.disturbance_frequency", DISTURBANCE_HZ),
];

const NOISY: &[(&str, &str)] = &[("sim.noise", NOISE_RAD), ("sim.noise_kind", "uniform")];

macro_rules! case {
    ($label:literal, $ctrl:literal, $set:expr) => {
        Variant {
            label: $label,
            plant: "triple-pendulum",
            controller: $ctrl,
            scenario: "regulate",
            set: $set,
            seeds: &[],
        }
    };
}

const SMC: &str = "H∞/SMC";

/// A paper value on one of the H∞/SMC rows.
const fn smc(
    variant: &'static str,
    column: &'static str,
    value: f64,
    text: &'static str,
    source: &'static str,
    note: &'static str,
) -> PaperValue {
    PaperValue {
        variant,
        column,
        value,
        text,
        source,
        note,
    }
}

const RANGE_NOTE: &str = "the paper gives the range over its four cases (least in the nominal case, most under parameter variation)";
const H2_NOTE: &str = "derived: the H∞/SMC value plus the difference the text states for this case";
const STARTUP_NOTE: &str = "the paper's H2 start-up torque, derived: the H∞/SMC mean start-up torque plus the difference the text states for this case; our H2's control weight (which the paper does not give) is fitted to the paper's H2 index 6.102 (paper2-calibrate), and the start-up torque depends on it: a prediction";

/// Section 5's four cases × H∞/SMC, H2 and LQR.
pub const CASES: Experiment = Experiment {
    id: "paper2-cases",
    title: "Triple inverted pendulum: H∞/SMC vs H2 vs LQR in the four test cases",
    paper: "Paper 2 — triple inverted pendulum, hybrid H∞ / sliding-mode control tuned by PSO",
    reproduces: "Figs. 8–22: responses, phase planes and torques in the nominal, parameter-variation, disturbance and noise cases; the summary of Figs. 20–22",
    explanation: "Every run regulates the upright from θ0 = (0.5°, 1°, 2°) for 10 s (t_f: not in the paper) at a 1 ms \
control period. The cases: nominal; parameter variation in the true plant only (I_i + 10 %, C_i and Cm_i + 15 %; \
the controllers keep the nominal model); a 0.1 N·m sine on each link at 1 Hz (the frequency is ours); \
uniform measurement noise of ±0.4 V on each potentiometer, ±0.6° at our 38.2 V/rad (±15° on ±10 V; the scale is \
ours). H∞/SMC is section 4's design from our own linearisation (the paper's printed A, B, H, K do not follow from \
its Table 1), at the paper's PSO optimum η = (168.4755, 1017.3), sign switching, γ = 1.1 γ*; its rank-1 \
uncertainty bound needs a remedy (ε, ρ weights; see `design`). H2 uses the paper's W_s with the control weight \
w_u fitted to the paper's H2 performance index 6.102 (paper2-calibrate; the paper gives the index, not the weight), \
full-information state feedback. LQR is the crate's DARE design (Q = 100 on angles, 1 on rates, R = 1). \
The paper's claims on our model: H∞/SMC stabilises all four cases — holds; its start-up torques are below \
H2's — does not hold at the calibrated weight: the weight that gives the paper's index prices the input so that \
H2's start-up torques are the smaller (at w_u = 1 they were the larger: the unstated weight decides it, see \
paper2-calibrate); under parameter variation it keeps its error while LQR degrades — does not hold: LQR's mean \
error moves by under 1 %, H∞/SMC's by about 10 %. Why: the +10 %/+15 % change moves the entries of A's rate rows \
by up to 1.42 (gravity and damping terms), seven times the bound Q = 0.2 the SMC is designed for, so its \
robustness guarantee does not cover this case, while the LQR's margins absorb a change of that size; the \
SMC's equivalent control, computed from the nominal model, carries the mismatch into ṡ. \"Peak |θ|\" is the paper's overshoot (the largest excursion), \
\"start-up\" the largest torque of the run (it occurs at the start), \"steady\" the largest over the last 5 s.",
    set: COMMON,
    variants: &[
        case!("H∞/SMC", "hinf-smc", &[]),
        case!("H2", "h2", &[]),
        case!("LQR", "lqr", &[]),
        case!("H∞/SMC, varied", "hinf-smc", VARIED),
        case!("H2, varied", "h2", VARIED),
        case!("LQR, varied", "lqr", VARIED),
        case!("H∞/SMC, disturbed", "hinf-smc", DISTURBED),
        case!("H2, disturbed", "h2", DISTURBED),
        case!("LQR, disturbed", "lqr", DISTURBED),
        case!("H∞/SMC, noisy", "hinf-smc", NOISY),
        case!("H2, noisy", "h2", NOISY),
        case!("LQR, noisy", "lqr", NOISY),
    ],
    columns: &[
        Column { key: "mean_err", label: "mean |e| (3 links)", value: "mean_abs_error", unit: "°", scale: DEG / 3.0 },
        Column { key: "peak1", label: "peak |θ1|", value: "max_error@theta1", unit: "°", scale: DEG },
        Column { key: "peak2", label: "peak |θ2|", value: "max_error@theta2", unit: "°", scale: DEG },
        Column { key: "peak3", label: "peak |θ3|", value: "max_error@theta3", unit: "°", scale: DEG },
        Column { key: "startup1", label: "start-up |tm1|", value: "max_input@tm1", unit: "N·m", scale: 1.0 },
        Column { key: "startup2", label: "start-up |tm2|", value: "max_input@tm2", unit: "N·m", scale: 1.0 },
        Column { key: "steady1", label: "steady |tm1|", value: "steady_input@tm1", unit: "N·m", scale: 1.0 },
        Column { key: "steady2", label: "steady |tm2|", value: "steady_input@tm2", unit: "N·m", scale: 1.0 },
        Column { key: "eq49", label: "J_O eq. (49)", value: "objective:paper2-eq49", unit: "", scale: 1.0 },
    ],
    paper_values: &[
        smc(SMC, "mean_err", 0.053, "", "section 6, Fig. 20", "the average over all four cases and the three angles"),
        smc(SMC, "peak1", 6.035, "", "section 6, Fig. 21", "the nominal case, the least of the range 6.035–6.472°; the paper's \"overshoot\" of a regulation from the initial tilt is the largest excursion of the angle, ours the largest |θ1|"),
        smc(SMC, "peak2", 9.263, "", "section 6, Fig. 21", "the nominal case, the least of the range 9.263–10.072°"),
        smc(SMC, "peak3", 11.052, "", "section 6, Fig. 21", "the nominal case, the least of the range 11.052–11.561°"),
        smc(SMC, "startup1", 1.663, "", "section 6", "the mean start-up torque over the four cases"),
        smc(SMC, "startup2", 2.158, "", "section 6", "the mean start-up torque over the four cases"),
        smc(SMC, "steady1", f64::NAN, "0.13–0.621", "section 6, Fig. 22", "steady torque amplitude, both motors, all cases"),
        smc(SMC, "steady2", f64::NAN, "0.13–0.621", "section 6, Fig. 22", "steady torque amplitude, both motors, all cases"),
        smc("H2", "peak3", 28.375, "", "section 5.1", H2_NOTE),
        smc("H2", "startup1", 11.296, "≈ 11.3", "section 5.1", STARTUP_NOTE),
        smc("H2", "startup2", 14.03, "≈ 14.0", "section 5.1", STARTUP_NOTE),
        smc("H∞/SMC, varied", "peak1", 6.472, "", "section 6, Fig. 21", RANGE_NOTE),
        smc("H∞/SMC, varied", "peak2", 10.072, "", "section 6, Fig. 21", RANGE_NOTE),
        smc("H∞/SMC, varied", "peak3", 11.561, "", "section 6, Fig. 21", RANGE_NOTE),
        smc("H2, varied", "peak1", 7.771, "", "section 5.2", H2_NOTE),
        smc("H2, varied", "peak2", 8.569, "", "section 5.2", "derived: the H∞/SMC value minus the 1.503° by which the text says H∞/SMC overshoots more"),
        smc("H2, varied", "peak3", 34.031, "", "section 5.2", H2_NOTE),
        smc("H2, varied", "startup1", 9.89, "≈ 9.9", "section 5.2", STARTUP_NOTE),
        smc("H2, varied", "startup2", 12.358, "≈ 12.4", "section 5.2", STARTUP_NOTE),
        smc("H2, disturbed", "startup1", 15.23, "≈ 15.2", "section 5.3", STARTUP_NOTE),
        smc("H2, disturbed", "startup2", 23.997, "≈ 24.0", "section 5.3", STARTUP_NOTE),
    ],
    charts: &[ChartKind::Phase, ChartKind::Signals],
    bars: &[
        Bars { column: "startup1", line: None },
        Bars { column: "mean_err", line: None },
    ],
    tuning: &[],
    claims: &[],
};

/// Section 4's PSO over η (Table 2, Fig. 7) on the nominal case.
pub const PSO: Experiment = Experiment {
    id: "paper2-pso",
    title: "Triple inverted pendulum: PSO tuning of the H∞/SMC reaching gains η (eq. 49)",
    paper: "Paper 2 — triple inverted pendulum, hybrid H∞ / sliding-mode control tuned by PSO",
    reproduces: "Fig. 7 (PSO convergence) and the optimum η of section 5, with Table 2's settings",
    explanation: "Table 2's search: η = diag(η11, η22) in [100, 2000]², 10 agents, 100 iterations (1 010 closed-loop \
runs), inertia 0.7 → 0.2, c1 = c2 = 2, on the nominal case from θ0 = (0.5°, 1°, 2°). The cost is eq. (49), \
Σ ∫₀^t_f t|e_i| dt + Σ ∫₀^t_f tm_j² dt with t_f = 10 s (not in the paper), angles in rad. The paper reports \
J_O = 1488.76 at iteration 59 with η = (168.4755, 1017.3); it does not say in which units, and its cost is \
orders of magnitude above ours in rad or degrees. The variants compare the paper's η with our optimum on the \
same model. On our model the angle error hardly depends on η (the equivalent control u° does the work on the \
nominal plant; η only sets how hard the switching term pushes s back inside the sampled boundary), while the \
switching's chattering energy grows with η: the optimum sits at the lower bound of the range.",
    set: COMMON,
    variants: &[
        case!("paper's η", "hinf-smc", &[]),
        case!("PSO optimum (ours)", "hinf-smc", &[]),
    ],
    columns: &[
        Column { key: "eq49", label: "J_O eq. (49)", value: "objective:paper2-eq49", unit: "", scale: 1.0 },
        Column { key: "itae", label: "Σ ITAE", value: "itae", unit: "rad·s²", scale: 1.0 },
        Column { key: "energy", label: "Σ ∫tm² dt", value: "input_energy", unit: "N²·m²·s", scale: 1.0 },
        Column { key: "eta11", label: "η11", value: "params.controller.eta.0", unit: "", scale: 1.0 },
        Column { key: "eta22", label: "η22", value: "params.controller.eta.1", unit: "", scale: 1.0 },
        Column { key: "mean_err", label: "mean |e| (3 links)", value: "mean_abs_error", unit: "°", scale: DEG / 3.0 },
    ],
    paper_values: &[
        smc("PSO optimum (ours)", "eq49", 1488.76, "", "section 5, Fig. 7", "the paper's best cost, reached at iteration 59 (units not stated)"),
        smc("PSO optimum (ours)", "eta11", 168.4755, "", "section 5", "the paper's PSO optimum"),
        smc("PSO optimum (ours)", "eta22", 1017.3, "", "section 5", "the paper's PSO optimum"),
        smc("paper's η", "eta11", 168.4755, "", "section 5", "the paper's PSO optimum, run on our model"),
        smc("paper's η", "eta22", 1017.3, "", "section 5", "the paper's PSO optimum, run on our model"),
    ],
    charts: &[ChartKind::Signals, ChartKind::Phase],
    bars: &[Bars { column: "eq49", line: None }],
    tuning: &[Tuning {
        label: "PSO over η (Table 2)",
        base: "PSO optimum (ours)",
        method: "pso",
        params: &["controller.eta[0]=100:2000", "controller.eta[1]=100:2000"],
        objective: "paper2-eq49",
        iterations: 100,
        agents: 10,
        initial_step: 0.0,
        seed: 1,
        set: &[],
        apply_to: &["PSO optimum (ours)"],
        paper: "PSO converged at iteration 59 to J_O = 1488.76 with η = (168.4755, 1017.3) (section 5, Fig. 7); mostly within 16 iterations (section 6)",
    }],
    claims: &[],
};

/// Section 5's one number about the H2 design: its performance index, 6.102. The control
/// weight w_u that H2 needs (z = [W_s θ̃; w_u u]) is not in the paper; it is fitted to that
/// index and to nothing else, and the fit is the pendulum's default for `h2`
/// (`plant::triple_pendulum`'s paper settings). Its start-up torques are then predictions.
pub const CALIBRATE: Experiment = Experiment {
    id: "paper2-calibrate",
    title: "Triple inverted pendulum: the H2 control weight w_u fitted to the paper's performance index 6.102",
    paper: "Paper 2 — triple inverted pendulum, hybrid H∞ / sliding-mode control tuned by PSO",
    reproduces: "Section 5: the H2 design's performance index 6.102, the calibration target",
    explanation: "H2 needs a price on the control input (D12 of full column rank); the paper prints its weighting \
filters W_s but no control weight, and reports the design's performance index, 6.102, for its own generalised plant. \
This experiment fits w_u — the one H2 parameter the paper leaves out — so that our design's H2 norm is 6.102: \
Nelder–Mead (our tuner) over w_u in 0.01–100 (log), minimising the squared log ratio of the norm to 6.102. The norm \
grows with w_u (a dearer input leaves more of the disturbance in the angles), so the fit is unique. The first variant \
is the weight used before the calibration, w_u = 1 (controller.w_u=1 keeps it); the start-up torques of paper2-cases \
are predictions at the fitted weight.",
    set: COMMON,
    variants: &[
        Variant { label: "H2, w_u = 1 (before)", plant: "triple-pendulum", controller: "h2", scenario: "regulate",
            set: &[("controller.w_u", "1")], seeds: &[] },
        // The search starts from the weight before the calibration and its optimum is
        // applied here (a search started at the stored default could not fail to find it).
        Variant { label: "H2, calibrated", plant: "triple-pendulum", controller: "h2", scenario: "regulate",
            set: &[("controller.w_u", "1")], seeds: &[] },
    ],
    columns: &[
        Column { key: "w_u", label: "w_u", value: "params.controller.w_u", unit: "1/(N·m)", scale: 1.0 },
        Column { key: "h2_norm", label: "H2 norm", value: "params.controller.h2_norm", unit: "", scale: 1.0 },
        Column { key: "startup_tm1", label: "start-up torque tm1", value: "max_input@tm1", unit: "N·m", scale: 1.0 },
        Column { key: "startup_tm2", label: "start-up torque tm2", value: "max_input@tm2", unit: "N·m", scale: 1.0 },
    ],
    paper_values: &[PaperValue { variant: "H2, calibrated", column: "h2_norm", value: 6.102, text: "", source: "section 5",
        note: "calibration target: the H2 design's performance index" }],
    charts: &[],
    bars: &[],
    tuning: &[Tuning {
        label: "w_u on the H2 performance index 6.102",
        base: "H2, calibrated",
        method: "nelder-mead",
        params: &["controller.w_u=0.01:100:log"],
        objective: "params.controller.h2_norm=6.102:log",
        iterations: 40,
        agents: 0,
        initial_step: 0.0,
        seed: 1,
        // The norm is the design's; the search needs no closed loop.
        set: &[("sim.duration", "0.01")],
        apply_to: &["H2, calibrated"],
        paper: "the paper reports the index of its own design, not the weight",
    }],
    claims: &[],
};
