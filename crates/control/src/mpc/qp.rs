//! The MPC as a second-order cone program, and its two solvers.
//!
//! As Clarabel is given it, the unknowns are `z = [x_1 .. x_N, u_0 .. u_{N-1}]` (sparse
//! form: states are kept as variables, which keeps the matrices block-sparse and the solve
//! time linear in N), where `u_k` holds the forces of the feet in stance at step k; the
//! structured method (below) eliminates the states. Constraints:
//!
//! - dynamics `x_{k+1} - A x_k - B_k u_k = c` (zero cone; `A x_0` moves to the right side);
//! - per stance foot and step `f_n <= f_max` (nonnegative cone);
//! - per stance foot and step the exact friction cone about the ramp normal,
//!   `|(f_x, f_y)| <= mu f_n` (second-order cone), which implies `f_n >= 0`.
//!
//! A swing foot's force is no unknown: it acts on nothing, so it would only sit at zero
//! (`qp_layout`). Its force is reported as exactly zero.
//!
//! Cost: `sum_k (x_k - x_ref)^T Q (x_k - x_ref) + (u_k - u_ref)^T R (u_k - u_ref)`, with the
//! force reference the weight shared by the stance feet (regularising about zero would let
//! the plan sag).
//!
//! The walker's program is solved by the interior-point method built around the horizon's
//! structure (`interior_point`, the states eliminated, each Newton system a Riccati
//! recursion): the same optimum as Clarabel's general sparse factorisation, in about half
//! the time. The program is also kept as Clarabel is given it (`ConvexMpc::clarabel`),
//! for the benchmark beside it and the test that shows both plan alike.
//!
//! For Clarabel, each stance pattern over the horizon has its own sparsity pattern, so a
//! solver is built once per pattern and kept alive; a trot's horizon sweeps through a few dozen
//! patterns, each met again every gait cycle, and each solve only rewrites the numbers
//! (`update_A`, `update_q`, `update_b`) of its pattern's solver.

use std::collections::HashMap;
use std::collections::hash_map::Entry;

use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus,
};
use nalgebra::{Matrix3, Vector3};

use super::interior_point::{InteriorPoint, Tolerances};
use super::qp_layout::{
    Layout, Unknowns, cost_matrix, csc_from_triplets, fill_constraints, fill_linear_cost,
};
use super::srbd::{DiscreteModel, STATE_DIM, State, discretise};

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

impl MpcProblem<'_> {
    /// The discrete single-rigid-body model of horizon step `k` for the MPC step `dt`.
    pub(super) fn step_model(&self, k: usize, dt: f64) -> DiscreteModel {
        discretise(
            &self.lever[k],
            &self.inertia_inv,
            self.mass,
            &self.gravity,
            self.yaw,
            dt,
        )
    }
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

/// The longest horizon a stance pattern's key holds (four feet a step in 192 bits); the
/// walker's parameters allow 40.
const MAX_HORIZON: usize = 48;

/// A stance pattern over the horizon, four bits a step.
type PatternKey = [u64; 3];

fn pattern_key(stance: &[[bool; 4]]) -> PatternKey {
    let mut key = [0u64; 3];
    for (k, feet) in stance.iter().enumerate() {
        for (foot, &on) in feet.iter().enumerate() {
            let bit = 4 * k + foot;
            key[bit / 64] |= u64::from(on) << (bit % 64);
        }
    }
    key
}

/// Stance patterns kept at most; more (a gait that never repeats) start the cache afresh.
const MAX_PATTERNS: usize = 512;

/// One stance pattern's program: its layout and its solver, kept alive.
struct PatternProgram {
    layout: Layout,
    solver: DefaultSolver<f64>,
    /// Position of each emitted constraint triplet in the CSC value array.
    permutation: Vec<usize>,
    values: Vec<f64>,
}

/// The stopping rule of both solvers. Measured on the walking grid with Clarabel (README,
/// "Walking controller"): against 1e-5 / 1e-6 these tolerances change a run's CoT by at most
/// 0.1 % and save one of six interior-point iterations; 1e-3 / 1e-4 saved two but moved a
/// CoT by 0.74 %.
const TOLERANCES: Tolerances = Tolerances {
    max_iterations: 50,
    gap_abs: 1e-4,
    gap_rel: 1e-4,
    feasibility: 1e-5,
    // The structured method's solve stopped by the iteration limit counts as reduced
    // accuracy within ten times these (Clarabel's reduced tolerances are its own).
    reduced_factor: 10.0,
};

