//! A plant's model as an optimal control problem for [`crate::solve::ilqg`] (paper 1,
//! eqs. (1)–(2), (7), (11)–(13)).
//!
//! Dynamics: x_{i+1} = f_Δt(x_i, u_i), the controller's model integrated by `substeps` RK4
//! steps over its model step Δt (not the control period), disturbance-free. Its Jacobians are
//! exact: every RK4 stage runs in multi-direction dual numbers ([`crate::jet`]), all the states'
//! and inputs' directions in one pass.
//!
//! The same type serves paper 1's fast subsystem (eq. (11)): with a [`FastSpec`] the decision
//! variables are only the fast states and the fast inputs' deviations v from a base input
//! sequence, the slow states are frozen at given values (ṡ = 0, eq. (11a)) and the other
//! inputs held at the base. We integrate z = ζ + ẑ* itself rather than the deviation ζ:
//! with ẑ* held piecewise constant (eq. (6)) ζ would jump at every coarse boundary while z
//! is continuous, and eq. (11b) depends on ζ only through ζ + θ̃*, so the two are the same
//! dynamics.
//!
//! Cost per stage (all terms optional, one struct for both of the controller's cost kinds):
//!   l = Σ_o w_y,o (y_o − r_o)² + w_rate Σ_j (θ̇_j − ṙ_j)² + Σ_r w_u,r (u_r − ū_r)²
//!       + w_τ Σ_i τ_i(x, u)² + w_p Σ_s smin(c (P_s − P0), 0)²,
//! where u are the decision inputs (the fast deviations v in the fast subsystem, eq. (7)),
//! τ the plant's actuator torques ([`crate::plant::PlantInfo::torques`]), smin eq. (13) with
//! smoothness γ, and c the factor from MPa to the cost's pressure unit. The terminal cost
//! keeps the state terms (eq. (12b)), times a factor (1 in paper 1; larger for unstable plants,
//! where a short horizon's end must be held near the reference). Gradients and Hessians are exact: the quadratic and
//! smin terms analytically, the torque term by one pass of second-order duals
//! ([`crate::jet2`]) over the variables the torques depend on (found once from the model), or
//! — for more than [`JET2_DIRS`] of them — by directional second-order duals along each and
//! their pairwise sums.

use crate::jet::{Jet, JET_DIRS};
use crate::jet2::{Jet2, JET2_DIRS};
use crate::plant::Plant;
use crate::reference::RefSample;
use crate::solve::ilqg::{CostDerivs, Problem};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual2_64;

/// Weights of the stage cost (see the module docs).
#[derive(Clone, Debug)]
pub struct OcpCost {
    pub w_y: Vec<f64>,
    pub w_rate: f64,
    /// Per decision input, and the value it is pulled towards.
    pub w_u: Vec<f64>,
    pub u_ref: Vec<f64>,
    pub w_tau: f64,
    pub w_p: f64,
    /// Pressure states the floor applies to, P0 (MPa), γ and the unit factor c.
    pub pressure_states: Vec<usize>,
    pub p0: f64,
    pub gamma: f64,
    pub p_scale: f64,
    /// Factor on the terminal cost's state terms (1: eq. (12b), the stage's weights).
    pub terminal: f64,
}

/// smin(a, 0) of eq. (13) and its first two derivatives in a.
pub fn smin0(a: f64, gamma: f64) -> (f64, f64, f64) {
    let r = (a * a + gamma * gamma).sqrt();
    (
        -(r - a) / 2.0,
        -(a / r - 1.0) / 2.0,
        -(gamma * gamma / (r * r * r)) / 2.0,
    )
}

/// Eq. (11a): a frozen (slow) state has zero derivative, in every RK4 stage.
#[inline]
fn freeze<T: Copy>(k: &mut [T], frozen: &[bool], zero: T) {
    for (v, &f) in k.iter_mut().zip(frozen) {
        if f {
            *v = zero;
        }
    }
}

fn umap_bounds(b: &[f64], umap: &[usize]) -> Vec<f64> {
    umap.iter().map(|&r| b[r]).collect()
}

/// Paper 1's fast subsystem: which variables are free, and what the rest is held at.
#[derive(Clone, Debug)]
pub struct FastSpec {
    /// Fast states (the decision states) and fast inputs, as indices into the full vectors.
    pub states: Vec<usize>,
    pub inputs: Vec<usize>,
    /// Slow states (derivative set to zero).
    pub slow: Vec<usize>,
    /// Per stage: the full state whose slow entries are frozen, and the base input.
    pub frozen: Vec<Vec<f64>>,
    pub base_u: Vec<Vec<f64>>,
}

