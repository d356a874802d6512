//! Paper 5: the direct-drive arm's unit-step comparison.

use super::claims::{Claim, Expect, Ours, Reason, ReasonKind, Role, SweepAxis, Tolerance};
use super::{Bars, ChartKind, Column, Experiment, PaperValue, Tuning, Variant};

const PI: &str = "PI (Ziegler–Nichols)";

/// The ultimate-gain experiment's resolution: K_u is bracketed to 10⁻⁴ and T_u read from
/// the extrema, but the paper reads both off Fig. 2 ("T_u = 0.2"): a tenth is the precision of
/// its one-digit period.
const FIG2_READING: Tolerance = Tolerance {
    rel: 0.1,
    abs: 0.0,
    reason: "the paper reads K_u and T_u off a plot (T_u = 0.2 s to one digit); a tenth is that precision",
};

const fn fig2(
    id: &'static str,
    column: &'static str,
    value: f64,
    text: &'static str,
    unit: &'static str,
    statement: &'static str,
    why: &'static str,
) -> Claim {
    Claim {
        id,
        source: "Fig. 2",
        statement,
        paper: Expect::Number(value),
        paper_text: text,
        unit,
        ours: Ours::Value((PI, column)),
        tolerance: FIG2_READING,
        role: Role::Calibration,
        reason: Some(Reason {
            kind: ReasonKind::UnstatedParameter,
            text: why,
        }),
        sweep: &[PERIOD],
    }
}

/// Fig. 2's ultimate gains and periods: the calibration targets of the loop's unstated timing.
const FIG2_CLAIMS: &[Claim] = &[
    fig2("paper5.fig2.ku_q1", "ku_q1", 2080.0, "2080 N·m/rad", "N·m/rad", "\"The tuned K_u = diag(2080, 407.7)\" (joint 1)",
        "holds alone for a sample time of about 1.4 ms (the sweep), where joint 2's K_u is 1 300 and T_u is 0.27 / 0.08 s. On the printed model K_u ≈ 2 f_v/T and K_u T_u² ≈ 4π² J, so no one timing fits Fig. 2's four numbers; the calibration (paper5-calibrate) takes the compromise, 2.6 ms."),
    fig2("paper5.fig2.ku_q2", "ku_q2", 407.7, "407.7 N·m/rad", "N·m/rad", "\"The tuned K_u = diag(2080, 407.7)\" (joint 2)",
        "holds alone for a sample time of about 4.6 ms (the sweep), where joint 1's K_u is 690: both joints' K_u fall together with the loop's lag, their ratio f_v1/f_v2 ≈ 1.5 for any timing against the paper's 5.1. The calibration (paper5-calibrate) takes the compromise, 2.6 ms."),
    fig2("paper5.fig2.tu_q1", "tu_q1", 0.2, "0.2 s", "s", "\"from the figure T_u = [0.2; 0.2]\" (joint 1)",
        "holds alone for sample times of 0.65–0.8 ms (the sweep), where K_u is about 4 000 and 2 600, twice the paper's: K_u T_u²/4π² is joint 1's inertia, 3.96 kg·m² on the printed model, against the paper's 2080 × 0.2²/4π² = 2.11. The calibration takes the compromise, 2.6 ms."),
    fig2("paper5.fig2.tu_q2", "tu_q2", 0.2, "0.2 s", "s", "\"from the figure T_u = [0.2; 0.2]\" (joint 2)",
        "holds alone only for sample times of 8 ms and more (the sweep), where K_u is 380 and 210: K_u T_u²/4π² is joint 2's inertia, 0.19 kg·m² (p2) on the printed model, against the paper's 407.7 × 0.2²/4π² = 0.41. The calibration takes the compromise, 2.6 ms."),
];

const PI_NOTE: &str = "the paper's unconstrained PI; ours runs with the torque limits of eq. (5)";

