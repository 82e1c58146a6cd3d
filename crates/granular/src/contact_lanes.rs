//! The DEM's contacts four at a time: [`ContactLaw::force`], operation for operation, on
//! arrays of four lanes, for the particle pairs of [`crate::system`] (with their geometry)
//! and for any other contact given as a [`ContactState`] (the container's walls).
//!
//! Why: a contact costs about ten square roots and ten divisions in dependent chains, and
//! one pair at a time the step waits on them (most of a replay's time, `BENCHMARKS.md`).
//! Four independent contacts side by side fill the divider's pipeline and let the compiler use
//! packed instructions. Every lane computes exactly the scalar operations in the scalar
//! order (IEEE arithmetic is the same packed or not; Rust never fuses a multiply and an
//! add), so a lane's force and history are the scalar law's to the bit. Branches become
//! selections between both outcomes, each computed as the scalar code computes it.

use crate::contact_law::{ContactForce, ContactHistory, ContactLaw, ContactState};
use crate::particles::Particles;
use nalgebra::Vector3;

/// Contacts computed side by side.
const LANES: usize = 4;
type Lanes = [f64; LANES];
type Mask = [bool; LANES];

/// A 3-vector per lane.
#[derive(Clone, Copy, Debug, Default)]
struct V3 {
    x: Lanes,
    y: Lanes,
    z: Lanes,
}

/// A value per lane.
#[inline(always)]
fn each(f: impl Fn(usize) -> f64) -> Lanes {
    std::array::from_fn(f)
}

/// A flag per lane.
#[inline(always)]
fn each_mask(f: impl Fn(usize) -> bool) -> Mask {
    std::array::from_fn(f)
}

/// `yes` where the mask is set, `no` elsewhere.
#[inline(always)]
fn select(mask: &Mask, yes: &Lanes, no: &Lanes) -> Lanes {
    each(|k| if mask[k] { yes[k] } else { no[k] })
}

impl V3 {
    #[inline(always)]
    fn map(&self, f: impl Fn(f64, usize) -> f64) -> V3 {
        V3 {
            x: each(|k| f(self.x[k], k)),
            y: each(|k| f(self.y[k], k)),
            z: each(|k| f(self.z[k], k)),
        }
    }

    #[inline(always)]
    fn zip(&self, o: &V3, f: impl Fn(f64, f64, usize) -> f64) -> V3 {
        V3 {
            x: each(|k| f(self.x[k], o.x[k], k)),
            y: each(|k| f(self.y[k], o.y[k], k)),
            z: each(|k| f(self.z[k], o.z[k], k)),
        }
    }

    /// nalgebra's `dot` of two 3-vectors: `(a0 b0 + a1 b1) + a2 b2`.
    #[inline(always)]
    fn dot(&self, o: &V3) -> Lanes {
        each(|k| self.x[k] * o.x[k] + self.y[k] * o.y[k] + self.z[k] * o.z[k])
    }

    /// nalgebra's `norm`: the root of `dot(v, v)` (its `0 + ` changes no bit of a sum of
    /// squares).
    #[inline(always)]
    fn norm(&self) -> Lanes {
        let s = self.dot(self);
        each(|k| s[k].sqrt())
    }

    /// nalgebra's `cross`.
    #[inline(always)]
    fn cross(&self, b: &V3) -> V3 {
        V3 {
            x: each(|k| self.y[k] * b.z[k] - self.z[k] * b.y[k]),
            y: each(|k| self.z[k] * b.x[k] - self.x[k] * b.z[k]),
            z: each(|k| self.x[k] * b.y[k] - self.y[k] * b.x[k]),
        }
    }

    /// `s * self`, lane by lane.
    #[inline(always)]
    fn scaled(&self, s: &Lanes) -> V3 {
        self.map(|v, k| s[k] * v)
    }

    #[inline(always)]
    fn select(mask: &Mask, yes: &V3, no: &V3) -> V3 {
        V3 {
            x: select(mask, &yes.x, &no.x),
            y: select(mask, &yes.y, &no.y),
            z: select(mask, &yes.z, &no.z),
        }
    }

