//! The Newton systems of the MPC's interior-point method, solved by a Riccati recursion over
//! the horizon instead of one sparse factorisation of the whole program.
//!
//! Each Newton step asks for the forces `du` that minimise
//! `sum_k 1/2 dx_k^T Q dx_k + 1/2 du_k^T R_k du_k - g_k^T du_k` under the homogeneous
//! dynamics `dx_{k+1} = A dx_k + B_k du_k`, `dx_0 = 0`, where `R_k` is the force weight plus
//! the cones' Newton blocks (`force_cone`). The recursion factors one small dense matrix a
//! step (`S_k = R_k + B_k^T P_{k+1} B_k`) and so costs a fixed amount of work per step, where
//! a general sparse factorisation of the same program pays for its generality in indexing.
//! A step's forces are stored as all four feet's, but only its stance feet's entries are
//! unknowns: a trot's steps factor 6 x 6 matrices, and a swing foot's force comes out zero.

use nalgebra::{Cholesky, Matrix3, SMatrix, SVector};

use super::srbd::{INPUT_DIM, STATE_DIM, State};

/// The four feet's forces of one step.
pub(super) type StepForces = SVector<f64, INPUT_DIM>;
/// A 12 x 12 matrix: state by state, force by force or force by state.
pub(super) type Square = SMatrix<f64, STATE_DIM, STATE_DIM>;
/// The rows of `B_k` that are not zero: how the forces move the angular velocity and the
/// velocity.
pub(super) type Reach = SMatrix<f64, 6, INPUT_DIM>;

/// The linear dynamics over the horizon: `x_{k+1} = A x_k + B_k u_k + c`, where `B_k` is
/// zero but in its rows 6..12 (`reach[k]`) and `A = I + E` is the single rigid body's
/// transition (`srbd`): `E` carries the angular velocity into the attitude through
/// `attitude_rate` (`Rz(yaw)^T dt`) and the velocity into the position through `dt`, and
/// is zero elsewhere, so products with `A` cost a few 3 x 3 blocks.
#[derive(Clone, Debug)]
pub(super) struct Dynamics {
    pub attitude_rate: Matrix3<f64>,
    pub dt: f64,
    pub reach: Vec<Reach>,
    pub affine: State,
    /// Each step's planned force entries (the stance feet's).
    pub slots: Vec<Slots>,
}

/// The entries of a step's twelve forces that are planned: those of its stance feet.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct Slots {
    index: [usize; INPUT_DIM],
    size: usize,
}

impl Slots {
    /// The stance feet's entries, in foot order.
    pub fn of(stance: &[bool; 4]) -> Self {
        let mut slots = Self::default();
        for foot in (0..4).filter(|&foot| stance[foot]) {
            for c in 0..3 {
                slots.index[slots.size] = 3 * foot + c;
                slots.size += 1;
            }
        }
        slots
    }
}

impl Dynamics {
    /// `A x`.
    pub fn advance(&self, x: &State) -> State {
        let mut next = *x;
        let mut attitude = next.fixed_rows_mut::<3>(0);
        attitude += self.attitude_rate * x.fixed_rows::<3>(6);
        let mut position = next.fixed_rows_mut::<3>(3);
        position += x.fixed_rows::<3>(9) * self.dt;
        next
    }

    /// `A^T p`.
    pub fn retreat(&self, p: &State) -> State {
        let mut back = *p;
        let mut omega = back.fixed_rows_mut::<3>(6);
        omega += self.attitude_rate.transpose() * p.fixed_rows::<3>(0);
        let mut velocity = back.fixed_rows_mut::<3>(9);
        velocity += p.fixed_rows::<3>(3) * self.dt;
        back
    }

    /// `m A` for a matrix `m` of twelve columns.
    fn right_transition<const R: usize>(
        &self,
        m: &SMatrix<f64, R, STATE_DIM>,
    ) -> SMatrix<f64, R, STATE_DIM> {
        let mut out = *m;
        let mut omega = out.fixed_columns_mut::<3>(6);
        omega += m.fixed_columns::<3>(0) * self.attitude_rate;
        let mut velocity = out.fixed_columns_mut::<3>(9);
        velocity += m.fixed_columns::<3>(3) * self.dt;
        out
    }

