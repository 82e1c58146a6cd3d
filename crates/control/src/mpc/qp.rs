//! The MPC as a second-order cone program for Clarabel.
//!
//! Unknowns `z = [x_1 .. x_N, u_0 .. u_{N-1}]` (sparse form: states are kept as variables,
//! which keeps the matrices block-sparse and the solve time linear in N). Constraints:
//!
//! - dynamics `x_{k+1} - A x_k - B_k u_k = c` (zero cone; `A x_0` moves to the right side);
//! - per foot and step `f_n >= 0` and `f_n <= f_max * stance` (nonnegative cone; a swing
//!   foot gets `f_max = 0`, which with the cone forces `f = 0`);
//! - per foot and step the exact friction cone about the ramp normal,
//!   `|(f_x, f_y)| <= mu f_n` (second-order cone).
//!
//! Cost: `sum_k (x_k - x_ref)^T Q (x_k - x_ref) + (u_k - u_ref)^T R (u_k - u_ref)`, with the
//! force reference the weight shared by the stance feet (regularising about zero would let
//! the plan sag).
//!
//! The sparsity pattern is built once, with structural zeros kept; each solve only rewrites
//! the numbers (`update_A`, `update_q`, `update_b`) of the Clarabel solver kept alive.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{Matrix3, Vector3};

use super::srbd::{INPUT_DIM, STATE_DIM, State, discretise};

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
            .tol_gap_abs(1e-5)
            .tol_gap_rel(1e-5)
            .tol_feas(1e-6)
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
        self.solver.solve();
        let solution = &self.solver.solution;
        let status = match solution.status {
            SolverStatus::Solved => MpcStatus::Solved,
            SolverStatus::AlmostSolved => MpcStatus::Inaccurate,
            _ => MpcStatus::Failed,
        };
        let offset = STATE_DIM * self.settings.horizon;
        let x = &solution.x;
        let forces = std::array::from_fn(|i| {
            Vector3::new(
                x[offset + 3 * i],
                x[offset + 3 * i + 1],
                x[offset + 3 * i + 2],
            )
        });
        let finite = forces.iter().all(|f| f.iter().all(|v| v.is_finite()));
        MpcSolution {
            forces,
            status: if finite { status } else { MpcStatus::Failed },
            iterations: solution.iterations,
            solve_time: solution.solve_time,
        }
    }
}

fn rows(n_steps: usize) -> usize {
    STATE_DIM * n_steps + 8 * n_steps + 12 * n_steps
}

fn cones(n_steps: usize) -> Vec<SupportedConeT<f64>> {
    let mut cones = vec![
        SupportedConeT::ZeroConeT(STATE_DIM * n_steps),
        SupportedConeT::NonnegativeConeT(8 * n_steps),
    ];
    cones.extend((0..4 * n_steps).map(|_| SupportedConeT::SecondOrderConeT(3)));
    cones
}

fn state_col(k: usize) -> usize {
    STATE_DIM * (k - 1)
}

fn force_col(settings: &MpcSettings, k: usize, foot: usize) -> usize {
    STATE_DIM * settings.horizon + INPUT_DIM * k + 3 * foot
}

