//! One granular bed in motion: the particles, their neighbour list, the container walls,
//! and the explicit step (contact forces, then semi-implicit Euler).
//!
//! Only *active* particles move. A caller that needs a small moving region (the replay keeps
//! the particles around the robot) sets [`GranularSystem::set_active_region`]; the others
//! stay frozen where they settled, still pushing on active neighbours. Pairs of two frozen
//! particles are neither listed nor computed, and lose their history (a bed loaded from the
//! cache carries none, so nothing is lost there). Every per-step loop, and the list rebuild,
//! visits the active particles and their neighbours only: a replay costs what its moving
//! region costs, whatever the size of the bed.
//!
//! The step is split in stages so that a caller can add forces of its own between them:
//! [`GranularSystem::prepare`] (lists), [`GranularSystem::compute_forces`] (particles and
//! walls), [`GranularSystem::add_load`] (anything else), [`GranularSystem::integrate`].

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::contact_lanes::{ContactBatch, ContactSink, PairLoad, pair_loads};
use crate::contact_law::{ContactForce, ContactHistory, ContactLaw, ContactState};
use crate::container::{Container, WALLS};
use crate::neighbours::NeighbourList;
use crate::particles::Particles;

/// An axis-aligned box of the bed frame, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    /// Lower corner.
    pub lo: Vector3<f64>,
    /// Upper corner.
    pub hi: Vector3<f64>,
}

impl Region {
    /// Whether `p` lies inside.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        (0..3).all(|k| p[k] >= self.lo[k] && p[k] <= self.hi[k])
    }
}

/// A bed and everything its step needs.
#[derive(Clone, Debug)]
pub struct GranularSystem {
    /// Particle state.
    pub particles: Particles,
    /// The box.
    pub container: Container,
    /// Gravity in the bed frame, m/s^2.
    pub gravity: Vector3<f64>,
    /// Time step, s.
    pub dt: f64,
    /// Simulated time, s.
    pub time: f64,
    particle_law: ContactLaw,
    wall_law: ContactLaw,
    /// Pairs with at least one active particle, and their histories.
    list: NeighbourList,
    /// Wall contact histories of every particle (those of the active ones live in
    /// `active_walls` between rebuilds).
    wall_history: Vec<[ContactHistory; WALLS]>,
    active: Vec<bool>,
    region: Option<Region>,
    /// The region the active set was last computed for (`None` before the first).
    region_at_build: Option<Option<Region>>,
    /// Every particle an active one can reach: the active ones and the frozen ones within
    /// reach of the region, ascending (recomputed when the region changes).
    near: Vec<u32>,
    pair_load: Vec<PairLoad>,
    /// Per active particle (by its place in `active_indices`), its pairs in `incidence`:
    /// entry = pair << 1 | (1 if it is the pair's second particle).
    incidence_start: Vec<u32>,
    incidence: Vec<u32>,
    /// Whether the list was rebuilt since `incidence` was made (only the several-thread
    /// path reads it).
    incidence_stale: bool,
    /// Place in `active_indices` of each active particle (stale for the others).
    local_of: Vec<u32>,
    /// Wall histories, forces and torques of the active particles, by place.
    active_walls: Vec<[ContactHistory; WALLS]>,
    /// Per active particle, bit `w` set where wall `w`'s history in `active_walls` may differ
    /// from the default; clear means it is the default. A step then reads only the histories
    /// of the walls a particle touches or has just left, not all five of every particle.
    active_wall_touched: Vec<u8>,
    /// Bit `w` set unless wall `w` is surely out of every active particle's reach until the
    /// next list rebuild (and no active particle holds a history with it), for the
    /// container it was computed for; the step skips the walls out of reach.
    walls_in_reach: (u8, Container),
    force: Vec<Vector3<f64>>,
    torque: Vec<Vector3<f64>>,
    rebuilds: u64,
    /// Indices of the active particles, ascending.
    active_indices: Vec<u32>,
}

