//! The law of one grid node, the Soil Contact Model's (Chrono `SCMLoader`, after Krenn and
//! Hirzinger) with a tangential state that holds static loads:
//!
//! - **normal**: the trial stress `K_e (s - s_p)` of an elastic (un)loading from the node's
//!   permanent depression `s_p`; where it exceeds the Bekker-Wong envelope `(k_c / b +
//!   k_phi) s^n`, the node yields: the stress is the envelope's, and `s_p` follows so that
//!   `K_e (s - s_p)` equals it. A footprint therefore reloads elastically up to its past
//!   peak and then continues on the envelope; the peak (the yield stress) never falls.
//! - **shear**: the stress on the body opposes the slip that built it. Loading follows
//!   Janosi-Hanamoto, `d tau / d j = (tau_max - |tau|) / K`, so monotonic slip from rest gives
//!   `tau = tau_max (1 - exp(-j / K))` with `tau_max = c + sigma tan(phi)`; unloading is
//!   elastic with the stiffest initial stiffness `tau_max / K` the contact has had (so that a
//!   contact loaded under a high normal stress does not give back, once the stress drops,
//!   more than it took); `|tau| <= tau_max` at all times. A node under a static tangential
//!   load creeps to `j = -K ln(1 - tau / tau_max)` and holds it: static friction without
//!   slip.
//!
//! Both parts are passive: with the work counted by the trapezoidal rule, no node returns
//! more than it took (`tests` below, and the validation tests).

use nalgebra::Vector2;

use crate::soil::{Interface, SoilParams};

/// What a node keeps between steps.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NodeState {
    /// Permanent depression of the ground at the node below the undisturbed surface, m.
    pub plastic_sinkage: f64,
    /// The highest normal stress the node has borne, Pa.
    pub yield_stress: f64,
    /// Tangential stress on the body in contact, terrain plane (x, y), Pa.
    pub shear: Vector2<f64>,
    /// The unloading stiffness of the shear: the largest `tau_max / K` since the contact
    /// began, Pa/m.
    pub shear_stiffness: f64,
}

impl NodeState {
    /// Height of the ground at the node, terrain frame, m.
    pub fn surface_height(&self) -> f64 {
        -self.plastic_sinkage
    }

    /// Normal stress (without damping) for a body at sinkage `sinkage` (m below the
    /// undisturbed surface) under a contact patch of width `width`; updates the plastic
    /// state. Zero, and the shear state cleared, when the body is above the ground.
    pub fn normal_stress(&mut self, soil: &SoilParams, sinkage: f64, width: f64) -> f64 {
        if sinkage <= self.plastic_sinkage {
            self.release();
            return 0.0;
        }
        let trial = soil.elastic_stiffness * (sinkage - self.plastic_sinkage);
        let envelope = soil.bekker_pressure(sinkage, width);
        if trial > envelope {
            self.plastic_sinkage = sinkage - envelope / soil.elastic_stiffness;
            self.yield_stress = self.yield_stress.max(envelope);
            envelope
        } else {
            trial
        }
    }

    /// Tangential stress on the body after it slipped by `slip` (m, terrain plane, relative
    /// to the soil) under the normal stress `normal`, with the shear law of `interface`.
    pub fn shear_stress(
        &mut self,
        interface: &Interface,
        normal: f64,
        slip: Vector2<f64>,
    ) -> Vector2<f64> {
        let strength = (interface.cohesion + normal * interface.friction).max(0.0);
        if strength <= 0.0 {
            self.shear = Vector2::zeros();
            return self.shear;
        }
        let k = interface.shear_modulus;
        self.shear_stiffness = self.shear_stiffness.max(strength / k);
        let magnitude = self.shear.norm();
        // The stress opposes the slip: slip against it unloads it, slip along -tau loads it.
        let unloading = self.shear.dot(&slip) > 0.0;
        let stiffness = if unloading {
            self.shear_stiffness
        } else {
            (strength - magnitude).max(0.0) / k
        };
        let mut next = self.shear - stiffness * slip;
        let next_magnitude = next.norm();
        if next_magnitude > strength {
            next *= strength / next_magnitude;
        }
        self.shear = next;
        next
    }

