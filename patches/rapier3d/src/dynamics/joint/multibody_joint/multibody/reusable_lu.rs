//! An LU factorisation of the augmented mass matrix that keeps its storage (patch item 7).
//!
//! `update_mass_matrix` factors two matrices at every step. nalgebra's `LU::new` takes its
//! matrix by value and builds a new permutation sequence, so each factorisation cloned the
//! matrix and allocated twice. `ReusableLu` copies the matrix into storage it keeps and
//! records its row swaps in a vector it keeps, so that once the dimension is stable a
//! factorisation allocates nothing. The arithmetic is nalgebra's, operation for operation
//! (the same pivot search, the same `gauss_step`s, the same triangular solves), so factors
//! and solutions are the same to the bit.

use crate::alloc_prelude::*;
use crate::math::Real;
use na::constraint::{SameNumberOfRows, ShapeConstraint};
use na::{DMatrix, Dim, Dyn, Matrix, StorageMut};

/// LU decomposition with partial (row) pivoting whose buffers outlive each factorisation.
#[derive(Clone, Debug, Default)]
pub struct ReusableLu {
    /// `L` (unit diagonal, not stored) and `U`, packed as nalgebra packs them.
    lu: DMatrix<Real>,
    /// The row swaps `(i, pivot)` of the factorisation, in order.
    swaps: Vec<(usize, usize)>,
}

impl ReusableLu {
    /// Factors the leading `dim x dim` block of `matrix`, reusing this value's storage.
    pub fn factor_leading_block(&mut self, matrix: &DMatrix<Real>, dim: usize) {
        if self.lu.shape() != (dim, dim) {
            self.lu = DMatrix::zeros(dim, dim);
        }
        // Column by column as slices (patch item 10), where `copy_from` copied entry by entry.
        let rows = matrix.nrows();
        for (j, column) in self
            .lu
            .as_mut_slice()
            .chunks_exact_mut(dim.max(1))
            .enumerate()
        {
            column.copy_from_slice(&matrix.as_slice()[j * rows..j * rows + dim]);
        }
        self.swaps.clear();

        // nalgebra's `LU::new`, step for step.
        for i in 0..dim {
            let piv = self.lu.view_range(i.., i).icamax() + i;
            let diag = self.lu[(piv, i)];

            if diag == 0.0 {
                // No non-zero entries on this column.
                continue;
            }

            if piv != i {
                self.swaps.push((i, piv));
                self.lu.columns_range_mut(..i).swap_rows(i, piv);
                na::linalg::gauss_step_swap(&mut self.lu, diag, i, piv);
            } else {
                na::linalg::gauss_step(&mut self.lu, diag, i);
            }
        }
    }