impl GranularSystem {
    /// A bed of `particles` in `container`; `skin` is the neighbour-list margin, m.
    pub fn new(
        particles: Particles,
        container: Container,
        particle_law: ContactLaw,
        wall_law: ContactLaw,
        gravity: Vector3<f64>,
        dt: f64,
        skin: f64,
    ) -> Self {
        let n = particles.len();
        Self {
            particles,
            container,
            gravity,
            dt,
            time: 0.0,
            particle_law,
            wall_law,
            list: NeighbourList::new(skin),
            wall_history: vec![[ContactHistory::default(); WALLS]; n],
            active: vec![true; n],
            region: None,
            region_at_build: None,
            near: Vec::new(),
            pair_load: Vec::new(),
            incidence_start: vec![0],
            incidence: Vec::new(),
            incidence_stale: true,
            local_of: vec![0; n],
            active_walls: Vec::new(),
            active_wall_touched: Vec::new(),
            walls_in_reach: (ALL_WALLS, container),
            force: Vec::new(),
            torque: Vec::new(),
            rebuilds: 0,
            active_indices: Vec::new(),
        }
    }

    /// Restricts motion to the particles inside `region` (`None`: all move). Takes effect at
    /// the next [`Self::prepare`] once the region has moved by half the skin.
    pub fn set_active_region(&mut self, region: Option<Region>) {
        self.region = region;
    }

    /// Number of moving particles.
    pub fn active_count(&self) -> usize {
        self.active_indices.len()
    }

    /// Indices of the moving particles, ascending (as of the last [`Self::prepare`]).
    pub fn active_indices(&self) -> &[u32] {
        &self.active_indices
    }

