//! The controller switch of a traverse: one mode in charge at a time, and the manoeuvre
//! between them when another is asked for.
//!
//! A request for the other mode starts the transition at the next tick: lying down from the
//! walk, standing up from the slide ([`crate::transition`]), at the slope the robot estimates
//! from its own senses. When the manoeuvre ends, a fresh controller of the new mode is built
//! at that slope and takes over with its own clock (its time starts at 0 at the handover, as
//! the walker's stand-up and the slider's settle expect). Every span of the timeline (a mode,
//! or a transition with its phases) is kept for the record.

use glissade_model::{JointTorques, Observation, RobotModel};
use nalgebra::Vector3;

use crate::slide::{SlideController, SlideParams, SlideParamsError};
use crate::switch::LocomotionMode;
use crate::transition::{
    CrouchUnreachable, Manoeuvre, PhaseReport, TransitionParams, TransitionPoses,
};
use crate::walk::{WalkController, WalkParams, WalkSetupError};
use crate::{Controller, MpcStats, Telemetry};

/// What the robot is doing during a span of the timeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activity {
    /// Walking (the walker's stand-up and balance included).
    Walk,
    /// Lying down, from the walk to the slide.
    LieDown,
    /// Sliding (the slider's settle included).
    Slide,
    /// Standing up, from the slide to the walk.
    StandUp,
}

impl Activity {
    /// The name in records and figures.
    pub fn label(&self) -> &'static str {
        match self {
            Activity::Walk => "walk",
            Activity::LieDown => "lie-down",
            Activity::Slide => "slide",
            Activity::StandUp => "stand-up",
        }
    }

    /// True for the two manoeuvres.
    pub fn is_transition(&self) -> bool {
        matches!(self, Activity::LieDown | Activity::StandUp)
    }
}

/// One span of the timeline.
#[derive(Clone, Debug, PartialEq)]
pub struct Span {
    /// What the robot did.
    pub activity: Activity,
    /// Start time, s.
    pub start_s: f64,
    /// End time, s (`None` while it lasts).
    pub end_s: Option<f64>,
    /// The slope the robot estimated when the span began, rad.
    pub slope_estimate_rad: f64,
    /// A transition's phases, in order.
    pub phases: Vec<PhaseReport>,
}

