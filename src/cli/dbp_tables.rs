//! `rover dbp`'s and `rover run`'s tables and CSV: the drawbar points walked, LPTPT's
//! gait-summed pull beside each (at the vehicle's stepping angle and at the rake the stance
//! feet pushed with), and the single-leg testbed's column where `rover dbp` ran it.

use std::fmt::Write;

use crate::data::VehicleRecord;
use crate::sim::rover::RoverModel;
use crate::sim::rover::drawbar::{self, DrawbarPoint};
use crate::validation::StrokePoint;

/// LPTPT beside each point: at the vehicle's stepping angle, and at the rake the stance feet
/// pushed with (which the model may refuse: said in the table).
pub(super) fn lptpt_columns(
    model: &RoverModel,
    record: &VehicleRecord,
    points: &[DrawbarPoint],
) -> anyhow::Result<(Vec<Option<drawbar::Lptpt>>, Vec<AtRake>)> {
    let (mut lptpt, mut at_rake) = (Vec::with_capacity(points.len()), Vec::with_capacity(points.len()));
    for p in points {
        let angle = record.vehicle.stepping_angle;
        lptpt.push(drawbar::lptpt(model, record, p.slip, p.sinkage, angle)?);
        let rake = drawbar::lptpt(model, record, p.slip, p.sinkage, lptpt_rake(p.stance_rake));
        at_rake.push(rake.map_err(|e| format!("{e:#}")));
    }
    Ok((lptpt, at_rake))
}

/// How far past LPTPT's largest stepping angle, 90°, a stance rake is held at 90° [deg]: a
/// vertical leg's stance feet lean over the soil they push by a fraction of a degree (SAFER-1's
/// wave 90.0°, the crawl 90.7-90.9°), which the model's domain [20°, 90°] would refuse.
const HELD_PAST_90_DEG: f64 = 5.0;

/// The stepping angle LPTPT is evaluated at for a stance rake [rad]: the rake, held at 90°
/// up to [`HELD_PAST_90_DEG`] past it (beyond, the model refuses it, and the table says so).
fn lptpt_rake(rake: f64) -> f64 {
    let right = std::f64::consts::FRAC_PI_2;
    if rake > right && rake <= right + HELD_PAST_90_DEG.to_radians() {
        right
    } else {
        rake
    }
}

/// The single-leg testbed at a point: its stroke and the legs in stance it is multiplied by,
/// or why there is none (shown in the table; the CSV's cells are left empty).
pub(super) type TestbedPoint = Result<(StrokePoint, u32), String>;

