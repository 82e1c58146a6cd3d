//! Swing-foot trajectory in the terrain frame: a smooth (cubic ease) move from lift-off to
//! the planned foothold, plus a clearance bump along the ramp normal that is zero, with zero
//! slope, at both ends.

use nalgebra::Vector3;

/// Position and velocity of the swing foot at progress `s` in [0, 1] of a swing lasting
/// `duration` seconds, from `start` to `end`, lifting `clearance` metres at mid-swing.
pub fn swing_point(
    start: &Vector3<f64>,
    end: &Vector3<f64>,
    clearance: f64,
    s: f64,
    duration: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let s = s.clamp(0.0, 1.0);
    let ease = 3.0 * s * s - 2.0 * s.powi(3);
    let ease_rate = (6.0 * s - 6.0 * s * s) / duration;
    let bump = 16.0 * s * s * (1.0 - s).powi(2);
    let bump_rate = 16.0 * (2.0 * s * (1.0 - s).powi(2) - 2.0 * s * s * (1.0 - s)) / duration;
    let normal = Vector3::z();
    let position = start + (end - start) * ease + normal * clearance * bump;
    let velocity = (end - start) * ease_rate + normal * clearance * bump_rate;
    (position, velocity)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_and_ends_at_rest_and_clears_at_mid_swing() {
        let a = Vector3::new(0.0, 0.1, 0.0);
        let b = Vector3::new(0.12, 0.1, 0.01);
        let (p0, v0) = swing_point(&a, &b, 0.06, 0.0, 0.25);
        let (p1, v1) = swing_point(&a, &b, 0.06, 1.0, 0.25);
        assert!((p0 - a).norm() < 1e-12 && (p1 - b).norm() < 1e-12);
        assert!(v0.norm() < 1e-12 && v1.norm() < 1e-12);
        let (mid, _) = swing_point(&a, &b, 0.06, 0.5, 0.25);
        assert!((mid.z - (0.005 + 0.06)).abs() < 1e-12);
        for s in [0.2, 0.5, 0.7] {
            let h = 1e-6;
            let fd = (swing_point(&a, &b, 0.06, s + h, 0.25).0
                - swing_point(&a, &b, 0.06, s - h, 0.25).0)
                / (2.0 * h * 0.25);
            assert!((fd - swing_point(&a, &b, 0.06, s, 0.25).1).norm() < 1e-6);
        }
    }
}