/// The MPC's solver, kept alive across ticks with its work buffers: the structured
/// interior-point method, or Clarabel with one solver per stance pattern met.
pub struct ConvexMpc {
    settings: MpcSettings,
    clarabel_settings: DefaultSettings<f64>,
    unknowns: Unknowns,
    programs: HashMap<PatternKey, PatternProgram>,
    triplets: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
    q: Vec<f64>,
    /// The structured method; `None`: Clarabel.
    structured: Option<InteriorPoint>,
    tolerances: Tolerances,
}

/// Why the MPC could not be set up.
#[derive(Debug, thiserror::Error)]
#[error("MPC setup failed: {0}")]
pub struct MpcSetupError(String);

impl ConvexMpc {
    /// Builds the solver around `nominal` (any problem of the right horizon).
    pub fn new(settings: MpcSettings, nominal: &MpcProblem) -> Result<Self, MpcSetupError> {
        Self::build(settings, nominal, None, TOLERANCES)
    }

    /// The same program solved by Clarabel: the same plans within the tolerances, kept as
    /// the baseline of the MPC benchmark and of the test that shows both agree.
    pub fn clarabel(settings: MpcSettings, nominal: &MpcProblem) -> Result<Self, MpcSetupError> {
        Self::build(settings, nominal, Some(Unknowns::StanceFeet), TOLERANCES)
    }

    /// The program as it was first written for Clarabel, every foot's force an unknown at
    /// every step (a swing foot's acting on nothing): the same plans, kept as the baseline of
    /// the MPC benchmark and of the test that shows both agree.
    pub fn planning_every_foot(
        settings: MpcSettings,
        nominal: &MpcProblem,
    ) -> Result<Self, MpcSetupError> {
        Self::build(settings, nominal, Some(Unknowns::AllFeet), TOLERANCES)
    }

    /// The structured method (`clarabel: None`) or Clarabel on the program with `clarabel`'s
    /// unknowns, stopping at `tolerances`.
    fn build(
        settings: MpcSettings,
        nominal: &MpcProblem,
        clarabel: Option<Unknowns>,
        tolerances: Tolerances,
    ) -> Result<Self, MpcSetupError> {
        let n_steps = settings.horizon;
        if n_steps > MAX_HORIZON {
            return Err(MpcSetupError(format!(
                "horizon {n_steps} is longer than the {MAX_HORIZON} steps a stance pattern holds"
            )));
        }
        let clarabel_settings: DefaultSettings<f64> = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(tolerances.max_iterations)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .iterative_refinement_enable(false)
            .tol_gap_abs(tolerances.gap_abs)
            .tol_gap_rel(tolerances.gap_rel)
            .tol_feas(tolerances.feasibility)
            .direct_solve_method("qdldl".to_string())
            .build()
            .map_err(|e| MpcSetupError(e.to_string()))?;
        let mut mpc = Self {
            settings,
            clarabel_settings,
            unknowns: clarabel.unwrap_or(Unknowns::StanceFeet),
            programs: HashMap::new(),
            triplets: Vec::new(),
            b: Vec::new(),
            q: Vec::new(),
            structured: clarabel.is_none().then(InteriorPoint::default),
            tolerances,
        };
        if mpc.structured.is_some() {
            mpc.check_lengths(nominal)?;
        } else {
            mpc.program(nominal)?;
        }
        Ok(mpc)
    }

    /// `problem`'s slices have one entry per horizon step.
    fn check_lengths(&self, problem: &MpcProblem) -> Result<(), MpcSetupError> {
        let n_steps = self.settings.horizon;
        if problem.x_ref.len() != n_steps
            || problem.stance.len() != n_steps
            || problem.lever.len() != n_steps
        {
            return Err(MpcSetupError(format!(
                "problem slices must have the horizon length {n_steps}"
            )));
        }
        Ok(())
    }

    /// The settings in use.
    pub fn settings(&self) -> &MpcSettings {
        &self.settings
    }

