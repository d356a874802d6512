//! The controller registry: each id's name, parameters, the plants it can drive and its
//! builder. Adding a controller is one file plus one entry here.

use super::*;
use crate::params::{ConfigError, ParamSpec, Params};
use crate::plant::PlantInfo;

/// A registry entry: one per controller id.
pub struct ControllerEntry {
    pub id: &'static str,
    pub name: &'static str,
    pub specs: fn() -> Vec<ParamSpec>,
    /// `Err(reason)` if this controller cannot drive that plant.
    pub supports: fn(&PlantInfo) -> Result<(), String>,
    pub build: fn(ControlContext, &[(String, String)]) -> Result<Box<dyn Controller>, ConfigError>,
}

fn any_plant(_: &PlantInfo) -> Result<(), String> {
    Ok(())
}

/// Plants whose inputs are one torque per joint, with joint rates as states.
fn fully_actuated(info: &PlantInfo) -> Result<(), String> {
    if info.nu() == info.joints.len() && info.inputs.iter().all(|s| s.unit == "N·m") {
        Ok(())
    } else {
        Err(format!(
            "needs one torque input per joint; '{}' has inputs {:?}",
            info.id,
            info.inputs.iter().map(|s| s.name).collect::<Vec<_>>()
        ))
    }
}

/// Every controller, in the order the page and the CLI list them.
pub const CONTROLLERS: &[ControllerEntry] = &[
    ControllerEntry {
        id: "pid",
        name: "PID per joint (anti-windup, filtered D)",
        specs: pid::PidParams::specs,
        supports: any_plant,
        build: pid::build,
    },
    ControllerEntry {
        id: "pi-zn",
        name: "PI tuned by Ziegler–Nichols (paper 5)",
        specs: pi_zn::PiZnParams::specs,
        supports: pi_zn::supports,
        build: pi_zn::build,
    },
    ControllerEntry {
        id: "ctc-pd",
        name: "Computed torque, fixed PD gains K_p, K_d",
        specs: ctc_pd::CtcParams::specs,
        supports: fully_actuated,
        build: ctc_pd::build,
    },
    ControllerEntry {
        id: "ctc-predictive",
        name: "Computed torque, predictive PD gains from (h, ρ) or (ζ, ω) (paper 3)",
        specs: ctc_predictive::CtcPredictiveParams::specs,
        supports: fully_actuated,
        build: ctc_predictive::build,
    },
    ControllerEntry {
        id: "lqr",
        name: "LQR about the operating point",
        specs: lqr::LqrParams::specs,
        supports: any_plant,
        build: lqr::build,
    },
    ControllerEntry {
        id: "hinf-smc",
        name: "Hybrid H∞ / sliding-mode control (paper 2)",
        specs: hinf_smc::HinfSmcParams::specs,
        supports: any_plant,
        build: hinf_smc::build,
    },
    ControllerEntry {
        id: "h2",
        name: "H2 state feedback with paper 2's weighting W_s",
        specs: h2::H2Params::specs,
        supports: any_plant,
        build: h2::build,
    },
    ControllerEntry {
        id: "mpc-linear",
        name: "Linear MPC (condensed QP, constraints)",
        specs: mpc_linear::MpcLinearParams::specs,
        supports: any_plant,
        build: mpc_linear::build,
    },
    ControllerEntry {
        id: "ilqg-mpc",
        name: "Nonlinear MPC by iLQG / box-DDP (paper 1; Table 1 strategies)",
        specs: ilqg_mpc::IlqgMpcParams::specs,
        supports: any_plant,
        build: ilqg_mpc::build,
    },
    ControllerEntry {
        id: "two-stage-mpc",
        name: "Two-stage iLQG MPC by singular perturbation (paper 1)",
        specs: two_stage_mpc::specs,
        supports: two_stage_mpc::supports,
        build: two_stage_mpc::build,
    },
    ControllerEntry {
        id: "nmpc-sl",
        name: "NMPC by successive linearisation, ΔU form (paper 5)",
        specs: nmpc_sl::NmpcSlParams::specs,
        supports: any_plant,
        build: nmpc_sl::build,
    },
];

pub fn entry(id: &str) -> Result<&'static ControllerEntry, ConfigError> {
    CONTROLLERS.iter().find(|e| e.id == id).ok_or_else(|| {
        let ids: Vec<_> = CONTROLLERS.iter().map(|e| e.id).collect();
        ConfigError::new(
            "controller",
            format!("unknown controller '{id}' (known: {})", ids.join(", ")),
        )
    })
}

/// Build a controller for a plant, checking that it supports the plant.
pub fn build(
    id: &str,
    ctx: ControlContext,
    overrides: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let e = entry(id)?;
    (e.supports)(ctx.model.info()).map_err(|m| {
        ConfigError::new("controller", format!("'{id}' cannot drive this plant: {m}"))
    })?;
    (e.build)(ctx, overrides)
}
