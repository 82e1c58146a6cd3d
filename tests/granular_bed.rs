//! Bulk checks of the granular model: a released block of gravel settles into a heap at an
//! angle of repose in the documented range, its energy only ever decays, and a robot lifted clear of a bed moves
//! exactly as a free body (no spurious forces).

use glissade::granular::bed::{BedSpec, SETTLING_STEP_FRACTION, generate};
use glissade::granular::bed_tiles::{self, end_strip, join_tiles, tile_count, tile_spec};
use glissade::granular::bed_wings::{SEAM_BAND_DIAMETERS, add_wings, period, seam};
use glissade::granular::replay::{JointTrajectory, Replay, ReplaySettings};
use glissade::granular::{Container, GranularSystem};
use glissade::model::composite::composite_body;
use glissade::model::{NUM_JOINTS, RobotModel};
use glissade::study::granular_run::STUDY_TIME_STEP_FRACTION;
use nalgebra::Vector3;

const LUNAR_G: f64 = 1.62;

/// A settled block of 10 mm gravel, 16 x 16 cm and 8 cm deep (a bed generated in a box
/// of that size), set free in the middle of a 1 m steel floor, at the study's DEM step. A
/// dense block this squat (aspect ratio 0.5) keeps its core and leaves flanks at the angle
/// of repose.
fn released_block() -> GranularSystem {
    let side = 0.16;
    let spec = BedSpec {
        slope_deg: 0.0,
        length: side,
        width: side,
        depth: 0.08,
        particle_diameter: 0.01,
        time_step_fraction: STUDY_TIME_STEP_FRACTION,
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

/// Solid volume fraction of the particles of `p` whose centres lie in the box `lo..hi`.
fn solid_fraction(p: &glissade::granular::Particles, lo: Vector3<f64>, hi: Vector3<f64>) -> f64 {
    let solid: f64 = (0..p.len())
        .filter(|&i| (0..3).all(|k| p.position[i][k] > lo[k] && p.position[i][k] < hi[k]))
        .map(|i| 4.0 / 3.0 * std::f64::consts::PI * p.radius[i].powi(3))
        .sum();
    solid / (hi - lo).product()
}

/// Long on purpose: the widened bed's make-up, its seams and its rest, on one costly bed.
#[test]
fn a_bed_with_wings_is_its_core_tiled_and_at_rest() {
    let core_spec = BedSpec {
        slope_deg: 20.0,
        length: 0.4,
        width: 0.3,
        depth: 0.05,
        particle_diameter: 0.01,
        ..BedSpec::default()
    };
    let spec = BedSpec {
        wings: true,
        ..core_spec
    };
    let core = generate(&core_spec, &mut |_| {}).expect("core");
    let wide = add_wings(&spec, &core, &mut |_| {});
    let d = spec.particle_diameter;
    let (seam, period) = (seam(&spec), period(&spec));
    let band = SEAM_BAND_DIAMETERS * d;
    // 0.3 m settled, a period of 0.25 m on each side (the wall strips are 2.5 diameters).
    assert!((spec.container().width - 0.8).abs() < 1e-12);
    // Away from the seams (frozen while they settled) the wide bed is the core, and each
    // wing the core shifted by one period, to the bit.
    let bits = |c: &Vector3<f64>| [c.x.to_bits(), c.y.to_bits(), c.z.to_bits()];
    let present: std::collections::HashSet<[u64; 3]> =
        wide.particles.position.iter().map(bits).collect();
    let mut copies = 0;
    for c in &core.particles.position {
        for shift in [-period, 0.0, period] {
            let y = c.y + shift;
            // The middle copy ends at the seams; a wing starts at its seam.
            let inside = if shift == 0.0 {
                c.y.abs() <= seam
            } else {
                y.signum() == shift.signum() && y.abs() >= seam
            };
            if inside && (y.abs() - seam).abs() > band {
                let moved = Vector3::new(c.x, y, c.z);
                assert!(
                    present.contains(&bits(&moved)),
                    "{moved:?} is not in the wide bed"
                );
                copies += 1;
            }
        }
    }
    eprintln!(
        "wings: core {}, wide {} particles, {copies} copied away from the seams",
        core.particles.len(),
        wide.particles.len()
    );
    // The seams are bulk: the packing within a diameter of each is the middle's.
    let (x0, x1, z0, z1) = (
        0.2 * spec.length,
        0.8 * spec.length,
        d,
        spec.depth - 2.0 * d,
    );
    let fraction = |y: f64| {
        solid_fraction(
            &wide.particles,
            Vector3::new(x0, y - 1.5 * d, z0),
            Vector3::new(x1, y + 1.5 * d, z1),
        )
    };
    let bulk = fraction(0.0);
    for y in [-seam, seam] {
        let at_seam = fraction(y);
        eprintln!("packing: middle {bulk:.3}, seam at y = {y:+.3} {at_seam:.3}");
        assert!((at_seam - bulk).abs() < 0.1 * bulk, "{at_seam} vs {bulk}");
    }
    // At rest: set free everywhere for 0.03 s, the widened bed moves no more than its core
    // does (a bed on a 20 degree slope creeps a little at its surface).
    let (core_speed, core_drift) = free_drift(&core);
    let (wide_speed, wide_drift) = free_drift(&wide);
    eprintln!(
        "set free for 0.03 s: core mean speed {core_speed:.2e} m/s, largest move {core_drift:.2e} m; \
         wide {wide_speed:.2e} m/s, {wide_drift:.2e} m"
    );
    assert!(wide_speed < 1e-3, "mean speed {wide_speed} m/s");
    assert!(
        wide_drift < (2.0 * core_drift).max(0.05 * d),
        "a particle moved {wide_drift} m (core: {core_drift} m)"
    );
}

/// A bed is poured and settled at a coarser step than the replays take
/// (`SETTLING_STEP_FRACTION`), and rests at theirs: set free at the replays' step, it
/// neither jumps (its contacts' overlaps hold its weight whatever the step) nor creeps on.
#[test]
fn a_bed_settled_at_the_coarse_step_is_at_rest_at_the_replays_step() {
    let spec = BedSpec {
        slope_deg: 20.0,
        length: 0.4,
        width: 0.3,
        depth: 0.06,
        time_step_fraction: STUDY_TIME_STEP_FRACTION,
        ..BedSpec::default()
    };
    assert!(spec.time_step_fraction < SETTLING_STEP_FRACTION);
    let ratio = spec.settling_time_step() / spec.time_step();
    assert!((ratio - SETTLING_STEP_FRACTION / spec.time_step_fraction).abs() < 1e-12);
    let coarse = BedSpec {
        time_step_fraction: SETTLING_STEP_FRACTION,
        ..spec
    };
    assert_eq!(coarse.settling_time_step(), coarse.time_step());
    let bed = generate(&spec, &mut |_| {}).expect("bed");
    assert_eq!(spec.system(bed.particles.clone()).dt, spec.time_step());
    let (speed, drift) = free_drift(&bed);
    eprintln!(
        "{} particles; set free for 0.03 s: mean speed {speed:.2e} m/s, largest move {drift:.2e} m",
        bed.particles.len()
    );
    assert!(speed < 1e-3, "mean speed {speed} m/s");
    assert!(
        drift < 0.05 * spec.particle_diameter,
        "a particle moved {drift} m"
    );
}

/// The largest move of any particle, and the mean speed, of `bed` set free everywhere for
/// 0.03 s.
fn free_drift(bed: &glissade::granular::bed::Bed) -> (f64, f64) {
    let mut sys = bed.spec.system(bed.particles.clone());
    for _ in 0..(0.03 / sys.dt) as usize {
        sys.step();
    }
    let p = &sys.particles;
    let mean_speed = p.velocity.iter().map(|v| v.norm()).sum::<f64>() / p.len() as f64;
    let drift = (0..p.len())
        .map(|i| (p.position[i] - bed.particles.position[i]).norm())
        .fold(0.0, f64::max);
    (mean_speed, drift)
}

/// The mean top of the particles of `bed`'s top layer (tops within a diameter of its depth)
/// whose centres lie in the middle 60 % of its width at an `x` that `at` selects, m.
fn surface(bed: &glissade::granular::bed::Bed, at: impl Fn(f64) -> bool) -> f64 {
    let (s, p) = (&bed.spec, &bed.particles);
    let tops: Vec<f64> = (0..p.len())
        .filter(|&i| at(p.position[i].x) && p.position[i].y.abs() < 0.3 * s.width)
        .map(|i| p.position[i].z + p.radius[i])
        .filter(|&top| top > s.depth - s.particle_diameter)
        .collect();
    tops.iter().sum::<f64>() / tops.len() as f64
}

/// Long on purpose: the tiled bed's make-up, its seams and its rest, on one costly bed.
#[test]
fn a_bed_of_tiles_is_its_tile_repeated_and_at_rest() {
    // A 2 m bed of 10 mm gravel at 20 degrees from tiles of at most 1.2 m: two tiles of
    // 1.2 m (each end strip 0.2 m), joined 1 m from the uphill wall.
    let spec = BedSpec {
        slope_deg: 20.0,
        length: 2.0,
        width: 0.15,
        depth: 0.05,
        particle_diameter: 0.01,
        tile_length: Some(1.2),
        ..BedSpec::default()
    };
    assert_eq!(tile_count(&spec), 2);
    let tile = generate(&tile_spec(&spec), &mut |_| {}).expect("tile");
    assert!((tile.spec.length - 1.2).abs() < 1e-12);
    let long = join_tiles(&spec, &tile, &mut |_| {});
    let d = spec.particle_diameter;
    let seam = bed_tiles::seams(&spec)[0];
    let period = bed_tiles::period(&spec);
    assert!((seam - 1.0).abs() < 1e-12 && (period - 0.8).abs() < 1e-12);
    let band = SEAM_BAND_DIAMETERS * d;
    // Away from the seam (frozen while it settled) the long bed is the tile up to the
    // seam, and the tile shifted by one period beyond it, to the bit.
    let bits = |c: &Vector3<f64>| [c.x.to_bits(), c.y.to_bits(), c.z.to_bits()];
    let present: std::collections::HashSet<[u64; 3]> =
        long.particles.position.iter().map(bits).collect();
    let mut copies = 0;
    for c in &tile.particles.position {
        for (shift, inside) in [(0.0, c.x <= seam), (period, c.x + period >= seam)] {
            let x = c.x + shift;
            if inside && (x - seam).abs() > band {
                let moved = Vector3::new(x, c.y, c.z);
                assert!(
                    present.contains(&bits(&moved)),
                    "{moved:?} is not in the bed"
                );
                copies += 1;
            }
        }
    }
    eprintln!(
        "tiles: tile {}, bed {} particles, {copies} copied away from the seam",
        tile.particles.len(),
        long.particles.len()
    );
    // The end strips are left out of the copies: the bed holds fewer particles than two
    // tiles, by about the two strips' share.
    let strips = 2.0 * end_strip(&spec) / tile.spec.length;
    let ratio = long.particles.len() as f64 / (2 * tile.particles.len()) as f64;
    assert!((ratio - (1.0 - 0.5 * strips)).abs() < 0.03, "{ratio}");
    // The seam is bulk: the packing within 1.5 diameters of it is the middle of a tile's.
    let (y0, y1, z0, z1) = (-0.3 * spec.width, 0.3 * spec.width, d, spec.depth - 2.0 * d);
    let fraction = |x: f64, bed: &glissade::granular::bed::Bed| {
        solid_fraction(
            &bed.particles,
            Vector3::new(x - 1.5 * d, y0, z0),
            Vector3::new(x + 1.5 * d, y1, z1),
        )
    };
    let bulk = (fraction(0.5, &long) + fraction(1.5, &long)) / 2.0;
    let at_seam = fraction(seam, &long);
    eprintln!("packing: in the tiles {bulk:.3}, at the seam {at_seam:.3}");
    assert!((at_seam - bulk).abs() < 0.1 * bulk, "{at_seam} vs {bulk}");
    // No groove: the surface (the mean top of the particles in the top layer) within 1.5
    // diameters of the seam is the tiles' to within 0.05 diameters (0.9 mm lower without
    // the top-up: 0.09 diameters).
    let (seam_top, tiles_top) = (
        surface(&long, |x| (x - seam).abs() < 1.5 * d),
        surface(&long, |x| (x - seam).abs() > 4.0 * SEAM_BAND_DIAMETERS * d),
    );
    eprintln!("surface: in the tiles {tiles_top:.4} m, at the seam {seam_top:.4} m");
    assert!(
        (seam_top - tiles_top).abs() < 0.05 * d,
        "{seam_top} vs {tiles_top}"
    );
    // The seam's top-up is levelled: nothing stands above the bed, as nothing in the tile
    // does.
    let highest = |bed: &glissade::granular::bed::Bed| {
        let p = &bed.particles;
        (0..p.len())
            .map(|i| p.position[i].z + p.radius[i])
            .fold(0.0, f64::max)
    };
    let (tile_high, long_high) = (highest(&tile), highest(&long));
    eprintln!("highest top: tile {tile_high:.4} m, bed {long_high:.4} m");
    assert!(long_high <= tile_high.max(spec.depth) + 1e-9, "{long_high}");
    // At rest: set free everywhere for 0.03 s, the long bed moves no more than its tile
    // does (a bed on a 20 degree slope creeps a little at its surface).
    let (tile_speed, tile_drift) = free_drift(&tile);
    let (long_speed, long_drift) = free_drift(&long);
    eprintln!(
        "set free for 0.03 s: tile mean speed {tile_speed:.2e} m/s, largest move {tile_drift:.2e} m; \
         long bed {long_speed:.2e} m/s, {long_drift:.2e} m"
    );
    assert!(long_speed < 1e-3, "mean speed {long_speed} m/s");
    assert!(
        long_drift < (2.0 * tile_drift).max(0.05 * d),
        "a particle moved {long_drift} m (tile: {tile_drift} m)"
    );
}