    /// The program of `problem`'s stance pattern with `problem`'s numbers written in, built
    /// the first time the pattern is met.
    fn program(&mut self, problem: &MpcProblem) -> Result<&mut PatternProgram, MpcSetupError> {
        self.check_lengths(problem)?;
        let key = pattern_key(problem.stance);
        if self.programs.len() >= MAX_PATTERNS && !self.programs.contains_key(&key) {
            self.programs.clear();
        }
        let Self {
            settings,
            clarabel_settings,
            unknowns,
            programs,
            triplets,
            b,
            q,
            ..
        } = self;
        let program = match programs.entry(key) {
            Entry::Occupied(kept) => kept.into_mut(),
            Entry::Vacant(slot) => slot.insert(new_program(
                settings,
                clarabel_settings,
                *unknowns,
                problem,
                triplets,
                b,
                q,
            )?),
        };
        triplets.clear();
        fill_constraints(settings, &program.layout, problem, triplets, b);
        for (t, &(_, _, v)) in triplets.iter().enumerate() {
            program.values[program.permutation[t]] = v;
        }
        fill_linear_cost(settings, &program.layout, problem, q);
        program
            .solver
            .update_A(&program.values)
            .and_then(|_| program.solver.update_b(&*b))
            .and_then(|_| program.solver.update_q(&*q))
            .map_err(|e| MpcSetupError(format!("{e:?}")))?;
        Ok(program)
    }