    /// Writes `A⁻¹ e_dof` into column `dof` of `out` for every DoF with `wanted[dof]`: for
    /// each, the very numbers `solve_mut` gives for the unit vector (patch item 9).
    ///
    /// The unit vectors are solved four at a time, one per lane of a row of four: every lane
    /// goes through nalgebra's operations in nalgebra's order (the row swaps, then the unit
    /// lower triangle, whose `x[i] / 1` is `x[i]`, then the upper triangle with its
    /// divisions), and the `axpy(-c, x, 1)` of each column update, `(-c · x) · 1 + 1 · y`,
    /// is `y - c · x` to the bit, so each lane's result is its own solve's (with finite
    /// factors: the lower triangle's columns above the lanes' first unit entry, which
    /// change no bit of finite numbers, are skipped). The rows of four
    /// are what the compiler packs into one instruction per operation, where a single
    /// column's updates, a few entries long, stay scalar. A zero pivot of the upper triangle
    /// stops every lane where nalgebra stops each solve (the pivot is the matrix's, not the
    /// right-hand side's): the same garbage.
    pub fn solve_unit_columns(&self, wanted: &[bool], out: &mut DMatrix<Real>) {
        const LANES: usize = 4;
        /// Largest dimension solved in a stack buffer; larger ones solve column by column.
        const STACK_DIM: usize = 64;
        let n = self.lu.nrows();
        assert!(
            out.nrows() == n && wanted.len() <= n.min(out.ncols()),
            "unit solve dimension mismatch."
        );
        let mut dofs = (0..wanted.len()).filter(|&dof| wanted[dof]);
        if n > STACK_DIM {
            for dof in dofs {
                let mut column = out.column_mut(dof);
                column.fill(0.0);
                column[dof] = 1.0;
                self.solve_mut(&mut column);
            }
            return;
        }
        let lu = self.lu.as_slice();
        let mut buffer = [[0.0 as Real; LANES]; STACK_DIM];
        let rows = &mut buffer[..n];
        loop {
            // The next (up to) four wanted DoFs, without a list of them.
            // (The lanes come first in the zip, so that no fifth DoF is drawn and lost.)
            let mut group = [0usize; LANES];
            let len = group
                .iter_mut()
                .zip(dofs.by_ref())
                .map(|(lane, dof)| *lane = dof)
                .count();
            if len == 0 {
                return;
            }
            let group = &group[..len];
            rows.fill([0.0; LANES]);
            for (lane, &dof) in group.iter().enumerate() {
                rows[dof][lane] = 1.0;
            }
            for &(i, piv) in &self.swaps {
                rows.swap(i, piv);
            }
            // Above the first unit entry every lane holds +0, so the lower triangle's first
            // columns would subtract +0 times their entries (a signed zero) from the +0s and
            // ones below: no bit changes while the factors are finite. They are skipped.
            let first = rows
                .iter()
                .position(|row| row.iter().any(|&x| x != 0.0))
                .unwrap_or(n);
            for i in first..n.saturating_sub(1) {
                let coeff = rows[i];
                let below = &lu[i * n + i + 1..(i + 1) * n];
                for (row, &l) in rows[i + 1..].iter_mut().zip(below) {
                    for lane in 0..LANES {
                        row[lane] -= coeff[lane] * l;
                    }
                }
            }
            for i in (0..n).rev() {
                let diag = lu[i * n + i];
                if diag == 0.0 {
                    break;
                }
                for lane in 0..LANES {
                    rows[i][lane] /= diag;
                }
                let coeff = rows[i];
                let above = &lu[i * n..i * n + i];
                for (row, &u) in rows[..i].iter_mut().zip(above) {
                    for lane in 0..LANES {
                        row[lane] -= coeff[lane] * u;
                    }
                }
            }
            for (lane, &dof) in group.iter().enumerate() {
                let mut column = out.column_mut(dof);
                for (x, row) in column.iter_mut().zip(rows.iter()) {
                    *x = row[lane];
                }
            }
        }
    }

    /// The packed factors, as nalgebra's `LU::lu_internal` gives them.
    pub fn packed_factors(&self) -> &DMatrix<Real> {
        &self.lu
    }

    /// Solves `A x = b` in place for every column of `b`, as nalgebra's `LU::solve_mut` does;
    /// `false` if `A` is singular (then `b` holds garbage).
    pub fn solve_mut<R2: Dim, C2: Dim, S2>(&self, b: &mut Matrix<Real, R2, C2, S2>) -> bool
    where
        S2: StorageMut<Real, R2, C2>,
        ShapeConstraint: SameNumberOfRows<R2, Dyn>,
    {
        assert_eq!(
            self.lu.nrows(),
            b.nrows(),
            "LU solve matrix dimension mismatch."
        );
        for &(i, piv) in &self.swaps {
            b.swap_rows(i, piv);
        }
        let _ = self.lu.solve_lower_triangular_with_diag_mut(b, 1.0);
        self.lu.solve_upper_triangular_mut(b)
    }
}

#[cfg(test)]
mod test {
    use super::ReusableLu;
    use crate::alloc_prelude::*;
    use crate::math::Real;
    use na::{DMatrix, DVector, LU};

