//! The bodies that press on the ground, as the terrain sees them: for a vertical line of the
//! terrain frame through (x, y), the lowest point of the body on it.

use nalgebra::{UnitQuaternion, Vector2, Vector3};

/// Pose and velocity of a body, terrain frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyPose {
    /// The body's origin (a sphere's or a cuboid's centre), m.
    pub position: Vector3<f64>,
    /// Body to terrain frame.
    pub rotation: UnitQuaternion<f64>,
    /// Velocity of the origin, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vector3<f64>,
}

impl BodyPose {
    /// A body at rest at `position`, unrotated.
    pub fn at_rest(position: Vector3<f64>) -> Self {
        Self {
            position,
            rotation: UnitQuaternion::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }

    /// Velocity of the body's material point at `point` (terrain frame), m/s.
    pub fn velocity_at(&self, point: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.angular_velocity.cross(&(point - self.position))
    }
}

/// A convex body's underside.
pub trait ContactShape {
    /// Height of the lowest point of the body on the vertical line through (x, y), m; `None`
    /// when the line misses it.
    fn bottom(&self, pose: &BodyPose, x: f64, y: f64) -> Option<f64>;

    /// The rectangle of the terrain plane that the body covers (min, max corners), m.
    fn footprint(&self, pose: &BodyPose) -> (Vector2<f64>, Vector2<f64>);

    /// Height of the body's lowest point, m (a body above the undisturbed surface touches
    /// no node: footprints only lower the ground).
    fn lowest(&self, pose: &BodyPose) -> f64;

    /// The horizontal part of the body's outward normal at its underside point `point`,
    /// divided by the normal's downward part: the direction, per unit of normal stress on a
    /// grid cell, in which the soil's pressure on an inclined surface pushes the body
    /// sideways (default: none, an underside taken as level).
    fn underside_tilt(&self, _pose: &BodyPose, _point: &Vector3<f64>) -> Vector2<f64> {
        Vector2::zeros()
    }

    /// For each of `points` (x, y and the ground's height there), the body's underside where
    /// it lies below the ground, `None` where it does not (a shape may place itself once for
    /// all of them, and stop early where it is clearly above).
    fn pressing(&self, pose: &BodyPose, points: &[(Vector2<f64>, f64)]) -> Vec<Option<f64>> {
        points
            .iter()
            .map(|(p, ground)| self.bottom(pose, p.x, p.y).filter(|z| z < ground))
            .collect()
    }
}

/// A sphere (a foot).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Radius, m.
    pub radius: f64,
}

impl ContactShape for Sphere {
    fn bottom(&self, pose: &BodyPose, x: f64, y: f64) -> Option<f64> {
        let (dx, dy) = (x - pose.position.x, y - pose.position.y);
        let h2 = self.radius * self.radius - dx * dx - dy * dy;
        (h2 >= 0.0).then(|| pose.position.z - h2.sqrt())
    }

    fn footprint(&self, pose: &BodyPose) -> (Vector2<f64>, Vector2<f64>) {
        let c = pose.position.xy();
        let r = Vector2::repeat(self.radius);
        (c - r, c + r)
    }

    fn lowest(&self, pose: &BodyPose) -> f64 {
        pose.position.z - self.radius
    }

    fn underside_tilt(&self, pose: &BodyPose, point: &Vector3<f64>) -> Vector2<f64> {
        let n = (point - pose.position) / self.radius;
        // Beyond 72 degrees from the bottom the cell no longer measures the surface.
        let down = (-n.z).max(0.3);
        Vector2::new(n.x, n.y) / down
    }
}

/// A box (a plate, or the belly shell's bounding box) of given half extents in its frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    /// Half extents along the body axes, m.
    pub half_extents: Vector3<f64>,
}

