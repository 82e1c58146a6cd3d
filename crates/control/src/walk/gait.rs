//! The periodic trot scheduler: diagonal leg pairs alternate, each leg in stance for the
//! first `duty` fraction of its cycle.

use glissade_model::Leg;

/// A trot with a step frequency and a duty factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrotGait {
    /// Gait cycles per second, Hz.
    pub frequency: f64,
    /// Fraction of the cycle a foot is on the ground, in (0.5, 1).
    pub duty: f64,
}

impl TrotGait {
    /// Phase offset of a leg: LF and RH together, RF and LH half a cycle later.
    fn offset(leg: Leg) -> f64 {
        match leg {
            Leg::LF | Leg::RH => 0.0,
            Leg::RF | Leg::LH => 0.5,
        }
    }

    /// Phase of `leg` in [0, 1) at gait time `t` (s since the gait started).
    pub fn phase(&self, leg: Leg, t: f64) -> f64 {
        (t * self.frequency + Self::offset(leg)).rem_euclid(1.0)
    }

    /// True when `leg` is scheduled on the ground at gait time `t`.
    pub fn in_stance(&self, leg: Leg, t: f64) -> bool {
        self.phase(leg, t) < self.duty
    }

    /// Time a foot spends on the ground per cycle, s.
    pub fn stance_duration(&self) -> f64 {
        self.duty / self.frequency
    }

    /// Time a foot spends in the air per cycle, s.
    pub fn swing_duration(&self) -> f64 {
        (1.0 - self.duty) / self.frequency
    }

    /// Progress through the current swing in [0, 1), or `None` in stance.
    pub fn swing_progress(&self, leg: Leg, t: f64) -> Option<f64> {
        let phase = self.phase(leg, t);
        (phase >= self.duty).then(|| (phase - self.duty) / (1.0 - self.duty))
    }

    /// Time until `leg` next touches down, s (for a leg in stance: the touchdown after its
    /// next swing).
    pub fn time_to_touchdown(&self, leg: Leg, t: f64) -> f64 {
        (1.0 - self.phase(leg, t)) / self.frequency
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_pairs_alternate_with_overlapping_stance() {
        let gait = TrotGait {
            frequency: 1.4,
            duty: 0.65,
        };
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            assert_eq!(gait.in_stance(Leg::LF, t), gait.in_stance(Leg::RH, t));
            assert_eq!(gait.in_stance(Leg::RF, t), gait.in_stance(Leg::LH, t));
            // With duty > 0.5 at least one pair is always down.
            assert!(gait.in_stance(Leg::LF, t) || gait.in_stance(Leg::RF, t));
        }
        assert!((gait.stance_duration() + gait.swing_duration() - 1.0 / 1.4).abs() < 1e-12);
        let t = 0.7 / 1.4;
        assert!(
            gait.swing_progress(Leg::LF, t)
                .is_some_and(|s| (s - 0.05 / 0.35).abs() < 1e-9)
        );
        assert!((gait.time_to_touchdown(Leg::LF, t) - 0.3 / 1.4).abs() < 1e-12);
    }
}