/// Why the switch could not build a controller or a manoeuvre.
#[derive(Debug, thiserror::Error)]
pub enum ModeSwitchError {
    /// The walker.
    #[error(transparent)]
    Walk(#[from] WalkSetupError),
    /// The slider.
    #[error(transparent)]
    Slide(#[from] SlideParamsError),
    /// A transition's crouch.
    #[error(transparent)]
    Crouch(#[from] CrouchUnreachable),
}

enum InCharge {
    Walk(Box<WalkController>),
    Slide(Box<SlideController>),
    Manoeuvre(Box<Manoeuvre>, LocomotionMode),
}

/// Walker, slider and the manoeuvres between them.
pub struct ModeSwitch {
    model: RobotModel,
    walk_params: WalkParams,
    slide_params: SlideParams,
    transition: TransitionParams,
    in_charge: InCharge,
    /// Observation time at which the controller in charge started, s.
    clock_start: f64,
    requested: LocomotionMode,
    timeline: Vec<Span>,
    /// A handover failed: the error, kept for the record; the last controller stays on.
    failure: Option<String>,
}

impl ModeSwitch {
    /// A switch whose `start` mode is in charge from time 0, built for a ground of
    /// `slope_rad` where the robot starts.
    pub fn new(
        model: &RobotModel,
        walk_params: WalkParams,
        slide_params: SlideParams,
        transition: TransitionParams,
        start: LocomotionMode,
        slope_rad: f64,
    ) -> Result<Self, ModeSwitchError> {
        let mut switch = Self {
            model: model.clone(),
            walk_params,
            slide_params,
            transition,
            in_charge: InCharge::Slide(Box::new(SlideController::new(
                model,
                SlideParams::default(),
            )?)),
            clock_start: 0.0,
            requested: start,
            timeline: Vec::new(),
            failure: None,
        };
        switch.in_charge = switch.build_mode(start, slope_rad)?;
        switch.timeline.push(Span {
            activity: activity_of(start),
            start_s: 0.0,
            end_s: None,
            slope_estimate_rad: slope_rad,
            phases: Vec::new(),
        });
        Ok(switch)
    }

    fn build_mode(
        &self,
        mode: LocomotionMode,
        slope_rad: f64,
    ) -> Result<InCharge, ModeSwitchError> {
        Ok(match mode {
            LocomotionMode::Walk => InCharge::Walk(Box::new(WalkController::new(
                &self.model,
                self.walk_params.clone(),
                slope_rad,
            )?)),
            LocomotionMode::Slide => InCharge::Slide(Box::new(SlideController::new(
                &self.model,
                self.slide_params.clone(),
            )?)),
        })
    }

    /// The joint angles the start mode begins from.
    pub fn start_joints(&self) -> Option<[f64; glissade_model::NUM_JOINTS]> {
        match &self.in_charge {
            InCharge::Walk(w) => Some(w.start_joints()),
            InCharge::Slide(s) => Some(s.start_joints()),
            InCharge::Manoeuvre(..) => None,
        }
    }

    /// Trunk height above the ground of the walker's standing pose at `slope_rad`, m.
    pub fn standing_height(&self, slope_rad: f64) -> f64 {
        self.walk_params.height(slope_rad)
    }

    /// Asks for `mode`; the transition starts at the next tick if another mode is in charge.
    /// A request during a manoeuvre takes effect when it ends.
    pub fn request(&mut self, mode: LocomotionMode) {
        self.requested = mode;
    }

    /// The mode asked for last.
    pub fn requested(&self) -> LocomotionMode {
        self.requested
    }

    /// What the robot is doing now.
    pub fn activity(&self) -> Activity {
        match &self.in_charge {
            InCharge::Walk(_) => Activity::Walk,
            InCharge::Slide(_) => Activity::Slide,
            InCharge::Manoeuvre(_, LocomotionMode::Slide) => Activity::LieDown,
            InCharge::Manoeuvre(_, LocomotionMode::Walk) => Activity::StandUp,
        }
    }

    /// The timeline so far (the last span is open).
    pub fn timeline(&self) -> &[Span] {
        &self.timeline
    }

    /// A failed handover (a controller or crouch that could not be built), if any.
    pub fn failure(&self) -> Option<&str> {
        self.failure.as_deref()
    }

    /// The slope of the ground as the robot estimates it, rad: from the walker's feet plane
    /// while it walks (once it has stood up), otherwise from the trunk's attitude, which on
    /// the belly (or standing level on its legs) follows the ground.
    pub fn slope_estimate(&self, obs: &Observation) -> f64 {
        if let InCharge::Walk(w) = &self.in_charge
            && let Some(slope) = w.terrain_slope()
        {
            return slope;
        }
        trunk_slope(obs)
    }

    /// Ends the open span at `t` and opens one for `activity`.
    fn begin(&mut self, activity: Activity, t: f64, slope: f64) {
        if let Some(last) = self.timeline.last_mut() {
            last.end_s = Some(t);
        }
        self.timeline.push(Span {
            activity,
            start_s: t,
            end_s: None,
            slope_estimate_rad: slope,
            phases: Vec::new(),
        });
    }

    /// Closes the open span at `t` (the end of a traverse).
    pub fn close(&mut self, t: f64) {
        if let InCharge::Manoeuvre(m, _) = &self.in_charge
            && let Some(last) = self.timeline.last_mut()
        {
            last.phases = m.reports().to_vec();
        }
        if let Some(last) = self.timeline.last_mut() {
            last.end_s.get_or_insert(t);
        }
    }

    /// Starts a transition or a handover when one is due at `obs`.
    fn switch_if_due(&mut self, obs: &Observation) {
        let t = obs.time;
        let slope = self.slope_estimate(obs);
        let target = self.requested;
        match &self.in_charge {
            InCharge::Walk(_) if target == LocomotionMode::Slide => {
                self.start_manoeuvre(obs, slope, LocomotionMode::Slide)
            }
            InCharge::Slide(_) if target == LocomotionMode::Walk => {
                self.start_manoeuvre(obs, slope, LocomotionMode::Walk)
            }
            InCharge::Manoeuvre(m, to) if m.finished() => {
                let to = *to;
                let phases = m.reports().to_vec();
                if let Some(last) = self.timeline.last_mut() {
                    last.phases = phases;
                }
                match self.build_mode(to, slope) {
                    Ok(next) => {
                        self.in_charge = next;
                        self.clock_start = t;
                        self.begin(activity_of(to), t, slope);
                    }
                    Err(e) => self.fail(format!("handover to {to:?}: {e}")),
                }
            }
            _ => {}
        }
    }

    fn start_manoeuvre(&mut self, obs: &Observation, slope: f64, to: LocomotionMode) {
        let slide = match SlideController::new(&self.model, self.slide_params.clone()) {
            Ok(s) => s,
            Err(e) => return self.fail(format!("transition to {to:?}: {e}")),
        };
        let poses = TransitionPoses::new(
            &self.model,
            &self.walk_params,
            &slide,
            slope,
            self.transition.clone(),
        );
        let manoeuvre = match to {
            LocomotionMode::Slide => poses.lie_down(),
            LocomotionMode::Walk => poses.stand_up(),
        };
        match manoeuvre {
            Ok(m) => {
                self.in_charge = InCharge::Manoeuvre(Box::new(m), to);
                self.clock_start = obs.time;
                let activity = self.activity();
                self.begin(activity, obs.time, slope);
            }
            Err(e) => self.fail(format!("transition to {to:?}: {e}")),
        }
    }

    /// Records a failed handover and stops asking for it: the mode in charge stays on.
    fn fail(&mut self, message: String) {
        self.failure.get_or_insert(message);
        self.requested = match self.in_charge {
            InCharge::Walk(_) => LocomotionMode::Walk,
            InCharge::Slide(_) => LocomotionMode::Slide,
            InCharge::Manoeuvre(_, to) => to,
        };
    }

    fn in_charge(&self) -> &dyn Controller {
        match &self.in_charge {
            InCharge::Walk(c) => c.as_ref(),
            InCharge::Slide(c) => c.as_ref(),
            InCharge::Manoeuvre(c, _) => c.as_ref(),
        }
    }
}

fn activity_of(mode: LocomotionMode) -> Activity {
    match mode {
        LocomotionMode::Walk => Activity::Walk,
        LocomotionMode::Slide => Activity::Slide,
    }
}

/// The slope under a trunk that lies parallel to the ground: the angle of its up axis from
/// the vertical, rad (whatever its heading: a slider that has turned sideways still reads
/// the slope it lies on).
pub fn trunk_slope(obs: &Observation) -> f64 {
    let up = obs.base.orientation * Vector3::z();
    up.z.clamp(-1.0, 1.0).acos()
}

impl Controller for ModeSwitch {
    fn update(&mut self, obs: &Observation) -> JointTorques {
        self.switch_if_due(obs);
        if let InCharge::Manoeuvre(m, _) = &mut self.in_charge {
            // A manoeuvre reads observation time; one that ends on this tick hands over at once.
            let tau = m.update(obs);
            if !m.finished() {
                return tau;
            }
            self.switch_if_due(obs);
        }
        // Each mode's controller runs on its own clock, from 0 when it took charge.
        let mut local = *obs;
        local.time = obs.time - self.clock_start;
        match &mut self.in_charge {
            InCharge::Walk(c) => c.update(&local),
            InCharge::Slide(c) => c.update(&local),
            InCharge::Manoeuvre(c, _) => c.update(&local),
        }
    }

    fn measuring(&self) -> bool {
        self.in_charge().measuring()
    }

    fn mpc_stats(&self) -> Option<MpcStats> {
        self.in_charge().mpc_stats()
    }

    fn telemetry(&self) -> Telemetry {
        self.in_charge().telemetry()
    }
}
