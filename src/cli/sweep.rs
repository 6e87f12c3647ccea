//! `testbed-sim sweep`: one axis, every (soil, gait) series; CSV, JSON and a PNG/SVG plot.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use serde::Serialize;

use super::{
    DbArgs, GravityArg, ModelArgs, PointBound, PredictModel, SoilSelection, VehicleArgs, WhichModel,
    progress_bar, resolve_gravity,
};
use crate::analysis::sweep::{Axis, SweepPoint, SweepSpec, linspace};
use crate::plot::{Chart, Series, Style, write_chart};
use crate::report::csv_table;
use crate::terramech::error::check_range;
use crate::terramech::leg::MIN_STEPPING_ANGLE_DEG;
use crate::terramech::rft_leg::RftLegForces;
use crate::terramech::{Conditions, Gait};

/// Arguments of `sweep`. Axis values are in the axis's edge unit: slip [-], sinkage [mm],
/// mass [kg], stepping angle [deg].
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct SweepArgs {
    #[command(flatten)]
    design: VehicleArgs,
    #[command(flatten)]
    soils: SoilSelection,
    /// What varies: slip, sinkage, mass, stepping-angle or soil.
    #[arg(long)]
    axis: String,
    /// First axis value (slip [-], sinkage [mm], mass [kg], angle [deg]); default per axis.
    #[arg(long)]
    from: Option<f64>,
    /// Last axis value; default per axis.
    #[arg(long)]
    to: Option<f64>,
    /// Number of axis values, ≥ 2.
    #[arg(long, default_value_t = 101)]
    steps: usize,
    #[command(flatten)]
    gravity: GravityArg,
    /// Fixed slip when the axis is not slip.
    #[arg(long)]
    slip: Option<f64>,
    /// Fixed sinkage [mm]; omitted: the predicted slip sinkage.
    #[arg(long, value_name = "MM")]
    sinkage_mm: Option<f64>,
    /// Fixed stepping angle [deg]; default: the vehicle's.
    #[arg(long, value_name = "DEG")]
    stepping_angle_deg: Option<f64>,
    /// Slope [deg], in [0, 90).
    #[arg(long, value_name = "DEG", default_value_t = 0.0)]
    slope_deg: f64,
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    which: WhichModel,
    /// Output directory.
    #[arg(long, default_value = "out/sweeps")]
    out: PathBuf,
    /// File name stem; default `sweep-<vehicle>-<axis>`.
    #[arg(long)]
    name: Option<String>,
    /// Skip the plot.
    #[arg(long)]
    no_plot: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    bound: PointBound,
    #[command(flatten)]
    overwrite: super::OverwriteArgs,
    #[command(flatten)]
    db: DbArgs,
}

/// An axis value in its edge unit → SI, and the axis label.
fn axis_units(axis: Axis) -> (&'static str, f64) {
    match axis {
        Axis::Slip => ("slip ratio i [-]", 1.0),
        Axis::Sinkage => ("sinkage z [mm]", 1e-3),
        Axis::Mass => ("vehicle mass [kg]", 1.0),
        Axis::SteppingAngle => ("stepping angle α [°]", std::f64::consts::PI / 180.0),
        Axis::Soil => ("soil", 1.0),
    }
}

/// Parses `--axis`, naming the allowed values.
pub(crate) fn parse_axis(s: &str) -> anyhow::Result<Axis> {
    Axis::NAMES
        .iter()
        .find(|(n, _)| *n == s)
        .map(|(_, a)| *a)
        .ok_or_else(|| {
            let names: Vec<&str> = Axis::NAMES.iter().map(|(n, _)| *n).collect();
            anyhow::anyhow!("axis = '{s}' is not an axis: allowed {}", names.join(", "))
        })
}

/// One row of the sweep's CSV and JSON.
#[derive(Debug, Serialize)]
pub(crate) struct Row<'a> {
    vehicle: &'a str,
    soil: &'a str,
    gait: &'static str,
    axis: &'static str,
    x: f64,
    mass_kg: f64,
    gravity_m_s2: f64,
    slip: f64,
    sinkage_m: f64,
    static_sinkage_m: f64,
    slip_sinkage_m: f64,
    stepping_angle_deg: f64,
    slope_deg: f64,
    legs_in_stance: u32,
    leg_load_n: f64,
    shear_ho_n: f64,
    draught_fd_n: f64,
    active_fa_n: f64,
    friction_ff_n: f64,
    soil_force_per_leg_n: f64,
    drawbar_pull_n: f64,
    required_thrust_n: f64,
    failure_angle_deg: f64,
    /// RFT's numbers (`--model rft`): LPTPT's above are then at RFT's sinkage.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    rft: Option<RftRow>,
}

