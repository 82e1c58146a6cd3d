//! The controller switch (SPEC section 5): one block that holds the walker and the slider
//! and lets exactly one of them compute the torques that reach the joints.

use glissade_sim::{JointTorques, Observation};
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

/// Holds both controllers; only the active one is updated.
pub struct ControllerSwitch {
    walk: WalkController,
    slide: SlideController,
    active: LocomotionMode,
}

impl ControllerSwitch {
    /// Both controllers, `active` in charge.
    pub fn new(walk: WalkController, slide: SlideController, active: LocomotionMode) -> Self {
        Self {
            walk,
            slide,
            active,
        }
    }

    /// The mode in charge.
    pub fn active(&self) -> LocomotionMode {
        self.active
    }

    /// Hands control to `mode` from the next tick on.
    pub fn select(&mut self, mode: LocomotionMode) {
        self.active = mode;
    }

    /// The walker.
    pub fn walk(&self) -> &WalkController {
        &self.walk
    }

    /// The slider.
    pub fn slide(&self) -> &SlideController {
        &self.slide
    }

    fn active_controller(&mut self) -> &mut dyn Controller {
        match self.active {
            LocomotionMode::Walk => &mut self.walk,
            LocomotionMode::Slide => &mut self.slide,
        }
    }
}

impl Controller for ControllerSwitch {
    fn update(&mut self, observation: &Observation) -> JointTorques {
        self.active_controller().update(observation)
    }

    fn measuring(&self) -> bool {
        match self.active {
            LocomotionMode::Walk => self.walk.measuring(),
            LocomotionMode::Slide => self.slide.measuring(),
        }
    }

    fn mpc_stats(&self) -> Option<MpcStats> {
        match self.active {
            LocomotionMode::Walk => self.walk.mpc_stats(),
            LocomotionMode::Slide => self.slide.mpc_stats(),
        }
    }

    fn telemetry(&self) -> Telemetry {
        match self.active {
            LocomotionMode::Walk => self.walk.telemetry(),
            LocomotionMode::Slide => self.slide.telemetry(),
        }
    }
}
