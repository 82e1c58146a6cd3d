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
        self.lu.copy_from(&matrix.view((0, 0), (dim, dim)));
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
        let a = scrambled(18, 7);
        lu.factor_leading_block(&a, 18);
        let (storage, swaps) = (lu.packed_factors().as_ptr(), lu.swaps.as_ptr());
        assert!(!lu.swaps.is_empty(), "the test matrix needs row swaps");
        lu.factor_leading_block(&scrambled(18, 8), 18);
        assert_eq!(storage, lu.packed_factors().as_ptr());
        assert_eq!(swaps, lu.swaps.as_ptr());
    }
}