/// Ziegler–Nichols PI, computed torque and MPC-NSL on the unit steps.
pub const PI_VS_CTC: Experiment = Experiment {
    id: "paper5-pi-vs-ctc",
    title: "Direct-drive arm: Ziegler–Nichols PI vs computed torque vs MPC-NSL on unit steps",
    paper: "Paper 5 — direct-drive 2-DoF arm, NMPC by successive linearisation vs PI",
    reproduces: "Figs. 2–6: the ultimate-gain experiment, the PI's and the MPC's unit-step responses and ISE",
    explanation: "Both joints step by 1 rad at t = 0 (eq. 3). The PI is tuned by Ziegler–Nichols on our discrete \
loop, each joint with the other braked: K_p = 0.45 K_u, T_i = T_u/1.2; the page draws the P-only oscillation at K_u. \
The loop's sample time, which the paper does not state, is calibrated on Fig. 2's K_u and T_u (paper5-calibrate); \
no timing fits all four of them (see that experiment). The computed-torque PD (papers 3 and 5) uses the model's M and \
C. The MPC is nmpc-sl, paper 5's MPC-NSL (re-linearised at every sample, ΔU cost, control horizon; N_p = 20 steps \
of 10 ms, N_u = 5) with eq. (7)'s constraints. Torques are limited to eq. (5)'s ±225.4 and ±36.2 N·m in every run.",
    set: &[],
    variants: &[
        Variant { label: "PI (Ziegler–Nichols)", plant: "direct-drive", controller: "pi-zn", scenario: "multi-step", set: &[], seeds: &[] },
        Variant { label: "Computed torque (PD)", plant: "direct-drive", controller: "ctc-pd", scenario: "multi-step", set: &[], seeds: &[] },
        Variant { label: "MPC-NSL", plant: "direct-drive", controller: "nmpc-sl", scenario: "multi-step",
            set: &[], seeds: &[] },
    ],
    columns: &[
        Column { key: "ise_q1", label: "ISE q1", value: "ise@q1", unit: "rad²·s", scale: 1.0 },
        Column { key: "ise_q2", label: "ISE q2", value: "ise@q2", unit: "rad²·s", scale: 1.0 },
        Column { key: "overshoot_q1", label: "overshoot q1", value: "overshoot_pct@q1", unit: "%", scale: 1.0 },
        Column { key: "overshoot_q2", label: "overshoot q2", value: "overshoot_pct@q2", unit: "%", scale: 1.0 },
        Column { key: "settling_q1", label: "settling q1", value: "settling_time@q1", unit: "s", scale: 1.0 },
        Column { key: "settling_q2", label: "settling q2", value: "settling_time@q2", unit: "s", scale: 1.0 },
        Column { key: "ku_q1", label: "K_u q1", value: "params.controller.ku.0", unit: "N·m/rad", scale: 1.0 },
        Column { key: "ku_q2", label: "K_u q2", value: "params.controller.ku.1", unit: "N·m/rad", scale: 1.0 },
        Column { key: "tu_q1", label: "T_u q1", value: "params.controller.tu.0", unit: "s", scale: 1.0 },
        Column { key: "tu_q2", label: "T_u q2", value: "params.controller.tu.1", unit: "s", scale: 1.0 },
        Column { key: "kp_q1", label: "K_p q1", value: "params.controller.kp.0", unit: "N·m/rad", scale: 1.0 },
        Column { key: "kp_q2", label: "K_p q2", value: "params.controller.kp.1", unit: "N·m/rad", scale: 1.0 },
        Column { key: "ti_q1", label: "T_i q1", value: "params.controller.ti.0", unit: "s", scale: 1.0 },
        Column { key: "ti_q2", label: "T_i q2", value: "params.controller.ti.1", unit: "s", scale: 1.0 },
    ],
    paper_values: &[
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "ku_q1", value: 2080.0, text: "", source: "Fig. 2 and text",
            note: "ultimate gain of the P-only experiment" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "ku_q2", value: 407.7, text: "", source: "Fig. 2 and text",
            note: "the paper's joint-2 loop differs from ours: its K_u is far below what sampling alone allows (see control::pi_zn)" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "tu_q1", value: 0.2, text: "", source: "Fig. 2", note: "oscillation period" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "tu_q2", value: 0.2, text: "", source: "Fig. 2", note: "oscillation period" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "kp_q1", value: 936.0, text: "", source: "text after Fig. 2", note: "K_p = 0.45 K_u" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "kp_q2", value: 184.0, text: "", source: "text after Fig. 2", note: "K_p = 0.45 K_u" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "ti_q1", value: 0.167, text: "", source: "text after Fig. 2", note: "T_i = T_u/1.2" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "ti_q2", value: 0.167, text: "", source: "text after Fig. 2", note: "T_i = T_u/1.2" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "overshoot_q1", value: 40.0, text: "> 40", source: "text after Fig. 3", note: PI_NOTE },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "overshoot_q2", value: 40.0, text: "> 40", source: "text after Fig. 3", note: PI_NOTE },
        PaperValue { variant: "MPC-NSL", column: "ise_q1", value: f64::NAN, text: "remarkably larger than the PI's", source: "text after Fig. 6",
            note: "the paper gives the ISE only as curves (Figs. 4, 6)" },
    ],
    charts: &[ChartKind::Phase],
    bars: &[],
    tuning: &[],
    claims: FIG2_CLAIMS,
};

