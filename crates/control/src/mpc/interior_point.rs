//! The MPC's cone program solved by a primal-dual interior-point method built around its
//! structure: the unknowns are the stance forces, the states follow from them through the
//! dynamics, and each Newton system is solved by a Riccati recursion over the horizon
//! (`riccati`) — the approach of HPIPM, the solver of the reference walker's MPC.
//!
//! The method is the predictor-corrector of CVXOPT's `coneqp` (L. Vandenberghe, "The CVXOPT
//! linear and quadratic cone program solvers", 2010) on the cone `R+ x Q3` of each planned
//! force (`force_cone`): Nesterov-Todd scaling, an affine step, Mehrotra's centring
//! `sigma = (1 - alpha_affine)^3` with his second-order correction, and steps of 0.99 of the
//! way to the boundary. It starts from CVXOPT's initial point, the least-squares solution
//! with unit scaling shifted into the cone.
//!
//! The stopping rule has the form of Clarabel's (residuals relative to the data, and a
//! duality gap absolute or relative to the cost), with the gap taken relative to the MPC's
//! cost itself, which is never negative: relative to the program's objective as Clarabel is
//! given it (the cost less its constant part, a few hundred times larger and negative) the
//! same tolerance stopped 0.15 N short of the optimum where Clarabel, on its equilibrated
//! program, stopped within 0.02 N. The program is always strictly feasible (a small upright
//! force is inside every cone and bound), so it needs no infeasibility certificates.

use nalgebra::{Matrix3, Vector3};

use super::force_cone::{ConePoint, NtScaling};
use super::qp::{MpcProblem, MpcSettings, MpcStatus};
use super::riccati::{Dynamics, NotPositiveDefinite, Reach, Riccati, Slots, Square, StepForces};
use super::srbd::State;

/// When the method stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Tolerances {
    /// Iterations at most.
    pub max_iterations: u32,
    /// Duality gap, absolute.
    pub gap_abs: f64,
    /// Duality gap relative to the cost.
    pub gap_rel: f64,
    /// Primal and dual residuals, relative.
    pub feasibility: f64,
    /// The factor on every tolerance that makes a solve stopped by the iteration limit
    /// `Inaccurate` rather than `Failed`.
    pub reduced_factor: f64,
}

/// The outcome of one solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Outcome {
    /// The first step's forces per foot (zero for a swing foot).
    pub forces: [Vector3<f64>; 4],
    pub status: MpcStatus,
    pub iterations: u32,
}

/// One planned force's constraint state.
#[derive(Clone, Copy, Debug)]
struct Planned {
    step: usize,
    foot: usize,
    s: ConePoint,
    z: ConePoint,
}

/// The solver and its work buffers, kept across solves.
#[derive(Debug, Default)]
pub(super) struct InteriorPoint {
    riccati: Riccati,
    planned: Vec<Planned>,
    u: Vec<StepForces>,
    u_ref: Vec<StepForces>,
    gradient: Vec<StepForces>,
    dual_residual: Vec<StepForces>,
    rhs: Vec<StepForces>,
    du: Vec<StepForces>,
    blocks: Vec<Square>,
    primal_residual: Vec<ConePoint>,
    scalings: Vec<NtScaling>,
    lambda: Vec<ConePoint>,
    ds: Vec<ConePoint>,
    dz: Vec<ConePoint>,
    /// The scaled complementarity targets of the direction being computed.
    targets: Vec<ConePoint>,
    /// `t = r_z - W target` of the direction being computed.
    shifted_residual: Vec<ConePoint>,
    states: Vec<State>,
}

/// The slice of a step's forces that belongs to `foot`.
fn force_of(u: &StepForces, foot: usize) -> Vector3<f64> {
    u.fixed_rows::<3>(3 * foot).into_owned()
}

fn add_force(u: &mut StepForces, foot: usize, f: &Vector3<f64>) {
    let mut slot = u.fixed_rows_mut::<3>(3 * foot);
    slot += f;
}

