//! A convex hull's faces indexed by a grid of cells around it, so that the face a point
//! lies farthest out of (the hull's signed distance in [`crate::robot_shape::Shape::touch`])
//! is found without visiting every face, and is exactly the face the scan of all of them
//! finds.
//!
//! Why: the belly shell's hull has 444 faces, and every particle near the belly asked all of
//! them at every step. A face's value `n . x - c` is linear in `x`, so over a cell it stays
//! within `(|n_x| + |n_y| + |n_z|) h / 2` of its value at the centre (`h` the cell's edge).
//! In a cell, the largest of the faces' least values, `L`, is a floor under the farthest
//! face's value anywhere in the cell; a face whose greatest value in the cell is below `L`
//! is never the farthest there, nor tied with it. Each cell keeps the others, and a point
//! scans its cell's list in face order with the full scan's tie rule (the last of equal
//! values wins): the answer is the full scan's to the bit. Points outside the grid scan
//! every face. With 1 cm cells a point near the belly's hull computes about 70 faces.

use nalgebra::Vector3;

/// Edge of a grid cell, m.
const CELL: f64 = 0.01;
/// How far the grid reaches beyond the hull's vertices, m: more than a particle's radius
/// plus the skin, the farthest a candidate particle's centre can be.
const MARGIN: f64 = 0.05;
/// Slack on the floor `L` for the rounding of the face values (a few 1e-16 m).
const SLACK: f64 = 1e-9;

/// A convex hull's faces `(n, c)` (outward normal, offset: inside is `n . x <= c`), listed
/// per cell of a grid around the hull.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct FaceGrid {
    /// Lower corner of the grid, m.
    lo: Vector3<f64>,
    /// Cells along each axis.
    dims: [usize; 3],
    /// Per cell (x fastest), the start of its faces in `faces`; one more entry at the end.
    start: Vec<u32>,
    /// The cells' faces, ascending within each cell.
    faces: Vec<u16>,
}

impl FaceGrid {
    /// Indexes `faces` of the hull with `vertices`.
    pub fn new(faces: &[(Vector3<f64>, f64)], vertices: &[Vector3<f64>]) -> Self {
        if faces.is_empty() || vertices.is_empty() || faces.len() > usize::from(u16::MAX) {
            return Self::default();
        }
        let lo = vertices
            .iter()
            .fold(Vector3::repeat(f64::INFINITY), |a, v| a.inf(v))
            - Vector3::repeat(MARGIN);
        let hi = vertices
            .iter()
            .fold(Vector3::repeat(f64::NEG_INFINITY), |a, v| a.sup(v))
            + Vector3::repeat(MARGIN);
        let dims: [usize; 3] = std::array::from_fn(|k| ((hi[k] - lo[k]) / CELL).ceil() as usize);
        // Over a cell, face f's value lies within `half_width[f]` of its value at the
        // centre (widened by the slack on every side).
        let half_width: Vec<f64> = faces
            .iter()
            .map(|(n, _)| n.abs().sum() * (0.5 * CELL + SLACK))
            .collect();
        let mut start = vec![0u32];
        let mut listed = Vec::new();
        let mut at_centre = vec![0.0; faces.len()];
        for z in 0..dims[2] {
            for y in 0..dims[1] {
                for x in 0..dims[0] {
                    let centre = lo
                        + (Vector3::new(x as f64, y as f64, z as f64) + Vector3::repeat(0.5))
                            * CELL;
                    let mut floor = f64::NEG_INFINITY;
                    for (f, (n, c)) in faces.iter().enumerate() {
                        at_centre[f] = n.dot(&centre) - c;
                        floor = floor.max(at_centre[f] - half_width[f]);
                    }
                    listed.extend(
                        (0..faces.len())
                            .filter(|&f| at_centre[f] + half_width[f] >= floor - SLACK)
                            .map(|f| f as u16),
                    );
                    start.push(listed.len() as u32);
                }
            }
        }
        Self {
            lo,
            dims,
            start,
            faces: listed,
        }
    }

    /// The face `(n, n . x - c)` with the largest value at `x`, the last of equal ones in
    /// face order: what `faces.iter().map(..).max_by(total_cmp)` gives, to the bit. `None`
    /// for no faces. `faces` must be the ones the index was made from.
    pub fn farthest(
        &self,
        faces: &[(Vector3<f64>, f64)],
        x: &Vector3<f64>,
    ) -> Option<(Vector3<f64>, f64)> {
        self.search(faces, x, &mut 0)
    }