/// The calibration of the loop's unstated timing on Fig. 2: the only numbers of paper 5
/// fitted. Its optimum is the arm's default sample time (the `calibrated` preset).
pub const CALIBRATE: Experiment = Experiment {
    id: "paper5-calibrate",
    title: "Direct-drive arm: calibrating the loop's sample time on Fig. 2's K_u and T_u",
    paper: "Paper 5 — direct-drive 2-DoF arm, NMPC by successive linearisation vs PI",
    reproduces: "Fig. 2: K_u = (2080, 407.7) N·m/rad and T_u = (0.2, 0.2) s, the calibration targets",
    explanation: "A P-only loop on J s² + f s has no ultimate gain: K_u and T_u exist only through the loop's \
sampling and delays, which the paper does not state. This experiment fits the loop's sample time (the zero-order \
hold's lag T/2 is what sets K_u) to Fig. 2's four numbers and to nothing else: Nelder–Mead (our tuner) from the \
plausible 1 ms, minimising the sum of the four squared log ratios, p1–p3 and the friction as printed (with the \
units' erratum). Range 0.2–10 ms (digital joint servos of its kind sample at 0.5–5 ms). A delay of d samples acts \
as a longer hold (lag T/2 + dT), so one timing parameter is all Fig. 2 can decide. No timing fits all four: on the \
printed model K_u ≈ 2 f_v/T and K_u T_u² ≈ 4π² J, so both joints' K_u fall together (their ratio stays f_v1/f_v2 \
≈ 1.5 against the paper's 5.1) and K_u T_u²/4π² stays the joint's inertia (3.96 and 0.19 kg·m² against the \
paper's 2.11 and 0.41). The fit is the compromise between them; its optimum is the arm's default \
(plant.preset=calibrated), and plant.preset=plausible keeps the 1 ms loop.",
    set: &[],
    variants: &[
        Variant { label: "PI, plausible (1 ms)", plant: "direct-drive", controller: "pi-zn", scenario: "multi-step",
            set: &[("plant.preset", "plausible")], seeds: &[] },
        Variant { label: "PI, calibrated", plant: "direct-drive", controller: "pi-zn", scenario: "multi-step",
            set: &[("plant.preset", "plausible")], seeds: &[] },
    ],
    columns: &[
        Column { key: "period", label: "sample time", value: "params.sim.control_period", unit: "ms", scale: 1e3 },
        Column { key: "ku_q1", label: "K_u q1", value: "params.controller.ku.0", unit: "N·m/rad", scale: 1.0 },
        Column { key: "ku_q2", label: "K_u q2", value: "params.controller.ku.1", unit: "N·m/rad", scale: 1.0 },
        Column { key: "tu_q1", label: "T_u q1", value: "params.controller.tu.0", unit: "s", scale: 1.0 },
        Column { key: "tu_q2", label: "T_u q2", value: "params.controller.tu.1", unit: "s", scale: 1.0 },
    ],
    paper_values: &[
        PaperValue { variant: "PI, calibrated", column: "ku_q1", value: 2080.0, text: "", source: "Fig. 2", note: "calibration target" },
        PaperValue { variant: "PI, calibrated", column: "ku_q2", value: 407.7, text: "", source: "Fig. 2", note: "calibration target" },
        PaperValue { variant: "PI, calibrated", column: "tu_q1", value: 0.2, text: "", source: "Fig. 2", note: "calibration target" },
        PaperValue { variant: "PI, calibrated", column: "tu_q2", value: 0.2, text: "", source: "Fig. 2", note: "calibration target" },
    ],
    charts: &[],
    bars: &[],
    tuning: &[Tuning {
        label: "sample time on Fig. 2's K_u and T_u",
        base: "PI, calibrated",
        method: "nelder-mead",
        params: &["sim.control_period=0.0002:0.01:log"],
        objective: "params.controller.ku.0=2080:log,params.controller.ku.1=407.7:log,params.controller.tu.0=0.2:log,params.controller.tu.1=0.2:log",
        iterations: 40,
        agents: 0,
        initial_step: 0.0,
        seed: 1,
        // K_u and T_u come from the design's experiment; the search needs no closed loop.
        set: &[("sim.duration", "0.01")],
        apply_to: &["PI, calibrated"],
        paper: "the paper tunes by hand on its own loop, whose sampling it does not state",
    }],
    claims: &[],
};

