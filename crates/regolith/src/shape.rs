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
    /// it lies below the ground, `None` where it does not, written over `out` (a shape may
    /// place itself once for all of them, and stop early where it is clearly above).
    fn pressing(
        &self,
        pose: &BodyPose,
        points: &[(Vector2<f64>, f64)],
        out: &mut Vec<Option<f64>>,
    ) {
        out.clear();
        out.extend(
            points
                .iter()
                .map(|(p, ground)| self.bottom(pose, p.x, p.y).filter(|z| z < ground)),
        );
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

/// How many terrain nodes [`ConvexHull::pressing`] searches side by side.
const NODES_SIDE_BY_SIDE: usize = 4;

/// Where one node's search for the underside above it stands.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Search {
    /// Still iterating.
    Running,
    /// At a fixed point.
    Reached,
    /// The vertical misses the underside, or the underside is well above the ground.
    Missed,
}

impl Underside {
    /// Bilinear height at body-frame (u, v); `None` off the sampled underside.
    fn at(&self, u: f64, v: f64) -> Option<f64> {
        let fx = (u - self.origin.x) / self.step;
        let fy = (v - self.origin.y) / self.step;
        if fx < 0.0 || fy < 0.0 {
            return None;
        }
        // Truncation is the floor here (fx, fy >= 0), without a call to libm's `floor`
        // (baseline x86-64 has no rounding instruction): the same indices.
        let (i, j) = (fx as usize, fy as usize);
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

    fn pressing(
        &self,
        pose: &BodyPose,
        points: &[(Vector2<f64>, f64)],
        out: &mut Vec<Option<f64>>,
    ) {
        let r = pose.rotation.to_rotation_matrix();
        let inverse = r.transpose();
        out.clear();
        // The underside point above (x, y): a fixed point, started at the ground's height
        // (exact for an untilted body, second order in the tilt otherwise). Each node's
        // iterations are a chain of dependent divisions and loads, so four nodes iterate side
        // by side, each exactly as it would alone.
        for nodes in points.chunks(NODES_SIDE_BY_SIDE) {
            let mut z = [0.0; NODES_SIDE_BY_SIDE];
            let mut search = [Search::Running; NODES_SIDE_BY_SIDE];
            for (k, &(_, ground)) in nodes.iter().enumerate() {
                z[k] = ground;
            }
            for _ in 0..3 {
                for (k, &(p, ground)) in nodes.iter().enumerate() {
                    if search[k] != Search::Running {
                        continue;
                    }
                    let q = inverse * (Vector3::new(p.x, p.y, z[k]) - pose.position);
                    let Some(under) = self.underside.at(q.x, q.y) else {
                        search[k] = Search::Missed;
                        continue;
                    };
                    let world = pose.position + r * Vector3::new(q.x, q.y, under);
                    let reached = world.z == z[k];
                    z[k] = world.z;
                    if z[k] > ground + 0.01 {
                        search[k] = Search::Missed;
                    } else if reached {
                        // A fixed point to the bit: the iterations left would repeat this one.
                        search[k] = Search::Reached;
                    }
                }
            }
            for (k, &(_, ground)) in nodes.iter().enumerate() {
                out.push(match search[k] {
                    Search::Missed => None,
                    Search::Running | Search::Reached => (z[k] < ground).then_some(z[k]),
                });
            }
        }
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

    /// The eight corners of a box of half extents `h` about the origin.
    fn box_corners(h: &Vector3<f64>) -> Vec<Vector3<f64>> {
        (0..8)
            .map(|k| {
                let sign = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                Vector3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z)
            })
            .collect()
    }

    /// One node's search for the underside above it, alone: what
    /// [`ConvexHull::pressing`] must give every node of a batch.
    fn search_alone(
        hull: &ConvexHull,
        pose: &BodyPose,
        p: Vector2<f64>,
        ground: f64,
    ) -> Option<f64> {
        let r = pose.rotation.to_rotation_matrix();
        let inverse = r.transpose();
        let mut z = ground;
        for _ in 0..3 {
            let q = inverse * (Vector3::new(p.x, p.y, z) - pose.position);
            let under = hull.underside.at(q.x, q.y)?;
            let world = pose.position + r * Vector3::new(q.x, q.y, under);
            z = world.z;
            if z > ground + 0.01 {
                return None;
            }
        }
        (z < ground).then_some(z)
    }

    /// Nodes searched four at a time, stopping at a fixed point, give what each node's own
    /// three iterations give, to the bit: under a level, a tilted and a rolled body, over
    /// ground of uneven height, for node counts that leave a batch part-full, with nodes
    /// off the hull and where it is well above the ground.
    #[test]
    fn nodes_searched_side_by_side_get_their_own_undersides() {
        let corners: Vec<Vector3<f64>> = box_corners(&Vector3::new(0.3, 0.1, 0.05))
            .into_iter()
            .chain([
                Vector3::new(0.0, 0.0, -0.08),
                Vector3::new(0.2, 0.05, -0.07),
            ])
            .collect();
        let hull = ConvexHull::from_points(&corners).expect("a hull");
        let poses = [
            BodyPose::at_rest(Vector3::new(0.01, 0.0, 0.045)),
            BodyPose {
                rotation: UnitQuaternion::from_euler_angles(0.0, 0.12, 0.0),
                ..BodyPose::at_rest(Vector3::new(0.0, 0.02, 0.04))
            },
            BodyPose {
                rotation: UnitQuaternion::from_euler_angles(0.2, -0.05, 0.3),
                ..BodyPose::at_rest(Vector3::new(-0.02, 0.0, 0.045))
            },
        ];
        for pose in &poses {
            for count in [1, 5, 203] {
                let points: Vec<(Vector2<f64>, f64)> = (0..count)
                    .map(|k| {
                        let (i, j) = (k % 29, k / 29);
                        let p = Vector2::new(-0.4 + 0.028 * i as f64, -0.15 + 0.043 * j as f64);
                        (p, -0.004 * ((k * 7) % 5) as f64)
                    })
                    .collect();
                let mut found = Vec::new();
                hull.pressing(pose, &points, &mut found);
                assert_eq!(found.len(), points.len());
                let mut pressed = 0;
                for (&(p, ground), got) in points.iter().zip(&found) {
                    let alone = search_alone(&hull, pose, p, ground);
                    assert_eq!(got.map(f64::to_bits), alone.map(f64::to_bits), "at {p:?}");
                    pressed += got.is_some() as usize;
                }
                if count == 203 {
                    assert!(
                        pressed > 20 && pressed < count,
                        "{pressed} of {count} pressed"
                    );
                }
            }
        }
    }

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
        let corners = box_corners(&plate.half_extents);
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
        let mut pressing = Vec::new();
        hull.pressing(&sunk, &points, &mut pressing);
        for ((p, ground), found) in points.iter().zip(pressing) {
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
