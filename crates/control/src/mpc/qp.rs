//! The MPC as a second-order cone program for Clarabel.
//!
//! Unknowns `z = [x_1 .. x_N, u_0 .. u_{N-1}]` (sparse form: states are kept as variables,
//! which keeps the matrices block-sparse and the solve time linear in N). Constraints:
//!
//! - dynamics `x_{k+1} - A x_k - B_k u_k = c` (zero cone; `A x_0` moves to the right side);
//! - per foot and step `f_n <= f_max` (nonnegative cone);
//! - per foot and step the exact friction cone about the ramp normal,
//!   `|(f_x, f_y)| <= mu f_n` (second-order cone), which implies `f_n >= 0`.
//!
//! A swing foot's force enters no dynamics (its columns of `B_k` are zero) and its cost pulls
//! it to zero; the first step's swing forces are reported as exactly zero. (Pinning a swing
//! force to the cone's apex, `f_n <= 0`, as this module did before, leaves a feasible set
//! with no interior and cost the interior-point method iterations.)
//!
//! Cost: `sum_k (x_k - x_ref)^T Q (x_k - x_ref) + (u_k - u_ref)^T R (u_k - u_ref)`, with the
//! force reference the weight shared by the stance feet (regularising about zero would let
//! the plan sag).
//!
//! The sparsity pattern is built once, with structural zeros kept; each solve only rewrites
//! the numbers (`update_A`, `update_q`, `update_b`) of the Clarabel solver kept alive.

use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus,
};
use nalgebra::{Matrix3, Vector3};

use super::qp_layout::{
    cones, cost_matrix, csc_from_triplets, fill_constraints, fill_linear_cost, rows,
};
use super::srbd::{INPUT_DIM, STATE_DIM, State};

/// Horizon, step and weights of the MPC.
#[derive(Clone, Debug, PartialEq)]
pub struct MpcSettings {
    /// Number of steps N.
    pub horizon: usize,
    /// Step length, s.
    pub dt: f64,
    /// Diagonal of Q (roll, pitch, yaw, x, y, z, omega x/y/z, v x/y/z).
    pub state_weights: [f64; STATE_DIM],
    /// Diagonal of R, the same for every force component, 1/N^2.
    pub force_weight: f64,
}

/// The data of one solve (terrain frame). Slices have one entry per horizon step.
#[derive(Clone, Debug)]
pub struct MpcProblem<'a> {
    /// Current state.
    pub x0: State,
    /// Reference states for x_1 .. x_N.
    pub x_ref: &'a [State],
    /// Stance flags per step and foot.
    pub stance: &'a [[bool; 4]],
    /// Foot minus CoM per step and foot, m.
    pub lever: &'a [[Vector3<f64>; 4]],
    /// Inverse inertia in the terrain frame.
    pub inertia_inv: Matrix3<f64>,
    /// Mass, kg.
    pub mass: f64,
    /// Gravity in the terrain frame, m/s^2.
    pub gravity: Vector3<f64>,
    /// Reference yaw about the terrain normal, rad.
    pub yaw: f64,
    /// Friction coefficient of the cones.
    pub mu: f64,
    /// Upper bound of each normal force, N.
    pub f_max: f64,
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MpcStatus {
    /// Clarabel reached its tolerances.
    Solved,
    /// Clarabel reached its reduced tolerances only.
    Inaccurate,
    /// No usable solution (infeasible, iteration limit, numerical error).
    Failed,
}

/// The first step's forces and how the solve went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MpcSolution {
    /// Ground force on each foot (LF, RF, LH, RH), terrain frame, N.
    pub forces: [Vector3<f64>; 4],
    /// Outcome.
    pub status: MpcStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Solver time, s.
    pub solve_time: f64,
}