impl ContactShape for Cuboid {
    fn bottom(&self, pose: &BodyPose, x: f64, y: f64) -> Option<f64> {
        // The vertical line z -> (x, y, z) in the body frame: o + z d; entry through the slabs.
        let inverse = pose.rotation.inverse();
        let o = inverse * (Vector3::new(x, y, 0.0) - pose.position);
        let d = inverse * Vector3::z();
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for k in 0..3 {
            let h = self.half_extents[k];
            if d[k].abs() < 1e-12 {
                if o[k].abs() > h {
                    return None;
                }
                continue;
            }
            let (a, b) = ((-h - o[k]) / d[k], (h - o[k]) / d[k]);
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        }
        (lo <= hi).then_some(lo)
    }

    fn footprint(&self, pose: &BodyPose) -> (Vector2<f64>, Vector2<f64>) {
        let r = pose.rotation.to_rotation_matrix();
        let reach = Vector2::new(
            (0..3)
                .map(|k| (r[(0, k)] * self.half_extents[k]).abs())
                .sum(),
            (0..3)
                .map(|k| (r[(1, k)] * self.half_extents[k]).abs())
                .sum(),
        );
        let c = pose.position.xy();
        (c - reach, c + reach)
    }

    fn lowest(&self, pose: &BodyPose) -> f64 {
        let r = pose.rotation.to_rotation_matrix();
        let reach: f64 = (0..3)
            .map(|k| (r[(2, k)] * self.half_extents[k]).abs())
            .sum();
        pose.position.z - reach
    }
}

/// A convex polyhedron (the belly shell): its faces as outward planes `n . p <= d`, body
/// frame, and its underside sampled once on a fine grid of the body's own (x, y) (the shell
/// is made of faces about as small as a terrain cell, so a face-by-face search under every
/// node would cost more than the rest of the step).
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexHull {
    planes: Vec<(Vector3<f64>, f64)>,
    vertices: Vec<Vector3<f64>>,
    underside: Underside,
}

/// A body's underside on a grid of its own (x, y): the lowest z of the body over each
/// sample, NaN where the vertical misses it.
#[derive(Clone, Debug, PartialEq)]
struct Underside {
    origin: Vector2<f64>,
    step: f64,
    nx: usize,
    ny: usize,
    z: Vec<f64>,
}

/// Spacing of the underside samples, m.
const UNDERSIDE_STEP_M: f64 = 0.0025;

impl Underside {
    /// Bilinear height at body-frame (u, v); `None` off the sampled underside.
    fn at(&self, u: f64, v: f64) -> Option<f64> {
        let fx = (u - self.origin.x) / self.step;
        let fy = (v - self.origin.y) / self.step;
        if fx < 0.0 || fy < 0.0 {
            return None;
        }
        let (i, j) = (fx.floor() as usize, fy.floor() as usize);
        if i + 1 >= self.nx || j + 1 >= self.ny {
            return None;
        }
        let (a, b) = (fx - i as f64, fy - j as f64);
        let z = |i: usize, j: usize| self.z[j * self.nx + i];
        let value = (1.0 - a) * ((1.0 - b) * z(i, j) + b * z(i, j + 1))
            + a * ((1.0 - b) * z(i + 1, j) + b * z(i + 1, j + 1));
        value.is_finite().then_some(value)
    }
}

