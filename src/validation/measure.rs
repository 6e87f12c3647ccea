//! One run of the suite measured from its readings: a static press, a driven stroke, the
//! carriage's dynamics with the leg lifted.

use serde::Serialize;

use anyhow::Context;

use super::sole_law::{LINE_SPACING, SoleLine};
use super::suite::{DynamicsRun, TrenchRun};
use super::{
    DynamicsCheck, DynamicsKind, FLOOR_REACH, RftPoint, StrokePoint, Suite, TrenchPoint, model_soil,
};
use crate::data::{SoilDb, SoilRecord};
use crate::readings::{Capture, Masses, Window, acceleration, capture_run, leg_state, slope, window_mean};
use crate::sim::math::{DQuat, DVec3};
use crate::sim::run::RunSummary;
use crate::sim::scenario::ResolvedScenario;
use crate::sim::soil_contact::{ContactModel, LawEdits, MIN_PUSH_SPEED, follow_rise};
use crate::sim::testbed::CarriageMode;
use crate::terramech::rft::GENERIC;
use crate::terramech::{FootShape, LegState, Soil, bekker, evaluate_leg, lyasko, rft_leg, rft3d};

/// The static press of one soil and foot: sinkage and load at the end of the settle.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct StaticPoint {
    /// Sinkage from motion capture over the last 50 ms [m].
    pub sinkage_m: f64,
    /// The F/T sensor's load plus the foot's weight [N].
    pub normal_n: f64,
    /// Bekker's z₀ at that load [m].
    pub bekker_m: f64,
}

/// Runs a static press: the sole flat and loading slowly along the Bekker curve, so the
/// sinkage is z₀ at the load of the moment (less the damper's share).
pub(super) fn measure_static(
    suite: &Suite,
    r: &ResolvedScenario,
    urdf: &str,
    m: Masses,
    soils: &SoilDb,
) -> anyhow::Result<StaticPoint> {
    let (_, c) = capture_run(r, urdf, suite.seed)?;
    let t1 = suite.stroke.settle_s;
    let t0 = t1 - 0.05;
    let (base_z, n) = window_mean(&c.markers, |p| p.0, |p| p.2, t0, t1);
    let (fz, _) = window_mean(&c.wrench, |w| w.t, |w| w.force[2], t0, t1);
    let window = c.markers.iter().filter(|p| (t0..=t1).contains(&p.0));
    let Some(rise) = slope(window.map(|p| (p.0, p.2))) else {
        anyhow::bail!("no motion-capture samples in the last 50 ms of the static press");
    };
    let (soil, foot) = (model_soil(soils, r)?, &r.contact.leg.foot);
    let _ = n;
    // The sole carries the load less what the contact's damper takes at the sinking speed
    // (the simulation's regulariser, c_n A ż: a known difference, measured here).
    let normal = fz + m.foot * r.gravity + r.contact.damping * foot.area() * rise;
    Ok(StaticPoint {
        sinkage_m: -base_z,
        normal_n: normal,
        bekker_m: bekker::static_sinkage(normal, foot.area(), foot.bekker_b(), soil.k_c, soil.k_phi, soil.n),
    })
}

/// The suite's window of `c` (the hip between `window_start_deg` and `window_end_deg`).
pub(super) fn suite_window(suite: &Suite, c: &Capture, foot_weight: f64) -> anyhow::Result<Window> {
    let t0 = suite.time_at_hip(suite.stroke.window_start_deg);
    let t1 = suite.time_at_hip(suite.stroke.window_end_deg);
    Window::between(c, t0, t1, foot_weight)
}

pub(super) fn measure_stroke(
    suite: &Suite,
    r: &ResolvedScenario,
    urdf: &str,
    m: Masses,
    slip_set: f64,
    soils: &SoilDb,
) -> anyhow::Result<StrokePoint> {
    let run = capture_run(r, urdf, suite.seed)?;
    let w = suite_window(suite, &run.1, r.foot_weight(m.foot))?;
    let sole = sole_against_its_law(model_soil(soils, r)?, r, &run.1)?;
    stroke_point(r, slip_set, soils, (&run.0, &run.1, &sole[..]), &w)
}