/// The points as CSV (SI), each row with the run's vehicle, soil, gait and commanded speed.
pub(super) fn dbp_csv(
    model: &RoverModel,
    soil: &str,
    points: &[DrawbarPoint],
    lptpt: &[Option<drawbar::Lptpt>],
    at_rake: &[AtRake],
    testbed: &[TestbedPoint],
    gaps: Option<&[drawbar::Gap]>,
) -> String {
    let c = model.config();
    let mut s = String::from(
        "vehicle,soil,gait,commanded_speed_m_s,pull_n,pull_over_weight,speed_m_s,slip,sinkage_m,loaded_feet,soil_thrust_n,swing_drag_n,sideways_speed_m_s,body_contact_steps,\
         sim_ho_n,sim_fd_n,sim_fa_n,sim_ff_n,sim_sole_tilt_n,lptpt_dp_n,lptpt_ho_n,lptpt_fd_n,lptpt_fa_n,lptpt_ff_n,\
         stance_rake_rad,lptpt_rake_dp_n,lptpt_rake_ho_n,lptpt_rake_fd_n,lptpt_rake_fa_n,lptpt_rake_ff_n,\
         testbed_slip,testbed_sinkage_m,testbed_ho_n,testbed_fd_n,testbed_fa_n,testbed_ff_n,testbed_leg_force_n,testbed_legs,testbed_dp_n,\
         stance_feet,planned_feet,stance_load_n,stance_sinkage_m,stance_face_depth_m,face_in_soil,gap_lptpt_n,gap_sinkage_n,\
         gap_trench_n,gap_load_n,gap_overlap_n,gap_mobilised_n,gap_unloaded_n,gap_swing_n,gap_slope_n,gap_momentum_n\n",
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
    for (k, (((p, l), r), tb)) in points.iter().zip(lptpt).zip(at_rake).zip(testbed).enumerate() {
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
        let gap = gap_cells(p, gaps.and_then(|g| g.get(k)));
        let l = format!(
            "{},{rake},{},{rig},{gap}",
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

/// The CSV's stance and gap cells of `p` (the gap's empty where there is none).
fn gap_cells(p: &DrawbarPoint, gap: Option<&drawbar::Gap>) -> String {
    let stance = [
        p.stance_feet,
        p.planned_feet,
        p.stance_load,
        p.stance_sinkage,
        p.stance_face_depth,
        p.face_in_soil,
    ];
    let gap = gap.map_or(",,,,,,,,,".into(), |g| g.terms().map(|v| v.to_string()).join(","));
    format!("{},{gap}", stance.map(|v| v.to_string()).join(","))
}

/// LPTPT at the rake a stance foot pushed with, or why the model refuses it.
pub(super) type AtRake = Result<Option<drawbar::Lptpt>, String>;

/// LPTPT's leg and drawbar pull at the stance feet's mean rake (its stepping angle) beside the
/// vehicle's.
pub(super) fn rake_table(points: &[DrawbarPoint], at_rake: &[AtRake]) -> String {
    let mut s = String::from(
        "\nLPTPT at the stance feet's mean face rake (the stepping angle they pushed with; a rake up to 5° past 90° held at 90°, LPTPT's largest):\n",
    );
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
pub(super) fn dbp_table(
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    // A stance rake a little past 90° is LPTPT's 90°; below 90° or further past, the rake
    // itself (the model refuses the latter, and the table says so); no rake stays none.
    #[test]
    fn a_rake_just_past_90_degrees_is_held_there() {
        assert_eq!(lptpt_rake(90.7f64.to_radians()), FRAC_PI_2);
        assert_eq!(lptpt_rake(94.9f64.to_radians()), FRAC_PI_2);
        assert_eq!(lptpt_rake(80f64.to_radians()), 80f64.to_radians());
        assert_eq!(lptpt_rake(96f64.to_radians()), 96f64.to_radians());
        assert!(lptpt_rake(f64::NAN).is_nan());
    }
}

/// LPTPT's gait-summed pull to the tether's, term by term ([`drawbar::gap`]), at each point,
/// with `plan` legs in stance by LPTPT's gait; nothing on the rigid floor (`gaps` `None`).
pub(super) fn gap_table(points: &[DrawbarPoint], gaps: Option<&[drawbar::Gap]>, plan: u32) -> String {
    let Some(gaps) = gaps else {
        return String::new();
    };
    let mut s = String::from(
        "\nLPTPT's pull to the tether's, term by term [N] (LPTPT at the vehicle's stepping angle and the rover's slip, \
         its face terms evaluated foot-step by foot-step; sinkage: each stance foot's own sinkage, not every loaded foot's \
         mean; trench: each stance face at its depth below the deformed surface ahead, not its sole's sinkage; load: a \
         stance foot's measured load, not the equal share; overlap: the loaded stance feet measured, not LPTPT's n; \
         mobilised: what they carried less LPTPT there; unloaded: stance feet below the load threshold; swing: the swing \
         feet's drag; slope: the weight along the rails; momentum: the rest, the change of momentum):\n",
    );
    let _ = writeln!(
        s,
        "{:>7} {:>7} {:>7} {:>6} {:>6} {:>6} {:>4} |{}= {:>7}",
        "pull/W",
        "sink mm",
        "face mm",
        "in soil",
        "load N",
        "stance",
        "n",
        [
            "LPTPT",
            "sinkage",
            "trench",
            "load",
            "overlap",
            "mobilised",
            "unloaded",
            "swing",
            "slope",
            "momentum"
        ]
        .map(|h| format!("{h:>9} "))
        .concat(),
        "tether"
    );
    for (p, g) in points.iter().zip(gaps) {
        let terms = g.terms();
        let flag = if p.body_contact_steps > 0 || p.speed < 0.0 {
            "  not a measurement: the rover went back or its body met the soil"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "{:>7.3} {:>7.2} {:>7.2} {:>6.2} {:>6.3} {:>6.2} {plan:>4} |{}= {:>7.3}{flag}",
            p.fraction,
            p.stance_sinkage * 1e3,
            p.stance_face_depth * 1e3,
            p.face_in_soil,
            p.stance_load,
            p.stance_feet,
            terms.map(|t| format!("{t:>9.3} ")).concat(),
            p.pull
        );
    }
    s + &mobilised_table(points, gaps)
}

/// `mobilised` per loaded stance foot, by LPTPT's terms.
fn mobilised_table(points: &[DrawbarPoint], gaps: &[drawbar::Gap]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nmobilised, per loaded stance foot, by LPTPT's terms [N] (simulated less LPTPT at the foot's load and face depth; \
         Ho's part is a model gap at every level, Fd's and Ff's hold the reserve the tether did not ask for below the \
         traction limit; Fa is minus LPTPT's, the simulated shank meeting no soil):"
    );
    let _ = writeln!(
        s,
        "{:>7} | {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "pull/W", "Ho", "Fd", "Fa", "Ff", "tilt", "sum"
    );
    for (p, g) in points.iter().zip(gaps) {
        let m = g.mobilised_terms;
        let _ = writeln!(
            s,
            "{:>7.3} | {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3}",
            p.fraction,
            m.shear_ho,
            m.draught_fd,
            m.active_fa,
            m.friction_ff,
            m.sole_tilt,
            m.total()
        );
    }
    s
}