/// RFT's columns of a sweep row.
#[derive(Debug, Serialize)]
pub(crate) struct RftRow {
    rft_zeta_n_m3: f64,
    rft_cohesion_share: f64,
    rft_static_sinkage_m: f64,
    rft_drag_sinkage_m: Option<f64>,
    rft_sole_thrust_n: f64,
    rft_face_thrust_n: f64,
    rft_thrust_per_leg_n: f64,
    rft_lift_per_leg_n: f64,
    rft_drawbar_pull_n: f64,
}

impl<'a> Row<'a> {
    pub(crate) fn new(vehicle: &'a str, soil: &'a str, axis: Axis, x_edge: f64, p: &SweepPoint) -> Row<'a> {
        let pr = &p.prediction;
        let f = pr.leg.forces;
        Row {
            vehicle,
            soil,
            gait: p.gait.name(),
            axis: axis.name(),
            x: x_edge,
            mass_kg: p.mass,
            gravity_m_s2: p.conditions.gravity,
            slip: p.conditions.slip,
            sinkage_m: pr.sinkage,
            static_sinkage_m: pr.static_sinkage,
            slip_sinkage_m: pr.slip_sinkage,
            stepping_angle_deg: p.conditions.stepping_angle.to_degrees(),
            slope_deg: p.conditions.slope.to_degrees(),
            legs_in_stance: pr.legs_in_stance,
            leg_load_n: pr.leg_load,
            shear_ho_n: f.shear_ho,
            draught_fd_n: f.draught_fd,
            active_fa_n: f.active_fa,
            friction_ff_n: f.friction_ff,
            soil_force_per_leg_n: f.total(),
            drawbar_pull_n: pr.drawbar_pull,
            required_thrust_n: pr.required_thrust,
            failure_angle_deg: pr.leg.draught.failure_angle().to_degrees(),
            rft: p.rft.map(|r| RftRow {
                rft_zeta_n_m3: r.zeta,
                rft_cohesion_share: r.cohesion_share,
                rft_static_sinkage_m: r.static_sinkage,
                rft_drag_sinkage_m: r.drag_sinkage,
                rft_sole_thrust_n: r.leg.sole_thrust,
                rft_face_thrust_n: r.leg.face_thrust,
                rft_thrust_per_leg_n: r.leg.thrust(),
                rft_lift_per_leg_n: r.leg.lift(),
                rft_drawbar_pull_n: r.drawbar_pull,
            }),
        }
    }
}

/// Writes `stem.csv` and `stem.json` (rows under `points`, with `meta`).
pub(crate) fn write_tables<T: Serialize>(
    stem: &Path,
    meta: &serde_json::Value,
    rows: &[T],
) -> anyhow::Result<Vec<PathBuf>> {
    let values: Vec<serde_json::Value> = rows.iter().map(serde_json::to_value).collect::<Result<_, _>>()?;
    let csv = crate::output::with_ext(&stem, "csv");
    crate::output::write(&csv, csv_table(&values))?;
    let json = crate::output::with_ext(&stem, "json");
    let doc = serde_json::json!({ "meta": meta, "points": values });
    crate::output::write(&json, serde_json::to_string_pretty(&doc)? + "\n")?;
    Ok(vec![csv, json])
}

/// The plot of a sweep: the force components when there is one series, else the soil force
/// per leg of every series.
fn chart(title: String, axis: Axis, points: &[SweepPoint], soil_ids: &[&str], to_edge: f64) -> Chart {
    let (x_label, _) = axis_units(axis);
    let xs = |p: &SweepPoint| if axis == Axis::Soil { p.x } else { p.x / to_edge };
    let mut keys: Vec<(usize, Gait)> = points.iter().map(|p| (p.soil, p.gait)).collect();
    keys.dedup();
    let series: Vec<Series> = if axis == Axis::Soil {
        let mut gaits: Vec<Gait> = points.iter().map(|p| p.gait).collect();
        gaits.sort();
        gaits.dedup();
        gaits
            .into_iter()
            .map(|g| Series {
                label: format!("soil force per leg, {g} gait"),
                points: points
                    .iter()
                    .filter(|p| p.gait == g)
                    .map(|p| (xs(p), p.prediction.leg.forces.total()))
                    .collect(),
                style: Style::LineAndMarkers,
            })
            .collect()
    } else if points.first().is_some_and(|p| p.rft.is_some()) {
        rft_series(points, &keys, soil_ids, xs)
    } else if keys.len() == 1 {
        let comp = |label: &str, f: fn(&SweepPoint) -> f64| Series {
            label: label.to_string(),
            points: points.iter().map(|p| (xs(p), f(p))).collect(),
            style: Style::Line,
        };
        vec![
            comp("Ho soil shear thrust", |p| p.prediction.leg.forces.shear_ho),
            comp("Fd draught", |p| p.prediction.leg.forces.draught_fd),
            comp("Fa active", |p| p.prediction.leg.forces.active_fa),
            comp("Ff side friction", |p| p.prediction.leg.forces.friction_ff),
            comp("total soil force per leg", |p| p.prediction.leg.forces.total()),
        ]
    } else {
        keys.iter()
            .map(|&(s, g)| Series {
                label: format!("{} / {g}", soil_ids[s]),
                points: points
                    .iter()
                    .filter(|p| p.soil == s && p.gait == g)
                    .map(|p| (xs(p), p.prediction.leg.forces.total()))
                    .collect(),
                style: Style::Line,
            })
            .collect()
    };
    Chart {
        title,
        x_label: x_label.to_string(),
        y_label: "horizontal force per leg [N]".to_string(),
        series,
        x_categories: (axis == Axis::Soil).then(|| soil_ids.iter().map(|s| s.to_string()).collect()),
        ..Chart::default()
    }
}

