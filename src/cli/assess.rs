//! `testbed-sim assess`: GO / NO-GO for a slope. Exit 0 GO, 3 NO-GO, 2 bad input.

use std::fmt::Write as _;

use anyhow::bail;
use serde::Serialize;

use super::{
    DbArgs, Format, GravityArg, ModelArgs, Output, PointBound, SoilSelection, VehicleArgs, resolve_gravity,
};
use crate::analysis::assess::{AssessSpec, GaitVerdict, MAX_SLOPE_DEG, Statistic};
use crate::analysis::population::{Member, sample_soils};
use crate::data::SoilRecord;
use crate::terramech::Soil;
use crate::terramech::error::check_range;

/// Arguments of `assess`. The verdict is taken on the lower bound over the soils (`--soil`,
/// `--soil-class`), or on a percentile of a Monte-Carlo population of them (`--percentile`).
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct AssessArgs {
    #[command(flatten)]
    design: VehicleArgs,
    #[command(flatten)]
    soils: SoilSelection,
    /// Slope to climb [deg], in [0, 90).
    #[arg(long, value_name = "DEG")]
    slope_deg: f64,
    /// Required thrust = margin × m g sin(slope); ≥ 1.
    #[arg(long, default_value_t = 1.2)]
    margin: f64,
    /// Largest acceptable slip, at which the available thrust is evaluated (it rises with slip).
    #[arg(long, default_value_t = 0.3)]
    max_slip: f64,
    /// NO-GO if the predicted slip sinkage exceeds this [mm].
    #[arg(long, value_name = "MM")]
    max_sinkage_mm: Option<f64>,
    /// Use this percentile (0-100) of a Monte-Carlo population instead of the lower bound.
    #[arg(long)]
    percentile: Option<f64>,
    /// Monte-Carlo samples.
    #[arg(long, default_value_t = 2000)]
    samples: usize,
    /// Take the percentile over these soils instead of independent draws from the ranges:
    /// the joint samples `identify --samples` wrote for the one soil selected (its
    /// correlations kept; each row replaces the columns it names).
    #[arg(long, value_name = "FILE")]
    soil_samples: Option<std::path::PathBuf>,
    /// Monte-Carlo seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    gravity: GravityArg,
    /// Stepping angle [deg]; default: the vehicle's.
    #[arg(long, value_name = "DEG")]
    stepping_angle_deg: Option<f64>,
    #[command(flatten)]
    model: ModelArgs,
    /// Output format (table or json).
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    #[command(flatten)]
    bound: PointBound,
    #[command(flatten)]
    db: DbArgs,
}

#[derive(Serialize)]
struct GaitJson {
    gait: &'static str,
    go: bool,
    available_thrust_n: f64,
    required_thrust_n: f64,
    limiting_soil: Option<String>,
    max_sinkage_m: f64,
    max_slope_deg: f64,
    reason: String,
}

#[derive(Serialize)]
struct AssessJson {
    tool: String,
    verdict: &'static str,
    vehicle: String,
    soils: Vec<String>,
    statistic: String,
    slope_deg: f64,
    margin: f64,
    max_slip: f64,
    max_sinkage_m: Option<f64>,
    gravity_m_s2: f64,
    gravity_source: String,
    stepping_angle_deg: f64,
    vehicle_weight_n: f64,
    gaits: Vec<GaitJson>,
}

pub(super) fn run(a: &AssessArgs) -> anyhow::Result<Output> {
    let soils_db = a.db.soils()?;
    let vehicles = a.db.vehicles()?;
    let (vrec, gaits) = a.design.select(&vehicles)?;
    let records = a.soils.select(&soils_db)?;
    let (g, gravity_source) = resolve_gravity(&a.gravity, &records)?;
    check_range("slope_deg", a.slope_deg, 0.0, false, 90.0, true)?;
    check_range("margin", a.margin, 1.0, false, f64::INFINITY, true)?;
    check_range("max_slip", a.max_slip, 0.0, true, 1.0, false)?;
    if let Some(z) = a.max_sinkage_mm {
        check_range("max_sinkage_mm", z, 0.0, true, f64::INFINITY, true)?;
    }
    let alpha = crate::query::stepping_angle_deg(a.stepping_angle_deg, &vrec.vehicle)?;
    let (soils, statistic, statistic_name) = population(a, &records)?;
    let spec = AssessSpec {
        vehicle: &vrec.vehicle,
        soils,
        statistic,
        gaits,
        slope: a.slope_deg.to_radians(),
        margin: a.margin,
        max_slip: a.max_slip,
        max_sinkage: a.max_sinkage_mm.map(|mm| mm * 1e-3),
        gravity: g,
        stepping_angle: alpha.to_radians(),
        options: a.model.options(),
    };
    let verdicts = spec.run()?;
    let go = verdicts.iter().any(|v| v.go);
    let verdict = if go { "GO" } else { "NO-GO" };
    let text = match a.format {
        Format::Json | Format::Csv => {
            let doc = AssessJson {
                tool: format!("testbed-sim {}", env!("CARGO_PKG_VERSION")),
                verdict,
                vehicle: vrec.id.clone(),
                soils: records.iter().map(|r| r.id.clone()).collect(),
                statistic: statistic_name,
                slope_deg: a.slope_deg,
                margin: a.margin,
                max_slip: a.max_slip,
                max_sinkage_m: spec.max_sinkage,
                gravity_m_s2: g,
                gravity_source,
                stepping_angle_deg: alpha,
                vehicle_weight_n: vrec.vehicle.mass * g,
                gaits: verdicts.iter().map(GaitJson::from).collect(),
            };
            serde_json::to_string_pretty(&doc)? + "\n"
        }
        Format::Table => {
            let mut t = format!(
                "{verdict}: {} on a {:.1}° slope ({}), margin {}, slip ≤ {}\n",
                vrec.id, a.slope_deg, statistic_name, a.margin, a.max_slip
            );
            let weight = vrec.vehicle.mass * g;
            let _ = writeln!(t, "  gravity {g} m/s² ({gravity_source}), weight {weight:.3} N");
            t.extend(verdicts.iter().map(table_line));
            t
        }
    };
    Ok(Output {
        text,
        code: if go { 0 } else { 3 },
    })
}

