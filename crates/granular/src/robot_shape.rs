//! The robot as the particles see it: the belly shell (its convex hull, as face planes), the
//! trunk box, the thighs and calves as capsules around their URDF boxes, and the foot
//! spheres, each fixed to one link frame of [`crate::floating_base`].

use glissade_model::urdf_rs;
use nalgebra::Vector3;

use crate::face_grid::FaceGrid;
use crate::floating_base::LinkPose;
use glissade_model::composite::TRUNK_PART;
use glissade_model::leg::Leg;
use glissade_model::robot_model::{RobotModel, TRUNK_LINK};

/// One convex collision shape in its link frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Sphere of `radius` at `centre`.
    Sphere {
        /// Centre, link frame, m.
        centre: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// Segment `a`-`b` swept by a sphere of `radius`.
    Capsule {
        /// One end, link frame, m.
        a: Vector3<f64>,
        /// The other end, m.
        b: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// Box of half extents `half` centred at `centre`, link axes.
    Cuboid {
        /// Centre, m.
        centre: Vector3<f64>,
        /// Half extents, m.
        half: Vector3<f64>,
    },
    /// Convex polyhedron: the inside is `n . x <= c` for every face `(n, c)`.
    Convex {
        /// Outward face normals and offsets.
        faces: Vec<(Vector3<f64>, f64)>,
        /// Vertices (for support queries), m.
        vertices: Vec<Vector3<f64>>,
        /// Lower corner of the vertices' bounding box, m.
        lo: Vector3<f64>,
        /// Upper corner, m.
        hi: Vector3<f64>,
        /// The faces listed per cell of a grid around the hull, for [`Shape::touch`].
        face_grid: FaceGrid,
    },
}

/// A sphere touching a shape: how deep, along which normal, where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touch {
    /// Overlap, m.
    pub overlap: f64,
    /// Unit normal from the shape towards the sphere, world.
    pub normal: Vector3<f64>,
    /// Radius of curvature of the shape at the contact (infinite for flat faces), m.
    pub curvature_radius: f64,
}