    /// A deterministic pseudo-random matrix (no `rand` in the engine's test dependencies).
    fn scrambled(n: usize, seed: u32) -> DMatrix<Real> {
        let mut state = seed.wrapping_mul(2_654_435_761).wrapping_add(12345);
        DMatrix::from_fn(n, n, |_, _| {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state % 20_000) as Real / 1000.0 - 10.0
        })
    }

    fn bits(m: &DMatrix<Real>) -> Vec<u32> {
        m.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn same_factors_and_solutions_as_nalgebra_to_the_bit() {
        let mut lu = ReusableLu::default();
        // Several sizes in a row, so the storage is both resized and reused; the seeds give
        // matrices that need row swaps, and one has a zero column.
        for (n, seed) in [(18, 1), (18, 2), (6, 3), (18, 4), (1, 5), (9, 6)] {
            let mut a = scrambled(n, seed);
            if seed == 4 {
                a.column_mut(7).fill(0.0);
            }
            // Factor the leading block of a larger matrix, as with kinematic DoFs.
            let mut padded = DMatrix::from_element(n + 2, n + 2, 99.0);
            padded.view_mut((0, 0), (n, n)).copy_from(&a);

            lu.factor_leading_block(&padded, n);
            let reference = LU::new(a.clone());
            assert_eq!(bits(lu.packed_factors()), bits(reference.lu_internal()));

            let rhs = DVector::from_fn(n, |i, _| i as Real - 3.5);
            let mut ours = DMatrix::from_column_slice(n, 1, rhs.as_slice());
            let mut theirs = ours.clone();
            let ok_ours = lu.solve_mut(&mut ours);
            let ok_theirs = reference.solve_mut(&mut theirs);
            assert_eq!(ok_ours, ok_theirs);
            assert_eq!(bits(&ours), bits(&theirs));
            if seed != 4 {
                assert!(ok_ours);
                let residual =
                    (&a * &ours - DMatrix::from_column_slice(n, 1, rhs.as_slice())).amax();
                assert!(residual < 1e-3, "residual {residual}");
            }
        }
        // A second factorisation of the same size reuses both buffers.
        same_unit_columns_as_solves_to_the_bit();
        let a = scrambled(18, 7);
        lu.factor_leading_block(&a, 18);
        let (storage, swaps) = (lu.packed_factors().as_ptr(), lu.swaps.as_ptr());
        assert!(!lu.swaps.is_empty(), "the test matrix needs row swaps");
        lu.factor_leading_block(&scrambled(18, 8), 18);
        assert_eq!(storage, lu.packed_factors().as_ptr());
        assert_eq!(swaps, lu.swaps.as_ptr());
    }

    /// `solve_unit_columns` against `solve_mut` of each unit vector, bit for bit: groups of
    /// four and a part group, row swaps, a zero pivot (garbage, but nalgebra's garbage), and
    /// a system above the stack buffer.
    fn same_unit_columns_as_solves_to_the_bit() {
        let mut lu = ReusableLu::default();
        for (n, seed, dofs) in [
            (18, 11, vec![6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
            (18, 12, vec![0, 5, 17]),
            (9, 13, (0..9).collect()),
            (70, 14, vec![1, 40, 69]),
        ] {
            for zero_column in [None, Some(n / 2)] {
                let mut a = scrambled(n, seed);
                if let Some(c) = zero_column {
                    a.column_mut(c).fill(0.0);
                }
                lu.factor_leading_block(&a, n);
                let mut batched = DMatrix::from_element(n, n, 5.0);
                let wanted: Vec<bool> = (0..n).map(|d| dofs.contains(&d)).collect();
                lu.solve_unit_columns(&wanted, &mut batched);
                for &dof in &dofs {
                    let mut single = DMatrix::zeros(n, 1);
                    single[dof] = 1.0;
                    lu.solve_mut(&mut single);
                    assert_eq!(
                        bits(&DMatrix::from_column_slice(
                            n,
                            1,
                            batched.column(dof).as_slice()
                        )),
                        bits(&single),
                        "n {n}, dof {dof}, zero column {zero_column:?}"
                    );
                }
            }
        }
    }
}