    #[inline(always)]
    fn lane(&self, k: usize) -> Vector3<f64> {
        Vector3::new(self.x[k], self.y[k], self.z[k])
    }

    #[inline(always)]
    fn copy_lane(&mut self, from: usize, to: usize) {
        let v = self.lane(from);
        self.set_lane(to, &v);
    }

    #[inline(always)]
    fn set_lane(&mut self, k: usize, v: &Vector3<f64>) {
        self.x[k] = v.x;
        self.y[k] = v.y;
        self.z[k] = v.z;
    }
}

/// `crate::contact_law`'s `rotate_into_plane`, lane by lane.
#[inline(always)]
fn rotate_into_plane(v: &V3, n: &V3) -> V3 {
    let norm = v.norm();
    let along = v.dot(n);
    let projected = v.zip(n, |a, b, k| a - along[k] * b);
    let p = projected.norm();
    let ratio = each(|k| norm[k] / p[k]);
    let turned = projected.map(|a, k| a * ratio[k]);
    let kept = each_mask(|k| p[k] > 1e-12 * norm[k]);
    let zero = V3::default();
    let result = V3::select(&kept, &turned, &zero);
    let unmoved = each_mask(|k| norm[k] == 0.0);
    V3::select(&unmoved, v, &result)
}

/// [`ContactState`](crate::contact_law::ContactState) of four contacts.
#[derive(Clone, Copy, Debug, Default)]
struct StateLanes {
    overlap: Lanes,
    normal: V3,
    radius: Lanes,
    rolling_radius: Lanes,
    mass: Lanes,
    relative_velocity: V3,
    relative_spin: V3,
}

/// [`ContactHistory`] of four contacts.
#[derive(Clone, Copy, Debug, Default)]
struct HistoryLanes {
    shear: V3,
    rolling: V3,
    twisting: Lanes,
    sliding: Mask,
}

impl HistoryLanes {
    fn lane(&self, k: usize) -> ContactHistory {
        ContactHistory {
            shear: self.shear.lane(k),
            rolling: self.rolling.lane(k),
            twisting: self.twisting[k],
            sliding: self.sliding[k],
        }
    }

    fn set_lane(&mut self, k: usize, h: &ContactHistory) {
        self.shear.set_lane(k, &h.shear);
        self.rolling.set_lane(k, &h.rolling);
        self.twisting[k] = h.twisting;
        self.sliding[k] = h.sliding;
    }
}

/// [`ContactForce`](crate::contact_law::ContactForce) of four contacts.
struct ForceLanes {
    force: V3,
    tangential: V3,
    rolling_moment: V3,
}

