//! The joint-space mass matrices of a multibody from composite rigid-body inertias
//! (Featherstone's composite-rigid-body algorithm), used when
//! `IntegrationParameters::multibody_composite_mass_matrix` is set (3D only).
//!
//! `update_mass_matrix` sums, over the links, `Jᵀ M J` into the plain matrix and
//! `Jᵀ M_g J + Jᵀ (dt M C)` into the one the free accelerations use (`M_g`: the link's inertia
//! with the gyroscopic derivative, `C`: its Coriolis matrix). Every column of a link's body
//! Jacobian is the motion that one ancestor DoF gives the whole subtree below it: one twist
//! per DoF, seen at each link's centre of mass. So an entry `(r, c)` sums the links below both
//! DoFs, and that sum can be formed once per link, up the tree, instead of once per pair of
//! DoFs and link:
//!
//! - each link's spatial inertia about one reference point (the root's centre of mass, so
//!   that the lever arms stay short in `f32`) is summed into its parent's, leaves first;
//! - each link's Coriolis terms, as wrenches about the same point, one per ancestor DoF, are
//!   summed likewise;
//! - entry `(r, c)`, with `r` the deeper of the two DoFs' links (or the same link), is then
//!   the twist of `r` against the composite inertia of `r`'s link applied to the twist of
//!   `c`, plus the composite Coriolis wrench's work along `r`'s twist; the transposed entry
//!   likewise.
//!
//! Each link's Coriolis matrix is formed by the same recursion as the stock path's, with its
//! eight 3 x 3 products per column folded into three. The matrices are the same sums in
//! another order: equal to rounding, not to the bit, hence an option.

use super::Multibody;
use crate::alloc_prelude::*;
use crate::dynamics::RigidBodySet;
use crate::math::{Real, SPATIAL_DIM};
use crate::utils::{AngularInertiaOps, CrossProduct, CrossProductMatrix, mat_to_na, vect_to_na};
use na::{Matrix3, SMatrix, SVector, Vector3};

type Spatial = SMatrix<Real, SPATIAL_DIM, SPATIAL_DIM>;
/// A twist or a wrench: linear then angular part.
type Twist = [Real; SPATIAL_DIM];

/// A six-term dot product, written out (nalgebra's generic `dot` checks for blocks of eight).
fn dot6(a: &Twist, b: &Twist) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Workspace of the composite assembly, reused from one call to the next.
#[derive(Clone, Debug, Default)]
pub(super) struct CompositeWorkspace {
    /// Per link: the spatial inertia of its subtree about the reference point.
    inertia: Vec<Spatial>,
    /// Per link: `dt` times the gyroscopic derivative of its subtree's inertia tensors (it
    /// acts on angular velocities only, so it needs no lever arm).
    gyroscopic_dt: Vec<Matrix3<Real>>,
    /// Per link and DoF (`link * ndofs + dof`): the subtree's `dt M C` wrench about the
    /// reference point for that DoF; meaningful on the link's ancestor DoFs only.
    coriolis_wrench: Vec<Twist>,
    /// Per DoF: its unit twist, the velocity of the point at the reference and the angular
    /// velocity.
    twists: Vec<Twist>,
    /// Per link: its centre of mass minus the reference point.
    lever: Vec<Vector3<Real>>,
    /// Per link and DoF (`link * ndofs + dof`): the columns of the link's Coriolis matrices
    /// (linear, angular), the stock path's `coriolis_v` and `coriolis_w`; meaningful on the
    /// link's ancestor DoFs only (the stock matrices are zero elsewhere, and nothing here
    /// reads elsewhere). Plain vectors: the stock matrices' column views cost more to make
    /// than their products.
    coriolis_linear: Vec<Vector3<Real>>,
    coriolis_angular: Vec<Vector3<Real>>,
}

/// The spatial inertia about the reference point of a body with per-axis mass `mass` and
/// inertia tensor `inertia` (world frame) whose centre of mass lies at `d` from it: `Xᵀ
/// diag(m, I) X` with `X = [1, -[d]x; 0, 1]`, which maps a twist at the reference point to
/// the velocities of the centre of mass.
fn spatial_inertia(mass: &Vector3<Real>, inertia: &Matrix3<Real>, d: &Vector3<Real>) -> Spatial {
    let cross = d.cross_matrix();
    let m = Matrix3::from_diagonal(mass);
    let m_cross = m * cross;
    let mut out = Spatial::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&m);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m_cross));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cross * m));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(inertia - cross * m_cross));
    out
}

fn twist(linear: &Vector3<Real>, angular: &Vector3<Real>) -> Twist {
    [
        linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
    ]
}

