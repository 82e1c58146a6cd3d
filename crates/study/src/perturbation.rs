//! The seeded perturbation that makes the repetitions of a condition differ: the start pose
//! is shifted along the ramp by U(-2, 2) cm, yawed by N(0, 1 degree), and every joint angle
//! offset by N(0, 0.01 rad). Same seed, same perturbation.

use glissade_model::StartState;
use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Perturbs `start` with the draws of `seed`.
pub fn perturb(start: &mut StartState, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    start.base_position.x += rng.random_range(-0.02..0.02);
    let yaw = Normal::new(0.0, 1f64.to_radians())
        .map(|n| n.sample(&mut rng))
        .unwrap_or(0.0);
    start.base_orientation =
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * start.base_orientation;
    let joint_noise = Normal::new(0.0, 0.01).ok();
    for q in start.joint_positions.iter_mut() {
        if let Some(n) = &joint_noise {
            *q += n.sample(&mut rng);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_perturbation_other_seed_another() {
        let base = StartState::on_ramp(0.0, 0.3, [0.0; glissade_model::NUM_JOINTS]);
        let (mut a, mut b, mut c) = (base, base, base);
        perturb(&mut a, 4);
        perturb(&mut b, 4);
        perturb(&mut c, 5);
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!((a.base_position.x - base.base_position.x).abs() <= 0.02);
    }
}