/// [`ContactLaw::force`] lane by lane, in its operations and order.
#[inline(always)]
fn law_lanes(law: &ContactLaw, c: &StateLanes, h: &mut HistoryLanes, dt: f64) -> ForceLanes {
    let (overlap, n, radius, rolling_radius, mass) =
        (&c.overlap, &c.normal, &c.radius, &c.rolling_radius, &c.mass);
    let (relative_velocity, relative_spin) = (&c.relative_velocity, &c.relative_spin);
    let youngs = law.moduli.youngs;
    let shear_modulus = law.moduli.shear;
    let s = &law.surface;
    let sqrt_rd = each(|k| (radius[k] * overlap[k]).sqrt());
    let stiffness_n = each(|k| 2.0 * youngs * sqrt_rd[k]);
    let elastic = each(|k| 4.0 / 3.0 * youngs * sqrt_rd[k] * overlap[k]);
    let v_n = relative_velocity.dot(n);
    let gamma_n = each(|k| law.damping * (stiffness_n[k] * mass[k]).sqrt());
    let normal_force = each(|k| (elastic[k] - gamma_n[k] * v_n[k]).max(0.0));

    let v_t = relative_velocity.zip(n, |v, nn, k| v - v_n[k] * nn);
    let turned = rotate_into_plane(&h.shear, n);
    let shear = turned.zip(&v_t, |a, b, _| a + b * dt);
    let stiffness_t = each(|k| 8.0 * shear_modulus * sqrt_rd[k]);
    let gamma_t = each(|k| law.damping * (stiffness_t[k] * mass[k]).sqrt());
    let trial = shear.zip(&v_t, |sh, vt, k| -stiffness_t[k] * sh - gamma_t[k] * vt);
    let trial_norm = trial.norm();
    let limit = each(|k| {
        let friction = if h.sliding[k] {
            s.dynamic_friction
        } else {
            s.static_friction
        };
        friction * normal_force[k]
    });
    let slips = each_mask(|k| trial_norm[k] > limit[k] && trial_norm[k] > 0.0);
    let factor = each(|k| s.dynamic_friction * normal_force[k] / trial_norm[k]);
    let capped = trial.map(|t, k| t * factor[k]);
    let capped_shear = capped.map(|c, k| -c / stiffness_t[k]);
    let stiff = each_mask(|k| stiffness_t[k] > 0.0);
    let slip_shear = V3::select(&stiff, &capped_shear, &V3::default());
    let shear = V3::select(&slips, &slip_shear, &shear);
    let tangential = V3::select(&slips, &capped, &trial);

    let spin_n = relative_spin.dot(n);
    let spin = relative_spin.zip(n, |w, nn, k| w - spin_n[k] * nn);
    let stiffness_r = each(|k| stiffness_t[k] * radius[k] * radius[k]);
    let turned = rotate_into_plane(&h.rolling, n);
    let rolling = turned.zip(&spin, |a, w, k| a - stiffness_r[k] * w * dt);
    let rolling_limit = each(|k| s.rolling_resistance * rolling_radius[k] * normal_force[k]);
    let rolling_norm = rolling.norm();
    let over = each_mask(|k| rolling_norm[k] > rolling_limit[k] && rolling_norm[k] > 0.0);
    let shrink = each(|k| rolling_limit[k] / rolling_norm[k]);
    let shrunk = rolling.map(|r, k| r * shrink[k]);
    let rolling = V3::select(&over, &shrunk, &rolling);
    // `powi(3)` of the scalar law is `patch * (patch * patch)`; products commute exactly.
    let stiffness_w = each(|k| 16.0 / 3.0 * shear_modulus * (sqrt_rd[k] * sqrt_rd[k] * sqrt_rd[k]));
    let twist_limit = each(|k| {
        3.0 * std::f64::consts::PI / 16.0 * s.static_friction * sqrt_rd[k] * normal_force[k]
    });
    // `f64::clamp` of the scalar law: the lower bound first, then the upper.
    let twisting = each(|k| {
        let mut x = h.twisting[k] - stiffness_w[k] * spin_n[k] * dt;
        if x < -twist_limit[k] {
            x = -twist_limit[k];
        }
        if x > twist_limit[k] {
            x = twist_limit[k];
        }
        x
    });
    let force = n.zip(&tangential, |nn, t, k| normal_force[k] * nn + t);
    let rolling_moment = rolling.zip(n, |r, nn, k| r + twisting[k] * nn);
    *h = HistoryLanes {
        shear,
        rolling,
        twisting,
        sliding: slips,
    };
    ForceLanes {
        force,
        tangential,
        rolling_moment,
    }
}

/// Where a [`ContactBatch`] delivers its results.
pub(crate) trait ContactSink<T> {
    /// Takes the force of the contact tagged `tag` and its new history.
    fn take(&mut self, tag: T, force: &ContactForce, history: &ContactHistory);
}

/// Contacts of particles with other bodies (the walls), four at a time: each
/// contact's [`ContactState`] and history in, [`ContactLaw::force`]'s result out, to the bit.
/// `T` tags a contact for its sink.
#[derive(Debug, Default)]
pub(crate) struct ContactBatch<T> {
    tags: [T; LANES],
    len: usize,
    state: StateLanes,
    history: HistoryLanes,
}

