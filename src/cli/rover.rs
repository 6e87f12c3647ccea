//! `testbed-sim rover`: the walking rover of a vehicle (issue 27). `rover urdf` writes the URDF
//! the simulator loads; `rover dbp` walks it on a soil against a tether raised in levels and
//! puts LPTPT's gait-summed drawbar pull beside each point.

use std::fmt::Write;
use std::path::PathBuf;
use std::sync::Arc;

use super::dbp_tables::{TestbedPoint, dbp_csv, dbp_table, lptpt_columns, rake_table};
use super::run::TESTBED_URDF;
use super::{DbArgs, GravityArg, OverwriteArgs};
use crate::sim::rover::drawbar::{self, DrawbarPoint, DrawbarProtocol};
use crate::sim::rover::gait::RoverGait;
use crate::sim::rover::{Floor, RoverConfig, RoverModel};
use crate::sim::soil_contact::ContactModel;
use crate::validation::{Suite, testbed_stroke};

/// `rover` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum RoverCommand {
    /// Write the rover of a vehicle (its `[vehicle.rover]`) as a URDF.
    Urdf(UrdfArgs),
    /// Drawbar pull: walk the rover on a soil against a tether raised in levels (the
    /// simulated DP(slip) curve), beside LPTPT's gait-summed pull at the same slip and sinkage.
    Dbp(DbpArgs),
    /// Run a rover scenario (scenarios/rover_*.toml): its drawbar protocol walked and recorded
    /// to MCAP (ROS 2 CDR: /tf, joints, feet, tether, status, footprints), the drawbar table
    /// printed beside LPTPT's.
    Run(super::rover_run::RoverRunArgs),
}

/// `--gait` of the rover commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RoverGaitArg {
    /// One leg in swing at a time (duty (n − 1)/n).
    Wave,
    /// Six legs, two in swing, one a side (duty 2/3).
    Ripple,
    /// Alternate legs together (duty 1/2).
    Tripod,
}

/// Arguments of `rover dbp`. Non-SI units (mm) exist only here.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct DbpArgs {
    /// Vehicle id (see `testbed-sim vehicles`); it needs a `[vehicle.rover]` section.
    #[arg(long)]
    vehicle: String,
    /// Soil id (see `testbed-sim soils`).
    #[arg(long)]
    soil: String,
    #[command(flatten)]
    gravity: GravityArg,
    /// The gait.
    #[arg(long, value_enum, default_value_t = RoverGaitArg::Wave)]
    gait: RoverGaitArg,
    /// Tether pulls as fractions of the weight, rising (comma-separated).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, default_values_t = [0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5])]
    levels: Vec<f64>,
    /// Gait cycles walked at each level before measuring.
    #[arg(long, default_value_t = 1)]
    settle_cycles: u32,
    /// Gait cycles measured at each level.
    #[arg(long, default_value_t = 2)]
    measure_cycles: u32,
    /// Commanded body speed [mm/s]. Default: a tenth of the body's length per second.
    #[arg(long, value_name = "MM_S")]
    speed_mm_s: Option<f64>,
    /// Write the points as CSV to FILE (atomically).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Leave out the single-leg testbed's column (a driven stroke per point).
    #[arg(long)]
    no_testbed: bool,
    #[command(flatten)]
    overwrite: OverwriteArgs,
    #[command(flatten)]
    db: DbArgs,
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
        RoverCommand::Dbp(a) => dbp(a),
        RoverCommand::Run(a) => super::rover_run::run(a),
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

fn dbp(a: &DbpArgs) -> anyhow::Result<String> {
    let (soils, vehicles) = (a.db.soils()?, a.db.vehicles()?);
    let record = vehicles.get(&a.vehicle)?;
    let Some(rover) = &record.rover else {
        anyhow::bail!(
            "vehicle '{}' has no [vehicle.rover] (body, hips, links, limits): the rover commands need it",
            record.id
        );
    };
    let srec = soils.get(&a.soil)?;
    let (g, _) = crate::query::resolve_gravity(a.gravity.gravity.as_deref(), &[srec])?;
    let contact = ContactModel::with_defaults(
        srec.soil.clone(),
        record.vehicle.leg,
        g,
        record.vehicle.stepping_angle,
    );
    let gait = match a.gait {
        RoverGaitArg::Wave => RoverGait::Wave,
        RoverGaitArg::Ripple => RoverGait::Ripple,
        RoverGaitArg::Tripod => RoverGait::Tripod,
    };
    let mut config = RoverConfig::for_rover(rover, gait, Floor::Soil(contact), g);
    check_dbp(a)?;
    if let Some(v) = a.speed_mm_s {
        config.speed = v * 1e-3;
    }
    let model = Arc::new(RoverModel::new(record, config)?);
    let protocol = DrawbarProtocol {
        levels: a.levels.clone(),
        settle_cycles: a.settle_cycles,
        measure_cycles: a.measure_cycles,
    };
    let points = drawbar::measure(&model, &protocol)?;
    let (lptpt, at_rake) = lptpt_columns(&model, record, &points)?;
    let testbed = match a.no_testbed {
        true => vec![Err("left out (--no-testbed)".to_string()); points.len()],
        false => testbed_column(a, g, &points, &lptpt)?,
    };
    if let Some(out) = &a.csv {
        let csv = dbp_csv(&model, &srec.id, &points, &lptpt, &at_rake, &testbed);
        crate::output::write(out, csv)?;
    }
    Ok(dbp_table(&model, &srec.id, &points, &lptpt)
        + &rake_table(&points, &at_rake)
        + &if a.no_testbed {
            String::new()
        } else {
            testbed_table(&points, &lptpt, &testbed)
        })
}

