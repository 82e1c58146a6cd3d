//! One granular bed in motion: the particles, their neighbour list, the container walls,
//! and the explicit step (contact forces, then semi-implicit Euler).
//!
//! Only *active* particles move. A caller that needs a small moving region (the replay keeps
//! the particles around the robot) sets [`GranularSystem::set_active_region`]; the others
//! stay frozen where they settled, still pushing on active neighbours. Pairs of two frozen
//! particles are not computed; away from the moving region they are not even listed, and
//! lose their history (a bed loaded from the cache carries none, so nothing is lost there).
//!
//! The step is split in stages so that a caller can add forces of its own between them:
//! [`GranularSystem::prepare`] (lists), [`GranularSystem::compute_forces`] (particles and
//! walls), [`GranularSystem::add_load`] (anything else), [`GranularSystem::integrate`].

use nalgebra::Vector3;
use rayon::prelude::*;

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

#[derive(Clone, Copy, Debug, Default)]
struct PairLoad {
    force_on_first: Vector3<f64>,
    torque_on_first: Vector3<f64>,
    torque_on_second: Vector3<f64>,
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
    list: NeighbourList,
    wall_history: Vec<[ContactHistory; WALLS]>,
    active: Vec<bool>,
    region: Option<Region>,
    region_at_build: Option<Region>,
    active_pairs: Vec<u32>,
    /// History of each active pair while the list stands (written back at a rebuild).
    slot_history: Vec<ContactHistory>,
    pair_load: Vec<PairLoad>,
    incidence_start: Vec<u32>,
    incidence: Vec<u32>,
    force: Vec<Vector3<f64>>,
    torque: Vec<Vector3<f64>>,
    rebuilds: u64,
    /// Index range holding every active particle (the loops over particles cover it only).
    span: std::ops::Range<usize>,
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
            active_pairs: Vec::new(),
            slot_history: Vec::new(),
            pair_load: Vec::new(),
            incidence_start: vec![0; n + 1],
            incidence: Vec::new(),
            force: vec![Vector3::zeros(); n],
            torque: vec![Vector3::zeros(); n],
            rebuilds: 0,
            span: 0..n,
            active_indices: (0..n as u32).collect(),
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
            (None, None) => false,
            (Some(a), Some(b)) => (a.lo - b.lo).amax() > half || (a.hi - b.hi).amax() > half,
            _ => true,
        }
    }

    /// Rebuilds the neighbour list and the active set when particles or the active region
    /// have moved by half the skin.
    ///
    /// Long on purpose: the active-set and pair-list upkeep of one step share their buffers in the hot path.
    pub fn prepare(&mut self) {
        let span = self.span.clone();
        if !self.list.needs_rebuild_from(
            span.start,
            &self.particles.position[span.clone()],
            &self.active[span],
        ) && !self.region_moved()
        {
            return;
        }
        self.rebuilds += 1;
        self.region_at_build = self.region;
        let p = &mut self.particles;
        for i in 0..p.len() {
            let active = self.region.is_none_or(|r| r.contains(&p.position[i]));
            if self.active[i] && !active {
                // A particle the robot has left behind stops where it is.
                p.velocity[i] = Vector3::zeros();
                p.spin[i] = Vector3::zeros();
            }
            self.active[i] = active;
        }
        self.active_indices = (0..p.len() as u32)
            .filter(|&i| self.active[i as usize])
            .collect();
        let first = self.active.iter().position(|&a| a).unwrap_or(0);
        let last = self
            .active
            .iter()
            .rposition(|&a| a)
            .map_or(first, |i| i + 1);
        self.span = first..last;
        for (slot, &k) in self.active_pairs.iter().enumerate() {
            self.list.history[k as usize] = self.slot_history[slot];
        }
        // Pairs are needed among the moving particles and their frozen neighbours only: with
        // the particles sorted along x (beds are) that is the span widened by two cells of x
        // on each side.
        let build = match self.region {
            None => 0..p.len(),
            Some(_) => {
                let reach = 2.0 * (2.0 * p.max_radius() + self.list.skin);
                let (x_lo, x_hi) = self
                    .span
                    .clone()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), i| {
                        (a.min(p.position[i].x), b.max(p.position[i].x))
                    });
                let mut start = self.span.start;
                while start > 0 && p.position[start - 1].x > x_lo - reach {
                    start -= 1;
                }
                let mut end = self.span.end;
                while end < p.len() && p.position[end].x < x_hi + reach {
                    end += 1;
                }
                start..end
            }
        };
        self.list.rebuild_range(&p.position, &p.radius, build);
        let active = &self.active;
        self.active_pairs = (0..self.list.pairs.len() as u32)
            .filter(|&k| {
                let [i, j] = self.list.pairs[k as usize];
                active[i as usize] || active[j as usize]
            })
            .collect();
        self.pair_load = vec![PairLoad::default(); self.active_pairs.len()];
        self.slot_history = self
            .active_pairs
            .iter()
            .map(|&k| self.list.history[k as usize])
            .collect();
        // Incidence of active pairs per particle: entry = slot << 1 | (1 if second).
        let n = p.len();
        let mut count = vec![0u32; n + 1];
        for &k in &self.active_pairs {
            let [i, j] = self.list.pairs[k as usize];
            count[i as usize + 1] += 1;
            count[j as usize + 1] += 1;
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        self.incidence = vec![0; count[n] as usize];
        for (slot, &k) in self.active_pairs.iter().enumerate() {
            let [i, j] = self.list.pairs[k as usize];
            self.incidence[fill[i as usize] as usize] = (slot as u32) << 1;
            fill[i as usize] += 1;
            self.incidence[fill[j as usize] as usize] = ((slot as u32) << 1) | 1;
            fill[j as usize] += 1;
        }
        self.incidence_start = count;
    }

    /// Particle-particle and particle-wall forces of the current state; overwrites the
    /// accumulated loads.
    ///
    /// Long on purpose: the pair and wall force loops of one step, with their ordered reductions, in the hot path.
    pub fn compute_forces(&mut self) {
        let dt = self.dt;
        let p = &self.particles;
        let active = &self.active;
        let pairs = &self.list.pairs;
        let law = &self.particle_law;
        self.active_pairs
            .par_iter()
            .zip(self.slot_history.par_iter_mut())
            .zip(self.pair_load.par_iter_mut())
            .with_min_len(512)
            .for_each(|((&k, history), load)| {
                let [i, j] = pairs[k as usize];
                *load = pair_load(p, active, law, i as usize, j as usize, history, dt);
            });
        let loads = &self.pair_load;
        let incidence = &self.incidence;
        let start = &self.incidence_start;
        let container = &self.container;
        let wall_law = &self.wall_law;
        let span = self.span.clone();
        let offset = span.start;
        self.force[span.clone()]
            .par_iter_mut()
            .zip(self.torque[span.clone()].par_iter_mut())
            .zip(self.wall_history[span].par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .for_each(|(k, ((f, t), walls))| {
                let i = k + offset;
                *f = Vector3::zeros();
                *t = Vector3::zeros();
                if !active[i] {
                    return;
                }
                for &e in &incidence[start[i] as usize..start[i + 1] as usize] {
                    let load = &loads[(e >> 1) as usize];
                    if e & 1 == 0 {
                        *f += load.force_on_first;
                        *t += load.torque_on_first;
                    } else {
                        *f -= load.force_on_first;
                        *t += load.torque_on_second;
                    }
                }
                for (k, history) in walls.iter_mut().enumerate() {
                    let (n, c) = container.wall(k);
                    let r = p.radius[i];
                    let overlap = r - (n.dot(&p.position[i]) - c);
                    if overlap <= 0.0 {
                        if *history != ContactHistory::default() {
                            *history = ContactHistory::default();
                        }
                        continue;
                    }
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
                    let out = wall_law.force(&state, history, dt);
                    *f += out.force;
                    *t += (-arm * n).cross(&out.tangential) + out.rolling_moment;
                }
            });
    }

    /// Adds a force and torque on particle `i` (a moving body's contact), N and N m.
    pub fn add_load(&mut self, i: usize, force: Vector3<f64>, torque: Vector3<f64>) {
        self.force[i] += force;
        self.torque[i] += torque;
    }

    /// Advances the active particles by one step (semi-implicit Euler).
    pub fn integrate(&mut self) {
        let dt = self.dt;
        let g = self.gravity;
        let p = &mut self.particles;
        let active = &self.active[self.span.clone()];
        let s = self.span.clone();
        p.position[s.clone()]
            .par_iter_mut()
            .zip(p.velocity[s.clone()].par_iter_mut())
            .zip(p.spin[s.clone()].par_iter_mut())
            .zip(
                self.force[s.clone()]
                    .par_iter()
                    .zip(self.torque[s.clone()].par_iter()),
            )
            .zip(p.mass[s.clone()].par_iter().zip(p.radius[s].par_iter()))
            .enumerate()
            .with_min_len(512)
            .for_each(|(k, ((((x, v), w), (f, t)), (m, r)))| {
                if !active[k] {
                    return;
                }
                *v += dt * (f / *m + g);
                *w += dt * t / (0.4 * m * r * r);
                *x += dt * *v;
            });
        self.time += dt;
    }

    /// One whole step with no other bodies.
    pub fn step(&mut self) {
        self.prepare();
        self.compute_forces();
        self.integrate();
    }
}