impl<T: Copy + Default> ContactBatch<T> {
    /// Queues a contact; once four are queued they are computed and handed to `sink`, in
    /// the order they were queued.
    pub(crate) fn push(
        &mut self,
        tag: T,
        state: &ContactState,
        history: &ContactHistory,
        law: &ContactLaw,
        dt: f64,
        sink: &mut impl ContactSink<T>,
    ) {
        let lane = self.len;
        self.tags[lane] = tag;
        let c = &mut self.state;
        c.overlap[lane] = state.overlap;
        c.normal.set_lane(lane, &state.normal);
        c.radius[lane] = state.radius;
        c.rolling_radius[lane] = state.rolling_radius;
        c.mass[lane] = state.mass;
        c.relative_velocity.set_lane(lane, &state.relative_velocity);
        c.relative_spin.set_lane(lane, &state.relative_spin);
        self.history.set_lane(lane, history);
        self.len += 1;
        if self.len == LANES {
            self.flush(law, dt, sink);
        }
    }

    /// Computes and hands on the queued contacts (the idle lanes repeat the first one and
    /// are dropped).
    pub(crate) fn flush(&mut self, law: &ContactLaw, dt: f64, sink: &mut impl ContactSink<T>) {
        if self.len == 0 {
            return;
        }
        for lane in self.len..LANES {
            self.state.copy_lane(0, lane);
            self.history.copy_lane(0, lane);
        }
        let out = self.compute(law, dt);
        for lane in 0..self.len {
            let force = ContactForce {
                force: out.force.lane(lane),
                tangential: out.tangential.lane(lane),
                rolling_moment: out.rolling_moment.lane(lane),
            };
            sink.take(self.tags[lane], &force, &self.history.lane(lane));
        }
        self.len = 0;
    }

    #[inline(never)]
    fn compute(&mut self, law: &ContactLaw, dt: f64) -> ForceLanes {
        law_lanes(law, &self.state, &mut self.history, dt)
    }
}

impl StateLanes {
    fn copy_lane(&mut self, from: usize, to: usize) {
        for v in [
            &mut self.normal,
            &mut self.relative_velocity,
            &mut self.relative_spin,
        ] {
            v.copy_lane(from, to);
        }
        for l in [
            &mut self.overlap,
            &mut self.radius,
            &mut self.rolling_radius,
            &mut self.mass,
        ] {
            l[to] = l[from];
        }
    }
}

impl HistoryLanes {
    fn copy_lane(&mut self, from: usize, to: usize) {
        self.shear.copy_lane(from, to);
        self.rolling.copy_lane(from, to);
        self.twisting[to] = self.twisting[from];
        self.sliding[to] = self.sliding[from];
    }
}

/// What one pair gives its two particles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct PairLoad {
    pub(crate) force_on_first: Vector3<f64>,
    pub(crate) torque_on_first: Vector3<f64>,
    pub(crate) torque_on_second: Vector3<f64>,
}

/// Up to four pairs waiting to be computed together, gathered from the particles.
#[derive(Debug, Default)]
struct PairBatch {
    /// The pairs' places in the list.
    slots: [usize; LANES],
    len: usize,
    /// Centre of the first particle minus that of the second.
    d: V3,
    r_i: Lanes,
    r_j: Lanes,
    /// Effective mass (the moving particle's against a frozen one).
    mass: Lanes,
    v_i: V3,
    v_j: V3,
    w_i: V3,
    w_j: V3,
    history: HistoryLanes,
}