    /// Neighbour-list rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    fn region_moved(&self) -> bool {
        let half = 0.5 * self.list.skin;
        match (self.region, self.region_at_build) {
            (_, None) => true,
            (None, Some(None)) => false,
            (Some(a), Some(Some(b))) => (a.lo - b.lo).amax() > half || (a.hi - b.hi).amax() > half,
            _ => true,
        }
    }

    /// Marks the particles inside the region active, over the whole bed, and lists the
    /// particles an active one can reach. Frozen particles do not move, so this is needed
    /// only when the region changes.
    fn scan_whole_bed(&mut self) {
        let p = &mut self.particles;
        let region = self.region;
        for i in 0..p.len() {
            let active = region.is_none_or(|r| r.contains(&p.position[i]));
            if self.active[i] && !active {
                // A particle the robot has left behind stops where it is.
                p.velocity[i] = Vector3::zeros();
                p.spin[i] = Vector3::zeros();
            }
            self.active[i] = active;
        }
        self.near = match region {
            None => (0..p.len() as u32).collect(),
            Some(r) => {
                let reach = Vector3::repeat(2.0 * p.max_radius() + self.list.skin);
                let grown = Region {
                    lo: r.lo - reach,
                    hi: r.hi + reach,
                };
                (0..p.len() as u32)
                    .filter(|&i| self.active[i as usize] || grown.contains(&p.position[i as usize]))
                    .collect()
            }
        };
    }

    /// Moves the wall histories from the old active set's places to `indices`' (both
    /// ascending): a particle that stops hands its histories back to the whole bed's store,
    /// one that starts takes its own from there.
    fn carry_wall_histories(&mut self, indices: &[u32]) {
        let old = &self.active_indices;
        let mut walls = Vec::with_capacity(indices.len());
        let mut touched = Vec::with_capacity(indices.len());
        let mut k = 0;
        for &i in indices {
            while k < old.len() && old[k] < i {
                self.wall_history[old[k] as usize] = self.active_walls[k];
                k += 1;
            }
            if k < old.len() && old[k] == i {
                walls.push(self.active_walls[k]);
                touched.push(self.active_wall_touched[k]);
                k += 1;
            } else {
                let histories = self.wall_history[i as usize];
                touched.push(touched_walls(&histories));
                walls.push(histories);
            }
        }
        for (&i, w) in old[k..].iter().zip(&self.active_walls[k..]) {
            self.wall_history[i as usize] = *w;
        }
        self.active_walls = walls;
        self.active_wall_touched = touched;
    }

    /// Rebuilds the neighbour list and the active set when particles or the active region
    /// have moved by half the skin.
    ///
    /// Long on purpose: the active-set and pair-list upkeep of one step share their buffers in the hot path.
    pub fn prepare(&mut self) {
        if !self.region_moved() && !self.list.needs_rebuild(&self.particles.position) {
            return;
        }
        self.rebuilds += 1;
        if self.region_at_build != Some(self.region) {
            self.region_at_build = Some(self.region);
            self.scan_whole_bed();
        } else {
            // Same region: only an active particle can have crossed its boundary.
            let region = self.region;
            let p = &mut self.particles;
            for &i in &self.active_indices {
                let i = i as usize;
                if !region.is_none_or(|r| r.contains(&p.position[i])) {
                    p.velocity[i] = Vector3::zeros();
                    p.spin[i] = Vector3::zeros();
                    self.active[i] = false;
                }
            }
        }
        let active = &self.active;
        let indices: Vec<u32> = self
            .near
            .iter()
            .copied()
            .filter(|&i| active[i as usize])
            .collect();
        if indices != self.active_indices {
            self.carry_wall_histories(&indices);
            self.active_indices = indices;
            for (k, &i) in self.active_indices.iter().enumerate() {
                self.local_of[i as usize] = k as u32;
            }
        }
        let m = self.active_indices.len();
        self.force = vec![Vector3::zeros(); m];
        self.torque = vec![Vector3::zeros(); m];
        let p = &self.particles;
        self.list
            .rebuild_around(&p.position, &p.radius, &self.near, &self.active);
        self.incidence_stale = true;
        self.walls_in_reach = (self.walls_within_reach(), self.container);
    }

    /// Which walls an active particle can touch before the next list rebuild. Until then no
    /// moving particle travels as far as the skin (`NeighbourList::needs_rebuild`), so a wall
    /// that every active particle clears by the skin, and that none holds a history with,
    /// gives no load and keeps every history as it is: leaving it out changes no number.
    fn walls_within_reach(&self) -> u8 {
        let p = &self.particles;
        let skin = self.list.skin;
        let mut reach = 0u8;
        for w in 0..WALLS {
            let (n, c) = self.container.wall(w);
            let near = self
                .active_indices
                .iter()
                .zip(&self.active_wall_touched)
                .any(|(&i, touched)| {
                    let i = i as usize;
                    touched & (1 << w) != 0 || n.dot(&p.position[i]) - c - p.radius[i] < skin
                });
            if near {
                reach |= 1 << w;
            }
        }
        reach
    }

    /// The walls the step must visit: those within reach, or all of them if the container
    /// has changed since the reach was found.
    fn walls_to_visit(&self) -> u8 {
        match self.walls_in_reach {
            (reach, container) if container == self.container => reach,
            _ => ALL_WALLS,
        }
    }

    /// Indexes the pairs per active particle, in pair order (`incidence`), for the
    /// several-thread sum; once per list rebuild, by the first step that needs it.
    fn index_pairs_per_particle(&mut self) {
        if !self.incidence_stale {
            return;
        }
        self.incidence_stale = false;
        let m = self.active_indices.len();
        let mut count = vec![0u32; m + 1];
        for &[i, j] in &self.list.pairs {
            for k in [i, j] {
                if self.active[k as usize] {
                    count[self.local_of[k as usize] as usize + 1] += 1;
                }
            }
        }
        for k in 0..m {
            count[k + 1] += count[k];
        }
        let mut fill = count.clone();
        self.incidence = vec![0; count[m] as usize];
        for (slot, &[i, j]) in self.list.pairs.iter().enumerate() {
            for (k, second) in [(i, 0), (j, 1)] {
                if self.active[k as usize] {
                    let local = self.local_of[k as usize] as usize;
                    self.incidence[fill[local] as usize] = ((slot as u32) << 1) | second;
                    fill[local] += 1;
                }
            }
        }
        self.incidence_start = count;
    }

    /// Particle-particle and particle-wall forces of the current state; overwrites the
    /// accumulated loads.
    ///
    /// Each particle's load is the sum of its pairs' loads in pair order, from zero, and then
    /// its walls' in wall order, whichever path computes it: the same numbers to the bit.
    /// With one thread (the sweep runs each replay on a core of its own) the pairs add their
    /// loads to both particles as they go, and a pair apart adds nothing; with more, each
    /// pair's load is stored (zero for a pair apart) and every particle sums its own in
    /// parallel. Leaving the zeros out changes no sum: one that starts from +0 is never -0,
    /// and adding or subtracting +0 leaves any other value as it is.
    pub fn compute_forces(&mut self) {
        if rayon::current_num_threads() == 1 {
            self.sum_pair_loads_in_pair_order();
            let walls =
                WallContacts::new(&self.particles, &self.wall_law, &self.container, self.dt)
                    .visiting(self.walls_to_visit());
            walls.add_loads(
                &self.active_indices,
                &mut self.force,
                &mut self.torque,
                &mut self.active_walls,
                &mut self.active_wall_touched,
            );
        } else {
            self.sum_loads_per_particle();
        }
    }

    /// The pairs' loads, summed as each pair is computed (one thread).
    fn sum_pair_loads_in_pair_order(&mut self) {
        let dt = self.dt;
        let p = &self.particles;
        let active = &self.active;
        let law = &self.particle_law;
        let local_of = &self.local_of;
        let (force, torque) = (&mut self.force, &mut self.torque);
        force.fill(Vector3::zeros());
        torque.fill(Vector3::zeros());
        let pairs = &self.list.pairs;
        pair_loads(
            p,
            active,
            law,
            pairs,
            &mut self.list.history,
            &mut self.list.may_have_history,
            dt,
            |slot, load| {
                let [i, j] = pairs[slot];
                let (i, j) = (i as usize, j as usize);
                if active[i] {
                    let k = local_of[i] as usize;
                    force[k] += load.force_on_first;
                    torque[k] += load.torque_on_first;
                }
                if active[j] {
                    let k = local_of[j] as usize;
                    force[k] -= load.force_on_first;
                    torque[k] += load.torque_on_second;
                }
            },
        );
    }

    /// The pairs' loads stored per pair, then every particle's sum of its own and its walls'
    /// (several threads).
    fn sum_loads_per_particle(&mut self) {
        self.index_pairs_per_particle();
        let dt = self.dt;
        let p = &self.particles;
        let active = &self.active;
        let law = &self.particle_law;
        self.pair_load
            .resize(self.list.pairs.len(), PairLoad::default());
        const PAIRS: usize = 512;
        self.list
            .pairs
            .par_chunks(PAIRS)
            .zip(self.list.history.par_chunks_mut(PAIRS))
            .zip(self.list.may_have_history.par_chunks_mut(PAIRS))
            .zip(self.pair_load.par_chunks_mut(PAIRS))
            .for_each(|(((pairs, history), may_have_history), loads)| {
                loads.fill(PairLoad::default());
                pair_loads(
                    p,
                    active,
                    law,
                    pairs,
                    history,
                    may_have_history,
                    dt,
                    |slot, load| loads[slot] = *load,
                );
            });
        let walls = WallContacts::new(&self.particles, &self.wall_law, &self.container, self.dt)
            .visiting(self.walls_to_visit());
        let loads = &self.pair_load;
        let incidence = &self.incidence;
        let start = &self.incidence_start;
        const PARTICLES: usize = 256;
        self.active_indices
            .par_chunks(PARTICLES)
            .zip(self.force.par_chunks_mut(PARTICLES))
            .zip(self.torque.par_chunks_mut(PARTICLES))
            .zip(self.active_walls.par_chunks_mut(PARTICLES))
            .zip(self.active_wall_touched.par_chunks_mut(PARTICLES))
            .enumerate()
            .for_each(|(chunk, ((((indices, f), t), histories), touched))| {
                for (place, (f, t)) in f.iter_mut().zip(t.iter_mut()).enumerate() {
                    let k = chunk * PARTICLES + place;
                    *f = Vector3::zeros();
                    *t = Vector3::zeros();
                    for &e in &incidence[start[k] as usize..start[k + 1] as usize] {
                        let load = &loads[(e >> 1) as usize];
                        if e & 1 == 0 {
                            *f += load.force_on_first;
                            *t += load.torque_on_first;
                        } else {
                            *f -= load.force_on_first;
                            *t += load.torque_on_second;
                        }
                    }
                }
                walls.add_loads(indices, f, t, histories, touched);
            });
    }

    /// Adds a force and torque on particle `i` (a moving body's contact), N and N m; a
    /// frozen particle does not move, so a load on it has no effect.
    pub fn add_load(&mut self, i: usize, force: Vector3<f64>, torque: Vector3<f64>) {
        if self.active[i] {
            let k = self.local_of[i] as usize;
            self.force[k] += force;
            self.torque[k] += torque;
        }
    }

    /// Advances the active particles by one step (semi-implicit Euler).
    pub fn integrate(&mut self) {
        let dt = self.dt;
        let g = self.gravity;
        let p = &mut self.particles;
        let advance = |x: &mut Vector3<f64>,
                       v: &mut Vector3<f64>,
                       w: &mut Vector3<f64>,
                       (f, t): (&Vector3<f64>, &Vector3<f64>),
                       (m, r): (f64, f64)| {
            *v += dt * (f / m + g);
            *w += dt * t / (0.4 * m * r * r);
            *x += dt * *v;
        };
        if self.active_indices.len() == p.len() {
            // Everything moves (a bed settling): one parallel pass over the arrays.
            p.position
                .par_iter_mut()
                .zip(p.velocity.par_iter_mut())
                .zip(p.spin.par_iter_mut())
                .zip(self.force.par_iter().zip(self.torque.par_iter()))
                .zip(p.mass.par_iter().zip(p.radius.par_iter()))
                .with_min_len(512)
                .for_each(|((((x, v), w), ft), (m, r))| advance(x, v, w, ft, (*m, *r)));
        } else {
            // A moving region: a few thousand scattered particles, cheaper in one pass than
            // split across threads.
            for (k, &i) in self.active_indices.iter().enumerate() {
                let i = i as usize;
                advance(
                    &mut p.position[i],
                    &mut p.velocity[i],
                    &mut p.spin[i],
                    (&self.force[k], &self.torque[k]),
                    (p.mass[i], p.radius[i]),
                );
            }
        }
        self.time += dt;
    }

    /// One whole step with no other bodies.
    pub fn step(&mut self) {
        self.prepare();
        self.compute_forces();
        self.integrate();
    }
}