impl InteriorPoint {
    /// Solves `p`.
    pub fn solve(&mut self, settings: &MpcSettings, tol: &Tolerances, p: &MpcProblem) -> Outcome {
        let dynamics = self.set_up(settings, p);
        let weights = State::from_column_slice(&settings.state_weights);
        let limits = ConePoint::limits(p.f_max);
        let failed = |iterations| Outcome {
            forces: [Vector3::zeros(); 4],
            status: MpcStatus::Failed,
            iterations,
        };
        // The gradient at zero forces (the initial point's data and the dual residual's
        // scale); the buffer still holds the last solve's forces.
        self.u.iter_mut().for_each(|u| u.fill(0.0));
        self.cost_and_gradient(settings, p, &dynamics);
        let gradient_scale = max_abs(&self.gradient);
        if self
            .initial_point(settings, p, &dynamics, &weights, &limits)
            .is_err()
        {
            return failed(0);
        }
        let degree = 2.0 * self.planned.len() as f64;
        let mut iterations = 0;
        loop {
            let cost = self.cost_and_gradient(settings, p, &dynamics);
            let (primal, dual, gap) = self.residuals(p.mu, &limits);
            if !(cost.is_finite() && gap.is_finite() && dual.is_finite()) {
                return failed(iterations);
            }
            let primal_scale = 1.0
                + self
                    .planned
                    .iter()
                    .map(|x| x.s.amax())
                    .fold(p.f_max, f64::max);
            let dual_scale = 1.0 + gradient_scale.max(max_abs(&self.gradient));
            let met = |factor: f64| {
                primal <= tol.feasibility * factor * primal_scale
                    && dual <= tol.feasibility * factor * dual_scale
                    && gap <= factor * (tol.gap_abs + tol.gap_rel * cost)
            };
            if met(1.0) || iterations >= tol.max_iterations {
                let status = if met(1.0) {
                    MpcStatus::Solved
                } else if met(tol.reduced_factor) {
                    MpcStatus::Inaccurate
                } else {
                    MpcStatus::Failed
                };
                let forces = std::array::from_fn(|foot| {
                    if p.stance[0][foot] {
                        force_of(&self.u[0], foot)
                    } else {
                        Vector3::zeros()
                    }
                });
                return Outcome {
                    forces,
                    status,
                    iterations,
                };
            }
            iterations += 1;
            if self.scale(settings, p.mu, &dynamics, &weights).is_err() {
                return failed(iterations);
            }
            // The affine step: lambda o (ds~ + dz~) = -lambda o lambda, so the target
            // lambda \ (lambda o lambda) is lambda itself.
            self.targets.clone_from(&self.lambda);
            self.direction(&dynamics, p.mu);
            let affine_step = self.step_length().min(1.0);
            let sigma = (1.0 - affine_step).powi(3);
            self.set_combined_targets(sigma * gap / degree);
            self.direction(&dynamics, p.mu);
            let step = (0.99 * self.step_length()).min(1.0);
            for (u, du) in self.u.iter_mut().zip(&self.du) {
                *u += du * step;
            }
            for (i, x) in self.planned.iter_mut().enumerate() {
                x.s = x.s.plus(step, &self.ds[i]);
                x.z = x.z.plus(step, &self.dz[i]);
            }
        }
    }

