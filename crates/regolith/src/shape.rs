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
    }
}
