//! A soil and foot's stroke points made into curves against the model: force/slip and
//! slip/sinkage against LPTPT, the face's Fd + Ff against LPTPT's (the flat-surface limit), the
//! static press against Bekker, each with its errors.

use super::{Curve, CurveKind, CurvePoint, StaticPoint, StrokePoint, Suite, TrenchPoint};
use crate::data::SoilDb;
use crate::readings::Masses;
use crate::sim::scenario::ResolvedScenario;
use crate::sim::soil_contact::FaceLaw;
use crate::sim::testbed::ServoFeedback;
use crate::terramech::{LegState, Soil, bekker, evaluate_leg, lyasko};

/// RMS and worst |relative error| of the gated points (0 when none is gated).
pub(super) fn errors(points: &[CurvePoint]) -> (f64, f64) {
    let gated: Vec<f64> = points.iter().filter(|p| p.gated).map(|p| p.error).collect();
    let n = gated.len().max(1) as f64;
    let rms = (gated.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    let worst = gated.iter().map(|e| e.abs()).fold(0.0, f64::max);
    (rms, worst)
}

/// What one curve compares: measured and predicted values of a stroke, and whether G3 gates
/// the point.
struct CurveSpec<'a> {
    kind: CurveKind,
    measured: fn(&StrokePoint) -> f64,
    predicted: fn(&StrokePoint) -> f64,
    gated: &'a dyn Fn(&StrokePoint) -> bool,
    line: Line,
    tolerance: [f64; 2],
}

/// The force/slip, slip/sinkage and static-sinkage curves of one soil and foot.
///
/// G3's domain: the force at a measured slip of at least `force_domain_min_slip` on the listed
/// soils. There the nodes' shear history (each node sheared over up to a foot length) gives an
/// Ho 10 % above eq. 7's j = i x at i = 0.7 and 2.5 % at 0.9 (l/K ≈ 5 on these feet), a few
/// per cent of the force; the suite's tolerance adds that to the rake and sole-tilt bounds.
/// The slip/sinkage curve against Lyasko is reported, not gated: the excavation's z(i) is the
/// simulation's own.
pub(super) fn curves_of(
    suite: &Suite,
    soils: &SoilDb,
    soil_id: &str,
    foot: &str,
    r: &ResolvedScenario,
    m: Masses,
    points: &[&StrokePoint],
) -> anyhow::Result<Vec<Curve>> {
    let tol = &suite.tolerances;
    let soil = &soils.get(soil_id)?.soil;
    let (force_line, sink_line) = model_lines(soil, r, m)?;
    let listed = tol.force_domain_soils.iter().any(|s| s == soil_id);
    let in_domain = |p: &StrokePoint| listed && p.slip >= tol.force_domain_min_slip;
    // The face in the flat-surface limit, at every stroke (its laws must reduce to Reece's and
    // Jáky's there whatever the slip); Fa is left out, the simulated shank meeting no soil.
    let (face_gated, face_tol) = (tol.face_flat.is_some(), tol.face_flat.unwrap_or(0.0));
    // The sole against its laws along its own motion, at every stroke of every soil.
    let (sole_gated, sole_tol) = (tol.sole_law.is_some(), tol.sole_law.unwrap_or(0.0));
    let face = face_spec(r.contact.face_law, face_gated, face_tol);
    let specs = [
        CurveSpec {
            kind: CurveKind::ForceSlip,
            measured: |p| p.force_n,
            predicted: |p| p.predicted_force_n,
            gated: &in_domain,
            line: force_line,
            tolerance: [tol.force_rms, tol.force_worst],
        },
        face,
        CurveSpec {
            kind: CurveKind::SlipSinkage,
            measured: |p| p.sinkage_m,
            predicted: |p| p.predicted_sinkage_m,
            gated: &|_| false,
            line: sink_line,
            tolerance: [0.0, 0.0],
        },
        CurveSpec {
            kind: CurveKind::SoleLaw,
            measured: |p| p.sole_normal_n,
            predicted: |p| p.sole_law_normal_n,
            gated: &|_| sole_gated,
            line: Vec::new(),
            tolerance: [sole_tol, sole_tol],
        },
    ];
    let mut curves: Vec<Curve> = specs
        .into_iter()
        .map(|s| curve(s, soil_id, foot, points))
        .collect();
    // RFT beside LPTPT on the force/slip curve, where it applies.
    curves[0].second_model = points
        .iter()
        .filter_map(|p| p.rft.total_n.map(|f| (p.slip, f)))
        .collect();
    Ok(curves)
}

