//! `testbed-sim rover`: the walking rover of a vehicle (issue 27). `rover urdf` writes the URDF
//! the simulator loads; `rover dbp` walks it on a soil against a tether raised in levels and
//! puts LPTPT's gait-summed drawbar pull beside each point.

use std::fmt::Write;
use std::path::PathBuf;
use std::sync::Arc;

use super::run::TESTBED_URDF;
use super::{DbArgs, GravityArg, OverwriteArgs};
use crate::sim::rover::drawbar::{self, DrawbarPoint, DrawbarProtocol};
use crate::sim::rover::gait::RoverGait;
use crate::sim::rover::{Floor, RoverConfig, RoverModel};
use crate::sim::soil_contact::ContactModel;
use crate::validation::{StrokePoint, Suite, testbed_stroke};

/// `rover` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum RoverCommand {
    /// Write the rover of a vehicle (its `[vehicle.rover]`) as a URDF.
    Urdf(UrdfArgs),
    /// Drawbar pull: walk the rover on a soil against a tether raised in levels (the
    /// simulated DP(slip) curve), beside LPTPT's gait-summed pull at the same slip and sinkage.
    Dbp(DbpArgs),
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
    let (mut lptpt, mut at_rake) = (Vec::with_capacity(points.len()), Vec::with_capacity(points.len()));
    for p in &points {
        let angle = record.vehicle.stepping_angle;
        lptpt.push(drawbar::lptpt(&model, record, p.slip, p.sinkage, angle)?);
        // At the rake the stance feet pushed with; the model may refuse it (said in the table).
        let rake = drawbar::lptpt(&model, record, p.slip, p.sinkage, p.stance_rake);
        at_rake.push(rake.map_err(|e| format!("{e:#}")));
    }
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

/// The single-leg testbed at a point: its stroke and the legs in stance it is multiplied by,
/// or why there is none (shown in the table; the CSV's cells are left empty).
type TestbedPoint = Result<(StrokePoint, u32), String>;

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

/// The points as CSV (SI), each row with the run's vehicle, soil, gait and commanded speed.
fn dbp_csv(
    model: &RoverModel,
    soil: &str,
    points: &[DrawbarPoint],
    lptpt: &[Option<drawbar::Lptpt>],
    at_rake: &[AtRake],
    testbed: &[TestbedPoint],
) -> String {
    let c = model.config();
    let mut s = String::from(
        "vehicle,soil,gait,commanded_speed_m_s,pull_n,pull_over_weight,speed_m_s,slip,sinkage_m,loaded_feet,soil_thrust_n,swing_drag_n,sideways_speed_m_s,body_contact_steps,\
         sim_ho_n,sim_fd_n,sim_fa_n,sim_ff_n,sim_sole_tilt_n,lptpt_dp_n,lptpt_ho_n,lptpt_fd_n,lptpt_fa_n,lptpt_ff_n,\
         stance_rake_rad,lptpt_rake_dp_n,lptpt_rake_ho_n,lptpt_rake_fd_n,lptpt_rake_fa_n,lptpt_rake_ff_n,\
         testbed_slip,testbed_sinkage_m,testbed_ho_n,testbed_fd_n,testbed_fa_n,testbed_ff_n,testbed_leg_force_n,testbed_legs,testbed_dp_n\n",
    );
    let cells = |l: Option<&drawbar::Lptpt>| {
        l.map_or(",,,,".into(), |v| {
            let f = v.leg;
            format!(
                "{},{},{},{},{}",
                v.drawbar_pull, f.shear_ho, f.draught_fd, f.active_fa, f.friction_ff
            )
        })
    };
    for (((p, l), r), tb) in points.iter().zip(lptpt).zip(at_rake).zip(testbed) {
        let t = p.terms;
        let rake = if p.stance_rake.is_finite() {
            p.stance_rake.to_string()
        } else {
            String::new()
        };
        let rig = tb.as_ref().map_or(",,,,,,,,".into(), |(k, n)| {
            let ([ho, fd, fa, ff], dp) = (k.simulated_components_n, f64::from(*n) * k.force_n);
            let parts = format!("{ho},{fd},{fa},{ff}");
            format!("{},{},{parts},{},{n},{dp}", k.slip, k.sinkage_m, k.force_n)
        });
        let l = format!(
            "{},{rake},{},{rig}",
            cells(l.as_ref()),
            cells(r.as_ref().ok().and_then(Option::as_ref))
        );
        let _ = writeln!(
            s,
            "{},{soil},{:?},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{l}",
            model.vehicle,
            c.gait,
            c.speed,
            p.pull,
            p.fraction,
            p.speed,
            p.slip,
            p.sinkage,
            p.loaded_feet,
            p.soil_thrust,
            p.swing_drag,
            p.sideways_speed,
            p.body_contact_steps,
            t.shear_ho,
            t.draught_fd,
            t.active_fa,
            t.friction_ff,
            t.sole_tilt
        );
    }
    s
}

