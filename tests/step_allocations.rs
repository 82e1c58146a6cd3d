//! The physics step allocates nothing once the scene is settled (issue #14, rapier patch
//! item 7): the world under the real controllers, the walker at 1 substep and the slider at
//! 2 (the modes' defaults) and 4, on tilted lunar ramps, and the slider on lunar regolith
//! (the soil's contact reuses its node buffers). Only the steps are counted; the
//! controllers run between them, outside the count.
//!
//! On a tilted ramp the ramp box's bounding box holds the whole robot, so every link's pair
//! with the ground lives from the first step on and only its contact points come and go. On
//! level ground the pairs themselves come and go as the legs move, and a new pair allocates
//! its contact manifold (rapier's narrow phase): that is an event of the scene, not a cost
//! of every step, and it is not what this test holds.

use std::alloc::System;

use glissade::control::Controller;
use glissade::model::{Mode, RobotModel, Scenario, ScenarioConfig, TerrainKind};
use glissade::sim::World;
use glissade::study::rigid_run::prepare;
use glissade::study::run_config::ControllerParams;
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Steps before counting: the stand-up or the first thrust cycles, every buffer grown.
const WARM_UP_STEPS: usize = 3000;
/// Steps counted: a walking gait cycle and more, two sliding thrust cycles.
const COUNTED_STEPS: usize = 2000;

/// Allocations and reallocations made inside `World::step` over `COUNTED_STEPS` steps of
/// `mode` on `slope_deg`, after `WARM_UP_STEPS` uncounted ones.
fn allocations_in_steps(
    mode: Mode,
    slope_deg: f64,
    substeps: usize,
    terrain: TerrainKind,
) -> usize {
    let model = RobotModel::aliengo().expect("model");
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg,
        substeps,
        seed: 3,
        terrain,
        ..ScenarioConfig::default()
    })
    .expect("scenario");
    let (mut controller, start) =
        prepare(&model, &scenario, &ControllerParams::default(), mode).expect("controller");
    let mut world = World::new(&model, &scenario, &start).expect("world");
    let mut allocations = 0;
    for step in 0..WARM_UP_STEPS + COUNTED_STEPS {
        let torques = controller.update(&world.observe());
        world.apply(&torques);
        let region = Region::new(GLOBAL);
        world.step();
        let change = region.change();
        if step >= WARM_UP_STEPS {
            allocations += change.allocations + change.reallocations;
        }
    }
    // The counted steps were real ones: the state did not diverge.
    let base = world.observe().base;
    assert!(
        base.position.iter().all(|x| x.is_finite()),
        "{mode:?} on {slope_deg} degrees: the state diverged"
    );
    allocations
}

#[test]
fn a_settled_step_allocates_nothing() {
    for (mode, slope_deg, substeps, terrain) in [
        (Mode::Walk, 20.0, 1, TerrainKind::Rigid),
        (Mode::Slide, 35.0, 2, TerrainKind::Rigid),
        (Mode::Slide, 10.0, 4, TerrainKind::Rigid),
        // The belly pressing lunar regolith: the soil's contact keeps its buffers.
        (Mode::Slide, 10.0, 2, TerrainKind::Regolith),
    ] {
        let allocations = allocations_in_steps(mode, slope_deg, substeps, terrain);
        println!(
            "{mode:?} on {terrain:?}, {slope_deg} degrees, {substeps} substeps: {allocations} allocations in {COUNTED_STEPS} steps"
        );
        assert_eq!(
            allocations, 0,
            "{mode:?} on {terrain:?}, {slope_deg} degrees at {substeps} substeps: {allocations} allocations in {COUNTED_STEPS} steps"
        );
    }
}
