//! Paper 3: the SCARA's Cartesian line with and without the tip force.

use super::claims::{Claim, Expect, Ours, Tolerance};
use super::{ChartKind, Column, Experiment, PaperValue, Variant};

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Figs. 4–6: the tip follows the straight line with predictive computed torque, without a
/// tip force, with the 1 N force unknown to the controller's model, and with it known.
pub const LINE: Experiment = Experiment {
    id: "paper3-line",
    title: "SCARA: predictive computed torque on the straight tip line, with and without a 1 N tip force",
    paper: "Paper 3 — 2-DoF SCARA, computed torque with predictive PD gains",
    reproduces: "Figs. 4–6: tip path against the line, joint angles and errors, torques",
    explanation: "The tip moves from (0.438, 0.315) m to (0.168, 0.491) m along a straight line (rest to rest in \
2 s); the joint references come from the inverse kinematics of eq. (2). The controller is eq. (24) with the \
predictive gains of eq. (27) (h = 30 ms, ρ = 0.001 s² per joint: ω ≈ 20 rad/s, ζ ≈ 0.98; the paper gives no \
values). A 1 N force perpendicular to link 2 acts on the tip in the second and third runs; in the second the \
controller's model does not know it, so computed torque cannot cancel it and the light second link gives way, \
in the third the model includes it (J(θ)ᵀF in T). The paper reports no numbers, only that both cases track \
the line and that the force needs larger torques; the XY chart shows the paths.",
    set: &[],
    variants: &[
        Variant { label: "no tip force", plant: "scara", controller: "ctc-predictive", scenario: "line",
            set: &[("plant.tip_force", "0")], seeds: &[] },
        Variant { label: "1 N, unknown to the model", plant: "scara", controller: "ctc-predictive", scenario: "line",
            set: &[("true.tip_force", "1"), ("model.tip_force", "0")], seeds: &[] },
        Variant { label: "1 N, in the model", plant: "scara", controller: "ctc-predictive", scenario: "line",
            set: &[("plant.tip_force", "1")], seeds: &[] },
    ],
    columns: &[
        Column { key: "tip_max", label: "tip deviation max", value: "tip_max_error", unit: "mm", scale: 1000.0 },
        Column { key: "tip_rms", label: "tip deviation RMS", value: "tip_rms_error", unit: "mm", scale: 1000.0 },
        Column { key: "err_q1", label: "max error θ1", value: "max_error@theta1", unit: "deg", scale: DEG },
        Column { key: "err_q2", label: "max error θ2", value: "max_error@theta2", unit: "deg", scale: DEG },
        Column { key: "energy_tau1", label: "∫τ1² dt", value: "input_energy@tau1", unit: "N²·m²·s", scale: 1.0 },
        Column { key: "energy_tau2", label: "∫τ2² dt", value: "input_energy@tau2", unit: "N²·m²·s", scale: 1.0 },
    ],
    paper_values: &[
        PaperValue { variant: "1 N, unknown to the model", column: "energy_tau1", value: f64::NAN,
            text: "larger than without the force", source: "Fig. 6 and the discussion",
            note: "the paper: \"the required input torques are larger for the case of external force\"" },
    ],
    charts: &[ChartKind::Xy],
    bars: &[],
    tuning: &[],
    claims: LINE_CLAIMS,
};

const FREE: &str = "no tip force";
/// The paper's own force case: its MPC is designed on eq. (14), the model with the force.
const KNOWN: &str = "1 N, in the model";

/// What "tracked" means on Fig. 4: the paper prints no error, only the actual and desired
/// paths, which coincide at the figure's scale. A plot of the 322 mm line resolves about a
/// hundredth of it, so a deviation below 1 % of the line (3.2 mm) is what the figure shows.
const ON_THE_LINE: Tolerance = Tolerance {
    rel: 0.0,
    abs: 0.0,
    reason: "Fig. 4's actual and desired paths coincide at its scale; read as within 1 % of the 322 mm line",
};

/// None of the line's claims records a reason: each holds on our model, so a change that
/// breaks one shows as a defect.
const NONE: Option<super::claims::Reason> = None;

/// The conclusion's three statements about the line (§Results and Discussion, Figs. 4–6).
const LINE_CLAIMS: &[Claim] = &[
    Claim::prediction("paper3.fig4.tracks_free", "Fig. 4, §Results and Discussion",
        "\"the control of the robot for both cases was performed successfully\" (without the force: the tip's largest distance from the line)",
        Expect::Below(3.2), "< 3.2 mm", "mm", Ours::Value((FREE, "tip_max")), ON_THE_LINE, NONE),
    Claim::prediction("paper3.fig4.tracks_with_force", "Fig. 4, §Results and Discussion",
        "\"… for both cases was performed successfully\" (with the 1 N force, in the controller's model as in eq. (14))",
        Expect::Below(3.2), "< 3.2 mm", "mm", Ours::Value((KNOWN, "tip_max")), ON_THE_LINE, NONE),
    Claim::prediction("paper3.fig6.torque1_larger", "Fig. 6, §Results and Discussion",
        "\"The required input torques are larger for the case of external force as expected\" (joint 1, ∫τ1² dt with / without)",
        Expect::Above(1.0), "with / without > 1", "", Ours::Ratio((KNOWN, "energy_tau1"), (FREE, "energy_tau1")), Tolerance::EXACT, NONE),
    Claim::prediction("paper3.fig6.torque2_larger", "Fig. 6, §Results and Discussion",
        "\"The required input torques are larger for the case of external force\" (joint 2, ∫τ2² dt with / without)",
        Expect::Above(1.0), "with / without > 1", "", Ours::Ratio((KNOWN, "energy_tau2"), (FREE, "energy_tau2")), Tolerance::EXACT, NONE),
];
