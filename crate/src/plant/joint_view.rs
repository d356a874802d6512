//! One joint of a multi-joint soft plant seen as a single soft joint (paper 4, section 5.1:
//! each of King Louie's joints is controlled as an independent Grub). The view is the whole
//! plant — its dynamics, gravity and coupling included — with the other joints' commanded
//! pressures held, and joint j's states and inputs named as the soft joint's (`theta`,
//! `theta_dot`, `P0`, `P1`; `P_D0`, `P_D1`), so the bench ([`crate::identify::Rig`]) and the
//! identified models ([`crate::control::soft_models`]) find them. The bench experiments on a
//! view therefore measure what the thesis's experiments on the arm measured: one joint driven
//! while the others hold their pressures.

use super::{angle, rate, sig, Joint, Plant, PlantInfo};
use crate::params::ConfigError;
use nalgebra::DMatrix;

/// Most inputs of a plant a view is taken of (the soft arm has 4).
const MAX_INPUTS: usize = 8;

pub struct JointView {
    plant: Box<dyn Plant>,
    joint: usize,
    info: PlantInfo,
    /// The plant's inputs of this joint's pair: the one that drives θ up, the other.
    pair: [usize; 2],
    /// The plant's whole command with the other joints' pressures held.
    held: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl JointView {
    /// Joint `joint` of `plant`, the other inputs held at `held` (the plant's full command).
    /// The joint's states must be listed as (angle, rate, P0, P1, …) in the plant's
    /// `joint_states`, and its pair of inputs must be the effort map's ±1 entries.
    pub fn new(plant: Box<dyn Plant>, joint: usize, held: &[f64]) -> Result<Self, ConfigError> {
        let src = plant.info();
        let field = "controller.independent_joints";
        let states = src
            .joint_states
            .get(joint)
            .filter(|s| s.len() >= 4)
            .ok_or_else(|| {
                ConfigError::new(
                    field,
                    format!(
                        "'{}' has no antagonistic joint {joint} (angle, rate, two pressures)",
                        src.id
                    ),
                )
            })?;
        let e = plant.effort_map();
        let col =
            |sign: f64| (0..e.nrows()).find(|&i| joint < e.ncols() && e[(i, joint)] * sign > 0.0);
        let (Some(up), Some(down)) = (col(1.0), col(-1.0)) else {
            return Err(ConfigError::new(
                field,
                format!(
                    "joint {joint} of '{}' is not driven by an antagonistic pair",
                    src.id
                ),
            ));
        };
        if held.len() != src.nu() || src.nu() > MAX_INPUTS {
            return Err(ConfigError::new(
                field,
                "the held command has the wrong length (or the plant more than 8 inputs)",
            ));
        }
        let mut info = src.clone();
        info.id = "soft-arm-joint";
        info.name = "One joint of the soft arm, the others held (paper 4, section 5.1)";
        for (k, s) in [
            angle("theta"),
            rate("theta_dot"),
            sig("P0", "psi"),
            sig("P1", "psi"),
        ]
        .into_iter()
        .enumerate()
        {
            info.states[states[k]] = s;
        }
        info.inputs = vec![sig("P_D0", "psi"), sig("P_D1", "psi")];
        info.outputs = vec![angle("theta")];
        info.output_states = vec![states[0]];
        info.joints = vec![Joint {
            pos: states[0],
            vel: states[1],
        }];
        info.joint_states = vec![states.clone()];
        info.torques = vec![src.torques.get(joint).cloned().unwrap_or(sig("tau", "N·m"))];
        info.time_scales = None;
        let (lo, hi) = plant.input_limits();
        let (lo, hi) = (vec![lo[up], lo[down]], vec![hi[up], hi[down]]);
        Ok(Self {
            joint,
            info,
            pair: [up, down],
            held: held.to_vec(),
            lo,
            hi,
            plant,
        })
    }

    /// The plant's input indices of this joint's pair.
    pub fn pair(&self) -> [usize; 2] {
        self.pair
    }

    /// The plant's whole command with this joint's pair from `u`, on the stack (the bench
    /// and the MPC's linearisation call the dynamics hundreds of thousands of times).
    fn full<T: Copy + From<f64>>(&self, u: &[T]) -> [T; MAX_INPUTS] {
        let mut f = [T::from(0.0); MAX_INPUTS];
        for (fi, &v) in f.iter_mut().zip(&self.held) {
            *fi = T::from(v);
        }
        f[self.pair[0]] = u[0];
        f[self.pair[1]] = u[1];
        f
    }
}

impl Plant for JointView {
    fn info(&self) -> &PlantInfo {
        &self.info
    }
    fn f(&self, x: &[f64], u: &[f64], d: &[f64], dx: &mut [f64]) {
        self.plant.f(x, &self.full(u)[..self.held.len()], d, dx)
    }
    fn f_jet(
        &self,
        x: &[crate::jet::Jet],
        u: &[crate::jet::Jet],
        d: &[crate::jet::Jet],
        dx: &mut [crate::jet::Jet],
    ) {
        self.plant.f_jet(x, &self.full(u)[..self.held.len()], d, dx)
    }
    fn torques(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let mut all = vec![0.0; self.plant.info().ntau()];
        self.plant
            .torques(x, &self.full(u)[..self.held.len()], &mut all);
        out[0] = all[self.joint];
    }
    fn torques_dual2(
        &self,
        x: &[num_dual::Dual2_64],
        u: &[num_dual::Dual2_64],
        out: &mut [num_dual::Dual2_64],
    ) {
        let mut all = vec![num_dual::Dual2_64::from(0.0); self.plant.info().ntau()];
        self.plant
            .torques_dual2(x, &self.full(u)[..self.held.len()], &mut all);
        out[0] = all[self.joint];
    }
    fn torques_jet2(
        &self,
        x: &[crate::jet2::Jet2],
        u: &[crate::jet2::Jet2],
        out: &mut [crate::jet2::Jet2],
    ) {
        let mut all = vec![crate::jet2::Jet2::constant(0.0); self.plant.info().ntau()];
        self.plant
            .torques_jet2(x, &self.full(u)[..self.held.len()], &mut all);
        out[0] = all[self.joint];
    }
    fn input_limits(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }
    fn operating_point(&self) -> (Vec<f64>, Vec<f64>) {
        let (x, u) = self.plant.operating_point();
        (x, vec![u[self.pair[0]], u[self.pair[1]]])
    }
    fn check_state(&self, x: &[f64]) -> Option<String> {
        self.plant.check_state(x)
    }
    fn effort_map(&self) -> DMatrix<f64> {
        DMatrix::from_column_slice(2, 1, &[1.0, -1.0])
    }
    fn params_json(&self) -> serde_json::Map<String, serde_json::Value> {
        // Everything the view's dynamics depend on (bench identifications are remembered by
        // these: control::soft_models::identify_joint_cached).
        let mut m = self.plant.params_json();
        m.insert("view_of_joint".into(), self.joint.into());
        m.insert("held_inputs".into(), self.held.clone().into());
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_view_is_the_arm_with_the_other_joint_held() {
        let arm = crate::plant::build("soft-arm", &[]).unwrap();
        let (x0, u0) = arm.operating_point();
        let mut x = x0.clone();
        x[0] = 0.2;
        x[3] = -0.4;
        x[6] = 14.0;
        let held = [11.0, 13.0, 9.0, 16.0];
        let v = JointView::new(crate::plant::build("soft-arm", &[]).unwrap(), 1, &held).unwrap();
        assert_eq!(v.pair(), [2, 3]);
        let (mut a, mut b) = (vec![0.0; 10], vec![0.0; 10]);
        v.f(&x, &[7.0, 18.0], &[0.0, 0.0], &mut a);
        arm.f(&x, &[11.0, 13.0, 7.0, 18.0], &[0.0, 0.0], &mut b);
        assert_eq!(a, b);
        let names: Vec<&str> = v.info().states.iter().map(|s| s.name).collect();
        assert_eq!(&names[..4], ["q0", "theta", "q0_dot", "theta_dot"]);
        assert_eq!(&names[6..8], ["P0", "P1"]);
        let (_, uv) = v.operating_point();
        assert_eq!(uv, vec![u0[2], u0[3]]);
        assert!(JointView::new(crate::plant::build("soft-arm", &[]).unwrap(), 2, &held).is_err());
        assert!(
            JointView::new(crate::plant::build("scara", &[]).unwrap(), 0, &[0.0, 0.0]).is_err()
        );
    }
}
