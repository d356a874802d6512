//! Building the controller: the model it works on (the plant's own Jacobian or one of paper
//! 4's identified models, the learned network trained first), the design, the solver.

use super::*;
use crate::control::mpc_cost::StageCost;
use crate::control::soft_models::{self, Disturbance, ModelKind, SoftModel};
use crate::control::{ControlContext, Controller};
use crate::identify::learned::{self, Dataset, EpochLoss, LearnedModel, TrainSettings, Trainer};
use crate::params::{ConfigError, Params};
use crate::plant::{output_matrix, Plant};
use crate::reference::RefSample;
use nalgebra::DVector;

/// Section 3.4's network for the joint `bench`, trained to the end as `p` says.
pub fn learned_model(
    bench: &dyn Plant,
    p: &MpcLinearParams,
) -> Result<(LearnedModel, Vec<EpochLoss>), ConfigError> {
    let (data, s) = learning_setup(bench, p)?;
    learned::train(&data, s).map_err(|e| ConfigError::new("controller.nn_data", e))
}

/// A trainer for section 3.4's network on `bench`'s data, for callers that step it themselves
/// (the CLI's `train`, the page's worker).
pub fn learned_trainer(bench: &dyn Plant, p: &MpcLinearParams) -> Result<Trainer, ConfigError> {
    let (data, s) = learning_setup(bench, p)?;
    Trainer::new(&data, s).map_err(|e| ConfigError::new("controller.nn_data", e))
}

/// The bench data and training settings `p` asks for.
fn learning_setup(
    bench: &dyn Plant,
    p: &MpcLinearParams,
) -> Result<(Dataset, TrainSettings), ConfigError> {
    let data = soft_models::learning_data(bench, p.nn_data, p.id_noise, p.id_seed)?;
    let s = TrainSettings {
        hidden: p.nn_hidden,
        layers: p.nn_layers,
        max_epochs: p.nn_epochs,
        seed: p.id_seed,
        ..TrainSettings::default()
    };
    Ok((data, s))
}

pub fn build(
    mut ctx: ControlContext,
    o: &[(String, String)],
) -> Result<Box<dyn Controller>, ConfigError> {
    let p = MpcLinearParams::from_overrides("controller", o)?;
    if p.independent_joints {
        return crate::control::mpc_joints::build(ctx, o);
    }
    let plant_info = &ctx.model.info().clone();
    if ctx.learned.is_some() && p.model != ModelKind::Learned {
        return Err(ConfigError::new(
            "controller.model",
            "learned weights were given: set controller.model=learned to use them",
        ));
    }

    // Paper 4's identified models: the bench experiments run on the controller's copy of the
    // plant, and the MPC works on the model's own states of the measurement.
    let (model, state_map, identified, joint_copy): (Box<dyn Plant>, _, _, _) = if p.model
        == ModelKind::Plant
    {
        let factors = [
            ("controller.model_inertia", p.model_inertia),
            ("controller.model_k_d", p.model_k_d),
            ("controller.model_k_s", p.model_k_s),
        ];
        if let Some((k, _)) = factors.iter().find(|(_, v)| *v != 1.0) {
            return Err(ConfigError::new(
                *k,
                "disturbs an identified model; set controller.model to impedance2, impedance4, torque or learned",
            ));
        }
        (ctx.model, None, None, None)
    } else {
        let (lo, hi) = ctx.model.input_limits();
        let mut id = soft_models::identify_joint_cached(
            ctx.model.as_ref(),
            p.map_grid,
            p.id_noise,
            p.id_seed,
        )?;
        if p.model == ModelKind::Learned {
            id.learned = Some(match ctx.learned.take() {
                Some(net) => net,
                None => learned_model(ctx.model.as_ref(), &p)?.0,
            });
        }
        let dist = Disturbance {
            inertia: p.model_inertia,
            k_d: p.model_k_d,
            k_s: p.model_k_s,
        };
        let sm = SoftModel::new(p.model, id, lo, hi, dist)?;
        let map = soft_models::state_map(sm.info(), ctx.model.info())?;
        let json = sm.to_json();
        (Box::new(sm), Some(map), Some(json), Some(ctx.model))
    };
    let info = model.info();
    let (nu, ny, n) = (info.nu(), info.ny(), p.horizon);
    let slew = crate::control::per_item("controller.slew_max", &p.slew_max, nu, "input")?;
    let y_max = crate::control::per_item("controller.y_max", &p.y_max, ny, "output")?;
    if p.control_horizon > n {
        return Err(ConfigError::new(
            "controller.control_horizon",
            format!("N_u = {} exceeds the horizon N = {n}", p.control_horizon),
        ));
    }
    let nc = if p.control_horizon == 0 {
        n
    } else {
        p.control_horizon
    };
    let layout = Layout::new(n, nc, nu, ny, &slew, &y_max);
    let cost = StageCost::new(
        p.cost,
        info,
        &model.effort_map(),
        &output_matrix(info),
        (p.q, p.r, p.s),
    )?;
    let (x_op, u_op) = model.operating_point();
    let d = Design::new(
        model.as_ref(),
        &p,
        &layout,
        &cost,
        ctx.period,
        &x_op,
        &u_op,
        None,
    )
    .map_err(|e| ConfigError::new("controller", e))?;
    let solver = MpcLinear::backend(&p, &d)
        .map_err(|e| ConfigError::new("controller", format!("QP setup failed: {e}")))?;
    let (lo, hi) = model.input_limits();
    let (lo, hi) = (lo.to_vec(), hi.to_vec());
    Ok(Box::new(MpcLinear {
        n,
        nu,
        ny,
        lo,
        hi,
        slew,
        period_s: ctx.period,
        solver,
        y_max,
        u_prev: DVector::from_vec(u_op),
        warm: None,
        r: RefSample::new(ny),
        last: None,
        integ: DVector::zeros(ny),
        held: false,
        clamped: 0.0,
        op: d.clone(),
        d,
        psum: match cost.pairs.first() {
            Some(&(a, b)) => {
                let pi = plant_info;
                let st = |j: usize| crate::control::mpc_cost::pressure_state(pi, pi.inputs[j].name);
                st(a).zip(st(b))
            }
            None => None,
        },
        psum_err: 0.0,
        p_s_now: p.p_s,
        joint_copy,
        k_joint: 0.0,
        cost,
        pt: vec![0.0; nu],
        xm: vec![0.0; model.info().nx()],
        model,
        state_map,
        identified,
        p,
    }))
}