/// Emits every constraint coefficient in a fixed order (values may be zero) and the
/// right-hand side.
fn fill_constraints(
    settings: &MpcSettings,
    p: &MpcProblem,
    triplets: &mut Vec<(usize, usize, f64)>,
    b: &mut [f64],
) {
    let n_steps = settings.horizon;
    for k in 0..n_steps {
        let model = discretise(
            &p.lever[k],
            &p.inertia_inv,
            p.mass,
            &p.gravity,
            p.yaw,
            settings.dt,
        );
        let row0 = STATE_DIM * k;
        for i in 0..STATE_DIM {
            triplets.push((row0 + i, state_col(k + 1) + i, 1.0));
        }
        if k > 0 {
            // The pattern of A: identity, yaw-rotated omega block, dt on p <- v.
            for i in 0..STATE_DIM {
                triplets.push((row0 + i, state_col(k) + i, -model.a[(i, i)]));
            }
            for i in 0..3 {
                for j in 0..3 {
                    triplets.push((row0 + i, state_col(k) + 6 + j, -model.a[(i, 6 + j)]));
                }
                triplets.push((row0 + 3 + i, state_col(k) + 9 + i, -model.a[(3 + i, 9 + i)]));
            }
        }
        for foot in 0..4 {
            for i in 0..3 {
                for j in 0..3 {
                    triplets.push((
                        row0 + 6 + i,
                        force_col(settings, k, foot) + j,
                        -model.b[(6 + i, 3 * foot + j)],
                    ));
                }
                triplets.push((
                    row0 + 9 + i,
                    force_col(settings, k, foot) + i,
                    -model.b[(9 + i, 3 * foot + i)],
                ));
            }
        }
        let rhs = if k == 0 {
            model.a * p.x0 + model.c
        } else {
            model.c
        };
        b[row0..row0 + STATE_DIM].copy_from_slice(rhs.as_slice());
    }
    let bounds0 = STATE_DIM * n_steps;
    let cones0 = bounds0 + 8 * n_steps;
    for k in 0..n_steps {
        for foot in 0..4 {
            let col = force_col(settings, k, foot);
            let bound_row = bounds0 + 8 * k + 2 * foot;
            triplets.push((bound_row, col + 2, -1.0));
            b[bound_row] = 0.0;
            triplets.push((bound_row + 1, col + 2, 1.0));
            b[bound_row + 1] = if p.stance[k][foot] { p.f_max } else { 0.0 };
            let cone_row = cones0 + 12 * k + 3 * foot;
            triplets.push((cone_row, col + 2, -p.mu));
            triplets.push((cone_row + 1, col, -1.0));
            triplets.push((cone_row + 2, col + 1, -1.0));
            b[cone_row..cone_row + 3].fill(0.0);
        }
    }
}

fn cost_matrix(settings: &MpcSettings) -> CscMatrix<f64> {
    let n_steps = settings.horizon;
    let n = (STATE_DIM + INPUT_DIM) * n_steps;
    let diagonal: Vec<f64> = (0..n)
        .map(|i| {
            if i < STATE_DIM * n_steps {
                settings.state_weights[i % STATE_DIM]
            } else {
                settings.force_weight
            }
        })
        .collect();
    CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), diagonal)
}

fn fill_linear_cost(settings: &MpcSettings, p: &MpcProblem, q: &mut [f64]) {
    let n_steps = settings.horizon;
    for k in 1..=n_steps {
        for i in 0..STATE_DIM {
            q[state_col(k) + i] = -settings.state_weights[i] * p.x_ref[k - 1][i];
        }
    }
    for k in 0..n_steps {
        let stance = p.stance[k].iter().filter(|&&s| s).count().max(1) as f64;
        for foot in 0..4 {
            let reference = if p.stance[k][foot] {
                -p.gravity * p.mass / stance
            } else {
                Vector3::zeros()
            };
            for j in 0..3 {
                q[force_col(settings, k, foot) + j] = -settings.force_weight * reference[j];
            }
        }
    }
}

/// A CSC matrix from triplets without duplicates, and where each triplet landed.
fn csc_from_triplets(
    m: usize,
    n: usize,
    triplets: &[(usize, usize, f64)],
) -> (CscMatrix<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..triplets.len()).collect();
    order.sort_by_key(|&t| (triplets[t].1, triplets[t].0));
    let mut colptr = vec![0usize; n + 1];
    let mut rowval = Vec::with_capacity(triplets.len());
    let mut nzval = Vec::with_capacity(triplets.len());
    let mut permutation = vec![0usize; triplets.len()];
    for (position, &t) in order.iter().enumerate() {
        let (row, col, value) = triplets[t];
        colptr[col + 1] += 1;
        rowval.push(row);
        nzval.push(value);
        permutation[t] = position;
    }
    for col in 0..n {
        colptr[col + 1] += colptr[col];
    }
    debug_assert!(order.windows(2).all(|w| {
        let (a, b) = (triplets[w[0]], triplets[w[1]]);
        (a.1, a.0) != (b.1, b.0)
    }));
    let _ = m;
    (CscMatrix::new(m, n, colptr, rowval, nzval), permutation)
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
    }
}