impl Multibody {
    /// Link `i`'s Coriolis matrices (`coriolis_v`, `coriolis_w` of the stock recursion in
    /// `update_mass_matrix`, here the workspace's columns) from its parent's, on the link's
    /// ancestor DoFs, with the products that act on the same column added up first.
    fn update_link_coriolis(&mut self, i: usize, bodies: &RigidBodySet) {
        let ndofs = self.ndofs;
        let link = &self.links[i];
        let rb = &bodies[link.rigid_body];
        let angvel = vect_to_na(rb.vels.angvel);
        let ws = &mut self.composite;
        let own = i * ndofs;
        if i != 0 {
            let parent_id = link.parent_internal_id;
            let parent_link = &self.links[parent_id];
            let parent_w = vect_to_na(bodies[parent_link.rigid_body].vels.angvel).gcross_matrix();
            let shift_cross_tr = vect_to_na(link.shift02).gcross_matrix_tr();
            let joint_linvel = link.joint_velocity.linvel;
            // JDot (twice: two identical terms), JDot/u * qdot, and the parent's spin of
            // the lever.
            let on_parent_w = vect_to_na(rb.vels.angvel.gcross(link.shift02) + 2.0 * joint_linvel)
                .gcross_matrix_tr()
                + vect_to_na(joint_linvel).gcross_matrix_tr()
                + parent_w * shift_cross_tr;
            let joint_spin = vect_to_na(link.joint_velocity.angvel).gcross_matrix();
            let parent = parent_id * ndofs;
            let parent_j = &self.body_jacobians[parent_id];
            for col in self.ancestor_dofs[parent_id].iter().cloned().flatten() {
                let parent_cv = ws.coriolis_linear[parent + col];
                let parent_cw = ws.coriolis_angular[parent + col];
                let parent_jw = parent_j.fixed_view::<3, 1>(3, col);
                ws.coriolis_linear[own + col] =
                    parent_cv + shift_cross_tr * parent_cw + on_parent_w * parent_jw;
                ws.coriolis_angular[own + col] = parent_cw - joint_spin * parent_jw;
            }
            let ndofs_joint = link.joint.ndofs();
            if link.joint.kinematic {
                // The stock matrices leave a kinematic joint's own columns zero.
                for col in link.assembly_id..link.assembly_id + ndofs_joint {
                    ws.coriolis_linear[own + col] = Vector3::zeros();
                    ws.coriolis_angular[own + col] = Vector3::zeros();
                }
            } else {
                let mut tmp = SMatrix::<Real, SPATIAL_DIM, SPATIAL_DIM>::zeros();
                let mut joint_j = tmp.columns_mut(0, ndofs_joint);
                link.joint.jacobian(
                    &(parent_link.local_to_world.rotation * link.joint.data.local_frame1.rotation),
                    &mut joint_j,
                );
                for k in 0..ndofs_joint {
                    let col = link.assembly_id + k;
                    let j = joint_j.column(k);
                    let (j_v, j_w) = (j.fixed_rows::<3>(0), j.fixed_rows::<3>(3));
                    ws.coriolis_linear[own + col] = parent_w * j_v * 2.0;
                    ws.coriolis_angular[own + col] = parent_w * j_w;
                }
            }
        } else {
            for col in self.ancestor_dofs[i].iter().cloned().flatten() {
                ws.coriolis_linear[own + col] = Vector3::zeros();
                ws.coriolis_angular[own + col] = Vector3::zeros();
            }
        }
        let shift_cross_tr = vect_to_na(link.shift23).gcross_matrix_tr();
        let on_w = vect_to_na(rb.vels.angvel.gcross(link.shift23)).gcross_matrix_tr()
            + angvel.gcross_matrix() * shift_cross_tr;
        let j = &self.body_jacobians[i];
        for col in self.ancestor_dofs[i].iter().cloned().flatten() {
            let add = shift_cross_tr * ws.coriolis_angular[own + col]
                + on_w * j.fixed_view::<3, 1>(3, col);
            ws.coriolis_linear[own + col] += add;
        }
    }