/// A trench run ([`TrenchRun`]): its first push (fresh soil) and its second (into the first's
/// trench) measured in the suite's window of each, and the second face's depth below the
/// trench's floor as the sole's replayed laws left it.
pub(super) fn measure_trench(
    suite: &Suite,
    run: &TrenchRun,
    r: &ResolvedScenario,
    urdf: &str,
    m: Masses,
    soils: &SoilDb,
) -> anyhow::Result<TrenchPoint> {
    let Some(period) = r.gait.map(|g| g.period(&r.hip)) else {
        anyhow::bail!("trench run '{}': its scenario has no [gait]", run.name);
    };
    let (summary, capture) = capture_run(r, urdf, suite.seed)?;
    let weight = r.foot_weight(m.foot);
    let first = suite_window(suite, &capture, weight)?;
    let (t0, t1) = (first.t0 + period, first.t1 + period);
    if t1 > r.scenario.duration_s {
        anyhow::bail!(
            "trench run '{}': the second window ends at {t1:.3} s, after the run's {:.3} s",
            run.name,
            r.scenario.duration_s
        );
    }
    let second = Window::between(&capture, t0, t1, weight)?;
    let soil = model_soil(soils, r)?;
    let sole = sole_against_its_law(soil, r, &capture)?;
    let parts = (&summary, &capture, &sole[..]);
    let (first, second_point) = (
        stroke_point(r, run.slip, soils, parts, &first)?,
        stroke_point(r, run.slip, soils, parts, &second)?,
    );
    let [depth, floor, drop] = trench_floor(run, &sole, (t0, t1))?;
    let state = LegState {
        sinkage: depth,
        ..leg_state(&second, r, second.slip)
    };
    let model = &r.contact;
    let at_depth = evaluate_leg(soil, &model.leg, &state, &model.options)?;
    Ok(TrenchPoint {
        name: run.name.clone(),
        soil: run.soil.clone(),
        foot: run.foot.clone(),
        face_depth_below_floor_m: depth,
        floor_m: floor,
        floor_drop_m: drop,
        predicted_fd_n: at_depth.forces.draught_fd,
        first,
        second: second_point,
    })
}

/// The loaded face's mean depth below the trench's floor, the floor's mean depth, and how much
/// deeper the floor lies [`FLOOR_REACH`] face depths ahead [m], over the window (t0, t1) [s],
/// from the sole's replay; an error unless the face is below a floor at every step of it (the
/// face on fresh soil ahead of the trench, or above its floor, is no stroke into the trench: a
/// slip too low for the suite's stroke).
fn trench_floor(run: &TrenchRun, sole: &[(f64, [f64; 5])], (t0, t1): (f64, f64)) -> anyhow::Result<[f64; 3]> {
    let window = sole.iter().filter(|(t, _)| (t0..=t1).contains(t));
    let (mut n, mut sum) = (0usize, [0.0; 3]);
    for (t, [_, _, d, f, far]) in window {
        if *f <= 0.0 || *d <= 0.0 {
            anyhow::bail!(
                "trench run '{}': at {t:.3} s the second push's face is not below the first push's trench floor (floor {:.3} mm, face {:.3} mm below it): raise its slip",
                run.name,
                f * 1e3,
                d * 1e3
            );
        }
        n += 1;
        sum = [sum[0] + d, sum[1] + f, sum[2] + far - f];
    }
    if n == 0 {
        anyhow::bail!(
            "trench run '{}': no recorded soil contact in the second window",
            run.name
        );
    }
    Ok(sum.map(|s| s / n as f64))
}

