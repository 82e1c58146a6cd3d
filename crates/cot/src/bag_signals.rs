//! The signal table of a run rebuilt from its ROS 2 bag: the measured window (from the row
//! before the controller's first `measuring` step to the end), with the foot velocities
//! rebuilt from the joint states (J qdot), forces and gravity turned into the trunk frame,
//! and the displacement expressed in the ramp frame.

use glissade_sim::bag::Bag;
use glissade_sim::{Leg, Ramp, RobotModel};
use nalgebra::Vector3;

use crate::signals::{SignalRow, Signals};
use crate::table_error::TableError;

fn meta(bag: &Bag, key: &str) -> Result<f64, TableError> {
    bag.metadata
        .get(key)
        .and_then(|v| v.parse::<f64>().ok())
        .ok_or_else(|| TableError::MissingColumn {
            column: format!("bag metadata `{key}`"),
        })
}

/// The measured window of `bag` as a signal table.
pub fn signals_from_bag(model: &RobotModel, bag: &Bag) -> Result<Signals, TableError> {
    let first = bag
        .steps
        .iter()
        .position(|s| s.controller.measuring)
        .ok_or(TableError::Empty { rows: 0 })?;
    let start = first.saturating_sub(1);
    let window = &bag.steps[start..];
    let slope = meta(bag, "slope_deg")?.to_radians();
    let gravity = meta(bag, "gravity_mps2")?;
    let mass = meta(bag, "mass_kg")?;
    let ramp = Ramp::new(slope, 1.0);
    let origin = window[0].position;
    let rows = window
        .iter()
        .map(|s| {
            let to_trunk = s.orientation.inverse();
            let mut row = SignalRow {
                time: s.time,
                q: s.q,
                qdot: s.qdot,
                tau: s.tau,
                gravity_base: to_trunk * Vector3::new(0.0, 0.0, -gravity),
                base_displacement: ramp.to_ramp(&(s.position - origin)),
                ..SignalRow::default()
            };
            for leg in Leg::ALL {
                let k = 3 * leg.index();
                let q = [s.q[k], s.q[k + 1], s.q[k + 2]];
                row.foot_force[leg.index()] = to_trunk * s.foot_force[leg.index()];
                row.foot_velocity[leg.index()] = model.leg(leg).foot_jacobian(&q)
                    * Vector3::new(s.qdot[k], s.qdot[k + 1], s.qdot[k + 2]);
            }
            row
        })
        .collect();
    Ok(Signals {
        rows,
        mass,
        gravity,
    })
}