/// The face's curve: in the flat-surface limit its element laws reduce to Reece's and Jáky's
/// (the wedge), or to `model/`'s analytic RFT face of the same law (planar, or 3-D with its
/// flanks), gated when `gated` within `tol`.
fn face_spec(law: FaceLaw, gated: bool, tol: f64) -> CurveSpec<'static> {
    let (kind, predicted): (CurveKind, fn(&StrokePoint) -> f64) = match law {
        FaceLaw::Wedge => (CurveKind::FaceFlat, |p| {
            p.predicted_components_n[1] + p.predicted_components_n[3]
        }),
        FaceLaw::Rft { .. } => (CurveKind::FaceRft, |p| p.rft.face_n.unwrap_or(f64::NAN)),
        FaceLaw::Rft3d { .. } => (CurveKind::FaceRft, |p| p.rft.face_3d_n.unwrap_or(f64::NAN)),
    };
    CurveSpec {
        kind,
        measured: |p| p.simulated_components_n[1] + p.simulated_components_n[3],
        predicted,
        gated: if gated { &|_| true } else { &|_| false },
        line: Vec::new(),
        tolerance: [tol, tol],
    }
}

/// The static press's sinkage against Bekker's z₀ at its load (G3, gated). A consistency check
/// more than a validation: the nodes apply Bekker, so this tests their coverage of the sole,
/// the servo, the damper's share and the sensors; it catches a Bekker law that differs between
/// the simulation and the model (G4's n × 1.1), not one wrong in both.
pub(super) fn static_curve<'a>(
    suite: &Suite,
    soil: &str,
    foot: &str,
    points: impl Iterator<Item = &'a StaticPoint>,
) -> Curve {
    let pts = points
        .map(|p| CurvePoint::new(0.0, p.sinkage_m, p.bekker_m, true))
        .collect();
    let t = suite.tolerances.static_sinkage;
    Curve::judged(CurveKind::StaticSinkage, soil, foot, pts, Vec::new(), [t, t])
}

/// A trench run's two curves of one point each, its second push's: the face against LPTPT at
/// its depth below the trench's floor, gated within `trench_face` when the suite sets it, and
/// the sole against its laws replayed along the whole run, gated within `sole_law` when set.
pub(super) fn trench_curves(suite: &Suite, t: &TrenchPoint) -> [Curve; 2] {
    let tol = &suite.tolerances;
    let p = &t.second;
    let one = |kind, measured, predicted, tolerance: Option<f64>| {
        let point = CurvePoint::new(p.slip, measured, predicted, tolerance.is_some());
        let tolerance = tolerance.unwrap_or(0.0);
        Curve::judged(
            kind,
            &t.soil,
            &t.foot,
            vec![point],
            Vec::new(),
            [tolerance, tolerance],
        )
    };
    [
        one(
            CurveKind::TrenchFace,
            p.simulated_components_n[1],
            t.predicted_fd_n,
            tol.trench_face,
        ),
        one(
            CurveKind::TrenchSoleLaw,
            p.sole_normal_n,
            p.sole_law_normal_n,
            tol.sole_law,
        ),
    ]
}

fn curve(s: CurveSpec, soil: &str, foot: &str, points: &[&StrokePoint]) -> Curve {
    let pts = points
        .iter()
        .map(|p| CurvePoint::new(p.slip, (s.measured)(p), (s.predicted)(p), (s.gated)(p)))
        .collect();
    Curve::judged(s.kind, soil, foot, pts, s.line, s.tolerance)
}

/// The model's force/slip and slip/sinkage lines at the nominal load, slip 0.01 to 0.98.
pub(super) type Line = Vec<(f64, f64)>;

/// LPTPT's force and Lyasko's sinkage against slip at the stroke's nominal load: the servo's
/// set-point, plus the weight below the spring when the servo holds the spring's axial load.
fn model_lines(soil: &Soil, r: &ResolvedScenario, m: Masses) -> anyhow::Result<(Line, Line)> {
    let model = &r.contact;
    let f = &model.leg.foot;
    let g = r.gravity;
    let set = r.spring.load_setpoint.unwrap_or(0.0);
    let load = match r.spring.servo_feedback {
        ServoFeedback::VerticalLoad => set,
        ServoFeedback::Potentiometer => set + m.lower_leg * g,
    };
    let z0 = bekker::static_sinkage(load, f.area(), f.bekker_b(), soil.k_c, soil.k_phi, soil.n);
    let (mut force_line, mut sink_line) = (Vec::new(), Vec::new());
    for i in (1..=98).map(|k| k as f64 * 0.01) {
        let z = lyasko::slip_sinkage(z0, i);
        let state = LegState {
            gravity: g,
            load,
            slip: i,
            sinkage: z,
            stepping_angle: model.stepping_angle,
            surcharge: 0.0,
        };
        let force = evaluate_leg(soil, &model.leg, &state, &model.options)?
            .forces
            .total();
        force_line.push((i, force));
        sink_line.push((i, z));
    }
    Ok((force_line, sink_line))
}
