//! The steel box that holds a bed: the floor (the ramp surface), two side walls and two end
//! walls, all planes of the bed frame (x downhill along the floor, y across, z normal).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Number of walls of a [`Container`].
pub const WALLS: usize = 5;

/// An open-topped box `[0, length] x [-width/2, width/2] x [0, inf)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Container {
    /// Inside length along the slope, m.
    pub length: f64,
    /// Inside width across the slope, m.
    pub width: f64,
}

impl Container {
    /// Inward unit normal and offset `c` of wall `k`: the inside is `n . x >= c`.
    pub fn wall(&self, k: usize) -> (Vector3<f64>, f64) {
        let half = 0.5 * self.width;
        match k {
            0 => (Vector3::z(), 0.0),
            1 => (Vector3::y(), -half),
            2 => (-Vector3::y(), -half),
            3 => (Vector3::x(), 0.0),
            _ => (-Vector3::x(), -self.length),
        }
    }

    /// Distance of `p` from wall `k`, m (negative outside).
    pub fn distance(&self, k: usize, p: &Vector3<f64>) -> f64 {
        let (n, c) = self.wall(k);
        n.dot(p) - c
    }
}
