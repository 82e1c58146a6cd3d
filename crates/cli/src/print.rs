//! What the commands print: a run record (a table, or one JSON object), a CoT, the robot
//! model's figures.

use glissade_study::cot::run_cot::RunCot;
use glissade_study::model::{Leg, LegJoint, RobotModel, joint_name};
use glissade_study::run_record::RunRecord;
use glissade_study::traverse::record::TraverseRecord;

/// Prints `record` as a table, or as one JSON object.
pub fn print_record(record: &RunRecord, json: bool) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string(record)?);
    } else {
        print_table(record);
    }
    Ok(())
}

/// Prints traverse records: a JSON array (`array`), one JSON object per record (`json`), or
/// a table of the records and each one's timeline.
pub fn print_traverses(records: &[TraverseRecord], array: bool, json: bool) -> anyhow::Result<()> {
    if array {
        println!("{}", serde_json::to_string(records)?);
        return Ok(());
    }
    if json {
        for r in records {
            println!("{}", serde_json::to_string(r)?);
        }
        return Ok(());
    }
    println!(
        "{:<9} {:<8} {:>9} {:>9} {:>9} {:>7} {:>6}  failure",
        "policy", "status", "energy J", "dist m", "time s", "CoT", "trans."
    );
    for r in records {
        println!(
            "{:<9} {:<8} {:>9.1} {:>9.2} {:>9.1} {:>7} {:>6}  {}",
            r.policy.label(),
            r.status.label(),
            r.energy_j,
            r.distance_m,
            r.duration_s,
            r.cot.map_or("-".to_string(), |c| format!("{c:.3}")),
            r.transitions,
            r.failure.as_deref().unwrap_or("")
        );
    }
    for r in records {
        println!("\n{} (mu_s {}, seed {}):", r.policy.label(), r.mu_s, r.seed);
        for e in &r.timeline {
            println!(
                "  {:<9} {:>6.2} -> {:>6.2} m  {:>6.1} s  {:>7.1} J  slope est. {:>5.1} deg  {}",
                e.activity,
                e.start_m,
                e.end_m,
                e.duration_s,
                e.energy_j,
                e.slope_estimate_deg,
                e.outcome
            );
        }
    }
    Ok(())
}

/// Prints a CoT result as a table, or as one JSON object.
pub fn print_cot(result: &RunCot, json: bool) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string(result)?);
        return Ok(());
    }
    println!("energy             {:.4} J", result.energy_j);
    println!("distance           {:.4} m", result.distance_m);
    println!("duration           {:.3} s", result.duration_s);
    println!(
        "CoT                {}",
        result.cot.map_or("-".to_string(), |c| format!("{c:.4}"))
    );
    Ok(())
}

/// Long on purpose: one printed line per record field, in the record's order.
fn print_table(r: &RunRecord) {
    let cond = &r.conditions;
    let cot = r.cot.map_or("-".to_string(), |c| format!("{c:.4}"));
    let rows = [
        ("mode", cond.mode.label().to_string()),
        ("slope", format!("{} deg", cond.slope_deg)),
        ("speed (commanded)", format!("{} m/s", cond.speed_mps)),
        ("mu_s / mu_d", format!("{} / {:.4}", cond.mu_s, cond.mu_d)),
        ("gravity", format!("{} m/s^2", cond.gravity_mps2)),
        ("terrain", cond.setup.terrain.label().to_string()),
        ("seed", cond.seed.to_string()),
        ("energy", format!("{:.4} J", r.energy_j)),
        ("distance", format!("{:.4} m", r.distance_m)),
        ("duration", format!("{:.3} s", r.duration_s)),
        ("mean speed", format!("{:.4} m/s", r.mean_speed_mps)),
        ("CoT", cot),
        (
            "joint losses",
            match (r.friction_heat_j, r.damping_heat_j) {
                (Some(f), Some(d)) => format!(
                    "friction {f:.4} J, damping {d:.4} J ({:.1} % of the energy)",
                    100.0 * (f + d) / r.energy_j.max(1e-12)
                ),
                _ => "-".to_string(),
            },
        ),
        ("status", r.status.label().to_string()),
    ];
    for (name, value) in rows {
        println!("{name:<18} {value}");
    }
    if let Some(f) = &r.failure {
        println!("{:<18} {f}", "failure");
    }
    if let Some(g) = &r.granular {
        let rigid = g.rigid_cot.map_or("-".to_string(), |c| format!("{c:.4}"));
        println!(
            "{:<18} {} particles of {} mm, E {:.3e} Pa, bed {} x {} x {} m, packing {:.3}",
            "bed",
            g.particles,
            g.particle_diameter_m * 1e3,
            g.youngs_modulus_pa,
            g.bed_size_m[0],
            g.bed_size_m[1],
            g.bed_size_m[2],
            g.packing_fraction
        );
        println!(
            "{:<18} dt {:.1} us, up to {} moving, {:.3e} particle-steps in {:.1} s ({:.3e} /s)",
            "DEM",
            g.time_step_s * 1e6,
            g.max_active_particles,
            g.particle_steps as f64,
            g.wall_time_s,
            g.particle_steps as f64 / g.wall_time_s.max(1e-9)
        );
        println!(
            "{:<18} floor {:.4} m, side walls {:.4} m",
            "clearance", g.min_floor_clearance_m, g.min_side_clearance_m
        );
        println!(
            "{:<18} CoT {rigid}, distance {:.4} m",
            "rigid run", g.rigid_distance_m
        );
    }
    if let Some(m) = &r.mpc {
        println!(
            "{:<18} {} solves, {} inaccurate, {} failed; median {:.3} ms, p99 {:.3} ms",
            "MPC", m.solves, m.inaccurate, m.failures, m.solve_ms_median, m.solve_ms_p99
        );
    }
}

/// Prints the robot model's figures.
pub fn print_model(model: &RobotModel) {
    println!("total mass        {:.3} kg", model.total_mass());
    println!("foot radius       {:.4} m", model.foot_radius());
    println!(
        "shell depth       {:.3} m below the trunk origin",
        model.shell_depth_below_trunk()
    );
    println!(
        "{:<8} {:>10} {:>10} {:>10} {:>12} {:>10} {:>10}",
        "joint", "lower", "upper", "effort", "armature", "damping", "friction"
    );
    for leg in Leg::ALL {
        for joint in LegJoint::ALL {
            let i = leg.joint_index(joint);
            let (lo, hi) = model.position_limits(i);
            let d = model.joint_dynamics()[i];
            println!(
                "{:<8} {:>10.4} {:>10.4} {:>10.3} {:>12.5} {:>10.3} {:>10.3}",
                joint_name(leg, joint),
                lo,
                hi,
                model.effort_limits()[i],
                d.armature,
                d.damping,
                d.friction
            );
        }
    }
}
