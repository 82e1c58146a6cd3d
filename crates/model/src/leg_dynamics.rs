//! Rigid-body dynamics of one leg on a base held still: the joint-space mass matrix and the
//! gravity torque. They give the torque that moves a free limb, `tau_free = M(q) qddot + g(q)`,
//! which the Cartesian CoT reconstruction adds to `J^T F` (Coriolis and base-motion terms
//! are neglected there; their size is measured by the test that compares both CoT paths).

use nalgebra::{Matrix3, Vector3};

use crate::composite::leg_link_frames;
use crate::leg::Leg;
use crate::robot_model::RobotModel;

/// One link of a leg placed at `q`: the joint index it moves with (0 hip, 1 thigh, 2 calf
/// and foot), its mass, its centre of mass (base frame) and its inertia in base axes.
type PlacedLegLink = (usize, f64, Vector3<f64>, Matrix3<f64>);

/// A leg at `q`: its joint axes (base frame, origin and direction) and its links with mass.
/// The link frames are computed once for both.
struct PlacedLeg {
    axes: [(Vector3<f64>, Vector3<f64>); 3],
    links: [Option<PlacedLegLink>; 4],
}

impl PlacedLeg {
    fn new(model: &RobotModel, leg: Leg, q: &[f64; 3]) -> Self {
        let frames = leg_link_frames(model, leg, q);
        let axes = [
            (frames[0].0, frames[0].1 * Vector3::x()),
            (frames[1].0, frames[1].1 * Vector3::y()),
            (frames[2].0, frames[2].1 * Vector3::y()),
        ];
        let links = std::array::from_fn(|k| {
            model.leg_part(leg, k).map(|link| {
                let (origin, rotation) = frames[k];
                let r = rotation.matrix();
                (
                    k.min(2),
                    link.mass,
                    origin + r * link.com,
                    r * link.inertia * r.transpose(),
                )
            })
        });
        Self { axes, links }
    }

    fn links(&self) -> impl Iterator<Item = &PlacedLegLink> {
        self.links.iter().flatten()
    }
}

/// Linear and angular Jacobians of a link moved by joints `0..=last`, at point `p`.
fn link_jacobians(
    axes: &[(Vector3<f64>, Vector3<f64>); 3],
    last: usize,
    p: &Vector3<f64>,
) -> (Matrix3<f64>, Matrix3<f64>) {
    let mut jv = Matrix3::zeros();
    let mut jw = Matrix3::zeros();
    for (j, (origin, axis)) in axes.iter().enumerate().take(last + 1) {
        jv.set_column(j, &axis.cross(&(p - origin)));
        jw.set_column(j, axis);
    }
    (jv, jw)
}

/// Joint-space mass matrix of `leg` at `q`, kg m^2.
pub fn leg_mass_matrix(model: &RobotModel, leg: Leg, q: &[f64; 3]) -> Matrix3<f64> {
    let placed = PlacedLeg::new(model, leg, q);
    let mut m = Matrix3::zeros();
    for &(last, mass, com, inertia) in placed.links() {
        let (jv, jw) = link_jacobians(&placed.axes, last, &com);
        m += mass * jv.transpose() * jv + jw.transpose() * inertia * jw;
    }
    m
}

/// Joint torque that holds `leg` still at `q` against gravity `gravity_base` (base frame).
pub fn leg_gravity_torque(
    model: &RobotModel,
    leg: Leg,
    q: &[f64; 3],
    gravity_base: &Vector3<f64>,
) -> Vector3<f64> {
    let placed = PlacedLeg::new(model, leg, q);
    let mut tau = Vector3::zeros();
    for &(last, mass, com, _) in placed.links() {
        let (jv, _) = link_jacobians(&placed.axes, last, &com);
        tau -= jv.transpose() * (mass * gravity_base);
    }
    tau
}

/// Coriolis and centrifugal torque `C(q, qdot) qdot = Mdot qdot - 1/2 d(qdot^T M qdot)/dq` of
/// `leg`, with the derivatives of M taken by central differences.
pub fn leg_coriolis_torque(
    model: &RobotModel,
    leg: Leg,
    q: &[f64; 3],
    qdot: &Vector3<f64>,
) -> Vector3<f64> {
    const H: f64 = 1e-6;
    let mut m_dot = Matrix3::zeros();
    let mut gradient = Vector3::zeros();
    for j in 0..3 {
        let (mut a, mut b) = (*q, *q);
        a[j] += H;
        b[j] -= H;
        let dm = (leg_mass_matrix(model, leg, &a) - leg_mass_matrix(model, leg, &b)) / (2.0 * H);
        m_dot += dm * qdot[j];
        gradient[j] = qdot.dot(&(dm * qdot));
    }
    m_dot * qdot - 0.5 * gradient
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_matrix_is_symmetric_positive_definite_and_gravity_torque_is_the_potential_gradient() {
        let model = RobotModel::aliengo().expect("model");
        let g = Vector3::new(0.3, -0.1, -1.6);
        for leg in Leg::ALL {
            let q = [0.2, 0.8, -1.5];
            let m = leg_mass_matrix(&model, leg, &q);
            assert!((m - m.transpose()).norm() < 1e-12);
            assert!(m.symmetric_eigenvalues().iter().all(|&e| e > 0.0));
            // g(q) = dV/dq with V = -sum m_i g . c_i(q): check by central differences.
            let potential = |q: &[f64; 3]| -> f64 {
                PlacedLeg::new(&model, leg, q)
                    .links()
                    .map(|(_, mass, com, _)| -mass * g.dot(com))
                    .sum()
            };
            let tau = leg_gravity_torque(&model, leg, &q, &g);
            for j in 0..3 {
                let (mut a, mut b) = (q, q);
                a[j] += 1e-6;
                b[j] -= 1e-6;
                let fd = (potential(&a) - potential(&b)) / 2e-6;
                assert!(
                    (fd - tau[j]).abs() < 1e-7,
                    "{leg:?} joint {j}: {fd} vs {}",
                    tau[j]
                );
            }
        }
    }

    #[test]
    fn kinetic_energy_from_the_mass_matrix_matches_the_links() {
        // 1/2 qdot^T M qdot equals the sum of link kinetic energies from finite-difference velocities.
        let model = RobotModel::aliengo().expect("model");
        let q = [0.3, 0.6, -1.2];
        let qdot = Vector3::new(0.7, -1.1, 2.0);
        let m = leg_mass_matrix(&model, Leg::LF, &q);
        let h = 1e-6;
        let step = |s: f64| [q[0] + s * qdot[0], q[1] + s * qdot[1], q[2] + s * qdot[2]];
        let (ahead, behind) = (
            PlacedLeg::new(&model, Leg::LF, &step(h)),
            PlacedLeg::new(&model, Leg::LF, &step(-h)),
        );
        let placed = PlacedLeg::new(&model, Leg::LF, &q);
        let mut kinetic = 0.0;
        for ((&(last, mass, _, inertia), ahead), behind) in
            placed.links().zip(ahead.links()).zip(behind.links())
        {
            let v = (ahead.2 - behind.2) / (2.0 * h);
            let (_, jw) = link_jacobians(&placed.axes, last, &Vector3::zeros());
            let w = jw * qdot;
            kinetic += 0.5 * mass * v.norm_squared() + 0.5 * w.dot(&(inertia * w));
        }
        assert!((0.5 * qdot.dot(&(m * qdot)) - kinetic).abs() < 1e-8);
    }
}
