//! `testbed-sim rover climb`: the steepest slope a gait climbs, walked
//! ([`crate::sim::rover::climb`]), beside `assess`'s steepest slope for the same rover, soil,
//! gait and acceptable slip (margin 1: the walk has none).

use std::fmt::Write;
use std::path::PathBuf;

use super::OverwriteArgs;
use super::rover_args::{WalkArgs, check_csv};
use crate::analysis::assess::{AssessSpec, Statistic};
use crate::sim::rover::Floor;
use crate::sim::rover::climb::{Climb, ClimbSpec, steepest_slope};
use crate::terramech::error::check_range;

/// Arguments of `rover climb`. Degrees exist only here.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct ClimbArgs {
    #[command(flatten)]
    walk: WalkArgs,
    /// The largest slip at which a walk counts as climbing (`assess`'s --max-slip), in (0, 1];
    /// the default, 1, counts every walk that advances.
    #[arg(long, default_value_t = 1.0)]
    max_slip: f64,
    /// Stop when the bracket of the steepest slope is this narrow [deg].
    #[arg(long, default_value_t = 1.0, value_name = "DEG")]
    resolution_deg: f64,
    /// The steepest tilt walked [deg], in (0, 45).
    #[arg(long, default_value_t = 40.0, value_name = "DEG")]
    max_tilt_deg: f64,
    /// Write the walks as CSV to FILE (atomically).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    #[command(flatten)]
    overwrite: OverwriteArgs,
}

pub(super) fn run(a: &ClimbArgs) -> anyhow::Result<String> {
    let w = a.walk.setup()?;
    check_range("--max-slip", a.max_slip, 0.0, true, 1.0, false)?;
    check_range("--max-tilt-deg", a.max_tilt_deg, 0.0, true, 45.0, true)?;
    check_range(
        "--resolution-deg",
        a.resolution_deg,
        0.0,
        true,
        a.max_tilt_deg,
        false,
    )?;
    check_csv(a.csv.as_deref(), a.overwrite.force)?;
    let spec = ClimbSpec {
        max_slip: a.max_slip,
        resolution: a.resolution_deg.to_radians(),
        max_tilt: a.max_tilt_deg.to_radians(),
        settle_cycles: a.walk.settle_cycles,
        measure_cycles: a.walk.measure_cycles,
    };
    let climb = steepest_slope(&w.record, &w.config, &spec)?;
    let Floor::Soil(contact) = &w.config.floor else {
        anyhow::bail!("rover climb walks on a soil, and its settings hold a rigid floor");
    };
    let gait = w.config.gait.model_gait();
    let assess = AssessSpec {
        vehicle: &w.record.vehicle,
        soils: vec![(w.soil_id.clone(), contact.soil.clone())],
        statistic: Statistic::LowerBound,
        gaits: vec![gait],
        slope: climb.steepest(),
        margin: 1.0,
        max_slip: a.max_slip,
        max_sinkage: None,
        gravity: w.gravity,
        stepping_angle: w.record.vehicle.stepping_angle,
        options: contact.options,
    };
    let model_slope = assess.max_slope(gait)?;
    let (available, _, sinkage) = assess.available(gait, climb.steepest())?;
    if let Some(out) = &a.csv {
        crate::output::write(out, csv(&climb))?;
    }
    let head = format!(
        "rover {} on {}, {gait:?} gait, no tether: the steepest slope climbed at slip ≤ {}\n",
        w.record.id, w.soil_id, a.max_slip
    );
    let model = format!(
        "LPTPT (assess, margin 1, slip {}, Lyasko sinkage): steepest {:.1}°; at {:.1}° its pull {available:.3} N against m g sin θ {:.3} N, sinkage {:.1} mm\n",
        a.max_slip,
        model_slope.to_degrees(),
        climb.steepest().to_degrees(),
        assess.required(climb.steepest()),
        sinkage * 1e3
    );
    Ok(head + &table(&climb) + &verdict(&climb) + &model)
}

/// The walks by tilt.
fn table(c: &Climb) -> String {
    let mut walks: Vec<_> = c.walks.iter().collect();
    walks.sort_by(|a, b| a.tilt.total_cmp(&b.tilt));
    let mut s = format!(
        "{:>7} {:>11} {:>7} {:>11} {:>12} {:>13} {:>7}\n",
        "tilt °", "speed mm/s", "slip", "sinkage mm", "loaded feet", "body contact", "climbs"
    );
    for w in walks {
        let tilt = w.tilt.to_degrees();
        let Some(p) = &w.point else {
            let t = w.diverged.map_or(String::new(), |d| format!("{:.3}", d.t));
            let _ = writeln!(
                s,
                "{tilt:>7.2}   diverged at t = {t} s, nothing measured {:>21}",
                "no"
            );
            continue;
        };
        let _ = writeln!(
            s,
            "{tilt:>7.2} {:>11.2} {:>7.3} {:>11.2} {:>12.2} {:>13} {:>7}",
            p.speed * 1e3,
            p.slip,
            p.sinkage * 1e3,
            p.loaded_feet,
            p.body_contact_steps,
            if w.climbs { "yes" } else { "no" }
        );
    }
    s
}

/// The bracket in words.
fn verdict(c: &Climb) -> String {
    match (c.climbed, c.failed) {
        (Some(lo), Some(hi)) => format!(
            "simulated: climbs at {:.2}°, not at {:.2}°: steepest {:.1}° (± {:.1}°)\n",
            lo.to_degrees(),
            hi.to_degrees(),
            c.steepest().to_degrees(),
            0.5 * (hi - lo).to_degrees()
        ),
        (Some(lo), None) => format!(
            "simulated: climbs even at {:.2}°, the steepest tilt walked (raise --max-tilt-deg, below 45)\n",
            lo.to_degrees()
        ),
        (None, _) => "simulated: does not climb even on the level floor at this slip\n".to_string(),
    }
}

/// The walks as CSV (SI), in the order walked.
fn csv(c: &Climb) -> String {
    let mut s = String::from(
        "tilt_rad,speed_m_s,slip,sinkage_m,loaded_feet,soil_thrust_n,swing_drag_n,body_contact_steps,climbs,diverged_at_s\n",
    );
    for w in &c.walks {
        let cells = w.point.map_or(",,,,,,".to_string(), |p| {
            format!(
                "{},{},{},{},{},{},{}",
                p.speed, p.slip, p.sinkage, p.loaded_feet, p.soil_thrust, p.swing_drag, p.body_contact_steps
            )
        });
        let diverged = w.diverged.map_or(String::new(), |d| d.t.to_string());
        let _ = writeln!(s, "{},{cells},{},{diverged}", w.tilt, w.climbs);
    }
    s
}