impl Shape {
    /// The contact of a sphere (`centre` world, `radius`) with this shape at `pose`.
    pub fn touch(&self, pose: &LinkPose, centre: &Vector3<f64>, radius: f64) -> Option<Touch> {
        let local = pose.rotation.inverse() * (centre - pose.origin);
        let (overlap, normal_local, curvature) = match self {
            Shape::Sphere {
                centre: c,
                radius: a,
            } => {
                let d = local - c;
                let dist = d.norm();
                (a + radius - dist, d / dist, *a)
            }
            Shape::Capsule { a, b, radius: r } => {
                let ab = b - a;
                let t = ((local - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                let d = local - (a + t * ab);
                let dist = d.norm();
                (r + radius - dist, d / dist, *r)
            }
            Shape::Cuboid { centre: c, half } => {
                let y = local - c;
                let clamped = Vector3::from_fn(|k, _| y[k].clamp(-half[k], half[k]));
                let d = y - clamped;
                let dist = d.norm();
                if dist > 0.0 {
                    (radius - dist, d / dist, f64::INFINITY)
                } else {
                    // Centre inside: leave through the nearest face.
                    let (k, depth) = (0..3)
                        .map(|k| (k, half[k] - y[k].abs()))
                        .min_by(|a, b| a.1.total_cmp(&b.1))
                        .unwrap_or((2, 0.0));
                    let mut n = Vector3::zeros();
                    n[k] = y[k].signum();
                    (radius + depth, n, f64::INFINITY)
                }
            }
            Shape::Convex {
                faces, face_grid, ..
            } => {
                // Signed distance to the hull (exact inside; outside, the largest face
                // distance, which on a smooth hull of many faces is close to it).
                let (n, s) = face_grid.farthest(faces, &local)?;
                (radius - s, n, f64::INFINITY)
            }
        };
        if overlap <= 0.0 || !overlap.is_finite() || !normal_local.iter().all(|v| v.is_finite()) {
            return None;
        }
        Some(Touch {
            overlap,
            normal: pose.rotation * normal_local,
            curvature_radius: curvature,
        })
    }

    /// Largest extent of the shape along the world direction `d` (unit) at `pose`: the
    /// support function, m.
    pub fn support(&self, pose: &LinkPose, d: &Vector3<f64>) -> f64 {
        let dl = pose.rotation.inverse() * d;
        let local = match self {
            Shape::Sphere { centre, radius } => centre.dot(&dl) + radius,
            Shape::Capsule { a, b, radius } => a.dot(&dl).max(b.dot(&dl)) + radius,
            Shape::Cuboid { centre, half } => {
                centre.dot(&dl) + (0..3).map(|k| half[k] * dl[k].abs()).sum::<f64>()
            }
            Shape::Convex { vertices, .. } => vertices
                .iter()
                .map(|v| v.dot(&dl))
                .fold(f64::NEG_INFINITY, f64::max),
        };
        local + pose.origin.dot(d)
    }

    /// Whether a sphere at `centre` (world) with `radius` could touch the shape: a cheap
    /// local bounding-box test, then the exact one.
    pub fn within(&self, pose: &LinkPose, centre: &Vector3<f64>, radius: f64) -> bool {
        if let Shape::Convex { lo, hi, .. } = self {
            let local = pose.rotation.inverse() * (centre - pose.origin);
            if (0..3).any(|k| local[k] < lo[k] - radius || local[k] > hi[k] + radius) {
                return false;
            }
        }
        self.touch(pose, centre, radius).is_some()
    }

    /// Centre and radius of a sphere that encloses the shape, link frame.
    pub fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        match self {
            Shape::Sphere { centre, radius } => (*centre, *radius),
            Shape::Capsule { a, b, radius } => (0.5 * (a + b), 0.5 * (b - a).norm() + radius),
            Shape::Cuboid { centre, half } => (*centre, half.norm()),
            Shape::Convex { vertices, .. } => {
                let c = vertices.iter().sum::<Vector3<f64>>() / vertices.len().max(1) as f64;
                let r = vertices.iter().map(|v| (v - c).norm()).fold(0.0, f64::max);
                (c, r)
            }
        }
    }
}

/// One shape on one link.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotBody {
    /// What the body is, for reports (`belly_shell`, `trunk`, `LF_thigh`, `LF_foot`, ...).
    pub name: String,
    /// Link frame it is fixed to (see [`glissade_model::composite::PlacedLink::part`]).
    pub part: usize,
    /// Its shape in that frame.
    pub shape: Shape,
}

/// Why the collision geometry could not be built from the model.
#[derive(Debug, thiserror::Error)]
#[error("robot collision geometry: {0}")]
pub struct ShapeError(String);

fn collision_box(
    model: &RobotModel,
    link: &str,
) -> Result<(Vector3<f64>, Vector3<f64>), ShapeError> {
    let l = model
        .description()
        .links
        .iter()
        .find(|l| l.name == link)
        .ok_or_else(|| ShapeError(format!("link `{link}` missing")))?;
    for c in &l.collision {
        if let urdf_rs::Geometry::Box { size } = &c.geometry {
            let rpy = &c.origin.rpy;
            if rpy.iter().any(|a| a.abs() > 1e-12) {
                return Err(ShapeError(format!("box of `{link}` is rotated")));
            }
            let o = &c.origin.xyz;
            return Ok((
                Vector3::new(o[0], o[1], o[2]),
                Vector3::new(size[0], size[1], size[2]) * 0.5,
            ));
        }
    }
    Err(ShapeError(format!("link `{link}` has no collision box")))
}

