//! `testbed-sim rover`: the walking rover of a vehicle (issue 27). `rover urdf` writes the URDF
//! the simulator loads; `rover dbp` walks it on a soil against a tether raised in levels and
//! puts LPTPT's gait-summed drawbar pull beside each point.

use std::fmt::Write;
use std::path::PathBuf;
use std::sync::Arc;

use super::dbp_tables::{TestbedPoint, dbp_csv, dbp_table, gap_table, lptpt_columns, rake_table};
use super::rover_args::{WalkArgs, check_csv};
use super::run::TESTBED_URDF;
use super::{DbArgs, OverwriteArgs};
use crate::sim::rover::RoverModel;
use crate::sim::rover::drawbar::{self, DrawbarPoint, DrawbarProtocol};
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
    /// The steepest slope a gait climbs: the floor tilted, the rover walked without a tether
    /// at each tilt (bisection), beside `assess`'s steepest slope for the same rover and soil.
    Climb(super::rover_climb::ClimbArgs),
}

/// Arguments of `rover dbp`. Non-SI units (mm) exist only here.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct DbpArgs {
    #[command(flatten)]
    walk: WalkArgs,
    /// Tether pulls as fractions of the weight, rising (comma-separated).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, default_values_t = [0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5])]
    levels: Vec<f64>,
    /// Write the points as CSV to FILE (atomically).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Leave out the single-leg testbed's column (a driven stroke per point).
    #[arg(long)]
    no_testbed: bool,
    #[command(flatten)]
    overwrite: OverwriteArgs,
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
        RoverCommand::Climb(a) => super::rover_climb::run(a),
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
    let w = a.walk.setup()?;
    check_dbp(a)?;
    let (record, g) = (&w.record, w.gravity);
    let config = w.config;
    let model = Arc::new(RoverModel::new(record, config)?);
    let protocol = DrawbarProtocol {
        levels: a.levels.clone(),
        settle_cycles: a.walk.settle_cycles,
        measure_cycles: a.walk.measure_cycles,
    };
    let points = drawbar::measure(&model, &protocol)?;
    let (lptpt, at_rake) = lptpt_columns(&model, record, &points)?;
    let testbed = match a.no_testbed {
        true => vec![Err("left out (--no-testbed)".to_string()); points.len()],
        false => testbed_column(a, g, &points, &lptpt)?,
    };
    let gaps = drawbar::gaps(&model, record, &points)?;
    let plan = model
        .config()
        .gait
        .model_gait()
        .legs_in_stance(record.vehicle.legs);
    if let Some(out) = &a.csv {
        let csv = dbp_csv(
            &model,
            &w.soil_id,
            &points,
            &lptpt,
            &at_rake,
            &testbed,
            gaps.as_deref(),
        );
        crate::output::write(out, csv)?;
    }
    Ok(dbp_table(&model, &w.soil_id, &points, &lptpt)
        + &rake_table(&points, &at_rake)
        + &gap_table(&points, gaps.as_deref(), plan)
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
    let (soils, vehicles) = (a.walk.db.soils()?, a.walk.db.vehicles()?);
    let suite = Suite::parse("the built-in validation suite", super::validate::BUILTIN_SUITE)?;
    let record = vehicles.get(&a.walk.vehicle)?;
    let stroke = |p: &DrawbarPoint, l: &Option<drawbar::Lptpt>| -> TestbedPoint {
        let Some(l) = l.as_ref() else {
            return Err("— (no LPTPT leg count)".into());
        };
        if !(p.slip > 0.0 && p.slip <= 1.0) {
            return Err(format!("— (slip {:.3} outside the rig's (0, 1])", p.slip));
        }
        let ids = (a.walk.soil.as_str(), record.id.as_str());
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
    let rising = a.levels.windows(2).all(|w| w[1] > w[0]);
    if a.levels.is_empty() || !rising || a.levels.iter().any(|l| !(l.is_finite() && *l >= 0.0)) {
        anyhow::bail!(
            "--levels = {:?}: allowed rising fractions of the weight, each ≥ 0",
            a.levels
        );
    }
    check_csv(a.csv.as_deref(), a.overwrite.force)
}
