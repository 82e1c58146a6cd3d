//! The joint impedance law tau = K_q (q_ref - q) + D_q (qdot_ref - qdot), diagonal gains.

/// Diagonal joint stiffness and damping of one leg (HAA, HFE, KFE).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointImpedance {
    /// K_q, N m/rad.
    pub stiffness: [f64; 3],
    /// D_q, N m s/rad.
    pub damping: [f64; 3],
}

impl JointImpedance {
    /// Torques of one leg.
    pub fn torques(
        &self,
        q_ref: &[f64; 3],
        qdot_ref: &[f64; 3],
        q: &[f64],
        qdot: &[f64],
    ) -> [f64; 3] {
        std::array::from_fn(|i| {
            self.stiffness[i] * (q_ref[i] - q[i]) + self.damping[i] * (qdot_ref[i] - qdot[i])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn law_is_diagonal_spring_and_damper() {
        let z = JointImpedance {
            stiffness: [10.0, 20.0, 30.0],
            damping: [1.0, 2.0, 3.0],
        };
        let tau = z.torques(
            &[0.1, 0.0, -1.0],
            &[0.0, 1.0, 0.0],
            &[0.0, 0.0, -1.1],
            &[0.5, 0.0, 0.0],
        );
        assert!((tau[0] - (1.0 - 0.5)).abs() < 1e-12);
        assert!((tau[1] - 2.0).abs() < 1e-12);
        assert!((tau[2] - 3.0).abs() < 1e-12);
    }
}
