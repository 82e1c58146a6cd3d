//! The height map: a regular grid of nodes in the terrain plane, each with its own state,
//! and the force of the ground on a body pressing into it.
//!
//! Per body and step (Chrono's order): the nodes under the body's footprint whose sinkage
//! exceeds their permanent depression form the contact patch; its width `b = 2 A / L` (area
//! over half its perimeter, counted in grid cells) enters the Bekker term; each node's
//! normal stress, less the damping `R v_n` (never below zero), and its tangential stress
//! from the body's slip over the step act on the node's cell at the body's underside. The
//! normal stress pushes along the body's own surface (a cell keeps its vertical share): on a
//! sunk sphere's front also backwards, so that a foot pushed sideways meets the soil ahead of
//! it, which stresses along the terrain normal alone would not give (the walker's stance
//! feet then crept downhill until it fell at 20 degrees). The sum is the force, and its
//! moment about the body's origin the torque. A node under no body keeps its state:
//! footprints and tracks persist.

use nalgebra::{Vector2, Vector3};

use crate::node::NodeState;
use crate::shape::{BodyPose, ContactShape};
use crate::soil::{Interface, SoilError, SoilParams};

/// The grid: `nx` x `ny` nodes at the centres of square cells of side `cell`, the first
/// cell's corner at `origin` (terrain frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerrainGrid {
    /// Corner of the first cell, m.
    pub origin: Vector2<f64>,
    /// Cell side, m.
    pub cell: f64,
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along y.
    pub ny: usize,
}

impl TerrainGrid {
    /// Centre of node (i, j), m.
    pub fn node_position(&self, i: usize, j: usize) -> Vector2<f64> {
        self.origin + self.cell * Vector2::new(i as f64 + 0.5, j as f64 + 0.5)
    }

    /// The index range of the nodes whose centres lie in the rectangle (min, max).
    fn covering(
        &self,
        (min, max): (Vector2<f64>, Vector2<f64>),
    ) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let range = |lo: f64, hi: f64, origin: f64, n: usize| {
            let first = ((lo - origin) / self.cell - 0.5).ceil().max(0.0) as usize;
            let last = ((hi - origin) / self.cell - 0.5).floor();
            let end = if last < 0.0 {
                0
            } else {
                (last as usize + 1).min(n)
            };
            first.min(end)..end
        };
        (
            range(min.x, max.x, self.origin.x, self.nx),
            range(min.y, max.y, self.origin.y, self.ny),
        )
    }
}

/// The ground's action on one body over one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyForce {
    /// Force on the body, terrain frame, N.
    pub force: Vector3<f64>,
    /// Moment of that force about the body's origin, N m.
    pub torque: Vector3<f64>,
    /// Area of the contact patch, m^2.
    pub area: f64,
    /// Its width b = 2 A / L, m.
    pub width: f64,
    /// Deepest sinkage under the body, m.
    pub max_sinkage: f64,
}

/// A deformable ground: the grid, the soil and every node's state.
#[derive(Clone, Debug)]
pub struct Terrain {
    grid: TerrainGrid,
    soil: SoilParams,
    nodes: Vec<NodeState>,
    /// The buffers of [`Terrain::contact`], kept from one call to the next so that a step
    /// allocates nothing.
    scratch: ContactScratch,
}

/// A body's nodes in one [`Terrain::contact`]: their positions and ground heights, and the
/// body's underside where it presses below the ground.
#[derive(Clone, Debug, Default)]
struct ContactScratch {
    points: Vec<(Vector2<f64>, f64)>,
    bottoms: Vec<Option<f64>>,
}

