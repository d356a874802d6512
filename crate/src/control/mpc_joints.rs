//! Paper 4, section 5.1: King Louie's joints each under its own single-joint MPC — "each
//! joint was considered independent of the rest" — against an arm whose joints are coupled
//! by inertia and gravity (`mpc-linear` with `controller.independent_joints=true`).
//!
//! Joint j's MPC is the ordinary `mpc-linear` on a [`JointView`] of the controller's model of
//! the arm (the other joints' pressures held at the operating point), so each identified model
//! (`controller.model`) is identified on that joint's own bench experiments, as the thesis
//! identified each shoulder joint on the arm; every joint shares the weights and limits set
//! by the overrides. Each MPC sees only its joint's states and angle reference and commands
//! only its pair of bladders.

use super::{mpc_linear, ControlContext, Controller, Measurement, SolveStats};
use crate::params::ConfigError;
use crate::plant::joint_view::JointView;
use crate::reference::{RefSample, Reference};
use std::cell::RefCell;

struct JointMpc {
    mpc: Box<dyn Controller>,
    /// The arm's inputs this joint commands.
    pair: [usize; 2],
    /// The arm's output (and reference) of this joint.
    output: usize,
    /// The arm's whole reference sample, reused (the MPC samples its horizon every step).
    scratch: RefCell<RefSample>,
}

pub struct IndependentJoints {
    joints: Vec<JointMpc>,
}

/// One output of a reference, as a single-output reference.
struct OneOutput<'a> {
    r: &'a dyn Reference,
    k: usize,
    all: &'a RefCell<RefSample>,
}

impl Reference for OneOutput<'_> {
    fn ny(&self) -> usize {
        1
    }
    fn sample(&self, t: f64, out: &mut RefSample) {
        let mut all = self.all.borrow_mut();
        self.r.sample(t, &mut all);
        out.y[0] = all.y[self.k];
        out.dy[0] = all.dy[self.k];
        out.ddy[0] = all.ddy[self.k];
    }
}

/// The arm's measurement with one joint's angle as its only output.
fn with_output<'a>(m: &Measurement<'a>, y: &'a [f64]) -> Measurement<'a> {
    Measurement { t: m.t, x: m.x, y }
}

/// The per-joint MPCs for `ctx`'s plant; `o` are mpc-linear's overrides.
pub fn build(
    ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    if ctx.learned.is_some() {
        return Err(ConfigError::new(
            "learned",
            "one network per joint is trained when the joints are independent; given weights fit a single joint",
        ));
    }
    let info = ctx.model.info().clone();
    let (_, u_op) = ctx.model.operating_point();
    // The joints' MPCs are plain single-joint MPCs.
    let sub: Vec<(String, String)> = o
        .iter()
        .filter(|(k, _)| k != "independent_joints")
        .cloned()
        .collect();
    let mut joints = Vec::new();
    for (j, joint) in info.joints.iter().enumerate() {
        let view = JointView::new(ctx.another_model()?, j, &u_op)?;
        let pair = view.pair();
        let output = info
            .output_states
            .iter()
            .position(|&s| s == joint.pos)
            .ok_or_else(|| {
                ConfigError::new(
                    "controller.independent_joints",
                    format!("joint {j}'s angle is not an output of '{}'", info.id),
                )
            })?;
        let c = ControlContext {
            model: Box::new(view),
            period: ctx.period,
            dt: ctx.dt,
            model_overrides: ctx.model_overrides.clone(),
            learned: None,
        };
        let mpc = mpc_linear::build(c, &sub).map_err(|mut e| {
            e.message = format!("joint {j}: {}", e.message);
            e
        })?;
        joints.push(JointMpc {
            mpc,
            pair,
            output,
            scratch: RefCell::new(RefSample::new(info.ny())),
        });
    }
    Ok(Box::new(IndependentJoints { joints }))
}

impl Controller for IndependentJoints {
    fn reset(&mut self, x0: &[f64], u0: &[f64]) {
        for j in &mut self.joints {
            j.mpc.reset(x0, &[u0[j.pair[0]], u0[j.pair[1]]]);
        }
    }

    fn prepare(&mut self, m: &Measurement, r: &dyn Reference) {
        for j in &mut self.joints {
            let y = [m.y[j.output]];
            j.mpc.prepare(
                &with_output(m, &y),
                &OneOutput {
                    r,
                    k: j.output,
                    all: &j.scratch,
                },
            );
        }
    }

    fn compute(&mut self, m: &Measurement, r: &dyn Reference, u: &mut [f64]) -> SolveStats {
        let mut total = SolveStats::default();
        for j in &mut self.joints {
            let y = [m.y[j.output]];
            let mut uj = [u[j.pair[0]], u[j.pair[1]]];
            let s = j.mpc.compute(
                &with_output(m, &y),
                &OneOutput {
                    r,
                    k: j.output,
                    all: &j.scratch,
                },
                &mut uj,
            );
            u[j.pair[0]] = uj[0];
            u[j.pair[1]] = uj[1];
            total.iterations += s.iterations;
            total.unsolved |= s.unsolved;
            total.work += s.charged();
        }
        total
    }

    fn info_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        m.insert(
            "independent_joints".into(),
            serde_json::Value::Array(
                self.joints
                    .iter()
                    .map(|j| serde_json::Value::Object(j.mpc.info_json()))
                    .collect(),
            ),
        );
        m
    }
}
