//! The regolith model against its hand calculations (`shared/notes/regolith.md`, lunar set,
//! robot weight 25 kg x 1.625): a plate pressed by the shell's load sinks as Bekker-Wong
//! says (2 %), a sphere foot as the spherical-cap formula says (10 %), a stance foot on a
//! slope creeps as Janosi says, and the shell slides with the closed-form acceleration.
//! Each body is a rigid point mass in the terrain frame (the simulator's rigid-body
//! dynamics are not under test), integrated semi-implicitly at Chrono's 0.5 ms.

use glissade::regolith::{
    BodyPose, ContactShape, Cuboid, Interface, SoilParams, SoilPreset, Sphere, Terrain, TerrainGrid,
};
use nalgebra::{Vector2, Vector3};

const G: f64 = 1.625;
const DT: f64 = 5e-4;
/// The leg's damping of a stance pad, N s/m: about critical on the pad's initial shear
/// stiffness (A tau_max / K = 20.3 N x 0.7 / 0.0178 m = 800 N/m) for its 12.7 kg.
const LEG_DAMPING: f64 = 200.0;

fn lunar() -> SoilParams {
    SoilParams::preset(SoilPreset::Lunar)
}

fn terrain(cell: f64, half_size: f64) -> Terrain {
    let n = (2.0 * half_size / cell).round() as usize;
    Terrain::new(
        TerrainGrid {
            origin: Vector2::new(-half_size, -half_size),
            cell,
            nx: n,
            ny: n,
        },
        lunar(),
    )
    .expect("valid terrain")
}

/// A body of `mass` under gravity `gravity` (terrain frame; its weight put on over the
/// first second, so that the body is pressed quasi-statically: dropped onto a plastic
/// ground it would sink deeper than its static load does), pushed by `extra` (N), moving
/// only along the axes `free` (x, y, z), from `start` for `seconds`; returns its final pose.
#[allow(clippy::too_many_arguments)]
fn settle(
    terrain: &mut Terrain,
    shape: &dyn ContactShape,
    interface: &Interface,
    mass: f64,
    gravity: Vector3<f64>,
    extra: &dyn Fn(f64, &BodyPose) -> Vector3<f64>,
    free: [bool; 3],
    start: BodyPose,
    seconds: f64,
) -> BodyPose {
    let mut pose = start;
    let mut t = 0.0;
    while t < seconds {
        let contact = terrain.contact(shape, &pose, interface, DT);
        let force = contact.force + mass * gravity * t.min(1.0) + extra(t, &pose);
        for k in 0..3 {
            if free[k] {
                pose.velocity[k] += force[k] / mass * DT;
            } else {
                pose.velocity[k] = 0.0;
            }
        }
        pose.position += pose.velocity * DT;
        t += DT;
    }
    pose
}

fn plate() -> Cuboid {
    // 0.40 x 0.10 m: the shell's length and a patch width b = 2A/L = 0.08 m.
    Cuboid {
        half_extents: Vector3::new(0.2, 0.05, 0.02),
    }
}

#[test]
fn a_plate_pressed_by_the_shells_load_sinks_as_bekker_wong_says() {
    let soil = lunar();
    let weight = 25.0 * G;
    for slope_deg in [0.0f64, 20.0] {
        let slope = slope_deg.to_radians();
        let mut ground = terrain(0.005, 0.4);
        // The plate's normal load: its weight's component along the normal; held along the
        // slope (only the pressure-sinkage law is under test here).
        let gravity = Vector3::new(G * slope.sin(), 0.0, -G * slope.cos());
        let start = BodyPose::at_rest(Vector3::new(0.0, 0.0, 0.02));
        let end = settle(
            &mut ground,
            &plate(),
            &soil.soil_interface(),
            25.0,
            gravity,
            &|_, _| Vector3::zeros(),
            [false, false, true],
            start,
            2.0,
        );
        let sinkage = 0.02 - end.position.z;
        let pressure = weight * slope.cos() / 0.04;
        let expected = pressure / (soil.k_c / 0.08 + soil.k_phi);
        println!(
            "{slope_deg} deg: sinkage {:.4} mm, Bekker-Wong {:.4} mm",
            1e3 * sinkage,
            1e3 * expected
        );
        assert!(
            (sinkage / expected - 1.0).abs() < 0.02,
            "{slope_deg} deg: {sinkage} m against {expected} m"
        );
        assert!(end.velocity.z.abs() < 1e-5, "at rest");
    }
}