/// The capsule around a link box: along its longest axis, radius the mean of the two
/// smaller half extents.
fn capsule_around(centre: Vector3<f64>, half: Vector3<f64>) -> Shape {
    let long = half.imax();
    let others: f64 = (0..3).filter(|&k| k != long).map(|k| half[k]).sum();
    let radius = 0.5 * others;
    let mut axis = Vector3::zeros();
    axis[long] = (half[long] - radius).max(0.0);
    Shape::Capsule {
        a: centre - axis,
        b: centre + axis,
        radius,
    }
}

/// The whole robot's collision geometry.
///
/// Long on purpose: one body per part of the robot (shell hull, trunk box, leg capsules, feet), built in order.
pub fn robot_bodies(model: &RobotModel) -> Result<Vec<RobotBody>, ShapeError> {
    let mut bodies = Vec::new();
    let shell_origin = model.shell_origin();
    let points: Vec<parry3d::math::Vector> = model
        .shell_points()
        .iter()
        .map(|p| parry3d::math::Vector::new(p.x as f32, p.y as f32, p.z as f32))
        .collect();
    let (hull, triangles) = parry3d::transformation::convex_hull(&points);
    let vertices: Vec<Vector3<f64>> = hull
        .iter()
        .map(|v| Vector3::new(v.x as f64, v.y as f64, v.z as f64) + shell_origin)
        .collect();
    if vertices.len() < 4 {
        return Err(ShapeError("belly shell hull is degenerate".into()));
    }
    let faces = glissade_model::hull::outward_face_planes(&vertices, &triangles);
    bodies.push(RobotBody {
        name: "belly_shell".into(),
        part: TRUNK_PART,
        shape: Shape::Convex {
            face_grid: FaceGrid::new(&faces, &vertices),
            faces,
            lo: vertices
                .iter()
                .fold(Vector3::repeat(f64::INFINITY), |a, v| a.inf(v)),
            hi: vertices
                .iter()
                .fold(Vector3::repeat(f64::NEG_INFINITY), |a, v| a.sup(v)),
            vertices,
        },
    });
    let (centre, half) = collision_box(model, TRUNK_LINK)?;
    bodies.push(RobotBody {
        name: TRUNK_LINK.into(),
        part: TRUNK_PART,
        shape: Shape::Cuboid { centre, half },
    });
    for leg in Leg::ALL {
        for (p, link) in [(1, "thigh"), (2, "calf")] {
            let name = format!("{}_{link}", leg.name());
            let (centre, half) = collision_box(model, &name)?;
            bodies.push(RobotBody {
                name,
                part: 1 + 4 * leg.index() + p,
                shape: capsule_around(centre, half),
            });
        }
        bodies.push(RobotBody {
            name: format!("{}_foot", leg.name()),
            part: 1 + 4 * leg.index() + 3,
            shape: Shape::Sphere {
                centre: Vector3::zeros(),
                radius: model.foot_radius(),
            },
        });
    }
    Ok(bodies)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    #[test]
    fn shell_hull_matches_the_shell_figures() {
        let model = RobotModel::aliengo().expect("model");
        let bodies = robot_bodies(&model).expect("bodies");
        assert_eq!(bodies.len(), 2 + 4 * 3);
        let pose = LinkPose {
            rotation: Rotation3::identity(),
            origin: Vector3::zeros(),
        };
        let shell = &bodies[0].shape;
        // The lowest point of the hull is the shell depth below the trunk.
        let low = -shell.support(&pose, &-Vector3::z());
        assert!(
            (low + model.shell_depth_below_trunk()).abs() < 1e-6,
            "{low}"
        );
        // A 1 cm sphere 4 mm below the flat bottom overlaps it by 6 mm, normal straight down.
        let below = Vector3::new(0.0, 0.0, low - 0.004);
        let touch = shell.touch(&pose, &below, 0.01).expect("touch");
        assert!((touch.overlap - 0.006).abs() < 1e-6, "{}", touch.overlap);
        assert!((touch.normal + Vector3::z()).norm() < 1e-6);
        assert!(
            shell
                .touch(&pose, &Vector3::new(0.0, 0.0, low - 0.011), 0.01)
                .is_none()
        );
    }
}