/// One stroke's point over the window `w` of its run (`summary`, `capture`, and the sole's
/// replay of its laws from [`sole_against_its_law`]).
fn stroke_point(
    r: &ResolvedScenario,
    slip_set: f64,
    soils: &SoilDb,
    (summary, capture, sole): (&RunSummary, &Capture, &[(f64, [f64; 5])]),
    w: &Window,
) -> anyhow::Result<StrokePoint> {
    let model = &r.contact;
    // The model's soil is the record's, whatever perturbation the simulated soil carries.
    let soil = model_soil(soils, r)?;
    let state = leg_state(w, r, w.slip);
    let e = evaluate_leg(soil, &model.leg, &state, &model.options)?;
    let foot = &model.leg.foot;
    let (normal, slip, sinkage) = (w.normal, w.slip, w.sinkage);
    let z0 = bekker::static_sinkage(normal, foot.area(), foot.bekker_b(), soil.k_c, soil.k_phi, soil.n);
    let soil_parts = mean_over(&capture.soil, w.t0, w.t1);
    let sole = mean_over(sole, w.t0, w.t1);
    Ok(StrokePoint {
        slip_set,
        slip,
        carriage_speed_m_s: w.v,
        stroke_speed_m_s: w.vt,
        normal_n: normal,
        // The sensor reads the foot's push on it, which is the soil's force on the foot; the
        // soil resists the backward slip, so it is forward (+x) on a slipping foot.
        force_n: w.fx,
        load_cell_n: load_cell(capture, w)?,

        predicted_force_n: e.forces.total(),
        predicted_components_n: [
            e.forces.shear_ho,
            e.forces.draught_fd,
            e.forces.active_fa,
            e.forces.friction_ff,
        ],
        simulated_components_n: [soil_parts[0], soil_parts[1], soil_parts[2], soil_parts[3]],
        face_depth_m: soil_parts[4],
        sinkage_m: sinkage,
        predicted_sinkage_m: lyasko::slip_sinkage(z0, state.slip),
        static_sinkage_m: z0,
        sole_normal_n: sole[0],
        sole_law_normal_n: sole[1],
        samples: w.samples,
        volume_imbalance: summary.soil_volumes.imbalance(),
        rft: rft_point(
            soils.get(&r.soil_id)?,
            r,
            sinkage,
            &window_motions(capture, w, *foot, (r.scenario.dt_s, model.mobilisation_length)),
        )?,
        wall_s: summary.wall_s,
    })
}

/// (t, [the sole's own vertical force, the nodes' laws along its recorded motion [N], the
/// loaded face's depth below the replayed surface ahead of it, that surface's depth below the
/// undisturbed one, and its depth [`FLOOR_REACH`] face depths further ahead [m]]) at every
/// recorded step of the run, the laws those of the soil's
/// record, unedited (whatever the simulated soil's perturbation or mutation). The depth is the
/// sole's edge on the side the face's force acts (its parts' sum's sign) below the surface
/// the replayed nodes left just beyond it: in a trench, the face's depth below its floor,
/// where the recorded sole left it less the laws' elastic rebound, not read from the
/// simulated height field.
fn sole_against_its_law(
    soil: &Soil,
    r: &ResolvedScenario,
    capture: &Capture,
) -> anyhow::Result<Vec<(f64, [f64; 5])>> {
    let reference = ContactModel {
        soil: soil.clone(),
        edits: LawEdits::NONE,
        ..r.contact.clone()
    };
    let laws = reference.laws().context("the sole's reference laws")?;
    let foot = r.contact.leg.foot;
    let mut line = SoleLine::new(laws.nodes, foot);
    Ok(capture
        .sole
        .iter()
        .zip(&capture.soil)
        .map(|(&(t, base, rotation, normal), (_, parts))| {
            let law = line.step(base, rotation);
            let side = if parts[1] + parts[2] + parts[3] < 0.0 {
                -1.0
            } else {
                1.0
            };
            let edge = face_point(base, rotation, foot, side, 0.0);
            let ahead = line.surface_at(edge.x - side * LINE_SPACING);
            let reach = LINE_SPACING + FLOOR_REACH * (ahead - edge.z).max(0.0);
            let far = line.surface_at(edge.x - side * reach);
            (t, [normal, law, ahead - edge.z, -ahead, -far])
        })
        .collect())
}

/// The load cell's pull over the window [N] (the drive's force on the carriage, reversed).
fn load_cell(capture: &Capture, w: &Window) -> anyhow::Result<f64> {
    match window_mean(&capture.tow, |p| p.0, |p| p.1, w.t0, w.t1) {
        (_, 0) => anyhow::bail!(
            "no load cell reading in the window {:.3}–{:.3} s: the suite's [sensors] must record it",
            w.t0,
            w.t1
        ),
        (mean, _) => Ok(-mean),
    }
}

