//! Energy, distance and CoT of one run's signal table over a time window, from joint signals
//! or reconstructed from Cartesian ones (SPEC section 6).
//!
//! Integration rule: trapezoidal over the rows inside the window, E = sum over intervals of
//! (P_k + P_{k+1}) / 2 (t_{k+1} - t_k) with P = sum_i |tau_i qdot_i|.

use glissade_model::leg_dynamics::{leg_coriolis_torque, leg_gravity_torque, leg_mass_matrix};
use glissade_model::{JointDynamics, Leg, NUM_JOINTS, RobotModel};
use nalgebra::Vector3;
use serde::Serialize;

use crate::energy::joint_energy;
use crate::signals::{SignalRow, Signals};
use crate::table_error::TableError;

/// The result for one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RunCot {
    /// E over the window, J.
    pub energy_j: f64,
    /// Distance downhill along the ramp over the window, m.
    pub distance_m: f64,
    /// Window length, s.
    pub duration_s: f64,
    /// E / (m g d); `None` when the distance is not positive.
    pub cot: Option<f64>,
    /// The part of E the joints' Coulomb friction turned into heat, J (`None` when the table
    /// has no joint-loss columns).
    pub friction_heat_j: Option<f64>,
    /// The part of E the joints' viscous damping turned into heat, J.
    pub damping_heat_j: Option<f64>,
}

fn window_rows(signals: &Signals, window: Option<(f64, f64)>) -> Result<&[SignalRow], TableError> {
    let rows = signals.rows.as_slice();
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return Err(TableError::Empty { rows: 0 });
    };
    let (start, end) = window.unwrap_or((first.time, last.time));
    if !(start.is_finite()
        && end.is_finite()
        && start < end
        && start <= last.time
        && end >= first.time)
    {
        return Err(TableError::BadWindow {
            start,
            end,
            first: first.time,
            last: last.time,
        });
    }
    let lo = rows.partition_point(|r| r.time < start);
    let hi = rows.partition_point(|r| r.time <= end);
    let selected = &rows[lo..hi];
    if selected.len() < 2 {
        return Err(TableError::Empty {
            rows: selected.len(),
        });
    }
    Ok(selected)
}

fn result(signals: &Signals, rows: &[SignalRow], energy: f64) -> RunCot {
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    let distance = last.base_displacement.x - first.base_displacement.x;
    let cot = crate::energy::cost_of_transport(energy, signals.mass, signals.gravity, distance);
    RunCot {
        energy_j: energy,
        distance_m: distance,
        duration_s: last.time - first.time,
        cot,
        friction_heat_j: None,
        damping_heat_j: None,
    }
}

fn energy_error(e: crate::energy::EnergyError) -> TableError {
    match e {
        crate::energy::EnergyError::NonMonotonicTime { row } => {
            TableError::NonMonotonicTime { row }
        }
        crate::energy::EnergyError::NotFinite { column, row } => TableError::NotFinite {
            column: column.into(),
            row,
        },
        crate::energy::EnergyError::Length { column, found, .. } => TableError::Empty {
            rows: found.min(column.len()),
        },
    }
}

/// CoT from the joint torques and velocities.
pub fn joint_cot(signals: &Signals, window: Option<(f64, f64)>) -> Result<RunCot, TableError> {
    let rows = window_rows(signals, window)?;
    let time: Vec<f64> = rows.iter().map(|r| r.time).collect();
    let tau: Vec<[f64; NUM_JOINTS]> = rows
        .iter()
        .map(|r| r.tau)
        .collect::<Option<_>>()
        .ok_or(TableError::NoMotorTorque)?;
    let qdot: Vec<[f64; NUM_JOINTS]> = rows.iter().map(|r| r.qdot).collect();
    let energy = joint_energy(&time, &tau, &qdot).map_err(energy_error)?;
    let heat = |torque: Option<Vec<[f64; NUM_JOINTS]>>| -> Result<Option<f64>, TableError> {
        torque
            .map(|t| joint_energy(&time, &t, &qdot).map_err(energy_error))
            .transpose()
    };
    let friction = heat(rows.iter().map(|r| r.tau_friction).collect())?;
    let damping = heat(rows.iter().map(|r| r.tau_damping).collect())?;
    Ok(RunCot {
        friction_heat_j: friction,
        damping_heat_j: damping,
        ..result(signals, rows, energy)
    })
}