/// The container's walls as the particles' contacts see them.
struct WallContacts<'a> {
    particles: &'a Particles,
    law: &'a ContactLaw,
    /// Inward normal and offset of each wall ([`Container::wall`]).
    planes: [(Vector3<f64>, f64); WALLS],
    /// Bit `w` set where wall `w` is visited.
    visited: u8,
    dt: f64,
}

impl<'a> WallContacts<'a> {
    fn new(particles: &'a Particles, law: &'a ContactLaw, container: &Container, dt: f64) -> Self {
        Self {
            particles,
            law,
            planes: std::array::from_fn(|w| container.wall(w)),
            visited: ALL_WALLS,
            dt,
        }
    }

    /// These walls with only those of `walls` (bit `w` for wall `w`) visited.
    fn visiting(self, walls: u8) -> Self {
        Self {
            visited: walls,
            ..self
        }
    }

    /// Adds the walls' loads on the particles `indices` to their `force` and `torque`
    /// (each particle's in wall order); `histories` and `touched` are theirs in
    /// `GranularSystem::active_walls` and `active_wall_touched`, kept up to date.
    fn add_loads(
        &self,
        indices: &[u32],
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
        histories: &mut [[ContactHistory; WALLS]],
        touched: &mut [u8],
    ) {
        let p = self.particles;
        let mut sink = WallSink {
            planes: &self.planes,
            force,
            torque,
            histories,
        };
        let mut batch = ContactBatch::<WallContact>::default();
        for (k, (&i, touched)) in indices.iter().zip(touched.iter_mut()).enumerate() {
            let i = i as usize;
            let r = p.radius[i];
            for (w, &(n, c)) in self.planes.iter().enumerate() {
                if self.visited & (1 << w) == 0 {
                    continue;
                }
                let overlap = r - (n.dot(&p.position[i]) - c);
                if overlap <= 0.0 {
                    if *touched & (1 << w) != 0 {
                        sink.histories[k][w] = ContactHistory::default();
                        *touched &= !(1 << w);
                    }
                    continue;
                }
                *touched |= 1 << w;
                let arm = r - 0.5 * overlap;
                let state = ContactState {
                    overlap,
                    normal: n,
                    radius: r,
                    rolling_radius: arm,
                    mass: p.mass[i],
                    relative_velocity: p.velocity[i] + p.spin[i].cross(&(-arm * n)),
                    relative_spin: p.spin[i],
                };
                let history = sink.histories[k][w];
                let tag = WallContact {
                    particle: k,
                    wall: w,
                    arm,
                };
                batch.push(tag, &state, &history, self.law, self.dt, &mut sink);
            }
        }
        batch.flush(self.law, self.dt, &mut sink);
    }
}