const UNLIMITED: &[(&str, &str)] = &[("plant.torque_limits", "false")];
/// Unconstrained MPC: none of eq. (7)'s constraints (no torque, ΔU or angle bounds).
const UNLIMITED_MPC: &[(&str, &str)] = &[
    ("plant.torque_limits", "false"),
    ("controller.du_max", "0"),
    ("controller.q_bounds", "false"),
];

/// Figs. 3–10: PI and MPC-NSL, each without and with eq. (5)'s torque limits.
pub const PI_VS_MPC: Experiment = Experiment {
    id: "paper5-pi-vs-mpc",
    title: "Direct-drive arm: PI vs MPC-NSL, unconstrained and constrained (unit steps)",
    paper: "Paper 5 — direct-drive 2-DoF arm, NMPC by successive linearisation vs PI",
    reproduces: "Figs. 3–10: joint angles, torques and ISE of PI and MPC, without and with the torque limits",
    explanation: "Both joints step by 1 rad (eq. 3). \"Unconstrained\" runs the arm and the controllers without eq. \
(5)'s limits (plant.torque_limits = false) and the MPC without any of eq. (7)'s constraints; \"constrained\" applies \
±225.4 and ±36.2 N·m at the plant, and the MPC keeps them and eq. (7)'s ΔU and angle bounds (ours: half the torque \
range per 10 ms move, ±3 rad). The PI is Ziegler–Nichols on our calibrated loop (see paper5-pi-vs-ctc); the MPC is \
nmpc-sl with our weights (the paper gives none): N_p = 20 steps of 10 ms, N_u = 5, Ψ = 10⁴, λ = 10⁻³. On the printed \
model each PI loop is J s³ + f s² + K_p s + K_p/T_i, stable only if T_i > J/f (3.0 s for joint 1, 0.22 s for joint \
2); Ziegler–Nichols' T_i, like the paper's 0.167 s, is shorter on both joints, so without limits the PI diverges, \
and with them it keeps a saturated oscillation. The claims say what follows for each of the paper's statements.",
    set: &[],
    variants: &[
        Variant { label: "PI, unconstrained", plant: "direct-drive", controller: "pi-zn", scenario: "multi-step", set: UNLIMITED, seeds: &[] },
        Variant { label: "PI, constrained", plant: "direct-drive", controller: "pi-zn", scenario: "multi-step", set: &[], seeds: &[] },
        Variant { label: "MPC, unconstrained", plant: "direct-drive", controller: "nmpc-sl", scenario: "multi-step", set: UNLIMITED_MPC, seeds: &[] },
        Variant { label: "MPC, constrained", plant: "direct-drive", controller: "nmpc-sl", scenario: "multi-step", set: &[], seeds: &[] },
    ],
    columns: &[
        Column { key: "ise_q1", label: "ISE q1", value: "ise@q1", unit: "rad²·s", scale: 1.0 },
        Column { key: "ise_q2", label: "ISE q2", value: "ise@q2", unit: "rad²·s", scale: 1.0 },
        Column { key: "overshoot_q1", label: "overshoot q1", value: "overshoot_pct@q1", unit: "%", scale: 1.0 },
        Column { key: "overshoot_q2", label: "overshoot q2", value: "overshoot_pct@q2", unit: "%", scale: 1.0 },
        Column { key: "settling_q1", label: "settling q1", value: "settling_time@q1", unit: "s", scale: 1.0 },
        Column { key: "settling_q2", label: "settling q2", value: "settling_time@q2", unit: "s", scale: 1.0 },
        Column { key: "tau1_max", label: "max |τ1| asked", value: "max_command@tau1", unit: "N·m", scale: 1.0 },
        Column { key: "tau2_max", label: "max |τ2| asked", value: "max_command@tau2", unit: "N·m", scale: 1.0 },
    ],
    paper_values: &[
        PaperValue { variant: "PI, unconstrained", column: "overshoot_q1", value: 40.0, text: "> 40", source: "text after Fig. 3",
            note: "the paper's unconstrained PI overshoots and settles slowly; on the paper's own model it diverges (see the explanation)" },
        PaperValue { variant: "PI, constrained", column: "overshoot_q1", value: 40.0, text: "> 40", source: "Figs. 3, 7",
            note: "the paper's PI overshoots by more than 40 %" },
        PaperValue { variant: "MPC, unconstrained", column: "ise_q1", value: f64::NAN, text: "remarkably larger than the PI's", source: "text after Fig. 6",
            note: "the paper gives ISE only as curves (Figs. 4, 6, 8, 10)" },
        PaperValue { variant: "MPC, constrained", column: "ise_q2", value: f64::NAN, text: "much less than unconstrained", source: "text after Fig. 10",
            note: "the paper: \"no significant change … except for the second joint, which has much less accumulated error\". Not on our arm, and no constrained controller could: a 1 rad rest-to-rest move of joint 2 with |τ2| ≤ 36.2 N·m has ISE ≥ ~0.05 rad²·s at best (the ISE-optimal move, bang-bang at the limit: 0.055 on p2 = 0.193 kg·m², 0.053 on the smallest effective inertia p2 − p3²/p1; friction ignored), while the unconstrained MPC, asking up to ~1 090 N·m, gets ~0.014" },
        PaperValue { variant: "MPC, constrained", column: "tau2_max", value: 36.2, text: "≤ 36.2", source: "eq. (5)",
            note: "the technical limit the constrained controllers obey" },
        PaperValue { variant: "MPC, constrained", column: "tau1_max", value: 225.4, text: "≤ 225.4", source: "eq. (5)",
            note: "the technical limit the constrained controllers obey" },
    ],
    charts: &[ChartKind::Phase],
    bars: &[Bars { column: "ise_q1", line: None }, Bars { column: "ise_q2", line: None }],
    tuning: &[],
    claims: PI_VS_MPC_CLAIMS,
};

