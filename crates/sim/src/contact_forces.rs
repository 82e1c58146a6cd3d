//! Ground reaction forces on the robot's parts, rebuilt from the solver's contact impulses.
//!
//! Rapier reports the impulses of the last step per contact point: the normal impulse along
//! the manifold normal and two tangent impulses in the deterministic basis
//! `t1 = orthonormal(-n)`, `t2 = -n x t1` its solver uses. Multibody contacts always report
//! their friction impulses. Force = impulse / dt.

use nalgebra::Vector3;
use rapier3d::geometry::{ColliderHandle, NarrowPhase};
use rapier3d::utils::OrthonormalBasis;

use crate::convert::to_na;

/// Force of the ground on `part`, and whether any contact point carried load, summed over the
/// pairs between `ground` and each collider of `part`.
pub(crate) fn ground_force_on(
    narrow_phase: &NarrowPhase,
    ground: ColliderHandle,
    part: &[ColliderHandle],
    dt: f64,
) -> (Vector3<f64>, bool) {
    let mut force = Vector3::zeros();
    let mut loaded = false;
    for &collider in part {
        let Some(pair) = narrow_phase.contact_pair(ground, collider) else {
            continue;
        };
        // The formula gives the force on collider2's body; flip it when the part is collider1.
        let sign = if pair.collider2 == collider {
            1.0
        } else {
            -1.0
        };
        for manifold in pair.solver_manifolds() {
            let n = manifold.data.normal;
            let t1 = (-n).orthonormal_vector();
            let t2 = (-n).cross(t1);
            for point in &manifold.points {
                let c = &point.data;
                if c.impulse > 0.0 {
                    loaded = true;
                }
                let impulse =
                    n * c.impulse - (t1 * c.tangent_impulse[0] + t2 * c.tangent_impulse[1]);
                force += sign * to_na(impulse) / dt;
            }
        }
    }
    (force, loaded)
}
