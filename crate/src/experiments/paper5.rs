//! Paper 5: the direct-drive arm's unit-step comparison.

use super::{Bars, ChartKind, Column, Experiment, PaperValue, Variant};

const PI_NOTE: &str = "the paper's unconstrained PI; ours runs with the torque limits of eq. (5)";

/// Ziegler–Nichols PI, computed torque and MPC-NSL on the unit steps.
pub const PI_VS_CTC: Experiment = Experiment {
    id: "paper5-pi-vs-ctc",
    title: "Direct-drive arm: Ziegler–Nichols PI vs computed torque vs MPC-NSL on unit steps",
    paper: "Paper 5 — direct-drive 2-DoF arm, NMPC by successive linearisation vs PI",
    reproduces: "Figs. 2–6: the ultimate-gain experiment, the PI's and the MPC's unit-step responses and ISE",
    explanation: "Both joints step by 1 rad at t = 0 (eq. 3). The PI is tuned by Ziegler–Nichols on our discrete \
loop (1 ms sampling; the paper does not state its period), each joint with the other braked: K_p = 0.45 K_u, \
T_i = T_u/1.2; the page draws the P-only oscillation at K_u. The paper finds \
K_u = 2080 and 407.7, T_u = 0.2 s, and an overshoot above 40 % with torques at the joint-2 limit; it also \
reports that the MPC's joint-1 ISE is remarkably larger than the PI's while its settling is much shorter. \
The computed-torque PD (papers 3 and 5) uses the model's M and C. The MPC is nmpc-sl, paper 5's MPC-NSL \
(re-linearised at every sample, ΔU cost, control horizon; N_p = 20 steps of 10 ms, N_u = 5). Torques are \
limited to eq. (5)'s ±225.4 and ±36.2 N·m in every run.",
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
};

const UNLIMITED: &[(&str, &str)] = &[("plant.torque_limits", "false")];

/// Figs. 3–10: PI and MPC-NSL, each without and with eq. (5)'s torque limits.
pub const PI_VS_MPC: Experiment = Experiment {
    id: "paper5-pi-vs-mpc",
    title: "Direct-drive arm: PI vs MPC-NSL, unconstrained and constrained (unit steps)",
    paper: "Paper 5 — direct-drive 2-DoF arm, NMPC by successive linearisation vs PI",
    reproduces: "Figs. 3–10: joint angles, torques and ISE of PI and MPC, without and with the torque limits",
    explanation: "Both joints step by 1 rad (eq. 3). \"Unconstrained\" runs the arm and the controllers' models \
without eq. (5)'s limits (plant.torque_limits = false); \"constrained\" applies ±225.4 and ±36.2 N·m, as the \
MPC's own input bounds and at the plant. The PI is Ziegler–Nichols on our discrete loop (see paper5-pi-vs-ctc); \
the MPC is nmpc-sl with our weights (the paper gives none): N_p = 20 steps of 10 ms, N_u = 5, Ψ = 10⁴, λ = 10⁻³. \
The paper's claims, checked here: the PI overshoots by more than 40 %; the MPC far less and settles much sooner; \
the constrained MPC keeps every torque within the limits by its own solution (the command column before the \
plant's clipping shows it); its joint-2 ISE is lower than the unconstrained MPC's; and the MPC's joint-1 ISE \
is larger than the PI's. What does not hold on our model, and why, is in the notes of the summary: the PI \
on this arm is a third-order loop J s³ + f s² + K_p s + K_p/T_i, stable only if T_i > J/f ≈ 3 s for joint 1 \
— Ziegler–Nichols gives 0.17 s — so without limits it diverges, and with them it keeps a saturated limit \
cycle instead of settling.",
    set: &[],
    variants: &[
        Variant { label: "PI, unconstrained", plant: "direct-drive", controller: "pi-zn", scenario: "multi-step", set: UNLIMITED, seeds: &[] },
        Variant { label: "PI, constrained", plant: "direct-drive", controller: "pi-zn", scenario: "multi-step", set: &[], seeds: &[] },
        Variant { label: "MPC, unconstrained", plant: "direct-drive", controller: "nmpc-sl", scenario: "multi-step", set: UNLIMITED, seeds: &[] },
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
            note: "the paper's unconstrained PI overshoots and settles slowly; on our model it diverges (see the explanation)" },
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
};