/// Joint torques and velocities rebuilt from the Cartesian signals of `rows`:
/// `qdot = J^-1 xdot_f`, `tau = J^T F_f + tau_free + tau_losses` with `F_f = -f` the force
/// the foot applies to the ground, `tau_free = M(q) qddot + C + g(q)` (qddot by central
/// differences of the rebuilt qdot) and the motor's share of its own actuator
/// `tau_losses = I_a qddot + b qdot + F_s sign(qdot)` with the model's joint figures (zero
/// for ideal joints; the sign is 0 below 1e-3 rad/s, where the joint sticks).
pub fn reconstruct(
    model: &RobotModel,
    rows: &[SignalRow],
) -> (Vec<[f64; NUM_JOINTS]>, Vec<[f64; NUM_JOINTS]>) {
    let qdot: Vec<[f64; NUM_JOINTS]> = rows
        .iter()
        .map(|r| {
            let mut out = [0.0; NUM_JOINTS];
            for leg in Leg::ALL {
                let k = 3 * leg.index();
                let q = [r.q[k], r.q[k + 1], r.q[k + 2]];
                let jac = model.leg(leg).foot_jacobian(&q);
                let v = jac
                    .try_inverse()
                    .map(|inv| inv * r.foot_velocity[leg.index()])
                    .unwrap_or_else(Vector3::zeros);
                out[k..k + 3].copy_from_slice(v.as_slice());
            }
            out
        })
        .collect();
    let n = rows.len();
    let tau = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dt = rows[b].time - rows[a].time;
            let r = &rows[i];
            let mut out = [0.0; NUM_JOINTS];
            for leg in Leg::ALL {
                let k = 3 * leg.index();
                let q = [r.q[k], r.q[k + 1], r.q[k + 2]];
                let qddot = Vector3::from_fn(|j, _| {
                    if dt > 0.0 {
                        (qdot[b][k + j] - qdot[a][k + j]) / dt
                    } else {
                        0.0
                    }
                });
                let jac = model.leg(leg).foot_jacobian(&q);
                let contact = jac.transpose() * (-r.foot_force[leg.index()]);
                let qd = Vector3::new(qdot[i][k], qdot[i][k + 1], qdot[i][k + 2]);
                let free = leg_mass_matrix(model, leg, &q) * qddot
                    + leg_coriolis_torque(model, leg, &q, &qd)
                    + leg_gravity_torque(model, leg, &q, &r.gravity_base);
                let losses = Vector3::from_fn(|j, _| {
                    model.joint_dynamics()[k + j].motor_share(qd[j], qddot[j])
                });
                out[k..k + 3].copy_from_slice((contact + free + losses).as_slice());
            }
            out
        })
        .collect();
    (tau, qdot)
}