/// The load of pair `(i, j)`.
fn pair_load(
    p: &Particles,
    active: &[bool],
    law: &ContactLaw,
    i: usize,
    j: usize,
    history: &mut ContactHistory,
    dt: f64,
) -> PairLoad {
    let d = p.position[i] - p.position[j];
    let dist = d.norm();
    let overlap = p.radius[i] + p.radius[j] - dist;
    if overlap <= 0.0 || dist == 0.0 {
        if *history != ContactHistory::default() {
            *history = ContactHistory::default();
        }
        return PairLoad::default();
    }
    let n = d / dist;
    let arm_i = p.radius[i] - 0.5 * overlap;
    let arm_j = p.radius[j] - 0.5 * overlap;
    // A frozen partner is an immovable obstacle: the effective mass is the moving one's.
    let mass = match (active[i], active[j]) {
        (true, true) => p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]),
        (true, false) => p.mass[i],
        _ => p.mass[j],
    };
    let state = ContactState {
        overlap,
        normal: n,
        radius: p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]),
        rolling_radius: 0.5 * (arm_i + arm_j),
        mass,
        relative_velocity: p.velocity[i] + p.spin[i].cross(&(-arm_i * n))
            - p.velocity[j]
            - p.spin[j].cross(&(arm_j * n)),
        relative_spin: p.spin[i] - p.spin[j],
    };
    let ContactForce {
        force,
        tangential,
        rolling_moment,
    } = law.force(&state, history, dt);
    PairLoad {
        force_on_first: force,
        torque_on_first: (-arm_i * n).cross(&tangential) + rolling_moment,
        torque_on_second: (arm_j * n).cross(&(-tangential)) - rolling_moment,
    }
}
