//! The transitions between walking and sliding as real manoeuvres of the legs: lying down
//! from a stand onto the belly shell, and standing up from the belly on a slope
//! ([`poses`]), each a [`manoeuvre::Manoeuvre`] of named phases under joint PD.

pub mod manoeuvre;
pub mod poses;

pub use manoeuvre::{Manoeuvre, PhaseReport};
pub use poses::{CrouchUnreachable, TransitionParams, TransitionPoses};