/// An RFT sweep's curves: RFT's sole, face and total beside LPTPT's total at the same
/// sinkage for one series; RFT's and LPTPT's totals of every series for several.
fn rft_series(
    points: &[SweepPoint],
    keys: &[(usize, Gait)],
    soil_ids: &[&str],
    xs: impl Fn(&SweepPoint) -> f64,
) -> Vec<Series> {
    let curve = |label: String, key: (usize, Gait), f: fn(&SweepPoint) -> f64| Series {
        label,
        points: points
            .iter()
            .filter(|p| (p.soil, p.gait) == key)
            .map(|p| (xs(p), f(p)))
            .collect(),
        style: Style::Line,
    };
    if let [key] = keys {
        return vec![
            curve("RFT sole".into(), *key, |p| rft_leg(p).sole_thrust),
            curve("RFT face".into(), *key, |p| rft_leg(p).face_thrust),
            curve("RFT soil force per leg".into(), *key, |p| rft_leg(p).thrust()),
            curve("LPTPT soil force per leg (same sinkage)".into(), *key, |p| {
                p.prediction.leg.forces.total()
            }),
        ];
    }
    keys.iter()
        .flat_map(|&(s, g)| {
            [
                curve(format!("{} / {g} RFT", soil_ids[s]), (s, g), |p| {
                    rft_leg(p).thrust()
                }),
                curve(format!("{} / {g} LPTPT", soil_ids[s]), (s, g), |p| {
                    p.prediction.leg.forces.total()
                }),
            ]
        })
        .collect()
}

/// RFT's forces at an RFT sweep's point (none, zero: not an RFT sweep).
fn rft_leg(p: &SweepPoint) -> RftLegForces {
    p.rft.map_or(RftLegForces::default(), |r| r.leg)
}

/// The sweep's tables (CSV, JSON) and, unless `--no-plot`, its chart, under `--out`.
fn write_outputs(
    a: &SweepArgs,
    vehicle: &str,
    spec: &SweepSpec,
    points: &[SweepPoint],
    (g, gravity_source): (f64, &str),
    to_si: f64,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let axis = spec.axis;
    let name = a
        .name
        .clone()
        .unwrap_or_else(|| format!("sweep-{vehicle}-{}", axis.name()));
    // A name (or a database's vehicle id in the default one) is a file stem, never a path.
    crate::names::check_file_stem("--name", &name)?;
    let stem = a.out.join(&name);
    let mut outputs = vec![
        crate::output::with_ext(&stem, "csv"),
        crate::output::with_ext(&stem, "json"),
    ];
    if !a.no_plot {
        outputs.extend([
            crate::output::with_ext(&stem, "png"),
            crate::output::with_ext(&stem, "svg"),
        ]);
    }
    crate::output::refuse_existing(outputs.iter().map(PathBuf::as_path), a.overwrite.force)?;
    let soil_ids: Vec<&str> = spec.soils.iter().map(|(id, _)| *id).collect();
    let rows: Vec<Row> = points
        .iter()
        .map(|p| {
            let x = if axis == Axis::Soil { p.x } else { p.x / to_si };
            Row::new(vehicle, soil_ids[p.soil], axis, x, p)
        })
        .collect();
    let meta = serde_json::json!({
        "tool": format!("testbed-sim {}", env!("CARGO_PKG_VERSION")),
        "vehicle": vehicle, "axis": axis.name(), "gravity_m_s2": g, "gravity_source": gravity_source,
        "soils": soil_ids, "draught_model": spec.options.draught.name(), "active_tension": spec.options.active_tension,
        "model": if spec.rft_zeta.is_some() { "rft, with lptpt at rft's sinkage" } else { "lptpt" },
        "mass_scaling": if axis == Axis::Mass { "lengths × (m/m0)^(1/3)" } else { "none" },
    });
    let mut files = write_tables(&stem, &meta, &rows)?;
    if !a.no_plot {
        let title = format!("{vehicle} — {} sweep ({g} m/s²)", axis.name());
        files.extend(write_chart(&chart(title, axis, points, &soil_ids, to_si), &stem)?);
    }
    Ok(files)
}

