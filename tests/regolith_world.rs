//! The regolith under the robot in the rapier world (`terrain = "regolith"`): lying on its
//! belly the shell carries the weight at rest and leaves its print; the walker trots on
//! level regolith with its feet sunk; the slider covers its 2 m down 20 degrees, closed loop;
//! on the soil fitted to the DEM gravel the belly slides on the fitted interface.

mod common;

use common::{folded_joints, run_holding, scenario};
use glissade::model::{Mode, RobotModel, SoilPreset, StartState, TerrainKind};
use glissade::sim::World;
use glissade::study::rigid_run::run_mode;
use glissade::study::run_config::ControllerParams;
use glissade::study::run_record::RunStatus;

#[test]
fn lying_on_level_regolith_the_shell_carries_the_weight_and_leaves_its_print() {
    let model = RobotModel::aliengo().expect("model");
    let s = scenario(|c| c.terrain = TerrainKind::Regolith);
    let start = StartState::on_ramp(0.0, model.shell_depth_below_trunk(), folded_joints());
    let mut world = World::new(&model, &s, &start).expect("world");
    run_holding(&mut world, &folded_joints(), 3.0);
    let obs = world.observe();
    let weight = world.robot_mass() * s.gravity();
    assert!(obs.belly.in_contact);
    assert!(
        (obs.belly.force.z / weight - 1.0).abs() < 0.02,
        "the belly carries {:.2} N of {weight:.2} N",
        obs.belly.force.z
    );
    assert!(
        obs.feet.iter().all(|f| !f.in_contact),
        "the folded legs are clear"
    );
    assert!(obs.base.linear_velocity.norm() < 1e-3, "at rest");
    let sinkage = model.shell_depth_below_trunk() - obs.base.position.z;
    let print = world.ground_depression(obs.base.position.x, 0.0);
    println!(
        "shell sinkage {:.2} mm, print under the trunk {:.2} mm",
        1e3 * sinkage,
        1e3 * print
    );
    assert!(sinkage > 1e-4 && sinkage < 0.01, "sank {sinkage} m");
    assert!(print > 0.5 * sinkage, "the footprint stays: {print} m");
}

#[test]
fn the_walker_trots_on_level_regolith_with_its_feet_sunk() {
    let model = RobotModel::aliengo().expect("model");
    let params = ControllerParams::default();
    let regolith = scenario(|c| {
        c.terrain = TerrainKind::Regolith;
        c.substeps = Mode::Walk.default_substeps();
    });
    let rigid = scenario(|c| c.substeps = Mode::Walk.default_substeps());
    let soft = run_mode(&model, &regolith, &params, Mode::Walk).expect("run");
    let hard = run_mode(&model, &rigid, &params, Mode::Walk).expect("run");
    let (soft, hard) = (&soft.record, &hard.record);
    println!(
        "walking 2 m on level ground: regolith CoT {:?} in {:.1} s, rigid CoT {:?} in {:.1} s",
        soft.cot, soft.duration_s, hard.cot, hard.duration_s
    );
    assert_eq!(soft.status, RunStatus::Ok, "{:?}", soft.failure);
    // Sinking feet cost the walker, never save it.
    assert!(soft.cot.expect("ok") > hard.cot.expect("ok"));
}

#[test]
fn the_slider_covers_its_distance_down_twenty_degrees_of_regolith() {
    let model = RobotModel::aliengo().expect("model");
    let s = scenario(|c| {
        c.terrain = TerrainKind::Regolith;
        c.slope_deg = 20.0;
    });
    let run = run_mode(&model, &s, &ControllerParams::default(), Mode::Slide).expect("run");
    let r = &run.record;
    println!(
        "sliding 2 m down 20 degrees of lunar regolith: CoT {:?}, {:.1} s",
        r.cot, r.duration_s
    );
    assert_eq!(r.status, RunStatus::Ok, "{:?}", r.failure);
    let on_belly = run.log.belly_contact.iter().filter(|&&c| c).count() as f64
        / run.log.belly_contact.len() as f64;
    assert!(on_belly > 0.75, "on its belly {on_belly:.2} of the time");
}

#[test]
fn the_walker_walks_down_twenty_degrees_of_regolith_and_the_slider_crosses_level_ground() {
    let model = RobotModel::aliengo().expect("model");
    let params = ControllerParams::default();
    let slope = scenario(|c| {
        c.terrain = TerrainKind::Regolith;
        c.slope_deg = 20.0;
        c.substeps = Mode::Walk.default_substeps();
    });
    let walk = run_mode(&model, &slope, &params, Mode::Walk).expect("run");
    let level = scenario(|c| c.terrain = TerrainKind::Regolith);
    let slide = run_mode(&model, &level, &params, Mode::Slide).expect("run");
    println!(
        "walking down 20 degrees of regolith: CoT {:?}; sliding on level regolith: CoT {:?} in {:.1} s",
        walk.record.cot, slide.record.cot, slide.record.duration_s
    );
    // The stance feet hold on the slope, and the front feet push off the level soil: a sunk
    // foot meets the soil ahead of it.
    assert_eq!(
        walk.record.status,
        RunStatus::Ok,
        "{:?}",
        walk.record.failure
    );
    assert_eq!(
        slide.record.status,
        RunStatus::Ok,
        "{:?}",
        slide.record.failure
    );
}

/// On `dem-gravel` the belly's interface is the DEM's steel on gravel, fitted by the
/// bevameter: the run's torso friction does not act (two friction values, one run to the
/// last bit), while on the lunar soil, whose shell interface is the run's mu_s, it does.
#[test]
fn on_dem_gravel_the_belly_slides_on_the_fitted_interface_not_on_the_runs_friction() {
    let model = RobotModel::aliengo().expect("model");
    let params = ControllerParams::default();
    let slide = |soil: SoilPreset, mu_s: f64| {
        let s = scenario(|c| {
            c.terrain = TerrainKind::Regolith;
            c.soil = soil;
            c.slope_deg = 20.0;
            c.mu_s = mu_s;
        });
        let run = run_mode(&model, &s, &params, Mode::Slide).expect("run");
        assert_eq!(run.record.status, RunStatus::Ok, "{:?}", run.record.failure);
        run.record.cot.expect("ok")
    };
    let gravel = (
        slide(SoilPreset::DemGravel, 0.4),
        slide(SoilPreset::DemGravel, 0.8),
    );
    let lunar = (slide(SoilPreset::Lunar, 0.4), slide(SoilPreset::Lunar, 0.8));
    println!("sliding down 20 degrees, mu_s 0.4 / 0.8: dem-gravel CoT {gravel:?}, lunar {lunar:?}");
    assert_eq!(gravel.0.to_bits(), gravel.1.to_bits());
    assert!(
        lunar.1 > lunar.0,
        "more torso friction costs the slider on lunar soil"
    );
}