/// LPTPT at the rake a stance foot pushed with, or why the model refuses it.
type AtRake = Result<Option<drawbar::Lptpt>, String>;

/// LPTPT's leg and drawbar pull at the stance feet's mean rake (its stepping angle) beside the
/// vehicle's.
fn rake_table(points: &[DrawbarPoint], at_rake: &[AtRake]) -> String {
    let mut s =
        String::from("\nLPTPT at the stance feet's mean face rake (the stepping angle they pushed with):\n");
    let _ = writeln!(
        s,
        "{:>8} {:>9} | {:>7} {:>7} {:>7} {:>7} {:>7} {:>10}",
        "pull/W", "rake deg", "Ho", "Fd", "Fa", "Ff", "sum", "DP N"
    );
    for (p, r) in points.iter().zip(at_rake) {
        let model = match r {
            Ok(Some(v)) => {
                let f = v.leg;
                format!(
                    "{:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>10.3}",
                    f.shear_ho,
                    f.draught_fd,
                    f.active_fa,
                    f.friction_ff,
                    f.total(),
                    v.drawbar_pull
                )
            }
            Ok(None) => "—".into(),
            Err(_) if p.stance_rake.is_nan() => "— (no stance face in the soil)".into(),
            Err(e) => format!("refused: {e}"),
        };
        let _ = writeln!(
            s,
            "{:>8.3} {:>9.1} | {model}",
            p.fraction,
            p.stance_rake.to_degrees()
        );
    }
    s
}

/// The points as a table, with the run's conditions.
fn dbp_table(
    model: &RoverModel,
    soil: &str,
    points: &[DrawbarPoint],
    lptpt: &[Option<drawbar::Lptpt>],
) -> String {
    let c = model.config();
    let weight = model.mass * c.gravity * c.tilt.cos();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "rover {} on {soil}, {:?} gait, g = {:.2} m/s², weight {:.3} N, commanded {:.1} mm/s",
        model.vehicle,
        c.gait,
        c.gravity,
        weight,
        c.speed * 1e3
    );
    let _ = writeln!(
        s,
        "{:>8} {:>8} {:>9} {:>7} {:>9} {:>6} {:>10} {:>11} {:>9}",
        "pull/W", "pull N", "v mm/s", "slip", "sink mm", "feet", "thrust N", "LPTPT DP N", "LPTPT/W"
    );
    for (p, l) in points.iter().zip(lptpt) {
        let (dp, ratio) = match l {
            Some(v) => (
                format!("{:.3}", v.drawbar_pull),
                format!("{:.3}", v.drawbar_pull / weight),
            ),
            None => ("—".into(), "—".into()),
        };
        let _ = writeln!(
            s,
            "{:>8.3} {:>8.3} {:>9.2} {:>7.3} {:>9.2} {:>6.2} {:>10.3} {:>11} {:>9}{}",
            p.fraction,
            p.pull,
            p.speed * 1e3,
            p.slip,
            p.sinkage * 1e3,
            p.loaded_feet,
            p.soil_thrust,
            dp,
            ratio,
            if p.body_contact_steps > 0 {
                "  body touched"
            } else {
                ""
            }
        );
    }
    let _ = writeln!(
        s,
        "LPTPT: the legs in stance × one leg's Ho + Fd + Fa + Ff (signed) at the rover's slip and mean loaded-foot sinkage (gross); the tether measures the net pull."
    );
    s + &terms_table(points, lptpt)
}

/// One stance leg's horizontal force term by term [N]: the simulated mean over loaded stance
/// feet, and LPTPT's leg at the same slip and sinkage.
fn terms_table(points: &[DrawbarPoint], lptpt: &[Option<drawbar::Lptpt>]) -> String {
    let mut s = String::from("\nper stance leg [N], simulated | LPTPT:\n");
    let _ = writeln!(
        s,
        "{:>8} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} | {:>7} {:>7} {:>7} {:>7} {:>7}",
        "pull/W", "Ho", "Fd", "Fa", "Ff", "tilt", "sum", "Ho", "Fd", "Fa", "Ff", "sum"
    );
    for (p, l) in points.iter().zip(lptpt) {
        let t = p.terms;
        let model = l.map_or("—".to_string(), |v| {
            let f = v.leg;
            format!(
                "{:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3}",
                f.shear_ho,
                f.draught_fd,
                f.active_fa,
                f.friction_ff,
                f.total()
            )
        });
        let _ = writeln!(
            s,
            "{:>8.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} | {model}",
            p.fraction,
            t.shear_ho,
            t.draught_fd,
            t.active_fa,
            t.friction_ff,
            t.sole_tilt,
            t.total()
        );
    }
    s
}
