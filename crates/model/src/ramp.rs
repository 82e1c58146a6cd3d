//! The ramp: a rigid plane inclined by alpha about the world y axis, descending along +x.
//!
//! The ramp frame has its origin on the surface, x pointing downhill along the surface, y to
//! the left and z along the surface normal. World z is up; gravity is -g z.

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

/// Geometry of one planar ramp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp {
    slope_rad: f64,
    /// Ramp-frame x coordinate of the upper edge, m.
    pub upper_edge_x: f64,
    /// Ramp-frame x coordinate of the lower edge, m.
    pub lower_edge_x: f64,
    /// Width across the slope, m.
    pub width: f64,
    /// Thickness of the ramp slab, m.
    pub thickness: f64,
}

impl Ramp {
    /// A ramp of `length` along the slope whose upper edge is 1 m uphill of the ramp origin.
    pub fn new(slope_rad: f64, length: f64) -> Self {
        Self {
            slope_rad,
            upper_edge_x: -1.0,
            lower_edge_x: length - 1.0,
            width: 4.0,
            thickness: 0.2,
        }
    }

    /// Inclination, rad.
    pub fn slope_rad(&self) -> f64 {
        self.slope_rad
    }

    /// Rotation from ramp to world frame.
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), self.slope_rad)
    }

    /// Downhill unit vector along the surface (world frame).
    pub fn downhill(&self) -> Vector3<f64> {
        self.rotation() * Vector3::x()
    }

    /// Outward surface normal (world frame).
    pub fn normal(&self) -> Vector3<f64> {
        self.rotation() * Vector3::z()
    }

    /// A ramp-frame point expressed in the world frame.
    pub fn to_world(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation() * p
    }

    /// A world point expressed in the ramp frame.
    pub fn to_ramp(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation().inverse() * p
    }

    /// Rotation matrix from ramp to world frame.
    pub fn rotation_matrix(&self) -> Rotation3<f64> {
        self.rotation().to_rotation_matrix()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downhill_descends_and_normal_is_perpendicular() {
        let ramp = Ramp::new(30f64.to_radians(), 6.0);
        let d = ramp.downhill();
        assert!((d.z + 0.5).abs() < 1e-12, "descends by sin 30");
        assert!(d.dot(&ramp.normal()).abs() < 1e-12);
        assert!((ramp.normal().z - 30f64.to_radians().cos()).abs() < 1e-12);
        let p = Vector3::new(1.0, 2.0, 3.0);
        assert!((ramp.to_ramp(&ramp.to_world(&p)) - p).norm() < 1e-12);
    }
}
