//! Paper 2: the triple inverted pendulum's four test cases (section 5, Figs. 8–22) and the
//! PSO tuning of η (section 4, Table 2, Fig. 7).
//!
//! Choices the paper leaves open, here and in the controllers' docs
//! ([`crate::control::hinf_smc`], [`crate::control::h2`]):
//! - t_f of eq. (49) and the length of every run: [`T_FINAL`] = 10 s (`sim.duration`);
//! - the disturbance's frequency: [`DISTURBANCE_HZ`];
//! - the potentiometers' volts-to-angle scale: [`POT_V_PER_RAD`].

use super::claims::{Claim, Expect, Ours, Reason, ReasonKind, Role, SweepAxis, Tolerance};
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
\"start-up\" the largest torque of the run (it occurs at the start), \"steady\" the largest over the last 5 s; \
\"mean |e|\" is taken over the whole run, \"mean |e|, second half\" over the last 5 s, after the start-up transient: \
the paper does not say over which time its average error is taken, so both are shown.",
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
        Column { key: "steady_err", label: "mean |e|, second half (3 links)", value: "steady_mean_abs_error", unit: "°", scale: DEG / 3.0 },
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
    claims: CASES_CLAIMS,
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
    claims: PSO_CLAIMS,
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
    claims: &[Claim {
        id: "paper2.s5.h2_index",
        source: "§5",
        statement: "\"The performance index of the controller is 6.102\" (the H2 design)",
        paper: Expect::Number(6.102),
        paper_text: "6.102",
        unit: "",
        ours: Ours::Value(("H2, calibrated", "h2_norm")),
        tolerance: Tolerance { rel: 0.01, abs: 0.0, reason: "the calibration's goal (issue 25): within 1 %" },
        role: Role::Calibration,
        reason: None,
        sweep: &[],
    }],
};

/// The paper's differences and ranges are data tips of its own simulation of the same
/// Table 1 plant; the linearisation (its printed A, B do not follow from Table 1) and the H2
/// generalised plant beyond W_s are ours.
const TIPS: Tolerance = Tolerance {
    rel: 0.25,
    abs: 0.0,
    reason: "data tips of the paper's simulation of the same plant, with our linearisation and H2 plant: within a quarter",
};

/// Fig. 21's overshoot ranges over the four cases, widened by a tenth for our linearisation.
const RANGE: Tolerance = Tolerance {
    rel: 0.1,
    abs: 0.0,
    reason: "the range over the paper's four cases; a tenth of its upper end for our linearisation",
};

const ORDER: Tolerance = Tolerance::EXACT;

/// The weights of our remedy for the rank-1 uncertainty bound (`control::hinf_smc`), which
/// the paper's design does not need and so does not give.
const RHO: SweepAxis = SweepAxis {
    key: "controller.rho",
    lo: 0.01,
    hi: 100.0,
    log: true,
    why: "ρ of our H∞ remedy (unstated): the control weight added to D̃ᵀD̃, from a hundredth to a hundred times the uncertainty direction's own",
};
const EPSILON: SweepAxis = SweepAxis {
    key: "controller.epsilon",
    lo: 0.01,
    hi: 100.0,
    log: true,
    why: "ε of our H∞ remedy (unstated): the state weight added to C̃ᵀC̃, over the same four decades",
};
const REMEDY: &[SweepAxis] = &[RHO, EPSILON];

/// H2's control weight, fitted to the index 6.102 (paper2-calibrate) but not given.
const W_U: SweepAxis = SweepAxis {
    key: "controller.w_u",
    lo: 0.01,
    hi: 100.0,
    log: true,
    why: "H2's control weight w_u (unstated; calibrated to the index 6.102 at 4.25): four decades around it",
};

/// "Much less" read as a factor of two.
const MUCH: Tolerance = Tolerance {
    rel: 0.0,
    abs: 0.0,
    reason: "\"much less\" read as a factor of two",
};