    /// `A^T m A` for a symmetric `m`.
    #[cfg(test)]
    fn sandwich(&self, m: &Square) -> Square {
        self.right_transition(&self.right_transition(m).transpose())
    }

    /// The next cost-to-go, `q + A^T p A - reduction` (`q` diagonal, given by `weights`),
    /// written into `p`. The same operations in the same order as `q + sandwich(p) -
    /// reduction` (a `right_transition`, a transpose, a second `right_transition`, then the
    /// two sums, every product's terms summed from the first as nalgebra's `gemv` sums
    /// them), without the four 12 x 12 temporaries: the result is the same to the bit.
    fn next_cost_to_go(&self, weights: &State, p: &mut Square, reduction: &Square) {
        let ar = &self.attitude_rate;
        let dt = self.dt;
        // T = p A: A adds the attitude columns, times `attitude_rate`, to the angular
        // velocity's and the position columns, times dt, to the velocity's.
        let mut t = *p;
        for j in 0..3 {
            for i in 0..STATE_DIM {
                let carried =
                    p[(i, 0)] * ar[(0, j)] + p[(i, 1)] * ar[(1, j)] + p[(i, 2)] * ar[(2, j)];
                t[(i, 6 + j)] = p[(i, 6 + j)] + carried;
                t[(i, 9 + j)] = p[(i, 9 + j)] + p[(i, 3 + j)] * dt;
            }
        }
        // U = T^T A, entry by entry from T (`U[i][j]` reads `T^T[i][k] = T[k][i]`), then
        // p = (q + U) - reduction.
        for j in 0..STATE_DIM {
            for i in 0..STATE_DIM {
                let u = match j {
                    6..=8 => {
                        let c = j - 6;
                        t[(j, i)]
                            + (t[(0, i)] * ar[(0, c)]
                                + t[(1, i)] * ar[(1, c)]
                                + t[(2, i)] * ar[(2, c)])
                    }
                    9..=11 => t[(j, i)] + t[(j - 6, i)] * dt,
                    _ => t[(j, i)],
                };
                let q = if i == j { weights[i] } else { 0.0 };
                p[(i, j)] = (q + u) - reduction[(i, j)];
            }
        }
    }

    /// `B_k u`.
    pub fn push(&self, k: usize, u: &StepForces) -> State {
        let mut pushed = State::zeros();
        pushed
            .fixed_rows_mut::<6>(6)
            .copy_from(&(self.reach[k] * u));
        pushed
    }

    /// `B_k^T p`.
    pub fn pull(&self, k: usize, p: &State) -> StepForces {
        self.reach[k].transpose() * p.fixed_rows::<6>(6)
    }
}

/// One step's part of the factorisation, over the step's planned entries only (a swing
/// foot's force is no unknown): the leading `size x size` block and `size` rows are used.
#[derive(Clone, Debug)]
struct Stage {
    /// `L` of `S_k = R_k + B_k^T P_{k+1} B_k = L L^T`.
    factor: Square,
    /// `Y = L^-1 B_k^T P_{k+1} A`.
    gain: Square,
}

/// Calls the generic `$f::<M>` for a step of `$size` (3, 6, 9 or 12) planned entries, so
/// that a trot's steps factor 6 x 6 matrices, not 12 x 12 ones.
macro_rules! by_size {
    ($size:expr, $f:ident ( $($arg:expr),* )) => {
        match $size {
            3 => $f::<3>($($arg),*),
            6 => $f::<6>($($arg),*),
            9 => $f::<9>($($arg),*),
            _ => $f::<12>($($arg),*),
        }
    };
}

