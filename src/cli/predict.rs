//! `testbed-sim predict`: one vehicle, one soil, one operating point.

use anyhow::Context;

use super::report::PredictReport;
use super::{DbArgs, Format, GravityArg, ModelArgs, VehicleArgs};
use crate::terramech::error::check_range;
use crate::terramech::{Conditions, predict};

/// Arguments of `predict`. Non-SI units (deg, mm) exist only here.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct PredictArgs {
    #[command(flatten)]
    design: VehicleArgs,
    /// Soil id (see `testbed-sim soils`).
    #[arg(long)]
    soil: String,
    #[command(flatten)]
    gravity: GravityArg,
    /// Slip ratio i = 1 - V/Vt in [0, 1] (1 = no forward motion, as on the arm rig).
    #[arg(long)]
    slip: f64,
    /// Sinkage [mm]. Omitted: the predicted (Bekker + Lyasko) slip sinkage.
    #[arg(long, value_name = "MM")]
    sinkage_mm: Option<f64>,
    /// Stepping angle from the horizontal [deg], in [20, 90]. Default: the vehicle's.
    #[arg(long, value_name = "DEG")]
    stepping_angle_deg: Option<f64>,
    /// Slope [deg], in [0, 90): loads use cos, the climbing demand m g sin.
    #[arg(long, value_name = "DEG", default_value_t = 0.0)]
    slope_deg: f64,
    /// Surcharge on the soil surface [Pa].
    #[arg(long, value_name = "PA", default_value_t = 0.0)]
    surcharge_pa: f64,
    #[command(flatten)]
    model: ModelArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    #[command(flatten)]
    db: DbArgs,
}

/// Parses `earth | mars | moon | <m/s²>` (see [`crate::data::parse_gravity`]).
pub fn parse_gravity(s: &str) -> anyhow::Result<f64> {
    crate::data::parse_gravity(s).map_err(|e| {
        if e.value.is_nan() {
            anyhow::anyhow!(
                "gravity = '{s}' is not understood: allowed earth, mars, moon or a number in m/s² (> 0)"
            )
        } else {
            e.into()
        }
    })
}

pub(super) fn run(a: &PredictArgs) -> anyhow::Result<String> {
    let soils = a.db.soils()?;
    let vehicles = a.db.vehicles()?;
    let (vrec, gaits) = a.design.select(&vehicles)?;
    let srec = soils.get(&a.soil)?;

    // Edge conversions and range checks, each naming the flag's field.
    check_range("slip", a.slip, 0.0, false, 1.0, false)?;
    if let Some(z) = a.sinkage_mm {
        check_range("sinkage_mm", z, 0.0, false, f64::INFINITY, true)?;
    }
    check_range("slope_deg", a.slope_deg, 0.0, false, 90.0, true)?;
    check_range("surcharge_pa", a.surcharge_pa, 0.0, false, f64::INFINITY, true)?;
    let stepping_angle_deg = super::stepping_angle_deg(a.stepping_angle_deg, &vrec.vehicle)?;
    let (g, gravity_source) = super::resolve_gravity(&a.gravity, &[srec])?;
    let gait = match gaits.as_slice() {
        [gait] => *gait,
        _ if a.design.gait.is_empty() => gaits[0],
        _ => anyhow::bail!("gait = '{}': predict takes one gait", a.design.gait.join(",")),
    };

    let cond = Conditions {
        gravity: g,
        gait,
        slip: a.slip,
        sinkage: a.sinkage_mm.map(|mm| mm * 1e-3),
        stepping_angle: stepping_angle_deg.to_radians(),
        slope: a.slope_deg.to_radians(),
        surcharge: a.surcharge_pa,
    };
    let options = a.model.options();
    let p = predict(&vrec.vehicle, &srec.soil, &cond, &options)
        .with_context(|| format!("vehicle '{}' on soil '{}'", vrec.id, srec.id))?;
    let report = PredictReport::new(vrec, srec, &cond, &options, &p, &gravity_source);
    Ok(match a.format {
        Format::Json => serde_json::to_string_pretty(&report)? + "\n",
        Format::Csv => report.to_csv(),
        Format::Table => report.to_table(),
    })
}
