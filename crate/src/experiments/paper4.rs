//! Paper 4 (thesis): the soft pneumatic joint's experiments.

use super::{Bars, ChartKind, Column, Experiment, PaperValue, Variant};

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
        Column { key: "rise", label: "avg. rise time", value: "rise_time", unit: "s", scale: 1.0 },
        Column { key: "settling", label: "avg. settling time", value: "settling_time", unit: "s", scale: 1.0 },
        Column { key: "overshoot", label: "avg. overshoot", value: "overshoot_pct", unit: "%", scale: 1.0 },
        Column { key: "ss_error", label: "avg. steady-state error", value: "steady_state_error", unit: "deg", scale: DEG },
        Column { key: "oscillations", label: "avg. oscillations", value: "oscillations", unit: "", scale: 1.0 },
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
    tuning: None,
};