impl ConvexHull {
    /// The convex hull of `points` (body frame); `None` when they span no volume.
    pub fn from_points(points: &[Vector3<f64>]) -> Option<Self> {
        let cloud: Vec<parry3d::math::Vector> = points
            .iter()
            .map(|p| parry3d::math::Vector::new(p.x as f32, p.y as f32, p.z as f32))
            .collect();
        let (hull, triangles) = parry3d::transformation::try_convex_hull(&cloud).ok()?;
        let vertices: Vec<Vector3<f64>> = hull
            .iter()
            .map(|v| Vector3::new(v.x as f64, v.y as f64, v.z as f64))
            .collect();
        if vertices.len() < 4 {
            return None;
        }
        let planes = glissade_model::hull::outward_face_planes(&vertices, &triangles);
        if planes.len() < 4 {
            return None;
        }
        let (mut min, mut max) = (
            Vector2::repeat(f64::INFINITY),
            Vector2::repeat(f64::NEG_INFINITY),
        );
        for v in &vertices {
            min = min.inf(&v.xy());
            max = max.sup(&v.xy());
        }
        let nx = ((max.x - min.x) / UNDERSIDE_STEP_M).ceil() as usize + 1;
        let ny = ((max.y - min.y) / UNDERSIDE_STEP_M).ceil() as usize + 1;
        let mut hull = Self {
            planes,
            vertices,
            underside: Underside {
                origin: min,
                step: UNDERSIDE_STEP_M,
                nx,
                ny,
                z: Vec::new(),
            },
        };
        let own = BodyPose::at_rest(Vector3::zeros());
        let placed = hull.placed(&own);
        hull.underside.z = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| {
                let p = min + UNDERSIDE_STEP_M * Vector2::new(i as f64, j as f64);
                placed.bottom(p.x, p.y).unwrap_or(f64::NAN)
            })
            .collect();
        Some(hull)
    }

    /// The hull's vertices, body frame.
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }
}

impl ConvexHull {
    /// The faces in the terrain frame at `pose`, split by the way they face: for a vertical
    /// line through (x, y), a face `a x + b y + c z <= d` bounds z from below when c < 0 and
    /// from above when c > 0, and a vertical face (c = 0) excludes the line or not.
    fn placed(&self, pose: &BodyPose) -> PlacedHull {
        let mut placed = PlacedHull::default();
        for (n, offset) in &self.planes {
            let n_t = pose.rotation * n;
            let d_t = offset + n_t.dot(&pose.position);
            if n_t.z < -1e-12 {
                placed
                    .below
                    .push((n_t.x / n_t.z, n_t.y / n_t.z, d_t / n_t.z));
            } else if n_t.z > 1e-12 {
                placed
                    .above
                    .push((n_t.x / n_t.z, n_t.y / n_t.z, d_t / n_t.z));
            } else {
                placed.sides.push((n_t.x, n_t.y, d_t));
            }
        }
        placed
    }
}

/// A hull's faces placed in the terrain frame, as bounds on z along vertical lines:
/// z >= (d - a x - b y) / c for the faces below (c < 0), z <= the same for those above.
#[derive(Clone, Debug, Default)]
struct PlacedHull {
    below: Vec<(f64, f64, f64)>,
    above: Vec<(f64, f64, f64)>,
    sides: Vec<(f64, f64, f64)>,
}

impl PlacedHull {
    fn bottom(&self, x: f64, y: f64) -> Option<f64> {
        if self.sides.iter().any(|&(a, b, d)| a * x + b * y > d) {
            return None;
        }
        let bound = |&(a, b, d): &(f64, f64, f64)| d - a * x - b * y;
        let lo = self
            .below
            .iter()
            .map(bound)
            .fold(f64::NEG_INFINITY, f64::max);
        let hi = self.above.iter().map(bound).fold(f64::INFINITY, f64::min);
        (lo <= hi).then_some(lo)
    }
}

impl ContactShape for ConvexHull {
    fn bottom(&self, pose: &BodyPose, x: f64, y: f64) -> Option<f64> {
        self.placed(pose).bottom(x, y)
    }

    fn pressing(&self, pose: &BodyPose, points: &[(Vector2<f64>, f64)]) -> Vec<Option<f64>> {
        let r = pose.rotation.to_rotation_matrix();
        let inverse = r.transpose();
        points
            .iter()
            .map(|&(p, ground)| {
                // The underside point above (x, y): a fixed point, started at the ground's
                // height (exact for an untilted body, second order in the tilt otherwise).
                let mut z = ground;
                for _ in 0..3 {
                    let q = inverse * (Vector3::new(p.x, p.y, z) - pose.position);
                    let under = self.underside.at(q.x, q.y)?;
                    let world = pose.position + r * Vector3::new(q.x, q.y, under);
                    z = world.z;
                    if z > ground + 0.01 {
                        return None;
                    }
                }
                (z < ground).then_some(z)
            })
            .collect()
    }