/// The sinkage z at which a sphere of radius r carries `load` by the spherical-cap formula
/// F = k pi z^2 (r - z/3), k = k_phi + k_c / a with a = sqrt(2 r z - z^2) (bisection).
fn cap_sinkage(soil: &SoilParams, r: f64, load: f64) -> f64 {
    let force = |z: f64| {
        let a = (2.0 * r * z - z * z).sqrt();
        (soil.k_phi + soil.k_c / a) * std::f64::consts::PI * z * z * (r - z / 3.0)
    };
    let (mut lo, mut hi) = (1e-9, r);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if force(mid) < load {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn a_sphere_foot_sinks_as_the_spherical_cap_formula_says() {
    let soil = lunar();
    let foot = Sphere { radius: 0.0265 };
    let weight = 25.0 * G;
    for (what, load) in [("a quarter", 0.25 * weight), ("half", 0.5 * weight)] {
        let mut ground = terrain(0.001, 0.06);
        let start = BodyPose::at_rest(Vector3::new(0.0, 0.0, foot.radius));
        let end = settle(
            &mut ground,
            &foot,
            &soil.soil_interface(),
            load / G,
            Vector3::new(0.0, 0.0, -G),
            &|_, _| Vector3::zeros(),
            [false, false, true],
            start,
            3.0,
        );
        let sinkage = foot.radius - end.position.z;
        let expected = cap_sinkage(&soil, foot.radius, load);
        println!(
            "{what} of the weight ({load:.1} N): sinkage {:.2} mm, cap formula {:.2} mm",
            1e3 * sinkage,
            1e3 * expected
        );
        assert!(
            (sinkage / expected - 1.0).abs() < 0.10,
            "{what}: {sinkage} m against {expected} m"
        );
    }
}

/// The creep of a flat foot pad (10 x 10 cm) under half the robot's weight (a trot's stance
/// pair) on a slope: N = W cos a into the ground, then T = W sin a along it, put on slowly
/// (over 8 s: the pad on its shear spring swings with a period of about 0.8 s, and an
/// overshoot mobilises more slip than the static load would). `grid_half` is the half side
/// of the grid, centred under the pad, and `cell` its cell. Returns the creep and Janosi's.
fn creep(slope_deg: f64, grid_half: f64, cell: f64) -> (f64, f64) {
    let soil = lunar();
    let interface = soil.soil_interface();
    let foot = Cuboid {
        half_extents: Vector3::new(0.05, 0.05, 0.01),
    };
    let load = 0.5 * 25.0 * G;
    let slope = slope_deg.to_radians();
    let mut ground = terrain(cell, grid_half);
    let normal_gravity = Vector3::new(0.0, 0.0, -G * slope.cos());
    let sunk = settle(
        &mut ground,
        &foot,
        &interface,
        load / G,
        normal_gravity,
        &|_, _| Vector3::zeros(),
        [false, false, true],
        BodyPose::at_rest(Vector3::new(0.0, 0.0, foot.half_extents.z)),
        2.0,
    );
    let tangential = load * slope.sin();
    let end = settle(
        &mut ground,
        &foot,
        &interface,
        load / G,
        normal_gravity,
        // The weight is already on (settle ramps it again from 0: start it at full); the
        // leg damps the pad critically on its shear spring (no effect on where it comes to
        // rest; undamped, it swings, and each swing ratchets it further, loading being
        // softer than unloading).
        &|t, pose| {
            Vector3::new(
                tangential * (t / 8.0).min(1.0) - LEG_DAMPING * pose.velocity.x,
                0.0,
                -load * slope.cos() * (1.0 - t.min(1.0)),
            )
        },
        [true, false, true],
        sunk,
        20.0,
    );
    // The pad holds: at rest, and drifting no further.
    assert!(
        end.velocity.x.abs() < 1e-4,
        "the pad holds: {} m/s",
        end.velocity.x
    );
    let later = settle(
        &mut ground,
        &foot,
        &interface,
        load / G,
        normal_gravity,
        &|t, pose| {
            Vector3::new(
                tangential - LEG_DAMPING * pose.velocity.x,
                0.0,
                -load * slope.cos() * (1.0 - t.min(1.0)),
            )
        },
        [true, false, true],
        end,
        3.0,
    );
    assert!(
        (later.position.x - end.position.x).abs() < 1e-4,
        "drifted from {} to {} m",
        end.position.x,
        later.position.x
    );
    // Over the patch: T = (1 - exp(-j / K)) (c A + N tan(phi)), the pad moving rigidly.
    let contact = ground.contact(&foot, &end, &interface, 0.0);
    let strength = interface.cohesion * contact.area + load * slope.cos() * interface.friction;
    let janosi = -interface.shear_modulus * (1.0 - tangential / strength).ln();
    (end.position.x, janosi)
}

#[test]
fn a_stance_foot_on_a_slope_creeps_as_janosi_says_and_then_holds() {
    for slope_deg in [10.0f64, 20.0, 30.0] {
        // The grid under the middle of the pad only (2 x 2 cm): every node stays under it
        // through a creep of up to 4 cm, as Janosi's law assumes, so the model's creep is
        // the law's.
        let (under, janosi) = creep(slope_deg, 0.01, 0.001);
        // A wide grid: the whole pad carries the load (its cohesion term is 25 times
        // larger); it meets fresh ground at its front and leaves its rear, which can only
        // add slip.
        let (wide, janosi_wide) = creep(slope_deg, 0.12, 0.002);
        println!(
            "{slope_deg} deg: creep {:.2} cm against Janosi's {:.2} cm (nodes under the pad); {:.2} cm against {:.2} cm (wide ground)",
            1e2 * under,
            1e2 * janosi,
            1e2 * wide,
            1e2 * janosi_wide
        );
        assert!(
            (under / janosi - 1.0).abs() < 0.03,
            "{slope_deg} deg: {under} m against {janosi} m"
        );
        assert!(
            wide >= 0.99 * janosi_wide && wide < 1.5 * janosi_wide,
            "{slope_deg} deg: {wide} m on wide ground against {janosi_wide} m"
        );
    }
}

#[test]
fn the_shell_slides_with_the_closed_form_acceleration() {
    // Interface friction mu_i = 0.4, no adhesion, the lunar soil's K: on 30 degrees the
    // shell (0.40 m long) accelerates at g (sin a - mu_i cos a (1 - (K/L)(1 - exp(-L/K)))),
    // the bracket the mean of Janosi's mobilisation along a shell whose front meets fresh
    // ground.
    let soil = lunar();
    let interface = Interface {
        cohesion: 0.0,
        friction: 0.4,
        shear_modulus: soil.shear_modulus,
    };
    let slope = 30f64.to_radians();
    let n = Vector2::new(1200usize, 60usize);
    let cell = 0.005;
    let mut ground = Terrain::new(
        TerrainGrid {
            origin: Vector2::new(-0.5, -0.15),
            cell,
            nx: n.x,
            ny: n.y,
        },
        soil,
    )
    .expect("valid");
    let gravity = Vector3::new(G * slope.sin(), 0.0, -G * slope.cos());
    let start = BodyPose {
        velocity: Vector3::new(0.3, 0.0, 0.0),
        ..BodyPose::at_rest(Vector3::new(0.0, 0.0, 0.02))
    };
    // Past the first shell length (every node under it met by the front), measure.
    let mut pose = start;
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let mut t = 0.0;
    while pose.position.x < 4.5 {
        let contact = ground.contact(&plate(), &pose, &interface, DT);
        let force = contact.force + 25.0 * gravity;
        pose.velocity.x += force.x / 25.0 * DT;
        pose.velocity.z += force.z / 25.0 * DT;
        pose.position += pose.velocity * DT;
        t += DT;
        if pose.position.x > 1.0 {
            samples.push((t, pose.velocity.x));
        }
    }
    let (t0, v0) = samples[0];
    let (t1, v1) = samples[samples.len() - 1];
    let measured = (v1 - v0) / (t1 - t0);
    let (k, l) = (interface.shear_modulus, 0.4);
    let mobilised = 1.0 - (k / l) * (1.0 - (-l / k).exp());
    let expected = G * (slope.sin() - interface.friction * slope.cos() * mobilised);
    println!(
        "sliding at 30 deg: {measured:.5} m/s^2, closed form {expected:.5} m/s^2 (mobilised {mobilised:.4})"
    );
    assert!(
        (measured / expected - 1.0).abs() < 0.01,
        "{measured} m/s^2 against {expected} m/s^2"
    );
}