/// Computes the loads of the pairs `pairs[k]` whose particles touch, and keeps every pair's
/// history and `may_have_history` flag up to date (a pair apart forgets its history).
/// `sink(k, load)` receives each touching pair's load, in ascending `k`; pairs apart are
/// not passed (they have no load at all).
///
/// The pair rule: `d` = centre i - centre j, apart unless `|d| < r_i + r_j`; normal `d /
/// |d|`; effective radius `r_i r_j / (r_i + r_j)`; each lever the radius less half the
/// overlap, the rolling radius their mean; a frozen partner is an immovable obstacle, so
/// the effective mass is the moving particle's own.
#[allow(clippy::too_many_arguments)]
pub(crate) fn pair_loads(
    p: &Particles,
    active: &[bool],
    law: &ContactLaw,
    pairs: &[[u32; 2]],
    history: &mut [ContactHistory],
    may_have_history: &mut [bool],
    dt: f64,
    mut sink: impl FnMut(usize, &PairLoad),
) {
    let mut batch = PairBatch::default();
    for (k, &[i, j]) in pairs.iter().enumerate() {
        let (i, j) = (i as usize, j as usize);
        let d = p.position[i] - p.position[j];
        let reach = p.radius[i] + p.radius[j];
        // Most listed pairs are within the skin but apart: no square root for them. The
        // test is conservative, so the pairs it passes on meet the exact one in the batch.
        if d.norm_squared() > reach * reach * SURELY_APART {
            forget(&mut history[k], &mut may_have_history[k]);
            continue;
        }
        let lane = batch.len;
        batch.slots[lane] = k;
        batch.d.set_lane(lane, &d);
        batch.r_i[lane] = p.radius[i];
        batch.r_j[lane] = p.radius[j];
        batch.mass[lane] = match (active[i], active[j]) {
            (true, true) => p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]),
            (true, false) => p.mass[i],
            _ => p.mass[j],
        };
        batch.v_i.set_lane(lane, &p.velocity[i]);
        batch.v_j.set_lane(lane, &p.velocity[j]);
        batch.w_i.set_lane(lane, &p.spin[i]);
        batch.w_j.set_lane(lane, &p.spin[j]);
        batch.history.set_lane(lane, &history[k]);
        batch.len += 1;
        if batch.len == LANES {
            batch.run(law, history, may_have_history, dt, &mut sink);
        }
    }
    if batch.len > 0 {
        // The idle lanes repeat the first pair; their results are dropped.
        for lane in batch.len..LANES {
            batch.copy_lane(0, lane);
        }
        batch.run(law, history, may_have_history, dt, &mut sink);
    }
}

/// Squared centre distances beyond `(r_i + r_j)^2` by more than this factor are surely
/// apart: the rounding of the square and of the root is a few 1e-16.
const SURELY_APART: f64 = 1.0 + 1e-12;

/// A pair apart: its history is the default (written only if it may not be).
fn forget(history: &mut ContactHistory, may_have_history: &mut bool) {
    if *may_have_history {
        *history = ContactHistory::default();
        *may_have_history = false;
    }
}

impl PairBatch {
    fn copy_lane(&mut self, from: usize, to: usize) {
        for v in [
            &mut self.d,
            &mut self.v_i,
            &mut self.v_j,
            &mut self.w_i,
            &mut self.w_j,
        ] {
            v.copy_lane(from, to);
        }
        for l in [&mut self.r_i, &mut self.r_j, &mut self.mass] {
            l[to] = l[from];
        }
        self.history.copy_lane(from, to);
    }

    /// Computes the batch, writes back the histories of its real lanes and passes the loads
    /// of those that touch to `sink`, in order; leaves the batch empty.
    fn run(
        &mut self,
        law: &ContactLaw,
        history: &mut [ContactHistory],
        may_have_history: &mut [bool],
        dt: f64,
        sink: &mut impl FnMut(usize, &PairLoad),
    ) {
        let out = self.compute(law, dt);
        for lane in 0..self.len {
            let k = self.slots[lane];
            if !out.touching[lane] {
                forget(&mut history[k], &mut may_have_history[k]);
                continue;
            }
            may_have_history[k] = true;
            history[k] = out.history.lane(lane);
            sink(
                k,
                &PairLoad {
                    force_on_first: out.force.lane(lane),
                    torque_on_first: out.torque_on_first.lane(lane),
                    torque_on_second: out.torque_on_second.lane(lane),
                },
            );
        }
        self.len = 0;
    }