/// The soils the verdict is taken over, the statistic and its description: the records
/// themselves (their lower bound), or Monte-Carlo samples of them (a percentile).
fn population(
    a: &AssessArgs,
    records: &[&SoilRecord],
) -> anyhow::Result<(Vec<(String, Soil)>, Statistic, String)> {
    if a.soil_samples.is_some() && a.percentile.is_none() {
        bail!("--soil-samples needs --percentile P (the statistic over the samples)");
    }
    let Some(p) = a.percentile else {
        let soils = records.iter().map(|r| (r.id.clone(), r.soil.clone())).collect();
        let name = format!("lower bound over {} soil(s)", records.len());
        return Ok((soils, Statistic::LowerBound, name));
    };
    check_range("percentile", p, 0.0, false, 100.0, false)?;
    if let Some(path) = &a.soil_samples {
        let [record] = records else {
            bail!(
                "--soil-samples needs exactly one --soil (the identified record the samples belong to); {} selected",
                records.len()
            );
        };
        let soils = joint_samples(path, record)?;
        a.bound.check("joint samples", soils.len() as f64)?;
        let name = format!(
            "{p}th percentile of {} joint samples of {} ({})",
            soils.len(),
            record.id,
            path.display()
        );
        return Ok((soils, Statistic::Percentile(p), name));
    }
    if a.samples < 10 {
        bail!("samples = {} is too few: allowed an integer ≥ 10", a.samples);
    }
    a.bound.check("Monte-Carlo samples", a.samples as f64)?;

    let members: Vec<Member> = records.iter().map(|r| Member::from(*r)).collect();
    let samples = sample_soils(&members, a.samples, a.seed);
    let soils = samples
        .into_iter()
        .enumerate()
        .map(|(k, s)| (format!("sample {k}"), s))
        .collect();
    let name = format!(
        "{p}th percentile of {} Monte-Carlo samples (seed {}) over {} soil(s)",
        a.samples,
        a.seed,
        records.len()
    );
    Ok((soils, Statistic::Percentile(p), name))
}

impl From<&GaitVerdict> for GaitJson {
    fn from(v: &GaitVerdict) -> GaitJson {
        GaitJson {
            gait: v.gait.name(),
            go: v.go,
            available_thrust_n: v.available,
            required_thrust_n: v.required,
            limiting_soil: v.limiting_soil.clone(),
            max_sinkage_m: v.max_sinkage,
            max_slope_deg: v.max_slope.to_degrees(),
            reason: v.reason.clone(),
        }
    }
}

/// One gait's line of the table.
fn table_line(v: &GaitVerdict) -> String {
    let limit = v
        .limiting_soil
        .as_ref()
        .map(|s| format!(", limiting soil {s}"))
        .unwrap_or_default();
    let steep = if v.max_slope.to_degrees() >= MAX_SLOPE_DEG - 1e-9 {
        format!("≥ {MAX_SLOPE_DEG}°")
    } else {
        format!("{:.2}°", v.max_slope.to_degrees())
    };
    format!(
        "  {:<7} {:<6} {}{limit}; sinkage {:.1} mm; steepest slope with this margin {steep}\n",
        v.gait.name(),
        if v.go { "GO" } else { "NO-GO" },
        v.reason,
        v.max_sinkage * 1e3
    )
}

/// The soils of a joint-samples CSV (`identify --samples`): `record` with each row's columns
/// (database fields, file units) put in, checked like any soil. Every row must name `record`
/// in its `soil` column, and every other column must be a field a sample may set.
fn joint_samples(path: &std::path::Path, record: &SoilRecord) -> anyhow::Result<Vec<(String, Soil)>> {
    let table = crate::identify::table::Table::read(path)?;
    let allowed = crate::analysis::population::SAMPLED_FIELDS;
    let soil = table.column("soil", "soil, then fields of the soil record")?;
    let mut cols = Vec::new();
    for (c, name) in table.header().iter().enumerate().filter(|&(c, _)| c != soil) {
        let Some(f) = allowed.iter().find(|f| *f == name) else {
            bail!(
                "{} line 1: column `{name}` is not a field a sample may set (allowed: {})",
                table.file,
                allowed.join(", ")
            );
        };
        cols.push((c, *f));
    }
    if cols.is_empty() {
        bail!(
            "{}: no column names a soil field (allowed: {})",
            table.file,
            allowed.join(", ")
        );
    }
    let mut soils = Vec::new();
    for (line, row) in table.rows() {
        if row[soil] != record.id {
            bail!(
                "{} line {line}: samples of soil `{}`, but --soil selects `{}`",
                table.file,
                row[soil],
                record.id
            );
        }
        let mut values = Vec::new();
        for &(c, f) in &cols {
            values.push((f, table.number(line, row, c)?));
        }
        let s = crate::analysis::population::soil_with(&record.soil, &values);
        s.validate()
            .map_err(|e| anyhow::anyhow!("{} line {line}: {e}", table.file))?;
        soils.push((format!("{} line {line}", record.id), s));
    }
    Ok(soils)
}