impl Terrain {
    /// Undisturbed ground of `soil` on `grid`.
    pub fn new(grid: TerrainGrid, soil: SoilParams) -> Result<Self, SoilError> {
        soil.validate()?;
        if !(grid.cell.is_finite() && grid.cell > 0.0 && grid.nx > 0 && grid.ny > 0) {
            return Err(SoilError {
                field: "grid.cell",
                value: grid.cell,
                allowed: "a positive cell size and at least one node each way",
            });
        }
        Ok(Self {
            grid,
            soil,
            nodes: vec![NodeState::default(); grid.nx * grid.ny],
            scratch: ContactScratch::default(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> &TerrainGrid {
        &self.grid
    }

    /// The soil.
    pub fn soil(&self) -> &SoilParams {
        &self.soil
    }

    /// The state of node (i, j).
    pub fn node(&self, i: usize, j: usize) -> &NodeState {
        &self.nodes[j * self.grid.nx + i]
    }

    /// The force of the ground on `shape` at `pose` over a step of `dt`, with the shear law
    /// of `interface`; updates the nodes under it.
    pub fn contact(
        &mut self,
        shape: &dyn ContactShape,
        pose: &BodyPose,
        interface: &Interface,
        dt: f64,
    ) -> BodyForce {
        let mut scratch = std::mem::take(&mut self.scratch);
        let out = self.contact_with(shape, pose, interface, dt, &mut scratch);
        self.scratch = scratch;
        out
    }

    /// [`Terrain::contact`] with its buffers.
    fn contact_with(
        &mut self,
        shape: &dyn ContactShape,
        pose: &BodyPose,
        interface: &Interface,
        dt: f64,
        scratch: &mut ContactScratch,
    ) -> BodyForce {
        let (xs, ys) = self.grid.covering(shape.footprint(pose));
        if shape.lowest(pose) > 0.0 {
            // Above the undisturbed surface, the body touches no node: what it held goes.
            for j in ys {
                for i in xs.clone() {
                    self.nodes[j * self.grid.nx + i].release();
                }
            }
            return BodyForce::default();
        }
        let nx_local = xs.len();
        // The patch: nodes the body presses below their permanent depression.
        let ContactScratch { points, bottoms } = scratch;
        points.clear();
        for j in ys.clone() {
            let row = &self.nodes[j * self.grid.nx..(j + 1) * self.grid.nx];
            points.extend(
                xs.clone()
                    .map(|i| (self.grid.node_position(i, j), row[i].surface_height())),
            );
        }
        shape.pressing(pose, points, bottoms);
        for (k, bottom) in bottoms.iter().enumerate() {
            if bottom.is_none() {
                // Above the ground here: whatever it held is released.
                let (i, j) = (xs.start + k % nx_local, ys.start + k / nx_local);
                self.nodes[j * self.grid.nx + i].release();
            }
        }
        let count = bottoms.iter().filter(|p| p.is_some()).count();
        if count == 0 {
            return BodyForce::default();
        }
        let at = |a: usize, b: usize| bottoms[b * nx_local + a].is_some();
        let mut edges = 0usize;
        for b in 0..ys.len() {
            for a in 0..nx_local {
                if !at(a, b) {
                    continue;
                }
                let neighbours = [
                    a > 0 && at(a - 1, b),
                    a + 1 < nx_local && at(a + 1, b),
                    b > 0 && at(a, b - 1),
                    b + 1 < ys.len() && at(a, b + 1),
                ];
                edges += neighbours.iter().filter(|&&n| !n).count();
            }
        }
        let cell_area = self.grid.cell * self.grid.cell;
        let area = count as f64 * cell_area;
        let width = 2.0 * area / (edges as f64 * self.grid.cell);
        let mut out = BodyForce {
            area,
            width,
            ..BodyForce::default()
        };
        for (b, j) in ys.enumerate() {
            for (a, i) in xs.clone().enumerate() {
                let k = b * nx_local + a;
                let Some(z) = bottoms[k] else {
                    continue;
                };
                let (sinkage, point) = (-z, Vector3::new(points[k].0.x, points[k].0.y, z));
                let node = &mut self.nodes[j * self.grid.nx + i];
                let sigma = node.normal_stress(&self.soil, sinkage, width);
                let v = pose.velocity_at(&point);
                let normal = (sigma - self.soil.damping * v.z).max(0.0);
                let tau = node.shear_stress(interface, sigma, v.xy() * dt);
                // The pressure acts along the body's surface: on an inclined part of it (a
                // sunk foot's front), also sideways; a cell carries the same vertical share.
                let tilt = shape.underside_tilt(pose, &point);
                let f = cell_area
                    * Vector3::new(tau.x - normal * tilt.x, tau.y - normal * tilt.y, normal);
                out.force += f;
                out.torque += (point - pose.position).cross(&f);
                out.max_sinkage = out.max_sinkage.max(sinkage);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::Cuboid;
    use crate::soil::SoilPreset;

    #[test]
    fn the_patch_of_a_rectangle_has_its_width_and_area() {
        let grid = TerrainGrid {
            origin: Vector2::new(-1.0, -1.0),
            cell: 0.005,
            nx: 400,
            ny: 400,
        };
        let mut terrain = Terrain::new(grid, SoilParams::preset(SoilPreset::Lunar)).expect("valid");
        let plate = Cuboid {
            half_extents: Vector3::new(0.2, 0.05, 0.02),
        };
        let pose = BodyPose::at_rest(Vector3::new(0.0, 0.0, 0.02 - 1e-3));
        let soil = SoilParams::preset(SoilPreset::Lunar);
        let f = terrain.contact(&plate, &pose, &soil.soil_interface(), 1e-3);
        assert!((f.area - 0.04).abs() < 1e-12, "{}", f.area);
        assert!((f.width - 0.08).abs() < 1e-12, "{}", f.width);
        let p = soil.bekker_pressure(1e-3, 0.08);
        assert!((f.force.z - p * 0.04).abs() < 1e-6 * p);
        assert!(f.torque.norm() < 1e-9 * f.force.z);
    }

    #[test]
    fn a_sunk_sphere_pushed_sideways_meets_the_soil_ahead_of_it() {
        use crate::shape::Sphere;
        let soil = SoilParams::preset(SoilPreset::Lunar);
        let grid = TerrainGrid {
            origin: Vector2::new(-0.1, -0.1),
            cell: 0.001,
            nx: 200,
            ny: 200,
        };
        let mut terrain = Terrain::new(grid, soil).expect("valid");
        let foot = Sphere { radius: 0.0265 };
        let interface = soil.soil_interface();
        // Sink it 1.5 cm, then push it forward by 2 mm at 1 cm/s.
        let mut pose = BodyPose::at_rest(Vector3::new(0.0, 0.0, foot.radius - 0.015));
        let at_rest = terrain.contact(&foot, &pose, &interface, 1e-3);
        assert!(
            at_rest.force.x.abs() < 1e-9 * at_rest.force.z,
            "symmetric at rest"
        );
        pose.velocity = Vector3::new(0.01, 0.0, 0.0);
        let mut pushed = BodyForce::default();
        for _ in 0..200 {
            pose.position.x += 0.01 * 1e-3;
            pushed = terrain.contact(&foot, &pose, &interface, 1e-3);
        }
        // The front is pressed into fresh soil, the rear unloads elastically: the pressure on
        // the sphere's front pushes it back.
        assert!(pushed.force.x < -0.1 * pushed.force.z, "{:?}", pushed.force);
    }
}