/// The loaded face's rake [rad] and its rise per unit of push [-] (its direction of motion) at
/// each recorded step in the window. The rake from the sole's recorded pose (the leg's axis)
/// and the side the face's force pushes; the rise from the displacement between consecutive
/// recorded poses of the point the face's force acts at (the sole's edge on the side it loaded
/// the step before, a third of that step's face depth above it), followed over the
/// mobilisation length as the soil's `follow_rise` does (at `dt` [s], `mobilisation` [m]), kept
/// while it pushes slower than the soil's `MIN_PUSH_SPEED` and forgotten while the face had no
/// depth (the filter and the threshold are shared with the soil: a consistency check of the
/// motion's plumbing, not of the filter): the foot's geometry and motion, not the rake or the
/// motion the simulated soil used (so that a soil taking the wrong ones is seen, G4's
/// `rake_plus_10` and `level_face_motion`).
fn window_motions(
    capture: &Capture,
    w: &Window,
    foot: FootShape,
    (dt, mobilisation): (f64, f64),
) -> Vec<(f64, f64)> {
    // The side the face's force acts on (its parts' sum, signed as the force); an unloaded
    // face is the one the base's motion `dx` pushes into, as the soil takes it.
    let side = |parts: &[f64; 5], dx: f64| match parts[1] + parts[2] + parts[3] {
        f if f > 0.0 => 1.0,
        f if f < 0.0 => -1.0,
        _ if dx != 0.0 => -dx.signum(),
        _ => 1.0,
    };
    let steps: Vec<_> = capture.soil.iter().zip(&capture.sole).collect();
    let mut rise = 0.0;
    let mut out = Vec::new();
    for pair in steps.windows(2) {
        let (((_, before), (_, b0, q0, _)), ((t, parts), (_, b1, q1, _))) = (pair[0], pair[1]);
        let s0 = side(before, b1.x - b0.x);
        let p = face_point(*b1, *q1, foot, s0, before[4]);
        let dp = p - (*b0 + *q0 * (q1.inverse() * (p - *b1)));
        let push = -s0 * dp.x;
        if before[4] == 0.0 {
            rise = 0.0;
        }
        if push > MIN_PUSH_SPEED * dt {
            rise = follow_rise(rise, push, dp.z, mobilisation);
        }
        if (w.t0..=w.t1).contains(t) {
            let axis = *q1 * DVec3::Z;
            out.push((axis.z.atan2(side(parts, 0.0) * axis.x), rise));
        }
    }
    out
}

/// The point the face's force acts at for a sole at `base`, `rotation`, loading the face on
/// side `s` (±1) at `depth` [m]: its edge there, a third of the depth above it.
fn face_point(base: DVec3, rotation: DQuat, foot: FootShape, s: f64, depth: f64) -> DVec3 {
    let (ex, n) = (rotation * DVec3::X, rotation * DVec3::Z);
    let half = match foot {
        FootShape::Rectangle { length, .. } => 0.5 * length * ex.x.abs(),
        FootShape::Circle { radius } => radius,
    };
    let dx = -s * half;
    DVec3::new(base.x + dx, base.y, base.z - n.x / n.z * dx + depth / 3.0)
}

/// RFT at the measured `sinkage` [m] and the model's stepping angle, on the soil's record (not
/// the simulated soil's perturbation); its forces only where RFT applies. The faces (planar,
/// and 3-D with its flanks) are the means over the leg's rake and direction of motion at the
/// window's steps (`motions`, [rad] and [-]): the 3-D fit is steep beside a vertical plate and
/// jumps across it (see `model/`'s `rft3d`), and a face sinking as it pushes meets the soil at
/// another angle, so at the model's 90° and a level motion alone the same law over the same
/// geometry would differ by the stroke's ±2° of rake and its motion's tilt.
fn rft_point(
    record: &SoilRecord,
    r: &ResolvedScenario,
    sinkage: f64,
    motions: &[(f64, f64)],
) -> anyhow::Result<RftPoint> {
    let (leg, alpha, g) = (&r.contact.leg, r.contact.stepping_angle, r.gravity);
    let share = rft_leg::cohesion_share(&record.soil, leg, sinkage, alpha, g)?;
    let mean = |f: &dyn Fn(f64, f64) -> f64| {
        motions.iter().map(|&(a, rise)| f(a, rise)).sum::<f64>() / motions.len() as f64
    };
    // (sole, face) of the planar law, where RFT applies.
    let planar = rft_leg::check_domain(&record.id, record.rft_zeta, share, sinkage)
        .ok()
        .filter(|_| !motions.is_empty())
        .map(|zeta| {
            let zeta = rft_leg::zeta_at(zeta, g);
            let at = |a: f64, rise: f64| rft_leg::leg_forces_moving(&GENERIC, zeta, leg, sinkage, a, rise);
            (
                at(alpha, 0.0).sole_thrust,
                mean(&|a, rise| at(a, rise).face_thrust),
            )
        });
    let s = &record.soil;
    let (xi, mu_s) = (
        rft3d::xi_n(s.bulk_density, s.friction_angle.tan(), g),
        s.soil_tool_friction.tan(),
    );
    let at = |a: f64, rise: f64| rft_leg::leg_forces_3d_moving(xi, mu_s, leg, sinkage, a, rise);
    // (sole, face + flanks), where RFT applies.
    let parts_3d = (share <= rft_leg::MAX_COHESION_SHARE && !motions.is_empty()).then(|| {
        let face = mean(&|a, rise| {
            let f = at(a, rise);
            f.face_thrust + f.flank_thrust
        });
        (at(alpha, 0.0).sole_thrust, face)
    });
    Ok(RftPoint {
        stepping_angle_deg: alpha.to_degrees(),
        cohesion_share: share,
        face_n: planar.map(|(_, face)| face),
        total_n: planar.map(|(sole, face)| sole + face),
        face_3d_n: parts_3d.map(|(_, face)| face),
        total_3d_n: parts_3d.map(|(sole, face)| sole + face),
    })
}