const PI_U: &str = "PI, unconstrained";

/// The loop's sample time, across what digital joint servos of the paper's kind use.
const PERIOD: SweepAxis = SweepAxis {
    key: "sim.control_period",
    lo: 0.0002,
    hi: 0.01,
    log: true,
    why: "the loop's sample time, unstated: digital joint servos run at 0.5–5 ms; 0.2–10 ms spans them",
};

/// The MPC's increment weight λ of eq. (7), which the paper does not give.
const LAMBDA: SweepAxis = SweepAxis {
    key: "controller.lambda",
    lo: 1e-5,
    hi: 10.0,
    log: true,
    why: "eq. (7)'s λ, unstated (\"the controller parameters were tune to achieve the goal\"): from a negligible torque price (10⁻⁵) to one that outweighs a 1 rad error against a 30 N·m move (Ψ = 10⁴)",
};

/// The PI's integral time, across the readings of eq. (4).
const TI: SweepAxis = SweepAxis {
    key: "controller.ti_fraction",
    lo: 0.3,
    hi: 30.0,
    log: true,
    why: "T_i / T_u: Ziegler–Nichols' 1/1.2 reads eq. (4)'s K_i as 1/T_i; the printed 'K_i = 1/1.2T_u' read as K_i = 0.167 s⁻¹ itself is T_i = 6 s, about 26 T_u",
};
const MPC_U: &str = "MPC, unconstrained";
const MPC_C: &str = "MPC, constrained";

/// An ordering read as stated (no slack).
const ORDER: Tolerance = Tolerance::EXACT;

/// "Remarkable" and "much" read as a factor of two.
const MUCH: Tolerance = Tolerance {
    rel: 0.0,
    abs: 0.0,
    reason: "\"remarkable\" / \"much\" read as a factor of two; the paper gives only curves",
};

const fn claim(
    id: &'static str,
    source: &'static str,
    statement: &'static str,
    paper: Expect,
    paper_text: &'static str,
    unit: &'static str,
    ours: Ours,
    tolerance: Tolerance,
    reason: Reason,
) -> Claim {
    Claim::prediction(
        id,
        source,
        statement,
        paper,
        paper_text,
        unit,
        ours,
        tolerance,
        Some(reason),
    )
}

