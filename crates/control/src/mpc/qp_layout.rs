//! The layout of the MPC's cone program for one stance pattern: which forces are unknowns,
//! where every unknown and every row lies, and every matrix coefficient in the fixed order
//! that keeps the sparsity pattern constant from one solve of that pattern to the next.
//!
//! Only a stance foot's force is an unknown. A swing foot's force acts on nothing, so the
//! optimum of a program that kept it would hold it at zero: leaving it out gives the same
//! plan with a third fewer unknowns and cones in a trot (`AllFeet` keeps it, as the program
//! was first written, for the test that shows both plans agree).

use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;
use nalgebra::Vector3;

use super::qp::{MpcProblem, MpcSettings};
use super::srbd::STATE_DIM;

/// Which feet's forces are unknowns of the program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Unknowns {
    /// The stance feet's only.
    StanceFeet,
    /// Every foot's at every step; a swing foot's columns of `B` are zero and its cost pulls
    /// it to zero.
    AllFeet,
}

/// Where the unknowns and rows of one stance pattern's program lie.
#[derive(Clone, Debug)]
pub(super) struct Layout {
    horizon: usize,
    /// Column of each planned foot's force per step (`None`: not an unknown).
    force_cols: Vec<[Option<usize>; 4]>,
    /// Planned forces over the horizon.
    forces: usize,
}

impl Layout {
    /// The layout of `stance` (one entry per horizon step).
    pub(super) fn new(stance: &[[bool; 4]], unknowns: Unknowns) -> Self {
        let horizon = stance.len();
        let mut next = STATE_DIM * horizon;
        let force_cols = stance
            .iter()
            .map(|feet| {
                feet.map(|on| {
                    (on || unknowns == Unknowns::AllFeet).then(|| {
                        next += 3;
                        next - 3
                    })
                })
            })
            .collect();
        Self {
            horizon,
            force_cols,
            forces: (next - STATE_DIM * horizon) / 3,
        }
    }

    /// Unknowns: the states x_1 .. x_N, then the planned forces in step and foot order.
    pub(super) fn columns(&self) -> usize {
        STATE_DIM * self.horizon + 3 * self.forces
    }

    /// Rows: the dynamics, a normal-force bound and a friction cone per planned force.
    pub(super) fn rows(&self) -> usize {
        STATE_DIM * self.horizon + 4 * self.forces
    }

    /// The cones of the rows, in row order.
    pub(super) fn cones(&self) -> Vec<SupportedConeT<f64>> {
        let mut cones = vec![SupportedConeT::ZeroConeT(STATE_DIM * self.horizon)];
        if self.forces > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(self.forces));
        }
        cones.extend((0..self.forces).map(|_| SupportedConeT::SecondOrderConeT(3)));
        cones
    }

    /// The first column of the force of `foot` at step `k`, if it is an unknown.
    pub(super) fn force_col(&self, k: usize, foot: usize) -> Option<usize> {
        self.force_cols[k][foot]
    }

    /// The planned forces in column order, as (step, foot, first column).
    fn planned(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        self.force_cols.iter().enumerate().flat_map(|(k, feet)| {
            feet.iter()
                .enumerate()
                .filter_map(move |(foot, col)| col.map(|col| (k, foot, col)))
        })
    }
}

fn state_col(k: usize) -> usize {
    STATE_DIM * (k - 1)
}

/// Emits every constraint coefficient of `layout` in a fixed order (values may be zero) and
/// the right-hand side. One function on purpose: the order of the emitted coefficients is
/// the sparsity pattern, and it reads as one sequence (dynamics, force bounds, cones).
pub(super) fn fill_constraints(
    settings: &MpcSettings,
    layout: &Layout,
    p: &MpcProblem,
    triplets: &mut Vec<(usize, usize, f64)>,
    b: &mut Vec<f64>,
) {
    b.clear();
    b.resize(layout.rows(), 0.0);
    for k in 0..layout.horizon {
        let model = p.step_model(k, settings.dt);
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
            let Some(col) = layout.force_col(k, foot) else {
                continue;
            };
            // A planned swing foot (`Unknowns::AllFeet`) acts on nothing: its columns of B
            // are zero, kept in the pattern. (Pinning it to the cone's apex instead would
            // leave its feasible set without an interior, which costs the interior-point
            // solver iterations.)
            let acts = if p.stance[k][foot] { 1.0 } else { 0.0 };
            for i in 0..3 {
                for j in 0..3 {
                    triplets.push((
                        row0 + 6 + i,
                        col + j,
                        -acts * model.b[(6 + i, 3 * foot + j)],
                    ));
                }
                triplets.push((
                    row0 + 9 + i,
                    col + i,
                    -acts * model.b[(9 + i, 3 * foot + i)],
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
    let bounds0 = STATE_DIM * layout.horizon;
    let cones0 = bounds0 + layout.forces;
    for (index, (_, _, col)) in layout.planned().enumerate() {
        // f_n <= f_max; f_n >= 0 needs no row of its own, the cone below implies it.
        let bound_row = bounds0 + index;
        triplets.push((bound_row, col + 2, 1.0));
        b[bound_row] = p.f_max;
        let cone_row = cones0 + 3 * index;
        triplets.push((cone_row, col + 2, -p.mu));
        triplets.push((cone_row + 1, col, -1.0));
        triplets.push((cone_row + 2, col + 1, -1.0));
    }
}

/// The quadratic cost: the state weights on every state, the force weight on every planned
/// force.
pub(super) fn cost_matrix(settings: &MpcSettings, layout: &Layout) -> CscMatrix<f64> {
    let n = layout.columns();
    let states = STATE_DIM * layout.horizon;
    let diagonal: Vec<f64> = (0..n)
        .map(|i| {
            if i < states {
                settings.state_weights[i % STATE_DIM]
            } else {
                settings.force_weight
            }
        })
        .collect();
    CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), diagonal)
}

/// The linear cost: the reference states, and each stance force's reference, the weight
/// shared by the step's stance feet (a planned swing force's is zero).
pub(super) fn fill_linear_cost(
    settings: &MpcSettings,
    layout: &Layout,
    p: &MpcProblem,
    q: &mut Vec<f64>,
) {
    q.clear();
    q.resize(layout.columns(), 0.0);
    for k in 1..=layout.horizon {
        for i in 0..STATE_DIM {
            q[state_col(k) + i] = -settings.state_weights[i] * p.x_ref[k - 1][i];
        }
    }
    for (k, foot, col) in layout.planned() {
        if !p.stance[k][foot] {
            continue;
        }
        let stance = p.stance[k].iter().filter(|&&s| s).count() as f64;
        let reference: Vector3<f64> = -p.gravity * p.mass / stance;
        for j in 0..3 {
            q[col + j] = -settings.force_weight * reference[j];
        }
    }
}

/// A CSC matrix from triplets without duplicates, and where each triplet landed.
pub(super) fn csc_from_triplets(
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
    (CscMatrix::new(m, n, colptr, rowval, nzval), permutation)
}
