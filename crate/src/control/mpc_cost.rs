//! The linear MPC's stage cost, in one of two forms, as weighted cost rows z = C_z x over the
//! predicted states plus weighted inputs (what `mpc_linear::Design` condenses):
//!
//! - `tracking`: Σ q‖y_k − r_k‖² + r‖u_k − u_s(r_k)‖² + s‖u_k − u_{k−1}‖² with the LQR's
//!   DARE as terminal weight and the reference previewed over the horizon (every plant).
//! - `thesis`: paper 4's eq. (4.1) — Σ_{k=0..T} Q(θ_goal − θ_k + θ_int)² + R θ̇_k² +
//!   S (P_{0,k} − P_{T,0})² + S (P_{1,k} − P_{T,1})² — on every antagonistic joint: Q on the
//!   joint angle, R on its rate, S on each bladder pressure's distance from the target of
//!   eq. (4.3). θ_goal and P_S are held over the horizon ("constant over an entire MPC
//!   horizon", section 4.1) and there is no terminal weight beyond the last stage's. A model
//!   without pressure states (the 2-state impedance model, eq. 3.3, pressures as direct
//!   inputs) prices the commanded pressure P_D instead. The input rate is a constraint there
//!   (|ΔP_D| ≤ ΔP_max, eq. 4.2), not a cost.
//!
//! Also here: the pressure targets (4.3) and the thesis's gated integrator (4.4)–(4.6).

use crate::params::ConfigError;
use crate::plant::PlantInfo;
use nalgebra::DMatrix;

crate::choice! {
    /// The MPC's cost.
    pub enum CostKind {
        /// Output error, input deviation from the holding input, input rate, DARE terminal.
        Tracking = "tracking",
        /// Paper 4's eq. (4.1): angle error, joint rate, bladder pressures from the targets
        /// of eq. (4.3) (antagonistic pressure-driven joints only).
        Thesis = "thesis",
    }
}

/// What a cost row's target is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RowTarget {
    /// The (integrator-shifted) reference of output o.
    Output(usize),
    /// Zero (a joint rate).
    Zero,
    /// The pressure target of input j (eq. 4.3).
    Pressure(usize),
}

/// The stage cost as the condensed QP needs it.
#[derive(Clone, Debug)]
pub struct StageCost {
    pub kind: CostKind,
    /// Cost rows over the state (rows × nx); the first ny rows are the outputs (the output
    /// bounds read them too).
    pub cz: DMatrix<f64>,
    /// Each row's weight and target.
    pub wz: Vec<f64>,
    pub targets: Vec<RowTarget>,
    /// Per input: its weight and whether its target is the pressure target (thesis, a model
    /// without that pressure state) or the steady input holding the reference (tracking).
    pub wu: Vec<f64>,
    pub u_pressure: Vec<bool>,
    /// Weight on the input rate.
    pub rate: f64,
    /// Whether the DARE's terminal weight closes the horizon.
    pub terminal: bool,
    /// Per output: its two inputs (the one that drives θ positive first).
    pub pairs: Vec<(usize, usize)>,
}

impl StageCost {
    /// `q`, `r`, `s` are the MPC's weights; `effort` the plant's effort map (nu × ny).
    pub fn new(
        kind: CostKind,
        info: &PlantInfo,
        effort: &DMatrix<f64>,
        c: &DMatrix<f64>,
        (q, r, s): (f64, f64, f64),
    ) -> Result<Self, ConfigError> {
        let (nx, nu, ny) = (info.nx(), info.nu(), info.ny());
        if kind == CostKind::Tracking {
            return Ok(Self {
                kind,
                cz: c.clone(),
                wz: vec![q; ny],
                targets: (0..ny).map(RowTarget::Output).collect(),
                wu: vec![r; nu],
                u_pressure: vec![false; nu],
                rate: s,
                terminal: true,
                pairs: vec![],
            });
        }
        let refuse = |why: String| ConfigError::new("controller.cost", why);
        let pairs = antagonistic_pairs(info, effort).map_err(refuse)?;
        let mut rows: Vec<(usize, f64, RowTarget)> = Vec::new();
        for o in 0..ny {
            rows.push((info.output_states[o], q, RowTarget::Output(o)));
        }
        for j in &info.joints {
            rows.push((j.vel, r, RowTarget::Zero));
        }
        let mut wu = vec![0.0; nu];
        let mut u_pressure = vec![false; nu];
        for (j, input) in info.inputs.iter().enumerate() {
            match pressure_state(info, &input.name) {
                Some(i) => rows.push((i, s, RowTarget::Pressure(j))),
                None => {
                    wu[j] = s;
                    u_pressure[j] = true;
                }
            }
        }
        let mut cz = DMatrix::zeros(rows.len(), nx);
        for (k, &(i, _, _)) in rows.iter().enumerate() {
            cz[(k, i)] = 1.0;
        }
        Ok(Self {
            kind,
            cz,
            wz: rows.iter().map(|r| r.1).collect(),
            targets: rows.iter().map(|r| r.2).collect(),
            wu,
            u_pressure,
            rate: 0.0,
            terminal: false,
            pairs,
        })
    }

