//! Single-particle checks of the DEM contact law against closed-form mechanics: a Hertz
//! impact on the steel floor, a sliding sphere that starts to roll, and a rolling sphere
//! stopped by rolling resistance.

use glissade::granular::{ContactLaw, Container, GranularSystem, Material, Particles, SurfacePair};
use glissade::study::granular_run::STUDY_TIME_STEP_FRACTION;
use nalgebra::Vector3;

const RADIUS: f64 = 0.005;
const LUNAR_G: f64 = 1.62;

fn gravel() -> Material {
    Material::GRAVEL.softened(1000.0)
}

fn steel() -> Material {
    Material::STEEL.softened(1000.0)
}

/// One particle over the middle of a 1 m box floor.
fn one_particle(
    wall: SurfacePair,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    dt: f64,
) -> GranularSystem {
    let mut particles = Particles::at_rest(&gravel(), vec![position], vec![RADIUS]);
    particles.velocity[0] = velocity;
    GranularSystem::new(
        particles,
        Container {
            length: 1.0,
            width: 1.0,
        },
        ContactLaw::new(&gravel(), &gravel(), SurfacePair::GRAVEL_GRAVEL),
        ContactLaw::new(&gravel(), &steel(), wall),
        Vector3::new(0.0, 0.0, -LUNAR_G),
        dt,
        0.3 * RADIUS,
    )
}

/// Hertz contact duration of an elastic impact at `speed`.
fn hertz_duration(mass: f64, effective_modulus: f64, speed: f64) -> f64 {
    2.868 * (mass * mass / (RADIUS * effective_modulus.powi(2) * speed)).powf(0.2)
}

/// Drops the particle at `speed` and returns (contact duration, impact speed, rebound speed).
fn impact(wall: SurfacePair, speed: f64, dt: f64) -> (f64, f64, f64) {
    let mut sys = one_particle(
        wall,
        Vector3::new(0.5, 0.0, RADIUS + 1e-5),
        Vector3::new(0.0, 0.0, -speed),
        dt,
    );
    let (mut start, mut v_in) = (None, 0.0);
    for _ in 0..1_000_000 {
        let before = sys.particles.velocity[0].z;
        let t = sys.time;
        sys.step();
        let touching = sys.particles.position[0].z < RADIUS;
        match start {
            None if touching => {
                start = Some(t);
                v_in = -before;
            }
            Some(t0) if !touching => return (sys.time - t0, v_in, sys.particles.velocity[0].z),
            _ => {}
        }
    }
    panic!("the particle never left the floor");
}

#[test]
fn drop_on_the_floor_lasts_as_hertz_says_and_rebounds_with_the_restitution() {
    let elastic = SurfacePair {
        restitution: 1.0,
        ..SurfacePair::GRAVEL_STEEL
    };
    let e_star = glissade::granular::material::PairModuli::of(&gravel(), &steel()).youngs;
    let mass = Particles::at_rest(&gravel(), vec![Vector3::zeros()], vec![RADIUS]).mass[0];
    for speed in [0.1, 0.5, 1.0] {
        let (duration, v_in, v_out) = impact(elastic, speed, 2e-6);
        let hertz = hertz_duration(mass, e_star, v_in);
        assert!(
            (duration - hertz).abs() < 0.02 * hertz,
            "speed {speed}: contact {duration:.3e} s, Hertz {hertz:.3e} s"
        );
        assert!(
            (v_out / v_in - 1.0).abs() < 0.02,
            "elastic rebound {v_out} of {v_in}"
        );
    }
    let wall = SurfacePair::GRAVEL_STEEL;
    for speed in [0.1, 0.5, 1.0] {
        let (_, v_in, v_out) = impact(wall, speed, 2e-6);
        let e = v_out / v_in;
        assert!(
            (e - wall.restitution).abs() < 0.02 * wall.restitution,
            "speed {speed}: restitution {e}, material {}",
            wall.restitution
        );
    }
    // The study's step (a quarter of the Rayleigh step, 11-18 steps per contact) keeps the
    // rebound within 2 % at the replays' impact speeds and at 1 m/s (measured: -1.5 %,
    // -1.2 %, +1.0 %; at 0.4 of the Rayleigh step -1.9 %, -0.9 %, +3.7 %).
    let dt = STUDY_TIME_STEP_FRACTION * gravel().rayleigh_time_step(RADIUS);
    for (speed, tolerance) in [(0.1, 0.02), (0.3, 0.02), (1.0, 0.02)] {
        let (_, v_in, v_out) = impact(wall, speed, dt);
        let e = v_out / v_in;
        assert!(
            (e - wall.restitution).abs() < tolerance * wall.restitution,
            "speed {speed}: restitution {e} at the study's step"
        );
    }
}

#[test]
fn a_sliding_sphere_ends_up_rolling_at_five_sevenths_of_its_speed() {
    let wall = SurfacePair {
        rolling_resistance: 0.0,
        ..SurfacePair::GRAVEL_STEEL
    };
    let v0 = 0.2;
    let mut sys = one_particle(
        wall,
        Vector3::new(0.1, 0.0, RADIUS - 2e-6),
        Vector3::new(v0, 0.0, 0.0),
        1e-5,
    );
    // Let the normal contact settle before the slide is judged: 0.5 s at lunar gravity.
    for _ in 0..50_000 {
        sys.step();
    }
    let v = sys.particles.velocity[0].x;
    let roll = sys.particles.spin[0].y * RADIUS;
    assert!((v - 5.0 / 7.0 * v0).abs() < 0.01 * v0, "final speed {v}");
    assert!(
        (roll - v).abs() < 0.01 * v0,
        "not rolling: v {v}, omega R {roll}"
    );
}

#[test]
fn rolling_resistance_stops_a_rolling_sphere_at_the_analytic_distance() {
    let wall = SurfacePair::GRAVEL_STEEL;
    let v0 = 0.1;
    let x0 = 0.1;
    let mut sys = one_particle(
        wall,
        Vector3::new(x0, 0.0, RADIUS - 2e-6),
        Vector3::new(v0, 0.0, 0.0),
        1e-5,
    );
    sys.particles.spin[0] = Vector3::new(0.0, v0 / RADIUS, 0.0);
    let mut farthest: f64 = 0.0;
    for _ in 0..300_000 {
        sys.step();
        farthest = farthest.max(sys.particles.position[0].x - x0);
    }
    // Rolling without slip under the moment mu_r R m g: a = -(5/7) mu_r g.
    let analytic = 7.0 * v0 * v0 / (10.0 * wall.rolling_resistance * LUNAR_G);
    assert!(
        (farthest - analytic).abs() < 0.03 * analytic,
        "stopped after {farthest:.5} m, analytic {analytic:.5} m"
    );
    assert!(sys.particles.velocity[0].norm() < 1e-3, "still moving");
}