    fn footprint(&self, pose: &BodyPose) -> (Vector2<f64>, Vector2<f64>) {
        let mut min = Vector2::repeat(f64::INFINITY);
        let mut max = Vector2::repeat(f64::NEG_INFINITY);
        for v in &self.vertices {
            let p = (pose.position + pose.rotation * v).xy();
            min = min.inf(&p);
            max = max.sup(&p);
        }
        (min, max)
    }

    fn lowest(&self, pose: &BodyPose) -> f64 {
        self.vertices
            .iter()
            .map(|v| (pose.position + pose.rotation * v).z)
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undersides_are_where_geometry_puts_them() {
        let sphere = Sphere { radius: 0.03 };
        let pose = BodyPose::at_rest(Vector3::new(1.0, 2.0, 0.5));
        assert!((sphere.bottom(&pose, 1.0, 2.0).unwrap() - 0.47).abs() < 1e-12);
        assert!(sphere.bottom(&pose, 1.04, 2.0).is_none());
        let plate = Cuboid {
            half_extents: Vector3::new(0.2, 0.05, 0.02),
        };
        let level = BodyPose::at_rest(Vector3::new(0.0, 0.0, 0.1));
        assert!((plate.bottom(&level, 0.19, 0.04).unwrap() - 0.08).abs() < 1e-12);
        assert!(plate.bottom(&level, 0.21, 0.0).is_none());
        // Pitched nose-down by 10 degrees about y: the underside is a tilted plane.
        let pitch = 10f64.to_radians();
        let tilted = BodyPose {
            rotation: UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch),
            ..level
        };
        let x = 0.1;
        let expected = 0.1 - 0.02 / pitch.cos() - x * pitch.tan();
        assert!((plate.bottom(&tilted, x, 0.0).unwrap() - expected).abs() < 1e-12);
        // The hull of the plate's corners is the plate.
        let corners: Vec<Vector3<f64>> = (0..8)
            .map(|k| {
                Vector3::new(
                    if k & 1 == 0 { -0.2 } else { 0.2 },
                    if k & 2 == 0 { -0.05 } else { 0.05 },
                    if k & 4 == 0 { -0.02 } else { 0.02 },
                )
            })
            .collect();
        let hull = ConvexHull::from_points(&corners).expect("a box");
        for (px, py) in [(0.1, 0.0), (-0.19, 0.04), (0.0, -0.049)] {
            let (a, b) = (hull.bottom(&tilted, px, py), plate.bottom(&tilted, px, py));
            assert!((a.unwrap() - b.unwrap()).abs() < 1e-6, "{a:?} vs {b:?}");
        }
        assert!(hull.bottom(&level, 0.3, 0.0).is_none());
        // The sampled underside agrees with the faces under a tilted body (to 0.1 mm).
        let sunk = BodyPose {
            position: Vector3::new(0.0, 0.0, 0.015),
            ..tilted
        };
        let points: Vec<(Vector2<f64>, f64)> = (0..40)
            .map(|k| (Vector2::new(-0.18 + 0.009 * k as f64, 0.01), 0.0))
            .collect();
        for ((p, ground), found) in points.iter().zip(hull.pressing(&sunk, &points)) {
            let exact = hull.bottom(&sunk, p.x, p.y).filter(|z| z < ground);
            match (found, exact) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-4, "{a} vs {b} at {p:?}"),
                (None, None) => {}
                // Where the underside meets the ground the two may differ by the tolerance.
                (a, b) => assert!(
                    a.or(b).is_some_and(|z| z > -1e-4),
                    "{a:?} vs {b:?} at {p:?}"
                ),
            }
        }
    }
}
