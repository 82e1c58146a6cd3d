//! The vectors of the free-velocity energy guard, kept between steps (patch item 7).
//!
//! `update_acceleration` runs the guard whenever a joint moves faster than `1e-3 / dt`
//! (1 rad/s at 1 ms: any swinging leg), and the guard built its seven vectors anew each
//! time: the generalized forces' two snapshots, their copies in the kinematic-reduced
//! ordering, and two matrix-vector products. These buffers hold them instead; the values
//! and the order of every operation are the stock guard's.

use crate::math::DVector;

/// The energy guard's vectors, each of length `ndofs` once fitted.
#[derive(Clone, Debug)]
pub(super) struct EnergyGuardScratch {
    /// The generalized forces that derive from positions or external inputs.
    pub pos_forces: DVector,
    /// All the generalized forces, before the solve.
    pub gen_forces: DVector,
    /// The velocities, forces and position forces in the kinematic-reduced ordering.
    pub v: DVector,
    pub f: DVector,
    pub f_pos: DVector,
    /// The accelerations in that ordering, and the mass matrix times them and times `v`.
    pub a: DVector,
    pub m_a: DVector,
    pub m_v: DVector,
}

impl EnergyGuardScratch {
    /// Empty vectors: nothing allocated until the first `fit`.
    pub fn empty() -> Self {
        let empty = || DVector::zeros(0);
        Self {
            pos_forces: empty(),
            gen_forces: empty(),
            v: empty(),
            f: empty(),
            f_pos: empty(),
            a: empty(),
            m_a: empty(),
            m_v: empty(),
        }
    }

    /// Sizes every vector to `ndofs`, allocating only when the size changed.
    pub fn fit(&mut self, ndofs: usize) {
        for vector in [
            &mut self.pos_forces,
            &mut self.gen_forces,
            &mut self.v,
            &mut self.f,
            &mut self.f_pos,
            &mut self.a,
            &mut self.m_a,
            &mut self.m_v,
        ] {
            if vector.len() != ndofs {
                *vector = DVector::zeros(ndofs);
            }
        }
    }
}