/// Why the unconstrained PI is unstable on our reading of eq. (4).
const PI_UNSTABLE: Reason = Reason {
    kind: ReasonKind::UnstatedParameter,
    text: "on the printed rigid model each PI loop is J s³ + f s² + K_p s + K_p/T_i, stable only for T_i > J/f (Routh): 3.0 s for joint 1, 0.22 s for joint 2. Ziegler–Nichols' T_i = T_u/1.2 (0.31 and 0.087 s on our loop; the paper's own 0.167 s for both) is below that on both joints at any sample time: the sweep finds the loop stable only for T_i ≳ 5 T_u. It holds if eq. (4)'s K_i is read as the printed '1/1.2T_u' itself, K_i = T_u/1.2 = 0.167 s⁻¹ (T_i = 6 s), the one reading of the paper's unstated discrete PI under which its PI is stable",
};

/// A claim that reads the unconstrained PI's response, which settles only under the literal
/// reading of eq. (4).
const PI_BASELINE: Reason = Reason {
    kind: ReasonKind::UnstatedParameter,
    text: "it reads the unconstrained PI's response, which diverges under Ziegler–Nichols' T_i (paper5.fig3.pi.stable); the sweep over T_i / T_u shows it holds wherever the PI is stable, i.e. with eq. (4)'s K_i read as the printed 0.167 s⁻¹",
};

