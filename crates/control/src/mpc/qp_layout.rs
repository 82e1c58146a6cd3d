//! The layout of the MPC's cone program: rows and cones, the columns of states and forces,
//! and every matrix coefficient in the fixed order that makes the sparsity pattern constant
//! from one solve to the next.

use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;
use nalgebra::Vector3;

use super::qp::{MpcProblem, MpcSettings};
use super::srbd::{INPUT_DIM, STATE_DIM, discretise};

pub(super) fn rows(n_steps: usize) -> usize {
    STATE_DIM * n_steps + 4 * n_steps + 12 * n_steps
}

pub(super) fn cones(n_steps: usize) -> Vec<SupportedConeT<f64>> {
    let mut cones = vec![
        SupportedConeT::ZeroConeT(STATE_DIM * n_steps),
        SupportedConeT::NonnegativeConeT(4 * n_steps),
    ];
    cones.extend((0..4 * n_steps).map(|_| SupportedConeT::SecondOrderConeT(3)));
    cones
}

pub(super) fn state_col(k: usize) -> usize {
    STATE_DIM * (k - 1)
}

pub(super) fn force_col(settings: &MpcSettings, k: usize, foot: usize) -> usize {
    STATE_DIM * settings.horizon + INPUT_DIM * k + 3 * foot
}

/// Emits every constraint coefficient in a fixed order (values may be zero) and the
/// right-hand side. One function on purpose: the order of the emitted coefficients is the
/// sparsity pattern, and it reads as one sequence (dynamics, force bounds, cones).
pub(super) fn fill_constraints(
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
            // A swing foot's force acts on nothing: its columns of B are zero (kept in the
            // pattern), so the force is a free variable whose only cost pulls it to zero.
            // Pinning it to the cone's apex instead would leave its feasible set without an
            // interior, which costs the interior-point solver iterations.
            let acts = if p.stance[k][foot] { 1.0 } else { 0.0 };
            for i in 0..3 {
                for j in 0..3 {
                    triplets.push((
                        row0 + 6 + i,
                        force_col(settings, k, foot) + j,
                        -acts * model.b[(6 + i, 3 * foot + j)],
                    ));
                }
                triplets.push((
                    row0 + 9 + i,
                    force_col(settings, k, foot) + i,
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
    let bounds0 = STATE_DIM * n_steps;
    let cones0 = bounds0 + 4 * n_steps;
    for k in 0..n_steps {
        for foot in 0..4 {
            let col = force_col(settings, k, foot);
            // f_n <= f_max; f_n >= 0 needs no row of its own, the cone below implies it.
            let bound_row = bounds0 + 4 * k + foot;
            triplets.push((bound_row, col + 2, 1.0));
            b[bound_row] = p.f_max;
            let cone_row = cones0 + 12 * k + 3 * foot;
            triplets.push((cone_row, col + 2, -p.mu));
            triplets.push((cone_row + 1, col, -1.0));
            triplets.push((cone_row + 2, col + 1, -1.0));
            b[cone_row..cone_row + 3].fill(0.0);
        }
    }
}

pub(super) fn cost_matrix(settings: &MpcSettings) -> CscMatrix<f64> {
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

pub(super) fn fill_linear_cost(settings: &MpcSettings, p: &MpcProblem, q: &mut [f64]) {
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
    let _ = m;
    (CscMatrix::new(m, n, colptr, rowval, nzval), permutation)
}
