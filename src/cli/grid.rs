//! `testbed-sim grid`: drawbar pull of many designs (soils × vehicles) over slip × sinkage,
//! through the prepared fast path (`analysis::grid`), as one CSV.

use std::path::PathBuf;
use std::time::Instant;

use super::{DbArgs, GravityArg, ModelArgs, PointBound, SoilSelection, resolve_gravity};
use crate::analysis::grid::design_grids;
use crate::analysis::sweep::linspace;
use crate::data::{SoilRecord, VehicleRecord};
use crate::terramech::error::check_range;
use crate::terramech::{Conditions, Gait, Soil, Vehicle};

/// Arguments of `grid`.
#[derive(Debug, Clone, clap::Args)]
pub struct GridArgs {
    #[command(flatten)]
    soils: SoilSelection,
    /// Vehicle ids (comma-separated); default: every vehicle in the database.
    #[arg(long, value_delimiter = ',')]
    vehicle: Vec<String>,
    /// Gait.
    #[arg(long, default_value = "wave")]
    gait: String,
    #[command(flatten)]
    gravity: GravityArg,
    /// Slip values from 0 to 1, ≥ 2.
    #[arg(long, default_value_t = 101)]
    slip_steps: usize,
    /// Largest sinkage [mm]; the grid runs from 0. Omitted: each slip's Lyasko sinkage.
    #[arg(long, value_name = "MM")]
    sinkage_max_mm: Option<f64>,
    /// Sinkage values, ≥ 2 (with --sinkage-max-mm).
    #[arg(long, default_value_t = 101)]
    sinkage_steps: usize,
    /// Slope [deg], in [0, 90).
    #[arg(long, value_name = "DEG", default_value_t = 0.0)]
    slope_deg: f64,
    #[command(flatten)]
    model: ModelArgs,
    /// CSV output file.
    #[arg(long, default_value = "out/grid.csv")]
    out: PathBuf,
    #[command(flatten)]
    bound: PointBound,
    #[command(flatten)]
    overwrite: super::OverwriteArgs,
    #[command(flatten)]
    db: DbArgs,
}

/// Runs `grid`.
pub fn run(a: &GridArgs) -> anyhow::Result<String> {
    let (soils, vehicles) = (a.db.soils()?, a.db.vehicles()?);
    let soil_recs = a.soils.select(&soils)?;
    let vehicle_recs: Vec<_> = if a.vehicle.is_empty() {
        vehicles.records.iter().collect()
    } else {
        a.vehicle
            .iter()
            .map(|id| vehicles.get(id).map_err(anyhow::Error::from))
            .collect::<anyhow::Result<_>>()?
    };
    let gait: Gait = a
        .gait
        .parse()
        .map_err(|e: String| anyhow::anyhow!("--gait: {e}"))?;
    let (g, g_label) = resolve_gravity(&a.gravity, &soil_recs)?;
    check_range("slope_deg", a.slope_deg, 0.0, false, 90.0, true)?;
    for (name, n) in [("slip_steps", a.slip_steps), ("sinkage_steps", a.sinkage_steps)] {
        if n < 2 {
            anyhow::bail!("--{} = {n}: allowed an integer ≥ 2", name.replace('_', "-"));
        }
    }
    crate::output::refuse_existing([a.out.as_path()], a.overwrite.force)?;
    let per_design = a.slip_steps as f64 * a.sinkage_max_mm.map_or(1.0, |_| a.sinkage_steps as f64);
    let designs = (soil_recs.len() * vehicle_recs.len()) as f64;
    a.bound.check("grid", per_design * designs)?;
    let slips = linspace(0.0, 1.0, a.slip_steps);

    let sinkages = match a.sinkage_max_mm {
        Some(mm) => {
            check_range("sinkage_max_mm", mm, 0.0, true, 1e4, false)?;
            linspace(0.0, mm * 1e-3, a.sinkage_steps)
        }
        None => Vec::new(),
    };
    let cond = Conditions {
        gravity: g,
        gait,
        slip: 0.0,
        sinkage: None,
        stepping_angle: 0.0, // each vehicle's own
        slope: a.slope_deg.to_radians(),
        surcharge: 0.0,
    };
    let soil_list: Vec<&Soil> = soil_recs.iter().map(|r| &r.soil).collect();
    let vehicle_list: Vec<&Vehicle> = vehicle_recs.iter().map(|r| &r.vehicle).collect();
    let start = Instant::now();
    let grids = design_grids(
        &soil_list,
        &vehicle_list,
        &cond,
        &slips,
        &sinkages,
        &a.model.options(),
    )?;
    let compute = start.elapsed().as_secs_f64();
    let points: usize = grids.iter().map(Vec::len).sum();

    let best = crate::output::write_file(&a.out, |w| {
        write_rows(w, &soil_recs, &vehicle_recs, gait, &slips, &sinkages, &grids)
    })?;
    Ok(format!(
        "grid: {} soils × {} vehicles × {} slips × {} = {points} points, gait {gait}, gravity {g_label}\n\
         computed in {:.3} s ({:.1} M points/s); largest drawbar pull {:.3} N ({})\nwrote {}\n",
        soil_recs.len(),
        vehicle_recs.len(),
        slips.len(),
        if sinkages.is_empty() {
            "Lyasko sinkage".to_string()
        } else {
            format!("{} sinkages", sinkages.len())
        },
        compute,
        points as f64 / compute.max(1e-9) / 1e6,
        best.0,
        best.1,
        a.out.display()
    ))
}

/// Writes one CSV row per grid point to `w`; returns the largest drawbar pull [N] and the
/// design and soil it belongs to.
fn write_rows(
    w: &mut impl std::io::Write,
    soils: &[&SoilRecord],
    vehicles: &[&VehicleRecord],
    gait: Gait,
    slips: &[f64],
    sinkages: &[f64],
    grids: &[Vec<f64>],
) -> anyhow::Result<(f64, String)> {
    writeln!(w, "soil,vehicle,gait,slip,sinkage_mm,drawbar_pull_n")?;
    let mut best = (f64::NEG_INFINITY, String::new());
    let designs = soils.iter().flat_map(|s| vehicles.iter().map(move |v| (s, v)));
    for ((s, v), grid) in designs.zip(grids) {
        for (a_i, &i) in slips.iter().enumerate() {
            if sinkages.is_empty() {
                writeln!(w, "{},{},{gait},{i},,{}", s.id, v.id, grid[a_i])?;
            }
            for (b, &z) in sinkages.iter().enumerate() {
                let dp = grid[a_i * sinkages.len() + b];
                writeln!(w, "{},{},{gait},{i},{},{dp}", s.id, v.id, z * 1e3)?;
            }
        }
        if let Some(m) = grid.iter().copied().reduce(f64::max)
            && m > best.0
        {
            best = (m, format!("{} on {}", v.id, s.id));
        }
    }
    Ok(best)
}