/// Figs. 3–10: the unconstrained and constrained PI and MPC.
const PI_VS_MPC_CLAIMS: &[Claim] = &[
    Claim { sweep: &[PERIOD, TI], ..claim("paper5.fig3.pi.stable", "Fig. 3",
        "the unconstrained PI \"shows high overshoot (>40%) and relatively long settling time\": a stable, settling response",
        Expect::Yes, "stable", "", Ours::Finished(PI_U), ORDER, PI_UNSTABLE) },
    Claim { sweep: &[TI], ..claim("paper5.fig3.pi.overshoot_q1", "Fig. 3",
        "\"high overshoot (>40%)\" (joint 1)", Expect::Above(40.0), "> 40 %", "%",
        Ours::Value((PI_U, "overshoot_q1")), ORDER, PI_BASELINE) },
    Claim { sweep: &[TI], ..claim("paper5.fig3.pi.overshoot_q2", "Fig. 3",
        "\"high overshoot (>40%)\" (joint 2)", Expect::Above(40.0), "> 40 %", "%",
        Ours::Value((PI_U, "overshoot_q2")), ORDER, PI_BASELINE) },
    claim("paper5.fig3.pi.torque_q1", "Fig. 3",
        "\"the applied input torques are quite high for first joint\"", Expect::Unstated, "\"quite high\"", "N·m",
        Ours::Value((PI_U, "tau1_max")), ORDER, Reason { kind: ReasonKind::MetricUndefined, text: "the paper gives no number or bound for \"quite high\"; ours is shown for what it is (and reads a PI that diverges, paper5.fig3.pi.stable)" }),
    Claim { sweep: &[PERIOD, TI], ..claim("paper5.fig3.pi.torque_q2", "Fig. 3",
        "the torques are \"as high as the upper limitation for the second joint\" (eq. (5): 36.2 N·m)",
        Expect::Number(36.2), "≈ 36.2 N·m", "N·m", Ours::Value((PI_U, "tau2_max")),
        Tolerance { rel: 0.25, abs: 0.0, reason: "\"as high as\" the limit, read off a plot: within a quarter" }, Reason { kind: ReasonKind::Unreachable, text: "with the paper's own K_p = 184 N·m/rad on joint 2 the unit step asks 184 N·m at t = 0, five times the 36.2 N·m limit, so an unconstrained PI cannot peak at the limit; our Ziegler–Nichols K_p asks 87–1 520 N·m over the whole sweep of sample time × T_i" }) },
    Claim { sweep: &[LAMBDA, TI], ..claim("paper5.fig6.mpc.ise_q1", "Fig. 6",
        "\"the magnitude of the ISE of the first joint is remarkably bigger in case of MPC\" (MPC / PI, unconstrained)",
        Expect::Above(2.0), "MPC / PI > 2", "", Ours::Ratio((MPC_U, "ise_q1"), (PI_U, "ise_q1")), MUCH, Reason { kind: ReasonKind::Unreachable, text: "holds nowhere in the sweep of the MPC's increment weight λ × the PI's T_i / T_u (MPC / PI ≤ 0.07 wherever the PI is stable): even the most sluggish MPC (λ = 10) errs far less on joint 1 than a stable PI, whose integral takes seconds" }) },
    Claim { sweep: &[LAMBDA, TI], ..claim("paper5.fig5.mpc.torque_q1", "Fig. 5",
        "the unconstrained MPC is \"much better than counterpart PI-controller, particularly from required input torque\" (joint 1, MPC / PI peak torque)",
        Expect::Below(0.5), "MPC / PI < 0.5", "", Ours::Ratio((MPC_U, "tau1_max"), (PI_U, "tau1_max")), MUCH, Reason { kind: ReasonKind::UnstatedParameter, text: "holds for a torque-shy MPC (λ = 10, the paper's weights are unstated) against a stable PI (eq. (4)'s K_i read as printed: paper5.fig3.pi.stable), the sweep of λ × T_i / T_u; at our λ = 10⁻³ the unconstrained MPC asks 2 798 N·m of joint 1, 5.3 times the PI's first-sample K_p · 1 rad = 524 N·m" }) },
    Claim { sweep: &[LAMBDA, TI], ..claim("paper5.fig5.mpc.torque_q2", "Fig. 5",
        "the unconstrained MPC is \"much better … from required input torque\" (joint 2, MPC / PI peak torque)",
        Expect::Below(0.5), "MPC / PI < 0.5", "", Ours::Ratio((MPC_U, "tau2_max"), (PI_U, "tau2_max")), MUCH, Reason { kind: ReasonKind::UnstatedParameter, text: "holds for λ ≥ 0.3 (the paper's weights are unstated) against a stable PI (eq. (4)'s K_i read as printed: paper5.fig3.pi.stable), the sweep of λ × T_i / T_u; at our λ = 10⁻³ and Ziegler–Nichols' T_i neither holds" }) },
    Claim { sweep: &[TI], ..claim("paper5.fig5.mpc.settling_q1", "Fig. 5",
        "\"remarkable short settling time\" of the unconstrained MPC against the PI (joint 1, MPC / PI)",
        Expect::Below(0.5), "MPC / PI < 0.5", "", Ours::Ratio((MPC_U, "settling_q1"), (PI_U, "settling_q1")), MUCH, PI_BASELINE) },
    Claim { sweep: &[TI], ..claim("paper5.fig5.mpc.settling_q2", "Fig. 5",
        "\"remarkable short settling time\" of the unconstrained MPC against the PI (joint 2, MPC / PI)",
        Expect::Below(0.5), "MPC / PI < 0.5", "", Ours::Ratio((MPC_U, "settling_q2"), (PI_U, "settling_q2")), MUCH, PI_BASELINE) },
    Claim { sweep: &[LAMBDA], ..claim("paper5.fig10.mpc.ise_q1", "Fig. 10",
        "constrained MPC: \"No significance changes in comparison with un-constrained controller\" (joint 1, constrained / unconstrained ISE)",
        Expect::Range(0.8, 1.25), "0.8–1.25", "", Ours::Ratio((MPC_C, "ise_q1"), (MPC_U, "ise_q1")),
        Tolerance { rel: 0.0, abs: 0.0, reason: "\"no significant change\" read as within 25 %" }, Reason { kind: ReasonKind::UnstatedParameter, text: "holds for an increment weight λ ≥ 0.3 (the sweep), where the unconstrained MPC already asks little more than eq. (5) allows; at ours, 10⁻³, it asks 2 798 N·m of joint 1 and the 225.4 N·m limit makes the constrained joint 1 slower (ISE × 2.8). The paper tunes its weights for minimum torque and prints none" }) },
    Claim { sweep: &[LAMBDA], ..claim("paper5.fig10.mpc.ise_q2", "Fig. 10",
        "\"except for second joint which has much less accumulated error\" (constrained / unconstrained ISE)",
        Expect::Below(0.5), "constrained / unconstrained < 0.5", "", Ours::Ratio((MPC_C, "ise_q2"), (MPC_U, "ise_q2")), MUCH, Reason { kind: ReasonKind::Unreachable, text: "holds for no λ from 10⁻⁵ to 10 (the sweep: constrained / unconstrained 1.4–8.5): a 1 rad rest-to-rest move of joint 2 with |τ2| ≤ 36.2 N·m has ISE ≥ ~0.05 rad²·s (bang-bang at the limit on p2 = 0.193 kg·m²), so the limits cannot lower joint 2's error" }) },
];
