//! Verlet neighbour list of particle pairs, built with a cell grid and rebuilt when any
//! moving particle has travelled half the skin; contact histories carry over from one list
//! to the next.
//!
//! Pairs are stored once (`i < j`), sorted by `(i, j)`, so a rebuild finds an old pair's
//! history by binary search in the old list's row of `i`, and the order of every sum is
//! fixed: same input, same numbers, however many threads.

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::contact_law::ContactHistory;

/// The pair list and what each pair remembers.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Candidate pairs `(i, j)`, `i < j`, sorted.
    pub pairs: Vec<[u32; 2]>,
    /// Contact history of each pair.
    pub history: Vec<ContactHistory>,
    /// `row_start[i]..row_start[i + 1]` are the pairs whose first particle is `i`.
    row_start: Vec<u32>,
    /// Positions at the last build, m.
    reference: Vec<Vector3<f64>>,
    /// Interaction distance beyond contact, m.
    pub skin: f64,
}

impl NeighbourList {
    /// An empty list with `skin`.
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            ..Self::default()
        }
    }

    /// Whether a particle has moved more than half the skin since the last build;
    /// `position` and `moving` may be a slice of the particles starting at `offset`.
    pub fn needs_rebuild_from(
        &self,
        offset: usize,
        position: &[Vector3<f64>],
        moving: &[bool],
    ) -> bool {
        if self.reference.len() < offset + position.len() {
            return true;
        }
        let limit = 0.25 * self.skin * self.skin;
        position
            .par_iter()
            .zip(&self.reference[offset..offset + position.len()])
            .zip(moving)
            .any(|((p, r), &m)| m && (p - r).norm_squared() > limit)
    }

    /// Whether a particle has moved more than half the skin since the last build.
    pub fn needs_rebuild(&self, position: &[Vector3<f64>], moving: &[bool]) -> bool {
        self.reference.len() != position.len() || self.needs_rebuild_from(0, position, moving)
    }

    /// Rebuilds the list from `position` and `radius`; histories of surviving pairs are kept.
    pub fn rebuild(&mut self, position: &[Vector3<f64>], radius: &[f64]) {
        self.rebuild_range(position, radius, 0..position.len());
    }

    /// Rebuilds the list with the pairs among the particles of `range` only (the others
    /// get no pairs); histories of surviving pairs are kept.
    ///
    /// Long on purpose: the cell binning, pair search and history carry-over of one rebuild share their buffers in the hot path.
    pub fn rebuild_range(
        &mut self,
        position: &[Vector3<f64>],
        radius: &[f64],
        range: std::ops::Range<usize>,
    ) {
        let n = position.len();
        let range = range.start.min(n)..range.end.min(n);
        if range.is_empty() {
            let skin = self.skin;
            *self = Self::new(skin);
            self.row_start = vec![0; n + 1];
            self.reference = position.to_vec();
            return;
        }
        let r_max = radius[range.clone()].iter().copied().fold(0.0, f64::max);
        let cell = 2.0 * r_max + self.skin;
        let (mut lo, mut hi) = (position[range.start], position[range.start]);
        for p in &position[range.clone()] {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let dims: [usize; 3] =
            std::array::from_fn(|k| (((hi[k] - lo[k]) / cell).floor() as usize + 1).min(1 << 20));
        let cell_of = |p: &Vector3<f64>| -> [usize; 3] {
            std::array::from_fn(|k| (((p[k] - lo[k]) / cell) as usize).min(dims[k] - 1))
        };
        let flat = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
        let cells = dims[0] * dims[1] * dims[2];
        // Counting sort of particle indices by cell.
        let mut start = vec![0u32; cells + 1];
        let owner: Vec<usize> = position[range.clone()]
            .iter()
            .map(|p| flat(cell_of(p)))
            .collect();
        for &c in &owner {
            start[c + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut sorted = vec![0u32; owner.len()];
        for (k, &c) in owner.iter().enumerate() {
            sorted[fill[c] as usize] = (range.start + k) as u32;
            fill[c] += 1;
        }
        let skin = self.skin;
        let rows: Vec<Vec<u32>> = range
            .clone()
            .into_par_iter()
            .with_min_len(256)
            .map(|i| {
                let c = cell_of(&position[i]);
                let mut row = Vec::new();
                for dz in -1i64..=1 {
                    for dy in -1i64..=1 {
                        for dx in -1i64..=1 {
                            let nb = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                            if (0..3).any(|k| nb[k] < 0 || nb[k] >= dims[k] as i64) {
                                continue;
                            }
                            let f = flat([nb[0] as usize, nb[1] as usize, nb[2] as usize]);
                            for &j in &sorted[start[f] as usize..start[f + 1] as usize] {
                                let j = j as usize;
                                if j <= i {
                                    continue;
                                }
                                let reach = radius[i] + radius[j] + skin;
                                if (position[i] - position[j]).norm_squared() < reach * reach {
                                    row.push(j as u32);
                                }
                            }
                        }
                    }
                }
                row.sort_unstable();
                row
            })
            .collect();
        let mut pairs = Vec::with_capacity(rows.iter().map(Vec::len).sum());
        let mut row_start = vec![0u32; range.start];
        for (k, row) in rows.iter().enumerate() {
            row_start.push(pairs.len() as u32);
            pairs.extend(row.iter().map(|&j| [(range.start + k) as u32, j]));
        }
        row_start.resize(n + 1, pairs.len() as u32);
        let history = pairs
            .par_iter()
            .map(|&[i, j]| self.history_of(i, j).unwrap_or_default())
            .collect();
        self.pairs = pairs;
        self.history = history;
        self.row_start = row_start;
        self.reference = position.to_vec();
    }

    /// The stored history of pair `(i, j)`, if the current list holds it.
    pub fn history_of(&self, i: u32, j: u32) -> Option<ContactHistory> {
        let i = i as usize;
        if i + 1 >= self.row_start.len() {
            return None;
        }
        let (a, b) = (self.row_start[i] as usize, self.row_start[i + 1] as usize);
        self.pairs[a..b]
            .binary_search_by_key(&j, |p| p[1])
            .ok()
            .map(|k| self.history[a + k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_pairs_within_reach_and_keeps_history() {
        // A jittered lattice: brute force and the grid must agree.
        let mut position = Vec::new();
        let mut radius = Vec::new();
        for k in 0..400 {
            let (x, y, z) = (k % 10, (k / 10) % 8, k / 80);
            let jitter = ((k * 7919) % 13) as f64 * 1e-4;
            position.push(Vector3::new(
                x as f64 * 0.011 + jitter,
                y as f64 * 0.0105,
                z as f64 * 0.0102 - jitter,
            ));
            radius.push(0.005 + ((k * 31) % 7) as f64 * 1e-4);
        }
        let mut list = NeighbourList::new(0.0015);
        list.rebuild(&position, &radius);
        let mut brute = Vec::new();
        for i in 0..position.len() {
            for j in i + 1..position.len() {
                let reach = radius[i] + radius[j] + 0.0015;
                if (position[i] - position[j]).norm() < reach {
                    brute.push([i as u32, j as u32]);
                }
            }
        }
        assert_eq!(list.pairs, brute);
        assert!(!brute.is_empty());
        let [i, j] = list.pairs[17];
        list.history[17].shear = Vector3::new(1.0, 2.0, 3.0);
        list.rebuild(&position, &radius);
        assert_eq!(
            list.history_of(i, j).map(|h| h.shear),
            Some(Vector3::new(1.0, 2.0, 3.0))
        );
        assert!(!list.needs_rebuild(&position, &vec![true; position.len()]));
        position[3].x += 0.001;
        assert!(list.needs_rebuild(&position, &vec![true; position.len()]));
        assert!(!list.needs_rebuild(&position, &vec![false; position.len()]));
    }
}
