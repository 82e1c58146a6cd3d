//! Bulk checks of the granular model: a released block of gravel settles into a heap at an
//! angle of repose in the documented range, its energy only ever decays, and a robot lifted clear of a bed moves
//! exactly as a free body (no spurious forces).

use glissade::granular::bed::{BedSpec, generate};
use glissade::granular::replay::{JointTrajectory, Replay, ReplaySettings};
use glissade::granular::{Container, GranularSystem};
use glissade::model::composite::composite_body;
use glissade::model::{NUM_JOINTS, RobotModel};
use nalgebra::Vector3;

const LUNAR_G: f64 = 1.62;

/// A settled block of 10 mm gravel, 16 x 16 cm and 8 cm deep (a bed generated in a box
/// of that size), set free in the middle of a 1 m steel floor. A dense block this squat
/// (aspect ratio 0.5) keeps its core and leaves flanks at the angle of repose.
fn released_block() -> GranularSystem {
    let side = 0.16;
    let spec = BedSpec {
        slope_deg: 0.0,
        length: side,
        width: side,
        depth: 0.08,
        particle_diameter: 0.01,
        ..BedSpec::default()
    };
    let bed = generate(&spec, &mut |_| {}).expect("block");
    let mut particles = bed.particles;
    for c in particles.position.iter_mut() {
        c.x += 0.5 - 0.5 * side;
    }
    let mut sys = spec.system(particles);
    sys.container = Container {
        length: 1.0,
        width: 1.0,
    };
    sys
}

fn mechanical_energy(sys: &GranularSystem) -> f64 {
    let p = &sys.particles;
    p.kinetic_energy()
        + (0..p.len())
            .map(|i| p.mass[i] * LUNAR_G * p.position[i].z)
            .sum::<f64>()
}

/// Mean slope of the two flanks of the heap: the top of the particles in 1 cm bins along x
/// within 3 cm of the centre line, a straight line fitted on each side through the bins
/// between 20 % and 80 % of the peak height.
fn repose_angle_deg(sys: &GranularSystem) -> f64 {
    let p = &sys.particles;
    let bin = 0.01;
    let mut top = vec![0.0f64; 100];
    for i in 0..p.len() {
        if p.position[i].y.abs() > 0.03 {
            continue;
        }
        let b = (p.position[i].x / bin) as usize;
        if b < top.len() {
            top[b] = top[b].max(p.position[i].z + p.radius[i]);
        }
    }
    let peak = top.iter().copied().fold(0.0, f64::max);
    let crest = top.iter().position(|&h| h == peak).unwrap_or(50);
    let fit = |bins: Vec<usize>| -> f64 {
        let points: Vec<(f64, f64)> = bins
            .into_iter()
            .filter(|&b| top[b] > 0.2 * peak && top[b] < 0.8 * peak)
            .map(|b| ((b as f64 + 0.5) * bin, top[b]))
            .collect();
        let n = points.len() as f64;
        let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
        let my = points.iter().map(|p| p.1).sum::<f64>() / n;
        let slope = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        slope.abs().atan().to_degrees()
    };
    0.5 * (fit((0..crest).collect()) + fit((crest..top.len()).collect()))
}