    /// Eq. (4.3)'s targets for every input at the goals `goal` (one per output).
    pub fn pressure_targets(&self, goal: &[f64], p_s: f64, m: f64, out: &mut [f64]) {
        for (o, &(pos, neg)) in self.pairs.iter().enumerate() {
            let [a, b] = pressure_targets(goal[o], p_s, m);
            out[pos] = a;
            out[neg] = b;
        }
    }
}

/// The state holding input `P_D…`'s bladder pressure: the state named like the input without
/// its `_D` (P_D0 → P0, P_D1a → P1a), if the model has it.
pub fn pressure_state(info: &PlantInfo, input: &str) -> Option<usize> {
    let name = input.replacen("_D", "", 1);
    (name != input)
        .then(|| info.states.iter().position(|s| s.name == name))
        .flatten()
}

/// Each output's two inputs, the one that drives it positive first, from the effort map: an
/// antagonistic joint has exactly one positive and one negative entry in its column.
fn antagonistic_pairs(
    info: &PlantInfo,
    effort: &DMatrix<f64>,
) -> Result<Vec<(usize, usize)>, String> {
    let (nu, ny) = (info.nu(), info.ny());
    let mut pairs = Vec::with_capacity(ny);
    for o in 0..ny {
        let col = |sign: f64| -> Vec<usize> {
            (0..nu)
                .filter(|&j| effort.get((j, o)).copied().unwrap_or(0.0) * sign > 0.0)
                .collect()
        };
        match (col(1.0).as_slice(), col(-1.0).as_slice()) {
            ([p], [n]) => pairs.push((*p, *n)),
            _ => {
                return Err(format!(
                    "'thesis' (paper 4, eq. 4.1) needs antagonistic pressure pairs, one per joint; \
                     {} has none for output '{}'",
                    info.id, info.outputs[o].name
                ))
            }
        }
    }
    Ok(pairs)
}

/// Eq. (4.3): P_T = M|θ_goal| + P_S for the bladder that drives the joint towards the goal,
/// P_S for the other; returned as [positive-driving, negative-driving]. The thesis writes
/// P_{T,1} = P_T for θ_goal ≥ 0, in its own numbering; ours is fixed by which bladder drives θ
/// positive (eq. 3.14: τ = β0 P0 − β1 P1 − …, so P0), and "the bladder on the inside of the
/// bend must be at a lower pressure" decides.
pub fn pressure_targets(goal: f64, p_s: f64, m: f64) -> [f64; 2] {
    let p_t = m * goal.abs() + p_s;
    if goal >= 0.0 {
        [p_t, p_s]
    } else {
        [p_s, p_t]
    }
}

/// The thesis's integrator (4.4)–(4.6): θ_int[k+1] = θ_int[k] + K_i E[k] e^{−K_es |Ė[k]|},
/// E = θ_goal − θ, with Ė[k] = E[k] / (t[k] − t[k−1]) exactly as eq. (4.5) prints it — the
/// error over the step, not its change: the gate opens as the error closes ("to allow for
/// integrator build up as θ approached θ_goal"), so a large error (a fresh step) does not
/// wind it up. Here K_i = k_i Δt with `k_i` in 1/s, so the build-up rate does not depend on
/// the control rate; K_es = 0 leaves the plain integrator.
pub fn integrator_increment(e: f64, dt: f64, ki: f64, kes: f64) -> f64 {
    let e_dot = e / dt;
    // libm's exp, not the platform's: the wasm build must take the same steps (crate::math).
    ki * dt * e * crate::math::exp(-kes * e_dot.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_raise_the_bladder_that_drives_towards_the_goal() {
        assert_eq!(pressure_targets(0.5, 10.0, 12.0), [16.0, 10.0]);
        assert_eq!(pressure_targets(-0.5, 10.0, 12.0), [10.0, 16.0]);
        assert_eq!(pressure_targets(0.0, 10.0, 12.0), [10.0, 10.0]);
    }

    #[test]
    fn the_gate_closes_on_a_large_error() {
        let dt = 1.0 / 300.0;
        // Near the goal (0.1°) the gate is almost open; 10° away it is shut.
        let near = integrator_increment(0.1f64.to_radians(), dt, 2.0, 0.2);
        let far = integrator_increment(10f64.to_radians(), dt, 2.0, 0.2);
        assert!(
            (near / (2.0 * dt * 0.1f64.to_radians()) - 0.9).abs() < 0.02,
            "{near}"
        );
        assert!(far.abs() < 1e-2 * near.abs(), "{far} vs {near}");
        assert_eq!(integrator_increment(0.3, dt, 2.0, 0.0), 2.0 * dt * 0.3);
    }
}