/// The axis range in edge units, `--from`/`--to` or the defaults that cover the useful domain,
/// checked against the axis's domain.
fn axis_range(a: &SweepArgs, axis: Axis, vehicle_mass: f64) -> anyhow::Result<(f64, f64)> {
    let (default_from, default_to) = match axis {
        Axis::Slip => (0.0, 1.0),
        Axis::Sinkage => (0.0, 30.0),
        Axis::Mass => (0.25 * vehicle_mass, 4.0 * vehicle_mass),
        Axis::SteppingAngle => (MIN_STEPPING_ANGLE_DEG, 90.0),
        Axis::Soil => (0.0, 0.0),
    };
    let (from, to) = (a.from.unwrap_or(default_from), a.to.unwrap_or(default_to));
    if axis == Axis::Soil {
        return Ok((from, to));
    }
    if a.steps < 2 {
        bail!("steps = {} is too few: allowed an integer ≥ 2", a.steps);
    }
    let (field_lo, field_hi, lo, hi, lo_open) = match axis {
        Axis::Slip => ("from", "to", 0.0, 1.0, false),
        Axis::Sinkage => ("from (sinkage mm)", "to (sinkage mm)", 0.0, f64::INFINITY, false),
        Axis::Mass => ("from (mass kg)", "to (mass kg)", 0.0, f64::INFINITY, true),
        _ => (
            "from (stepping angle deg)",
            "to (stepping angle deg)",
            MIN_STEPPING_ANGLE_DEG,
            90.0,
            false,
        ),
    };
    check_range(field_lo, from, lo, lo_open, hi, hi.is_infinite())?;
    check_range(field_hi, to, lo, lo_open, hi, hi.is_infinite())?;
    Ok((from, to))
}

pub(super) fn run(a: &SweepArgs) -> anyhow::Result<String> {
    let soils_db = a.db.soils()?;
    let vehicles = a.db.vehicles()?;
    let (vrec, gaits) = a.design.select(&vehicles)?;
    let axis = parse_axis(&a.axis)?;
    let soils = a.soils.select(&soils_db)?;
    let (g, gravity_source) = resolve_gravity(&a.gravity, &soils)?;

    let (from, to) = axis_range(a, axis, vrec.vehicle.mass)?;
    let slip = match (axis, a.slip) {
        (Axis::Slip, _) => 0.0,
        (_, Some(s)) => s,
        (_, None) => bail!("--slip is needed when the sweep axis is {}", axis.name()),
    };
    check_range("slip", slip, 0.0, false, 1.0, false)?;
    if let Some(z) = a.sinkage_mm {
        check_range("sinkage_mm", z, 0.0, false, f64::INFINITY, true)?;
    }
    check_range("slope_deg", a.slope_deg, 0.0, false, 90.0, true)?;
    let alpha = crate::query::stepping_angle_deg(a.stepping_angle_deg, &vrec.vehicle)?;

    let (_, to_si) = axis_units(axis);
    // (--steps values are laid out even on the soil axis, which then uses one.)
    let points = a.steps as f64 * (soils.len() * gaits.len()) as f64;
    a.bound.check("sweep", points)?;

    let spec = SweepSpec {
        vehicle: &vrec.vehicle,
        soils: soils.iter().map(|r| (r.id.as_str(), &r.soil)).collect(),
        gaits,
        axis,
        values: linspace(from, to, a.steps)
            .into_iter()
            .map(|v| v * to_si)
            .collect(),
        base: Conditions {
            gravity: g,
            gait: Gait::Wave,
            slip,
            sinkage: a.sinkage_mm.map(|mm| mm * 1e-3),
            stepping_angle: alpha.to_radians(),
            slope: a.slope_deg.to_radians(),
            surcharge: 0.0,
        },
        options: a.model.options(),
        rft_zeta: (a.which.model == PredictModel::Rft).then(|| soils.iter().map(|r| r.rft_zeta).collect()),
    };
    let bar = progress_bar(spec.len() as u64, a.quiet || spec.len() < 20_000);
    bar.set_message("sweep");
    let points = spec.run(&|n| bar.inc(n)).map_err(|e| anyhow::anyhow!("{e}"))?;
    bar.finish_and_clear();

    let files = write_outputs(a, &vrec.id, &spec, &points, (g, &gravity_source), to_si)?;
    let mut out = format!(
        "{} points ({} soils × {} gaits), written:\n",
        points.len(),
        soils.len(),
        spec.gaits.len()
    );
    for f in files {
        let _ = writeln!(out, "  {}", f.display());
    }
    Ok(out)
}
