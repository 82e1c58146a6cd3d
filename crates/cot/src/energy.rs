//! Joint-space mechanical energy by the trapezoidal rule, and the Cost of Transport.

/// Why an energy could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EnergyError {
    /// Sample arrays of different lengths.
    #[error("column `{column}` has {found} samples, expected {expected}")]
    Length {
        /// The column.
        column: &'static str,
        /// Its length.
        found: usize,
        /// The length of `time`.
        expected: usize,
    },
    /// A time stamp is not after its predecessor.
    #[error("column `time` is not strictly increasing at row {row}")]
    NonMonotonicTime {
        /// First offending row.
        row: usize,
    },
    /// A NaN or infinite sample.
    #[error("column `{column}` holds a non-finite value at row {row}")]
    NotFinite {
        /// The column.
        column: &'static str,
        /// The row.
        row: usize,
    },
}

/// E = integral of sum_i |tau_i qdot_i| dt, trapezoidal rule over the samples.
///
/// `tau[k]` and `qdot[k]` are the joint torques and velocities at `time[k]`; every row has
/// the same number of joints.
pub fn joint_energy<const N: usize>(
    time: &[f64],
    tau: &[[f64; N]],
    qdot: &[[f64; N]],
) -> Result<f64, EnergyError> {
    for (column, len) in [("tau", tau.len()), ("qdot", qdot.len())] {
        if len != time.len() {
            return Err(EnergyError::Length {
                column,
                found: len,
                expected: time.len(),
            });
        }
    }
    let mut power = Vec::with_capacity(time.len());
    for k in 0..time.len() {
        if !time[k].is_finite() {
            return Err(EnergyError::NotFinite {
                column: "time",
                row: k,
            });
        }
        if k > 0 && time[k] <= time[k - 1] {
            return Err(EnergyError::NonMonotonicTime { row: k });
        }
        let mut p = 0.0;
        for i in 0..N {
            if !tau[k][i].is_finite() {
                return Err(EnergyError::NotFinite {
                    column: "tau",
                    row: k,
                });
            }
            if !qdot[k][i].is_finite() {
                return Err(EnergyError::NotFinite {
                    column: "qdot",
                    row: k,
                });
            }
            p += (tau[k][i] * qdot[k][i]).abs();
        }
        power.push(p);
    }
    Ok((1..time.len())
        .map(|k| 0.5 * (power[k] + power[k - 1]) * (time[k] - time[k - 1]))
        .sum())
}

/// CoT = E / (m g d); `None` when the distance is not positive.
pub fn cost_of_transport(energy: f64, mass: f64, gravity: f64, distance: f64) -> Option<f64> {
    (distance > 0.0 && mass > 0.0 && gravity > 0.0).then(|| energy / (mass * gravity * distance))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_power_gives_power_times_duration() {
        let time: Vec<f64> = (0..=100).map(|k| k as f64 * 0.01).collect();
        let tau = vec![[2.0, -3.0]; time.len()];
        let qdot = vec![[1.5, 0.5]; time.len()];
        let e = joint_energy(&time, &tau, &qdot).expect("valid");
        assert!((e - 4.5).abs() < 1e-12, "{e}");
    }

    #[test]
    fn alternating_power_counts_its_absolute_value() {
        // tau qdot = sin(2 pi t) over whole periods: signed work 0, |.| energy 2/pi per period.
        let n = 20_000;
        let time: Vec<f64> = (0..=n).map(|k| 2.0 * k as f64 / n as f64).collect();
        let tau: Vec<[f64; 1]> = time
            .iter()
            .map(|t| [(std::f64::consts::TAU * t).sin()])
            .collect();
        let qdot = vec![[1.0]; time.len()];
        let e = joint_energy(&time, &tau, &qdot).expect("valid");
        assert!((e - 4.0 / std::f64::consts::PI).abs() < 1e-6, "{e}");
    }

    #[test]
    fn bad_columns_are_named() {
        let t = [0.0, 0.1, 0.1];
        let x = [[1.0]; 3];
        assert_eq!(
            joint_energy(&t, &x, &x),
            Err(EnergyError::NonMonotonicTime { row: 2 })
        );
        let t = [0.0, 0.1, 0.2];
        let nan = [[1.0], [f64::NAN], [1.0]];
        assert_eq!(
            joint_energy(&t, &nan, &x),
            Err(EnergyError::NotFinite {
                column: "tau",
                row: 1
            })
        );
        assert!(matches!(
            joint_energy(&t, &x[..2], &x),
            Err(EnergyError::Length { column: "tau", .. })
        ));
        assert_eq!(cost_of_transport(1.0, 25.0, 1.625, 0.0), None);
    }
}
