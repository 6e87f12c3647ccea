//! `testbed-sim rover`: the walking rover of a vehicle (issue 27). Today its description only:
//! `rover urdf` writes the URDF the simulator will load; walking, the tether and `rover dbp`
//! are not built yet.

use std::path::PathBuf;

use super::{DbArgs, OverwriteArgs};

/// `rover` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum RoverCommand {
    /// Write the rover of a vehicle (its `[vehicle.rover]`) as a URDF.
    Urdf(UrdfArgs),
}

/// Arguments of `rover urdf`.
#[derive(Debug, Clone, clap::Args)]
pub struct UrdfArgs {
    /// Vehicle id (see `testbed-sim vehicles`); it needs a `[vehicle.rover]` section.
    #[arg(long)]
    vehicle: String,
    /// Write to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    #[command(flatten)]
    overwrite: OverwriteArgs,
    #[command(flatten)]
    db: DbArgs,
}

pub(super) fn run(c: &RoverCommand) -> anyhow::Result<String> {
    match c {
        RoverCommand::Urdf(a) => urdf(a),
    }
}

fn urdf(a: &UrdfArgs) -> anyhow::Result<String> {
    let db = a.db.vehicles()?;
    let record = db.get(&a.vehicle)?;
    let text = crate::sim::rover::urdf::rover_urdf(record)?;
    match &a.out {
        Some(out) => {
            crate::output::refuse_existing([out.as_path()], a.overwrite.force)?;
            crate::output::write(out, &text)?;
            Ok(format!("rover of {} → {}\n", record.id, out.display()))
        }
        None => Ok(text),
    }
}
