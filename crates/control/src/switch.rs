//! The controller switch (SPEC section 5): one block that holds the controllers a run needs
//! and lets exactly one of them compute the torques that reach the joints.
//!
//! A run builds only the controllers it uses: a sliding run has no walker, so a slope the
//! walker cannot stand on does not stop a slide.

use glissade_model::{JointTorques, NUM_JOINTS, Observation};
use serde::{Deserialize, Serialize};

use crate::slide::SlideController;
use crate::walk::WalkController;
use crate::{Controller, MpcStats, Telemetry};

/// Which locomotion mode is in charge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LocomotionMode {
    /// The trotting MPC walker.
    Walk,
    /// The belly slider.
    Slide,
}

/// Holds the run's controllers; only the active one is updated. The active one is always
/// held (the constructors and [`ControllerSwitch::select`] keep it so).
pub struct ControllerSwitch {
    walk: Option<WalkController>,
    slide: Option<SlideController>,
    active: LocomotionMode,
}

/// A switch to a mode whose controller was not built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the controller switch holds no {0:?} controller")]
pub struct MissingController(pub LocomotionMode);

impl ControllerSwitch {
    /// A switch with only the walker, in charge.
    pub fn walking(walk: WalkController) -> Self {
        Self {
            walk: Some(walk),
            slide: None,
            active: LocomotionMode::Walk,
        }
    }

    /// A switch with only the slider, in charge.
    pub fn sliding(slide: SlideController) -> Self {
        Self {
            walk: None,
            slide: Some(slide),
            active: LocomotionMode::Slide,
        }
    }

    /// Both controllers, `active` in charge.
    pub fn new(walk: WalkController, slide: SlideController, active: LocomotionMode) -> Self {
        Self {
            walk: Some(walk),
            slide: Some(slide),
            active,
        }
    }

    /// The mode in charge.
    pub fn active(&self) -> LocomotionMode {
        self.active
    }

    /// Hands control to `mode` from the next tick on; an error if its controller was not
    /// built (the active one stays in charge).
    pub fn select(&mut self, mode: LocomotionMode) -> Result<(), MissingController> {
        let held = match mode {
            LocomotionMode::Walk => self.walk.is_some(),
            LocomotionMode::Slide => self.slide.is_some(),
        };
        if !held {
            return Err(MissingController(mode));
        }
        self.active = mode;
        Ok(())
    }

    /// The walker, if the switch holds one.
    pub fn walk(&self) -> Option<&WalkController> {
        self.walk.as_ref()
    }

    /// The slider, if the switch holds one.
    pub fn slide(&self) -> Option<&SlideController> {
        self.slide.as_ref()
    }

    fn active_controller(&self) -> Option<&dyn Controller> {
        match self.active {
            LocomotionMode::Walk => self.walk.as_ref().map(|c| c as &dyn Controller),
            LocomotionMode::Slide => self.slide.as_ref().map(|c| c as &dyn Controller),
        }
    }

    fn active_controller_mut(&mut self) -> Option<&mut dyn Controller> {
        match self.active {
            LocomotionMode::Walk => self.walk.as_mut().map(|c| c as &mut dyn Controller),
            LocomotionMode::Slide => self.slide.as_mut().map(|c| c as &mut dyn Controller),
        }
    }
}

// The active controller is always held; the fallbacks below (zero torque, not measuring)
// only keep the trait total.
impl Controller for ControllerSwitch {
    fn update(&mut self, observation: &Observation) -> JointTorques {
        self.active_controller_mut()
            .map_or(JointTorques([0.0; NUM_JOINTS]), |c| c.update(observation))
    }

    fn measuring(&self) -> bool {
        self.active_controller().is_some_and(|c| c.measuring())
    }

    fn mpc_stats(&self) -> Option<MpcStats> {
        self.active_controller().and_then(|c| c.mpc_stats())
    }

    fn telemetry(&self) -> Telemetry {
        self.active_controller()
            .map_or_else(Telemetry::default, |c| c.telemetry())
    }
}