    /// The pair rule ([`pair_loads`]) and [`ContactLaw::force`], lane by lane.
    #[inline(never)]
    fn compute(&self, law: &ContactLaw, dt: f64) -> PairOut {
        let d = &self.d;
        let reach = each(|k| self.r_i[k] + self.r_j[k]);
        let dist = d.norm();
        let overlap = each(|k| reach[k] - dist[k]);
        let touching = each_mask(|k| !(overlap[k] <= 0.0 || dist[k] == 0.0));
        let n = d.map(|v, k| v / dist[k]);
        let arm_i = each(|k| self.r_i[k] - 0.5 * overlap[k]);
        let arm_j = each(|k| self.r_j[k] - 0.5 * overlap[k]);
        let minus_arm_i = each(|k| -arm_i[k]);
        let lever_i = n.scaled(&minus_arm_i);
        let lever_j = n.scaled(&arm_j);
        let spin_i_at = self.w_i.cross(&lever_i);
        let spin_j_at = self.w_j.cross(&lever_j);
        let state = StateLanes {
            overlap,
            normal: n,
            radius: each(|k| self.r_i[k] * self.r_j[k] / (self.r_i[k] + self.r_j[k])),
            rolling_radius: each(|k| 0.5 * (arm_i[k] + arm_j[k])),
            mass: self.mass,
            relative_velocity: V3 {
                x: each(|k| self.v_i.x[k] + spin_i_at.x[k] - self.v_j.x[k] - spin_j_at.x[k]),
                y: each(|k| self.v_i.y[k] + spin_i_at.y[k] - self.v_j.y[k] - spin_j_at.y[k]),
                z: each(|k| self.v_i.z[k] + spin_i_at.z[k] - self.v_j.z[k] - spin_j_at.z[k]),
            },
            relative_spin: self.w_i.zip(&self.w_j, |a, b, _| a - b),
        };
        let mut history = self.history;
        let out = law_lanes(law, &state, &mut history, dt);
        let minus_tangential = out.tangential.map(|t, _| -t);
        PairOut {
            touching,
            torque_on_first: lever_i
                .cross(&out.tangential)
                .zip(&out.rolling_moment, |a, b, _| a + b),
            torque_on_second: lever_j
                .cross(&minus_tangential)
                .zip(&out.rolling_moment, |a, b, _| a - b),
            force: out.force,
            history,
        }
    }
}