/// The single-leg testbed's column (issue 27): at each point with a slip the rig can drive,
/// in (0, 1], one driven stroke of the built-in validation suite's protocol at that slip, the
/// rover's foot and shank loaded with LPTPT's stance share m g cos θ / n of the weight (the
/// model's own leg load at the point), its
/// soil force then times the legs in stance. A stroke that fails is reported at its point.
fn testbed_column(
    a: &DbpArgs,
    g: f64,
    points: &[DrawbarPoint],
    lptpt: &[Option<drawbar::Lptpt>],
) -> anyhow::Result<Vec<TestbedPoint>> {
    let (soils, vehicles) = (a.db.soils()?, a.db.vehicles()?);
    let suite = Suite::parse("the built-in validation suite", super::validate::BUILTIN_SUITE)?;
    let record = vehicles.get(&a.vehicle)?;
    let stroke = |p: &DrawbarPoint, l: &Option<drawbar::Lptpt>| -> TestbedPoint {
        let Some(l) = l.as_ref() else {
            return Err("— (no LPTPT leg count)".into());
        };
        if !(p.slip > 0.0 && p.slip <= 1.0) {
            return Err(format!("— (slip {:.3} outside the rig's (0, 1])", p.slip));
        }
        let ids = (a.soil.as_str(), record.id.as_str());
        testbed_stroke(
            &suite,
            &soils,
            &vehicles,
            TESTBED_URDF,
            ids,
            g,
            l.leg_load,
            p.slip,
        )
        .map(|k| (k, l.legs_in_stance))
        .map_err(|e| format!("— (the rig's stroke failed: {e:#})"))
    };
    Ok(points.iter().zip(lptpt).map(|(p, l)| stroke(p, l)).collect())
}

/// The testbed's column beside LPTPT's pull and the rover's stance feet's gross thrust (the
/// soil's thrust on every foot less the swing feet's drag).
fn testbed_table(
    points: &[DrawbarPoint],
    lptpt: &[Option<drawbar::Lptpt>],
    testbed: &[TestbedPoint],
) -> String {
    let mut s = String::from(
        "\nThe single-leg testbed at the rover's slip (the validation suite's driven stroke, the leg loaded with its stance share; \
         the rig's Ho, Fd, Fa, Ff; rover stance N: the stance feet's gross thrust, the soil's thrust less the swing feet's drag):\n",
    );
    let _ = writeln!(
        s,
        "{:>8} {:>7} | {:>7} {:>8} {:>6} {:>6} {:>6} {:>6} {:>7} {:>5} {:>8} | {:>10} {:>10}",
        "pull/W",
        "slip",
        "slip",
        "sink mm",
        "Ho",
        "Fd",
        "Fa",
        "Ff",
        "leg N",
        "legs",
        "rig DP N",
        "LPTPT DP N",
        "rover stance N"
    );
    for ((p, l), t) in points.iter().zip(lptpt).zip(testbed) {
        let lp = l
            .as_ref()
            .map_or("—".into(), |v| format!("{:.3}", v.drawbar_pull));
        let rig = match t {
            Ok((k, n)) => {
                let c = k.simulated_components_n;
                format!(
                    "{:>7.3} {:>8.2} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>7.3} {:>5} {:>8.3}",
                    k.slip,
                    k.sinkage_m * 1e3,
                    c[0],
                    c[1],
                    c[2],
                    c[3],
                    k.force_n,
                    n,
                    f64::from(*n) * k.force_n
                )
            }
            Err(why) => format!("{why:>70}"),
        };
        let _ = writeln!(
            s,
            "{:>8.3} {:>7.3} | {rig} | {lp:>10} {:>10.3}",
            p.fraction,
            p.slip,
            p.soil_thrust - p.swing_drag
        );
    }
    s
}

/// `rover dbp`'s arguments checked before any walking: exit 2 naming the argument.
fn check_dbp(a: &DbpArgs) -> anyhow::Result<()> {
    if let Some(v) = a.speed_mm_s
        && !(v.is_finite() && v > 0.0 && v <= 1e4)
    {
        anyhow::bail!("--speed-mm-s = {v}: allowed a speed in (0, 10000]");
    }
    let rising = a.levels.windows(2).all(|w| w[1] > w[0]);
    if a.levels.is_empty() || !rising || a.levels.iter().any(|l| !(l.is_finite() && *l >= 0.0)) {
        anyhow::bail!(
            "--levels = {:?}: allowed rising fractions of the weight, each ≥ 0",
            a.levels
        );
    }
    if a.measure_cycles == 0 {
        anyhow::bail!("--measure-cycles = 0: allowed 1 or more");
    }
    if let Some(out) = &a.csv {
        crate::output::refuse_existing([out.as_path()], a.overwrite.force)?;
        let parent = out.parent().filter(|p| !p.as_os_str().is_empty());
        if parent.is_some_and(|p| !p.is_dir()) {
            anyhow::bail!("--csv {}: its folder does not exist", out.display());
        }
    }
    Ok(())
}