/// One particle's contact with one wall, as its batch knows it.
#[derive(Clone, Copy, Debug, Default)]
struct WallContact {
    /// The particle's place in the slices of [`WallSink`].
    particle: usize,
    wall: usize,
    /// Centre to contact point, m.
    arm: f64,
}

/// The loads and wall histories the walls' contacts go to.
struct WallSink<'a> {
    planes: &'a [(Vector3<f64>, f64); WALLS],
    force: &'a mut [Vector3<f64>],
    torque: &'a mut [Vector3<f64>],
    histories: &'a mut [[ContactHistory; WALLS]],
}

impl ContactSink<WallContact> for WallSink<'_> {
    fn take(&mut self, c: WallContact, out: &ContactForce, history: &ContactHistory) {
        let n = self.planes[c.wall].0;
        self.force[c.particle] += out.force;
        self.torque[c.particle] += (-c.arm * n).cross(&out.tangential) + out.rolling_moment;
        self.histories[c.particle][c.wall] = *history;
    }
}

/// Every wall of a [`Container`], as a bit set.
const ALL_WALLS: u8 = (1 << WALLS) - 1;

/// Which of `walls` differ from the default history, as the bits of
/// `GranularSystem::active_wall_touched`.
fn touched_walls(walls: &[ContactHistory; WALLS]) -> u8 {
    walls
        .iter()
        .enumerate()
        .filter(|(_, h)| **h != ContactHistory::default())
        .fold(0, |bits, (w, _)| bits | 1 << w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bed::{BedSpec, generate};

    /// A settled 0.4 x 0.25 m bed, 6 cm deep, of the default gravel.
    fn small_bed() -> (BedSpec, crate::bed::Bed) {
        let spec = BedSpec {
            length: 0.4,
            width: 0.25,
            depth: 0.06,
            ..BedSpec::default()
        };
        let bed = generate(&spec, &mut |_| {}).expect("bed");
        (spec, bed)
    }

    /// Every bit of every particle's position, velocity and spin.
    fn state_bits(p: &Particles) -> [Vec<u64>; 3] {
        let bits = |v: &[Vector3<f64>]| -> Vec<u64> {
            v.iter()
                .flat_map(|x| x.iter().map(|c| c.to_bits()))
                .collect()
        };
        [bits(&p.position), bits(&p.velocity), bits(&p.spin)]
    }

    /// With a moving region that jumps about, every rebuild lists exactly the pairs within
    /// reach that involve an active particle (brute force over the whole bed), the active set
    /// is exactly the particles inside the region, and every other particle stands still.
    #[test]
    fn a_moving_region_lists_exactly_the_pairs_it_needs() {
        let spec = BedSpec {
            length: 0.5,
            width: 0.3,
            depth: 0.06,
            ..BedSpec::default()
        };
        let bed = generate(&spec, &mut |_| {}).expect("bed");
        let mut sys = spec.system(bed.particles.clone());
        let n = sys.particles.len();
        for i in (0..n).step_by(5) {
            sys.particles.velocity[i] = Vector3::new(0.4, 0.2, 0.3);
        }
        let skin = spec.skin();
        let mut checked = 0;
        for k in 0..1500 {
            let x0 = 0.05 + 0.0002 * k as f64;
            let grow = if (k / 200) % 2 == 0 { 0.0 } else { 0.04 };
            sys.set_active_region(Some(Region {
                lo: Vector3::new(x0 - grow, -0.1, f64::NEG_INFINITY),
                hi: Vector3::new(x0 + 0.2, 0.1 + grow, 1.0),
            }));
            let before = sys.rebuilds();
            let frozen: Vec<(usize, Vector3<f64>)> = (0..n)
                .filter(|&i| !sys.active[i])
                .map(|i| (i, sys.particles.position[i]))
                .collect();
            sys.prepare();
            if sys.rebuilds() != before {
                let p = &sys.particles;
                let region = sys.region.expect("region");
                let mut brute = Vec::new();
                for i in 0..n {
                    assert_eq!(
                        sys.active[i],
                        region.contains(&p.position[i]),
                        "particle {i}"
                    );
                    for j in i + 1..n {
                        let reach = p.radius[i] + p.radius[j] + skin;
                        if (sys.active[i] || sys.active[j])
                            && (p.position[i] - p.position[j]).norm() < reach
                        {
                            brute.push([i as u32, j as u32]);
                        }
                    }
                }
                assert_eq!(sys.list.pairs, brute, "step {k}");
                checked += 1;
            }
            sys.compute_forces();
            sys.integrate();
            for (i, x) in frozen {
                if !sys.active[i] {
                    assert_eq!(sys.particles.position[i], x, "frozen particle {i} moved");
                }
            }
        }
        assert!(checked > 10, "{checked} rebuilds checked");
    }

    /// Skipping the walls out of reach changes nothing: a bed whose particles are flung at
    /// the walls, stepped as the system steps it and with every wall visited at every step,
    /// ends the same to the bit, while walls did drop out of reach and came back.
    #[test]
    fn leaving_out_the_walls_out_of_reach_changes_no_bit() {
        let (spec, bed) = small_bed();
        let run = |every_wall: bool| {
            let mut sys = spec.system(bed.particles.clone());
            let n = sys.particles.len();
            for i in (0..n).step_by(4) {
                let s = if i % 3 == 0 { 1.0 } else { -1.0 };
                sys.particles.velocity[i] = Vector3::new(0.5 * s, -0.4 * s, 0.3);
            }
            let (mut skipped, mut came_back) = (0, 0);
            let mut last = ALL_WALLS;
            for k in 0..1500 {
                let x0 = 0.02 + 0.0002 * k as f64;
                sys.set_active_region(Some(Region {
                    lo: Vector3::new(x0, -0.08, f64::NEG_INFINITY),
                    hi: Vector3::new(x0 + 0.15, 0.12, 1.0),
                }));
                sys.prepare();
                if every_wall {
                    sys.walls_in_reach.0 = ALL_WALLS;
                }
                let reach = sys.walls_to_visit();
                skipped += usize::from(reach != ALL_WALLS);
                came_back += usize::from(reach & !last != 0);
                last = reach;
                sys.compute_forces();
                sys.integrate();
            }
            (state_bits(&sys.particles), skipped, came_back)
        };
        let skipping = run(false);
        let every = run(true);
        assert!(
            skipping.1 > 100,
            "walls skipped in only {} steps",
            skipping.1
        );
        assert!(skipping.2 > 0, "no wall came back into reach");
        assert!(
            skipping.0 == every.0,
            "positions, velocities or spins differ"
        );
    }

    /// The one-thread path (each pair's load added as it goes) and the several-thread path
    /// (loads stored per pair, summed per particle) give the same bed to the bit: a moving
    /// region that jumps about, particles flung at the floor and the walls, contacts made and
    /// broken, histories carried across rebuilds.
    #[test]
    fn one_thread_and_two_give_the_same_bed_to_the_bit() {
        let (spec, bed) = small_bed();
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            pool.install(|| {
                let mut sys = spec.system(bed.particles.clone());
                let n = sys.particles.len();
                for i in (0..n).step_by(3) {
                    let s = if i % 2 == 0 { 1.0 } else { -1.0 };
                    sys.particles.velocity[i] = Vector3::new(0.6 * s, 0.5 * s, -0.4);
                    sys.particles.spin[i] = Vector3::new(3.0, -2.0 * s, 1.0);
                }
                let mut wall_contacts = 0;
                for k in 0..1200 {
                    let x0 = 0.03 + 0.0002 * k as f64;
                    let grow = if (k / 150) % 2 == 0 { 0.0 } else { 0.05 };
                    sys.set_active_region(Some(Region {
                        lo: Vector3::new(x0 - grow, -0.2, f64::NEG_INFINITY),
                        hi: Vector3::new(x0 + 0.25, 0.2, 1.0),
                    }));
                    sys.step();
                    wall_contacts += sys
                        .active_wall_touched
                        .iter()
                        .filter(|&&bits| bits & !1 != 0)
                        .count();
                }
                (state_bits(&sys.particles), wall_contacts)
            })
        };
        let one = run(1);
        let two = run(2);
        assert!(one.1 > 100, "only {} side or end wall contacts", one.1);
        assert!(one.0 == two.0, "positions, velocities or spins differ");
    }
}
