//! Paper 5: the direct-drive arm's unit-step comparison.

use super::{ChartKind, Column, Experiment, PaperValue, Variant};

const PI_NOTE: &str = "the paper's unconstrained PI; ours runs with the torque limits of eq. (5)";

/// Ziegler–Nichols PI, computed torque and the successive-linearisation MPC on the unit steps.
pub const PI_VS_CTC: Experiment = Experiment {
    id: "paper5-pi-vs-ctc",
    title: "Direct-drive arm: Ziegler–Nichols PI vs computed torque vs re-linearised MPC on unit steps",
    paper: "Paper 5 — direct-drive 2-DoF arm, NMPC by successive linearisation vs PI",
    reproduces: "Figs. 2–6: the ultimate-gain experiment, the PI's and the MPC's unit-step responses and ISE",
    explanation: "Both joints step by 1 rad at t = 0 (eq. 3). The PI is tuned by Ziegler–Nichols on our discrete \
loop (1 ms sampling; the paper does not state its period): K_p = 0.45 K_u, T_i = T_u/1.2. The paper finds \
K_u = 2080 and 407.7, T_u = 0.2 s, and an overshoot above 40 % with torques at the joint-2 limit; it also \
reports that the MPC's joint-1 ISE is remarkably larger than the PI's while its settling is much shorter. \
The computed-torque PD (papers 3 and 5) uses the model's M and C. The MPC is the crate's mpc-linear \
re-linearised about the measured state at every sample (paper 5's successive linearisation, without the \
paper's control horizon and ΔU weighting). Torques are limited to eq. (5)'s ±225.4 and ±36.2 N·m in every run.",
    set: &[],
    variants: &[
        Variant { label: "PI (Ziegler–Nichols)", plant: "direct-drive", controller: "pi-zn", scenario: "multi-step", set: &[], seeds: &[] },
        Variant { label: "Computed torque (PD)", plant: "direct-drive", controller: "ctc-pd", scenario: "multi-step", set: &[], seeds: &[] },
        Variant { label: "MPC, re-linearised", plant: "direct-drive", controller: "mpc-linear", scenario: "multi-step",
            set: &[("controller.relinearize", "true")], seeds: &[] },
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
    ],
    paper_values: &[
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "ku_q1", value: 2080.0, text: "", source: "Fig. 2 and text",
            note: "ultimate gain of the P-only experiment" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "ku_q2", value: 407.7, text: "", source: "Fig. 2 and text",
            note: "the paper's joint-2 loop differs from ours: its K_u is far below what sampling alone allows (see control::pi_zn)" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "tu_q1", value: 0.2, text: "", source: "Fig. 2", note: "oscillation period" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "tu_q2", value: 0.2, text: "", source: "Fig. 2", note: "oscillation period" },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "overshoot_q1", value: 40.0, text: "> 40", source: "text after Fig. 3", note: PI_NOTE },
        PaperValue { variant: "PI (Ziegler–Nichols)", column: "overshoot_q2", value: 40.0, text: "> 40", source: "text after Fig. 3", note: PI_NOTE },
        PaperValue { variant: "MPC, re-linearised", column: "ise_q1", value: f64::NAN, text: "remarkably larger than the PI's", source: "text after Fig. 6",
            note: "the paper gives the ISE only as curves (Figs. 4, 6)" },
    ],
    charts: &[ChartKind::Phase],
    bars: &[],
};