    /// [`Self::farthest`], counting the faces it computes in `visited`.
    fn search(
        &self,
        faces: &[(Vector3<f64>, f64)],
        x: &Vector3<f64>,
        visited: &mut usize,
    ) -> Option<(Vector3<f64>, f64)> {
        let value = |f: usize| {
            let (n, c) = &faces[f];
            n.dot(x) - c
        };
        // (value, face) of the best so far; a later face of equal value replaces it, as the
        // scan's `max_by` does.
        let mut best: Option<(f64, usize)> = None;
        let mut offer = |f: usize| {
            *visited += 1;
            let v = value(f);
            if best.is_none_or(|(b, _)| v.total_cmp(&b) != std::cmp::Ordering::Less) {
                best = Some((v, f));
            }
        };
        match self.cell(x) {
            Some(cell) => {
                let (from, to) = (self.start[cell] as usize, self.start[cell + 1] as usize);
                self.faces[from..to]
                    .iter()
                    .for_each(|&f| offer(usize::from(f)));
            }
            None => (0..faces.len()).for_each(&mut offer),
        }
        best.map(|(v, f)| (faces[f].0, v))
    }

    /// The cell holding `x`, if the grid reaches it.
    fn cell(&self, x: &Vector3<f64>) -> Option<usize> {
        if self.start.len() < 2 {
            return None;
        }
        let mut index = [0usize; 3];
        for k in 0..3 {
            let t = (x[k] - self.lo[k]) / CELL;
            if !(t >= 0.0 && t < self.dims[k] as f64) {
                return None;
            }
            index[k] = (t as usize).min(self.dims[k] - 1);
        }
        Some((index[2] * self.dims[1] + index[1]) * self.dims[0] + index[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot_shape::{Shape, robot_bodies};
    use glissade_model::robot_model::RobotModel;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The index gives the face the scan of every face gives, bit for bit, at points on,
    /// inside, near and far from the belly shell's hull, on its vertices and on cell
    /// boundaries; near the hull it visits a small fraction of the faces.
    #[test]
    fn the_farthest_face_is_the_full_scan_s() {
        let model = RobotModel::aliengo().expect("model");
        let bodies = robot_bodies(&model).expect("bodies");
        let Shape::Convex {
            faces, vertices, ..
        } = &bodies[0].shape
        else {
            panic!("the first body is the shell hull");
        };
        let index = FaceGrid::new(faces, vertices);
        let scan = |x: &Vector3<f64>| {
            faces
                .iter()
                .map(|(n, c)| (*n, n.dot(x) - c))
                .max_by(|a, b| a.1.total_cmp(&b.1))
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let centre = vertices.iter().sum::<Vector3<f64>>() / vertices.len() as f64;
        let mut points: Vec<Vector3<f64>> = Vec::new();
        for _ in 0..20_000 {
            let v = vertices[rng.random_range(0..vertices.len())];
            let w = vertices[rng.random_range(0..vertices.len())];
            let on_hull_ish = v + rng.random_range(0.0..1.0) * (w - v);
            let jitter = Vector3::new(
                rng.random_range(-0.03..0.03),
                rng.random_range(-0.03..0.03),
                rng.random_range(-0.03..0.03),
            );
            points.push(on_hull_ish + jitter);
            points.push(centre + (on_hull_ish - centre) * rng.random_range(0.0..3.0));
            // On a cell boundary.
            let mut b = on_hull_ish;
            b.x = index.lo.x + (((b.x - index.lo.x) / CELL).round()) * CELL;
            points.push(b);
        }
        points.extend(vertices.iter().copied());
        let (mut near, mut visited_near) = (0usize, 0usize);
        for x in &points {
            let expected = scan(x).expect("faces");
            let mut visited = 0;
            let got = index.search(faces, x, &mut visited).expect("faces");
            assert_eq!(
                got.0.map(f64::to_bits),
                expected.0.map(f64::to_bits),
                "{x:?}"
            );
            assert_eq!(got.1.to_bits(), expected.1.to_bits(), "{x:?}");
            if expected.1.abs() < 0.03 {
                near += 1;
                visited_near += visited;
            }
        }
        assert!(near > 10_000, "{near} points near the hull");
        let mean = visited_near as f64 / near as f64;
        eprintln!(
            "{} cells, {} listed, {mean:.1} of {} faces visited near the hull",
            index.start.len() - 1,
            index.faces.len(),
            faces.len()
        );
        assert!(
            mean < 0.2 * faces.len() as f64,
            "{mean} faces visited on average"
        );
    }
}