    /// Adds `Jᵀ M J` over the links to `augmented_mass` and `Jᵀ M_g J + Jᵀ (dt M C)` to
    /// `acc_augmented_mass`, by composite inertias (module documentation), forming each
    /// link's Coriolis matrices on the way. Needs this step's body Jacobians.
    pub(super) fn add_composite_mass_matrices(&mut self, dt: Real, bodies: &RigidBodySet) {
        let nlinks = self.links.len();
        let ndofs = self.ndofs;
        self.composite.inertia.resize(nlinks, Spatial::zeros());
        self.composite
            .gyroscopic_dt
            .resize(nlinks, Matrix3::zeros());
        self.composite.lever.resize(nlinks, Vector3::zeros());
        self.composite
            .coriolis_wrench
            .resize(nlinks * ndofs, [0.0; SPATIAL_DIM]);
        self.composite.twists.resize(ndofs, [0.0; SPATIAL_DIM]);
        for columns in [
            &mut self.composite.coriolis_linear,
            &mut self.composite.coriolis_angular,
        ] {
            columns.resize(nlinks * ndofs, Vector3::zeros());
        }

        // Each link's own terms, about the root's centre of mass, and each DoF's twist.
        for i in 0..nlinks {
            self.update_link_coriolis(i, bodies);
            let ws = &mut self.composite;
            let link = &self.links[i];
            let rb = &bodies[link.rigid_body];
            ws.lever[i] = if i == 0 {
                Vector3::zeros()
            } else {
                // The same offsets the body Jacobians are built from.
                ws.lever[link.parent_internal_id]
                    + vect_to_na(link.shift02)
                    + vect_to_na(link.shift23)
            };
            let d = ws.lever[i];
            let mass = vect_to_na(rb.mprops.effective_mass());
            let rb_inertia = rb.mprops.effective_angular_inertia().into_matrix();
            let gyroscopic = super::gyroscopic_derivative(rb, rb_inertia);
            let inertia = mat_to_na(rb_inertia);
            ws.inertia[i] = spatial_inertia(&mass, &inertia, &d);
            ws.gyroscopic_dt[i] = mat_to_na(gyroscopic * dt);

            let coriolis_v = &ws.coriolis_linear[i * ndofs..(i + 1) * ndofs];
            let coriolis_w = &ws.coriolis_angular[i * ndofs..(i + 1) * ndofs];
            let wrenches = &mut ws.coriolis_wrench[i * ndofs..(i + 1) * ndofs];
            for col in self.ancestor_dofs[i].iter().cloned().flatten() {
                let force = coriolis_v[col].component_mul(&mass) * dt;
                let torque = inertia * coriolis_w[col] * dt + d.cross(&force);
                wrenches[col] = twist(&force, &torque);
            }
            let jacobian = &self.body_jacobians[i];
            for col in link.assembly_id..link.assembly_id + link.joint.ndofs() {
                let j = jacobian.column(col);
                let angular = Vector3::new(j[3], j[4], j[5]);
                let linear = Vector3::new(j[0], j[1], j[2]) + d.cross(&angular);
                ws.twists[col] = twist(&linear, &angular);
            }
        }

        // Leaves first (links are stored parents first): every link's subtree into its
        // parent's. A parent's ancestor DoFs are its child's minus the child's own joint.
        let ws = &mut self.composite;
        for i in (1..nlinks).rev() {
            let parent = self.links[i].parent_internal_id;
            let (inertia, gyroscopic) = (ws.inertia[i], ws.gyroscopic_dt[i]);
            ws.inertia[parent] += inertia;
            ws.gyroscopic_dt[parent] += gyroscopic;
            for col in self.ancestor_dofs[parent].iter().cloned().flatten() {
                let child = ws.coriolis_wrench[i * ndofs + col];
                let sum = &mut ws.coriolis_wrench[parent * ndofs + col];
                sum.iter_mut().zip(child).for_each(|(s, x)| *s += x);
            }
        }

        // Entry (r, c) for every DoF r of a link and every ancestor DoF c of it (its own
        // included): the link's subtree is the set of links below both.
        let augmented = self.augmented_mass.as_mut_slice();
        let acc_augmented = self.acc_augmented_mass.as_mut_slice();
        for n in 0..nlinks {
            let link = &self.links[n];
            let own = link.assembly_id..link.assembly_id + link.joint.ndofs();
            let inertia = &ws.inertia[n];
            let gyroscopic = &ws.gyroscopic_dt[n];
            let wrenches = &ws.coriolis_wrench[n * ndofs..(n + 1) * ndofs];
            for r in own.clone() {
                let twist_r = &ws.twists[r];
                let omega_r = Vector3::new(twist_r[3], twist_r[4], twist_r[5]);
                let inertia_twist_r: Twist = (inertia * SVector::from(*twist_r)).into();
                let gyro_tr_omega_r = gyroscopic.tr_mul(&omega_r);
                let gyro_omega_r = gyroscopic * omega_r;
                for c in self.ancestor_dofs[n].iter().cloned().flatten() {
                    let twist_c = &ws.twists[c];
                    let omega_c = Vector3::new(twist_c[3], twist_c[4], twist_c[5]);
                    let plain = dot6(&inertia_twist_r, twist_c);
                    // Column-major entries (r, c) and (c, r), one bounds check each.
                    let (rc, cr) = (c * ndofs + r, r * ndofs + c);
                    augmented[rc] += plain;
                    acc_augmented[rc] +=
                        plain + gyro_tr_omega_r.dot(&omega_c) + dot6(twist_r, &wrenches[c]);
                    if !own.contains(&c) {
                        augmented[cr] += plain;
                        acc_augmented[cr] +=
                            plain + omega_c.dot(&gyro_omega_r) + dot6(twist_c, &wrenches[r]);
                    }
                }
            }
        }
    }
}
