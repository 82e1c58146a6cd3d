//! Names and indices of the four legs and their twelve actuated joints.
//!
//! Joint vectors everywhere in glissade are 12 long, leg-major in the order LF, RF, LH, RH and,
//! within a leg, hip abduction (HAA), hip flexion (HFE), knee flexion (KFE).

use serde::{Deserialize, Serialize};

/// Number of actuated joints.
pub const NUM_JOINTS: usize = 12;

/// One of the four legs: left/right, front/hind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Leg {
    /// Left front.
    LF,
    /// Right front.
    RF,
    /// Left hind.
    LH,
    /// Right hind.
    RH,
}

impl Leg {
    /// All legs in the canonical order.
    pub const ALL: [Leg; 4] = [Leg::LF, Leg::RF, Leg::LH, Leg::RH];

    /// Position of the leg in the canonical order.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Two-letter prefix used in the URDF and in logs.
    pub fn name(self) -> &'static str {
        match self {
            Leg::LF => "LF",
            Leg::RF => "RF",
            Leg::LH => "LH",
            Leg::RH => "RH",
        }
    }

    /// +1 for left legs (positive y in the base frame), -1 for right legs.
    pub fn lateral_sign(self) -> f64 {
        match self {
            Leg::LF | Leg::LH => 1.0,
            Leg::RF | Leg::RH => -1.0,
        }
    }

    /// True for the two front legs.
    pub fn is_front(self) -> bool {
        matches!(self, Leg::LF | Leg::RF)
    }

    /// Index of this leg's `joint` in a 12-vector.
    pub fn joint_index(self, joint: LegJoint) -> usize {
        3 * self.index() + joint.index()
    }
}

/// One of the three actuated joints of a leg.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum LegJoint {
    /// Hip abduction/adduction, about the base x axis.
    Haa,
    /// Hip flexion/extension, about the hip y axis.
    Hfe,
    /// Knee flexion/extension, about the thigh y axis.
    Kfe,
}

impl LegJoint {
    /// All joints of a leg, from the body outwards.
    pub const ALL: [LegJoint; 3] = [LegJoint::Haa, LegJoint::Hfe, LegJoint::Kfe];

    /// Position within the leg.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Suffix used in the URDF joint names.
    pub fn name(self) -> &'static str {
        match self {
            LegJoint::Haa => "HAA",
            LegJoint::Hfe => "HFE",
            LegJoint::Kfe => "KFE",
        }
    }
}

/// The URDF name of a leg joint, for example `LF_HFE`.
pub fn joint_name(leg: Leg, joint: LegJoint) -> String {
    format!("{}_{}", leg.name(), joint.name())
}

/// Names of all twelve joints in the canonical order.
pub fn joint_names() -> Vec<String> {
    Leg::ALL
        .iter()
        .flat_map(|&leg| LegJoint::ALL.iter().map(move |&j| joint_name(leg, j)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_indices_are_leg_major_and_cover_all_twelve() {
        let mut seen = [false; NUM_JOINTS];
        for leg in Leg::ALL {
            for joint in LegJoint::ALL {
                seen[leg.joint_index(joint)] = true;
            }
        }
        assert!(seen.iter().all(|&s| s));
        assert_eq!(Leg::LH.joint_index(LegJoint::Kfe), 8);
        assert_eq!(joint_names()[4], "RF_HFE");
    }
}
