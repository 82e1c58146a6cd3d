//! Verlet neighbour list of particle pairs, built with a cell grid and rebuilt when any
//! moving particle has travelled half the skin; contact histories carry over from one list
//! to the next.
//!
//! Only pairs with at least one moving particle are listed: two frozen particles never push
//! on each other. A rebuild costs what the moving particles and their neighbours cost, not
//! what the whole bed does. A contact whose two particles both stop keeps its history aside
//! (its springs hold their state while nothing moves) and takes it up again when one of them
//! moves. Pairs are stored once (`i < j`), sorted by `(i, j)`, so a rebuild
//! finds an old pair's history by binary search, and the order of every sum is fixed: same
//! input, same numbers, however many threads.

use std::collections::HashMap;

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::contact_law::ContactHistory;

/// The box of a rebuild's cell grid: the `near` particles' bounding box or, if that would
/// make too many cells of size `cell`, per axis the range of their central 98 %. A particle flung far from the others (the
/// bed is open at the top) would otherwise stretch the grid, and the cost of a rebuild with
/// it; outside the box, particles fall into its border cells.
fn grid_box(position: &[Vector3<f64>], near: &[u32], cell: f64) -> (Vector3<f64>, Vector3<f64>) {
    let (mut lo, mut hi) = (position[near[0] as usize], position[near[0] as usize]);
    for &i in near {
        lo = lo.inf(&position[i as usize]);
        hi = hi.sup(&position[i as usize]);
    }
    let cells: f64 = (0..3).map(|k| (hi[k] - lo[k]) / cell + 1.0).product();
    if cells <= 8.0 * near.len() as f64 + 4096.0 {
        return (lo, hi);
    }
    let mut lo = Vector3::zeros();
    let mut hi = Vector3::zeros();
    let mut values: Vec<f64> = Vec::with_capacity(near.len());
    for k in 0..3 {
        values.clear();
        values.extend(near.iter().map(|&i| position[i as usize][k]));
        let last = values.len() - 1;
        let cut = if values.len() >= 1000 {
            values.len() / 100
        } else {
            0
        };
        let (_, low, _) = values.select_nth_unstable_by(cut, f64::total_cmp);
        lo[k] = *low;
        let (_, high, _) = values.select_nth_unstable_by(last - cut, f64::total_cmp);
        hi[k] = *high;
    }
    (lo, hi)
}