    /// CVXOPT's initial point: the forces minimising `J(u) + |G u - h|^2 / 2` (the Newton
    /// system with unit scaling, `self.gradient` holding `grad J(0)`), the slack `h - G u`
    /// and the multiplier `G u - h`, each shifted into the cone by a multiple of `e` when
    /// it is not inside.
    fn initial_point(
        &mut self,
        settings: &MpcSettings,
        p: &MpcProblem,
        dynamics: &Dynamics,
        weights: &State,
        limits: &ConePoint,
    ) -> Result<(), NotPositiveDefinite> {
        let unit = NtScaling::new(&ConePoint::identity(), &ConePoint::identity());
        self.fill_blocks(settings, p.mu, |_| unit);
        self.riccati.factor(dynamics, weights, &self.blocks)?;
        for (rhs, g) in self.rhs.iter_mut().zip(&self.gradient) {
            *rhs = -g;
        }
        for planned in &self.planned {
            add_force(
                &mut self.rhs[planned.step],
                planned.foot,
                &limits.to_force(p.mu),
            );
        }
        self.riccati.solve(dynamics, &self.rhs, &mut self.u);
        for planned in &mut self.planned {
            let g_f = ConePoint::of_force(&force_of(&self.u[planned.step], planned.foot), p.mu);
            planned.s = limits.plus(-1.0, &g_f);
            planned.z = g_f.plus(-1.0, limits);
        }
        let depth = |pick: fn(&Planned) -> ConePoint| {
            self.planned
                .iter()
                .map(|x| pick(x).depth_outside())
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let (s_depth, z_depth) = (depth(|x| x.s), depth(|x| x.z));
        let e = ConePoint::identity();
        for x in &mut self.planned {
            if s_depth >= 0.0 {
                x.s = x.s.plus(1.0 + s_depth, &e);
            }
            if z_depth >= 0.0 {
                x.z = x.z.plus(1.0 + z_depth, &e);
            }
        }
        Ok(())
    }

    /// The Nesterov-Todd scalings and scaled points of the current slacks and multipliers,
    /// and the Newton system they give, factored.
    fn scale(
        &mut self,
        settings: &MpcSettings,
        mu: f64,
        dynamics: &Dynamics,
        weights: &State,
    ) -> Result<(), NotPositiveDefinite> {
        self.scalings.clear();
        self.lambda.clear();
        for x in &self.planned {
            let w = NtScaling::new(&x.s, &x.z);
            self.lambda.push(w.apply(&x.z));
            self.scalings.push(w);
        }
        let scalings = std::mem::take(&mut self.scalings);
        self.fill_blocks(settings, mu, |i| scalings[i]);
        self.scalings = scalings;
        self.riccati.factor(dynamics, weights, &self.blocks)
    }

    /// The combined step's targets `lambda \ d_s` from the affine direction in `ds`, `dz`:
    /// `d_s = lambda o lambda + (W^-1 ds) o (W dz) - sigma mu e`, Mehrotra's second-order
    /// correction with the centring `centring = sigma mu`.
    fn set_combined_targets(&mut self, centring: f64) {
        self.targets.clear();
        for i in 0..self.planned.len() {
            let (w, l) = (&self.scalings[i], &self.lambda[i]);
            let ds_scaled = w.apply_inverse(&self.ds[i]);
            let dz_scaled = w.apply(&self.dz[i]);
            let d_s = l
                .jordan(l)
                .plus(1.0, &ds_scaled.jordan(&dz_scaled))
                .plus(-centring, &ConePoint::identity());
            self.targets.push(l.jordan_divide(&d_s));
        }
    }

    /// Sizes the buffers for `p` and lists its planned forces; returns its dynamics.
    fn set_up(&mut self, settings: &MpcSettings, p: &MpcProblem) -> Dynamics {
        let n = settings.horizon;
        let mut reach = Vec::with_capacity(n);
        let mut attitude_rate = Matrix3::zeros();
        let mut affine = State::zeros();
        self.planned.clear();
        self.u_ref.clear();
        for k in 0..n {
            let model = p.step_model(k, settings.dt);
            let mut step_reach: Reach = model.b.fixed_rows::<6>(6).into_owned();
            let stance = p.stance[k].iter().filter(|&&s| s).count() as f64;
            let mut u_ref = StepForces::zeros();
            for foot in 0..4 {
                if p.stance[k][foot] {
                    add_force(&mut u_ref, foot, &(-p.gravity * p.mass / stance));
                    self.planned.push(Planned {
                        step: k,
                        foot,
                        s: ConePoint::identity(),
                        z: ConePoint::identity(),
                    });
                } else {
                    step_reach.fixed_columns_mut::<3>(3 * foot).fill(0.0);
                }
            }
            reach.push(step_reach);
            self.u_ref.push(u_ref);
            if k == 0 {
                attitude_rate = model.a.fixed_view::<3, 3>(0, 6).into_owned();
                affine = model.c;
            }
        }
        for buffer in [
            &mut self.u,
            &mut self.gradient,
            &mut self.dual_residual,
            &mut self.rhs,
            &mut self.du,
        ] {
            buffer.resize(n, StepForces::zeros());
        }
        self.blocks.resize(n, Square::identity());
        self.states.resize(n, State::zeros());
        Dynamics {
            attitude_rate,
            dt: settings.dt,
            reach,
            affine,
            slots: p.stance.iter().map(Slots::of).collect(),
        }
    }

    /// The force blocks of the Newton system: the force weight plus each planned force's
    /// cone block under scaling `scaling(i)` (a swing foot's entries are not read).
    fn fill_blocks(
        &mut self,
        settings: &MpcSettings,
        mu: f64,
        scaling: impl Fn(usize) -> NtScaling,
    ) {
        // Only the planned feet's diagonal 3 x 3 blocks are read, and all are written here;
        // the blocks between two feet stay zero from `set_up`.
        for (i, x) in self.planned.iter().enumerate() {
            self.blocks[x.step]
                .fixed_view_mut::<3, 3>(3 * x.foot, 3 * x.foot)
                .copy_from(
                    &(Matrix3::identity() * settings.force_weight + scaling(i).force_block(mu)),
                );
        }
    }

    /// The cost `J(u)` of the current forces and its gradient (into `self.gradient`), by a
    /// forward pass through the dynamics and a backward (adjoint) pass.
    fn cost_and_gradient(&mut self, settings: &MpcSettings, p: &MpcProblem, d: &Dynamics) -> f64 {
        let n = settings.horizon;
        let w = &settings.state_weights;
        let mut x = p.x0;
        let mut cost = 0.0;
        for k in 0..n {
            x = d.advance(&x) + d.push(k, &self.u[k]) + d.affine;
            self.states[k] = x;
            let force_error = self.u[k] - self.u_ref[k];
            cost += 0.5 * settings.force_weight * force_error.norm_squared();
        }
        let mut adjoint = State::zeros();
        for k in (1..=n).rev() {
            let error = self.states[k - 1] - p.x_ref[k - 1];
            let weighted = State::from_fn(|i, _| w[i] * error[i]);
            cost += 0.5 * weighted.dot(&error);
            adjoint = weighted + d.retreat(&adjoint);
            self.gradient[k - 1] = (self.u[k - 1] - self.u_ref[k - 1]) * settings.force_weight
                + d.pull(k - 1, &adjoint);
        }
        cost
    }

    /// The residuals of the current point: the largest primal (`G u + s - h`) and dual
    /// (`grad J + G^T z`) entries and the duality gap `s^T z`. Keeps both residuals.
    fn residuals(&mut self, mu: f64, limits: &ConePoint) -> (f64, f64, f64) {
        self.dual_residual.copy_from_slice(&self.gradient);
        self.primal_residual.clear();
        let mut gap = 0.0;
        for x in &self.planned {
            add_force(&mut self.dual_residual[x.step], x.foot, &x.z.to_force(mu));
            let g_f = ConePoint::of_force(&force_of(&self.u[x.step], x.foot), mu);
            self.primal_residual
                .push(g_f.plus(1.0, &x.s).plus(-1.0, limits));
            gap += x.s.dot(&x.z);
        }
        let primal = self
            .primal_residual
            .iter()
            .map(ConePoint::amax)
            .fold(0.0, f64::max);
        (primal, max_abs(&self.dual_residual), gap)
    }

    /// The Newton direction for the scaled complementarity targets `self.targets`
    /// (`lambda \ d_s`, one a planned force) into `du`, `ds`, `dz`:
    /// `(H + G^T W^-2 G) du = -r_x - G^T W^-2 t`, `t = r_z - W target`,
    /// `dz = W^-2 (G du + t)`, `ds = -r_z - G du`.
    fn direction(&mut self, dynamics: &Dynamics, mu: f64) {
        for (rhs, r) in self.rhs.iter_mut().zip(&self.dual_residual) {
            *rhs = -r;
        }
        self.shifted_residual.clear();
        for (i, x) in self.planned.iter().enumerate() {
            let w = &self.scalings[i];
            let t = self.primal_residual[i].plus(-1.0, &w.apply(&self.targets[i]));
            let scaled = w.apply_inverse(&w.apply_inverse(&t));
            add_force(&mut self.rhs[x.step], x.foot, &(-scaled.to_force(mu)));
            self.shifted_residual.push(t);
        }
        self.riccati.solve(dynamics, &self.rhs, &mut self.du);
        self.ds.clear();
        self.dz.clear();
        for (i, x) in self.planned.iter().enumerate() {
            let w = &self.scalings[i];
            let g_du = ConePoint::of_force(&force_of(&self.du[x.step], x.foot), mu);
            let dz = g_du.plus(1.0, &self.shifted_residual[i]);
            self.dz.push(w.apply_inverse(&w.apply_inverse(&dz)));
            self.ds
                .push(self.primal_residual[i].plus(1.0, &g_du).scaled(-1.0));
        }
    }

    /// The longest step along (`ds`, `dz`) that keeps every slack and multiplier inside.
    fn step_length(&self) -> f64 {
        self.planned
            .iter()
            .enumerate()
            .map(|(i, x)| {
                x.s.step_to_boundary(&self.ds[i])
                    .min(x.z.step_to_boundary(&self.dz[i]))
            })
            .fold(f64::INFINITY, f64::min)
    }
}

fn max_abs(v: &[StepForces]) -> f64 {
    v.iter().map(|u| u.amax()).fold(0.0, f64::max)
}