/// A pair batch's results, lane by lane (meaningless where `touching` is false).
struct PairOut {
    touching: Mask,
    force: V3,
    torque_on_first: V3,
    torque_on_second: V3,
    history: HistoryLanes,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Material, SurfacePair};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn law() -> ContactLaw {
        let gravel = Material::GRAVEL.softened(1000.0);
        ContactLaw::new(&gravel, &gravel, SurfacePair::GRAVEL_GRAVEL)
    }

    fn unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if v.norm() > 0.1 {
                return v.normalize();
            }
        }
    }

    /// A velocity of `scale` about, now and then exactly zero.
    fn vector(rng: &mut ChaCha8Rng, scale: f64) -> Vector3<f64> {
        if rng.random_bool(0.1) {
            Vector3::zeros()
        } else {
            unit(rng) * rng.random_range(0.0..scale)
        }
    }

    fn bits(v: &Vector3<f64>) -> [u64; 3] {
        [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
    }

    fn same_history(a: &ContactHistory, b: &ContactHistory) -> bool {
        bits(&a.shear) == bits(&b.shear)
            && bits(&a.rolling) == bits(&b.rolling)
            && a.twisting.to_bits() == b.twisting.to_bits()
            && a.sliding == b.sliding
    }

    struct Collect(Vec<(usize, ContactForce, ContactHistory)>);

    impl ContactSink<usize> for Collect {
        fn take(&mut self, tag: usize, force: &ContactForce, history: &ContactHistory) {
            self.0.push((tag, *force, *history));
        }
    }

    /// The batch gives what [`ContactLaw::force`] gives, to the bit, step after step of
    /// contacts that stick, slip, roll, twist, pull apart (the normal force clamped to
    /// zero) and carry histories lying along the normal (the projection's zero branch);
    /// batches of one to four contacts (idle lanes).
    #[test]
    fn the_batch_gives_the_scalar_law_to_the_bit() {
        let law = law();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let dt = 1e-4;
        let (mut slips, mut sticks, mut clamped, mut capped) = (0, 0, 0, 0);
        for round in 0..400 {
            let count = 1 + round % 7;
            let states: Vec<ContactState> = (0..count)
                .map(|_| ContactState {
                    overlap: 10f64.powf(rng.random_range(-8.0..-3.0)),
                    normal: unit(&mut rng),
                    radius: rng.random_range(0.004..0.012),
                    rolling_radius: rng.random_range(0.004..0.012),
                    mass: rng.random_range(0.002..0.02),
                    relative_velocity: vector(&mut rng, 0.5),
                    relative_spin: vector(&mut rng, 50.0),
                })
                .collect();
            let mut scalar: Vec<ContactHistory> = states
                .iter()
                .map(|c| match rng.random_range(0..4) {
                    0 => ContactHistory::default(),
                    1 => ContactHistory {
                        shear: c.normal * 1e-5,
                        rolling: c.normal * 1e-4,
                        twisting: 1e-5,
                        sliding: true,
                    },
                    _ => ContactHistory {
                        shear: vector(&mut rng, 1e-4),
                        rolling: vector(&mut rng, 1e-3),
                        twisting: rng.random_range(-1e-4..1e-4),
                        sliding: rng.random_bool(0.5),
                    },
                })
                .collect();
            let mut lanes = scalar.clone();
            for _ in 0..5 {
                let expected: Vec<ContactForce> = states
                    .iter()
                    .zip(scalar.iter_mut())
                    .map(|(c, h)| law.force(c, h, dt))
                    .collect();
                let mut batch = ContactBatch::<usize>::default();
                let mut sink = Collect(Vec::new());
                for (k, (c, h)) in states.iter().zip(&lanes).enumerate() {
                    batch.push(k, c, h, &law, dt, &mut sink);
                }
                batch.flush(&law, dt, &mut sink);
                assert_eq!(sink.0.len(), count);
                for (k, (tag, force, history)) in sink.0.iter().enumerate() {
                    assert_eq!(*tag, k);
                    let e = &expected[k];
                    assert_eq!(
                        bits(&force.force),
                        bits(&e.force),
                        "round {round} contact {k}"
                    );
                    assert_eq!(bits(&force.tangential), bits(&e.tangential));
                    assert_eq!(bits(&force.rolling_moment), bits(&e.rolling_moment));
                    assert!(
                        same_history(history, &scalar[k]),
                        "round {round} contact {k}"
                    );
                    lanes[k] = *history;
                    if history.sliding {
                        slips += 1;
                    } else {
                        sticks += 1;
                    }
                    // A normal force clamped to zero leaves the tangential force alone.
                    clamped += usize::from(e.force == e.tangential);
                    // A rolling moment held at its limit mu_r r_r F_n.
                    let c = &states[k];
                    let normal = (e.force - e.tangential).dot(&c.normal);
                    let limit = law.surface.rolling_resistance * c.rolling_radius * normal;
                    capped += usize::from(
                        limit > 0.0 && (history.rolling.norm() - limit).abs() <= 1e-9 * limit,
                    );
                }
            }
        }
        assert!(
            slips > 100 && sticks > 100,
            "slips {slips}, sticks {sticks}"
        );
        assert!(
            clamped > 0 && capped > 100,
            "clamped {clamped}, capped {capped}"
        );
    }

    /// The scalar pair rule as `system` computed it before the lanes, one pair at a time.
    #[allow(clippy::too_many_arguments)]
    fn scalar_pair_load(
        p: &Particles,
        active: &[bool],
        law: &ContactLaw,
        [i, j]: [u32; 2],
        history: &mut ContactHistory,
        may_have_history: &mut bool,
        dt: f64,
    ) -> Option<PairLoad> {
        let (i, j) = (i as usize, j as usize);
        let d = p.position[i] - p.position[j];
        let reach = p.radius[i] + p.radius[j];
        let dist = d.norm();
        let overlap = reach - dist;
        if overlap <= 0.0 || dist == 0.0 {
            forget(history, may_have_history);
            return None;
        }
        *may_have_history = true;
        let n = d / dist;
        let arm_i = p.radius[i] - 0.5 * overlap;
        let arm_j = p.radius[j] - 0.5 * overlap;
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
        let out = law.force(&state, history, dt);
        Some(PairLoad {
            force_on_first: out.force,
            torque_on_first: (-arm_i * n).cross(&out.tangential) + out.rolling_moment,
            torque_on_second: (arm_j * n).cross(&(-out.tangential)) - out.rolling_moment,
        })
    }

    /// [`pair_loads`] gives every pair the scalar rule's load and history, to the bit, and
    /// passes the touching pairs in order: a cloud of particles with pairs overlapping,
    /// just touching, just apart, at one centre, and with frozen partners.
    #[test]
    fn pair_loads_are_the_scalar_rule_to_the_bit() {
        let gravel = Material::GRAVEL.softened(1000.0);
        let law = law();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let n = 300;
        let centres: Vec<Vector3<f64>> = (0..n)
            .map(|_| {
                Vector3::new(
                    rng.random_range(0.0..0.12),
                    rng.random_range(0.0..0.12),
                    rng.random_range(0.0..0.06),
                )
            })
            .collect();
        let radii: Vec<f64> = (0..n).map(|_| rng.random_range(0.009..0.011)).collect();
        let mut p = Particles::at_rest(&gravel, centres, radii);
        for i in 0..n {
            p.velocity[i] = vector(&mut rng, 0.3);
            p.spin[i] = vector(&mut rng, 30.0);
        }
        // Exactly touching, and at one centre.
        p.position[1] = p.position[0] + Vector3::new(p.radius[0] + p.radius[1], 0.0, 0.0);
        p.position[3] = p.position[2];
        let active: Vec<bool> = (0..n).map(|_| rng.random_bool(0.8)).collect();
        let mut pairs = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let reach = p.radius[i] + p.radius[j] + 0.004;
                if (active[i] || active[j]) && (p.position[i] - p.position[j]).norm() < reach {
                    pairs.push([i as u32, j as u32]);
                }
            }
        }
        let mut scalar_history = vec![ContactHistory::default(); pairs.len()];
        let mut scalar_may = vec![false; pairs.len()];
        let mut lanes_history = scalar_history.clone();
        let mut lanes_may = scalar_may.clone();
        let dt = 1e-4;
        let mut touching = 0;
        for step in 0..20 {
            let expected: Vec<Option<PairLoad>> = pairs
                .iter()
                .zip(scalar_history.iter_mut().zip(scalar_may.iter_mut()))
                .map(|(&pair, (h, may))| scalar_pair_load(&p, &active, &law, pair, h, may, dt))
                .collect();
            let mut got = vec![None; pairs.len()];
            let mut order = Vec::new();
            pair_loads(
                &p,
                &active,
                &law,
                &pairs,
                &mut lanes_history,
                &mut lanes_may,
                dt,
                |k, load| {
                    got[k] = Some(*load);
                    order.push(k);
                },
            );
            assert!(order.windows(2).all(|w| w[0] < w[1]), "out of order");
            for (k, (e, g)) in expected.iter().zip(&got).enumerate() {
                match (e, g) {
                    (None, None) => {}
                    (Some(e), Some(g)) => {
                        assert_eq!(
                            bits(&e.force_on_first),
                            bits(&g.force_on_first),
                            "step {step} pair {k}"
                        );
                        assert_eq!(bits(&e.torque_on_first), bits(&g.torque_on_first));
                        assert_eq!(bits(&e.torque_on_second), bits(&g.torque_on_second));
                        touching += 1;
                    }
                    _ => panic!("step {step} pair {k}: {e:?} against {g:?}"),
                }
                assert!(
                    same_history(&scalar_history[k], &lanes_history[k]),
                    "pair {k}"
                );
                assert_eq!(scalar_may[k], lanes_may[k]);
            }
            // Move everything a little, so that contacts form and break.
            for i in 0..n {
                let v = p.velocity[i];
                p.position[i] += 0.02 * v;
            }
        }
        assert!(touching > 1000, "{touching} touching pair-steps");
    }
}
