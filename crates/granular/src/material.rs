//! Materials of the granular model and the contact parameters of a pair of them.
//!
//! The figures are SPEC section 8's: gravel particles and the steel of the ramp, the bed's
//! walls and the robot (the reference DEM code treats every rigid geometry as a "wall").
//! Young's modulus is the one figure glissade changes on purpose: [`Material::softened`]
//! divides the stiffness of every material by the same factor, which keeps their ratio.

use serde::{Deserialize, Serialize};

/// Bulk and surface properties of one material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Density, kg/m^3 (walls: unused).
    pub density: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    /// Poisson ratio.
    pub poisson_ratio: f64,
}

/// Friction, rolling resistance and restitution of one kind of contact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurfacePair {
    /// Static (sticking) friction coefficient.
    pub static_friction: f64,
    /// Dynamic (sliding) friction coefficient.
    pub dynamic_friction: f64,
    /// Rolling resistance coefficient (the moment is capped at mu_r R* F_n).
    pub rolling_resistance: f64,
    /// Coefficient of normal restitution.
    pub restitution: f64,
}

impl Material {
    /// SPEC section 8 gravel: 2760 kg/m^3, 29 GPa, Poisson 0.2.
    pub const GRAVEL: Material = Material {
        density: 2760.0,
        youngs_modulus: 29e9,
        poisson_ratio: 0.2,
    };
    /// Structural steel (SPEC names the material, not its figures): 7850 kg/m^3, 200 GPa,
    /// Poisson 0.3.
    pub const STEEL: Material = Material {
        density: 7850.0,
        youngs_modulus: 200e9,
        poisson_ratio: 0.3,
    };

    /// The same material with its Young's modulus divided by `factor`.
    pub fn softened(self, factor: f64) -> Material {
        Material {
            youngs_modulus: self.youngs_modulus / factor,
            ..self
        }
    }

    /// Shear modulus, Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Rayleigh time step of a sphere of `radius` made of this material, s.
    pub fn rayleigh_time_step(&self, radius: f64) -> f64 {
        std::f64::consts::PI * radius * (self.density / self.shear_modulus()).sqrt()
            / (0.1631 * self.poisson_ratio + 0.8766)
    }
}

impl SurfacePair {
    /// SPEC section 8 gravel on gravel: friction 0.58 / 0.58, rolling 0.3, restitution 0.46.
    pub const GRAVEL_GRAVEL: SurfacePair = SurfacePair {
        static_friction: 0.58,
        dynamic_friction: 0.58,
        rolling_resistance: 0.3,
        restitution: 0.46,
    };
    /// SPEC section 8 gravel on steel: static 0.45, dynamic 0.51, rolling 0.3, restitution 0.6.
    pub const GRAVEL_STEEL: SurfacePair = SurfacePair {
        static_friction: 0.45,
        dynamic_friction: 0.51,
        rolling_resistance: 0.3,
        restitution: 0.6,
    };
}

/// Effective moduli of a material pair, as Hertz and Mindlin theory combine them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairModuli {
    /// Effective Young's modulus E*, Pa.
    pub youngs: f64,
    /// Effective shear modulus G*, Pa.
    pub shear: f64,
}

impl PairModuli {
    /// E* and G* of materials `a` and `b` in contact.
    pub fn of(a: &Material, b: &Material) -> Self {
        let youngs = 1.0
            / ((1.0 - a.poisson_ratio.powi(2)) / a.youngs_modulus
                + (1.0 - b.poisson_ratio.powi(2)) / b.youngs_modulus);
        let shear = 1.0
            / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus
                + 2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
        Self { youngs, shear }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rayleigh_step_matches_the_tabulated_figures() {
        // granular.md section 3.2: R = 5 mm, real gravel 8.26 us; E / 1000: 261 us.
        let dt = Material::GRAVEL.rayleigh_time_step(0.005);
        assert!((dt - 8.26e-6).abs() < 0.02e-6, "{dt}");
        let soft = Material::GRAVEL.softened(1000.0).rayleigh_time_step(0.005);
        assert!((soft - 261e-6).abs() < 1e-6, "{soft}");
    }

    #[test]
    fn identical_materials_combine_as_hertz_says() {
        let m = Material::GRAVEL;
        let p = PairModuli::of(&m, &m);
        let e = m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio.powi(2)));
        assert!((p.youngs - e).abs() < 1e-6 * e);
        let g = m.shear_modulus() / (2.0 * (2.0 - m.poisson_ratio));
        assert!((p.shear - g).abs() < 1e-6 * g);
    }
}