    /// Solves `problem` and returns the first step's forces.
    pub fn solve(&mut self, problem: &MpcProblem) -> MpcSolution {
        let failed = MpcSolution {
            forces: [Vector3::zeros(); 4],
            status: MpcStatus::Failed,
            iterations: 0,
            solve_time: 0.0,
        };
        // Clarabel's path checks the lengths as it looks up its program.
        let lengths_fit = self.structured.is_none() || self.check_lengths(problem).is_ok();
        if let Some(method) = &mut self.structured {
            if !lengths_fit {
                return failed;
            }
            let started = std::time::Instant::now();
            let outcome = method.solve(&self.settings, &self.tolerances, problem);
            return MpcSolution {
                forces: outcome.forces,
                status: outcome.status,
                iterations: outcome.iterations,
                solve_time: started.elapsed().as_secs_f64(),
            };
        }
        let Ok(program) = self.program(problem) else {
            return failed;
        };
        // Timed here: Clarabel's own `solve_time` adds its one-off setup time to every solve.
        let started = std::time::Instant::now();
        program.solver.solve();
        let solve_time = started.elapsed().as_secs_f64();
        let solution = &program.solver.solution;
        let status = match solution.status {
            SolverStatus::Solved => MpcStatus::Solved,
            SolverStatus::AlmostSolved => MpcStatus::Inaccurate,
            _ => MpcStatus::Failed,
        };
        let x = &solution.x;
        let forces = std::array::from_fn(|foot| match program.layout.force_col(0, foot) {
            Some(col) if problem.stance[0][foot] => Vector3::new(x[col], x[col + 1], x[col + 2]),
            _ => Vector3::zeros(),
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

/// Sets up the program of `problem`'s stance pattern, in the solver's work buffers
/// (constraint triplets, right-hand side, linear cost).
fn new_program(
    settings: &MpcSettings,
    clarabel_settings: &DefaultSettings<f64>,
    unknowns: Unknowns,
    problem: &MpcProblem,
    triplets: &mut Vec<(usize, usize, f64)>,
    b: &mut Vec<f64>,
    q: &mut Vec<f64>,
) -> Result<PatternProgram, MpcSetupError> {
    let layout = Layout::new(problem.stance, unknowns);
    triplets.clear();
    fill_constraints(settings, &layout, problem, triplets, b);
    let (a, permutation) = csc_from_triplets(layout.rows(), layout.columns(), triplets);
    let p = cost_matrix(settings, &layout);
    fill_linear_cost(settings, &layout, problem, q);
    // Clarabel fixes its scaling of the cost at setup, from P and q. Set up from the
    // weights and the force references alone, as a problem without state references
    // (the walker's first program always was), not from the references of the instant
    // a pattern is first met: set up from those, a 20 degree walk at 0.2 m/s took 5.8
    // interior-point iterations a solve on average instead of 3.9.
    q[..STATE_DIM * settings.horizon].fill(0.0);
    let solver = DefaultSolver::new(&p, q, &a, b, &layout.cones(), clarabel_settings.clone())
        .map_err(|e| MpcSetupError(e.to_string()))?;
    Ok(PatternProgram {
        layout,
        solver,
        permutation,
        values: a.nzval,
    })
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

    /// A trot's horizon: the diagonal pairs swap halfway.
    fn trot_data() -> Data {
        let mut d = data([true; 4]);
        for (k, feet) in d.stance.iter_mut().enumerate() {
            *feet = if k < 5 {
                [true, false, false, true]
            } else {
                [false, true, true, false]
            };
        }
        d
    }

    #[test]
    fn leaving_the_swing_feet_out_keeps_the_plan() {
        let d = trot_data();
        for slope in [0.0f64, 20f64.to_radians()] {
            let p = problem(&d, slope);
            let mut stance_only = ConvexMpc::clarabel(settings(), &p).expect("setup");
            let mut all_feet = ConvexMpc::planning_every_foot(settings(), &p).expect("setup");
            let (a, b) = (stance_only.solve(&p), all_feet.solve(&p));
            assert_eq!((a.status, b.status), (MpcStatus::Solved, MpcStatus::Solved));
            // Both programs have the same optimum; the solver stops within its gap tolerance
            // (1e-4), so the forces agree to a small fraction of the weight (42 N).
            for (fa, fb) in a.forces.iter().zip(&b.forces) {
                assert!((fa - fb).norm() < 0.05, "{slope}: {fa} vs {fb}");
            }
            assert!(a.forces[1] == Vector3::zeros() && a.forces[2] == Vector3::zeros());
        }
    }

    /// Both solvers stopped far tighter than the walker's tolerances.
    fn tight(clarabel: Option<Unknowns>, p: &MpcProblem) -> ConvexMpc {
        let tolerances = Tolerances {
            gap_abs: 1e-9,
            gap_rel: 1e-9,
            feasibility: 1e-9,
            ..TOLERANCES
        };
        ConvexMpc::build(settings(), p, clarabel, tolerances).expect("setup")
    }

    #[test]
    fn the_structured_method_finds_clarabels_optimum() {
        let trot = trot_data();
        let standing = data([true; 4]);
        for (d, slope) in [
            (&trot, 0.0f64),
            (&trot, 20f64.to_radians()),
            (&standing, 0.5),
        ] {
            let p = problem(d, slope);
            let (a, b) = (
                tight(None, &p).solve(&p),
                tight(Some(Unknowns::StanceFeet), &p).solve(&p),
            );
            assert_eq!((a.status, b.status), (MpcStatus::Solved, MpcStatus::Solved));
            // The same optimum: forces agree to a millionth of the weight (42 N).
            for (fa, fb) in a.forces.iter().zip(&b.forces) {
                assert!((fa - fb).norm() < 5e-5, "{slope}: {fa} vs {fb}");
            }
            // At the walker's tolerances both stop within a small fraction of the weight.
            let (c, d) = (
                ConvexMpc::new(settings(), &p).expect("setup").solve(&p),
                ConvexMpc::clarabel(settings(), &p)
                    .expect("setup")
                    .solve(&p),
            );
            assert_eq!((c.status, d.status), (MpcStatus::Solved, MpcStatus::Solved));
            for (fc, (fd, fa)) in c.forces.iter().zip(d.forces.iter().zip(&a.forces)) {
                assert!(
                    (fc - fa).norm() < 0.1 && (fd - fa).norm() < 0.1,
                    "{fc} {fd} {fa}"
                );
            }
        }
    }

    #[test]
    fn each_stance_pattern_keeps_its_own_solver() {
        let trot = trot_data();
        let all = data([true; 4]);
        let mut mpc = ConvexMpc::clarabel(settings(), &problem(&trot, 0.1)).expect("setup");
        let first = mpc.solve(&problem(&trot, 0.1));
        let standing = mpc.solve(&problem(&all, 0.2));
        let again = mpc.solve(&problem(&trot, 0.1));
        assert_eq!(mpc.programs.len(), 2);
        // The pattern's solver got the trot's numbers back: the same plan to the bit.
        assert_eq!(first.forces, again.forces);
        assert_ne!(first.forces, standing.forces);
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