pub struct PlantOcp {
    pub model: Box<dyn Plant>,
    pub dt: f64,
    pub substeps: usize,
    n: usize,
    pub cost: OcpCost,
    /// Reference at each of the N stages.
    pub refs: Vec<RefSample>,
    /// Stage 0's reference, kept while [`Self::running_cost`] borrows the slot.
    ref0: RefSample,
    fast: Option<FastSpec>,
    /// Bounds of the decision inputs: the same at every stage, or (fast subsystem) per stage,
    /// the full bounds less the base input.
    full_lo: Vec<f64>,
    full_hi: Vec<f64>,
    lo: Vec<Vec<f64>>,
    hi: Vec<Vec<f64>>,
    /// Decision state / input → full index.
    xmap: Vec<usize>,
    umap: Vec<usize>,
    outputs: Vec<usize>,
    vels: Vec<usize>,
    /// Decision variables (states then inputs) the torques depend on, and the pairs of them
    /// that share a torque.
    tau_vars: Vec<usize>,
    tau_pairs: Vec<(usize, usize)>,
    // Buffers.
    xf: Vec<f64>,
    uf: Vec<f64>,
    zero_d: Vec<f64>,
    rk: [Vec<f64>; 5],
    xj: Vec<Jet>,
    uj: Vec<Jet>,
    dj: Vec<Jet>,
    rkj: [Vec<Jet>; 5],
    x2: Vec<Dual2_64>,
    u2: Vec<Dual2_64>,
    tau2: Vec<Dual2_64>,
    xj2: Vec<Jet2>,
    uj2: Vec<Jet2>,
    tauj2: Vec<Jet2>,
    tau: Vec<f64>,
    tau_g: Vec<Vec<f64>>,
    hess: Vec<f64>,
    diag: Vec<f64>,
    /// States held still (the slow ones of a fast subsystem).
    frozen: Vec<bool>,
}

impl PlantOcp {
    /// `n` states (N); `lo`, `hi` bound the full inputs (for a fast subsystem the deviations
    /// are bounded so that base + deviation stays within them).
    pub fn new(
        model: Box<dyn Plant>,
        dt: f64,
        substeps: usize,
        n: usize,
        cost: OcpCost,
        fast: Option<FastSpec>,
        lo: Vec<f64>,
        hi: Vec<f64>,
    ) -> Self {
        let info = model.info().clone();
        let (nx, nu, ny, nt) = (info.nx(), info.nu(), info.ny(), info.ntau());
        let (xmap, umap) = match &fast {
            Some(f) => (f.states.clone(), f.inputs.clone()),
            None => ((0..nx).collect(), (0..nu).collect()),
        };
        let mut me = Self {
            dt,
            substeps: substeps.max(1),
            n,
            cost,
            refs: vec![RefSample::new(ny); n],
            ref0: RefSample::new(ny),
            lo: vec![umap_bounds(&lo, &umap)],
            hi: vec![umap_bounds(&hi, &umap)],
            full_lo: lo,
            full_hi: hi,
            fast: None,
            outputs: info.output_states.clone(),
            vels: info.joints.iter().map(|j| j.vel).collect(),
            tau_vars: vec![],
            tau_pairs: vec![],
            xf: vec![0.0; nx],
            uf: vec![0.0; nu],
            zero_d: vec![0.0; info.nd()],
            rk: std::array::from_fn(|_| vec![0.0; nx]),
            xj: vec![Jet::constant(0.0); nx],
            uj: vec![Jet::constant(0.0); nu],
            dj: vec![Jet::constant(0.0); info.nd()],
            rkj: std::array::from_fn(|_| vec![Jet::constant(0.0); nx]),
            x2: vec![Dual2_64::from(0.0); nx],
            u2: vec![Dual2_64::from(0.0); nu],
            tau2: vec![Dual2_64::from(0.0); nt],
            xj2: vec![Jet2::constant(0.0); nx],
            uj2: vec![Jet2::constant(0.0); nu],
            tauj2: vec![Jet2::constant(0.0); nt],
            tau: vec![0.0; nt],
            tau_g: vec![vec![0.0; xmap.len() + umap.len()]; nt],
            hess: vec![],
            diag: vec![],
            frozen: vec![false; nx],
            xmap,
            umap,
            model,
        };
        me.find_torque_dependencies();
        if let Some(f) = fast {
            me.set_fast(f);
        }
        me
    }

    /// Replace the frozen trajectory and base inputs of the fast subsystem (every control
    /// period, from the coarse plan).
    pub fn set_fast(&mut self, f: FastSpec) {
        self.lo = f
            .base_u
            .iter()
            .map(|b| f.inputs.iter().map(|&r| self.full_lo[r] - b[r]).collect())
            .collect();
        self.hi = f
            .base_u
            .iter()
            .map(|b| f.inputs.iter().map(|&r| self.full_hi[r] - b[r]).collect())
            .collect();
        for (i, m) in self.frozen.iter_mut().enumerate() {
            *m = f.slow.contains(&i);
        }
        self.fast = Some(f);
    }

    pub fn fast(&self) -> Option<&FastSpec> {
        self.fast.as_ref()
    }