/// The mean of each of `series`' values over [t0, t1] (zeros if none falls there).
fn mean_over<const N: usize>(series: &[(f64, [f64; N])], t0: f64, t1: f64) -> [f64; N] {
    let mut sum = [0.0; N];
    let mut n = 0usize;
    for (_, v) in series.iter().filter(|(t, _)| (t0..=t1).contains(t)) {
        sum.iter_mut().zip(v).for_each(|(s, x)| *s += x);
        n += 1;
    }
    sum.map(|s| if n > 0 { s / n as f64 } else { 0.0 })
}

pub(super) fn measure_dynamics(
    suite: &Suite,
    d: &DynamicsRun,
    braked: bool,
    r: &ResolvedScenario,
    urdf: &str,
    m: Masses,
) -> anyhow::Result<DynamicsCheck> {
    let (_, capture) = capture_run(r, urdf, suite.seed)?;
    let enc = &capture.encoder;
    let (g, theta) = (r.gravity, r.tilt);
    let pull = m.moving * g * theta.sin(); // downhill along −x for θ > 0
    let resist = m.bearing_friction
        + match r.mode {
            CarriageMode::Braked { force } => force,
            _ => 0.0,
        };
    let tol = &suite.tolerances;
    if resist >= pull.abs() {
        // Held (by the brake, or by bearing friction on a shallow tilt): compare travel.
        let travel = enc.iter().map(|p| p.1.abs()).fold(0.0, f64::max) * 1e3;
        return Ok(DynamicsCheck {
            name: d.name.clone(),
            kind: if braked {
                DynamicsKind::BrakedHold
            } else {
                DynamicsKind::FreeHold
            },
            quantity: "largest carriage travel [mm]".into(),
            measured: travel,
            expected: 0.0,
            error: travel,
            tolerance: tol.hold_travel_mm,
            pass: travel <= tol.hold_travel_mm,
            formula: format!(
                "held: F_brake + F_bearing = {resist:.4} N ≥ M g sin θ = {:.4} N",
                pull.abs()
            ),
        });
    }
    // Slipping: pull > resist, so the expected acceleration is non-zero.
    let expected = -(pull.abs() - resist) * pull.signum() / m.moving;
    let measured = acceleration(enc).unwrap_or(f64::NAN);
    let error = measured / expected - 1.0;
    Ok(DynamicsCheck {
        name: d.name.clone(),
        kind: if braked {
            DynamicsKind::BrakedSlip
        } else {
            DynamicsKind::Free
        },
        quantity: "carriage acceleration [m/s²]".into(),
        measured,
        expected,
        error,
        tolerance: tol.acceleration,
        pass: error.abs() <= tol.acceleration,
        formula: format!(
            "a = −sign(θ) (M g |sin θ| − F_brake − F_bearing) / M, M = {:.4} kg, F_bearing = {:.3} N",
            m.moving, m.bearing_friction
        ),
    })
}