/// The pair list and what each pair remembers.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Candidate pairs `(i, j)`, `i < j`, at least one of them moving, sorted.
    pub pairs: Vec<[u32; 2]>,
    /// Contact history of each pair.
    pub history: Vec<ContactHistory>,
    /// Per pair, whether its history may differ from the default (`false`: it is the
    /// default), set at each rebuild; the step keeps it so, and then reads the history of a
    /// pair that does not touch only when the pair has just come apart.
    pub may_have_history: Vec<bool>,
    /// The moving particles at the last build, ascending, and their positions then (m).
    watched: Vec<u32>,
    reference: Vec<Vector3<f64>>,
    /// Whether the list has been built at all.
    built: bool,
    /// Histories of contacts between two frozen particles, kept until one of them moves
    /// again (looked up only, so the map's order plays no part).
    dormant: HashMap<[u32; 2], ContactHistory>,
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

    /// Whether two pairs could have closed the skin since the last build: a pair not listed
    /// was at least the skin apart, and comes into contact only if its particles' travel adds
    /// up to the skin, so the list holds while the two largest travels of the particles that
    /// were moving at the build sum to less (frozen particles do not travel). A list never
    /// built needs a build.
    pub fn needs_rebuild(&self, position: &[Vector3<f64>]) -> bool {
        if !self.built {
            return true;
        }
        let top_two = |(a, b): (f64, f64), d: f64| {
            if d > a { (d, a) } else { (a, b.max(d)) }
        };
        let (first, second) = self
            .watched
            .par_iter()
            .zip(&self.reference)
            .with_min_len(1024)
            .map(|(&i, r)| {
                position
                    .get(i as usize)
                    .map_or(f64::INFINITY, |p| (p - r).norm())
            })
            .fold(|| (0.0, 0.0), top_two)
            .reduce(|| (0.0, 0.0), |x, (a, b)| top_two(top_two(x, a), b));
        first + second >= self.skin
    }

    /// Rebuilds the list with every particle moving (all pairs within reach).
    pub fn rebuild(&mut self, position: &[Vector3<f64>], radius: &[f64]) {
        let all: Vec<u32> = (0..position.len() as u32).collect();
        self.rebuild_around(position, radius, &all, &vec![true; position.len()]);
    }

    /// Rebuilds the list with the pairs within reach that involve at least one moving
    /// particle. `near` (ascending) must hold every moving particle and every frozen one a
    /// moving particle can reach; histories of surviving pairs are kept.
    ///
    /// Long on purpose: the cell binning, pair search and history carry-over of one rebuild share their buffers in the hot path.
    pub fn rebuild_around(
        &mut self,
        position: &[Vector3<f64>],
        radius: &[f64],
        near: &[u32],
        moving: &[bool],
    ) {
        let watched: Vec<u32> = near
            .iter()
            .copied()
            .filter(|&i| moving[i as usize])
            .collect();
        let reference = watched.iter().map(|&i| position[i as usize]).collect();
        self.built = true;
        if watched.is_empty() {
            self.pairs.clear();
            self.history.clear();
            self.may_have_history.clear();
            self.watched = watched;
            self.reference = reference;
            return;
        }
        let r_max = near.iter().map(|&i| radius[i as usize]).fold(0.0, f64::max);
        let cell = 2.0 * r_max + self.skin;
        let (lo, hi) = grid_box(position, near, cell);
        let dims: [usize; 3] =
            std::array::from_fn(|k| ((hi[k] - lo[k]) / cell).floor().max(0.0) as usize + 1);
        // Clamped into the grid: clamping never separates two points by more than they
        // were, so partners within a cell of each other stay in neighbouring cells.
        let cell_of = |p: &Vector3<f64>| -> [usize; 3] {
            std::array::from_fn(|k| (((p[k] - lo[k]) / cell).max(0.0) as usize).min(dims[k] - 1))
        };
        let flat = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
        let cells = dims[0] * dims[1] * dims[2];
        // Counting sort of the near particles by cell.
        let mut start = vec![0u32; cells + 1];
        let owner: Vec<usize> = near
            .iter()
            .map(|&i| flat(cell_of(&position[i as usize])))
            .collect();
        for &c in &owner {
            start[c + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        // Each cell's particles side by side in memory: index, position, radius, moving.
        let mut fill = start.clone();
        let mut sorted = vec![(0u32, Vector3::zeros(), 0.0, false); owner.len()];
        for (k, &c) in owner.iter().enumerate() {
            let j = near[k] as usize;
            sorted[fill[c] as usize] = (near[k], position[j], radius[j], moving[j]);
            fill[c] += 1;
        }
        let skin = self.skin;
        // Row of particle i: its partners j > i within reach, one of the two moving. Rows of
        // consecutive near particles in chunks, each row sorted: the chunks concatenated in
        // order are the sorted pair list.
        let chunks: Vec<Vec<[u32; 2]>> = near
            .par_chunks(128)
            .map(|chunk| {
                let mut found = Vec::new();
                for &a in chunk {
                    let i = a as usize;
                    let (x_i, r_i, moving_i) = (position[i], radius[i], moving[i]);
                    let row_start = found.len();
                    let c = cell_of(&x_i);
                    // The three cells along x of each (y, z) neighbour row are adjacent in
                    // the flat order: one slice each.
                    let x_lo = c[0].saturating_sub(1);
                    let x_hi = (c[0] + 1).min(dims[0] - 1);
                    for z in c[2].saturating_sub(1)..=(c[2] + 1).min(dims[2] - 1) {
                        for y in c[1].saturating_sub(1)..=(c[1] + 1).min(dims[1] - 1) {
                            let first = start[flat([x_lo, y, z])] as usize;
                            let last = start[flat([x_hi, y, z]) + 1] as usize;
                            for &(b, x_j, r_j, moving_j) in &sorted[first..last] {
                                if b <= a || !(moving_i || moving_j) {
                                    continue;
                                }
                                let reach = r_i + r_j + skin;
                                if (x_i - x_j).norm_squared() < reach * reach {
                                    found.push([a, b]);
                                }
                            }
                        }
                    }
                    found[row_start..].sort_unstable();
                }
                found
            })
            .collect();
        let pairs: Vec<[u32; 2]> = chunks.concat();
        for (&[i, j], h) in self.pairs.iter().zip(&self.history) {
            if !moving[i as usize] && !moving[j as usize] && *h != ContactHistory::default() {
                self.dormant.insert([i, j], *h);
            }
        }
        // Both lists sorted: one merge walk finds each surviving pair's history; a new pair
        // takes it from the dormant store, if it was a frozen contact.
        let mut history = Vec::with_capacity(pairs.len());
        let mut k = 0;
        for pair in &pairs {
            while k < self.pairs.len() && self.pairs[k] < *pair {
                k += 1;
            }
            let h = if k < self.pairs.len() && self.pairs[k] == *pair {
                Some(self.history[k])
            } else if self.dormant.is_empty() {
                None
            } else {
                self.dormant.remove(pair)
            };
            history.push(h.unwrap_or_default());
        }
        self.may_have_history = history
            .iter()
            .map(|h| *h != ContactHistory::default())
            .collect();
        self.pairs = pairs;
        self.history = history;
        self.watched = watched;
        self.reference = reference;
    }

    /// The stored history of pair `(i, j)`, if the current list holds it.
    pub fn history_of(&self, i: u32, j: u32) -> Option<ContactHistory> {
        self.pairs
            .binary_search(&[i, j])
            .ok()
            .map(|k| self.history[k])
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
        assert!(!list.needs_rebuild(&position));
        // One particle alone can travel almost the whole skin (1.5 mm) before a contact can
        // be missed; two travelling towards each other, half of it each.
        position[3].x += 0.0014;
        assert!(!list.needs_rebuild(&position));
        position[7].x -= 0.0002;
        assert!(list.needs_rebuild(&position));

        // With some particles frozen: exactly the pairs that involve a moving one, and only
        // the moving ones are watched.
        let moving: Vec<bool> = (0..position.len()).map(|k| k % 3 == 0).collect();
        let all: Vec<u32> = (0..position.len() as u32).collect();
        list.rebuild_around(&position, &radius, &all, &moving);
        let expected: Vec<[u32; 2]> = {
            let mut brute = Vec::new();
            for i in 0..position.len() {
                for j in i + 1..position.len() {
                    let reach = radius[i] + radius[j] + 0.0015;
                    if (moving[i] || moving[j]) && (position[i] - position[j]).norm() < reach {
                        brute.push([i as u32, j as u32]);
                    }
                }
            }
            brute
        };
        assert_eq!(list.pairs, expected);
        position[4].x += 0.002; // frozen: no rebuild
        assert!(!list.needs_rebuild(&position));
        position[6].x += 0.002; // moving
        assert!(list.needs_rebuild(&position));
    }
}
