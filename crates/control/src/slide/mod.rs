//! The sliding controller: the robot rests on its belly shell, the hind legs are held
//! retracted, and the two front legs (LF, RF) follow the trajectory generator through
//! closed-form inverse kinematics and a joint impedance (SPEC section 4).

mod controller;
pub mod impedance;
pub mod trajectory;

pub use controller::{SlideController, SlideParams, SlideParamsError};