#[test]
fn a_collapsed_column_rests_at_the_angle_of_repose_of_gravel_and_its_energy_only_decays() {
    let mut sys = released_block();
    let mut energies = Vec::new();
    let mut peak_kinetic: f64 = 0.0;
    let sample = (0.05 / sys.dt) as usize;
    let steps = (3.0 / sys.dt) as usize;
    for k in 0..steps {
        sys.step();
        if k % sample == 0 {
            energies.push((mechanical_energy(&sys), sys.particles.kinetic_energy()));
            peak_kinetic = peak_kinetic.max(sys.particles.kinetic_energy());
        }
    }
    // Energy bookkeeping: gravity's work turns into motion and is dissipated, never made.
    // (Elastic energy stored in contacts is left out; it is below 1 % of the peak motion.)
    for w in energies.windows(2) {
        assert!(
            w[1].0 <= w[0].0 + 0.01 * peak_kinetic,
            "mechanical energy grew from {} to {} J",
            w[0].0,
            w[1].0
        );
    }
    let final_kinetic = energies.last().map_or(f64::INFINITY, |e| e.1);
    assert!(
        final_kinetic < 1e-3 * peak_kinetic,
        "still moving: {final_kinetic} J of a {peak_kinetic} J peak"
    );
    let angle = repose_angle_deg(&sys);
    // Spheres without rolling resistance spread to one or two layers (about 5 degrees);
    // rolling resistance 0.3 stands in for the gravel's angularity. Sphere DEM with type C
    // rolling rests at 20-40 degrees for mu 0.5-0.6 and mu_r 0.1-0.3, below angular
    // gravel's 30-45 (README, "Granular terrain"); the measured figure is quoted there.
    eprintln!(
        "angle of repose {angle:.1} degrees, {} particles",
        sys.particles.len()
    );
    assert!(
        (20.0..=40.0).contains(&angle),
        "angle of repose {angle} degrees"
    );
}

/// Long on purpose: every property is checked on one costly replay.
#[test]
fn a_robot_lifted_clear_of_the_bed_moves_as_a_free_body() {
    let model = RobotModel::aliengo().expect("model");
    let spec = BedSpec {
        length: 1.5,
        width: 1.0,
        depth: 0.06,
        particle_diameter: 0.02,
        ..BedSpec::default()
    };
    let bed = generate(&spec, &mut |_| {}).expect("bed");
    // Legs swinging through a wide stroke for 0.4 s.
    let dt = 1e-3;
    let mut trajectory = JointTrajectory::default();
    for k in 0..400 {
        let t = k as f64 * dt;
        let w = 2.0 * std::f64::consts::PI * 2.5;
        let q: [f64; NUM_JOINTS] =
            std::array::from_fn(|i| [0.0, 0.9, -1.8][i % 3] + 0.4 * (w * t + i as f64).sin());
        let qdot: [f64; NUM_JOINTS] = std::array::from_fn(|i| 0.4 * w * (w * t + i as f64).cos());
        trajectory.time.push(t);
        trajectory.q.push(q);
        trajectory.qdot.push(qdot);
    }
    let settings = ReplaySettings {
        settle_time: 0.0,
        start_x: 0.6,
        ..ReplaySettings::default()
    };
    let replay = Replay::new(&model, &bed, trajectory.q[0], &settings, 0.5).expect("replay");
    let g = replay.system().gravity;
    let com = |s: &glissade::granular::replay::ReplaySample| {
        s.base_position + s.base_orientation * composite_body(&model, &s.q).com
    };
    let outcome = replay.run(&trajectory, &settings, &mut |_| {});
    assert_eq!(
        outcome.end,
        glissade::granular::replay::ReplayEnd::Completed
    );
    assert_eq!(outcome.samples.len(), trajectory.time.len());
    for s in &outcome.samples {
        assert_eq!(s.torso_force, Vector3::zeros());
        assert!(s.foot_force.iter().all(|f| *f == Vector3::zeros()));
    }
    // The robot starts at rest (zero momentum): its centre of mass falls on the parabola
    // c0 + g t^2 / 2, whatever the legs do (within the step's g dt t of the discrete
    // integration, 1e-4 m here).
    let first = &outcome.samples[0];
    let last = outcome.samples.last().expect("samples");
    let t = last.time - first.time;
    let predicted = com(first) + 0.5 * g * t * t;
    assert!(
        (com(last) - predicted).norm() < 2e-4,
        "centre of mass {} vs ballistic {}",
        com(last),
        predicted
    );
    // The trunk itself is thrown about by the legs (it is free, not held).
    let turned = first.base_orientation.angle_to(&last.base_orientation);
    assert!(
        turned > 1e-3,
        "trunk orientation did not react to the legs ({turned} rad)"
    );
    assert!(
        outcome.min_floor_clearance > 0.1,
        "{}",
        outcome.min_floor_clearance
    );
}