    /// The body left the node: its tangential state goes (the permanent depression stays).
    pub fn release(&mut self) {
        self.shear = Vector2::zeros();
        self.shear_stiffness = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::soil::SoilPreset;

    #[test]
    fn loading_unloading_and_reloading_follow_the_elastic_plastic_path() {
        let soil = SoilParams::preset(SoilPreset::Lunar);
        let b = 0.08;
        let mut node = NodeState::default();
        // Loading: on the Bekker-Wong envelope.
        for k in 1..=100 {
            let s = 1e-3 * k as f64 / 100.0;
            let sigma = node.normal_stress(&soil, s, b);
            assert!((sigma - soil.bekker_pressure(s, b)).abs() < 1e-9 * sigma);
        }
        let peak = soil.bekker_pressure(1e-3, b);
        assert!((node.yield_stress - peak).abs() < 1e-9 * peak);
        // Unloading: elastic, slope K_e, from the peak down to zero at s_p.
        let s_p = 1e-3 - peak / soil.elastic_stiffness;
        assert!((node.plastic_sinkage - s_p).abs() < 1e-15);
        for k in 0..=10 {
            let s = 1e-3 - (1e-3 - s_p) * k as f64 / 10.0;
            let sigma = node.normal_stress(&soil, s, b);
            let elastic = soil.elastic_stiffness * (s - s_p);
            assert!((sigma - elastic).abs() < 1e-6, "{sigma} vs {elastic}");
        }
        assert_eq!(
            node.normal_stress(&soil, 0.5e-3, b),
            0.0,
            "lifted off the footprint"
        );
        // Reloading: elastic up to the past peak, then on the envelope again.
        let half = s_p + 0.5 * peak / soil.elastic_stiffness;
        assert!((node.normal_stress(&soil, half, b) - 0.5 * peak).abs() < 1e-6);
        let beyond = 1.2e-3;
        let sigma = node.normal_stress(&soil, beyond, b);
        assert!((sigma - soil.bekker_pressure(beyond, b)).abs() < 1e-9 * sigma);
        assert!(node.yield_stress > peak);
    }

    #[test]
    fn monotonic_slip_follows_janosi_and_a_static_load_creeps_then_holds() {
        let soil = SoilParams::preset(SoilPreset::Lunar);
        let interface = soil.soil_interface();
        let sigma = 1000.0;
        let strength = interface.cohesion + sigma * interface.friction;
        let mut node = NodeState::default();
        let dj = 1e-6;
        let mut j = 0.0;
        for _ in 0..30_000 {
            node.shear_stress(&interface, sigma, Vector2::new(dj, 0.0));
            j += dj;
            let janosi = strength * (1.0 - (-j / interface.shear_modulus).exp());
            // Explicit integration of the Janosi ODE: first order in dj / K.
            assert!((-node.shear.x - janosi).abs() < 1e-3 * strength, "j {j}");
        }
        assert!(node.shear.y.abs() < 1e-12);
        // Reversal unloads with the initial stiffness: tau_max / K.
        let before = node.shear.x;
        node.shear_stress(&interface, sigma, Vector2::new(-1e-6, 0.0));
        let stiffness = (node.shear.x - before) / 1e-6;
        assert!((stiffness / (strength / interface.shear_modulus) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn no_node_returns_more_work_than_it_took() {
        // A seeded walk of sinkage, patch width and slip, with the work done on the node
        // by the body counted by the trapezoidal rule at every step.
        let soil = SoilParams::preset(SoilPreset::Lunar);
        let interface = soil.soil_interface();
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut node = NodeState::default();
        let (mut s, mut sigma, mut tau) = (0.0f64, 0.0, Vector2::zeros());
        let mut work = 0.0;
        for step in 0..200_000 {
            let ds = (uniform() - 0.45) * 2e-5;
            let slip = Vector2::new(uniform() - 0.5, uniform() - 0.5) * 2e-4;
            let width = 0.02 + 0.1 * uniform();
            let s_next = (s + ds).clamp(-1e-3, 5e-3);
            let sigma_next = node.normal_stress(&soil, s_next, width);
            let tau_next = if sigma_next > 0.0 {
                node.shear_stress(&interface, sigma_next, slip)
            } else {
                Vector2::zeros()
            };
            // Work on the soil: the normal stress through the sinkage, the shear (the
            // soil's stress on the body is tau; the body's on the soil is -tau) through
            // the slip.
            work += 0.5 * (sigma + sigma_next) * (s_next - s) - 0.5 * (tau + tau_next).dot(&slip);
            assert!(
                work >= -1e-9,
                "step {step}: the node returned {work} J/m^2 more than it took"
            );
            (s, sigma, tau) = (s_next, sigma_next, tau_next);
        }
    }
}
