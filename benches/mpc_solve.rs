//! One convex-MPC solve of the default walker (`WalkParams::default()`, the reference preset:
//! N = 12, dt = 0.02 s; trot, one diagonal in stance for the first half of the horizon, 20
//! degree lunar ramp), alternating between two seeded states so that every solve starts cold
//! from new data, as in a walking run: the walker's structured interior-point method
//! (Riccati recursion over the horizon), and beside it as the baseline the same program
//! solved by Clarabel (`ConvexMpc::clarabel`, the walker's solver until 2026-12-18).

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glissade::control::mpc::{ConvexMpc, MpcProblem, State};
use glissade::control::walk::WalkParams;
use nalgebra::{Matrix3, Vector3};

fn mpc_solve(c: &mut Criterion) {
    let params = WalkParams::default();
    let n = params.horizon;
    let settings = params.mpc_settings();
    let feet = [
        Vector3::new(0.34, 0.14, -0.29),
        Vector3::new(0.34, -0.14, -0.29),
        Vector3::new(-0.14, 0.14, -0.29),
        Vector3::new(-0.14, -0.14, -0.29),
    ];
    let stance: Vec<[bool; 4]> = (0..n)
        .map(|k| {
            if k < 6 {
                [true, false, false, true]
            } else {
                [false, true, true, false]
            }
        })
        .collect();
    let lever = vec![feet; n];
    let mut reference = State::zeros();
    reference[5] = 0.29;
    reference[9] = 0.2;
    let x_ref = vec![reference; n];
    let slope = 20f64.to_radians();
    let problem = |x0: State| MpcProblem {
        x0,
        x_ref: &x_ref,
        stance: &stance,
        lever: &lever,
        inertia_inv: Matrix3::from_diagonal(&Vector3::new(1.0 / 0.26, 1.0 / 1.05, 1.0 / 1.1)),
        mass: 25.5,
        gravity: Vector3::new(1.625 * slope.sin(), 0.0, -1.625 * slope.cos()),
        yaw: 0.0,
        mu: params.friction_coefficient,
        f_max: 41.5,
    };
    let mut a = reference;
    a[1] = 0.02;
    a[9] = 0.15;
    let mut b = reference;
    b[0] = -0.01;
    b[10] = 0.02;
    // The walker's solver and the baseline, in one invocation.
    let programs = [
        (
            "mpc_solve_n12_trot_20deg",
            ConvexMpc::new(settings.clone(), &problem(a)),
        ),
        (
            "mpc_solve_n12_trot_20deg_clarabel",
            ConvexMpc::clarabel(settings, &problem(a)),
        ),
    ];
    for (name, mpc) in programs {
        let mut mpc = mpc.expect("setup");
        let mut flip = false;
        c.bench_function(name, |bench| {
            bench.iter(|| {
                flip = !flip;
                mpc.solve(&problem(if flip { a } else { b }))
            })
        });
    }
}

criterion_group!(benches, mpc_solve);
criterion_main!(benches);