/// CoT from the Cartesian signals (the granular-replay path), with the joint losses of
/// `model`'s actuators in the breakdown.
pub fn cartesian_cot(
    model: &RobotModel,
    signals: &Signals,
    window: Option<(f64, f64)>,
) -> Result<RunCot, TableError> {
    let rows = window_rows(signals, window)?;
    let (tau, qdot) = reconstruct(model, rows);
    let time: Vec<f64> = rows.iter().map(|r| r.time).collect();
    let energy = joint_energy(&time, &tau, &qdot).map_err(energy_error)?;
    let dynamics = model.joint_dynamics();
    let loss = |torque: &dyn Fn(usize, f64) -> f64| -> Vec<[f64; NUM_JOINTS]> {
        qdot.iter()
            .map(|w| std::array::from_fn(|i| torque(i, w[i])))
            .collect()
    };
    let friction = loss(&|i, w| dynamics[i].friction * JointDynamics::slip_sign(w));
    let damping = loss(&|i, w| dynamics[i].damping * w);
    Ok(RunCot {
        friction_heat_j: Some(joint_energy(&time, &friction, &qdot).map_err(energy_error)?),
        damping_heat_j: Some(joint_energy(&time, &damping, &qdot).map_err(energy_error)?),
        ..result(signals, rows, energy)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn cartesian_reconstruction_recovers_the_joint_torques_and_velocities() {
        // Random leg states; the Cartesian signals are made from known joint signals, with
        // qddot = 0 (constant joint velocity), so tau_free is the Coriolis plus gravity torque;
        // ideal joints, so no actuator losses.
        let model = RobotModel::aliengo()
            .expect("model")
            .with_actuators(glissade_model::ActuatorPreset::Ideal);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let gravity = Vector3::new(0.4, 0.1, -1.5);
        let mut rows = Vec::new();
        let q: [f64; NUM_JOINTS] = std::array::from_fn(|i| match i % 3 {
            0 => rng.random_range(-0.5..0.5),
            1 => rng.random_range(0.2..1.4),
            _ => rng.random_range(-2.4..-1.0),
        });
        let qdot: [f64; NUM_JOINTS] = std::array::from_fn(|_| rng.random_range(-2.0..2.0));
        let tau: [f64; NUM_JOINTS] = std::array::from_fn(|_| rng.random_range(-10.0..10.0));
        for k in 0..3 {
            let mut row = SignalRow {
                time: k as f64 * 1e-3,
                q,
                qdot,
                tau: Some(tau),
                gravity_base: gravity,
                ..SignalRow::default()
            };
            for leg in Leg::ALL {
                let j = 3 * leg.index();
                let ql = [q[j], q[j + 1], q[j + 2]];
                let jac = model.leg(leg).foot_jacobian(&ql);
                row.foot_velocity[leg.index()] =
                    jac * Vector3::new(qdot[j], qdot[j + 1], qdot[j + 2]);
                // tau = J^T (-f) + c + g  =>  f = -J^-T (tau - c - g)
                let qd = Vector3::new(qdot[j], qdot[j + 1], qdot[j + 2]);
                let g = leg_gravity_torque(&model, leg, &ql, &gravity)
                    + leg_coriolis_torque(&model, leg, &ql, &qd);
                let inv_t = jac.transpose().try_inverse().expect("regular");
                row.foot_force[leg.index()] =
                    -(inv_t * (Vector3::new(tau[j], tau[j + 1], tau[j + 2]) - g));
            }
            rows.push(row);
        }
        let (tau_rec, qdot_rec) = reconstruct(&model, &rows);
        for k in 0..3 {
            for i in 0..NUM_JOINTS {
                assert!(
                    (tau_rec[k][i] - tau[i]).abs() < 1e-9,
                    "tau {i}: {} vs {}",
                    tau_rec[k][i],
                    tau[i]
                );
                assert!((qdot_rec[k][i] - qdot[i]).abs() < 1e-9, "qdot {i}");
            }
        }
    }

    #[test]
    fn window_selects_rows_and_rejects_nonsense() {
        let rows: Vec<SignalRow> = (0..11)
            .map(|k| SignalRow {
                time: k as f64 * 0.1,
                tau: Some([1.0; NUM_JOINTS]),
                qdot: [1.0; NUM_JOINTS],
                base_displacement: Vector3::new(0.05 * k as f64, 0.0, 0.0),
                ..SignalRow::default()
            })
            .collect();
        let signals = Signals {
            rows,
            mass: 25.0,
            gravity: 1.6,
        };
        let all = joint_cot(&signals, None).expect("whole table");
        assert!((all.energy_j - 12.0).abs() < 1e-9 && (all.distance_m - 0.5).abs() < 1e-12);
        assert!((all.cot.expect("moved") - 12.0 / (25.0 * 1.6 * 0.5)).abs() < 1e-12);
        let half = joint_cot(&signals, Some((0.5, 1.0))).expect("window");
        assert!((half.energy_j - 6.0).abs() < 1e-9 && (half.duration_s - 0.5).abs() < 1e-12);
        assert!(matches!(
            joint_cot(&signals, Some((2.0, 3.0))),
            Err(TableError::BadWindow { .. })
        ));
        assert!(matches!(
            joint_cot(&signals, Some((0.51, 0.55))),
            Err(TableError::Empty { .. })
        ));
    }
}
