//! The terrain frame the walker plans in, estimated from where its four feet stand: origin on
//! the ground plane, z along its normal, x along the steepest descent on a slope, and along
//! world x (the command direction) on level ground.

use nalgebra::{Rotation3, Vector3};

/// Slopes below which the plane's steepest descent is noise and the walker heads along world
/// x, and above which it heads down the slope; between the two it blends, rad (1 and 3
/// degrees). On sunk, uneven footholds (regolith) a level plane through the feet tilts by a
/// few hundredths of a degree in any direction: following its steepest descent sent the
/// walker sideways off the ground.
const HEADING_BLEND_RAD: (f64, f64) = (0.017_453_292_519_943_295, 0.052_359_877_559_829_89);

/// A planar terrain estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerrainFrame {
    /// A point on the ground plane, world frame, m.
    pub origin: Vector3<f64>,
    /// Rotation from terrain to world frame.
    pub rotation: Rotation3<f64>,
}

impl TerrainFrame {
    /// The plane through four foot-sphere centres (LF, RF, LH, RH), lowered by the radius.
    pub fn from_feet(feet: &[Vector3<f64>; 4], foot_radius: f64) -> Self {
        // Normal from the two diagonals (exact for four coplanar points).
        let mut normal = (feet[0] - feet[3]).cross(&(feet[1] - feet[2]));
        if normal.z < 0.0 {
            normal = -normal;
        }
        let centre = feet.iter().sum::<Vector3<f64>>() / 4.0;
        Self::from_plane(&(centre - normal.normalize() * foot_radius), &normal)
    }

    /// The frame of the plane through `origin` with upward normal `normal` (any length).
    pub fn from_plane(origin: &Vector3<f64>, normal: &Vector3<f64>) -> Self {
        let normal = normal.normalize();
        let up = Vector3::z();
        let descent = -(up - normal * up.dot(&normal));
        let along_x = (Vector3::x() - normal * normal.x).normalize();
        let slope = normal.z.clamp(-1.0, 1.0).acos();
        let (lo, hi) = HEADING_BLEND_RAD;
        let w = ((slope - lo) / (hi - lo)).clamp(0.0, 1.0);
        let blend = if w > 0.0 {
            w * descent.normalize() + (1.0 - w) * along_x
        } else {
            along_x
        };
        let x = if blend.norm() > 1e-3 {
            blend.normalize()
        } else {
            along_x
        };
        let y = normal.cross(&x);
        let rotation = Rotation3::from_basis_unchecked(&[x, y, normal]);
        Self {
            origin: *origin,
            rotation,
        }
    }

    /// Upward unit normal, world frame.
    pub fn normal(&self) -> Vector3<f64> {
        self.rotation * Vector3::z()
    }

    /// Slope of the plane, rad.
    pub fn slope(&self) -> f64 {
        (self.rotation * Vector3::z()).z.clamp(-1.0, 1.0).acos()
    }

    /// A world point in the terrain frame.
    pub fn point_to_terrain(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.inverse() * (p - self.origin)
    }

    /// A world vector in the terrain frame.
    pub fn vector_to_terrain(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.inverse() * v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_ramp_descending_along_x() {
        let slope = 25f64.to_radians();
        let ramp = Rotation3::from_axis_angle(&Vector3::y_axis(), slope);
        let feet = [
            ramp * Vector3::new(0.3, 0.14, 0.0265),
            ramp * Vector3::new(0.3, -0.14, 0.0265),
            ramp * Vector3::new(-0.2, 0.14, 0.0265),
            ramp * Vector3::new(-0.2, -0.14, 0.0265),
        ];
        let t = TerrainFrame::from_feet(&feet, 0.0265);
        assert!((t.slope() - slope).abs() < 1e-9);
        assert!((t.rotation * Vector3::x() - ramp * Vector3::x()).norm() < 1e-9);
        assert!(
            t.point_to_terrain(&(ramp * Vector3::new(1.0, 0.0, 0.0)))
                .z
                .abs()
                < 1e-9
        );
        let flat = TerrainFrame::from_feet(&feet.map(|f| Vector3::new(f.x, f.y, 0.03)), 0.03);
        assert!((flat.rotation * Vector3::x() - Vector3::x()).norm() < 1e-9);
    }

    #[test]
    fn on_nearly_level_ground_the_heading_stays_along_x() {
        // Level ground whose plane tilts 0.1 degrees across (the right feet sunk 0.5 mm
        // deeper, as on regolith): the steepest descent points sideways, the heading must not.
        let tilt = 0.1f64.to_radians();
        let normal = Vector3::new(0.0, -tilt.sin(), tilt.cos());
        let t = TerrainFrame::from_plane(&Vector3::zeros(), &normal);
        let heading = t.rotation * Vector3::x();
        assert!(heading.x > 0.999_99, "{heading:?}");
        assert!(heading.dot(&normal).abs() < 1e-12, "in the plane");
        // A 5 degree ramp descending across: its descent, fully.
        let slope = 5f64.to_radians();
        let across = Vector3::new(0.0, -slope.sin(), slope.cos());
        let t = TerrainFrame::from_plane(&Vector3::zeros(), &across);
        assert!(
            (t.rotation * Vector3::x() - Vector3::new(0.0, -slope.cos(), -slope.sin())).norm()
                < 1e-12
        );
        // Between 1 and 3 degrees the heading turns continuously from x to the descent.
        let mut last = Vector3::x();
        for k in 0..=40 {
            let a = (0.5 + 0.075 * k as f64).to_radians();
            let n = Vector3::new(0.0, -a.sin(), a.cos());
            let h = TerrainFrame::from_plane(&Vector3::zeros(), &n).rotation * Vector3::x();
            assert!(
                (h - last).norm() < 0.1,
                "a jump at {} degrees",
                a.to_degrees()
            );
            last = h;
        }
    }
}
