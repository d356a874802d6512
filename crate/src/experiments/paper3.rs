//! Paper 3: the SCARA's Cartesian line with and without the tip force.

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
    claims: &[],
};
