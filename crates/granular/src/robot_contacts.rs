//! The robot-particle coupling of a replay: which particles are near each robot body (the
//! candidate lists, rebuilt when a body has moved half the skin), and the contact forces
//! between them, applied to the particles while the robot's share is summed.

use rayon::prelude::*;

use crate::contact_law::{ContactHistory, ContactState};
use crate::replay::Replay;
use glissade_model::composite::TRUNK_PART;
use glissade_model::leg::NUM_JOINTS;
use nalgebra::Vector3;

/// One robot-particle contact's push on the particle (the robot gets the opposite).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ParticleLoad {
    pub(crate) particle: usize,
    pub(crate) force: Vector3<f64>,
    pub(crate) torque: Vector3<f64>,
    pub(crate) point: Vector3<f64>,
    pub(crate) rolling: Vector3<f64>,
}

/// A particle near a robot body, with its contact history.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Candidate {
    pub(crate) particle: u32,
    pub(crate) history: ContactHistory,
}

/// Loads the robot received in one step.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct RobotLoad {
    pub(crate) force: Vector3<f64>,
    pub(crate) moment: Vector3<f64>,
    pub(crate) torso: Vector3<f64>,
    pub(crate) joint: [f64; NUM_JOINTS],
}

impl Replay<'_> {
    /// Rebuilds the candidate list of every body that has moved half the skin since its
    /// last build (all of them after a particle-list rebuild). A candidate is a moving
    /// particle within the skin of the body's surface.
    pub(crate) fn refresh_candidates(&mut self, dt: f64) {
        let skin = self.skin;
        let all = self.system.rebuilds() != self.rebuilds_at_build;
        self.rebuilds_at_build = self.system.rebuilds();
        for b in 0..self.bodies.len() {
            let body = &self.bodies[b];
            let pose = self.base.frame(body.part);
            let (c, rho) = body.shape.bounding_sphere();
            let centre = pose.origin + pose.rotation * c;
            let (v, w) = self.base.point_velocity(body.part, &centre);
            self.travel_since_build[b] += (v.norm() + w.norm() * rho) * dt;
            if !all && self.travel_since_build[b] <= 0.5 * skin {
                continue;
            }
            let p = &self.system.particles;
            let active = self.system.active_indices();
            let old = std::mem::take(&mut self.candidates[b]);
            self.candidates[b] = active
                .par_iter()
                .with_min_len(256)
                .filter(|&&i| {
                    let i = i as usize;
                    let reach = rho + p.radius[i] + skin;
                    (p.position[i] - centre).norm_squared() < reach * reach
                        && body.shape.within(&pose, &p.position[i], p.radius[i] + skin)
                })
                .map(|&particle| {
                    let history = old
                        .binary_search_by_key(&particle, |c| c.particle)
                        .map(|k| old[k].history)
                        .unwrap_or_default();
                    Candidate { particle, history }
                })
                .collect();
            self.travel_since_build[b] = 0.0;
        }
    }

    /// Robot-particle contact forces of the current state, applied to the particles; the
    /// robot's share is returned.
    ///
    /// Long on purpose: one parallel pass over every body's candidates, then one ordered reduction (deterministic sums).
    pub(crate) fn robot_contacts(&mut self) -> RobotLoad {
        let dt = self.system.dt;
        let law = &self.law;
        let p = &self.system.particles;
        let base = &self.base;
        let com = base.com();
        let mut particle_loads = Vec::new();
        let mut load = RobotLoad::default();
        // One parallel pass over every body's candidates.
        let bodies = &self.bodies;
        let per_body: Vec<Vec<Option<ParticleLoad>>> = self
            .candidates
            .par_iter_mut()
            .zip(bodies.par_iter())
            .map(|(candidates, body)| {
                let pose = base.frame(body.part);
                candidates
                    .par_iter_mut()
                    .with_min_len(64)
                    .map(|c| {
                        let i = c.particle as usize;
                        let Some(touch) = body.shape.touch(&pose, &p.position[i], p.radius[i])
                        else {
                            if c.history != ContactHistory::default() {
                                c.history = ContactHistory::default();
                            }
                            return None;
                        };
                        let n = touch.normal;
                        let r = p.radius[i];
                        let arm = r - 0.5 * touch.overlap;
                        let point = p.position[i] - arm * n;
                        let (v_body, w_body) = base.point_velocity(body.part, &point);
                        let radius = if touch.curvature_radius.is_finite() {
                            r * touch.curvature_radius / (r + touch.curvature_radius)
                        } else {
                            r
                        };
                        let state = ContactState {
                            overlap: touch.overlap,
                            normal: n,
                            radius,
                            rolling_radius: arm,
                            mass: p.mass[i],
                            relative_velocity: p.velocity[i] + p.spin[i].cross(&(-arm * n))
                                - v_body,
                            relative_spin: p.spin[i] - w_body,
                        };
                        let out = law.force(&state, &mut c.history, dt);
                        Some(ParticleLoad {
                            particle: i,
                            force: out.force,
                            torque: (-arm * n).cross(&out.tangential) + out.rolling_moment,
                            point,
                            rolling: out.rolling_moment,
                        })
                    })
                    .collect()
            })
            .collect();
        for (body, results) in bodies.iter().zip(per_body) {
            for l in results.into_iter().flatten() {
                let on_robot = -l.force;
                load.force += on_robot;
                load.moment += (l.point - com).cross(&on_robot) - l.rolling;
                if body.part == TRUNK_PART {
                    load.torso += on_robot;
                } else {
                    let tau = base.generalised_force(body.part, &l.point, &on_robot);
                    for (a, b) in load.joint.iter_mut().zip(tau) {
                        *a += b;
                    }
                }
                particle_loads.push(l);
            }
        }
        for l in particle_loads {
            self.system.add_load(l.particle, l.force, l.torque);
        }
        load
    }
}