    /// Re-freeze the fast subsystem on a new coarse plan, in place (every control period):
    /// fine stage j takes the coarse state and input `hold[j]` (eq. (6)).
    pub fn refreeze(&mut self, hold: &[usize], xs: &[DVector<f64>], us: &[DVector<f64>]) {
        let Some(f) = self.fast.as_mut() else { return };
        for (j, &k) in hold.iter().enumerate() {
            f.frozen[j].copy_from_slice(xs[k.min(xs.len() - 1)].as_slice());
            let b = us[k.min(us.len() - 1)].as_slice();
            f.base_u[j].copy_from_slice(b);
            for (c, &r) in f.inputs.iter().enumerate() {
                self.lo[j][c] = self.full_lo[r] - b[r];
                self.hi[j][c] = self.full_hi[r] - b[r];
            }
        }
    }

    fn nvar(&self) -> usize {
        self.xmap.len() + self.umap.len()
    }

    /// Which decision variables the torques depend on: probed at two generic points near
    /// the operating point (a zero slope at both is taken as structural).
    fn find_torque_dependencies(&mut self) {
        if self.cost.w_tau == 0.0 || self.tau.is_empty() {
            return;
        }
        let (x0, u0) = self.model.operating_point();
        let nv = self.nvar();
        let mut deps = vec![vec![false; nv]; self.tau.len()];
        for (k, shift) in [0.137, -0.291].into_iter().enumerate() {
            let x: Vec<f64> = x0
                .iter()
                .enumerate()
                .map(|(i, v)| v + shift * (1.0 + 0.1 * (i + k) as f64))
                .collect();
            let u: Vec<f64> = u0
                .iter()
                .enumerate()
                .map(|(i, v)| v + shift * (0.5 + 0.2 * i as f64))
                .collect();
            for j in 0..nv {
                self.seed2(&x, &u, &[(j, 1.0)]);
                self.model.torques_dual2(&self.x2, &self.u2, &mut self.tau2);
                for (i, t) in self.tau2.iter().enumerate() {
                    if t.v1 != 0.0 || t.v2 != 0.0 {
                        deps[i][j] = true;
                    }
                }
            }
        }
        self.tau_vars = (0..nv).filter(|&j| deps.iter().any(|d| d[j])).collect();
        self.tau_pairs.clear();
        for (a, &j) in self.tau_vars.iter().enumerate() {
            for &k in &self.tau_vars[a + 1..] {
                if deps.iter().any(|d| d[j] && d[k]) {
                    self.tau_pairs.push((j, k));
                }
            }
        }
    }

    /// Full state and input at stage i from the decision variables.
    fn embed(&mut self, i: usize, z: &[f64], v: &[f64]) {
        match &self.fast {
            Some(f) => {
                self.xf
                    .copy_from_slice(&f.frozen[i.min(f.frozen.len() - 1)]);
                self.uf
                    .copy_from_slice(&f.base_u[i.min(f.base_u.len() - 1)]);
                for (k, &s) in f.states.iter().enumerate() {
                    self.xf[s] = z[k];
                }
                // The terminal stage has no decision input.
                for (&r, &vk) in f.inputs.iter().zip(v) {
                    self.uf[r] += vk;
                }
            }
            None => {
                self.xf.copy_from_slice(z);
                if !v.is_empty() {
                    self.uf.copy_from_slice(v);
                }
            }
        }
    }

    /// Second-order duals at the full (x, u) with direction `dir` over decision variables.
    fn seed2(&mut self, x: &[f64], u: &[f64], dir: &[(usize, f64)]) {
        for (d, &v) in self.x2.iter_mut().zip(x) {
            *d = Dual2_64::from(v);
        }
        for (d, &v) in self.u2.iter_mut().zip(u) {
            *d = Dual2_64::from(v);
        }
        let nxr = self.xmap.len();
        for &(j, w) in dir {
            if j < nxr {
                self.x2[self.xmap[j]].v1 = w;
            } else {
                self.u2[self.umap[j - nxr]].v1 = w;
            }
        }
    }