/// A Clarabel solver kept alive across ticks with a fixed sparsity pattern.
pub struct ConvexMpc {
    settings: MpcSettings,
    solver: DefaultSolver<f64>,
    /// Position of each emitted constraint triplet in the CSC value array.
    permutation: Vec<usize>,
    triplets: Vec<(usize, usize, f64)>,
    values: Vec<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
}

/// Why the MPC could not be set up.
#[derive(Debug, thiserror::Error)]
#[error("MPC setup failed: {0}")]
pub struct MpcSetupError(String);

impl ConvexMpc {
    /// Builds the solver around `nominal` (any problem of the right horizon).
    pub fn new(settings: MpcSettings, nominal: &MpcProblem) -> Result<Self, MpcSetupError> {
        let n_steps = settings.horizon;
        if nominal.x_ref.len() != n_steps
            || nominal.stance.len() != n_steps
            || nominal.lever.len() != n_steps
        {
            return Err(MpcSetupError(format!(
                "problem slices must have the horizon length {n_steps}"
            )));
        }
        let n = (STATE_DIM + INPUT_DIM) * n_steps;
        let m = rows(n_steps);
        let mut triplets = Vec::new();
        let mut b = vec![0.0; m];
        fill_constraints(&settings, nominal, &mut triplets, &mut b);
        let (a, permutation) = csc_from_triplets(m, n, &triplets);
        let p = cost_matrix(&settings);
        let mut q = vec![0.0; n];
        fill_linear_cost(&settings, nominal, &mut q);
        let cones = cones(n_steps);
        let clarabel_settings: DefaultSettings<f64> = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(50)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .iterative_refinement_enable(false)
            // Measured on the walking grid (README, "Walking controller"): against 1e-5 / 1e-6
            // these tolerances change a run's CoT by at most 0.1 % and save one of six
            // interior-point iterations; 1e-3 / 1e-4 saved two but moved a CoT by 0.74 %.
            .tol_gap_abs(1e-4)
            .tol_gap_rel(1e-4)
            .tol_feas(1e-5)
            .direct_solve_method("qdldl".to_string())
            .build()
            .map_err(|e| MpcSetupError(e.to_string()))?;
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, clarabel_settings)
            .map_err(|e| MpcSetupError(e.to_string()))?;
        let values = a.nzval.clone();
        Ok(Self {
            settings,
            solver,
            permutation,
            triplets,
            values,
            b,
            q,
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &MpcSettings {
        &self.settings
    }

    /// Solves `problem` and returns the first step's forces.
    pub fn solve(&mut self, problem: &MpcProblem) -> MpcSolution {
        self.triplets.clear();
        fill_constraints(&self.settings, problem, &mut self.triplets, &mut self.b);
        for (t, &(_, _, v)) in self.triplets.iter().enumerate() {
            self.values[self.permutation[t]] = v;
        }
        fill_linear_cost(&self.settings, problem, &mut self.q);
        let updated = self
            .solver
            .update_A(&self.values)
            .and_then(|_| self.solver.update_b(&self.b))
            .and_then(|_| self.solver.update_q(&self.q));
        let failed = MpcSolution {
            forces: [Vector3::zeros(); 4],
            status: MpcStatus::Failed,
            iterations: 0,
            solve_time: 0.0,
        };
        if updated.is_err() {
            return failed;
        }
        // Timed here: Clarabel's own `solve_time` adds its one-off setup time to every solve.
        let started = std::time::Instant::now();
        self.solver.solve();
        let solve_time = started.elapsed().as_secs_f64();
        let solution = &self.solver.solution;
        let status = match solution.status {
            SolverStatus::Solved => MpcStatus::Solved,
            SolverStatus::AlmostSolved => MpcStatus::Inaccurate,
            _ => MpcStatus::Failed,
        };
        let offset = STATE_DIM * self.settings.horizon;
        let x = &solution.x;
        let forces = std::array::from_fn(|i| {
            if problem.stance[0][i] {
                Vector3::new(
                    x[offset + 3 * i],
                    x[offset + 3 * i + 1],
                    x[offset + 3 * i + 2],
                )
            } else {
                Vector3::zeros()
            }
        });
        let finite = forces.iter().all(|f| f.iter().all(|v| v.is_finite()));
        MpcSolution {
            forces,
            status: if finite { status } else { MpcStatus::Failed },
            iterations: solution.iterations,
            solve_time,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> MpcSettings {
        MpcSettings {
            horizon: 10,
            dt: 0.04,
            state_weights: [
                200.0, 200.0, 50.0, 0.0, 50.0, 500.0, 5.0, 5.0, 5.0, 200.0, 200.0, 200.0,
            ],
            force_weight: 1e-3,
        }
    }

    struct Data {
        x_ref: Vec<State>,
        stance: Vec<[bool; 4]>,
        lever: Vec<[Vector3<f64>; 4]>,
    }

    fn data(stance: [bool; 4]) -> Data {
        let mut x = State::zeros();
        x[5] = 0.3;
        let feet = [
            Vector3::new(0.24, 0.14, -0.3),
            Vector3::new(0.24, -0.14, -0.3),
            Vector3::new(-0.24, 0.14, -0.3),
            Vector3::new(-0.24, -0.14, -0.3),
        ];
        Data {
            x_ref: vec![x; 10],
            stance: vec![stance; 10],
            lever: vec![feet; 10],
        }
    }

    fn problem(d: &Data, slope: f64) -> MpcProblem<'_> {
        let mut x0 = State::zeros();
        x0[5] = 0.3;
        MpcProblem {
            x0,
            x_ref: &d.x_ref,
            stance: &d.stance,
            lever: &d.lever,
            inertia_inv: Matrix3::from_diagonal(&Vector3::new(1.0 / 0.25, 1.0, 1.0 / 1.1)),
            mass: 25.5,
            gravity: Vector3::new(1.625 * slope.sin(), 0.0, -1.625 * slope.cos()),
            yaw: 0.0,
            mu: 0.8,
            f_max: 60.0,
        }
    }

    #[test]
    fn standing_plan_carries_the_weight_inside_the_cones() {
        let d = data([true; 4]);
        for slope in [0.0f64, 20f64.to_radians(), 35f64.to_radians()] {
            let p = problem(&d, slope);
            let mut mpc = ConvexMpc::new(settings(), &p).expect("setup");
            let s = mpc.solve(&p);
            assert_eq!(s.status, MpcStatus::Solved);
            let total: Vector3<f64> = s.forces.iter().sum();
            let weight = -p.gravity * p.mass;
            assert!(
                (total - weight).norm() < 0.02 * weight.norm(),
                "{slope}: {total} vs {weight}"
            );
            for f in &s.forces {
                assert!(
                    f.z >= -1e-6 && f.xy().norm() <= 0.8 * f.z + 1e-4,
                    "outside the cone: {f}"
                );
            }
        }
    }

    #[test]
    fn swing_feet_get_no_force_and_updates_reuse_the_pattern() {
        let all = data([true; 4]);
        let mut mpc = ConvexMpc::new(settings(), &problem(&all, 0.0)).expect("setup");
        let trot = data([true, false, false, true]);
        let s = mpc.solve(&problem(&trot, 0.1));
        assert!(matches!(
            s.status,
            MpcStatus::Solved | MpcStatus::Inaccurate
        ));
        assert!(
            s.forces[1].norm() < 1e-4 && s.forces[2].norm() < 1e-4,
            "{:?}",
            s.forces
        );
        assert!(s.forces[0].z > 1.0 && s.forces[3].z > 1.0);
        // The two stance feet alone carry the weight (the plan holds the height).
        let p = problem(&trot, 0.1);
        let weight = -p.gravity * p.mass;
        let carried = s.forces[0] + s.forces[3];
        assert!(
            (carried - weight).norm() < 0.1 * weight.norm(),
            "{carried} vs {weight}"
        );
    }
}
