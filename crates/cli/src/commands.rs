//! Command-line interface definition and dispatch.

use clap::{Parser, Subcommand};
use glissade_sim::{Leg, LegJoint, RobotModel, joint_name};

/// Walk or slide? Energy cost of quadruped locomotion on lunar slopes.
#[derive(Debug, Parser)]
#[command(name = "glissade", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the robot model's figures (masses, joint limits, belly shell).
    Model {
        /// A URDF file to validate instead of the built-in Aliengo.
        #[arg(long)]
        urdf: Option<std::path::PathBuf>,
    },
}

/// Runs a parsed command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Model { urdf } => {
            let model = match urdf {
                Some(path) => RobotModel::from_urdf_file(&path)?,
                None => RobotModel::aliengo()?,
            };
            print_model(&model);
            Ok(())
        }
    }
}

fn print_model(model: &RobotModel) {
    println!("total mass        {:.3} kg", model.total_mass());
    println!("foot radius       {:.4} m", model.foot_radius());
    println!(
        "shell depth       {:.3} m below the trunk origin",
        model.shell_depth_below_trunk()
    );
    println!(
        "{:<8} {:>10} {:>10} {:>10}",
        "joint", "lower", "upper", "effort"
    );
    for leg in Leg::ALL {
        for joint in LegJoint::ALL {
            let i = leg.joint_index(joint);
            let (lo, hi) = model.position_limits(i);
            println!(
                "{:<8} {:>10.4} {:>10.4} {:>10.3}",
                joint_name(leg, joint),
                lo,
                hi,
                model.effort_limits()[i]
            );
        }
    }
}