/// Factors step `k` (of `M` planned entries) into `stage` and writes `Y^T Y` into
/// `reduction`.
fn factor_step<const M: usize>(
    stage: &mut Stage,
    dynamics: &Dynamics,
    k: usize,
    cost_to_go: &Square,
    block: &Square,
    reduction: &mut Square,
) -> Result<(), NotPositiveDefinite> {
    let index = &dynamics.slots[k].index;
    let reach = &dynamics.reach[k];
    let beta = SMatrix::<f64, 6, M>::from_fn(|r, j| reach[(r, index[j])]);
    let weight = SMatrix::<f64, M, M>::from_fn(|i, j| block[(index[i], index[j])]);
    // P B_k, B_k being zero but in its rows 6..12.
    let pb: SMatrix<f64, STATE_DIM, M> = cost_to_go.fixed_columns::<6>(6) * beta;
    let schur = weight + beta.transpose() * pb.fixed_rows::<6>(6);
    let factor = Cholesky::new(schur).ok_or(NotPositiveDefinite)?.unpack();
    let mut gain = dynamics.right_transition(&pb.transpose());
    if !factor.solve_lower_triangular_mut(&mut gain) {
        return Err(NotPositiveDefinite);
    }
    stage.factor.fixed_view_mut::<M, M>(0, 0).copy_from(&factor);
    stage
        .gain
        .fixed_view_mut::<M, STATE_DIM>(0, 0)
        .copy_from(&gain);
    // `Y^T Y`, whose entry (i, j) nalgebra's `tr_mul` forms as the dot product of columns i
    // and j: the same products summed alike either way round, so the upper triangle is
    // formed and mirrored, to the bit.
    let columns = gain.as_slice();
    let column = |c: usize| -> &[f64; M] {
        columns[c * M..(c + 1) * M]
            .try_into()
            .expect("a column of M entries")
    };
    for j in 0..STATE_DIM {
        let right = column(j);
        for i in 0..=j {
            let entry = nalgebra_dot(column(i), right);
            reduction[(i, j)] = entry;
            reduction[(j, i)] = entry;
        }
    }
    Ok(())
}

/// nalgebra's `dot` of two vectors of `M` entries, in its order: for three entries the
/// three products summed, otherwise eight accumulators over each block of eight, paired (0
/// with 4, 1 with 5, ...) into the sum, then the rest one by one. The same bits as
/// `a.dot(&b)` on nalgebra vectors of `M` rows.
fn nalgebra_dot<const M: usize>(a: &[f64; M], b: &[f64; M]) -> f64 {
    if M == 3 {
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    }
    let mut sum = 0.0;
    let mut i = 0;
    while M - i >= 8 {
        let mut acc = [0.0; 8];
        for (k, acc) in acc.iter_mut().enumerate() {
            *acc += a[i + k] * b[i + k];
        }
        sum += acc[0] + acc[4];
        sum += acc[1] + acc[5];
        sum += acc[2] + acc[6];
        sum += acc[3] + acc[7];
        i += 8;
    }
    for k in i..M {
        sum += a[k] * b[k];
    }
    sum
}

/// The backward pass at a step of `M` planned entries: `y = L^-1 v` (in `y`'s leading
/// entries) and `Y^T y`.
fn backward_step<const M: usize>(
    stage: &Stage,
    slots: &Slots,
    v: &StepForces,
    y: &mut StepForces,
) -> State {
    let mut packed = SVector::<f64, M>::from_fn(|j, _| v[slots.index[j]]);
    stage
        .factor
        .fixed_view::<M, M>(0, 0)
        .solve_lower_triangular_unchecked_mut(&mut packed);
    y.fixed_rows_mut::<M>(0).copy_from(&packed);
    stage.gain.fixed_view::<M, STATE_DIM>(0, 0).tr_mul(&packed)
}

/// The forward pass at a step of `M` planned entries: `du = -L^-T (y + Y dx)`, scattered to
/// the step's forces (zero for a swing foot).
fn forward_step<const M: usize>(
    stage: &Stage,
    slots: &Slots,
    y: &StepForces,
    dx: &State,
) -> StepForces {
    let mut step = y.fixed_rows::<M>(0) + stage.gain.fixed_view::<M, STATE_DIM>(0, 0) * dx;
    stage
        .factor
        .fixed_view::<M, M>(0, 0)
        .tr_solve_lower_triangular_unchecked_mut(&mut step);
    let mut du = StepForces::zeros();
    for j in 0..M {
        du[slots.index[j]] = -step[j];
    }
    du
}

/// The factored Newton system of one interior-point iteration.
#[derive(Clone, Debug, Default)]
pub(super) struct Riccati {
    stages: Vec<Stage>,
    /// `L^-1 (B_k^T p_{k+1} - g_k)`, one a step (the solve's work buffer).
    offsets: Vec<StepForces>,
}

/// The Newton system was not positive definite (a weight or a cone block was not finite).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct NotPositiveDefinite;