/// Section 5's and section 6's statements about the four cases.
const CASES_CLAIMS: &[Claim] = &[
    Claim::prediction("paper2.s6.stable_nominal", "§6", "the hybrid H∞/SMC system \"was able to stabilize the nominal … system\"",
        Expect::Yes, "stable", "", Ours::Finished(SMC), ORDER, None),
    Claim::prediction("paper2.s6.stable_varied", "§6", "… \"perturbed by parameter variation\" …",
        Expect::Yes, "stable", "", Ours::Finished("H∞/SMC, varied"), ORDER, None),
    Claim::prediction("paper2.s6.stable_disturbed", "§6", "… \"perturbed by external disturbance\" …",
        Expect::Yes, "stable", "", Ours::Finished("H∞/SMC, disturbed"), ORDER, None),
    Claim::prediction("paper2.s6.stable_noisy", "§6", "… \"and perturbed by measurement-noise system\"",
        Expect::Yes, "stable", "", Ours::Finished("H∞/SMC, noisy"), ORDER, None),
    Claim { sweep: REMEDY, ..Claim::prediction("paper2.s6.mean_error", "§6, Fig. 20", "\"the average error was 0.053 deg\" (H∞/SMC, nominal: mean |e| over the three links)",
        Expect::Number(0.053), "0.053°", "°", Ours::Value((SMC, "mean_err")), TIPS, Some(Reason { kind: ReasonKind::MetricUndefined, text: "the paper does not say over which time its \"error\" is taken. Ours is mean |e| over the whole 10 s, transient included: 0.16, 0.15 and 0.81° for θ1–θ3 (0.37° on average); over the second half (5–10 s, the column \"mean |e|, second half\") it is 0.005–0.010°, over 1–10 s 0.03–0.16°. The paper's 0.053° lies between these readings, and no value of our remedy's ρ × ε brings the whole-run mean to it (0.2–2.4°, the sweep)" })) },
    Claim { sweep: REMEDY, ..Claim::prediction("paper2.s6.overshoot1", "§6, Fig. 21", "\"For the first … angle, the overshoot ranged from 6.035 to 6.472 deg\" (nominal: peak |θ1|)",
        Expect::Range(6.035, 6.472), "6.035–6.472°", "°", Ours::Value((SMC, "peak1")), RANGE, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in one cell of the sweep of our H∞ remedy's weights (ρ = 0.01, ε = 1: 5.4°); at ours (ρ = ε = 1) θ1's largest excursion is 3.8°, a swing to the other side of the upright. The paper does not define its overshoot of a regulation from a tilt; ours is the largest |θ1|" })) },
    Claim { sweep: REMEDY, ..Claim::prediction("paper2.s6.overshoot2", "§6, Fig. 21", "\"… second … 9.263 to 10.072 deg\" (nominal: peak |θ2|)",
        Expect::Range(9.263, 10.072), "9.263–10.072°", "°", Ours::Value((SMC, "peak2")), RANGE, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in 2 of 25 cells of the ρ × ε sweep (9.3° at ρ = 0.01, ε = 0.1; 10.1° at ρ = 0.1, ε = 10); at ours θ2's largest |θ2| is 1.6°" })) },
    Claim { sweep: REMEDY, ..Claim::prediction("paper2.s6.overshoot3", "§6, Fig. 21", "\"… third angle … 11.052 to 11.561 deg\" (nominal: peak |θ3|)",
        Expect::Range(11.052, 11.561), "11.052–11.561°", "°", Ours::Value((SMC, "peak3")), RANGE, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds in 11 of 25 cells of the ρ × ε sweep (a larger ρ or a smaller ε than ours); at ours θ3 peaks at 12.8°, just above the range widened by a tenth (12.7°)" })) },
    Claim { sweep: REMEDY, ..Claim::prediction("paper2.s6.overshoot3_most_varied", "§6, Fig. 21", "\"The least overshoots were in the nominal system case, while the highest were in the perturbed-by-parameter-variation case\" (θ3, varied / nominal)",
        Expect::Above(1.0), "varied / nominal > 1", "", Ours::Ratio(("H∞/SMC, varied", "peak3"), (SMC, "peak3")), ORDER, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere in the ρ × ε sweep (varied / nominal 0.57–0.98): the +10 % inertia alone lowers θ3's peak from 12.8 to 11.9° (the +15 % damping changes it by 0.001°), heavier links answering the same start-up torque with a smaller excursion" })) },
    Claim::prediction("paper2.s6.steady_torque1", "§6, Fig. 22", "\"the required steady controller effort in all cases ranged from 0.13 to 0.621 N.m in amplitude\" (nominal, tm1)",
        Expect::Range(0.13, 0.621), "0.13–0.621 N·m", "N·m", Ours::Value((SMC, "steady1")), RANGE, None),
    Claim::prediction("paper2.s6.steady_torque2", "§6, Fig. 22", "… (nominal, tm2)",
        Expect::Range(0.13, 0.621), "0.13–0.621 N·m", "N·m", Ours::Value((SMC, "steady2")), RANGE, None),
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.1.overshoot3_h2", "§5.1, Fig. 8", "\"θ3 overshoots 17.323 deg higher in the H2 control system\" (H2 − H∞/SMC, peak |θ3|)",
        Expect::Number(17.323), "+17.323°", "°", Ours::Difference(("H2", "peak3"), (SMC, "peak3")), TIPS, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere along the w_u sweep (H2 − H∞/SMC 1.6–4.5°): our H2 never overshoots θ3 by more than a few degrees beyond H∞/SMC's; the paper's H2 peaks at 28.4°" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.1.startup1_h2", "§5.1, Fig. 10", "\"The start-up torques tm1 and tm2 in the H2 control system are 9.633 and 11.872 N.m … higher\" (tm1, H2 − H∞/SMC)",
        Expect::Number(9.633), "+9.633 N·m", "N·m", Ours::Difference(("H2", "startup1"), (SMC, "startup1")), TIPS, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for w_u ≈ 0.18 (the sweep: +9.5 N·m), where our H2 index is 4.2, not 6.102: on our H2 plant (the paper prints W_s, not the rest of its generalised plant) no one weight gives both the index 6.102 and these torques. At the weight fitted to the index (4.25) H2's start-up torque is 1.2 N·m below H∞/SMC's" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.1.startup2_h2", "§5.1, Fig. 10", "… (tm2, H2 − H∞/SMC)",
        Expect::Number(11.872), "+11.872 N·m", "N·m", Ours::Difference(("H2", "startup2"), (SMC, "startup2")), TIPS, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for w_u ≈ 0.15 (the sweep passes +11.9 N·m between 0.1 and 0.18), where our H2 index is about 4.2: on our H2 plant (the paper prints W_s, not the rest of its generalised plant) no one weight gives both the index 6.102 and these torques. At the calibrated weight H2's is 1.4 N·m below H∞/SMC's" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.2.overshoot1_h2", "§5.2, Fig. 11", "\"The first and third angles overshoot by 1.299 and 22.47 deg, respectively, in the H2 control system, more\" (θ1, H2 − H∞/SMC)",
        Expect::Number(1.299), "+1.299°", "°", Ours::Difference(("H2, varied", "peak1"), ("H∞/SMC, varied", "peak1")), TIPS, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere along the w_u sweep: our H2's θ1 peaks below H∞/SMC's for every weight (−0.5 to −1.8°)" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.2.overshoot2_smc", "§5.2, Fig. 11", "\"Only the second angle overshoots higher in the hybrid H/SMC system, by 1.503 deg\" (θ2, H∞/SMC − H2)",
        Expect::Number(1.503), "+1.503°", "°", Ours::Difference(("H∞/SMC, varied", "peak2"), ("H2, varied", "peak2")), TIPS, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere along the w_u sweep (H∞/SMC − H2 between −3.5 and +0.12°)" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.2.overshoot3_h2", "§5.2, Fig. 11", "… (θ3, H2 − H∞/SMC: 22.47°)",
        Expect::Number(22.47), "+22.47°", "°", Ours::Difference(("H2, varied", "peak3"), ("H∞/SMC, varied", "peak3")), TIPS, Some(Reason { kind: ReasonKind::Unreachable, text: "holds nowhere along the w_u sweep (H2 − H∞/SMC 0.7–4.0° against the paper's 22.47°)" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.2.startup1_h2", "§5.2, Fig. 13", "\"The start-up torques tm1 and tm2 in the H2 control system are again higher …, but by 8.227 and 10.2 N.m\" (tm1)",
        Expect::Number(8.227), "+8.227 N·m", "N·m", Ours::Difference(("H2, varied", "startup1"), ("H∞/SMC, varied", "startup1")), TIPS, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for w_u ≈ 0.18 (the sweep: +9.6 N·m), where our H2 index is 4.2: on our H2 plant (the paper prints W_s, not the rest of its generalised plant) no one weight gives both the index 6.102 and these torques" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.2.startup2_h2", "§5.2, Fig. 13", "… (tm2)",
        Expect::Number(10.2), "+10.2 N·m", "N·m", Ours::Difference(("H2, varied", "startup2"), ("H∞/SMC, varied", "startup2")), TIPS, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for w_u ≈ 0.18 (the sweep: +8.2 N·m), where our H2 index is 4.2: on our H2 plant (the paper prints W_s, not the rest of its generalised plant) no one weight gives both the index 6.102 and these torques" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.3.startup1_h2", "§5.3, Fig. 16", "\"tm1 at start-up in the H2 control system is higher by 13.567 N.m\"",
        Expect::Number(13.567), "+13.567 N·m", "N·m", Ours::Difference(("H2, disturbed", "startup1"), ("H∞/SMC, disturbed", "startup1")), TIPS, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for w_u between 0.1 and 0.18 (the sweep passes +13.6 N·m there), where our H2 index is about 4.2: on our H2 plant (the paper prints W_s, not the rest of its generalised plant) no one weight gives both the index 6.102 and these torques" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.3.startup2_h2", "§5.3, Fig. 16", "\"… and tm2 by 21.839 N.m\"",
        Expect::Number(21.839), "+21.839 N·m", "N·m", Ours::Difference(("H2, disturbed", "startup2"), ("H∞/SMC, disturbed", "startup2")), TIPS, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for w_u ≤ 0.06 (the sweep: +18 N·m), where our H2 index is about 4.1: on our H2 plant (the paper prints W_s, not the rest of its generalised plant) no one weight gives both the index 6.102 and these torques" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.4.startup1_less", "§5.4, Fig. 19", "\"the proposed hybrid H/SMC controller requires much less effort at start-up\" (noise, tm1: H∞/SMC / H2)",
        Expect::Below(0.5), "H∞/SMC / H2 < 0.5", "", Ours::Ratio(("H∞/SMC, noisy", "startup1"), ("H2, noisy", "startup1")), MUCH, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for w_u ≤ 0.56 (the sweep): a cheaper input lets H2 start harder. At the weight calibrated to the index (4.25) H∞/SMC's start-up torque under noise is 2.7 times H2's" })) },
    Claim { sweep: &[W_U], ..Claim::prediction("paper2.s5.4.startup2_less", "§5.4, Fig. 19", "… (noise, tm2: H∞/SMC / H2)",
        Expect::Below(0.5), "H∞/SMC / H2 < 0.5", "", Ours::Ratio(("H∞/SMC, noisy", "startup2"), ("H2, noisy", "startup2")), MUCH, Some(Reason { kind: ReasonKind::UnstatedParameter, text: "holds for w_u ≤ 0.56 (the sweep); at the calibrated weight H∞/SMC's is 2.4 times H2's" })) },
];

/// Section 5's PSO result.
const PSO_CLAIMS: &[Claim] = &[
    Claim::prediction("paper2.s5.pso_cost", "§5, Fig. 7", "\"The PSO algorithm converges in the 59th iteration to the cost value of 1488.76\"",
        Expect::Number(1488.76), "1488.76", "", Ours::Value(("PSO optimum (ours)", "eq49")), TIPS, Some(Reason { kind: ReasonKind::MetricUndefined, text: "the paper does not say in which units eq. (49) is summed, over which t_f, or which case it simulates; ours (angles in rad, t_f = 10 s, the nominal case) is orders of magnitude smaller, and its optimum sits at the lower corner η = (100, 100)" })),
    Claim::prediction("paper2.s5.pso_eta11", "§5", "\"The best solution returned by PSO is [η11 = 168.4755, η22 = 1.0173 × 10³]\" (η11)",
        Expect::Number(168.4755), "168.4755", "", Ours::Value(("PSO optimum (ours)", "eta11")), TIPS, Some(Reason { kind: ReasonKind::MetricUndefined, text: "the optimum of eq. (49) as we read it (rad, t_f = 10 s) is the lower bound 100: on our model the error hardly depends on η while the chattering energy grows with it; the paper's reading of its cost is not stated (see paper2.s5.pso_cost)" })),
    Claim::prediction("paper2.s5.pso_eta22", "§5", "… (η22)",
        Expect::Number(1017.3), "1017.3", "", Ours::Value(("PSO optimum (ours)", "eta22")), TIPS, Some(Reason { kind: ReasonKind::MetricUndefined, text: "as for η11: the lower bound 100 under our reading of eq. (49) (see paper2.s5.pso_eta11)" })),
];