    /// RK4 over the model step on the full state in `xf` with input `uf` (in place).
    fn integrate(&mut self) {
        let h = self.dt / self.substeps as f64;
        let nx = self.xf.len();
        for _ in 0..self.substeps {
            let [k1, k2, k3, k4, tmp] = &mut self.rk;
            self.model.f(&self.xf, &self.uf, &self.zero_d, k1);
            freeze(k1, &self.frozen, 0.0);
            for i in 0..nx {
                tmp[i] = self.xf[i] + 0.5 * h * k1[i];
            }
            self.model.f(tmp, &self.uf, &self.zero_d, k2);
            freeze(k2, &self.frozen, 0.0);
            for i in 0..nx {
                tmp[i] = self.xf[i] + 0.5 * h * k2[i];
            }
            self.model.f(tmp, &self.uf, &self.zero_d, k3);
            freeze(k3, &self.frozen, 0.0);
            for i in 0..nx {
                tmp[i] = self.xf[i] + h * k3[i];
            }
            self.model.f(tmp, &self.uf, &self.zero_d, k4);
            freeze(k4, &self.frozen, 0.0);
            // Eq. (11a): the slow states do not move in the fast subsystem.
            for i in 0..nx {
                if !self.frozen[i] {
                    self.xf[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
        }
    }

    /// The same in Jets, on `xj` / `uj`.
    fn integrate_jet(&mut self) {
        let h = self.dt / self.substeps as f64;
        // x + c k, state by state (iterators: no index checks in the hottest loop).
        fn shifted(tmp: &mut [Jet], x: &[Jet], k: &[Jet], c: f64) {
            for ((t, x), k) in tmp.iter_mut().zip(x).zip(k) {
                *t = *x + *k * c;
            }
        }
        let frozen = self.frozen.iter().any(|&f| f);
        for _ in 0..self.substeps {
            let [k1, k2, k3, k4, tmp] = &mut self.rkj;
            self.model.f_jet(&self.xj, &self.uj, &self.dj, k1);
            if frozen {
                freeze(k1, &self.frozen, Jet::constant(0.0));
            }
            shifted(tmp, &self.xj, k1, 0.5 * h);
            self.model.f_jet(tmp, &self.uj, &self.dj, k2);
            if frozen {
                freeze(k2, &self.frozen, Jet::constant(0.0));
            }
            shifted(tmp, &self.xj, k2, 0.5 * h);
            self.model.f_jet(tmp, &self.uj, &self.dj, k3);
            if frozen {
                freeze(k3, &self.frozen, Jet::constant(0.0));
            }
            shifted(tmp, &self.xj, k3, h);
            self.model.f_jet(tmp, &self.uj, &self.dj, k4);
            if frozen {
                freeze(k4, &self.frozen, Jet::constant(0.0));
            }
            let it = self.xj.iter_mut().zip(&self.frozen);
            for ((((x, &f), a), b), (c, d)) in it
                .zip(k1.iter())
                .zip(k2.iter())
                .zip(k3.iter().zip(k4.iter()))
            {
                if !f {
                    *x += (*a + *b * 2.0 + *c * 2.0 + *d) * (h / 6.0);
                }
            }
        }
    }

    /// The stage cost at full (x, u), with `v` the decision inputs (None: terminal).
    fn stage_cost(&mut self, i: usize, v: Option<&[f64]>) -> f64 {
        let c = &self.cost;
        let r = &self.refs[i.min(self.refs.len() - 1)];
        let mut l = 0.0;
        for (o, &s) in self.outputs.iter().enumerate() {
            let e = self.xf[s] - r.y[o];
            l += c.w_y[o] * e * e;
        }
        if c.w_rate > 0.0 {
            for (j, &s) in self.vels.iter().enumerate() {
                let e = self.xf[s] - r.dy.get(j).copied().unwrap_or(0.0);
                l += c.w_rate * e * e;
            }
        }
        for &s in &c.pressure_states {
            let (m, _, _) = smin0(c.p_scale * (self.xf[s] - c.p0), c.gamma);
            l += c.w_p * m * m;
        }
        if let Some(v) = v {
            for (k, &vk) in v.iter().enumerate() {
                let e = vk - c.u_ref[k];
                l += c.w_u[k] * e * e;
            }
            if c.w_tau > 0.0 {
                self.model.torques(&self.xf, &self.uf, &mut self.tau);
                l += c.w_tau * self.tau.iter().map(|t| t * t).sum::<f64>();
            }
            l
        } else {
            l * c.terminal
        }
    }

    /// The controller's own cost of a full state and input at reference `r` (paper 1's
    /// eq. (12a) with `cost` = paper1): for the run's accumulated-cost record.
    pub fn running_cost(&mut self, x: &[f64], u: &[f64], r: &RefSample) -> f64 {
        if self.fast.is_some() {
            return f64::NAN;
        }
        // Stage 0's reference is swapped for r and back (buffers reused: this runs every step).
        self.ref0.y.copy_from_slice(&self.refs[0].y);
        self.ref0.dy.copy_from_slice(&self.refs[0].dy);
        self.refs[0].y.copy_from_slice(&r.y);
        self.refs[0].dy.copy_from_slice(&r.dy);
        self.xf.copy_from_slice(x);
        self.uf.copy_from_slice(u);
        let l = self.stage_cost(0, Some(u));
        self.refs[0].y.copy_from_slice(&self.ref0.y);
        self.refs[0].dy.copy_from_slice(&self.ref0.dy);
        l
    }
}

impl Problem for PlantOcp {
    fn nx(&self) -> usize {
        self.xmap.len()
    }
    fn nu(&self) -> usize {
        self.umap.len()
    }
    fn horizon(&self) -> usize {
        self.n
    }
    fn input_bounds(&self, i: usize) -> (&[f64], &[f64]) {
        let k = i.min(self.lo.len() - 1);
        (&self.lo[k], &self.hi[k])
    }

    fn step(&mut self, i: usize, x: &[f64], u: &[f64], next: &mut [f64]) {
        self.embed(i, x, u);
        self.integrate();
        for (k, &s) in self.xmap.iter().enumerate() {
            next[k] = self.xf[s];
        }
    }

    /// The Jets' values are the f64 model's bit for bit ([`crate::jet`]), so `next` is
    /// [`Problem::step`]'s.
    fn step_with_jacobians(
        &mut self,
        i: usize,
        x: &[f64],
        u: &[f64],
        next: &mut [f64],
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        self.step_jacobians(i, x, u, fx, fu);
        for (k, &s) in self.xmap.iter().enumerate() {
            next[k] = self.xj[s].re;
        }
    }

    fn step_jacobians(
        &mut self,
        i: usize,
        x: &[f64],
        u: &[f64],
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        self.embed(i, x, u);
        let (nxr, nur) = (self.xmap.len(), self.umap.len());
        // Directions in chunks of JET_DIRS: one RK4 pass in Jets per chunk.
        let mut first = 0;
        while first < nxr + nur {
            let last = (first + JET_DIRS).min(nxr + nur);
            for (d, &v) in self.xj.iter_mut().zip(&self.xf) {
                *d = Jet::constant(v);
            }
            for (d, &v) in self.uj.iter_mut().zip(&self.uf) {
                *d = Jet::constant(v);
            }
            for j in first..last {
                if j < nxr {
                    self.xj[self.xmap[j]].eps[j - first] = 1.0;
                } else {
                    self.uj[self.umap[j - nxr]].eps[j - first] = 1.0;
                }
            }
            self.integrate_jet();
            for (k, &s) in self.xmap.iter().enumerate() {
                for j in first..last {
                    let e = self.xj[s].eps[j - first];
                    if j < nxr {
                        fx[(k, j)] = e;
                    } else {
                        fu[(k, j - nxr)] = e;
                    }
                }
            }
            first = last;
        }
    }

    fn cost(&mut self, i: usize, x: &[f64], u: Option<&[f64]>) -> f64 {
        self.embed(i, x, u.unwrap_or(&[]));
        self.stage_cost(i, u)
    }

    fn cost_derivs(&mut self, i: usize, x: &[f64], u: Option<&[f64]>, d: &mut CostDerivs) {
        self.embed(i, x, u.unwrap_or(&[]));
        let nxr = self.xmap.len();
        let c = &self.cost;
        let r = &self.refs[i.min(self.refs.len() - 1)];
        // Decision-state index of each full state (if it is one).
        let xmap = &self.xmap;
        let local = |s: usize| xmap.iter().position(|&m| m == s);
        for (o, &s) in self.outputs.iter().enumerate() {
            if let Some(k) = local(s) {
                let e = self.xf[s] - r.y[o];
                d.lx[k] += 2.0 * c.w_y[o] * e;
                d.lxx[(k, k)] += 2.0 * c.w_y[o];
            }
        }
        if c.w_rate > 0.0 {
            for (j, &s) in self.vels.iter().enumerate() {
                if let Some(k) = local(s) {
                    let e = self.xf[s] - r.dy.get(j).copied().unwrap_or(0.0);
                    d.lx[k] += 2.0 * c.w_rate * e;
                    d.lxx[(k, k)] += 2.0 * c.w_rate;
                }
            }
        }
        for &s in &c.pressure_states {
            if let Some(k) = local(s) {
                let (m, dm, ddm) = smin0(c.p_scale * (self.xf[s] - c.p0), c.gamma);
                d.lx[k] += 2.0 * c.w_p * m * dm * c.p_scale;
                d.lxx[(k, k)] += 2.0 * c.w_p * (dm * dm + m * ddm) * c.p_scale * c.p_scale;
            }
        }
        let Some(v) = u else {
            if c.terminal != 1.0 {
                let t = c.terminal;
                d.lx.iter_mut().for_each(|g| *g *= t);
                d.lxx.iter_mut().for_each(|h| *h *= t);
            }
            return;
        };
        for (k, &vk) in v.iter().enumerate() {
            d.lu[k] += 2.0 * c.w_u[k] * (vk - c.u_ref[k]);
            d.luu[(k, k)] += 2.0 * c.w_u[k];
        }
        let w_tau = c.w_tau;
        if w_tau == 0.0 || self.tau_vars.is_empty() {
            return;
        }
        self.torque_derivs(nxr, w_tau, d);
    }
}

impl PlantOcp {
    /// Adds the derivatives of w Σ τ² at the embedded (x, u): gradient 2w Σ τ g, Hessian
    /// 2w Σ (g gᵀ + τ ∇²τ) — in one [`Jet2`] pass when the torques depend on at most
    /// [`JET2_DIRS`] decision variables, else by directional passes.
    fn torque_derivs(&mut self, nxr: usize, w_tau: f64, d: &mut CostDerivs) {
        if self.tau_vars.len() <= JET2_DIRS {
            self.torque_derivs_jet2(nxr, w_tau, d)
        } else {
            self.torque_derivs_directional(nxr, w_tau, d)
        }
    }

    /// [`Self::torque_derivs`] in one pass: direction k of the [`Jet2`]s is decision
    /// variable `tau_vars[k]`.
    fn torque_derivs_jet2(&mut self, nxr: usize, w_tau: f64, d: &mut CostDerivs) {
        for (j, &v) in self.xj2.iter_mut().zip(&self.xf) {
            *j = Jet2::constant(v);
        }
        for (j, &v) in self.uj2.iter_mut().zip(&self.uf) {
            *j = Jet2::constant(v);
        }
        for (k, &j) in self.tau_vars.iter().enumerate() {
            if j < nxr {
                self.xj2[self.xmap[j]].g[k] = 1.0;
            } else {
                self.uj2[self.umap[j - nxr]].g[k] = 1.0;
            }
        }
        self.model
            .torques_jet2(&self.xj2, &self.uj2, &mut self.tauj2);
        // Σ over the torques of τ ∇τ and of ∇τ∇τᵀ + τ ∇²τ (upper triangle) on the torque
        // variables first, then each entry once into its block.
        let m = self.tau_vars.len();
        let mut grad = [0.0; JET2_DIRS];
        let mut hess = [[0.0; JET2_DIRS]; JET2_DIRS];
        for t in &self.tauj2 {
            for a in 0..m {
                grad[a] += t.re * t.g[a];
                for b in a..m {
                    hess[a][b] += t.g[a] * t.g[b] + t.re * t.hess(a, b);
                }
            }
        }
        let w2 = 2.0 * w_tau;
        let nu = d.lu.len();
        let (lx, lu) = (d.lx.as_mut_slice(), d.lu.as_mut_slice());
        let (lxx, luu, lux) = (
            d.lxx.as_mut_slice(),
            d.luu.as_mut_slice(),
            d.lux.as_mut_slice(),
        );
        for (a, &ja) in self.tau_vars.iter().enumerate() {
            if ja < nxr {
                lx[ja] += w2 * grad[a];
            } else {
                lu[ja - nxr] += w2 * grad[a];
            }
            for (b, &jb) in self.tau_vars.iter().enumerate() {
                let h = w2 * hess[a.min(b)][a.max(b)];
                // Column-major blocks: lxx nx × nx, luu nu × nu, lux nu × nx.
                match (ja < nxr, jb < nxr) {
                    (true, true) => lxx[ja + jb * nxr] += h,
                    (false, false) => luu[(ja - nxr) + (jb - nxr) * nu] += h,
                    (false, true) => lux[(ja - nxr) + jb * nu] += h,
                    (true, false) => {} // the (u, x) block is lux's transpose
                }
            }
        }
    }

    /// [`Self::torque_derivs`] by second-order duals along e_j and e_j + e_k (a pass per
    /// variable and per pair that shares a torque).
    fn torque_derivs_directional(&mut self, nxr: usize, w_tau: f64, d: &mut CostDerivs) {
        let nv = self.nvar();
        let nt = self.tau.len();
        let mut hess = std::mem::take(&mut self.hess);
        let mut diag = std::mem::take(&mut self.diag);
        hess.clear();
        hess.resize(nv * nv, 0.0);
        diag.clear();
        diag.resize(nt * nv, 0.0);
        let (xf, uf) = (std::mem::take(&mut self.xf), std::mem::take(&mut self.uf));
        for k in 0..self.tau_vars.len() {
            let j = self.tau_vars[k];
            self.seed2(&xf, &uf, &[(j, 1.0)]);
            self.model.torques_dual2(&self.x2, &self.u2, &mut self.tau2);
            for (t, tau) in self.tau2.iter().enumerate() {
                self.tau[t] = tau.re;
                self.tau_g[t][j] = tau.v1;
                diag[t * nv + j] = tau.v2;
            }
        }
        for (t, tg) in self.tau_g.iter().enumerate() {
            for &j in &self.tau_vars {
                hess[j * nv + j] += tg[j] * tg[j] + self.tau[t] * diag[t * nv + j];
            }
        }
        for p in 0..self.tau_pairs.len() {
            let (j, k) = self.tau_pairs[p];
            self.seed2(&xf, &uf, &[(j, 1.0), (k, 1.0)]);
            self.model.torques_dual2(&self.x2, &self.u2, &mut self.tau2);
            for (t, tau) in self.tau2.iter().enumerate() {
                let hjk = 0.5 * (tau.v2 - diag[t * nv + j] - diag[t * nv + k]);
                let g = &self.tau_g[t];
                let h = g[j] * g[k] + self.tau[t] * hjk;
                hess[j * nv + k] += h;
                hess[k * nv + j] += h;
            }
        }
        self.xf = xf;
        self.uf = uf;
        for t in 0..self.tau.len() {
            for &j in &self.tau_vars {
                let gj = 2.0 * w_tau * self.tau[t] * self.tau_g[t][j];
                if j < nxr {
                    d.lx[j] += gj;
                } else {
                    d.lu[j - nxr] += gj;
                }
            }
        }
        for a in 0..nv {
            for b in 0..nv {
                let h = 2.0 * w_tau * hess[a * nv + b];
                if h == 0.0 {
                    continue;
                }
                match (a < nxr, b < nxr) {
                    (true, true) => d.lxx[(a, b)] += h,
                    (false, false) => d.luu[(a - nxr, b - nxr)] += h,
                    (false, true) => d.lux[(a - nxr, b)] += h,
                    (true, false) => {} // the (u, x) block is lux's transpose
                }
            }
        }
        // The gradient buffers are per call.
        for g in &mut self.tau_g {
            g.iter_mut().for_each(|v| *v = 0.0);
        }
        self.hess = hess;
        self.diag = diag;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::ilqg::{CostDerivs, Problem};

    fn paper1_ocp(fast: bool) -> PlantOcp {
        let model = crate::plant::build("hybrid-pam", &[]).unwrap();
        let cost = OcpCost {
            w_y: vec![40.0],
            w_rate: 0.0,
            w_u: vec![0.002; if fast { 1 } else { 2 }],
            u_ref: vec![0.0; if fast { 1 } else { 2 }],
            w_tau: 0.1,
            w_p: 30.0,
            pressure_states: vec![2],
            p0: 0.05,
            gamma: 0.1,
            p_scale: 10.0,
            terminal: 1.0,
        };
        let spec = fast.then(|| FastSpec {
            states: vec![0, 1],
            inputs: vec![0],
            slow: vec![2],
            frozen: vec![vec![0.0, 0.0, 0.21]; 4],
            base_u: vec![vec![1.2, 1.9]; 4],
        });
        let mut o = PlantOcp::new(
            model,
            0.02,
            2,
            4,
            cost,
            spec,
            vec![-5.0, 0.0],
            vec![5.0, 5.0],
        );
        for (i, r) in o.refs.iter_mut().enumerate() {
            r.y[0] = 0.1 * i as f64;
        }
        o
    }

    /// Exact derivatives against central differences of the problem's own f64 functions.
    #[test]
    fn dynamics_and_cost_derivatives_match_central_differences() {
        for fast in [false, true] {
            let mut o = paper1_ocp(fast);
            let (nx, nu) = (o.nx(), o.nu());
            // Points across the slack transition (P near P0) and the friction corner.
            let pts: Vec<(Vec<f64>, Vec<f64>)> = if fast {
                vec![(vec![0.3, 0.8], vec![-0.4]), (vec![-0.2, 0.004], vec![2.0])]
            } else {
                vec![
                    (vec![0.3, 0.8, 0.2], vec![1.0, 2.0]),
                    (vec![-0.2, 0.004, 0.052], vec![-1.0, 0.5]),
                ]
            };
            for (x, u) in pts {
                let mut fx = DMatrix::zeros(nx, nx);
                let mut fu = DMatrix::zeros(nx, nu);
                o.step_jacobians(1, &x, &u, &mut fx, &mut fu);
                let mut d = CostDerivs::zeros(nx, nu);
                o.cost_derivs(1, &x, Some(&u), &mut d);
                let z: Vec<f64> = x.iter().chain(&u).copied().collect();
                let h = 1e-6;
                let split = |z: &[f64]| (z[..nx].to_vec(), z[nx..].to_vec());
                let next = |o: &mut PlantOcp, z: &[f64]| {
                    let (x, u) = split(z);
                    let mut n = vec![0.0; nx];
                    o.step(1, &x, &u, &mut n);
                    n
                };
                let cost = |o: &mut PlantOcp, z: &[f64]| {
                    let (x, u) = split(z);
                    o.cost(1, &x, Some(&u))
                };
                for j in 0..nx + nu {
                    let (mut zp, mut zm) = (z.clone(), z.clone());
                    zp[j] += h;
                    zm[j] -= h;
                    let (np, nm) = (next(&mut o, &zp), next(&mut o, &zm));
                    for i in 0..nx {
                        let fd = (np[i] - nm[i]) / (2.0 * h);
                        let ex = if j < nx { fx[(i, j)] } else { fu[(i, j - nx)] };
                        assert!(
                            (fd - ex).abs() < 1e-5 * (1.0 + ex.abs()),
                            "fast {fast}: f[{i}]/z[{j}] {ex} vs {fd}"
                        );
                    }
                    let g = (cost(&mut o, &zp) - cost(&mut o, &zm)) / (2.0 * h);
                    let ex = if j < nx { d.lx[j] } else { d.lu[j - nx] };
                    assert!(
                        (g - ex).abs() < 1e-5 * (1.0 + ex.abs()),
                        "fast {fast}: l/z[{j}] {ex} vs {g}"
                    );
                    // Hessian column j from differences of the exact gradient.
                    let grad = |o: &mut PlantOcp, z: &[f64]| {
                        let (x, u) = split(z);
                        let mut d = CostDerivs::zeros(nx, nu);
                        o.cost_derivs(1, &x, Some(&u), &mut d);
                        d.lx.iter().chain(d.lu.iter()).copied().collect::<Vec<_>>()
                    };
                    let (gp, gm) = (grad(&mut o, &zp), grad(&mut o, &zm));
                    for i in 0..nx + nu {
                        let fd = (gp[i] - gm[i]) / (2.0 * h);
                        let ex = match (i < nx, j < nx) {
                            (true, true) => d.lxx[(i, j)],
                            (false, false) => d.luu[(i - nx, j - nx)],
                            (false, true) => d.lux[(i - nx, j)],
                            (true, false) => d.lux[(j - nx, i)],
                        };
                        assert!(
                            (fd - ex).abs() < 1e-4 * (1.0 + ex.abs()),
                            "fast {fast}: H[{i}][{j}] {ex} vs {fd}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_fast_subsystem_holds_the_pressure_and_the_slow_input() {
        let mut o = paper1_ocp(true);
        let mut n = vec![0.0; 2];
        o.step(0, &[0.1, 0.0], &[0.5], &mut n);
        // The same by hand: RK4 (2 sub-steps of 10 ms) of the full model with Ṗ set to 0 in
        // every stage, v_m = 1.2 + 0.5 and v_p = 1.9 held.
        let f = paper1_ocp(false);
        let full = f.model.as_ref();
        let der = |x: &[f64]| {
            let mut dx = [0.0; 3];
            full.f(x, &[1.7, 1.9], &[0.0], &mut dx);
            dx[2] = 0.0;
            dx
        };
        let mut x = [0.1, 0.0, 0.21];
        for _ in 0..2 {
            let h = 0.01;
            let k1 = der(&x);
            let k2 = der(&std::array::from_fn::<f64, 3, _>(|i| {
                x[i] + 0.5 * h * k1[i]
            }));
            let k3 = der(&std::array::from_fn::<f64, 3, _>(|i| {
                x[i] + 0.5 * h * k2[i]
            }));
            let k4 = der(&std::array::from_fn::<f64, 3, _>(|i| x[i] + h * k3[i]));
            for i in 0..3 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        assert!(
            (n[0] - x[0]).abs() < 1e-14 && (n[1] - x[1]).abs() < 1e-14,
            "{n:?} vs {x:?}"
        );
        let mut dx = [0.0; 3];
        full.f(&[0.1, 0.0, 0.21], &[1.7, 1.9], &[0.0], &mut dx);
        assert!(dx[2].abs() > 0.1, "the full model's pressure would move");
        // The bound on v is the motor's range less the base input.
        let (lo, hi) = o.input_bounds(0);
        assert_eq!((lo[0], hi[0]), (-5.0 - 1.2, 5.0 - 1.2));
    }

    /// The one-pass torque derivatives equal the directional passes' (which the central
    /// differences above check independently), on the full forearm, its fast subsystem and
    /// the soft joint (torques of three variables each); the soft arm's six take the
    /// directional path.
    #[test]
    fn one_jet2_pass_gives_the_directional_passes_torque_derivatives() {
        use rand::{Rng, SeedableRng};
        use rand_chacha::ChaCha12Rng;
        let mut rng = ChaCha12Rng::seed_from_u64(5);
        let soft = {
            let model = crate::plant::build("soft-joint", &[]).unwrap();
            let info = model.info().clone();
            let cost = OcpCost {
                w_y: vec![1.0; info.ny()],
                w_rate: 0.0,
                w_u: vec![0.0; info.nu()],
                u_ref: vec![0.0; info.nu()],
                w_tau: 0.3,
                w_p: 0.0,
                pressure_states: vec![],
                p0: 0.0,
                gamma: 0.1,
                p_scale: 1.0,
                terminal: 1.0,
            };
            let (lo, hi) = model.input_limits();
            let (lo, hi) = (lo.to_vec(), hi.to_vec());
            PlantOcp::new(model, 0.01, 1, 3, cost, None, lo, hi)
        };
        let mut hessian_terms = 0;
        for mut o in [paper1_ocp(false), paper1_ocp(true), soft] {
            assert!(o.tau_vars.len() <= JET2_DIRS && o.tau_vars.len() >= 2);
            let (nx, nu) = (o.nx(), o.nu());
            let (x0, u0) = o.model.operating_point();
            for _ in 0..20 {
                let x: Vec<f64> = (0..nx)
                    .map(|k| x0[o.xmap[k]] + rng.random_range(-0.05..0.05))
                    .collect();
                let u: Vec<f64> = (0..nu)
                    .map(|k| u0[o.umap[k]] + rng.random_range(-1.0..1.0))
                    .collect();
                o.embed(1, &x, &u);
                let (mut a, mut b) = (CostDerivs::zeros(nx, nu), CostDerivs::zeros(nx, nu));
                o.torque_derivs_jet2(nx, 0.7, &mut a);
                o.torque_derivs_directional(nx, 0.7, &mut b);
                let pairs = [
                    (a.lx.as_slice(), b.lx.as_slice()),
                    (a.lu.as_slice(), b.lu.as_slice()),
                    (a.lxx.as_slice(), b.lxx.as_slice()),
                    (a.luu.as_slice(), b.luu.as_slice()),
                    (a.lux.as_slice(), b.lux.as_slice()),
                ];
                for (p, q) in pairs {
                    for (v, w) in p.iter().zip(q) {
                        assert!((v - w).abs() <= 1e-10 * (1.0 + w.abs()), "{a:?}\nvs {b:?}");
                        hessian_terms += (*w != 0.0) as usize;
                    }
                }
            }
        }
        assert!(
            hessian_terms > 300,
            "the derivatives are not all zero ({hessian_terms})"
        );
    }
}