impl Riccati {
    /// Factors the system of `dynamics`, state weights `state_weights` (diagonal of Q) and
    /// force blocks `force_weights` (one a step; only a step's planned entries are read).
    pub fn factor(
        &mut self,
        dynamics: &Dynamics,
        state_weights: &State,
        force_weights: &[Square],
    ) -> Result<(), NotPositiveDefinite> {
        let n = force_weights.len();
        let mut cost_to_go = Square::from_diagonal(state_weights);
        let mut reduction = Square::zeros();
        self.stages.resize(
            n,
            Stage {
                factor: Square::zeros(),
                gain: Square::zeros(),
            },
        );
        for k in (0..n).rev() {
            let size = dynamics.slots[k].size;
            let stage = &mut self.stages[k];
            if size == 0 {
                reduction.fill(0.0);
            } else {
                by_size!(
                    size,
                    factor_step(
                        stage,
                        dynamics,
                        k,
                        &cost_to_go,
                        &force_weights[k],
                        &mut reduction
                    )
                )?;
            }
            if k > 0 {
                dynamics.next_cost_to_go(state_weights, &mut cost_to_go, &reduction);
            }
        }
        Ok(())
    }

    /// The forces `du` of the factored system for the linear terms `g` (one a step; a
    /// swing foot's entries are ignored and its forces come out zero).
    pub fn solve(&mut self, dynamics: &Dynamics, g: &[StepForces], du: &mut [StepForces]) {
        let n = self.stages.len();
        self.offsets.resize(n, StepForces::zeros());
        // Backward: with y = L^-1 (B^T p - g), the step's feedforward is -L^-T y and the
        // cost-to-go's linear term p <- A^T p - Y^T y.
        let mut p = State::zeros();
        for k in (0..n).rev() {
            let slots = &dynamics.slots[k];
            let v = dynamics.pull(k, &p) - g[k];
            let back = if slots.size == 0 {
                State::zeros()
            } else {
                by_size!(
                    slots.size,
                    backward_step(&self.stages[k], slots, &v, &mut self.offsets[k])
                )
            };
            p = dynamics.retreat(&p) - back;
        }
        // Forward: du = -L^-T (y + Y dx).
        let mut dx = State::zeros();
        for (k, du) in du.iter_mut().enumerate().take(n) {
            let slots = &dynamics.slots[k];
            *du = if slots.size == 0 {
                StepForces::zeros()
            } else {
                by_size!(
                    slots.size,
                    forward_step(&self.stages[k], slots, &self.offsets[k], &dx)
                )
            };
            dx = dynamics.advance(&dx) + dynamics.push(k, du);
        }
    }
}

#[cfg(test)]
mod tests {
    //! The recursion against the Newton system written out densely: the states stacked as
    //! `dx = G du`, the Hessian `G^T Q G + R` factored whole.

    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn the_dot_product_is_nalgebras_to_the_bit() {
        fn check<const M: usize>() {
            for seed in 0..50 {
                let a = SVector::<f64, M>::from_fn(|i, _| {
                    ((i * 13 + seed * 7) as f64 * 0.731).sin() * 1e3
                });
                let b = SVector::<f64, M>::from_fn(|i, _| {
                    ((i * 5 + seed * 11) as f64 * 0.417).cos() * 1e-2
                });
                let ours = nalgebra_dot::<M>(
                    a.as_slice().try_into().unwrap(),
                    b.as_slice().try_into().unwrap(),
                );
                assert_eq!(ours.to_bits(), a.dot(&b).to_bits(), "M = {M}, seed {seed}");
            }
        }
        check::<3>();
        check::<6>();
        check::<9>();
        check::<12>();
    }

