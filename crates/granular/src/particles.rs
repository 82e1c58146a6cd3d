//! The particles of a granular bed, stored as parallel arrays (one entry per sphere).

use nalgebra::Vector3;

use crate::material::Material;

/// Per-particle state. Positions and velocities are in the bed frame (the ramp frame: x
/// downhill along the floor, z normal to it).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    /// Centre, m.
    pub position: Vec<Vector3<f64>>,
    /// Velocity of the centre, m/s.
    pub velocity: Vec<Vector3<f64>>,
    /// Angular velocity, rad/s.
    pub spin: Vec<Vector3<f64>>,
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Mass, kg.
    pub mass: Vec<f64>,
}

impl Particles {
    /// Particles of `material` at rest at `centres` with `radii`.
    pub fn at_rest(material: &Material, centres: Vec<Vector3<f64>>, radii: Vec<f64>) -> Self {
        let n = centres.len();
        let mass = radii
            .iter()
            .map(|r| material.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
            .collect();
        Self {
            position: centres,
            velocity: vec![Vector3::zeros(); n],
            spin: vec![Vector3::zeros(); n],
            radius: radii,
            mass,
        }
    }

    /// The same particles reordered for memory locality: by slabs of `cell` along x, then
    /// y, then z. Neighbours then sit close in memory, and the particles of any x window
    /// (the replay's moving region) form one contiguous index range.
    pub fn sorted_spatially(self, cell: f64) -> Self {
        let key = |i: usize| -> (i64, i64, f64) {
            let c = self.position[i];
            (
                (c.x / cell).floor() as i64,
                (c.y / cell).floor() as i64,
                c.z,
            )
        };
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_by(|&a, &b| {
            let (ka, kb) = (key(a), key(b));
            ka.0.cmp(&kb.0)
                .then(ka.1.cmp(&kb.1))
                .then(ka.2.total_cmp(&kb.2))
        });
        self.select(&order)
    }

    /// The particles at `indices`, in that order, with their whole state.
    pub fn select(&self, indices: &[usize]) -> Self {
        Self {
            position: indices.iter().map(|&i| self.position[i]).collect(),
            velocity: indices.iter().map(|&i| self.velocity[i]).collect(),
            spin: indices.iter().map(|&i| self.spin[i]).collect(),
            radius: indices.iter().map(|&i| self.radius[i]).collect(),
            mass: indices.iter().map(|&i| self.mass[i]).collect(),
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Moment of inertia of particle `i` (solid sphere), kg m^2.
    pub fn inertia(&self, i: usize) -> f64 {
        0.4 * self.mass[i] * self.radius[i] * self.radius[i]
    }

    /// Translational plus rotational kinetic energy of all particles, J.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                0.5 * self.mass[i] * self.velocity[i].norm_squared()
                    + 0.5 * self.inertia(i) * self.spin[i].norm_squared()
            })
            .sum()
    }

    /// Largest radius, m.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest radius, m.
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().fold(f64::INFINITY, f64::min)
    }
}