    #[test]
    fn the_recursion_solves_the_dense_newton_system() {
        let n = 5;
        let dt = 0.02;
        let attitude_rate = Matrix3::new(0.9, 0.3, 0.0, -0.3, 0.9, 0.0, 0.0, 0.0, 1.0) * dt;
        let mut transition = Square::identity();
        transition
            .fixed_view_mut::<3, 3>(0, 6)
            .copy_from(&attitude_rate);
        for i in 0..3 {
            transition[(3 + i, 9 + i)] = dt;
        }
        // Every stance count a step can have, a flight step among them.
        let stance = [
            [true; 4],
            [true, false, false, true],
            [false; 4],
            [false, true, true, true],
            [false, true, false, false],
        ];
        let slots: Vec<Slots> = stance.iter().map(Slots::of).collect();
        let planned = |k: usize, i: usize| stance[k][i / 3];
        let reach: Vec<Reach> = (0..n)
            .map(|k| {
                Reach::from_fn(|i, j| {
                    let value = (((i + 2 * j + 3 * k) % 7) as f64 - 3.0) * 0.01;
                    if planned(k, j) { value } else { 0.0 }
                })
            })
            .collect();
        let dynamics = Dynamics {
            attitude_rate,
            dt,
            reach,
            affine: State::zeros(),
            slots,
        };
        // The structured products are the dense ones.
        let x = State::from_fn(|i, _| (i as f64 * 0.7).cos());
        assert!((dynamics.advance(&x) - transition * x).amax() < 1e-15);
        assert!((dynamics.retreat(&x) - transition.transpose() * x).amax() < 1e-15);
        let m = Square::from_fn(|i, j| ((i * 3 + j * 5) % 11) as f64);
        let m = m + m.transpose();
        assert!((dynamics.sandwich(&m) - transition.transpose() * m * transition).amax() < 1e-12);
        // The in-place update is the composed expression to the bit.
        let weights_q = State::from_fn(|i, _| 0.5 + i as f64);
        let reduction = Square::from_fn(|i, j| ((i + j) as f64 * 0.37).sin());
        let before = Square::from_fn(|i, j| ((i * 7 + j * 3) as f64 * 0.61).cos());
        let before = before + before.transpose();
        let mut p = before;
        dynamics.next_cost_to_go(&weights_q, &mut p, &reduction);
        let composed = Square::from_diagonal(&weights_q) + dynamics.sandwich(&before) - reduction;
        assert!(
            p.iter()
                .zip(composed.iter())
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{p} vs {composed}"
        );
        let weights = State::from_fn(|i, _| 1.0 + i as f64);
        // A swing foot's entries are no unknowns: in the dense system below they decouple
        // (zero columns of B, identity weight, zero linear term) and so come out zero.
        let blocks: Vec<Square> = (0..n)
            .map(|k| {
                let m = Square::from_fn(|i, j| ((i * j + k) % 5) as f64 * 0.1);
                let full = m * m.transpose() + Square::identity() * 0.5;
                Square::from_fn(|i, j| match (planned(k, i), planned(k, j)) {
                    (true, true) => full[(i, j)],
                    _ if i == j => 1.0,
                    _ => 0.0,
                })
            })
            .collect();
        let g: Vec<StepForces> = (0..n)
            .map(|k| {
                StepForces::from_fn(|i, _| {
                    if planned(k, i) {
                        ((i + k) as f64).sin()
                    } else {
                        0.0
                    }
                })
            })
            .collect();
        let mut riccati = Riccati::default();
        riccati
            .factor(&dynamics, &weights, &blocks)
            .expect("factor");
        let mut du = vec![StepForces::zeros(); n];
        riccati.solve(&dynamics, &g, &mut du);

        let m = INPUT_DIM * n;
        let mut stacked = DMatrix::<f64>::zeros(STATE_DIM * n, m);
        for j in 0..n {
            let mut b = Square::zeros();
            b.fixed_rows_mut::<6>(6).copy_from(&dynamics.reach[j]);
            let mut effect = b;
            for k in j + 1..=n {
                stacked
                    .view_mut((STATE_DIM * (k - 1), INPUT_DIM * j), (STATE_DIM, INPUT_DIM))
                    .copy_from(&effect);
                effect = transition * effect;
            }
        }
        let q = DMatrix::from_diagonal(&DVector::from_iterator(
            STATE_DIM * n,
            (0..n).flat_map(|_| weights.iter().copied().collect::<Vec<_>>()),
        ));
        let mut hessian = stacked.transpose() * q * &stacked;
        for (k, block) in blocks.iter().enumerate() {
            let mut view = hessian.view_mut((INPUT_DIM * k, INPUT_DIM * k), (INPUT_DIM, INPUT_DIM));
            view += block;
        }
        let rhs = DVector::from_iterator(m, g.iter().flatten().copied());
        let expected = hessian.cholesky().expect("positive definite").solve(&rhs);
        let got = DVector::from_iterator(m, du.iter().flatten().copied());
        assert!(
            (&got - &expected).amax() < 1e-10 * expected.amax(),
            "{got} vs {expected}"
        );
    }
}
