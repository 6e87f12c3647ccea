//! The validation report: `validation.json` (every point), `summary.md` (one row per curve and
//! run), a PNG and SVG plot per curve (measured points over the model), and the generated
//! scenario files, so that any point can be re-run with `testbed-sim run`.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;

use super::{Curve, CurveKind, SuiteResult};
use crate::plot::{Chart, Series, Style, write_chart};

/// The summary as markdown (also what `validate` prints).
pub fn markdown(r: &SuiteResult) -> String {
    let mut s = String::new();
    let verdict = if r.pass { "PASS" } else { "FAIL" };
    let _ = writeln!(s, "# Validation suite `{}`: {verdict}\n", r.suite);
    if let Some(p) = r.self_test.perturbation {
        let _ = writeln!(
            s,
            "Simulated soil perturbed: {:?} × {} (the model keeps the soil record's value).\n",
            p.field, p.factor
        );
    }
    if let Some(m) = r.self_test.mutation {
        let _ = writeln!(
            s,
            "Simulated soil mutated: {m:?} (G4's self-test: this run must fail).\n"
        );
    }

    let _ = writeln!(
        s,
        "{} strokes, {} curves, {} dynamics runs in {:.1} s wall-clock.\n",
        r.strokes.len(),
        r.curves.len(),
        r.dynamics.len(),
        r.wall_s
    );
    curves_table(&mut s, r);
    s.push_str(KNOWN_DIFFERENCES);
    models_table(&mut s, r);
    volume_line(&mut s, r);
    dynamics_table(&mut s, r);
    equilibria_table(&mut s, r);
    trench_table(&mut s, r);
    let failures = r.failures();
    if !failures.is_empty() {
        let _ = writeln!(s, "\nOutside tolerance: {}.", failures.join(", "));
    }
    s
}

/// The curves' table: points (gated), errors, tolerances and verdict.
fn curves_table(s: &mut String, r: &SuiteResult) {
    s.push_str("| curve | points (gated) | RMS error | worst error | tolerance (RMS / worst) | verdict |\n");
    s.push_str("|---|---|---|---|---|---|\n");
    for c in &r.curves {
        let gated = c.points.iter().filter(|p| p.gated).count();
        let verdict = match (gated, c.pass) {
            (0, _) => "reported",
            (_, true) => "pass",
            (_, false) => "**FAIL**",
        };
        let all = c
            .points
            .iter()
            .map(|p| format!("{:+.1}", 100.0 * p.error))
            .collect::<Vec<_>>();
        let _ = writeln!(
            s,
            "| {} | {} ({gated}) | {:.2} % | {:.2} % | {:.1} % / {:.1} % | {verdict}; every point: {} % |",
            c.label(),
            c.points.len(),
            100.0 * c.rms_error,
            100.0 * c.worst_error,
            100.0 * c.tolerance[0],
            100.0 * c.tolerance[1],
            all.join(", ")
        );
    }
}

/// The free and braked runs against the closed-form dynamics.
fn dynamics_table(s: &mut String, r: &SuiteResult) {
    if r.dynamics.is_empty() {
        return;
    }
    s.push_str("\n| run | check | measured | closed form | error | tolerance | verdict |\n");
    s.push_str("|---|---|---|---|---|---|---|\n");
    for d in &r.dynamics {
        let (err, tol) = if d.kind.is_hold() {
            (format!("{:.4} mm", d.error), format!("{} mm", d.tolerance))
        } else {
            (
                format!("{:+.2} %", 100.0 * d.error),
                format!("{:.1} %", 100.0 * d.tolerance),
            )
        };
        let _ = writeln!(
            s,
            "| {} | {}: {} | {:.5} | {:.5} | {err} | {tol} | {} |",
            d.name,
            d.kind.name(),
            d.quantity,
            d.measured,
            d.expected,
            if d.pass { "pass" } else { "**FAIL**" }
        );
    }
}

/// The strokes with a free or braked carriage against LPTPT's equilibrium (G3).
fn equilibria_table(s: &mut String, r: &SuiteResult) {
    if r.equilibria.is_empty() {
        return;
    }
    s.push_str("\n| equilibrium | carriage | slip / LPTPT i* (i − i*) | F from the carriage's balance / LPTPT H(i) [N] | F / H(i) − 1 | tolerance | verdict |\n");
    s.push_str("|---|---|---|---|---|---|---|\n");
    for e in &r.equilibria {
        let verdict = match (e.gated, e.in_domain, e.pass) {
            (false, _, _) => "reported",
            (true, false, _) => "**FAIL**: left the domain",
            (true, true, true) => "pass",
            (true, true, false) => "**FAIL**",
        };
        let _ = writeln!(
            s,
            "| {} ({}, {}) | {}{} | {:.3} / {:.3} ({:+.3}) | {:.4} / {:.4} | {:+.2} % | {:.1} % | {verdict} |",
            e.name,
            e.soil,
            e.foot,
            e.carriage,
            if e.held { ", held" } else { "" },
            e.slip,
            e.model_slip,
            e.slip_error,
            e.soil_force_n,
            e.model_force_n,
            100.0 * e.error,
            100.0 * e.tolerance
        );
    }
}

/// What the report says of the points outside G3's domain (see `curves_of`).
const KNOWN_DIFFERENCES: &str = "
G3 gates the force/slip points at a measured slip of at least the suite's
`force_domain_min_slip` and the sinkage at the end of the settle; the other points are
plotted and listed above with their difference. The known reasons the simulation differs
from LPTPT outside that domain: eq. 7 integrates j = i x along the foot, while a node under a
sliding foot is sheared by the foot's own slip over it (up to one foot length), so at low slip
the simulated Ho is higher; the draught wedge's vertical reaction carries part of the load
(LPTPT puts all of it on the sole); the sole tilts with the hip; and the slip sinkage comes
from the nodes' shear excavation, not from Lyasko's factor, so z(i) is the simulation's own.
";

fn chart(c: &Curve) -> Chart {
    let (scale, unit, what) = match c.kind {
        CurveKind::ForceSlip => (1.0, "N", "horizontal force"),
        CurveKind::SlipSinkage => (1e3, "mm", "sinkage"),
        CurveKind::StaticSinkage => (1e3, "mm", "sinkage at the end of the settle"),
        CurveKind::FaceFlat => (1.0, "N", "the face's Fd + Ff"),
        CurveKind::FaceRft => (1.0, "N", "the face's thrust (RFT element law)"),
        CurveKind::SoleLaw => (1.0, "N", "the sole's own normal force"),
        CurveKind::TrenchFace => (1.0, "N", "the face's Fd + Ff in the trench"),
        CurveKind::TrenchSoleLaw => (1.0, "N", "the sole's own normal force in the trench"),
    };
    let (model, predicted) = match c.kind {
        CurveKind::StaticSinkage => ("(none)", "Bekker z0 at the F/T sensor's load"),
        CurveKind::FaceFlat => ("(none)", "LPTPT's Fd + Ff at the measured sinkage"),
        CurveKind::FaceRft => ("(none)", "analytic RFT face at the measured sinkage"),
        CurveKind::SoleLaw | CurveKind::TrenchSoleLaw => (
            "(none)",
            "the nodes' laws integrated along the sole's recorded motion",
        ),
        CurveKind::TrenchFace => (
            "(none)",
            "LPTPT's Fd at the face's depth below the trench's floor, Ff at the sinkage",
        ),
        CurveKind::ForceSlip => (
            "LPTPT Ho + Fd + Fa + Ff at the nominal load and Lyasko sinkage",
            "LPTPT at the measured slip, sinkage and load",
        ),
        CurveKind::SlipSinkage => (
            "z0 (1 + i) / (1 - 0.5 i) at the nominal load",
            "z0 (1 + i) / (1 - 0.5 i) at the measured load and slip",
        ),
    };
    Chart {
        title: format!(
            "{}: RMS {:.2} %, worst {:.2} % ({})",
            c.label(),
            100.0 * c.rms_error,
            100.0 * c.worst_error,
            if c.pass { "pass" } else { "FAIL" }
        ),
        x_label: "slip ratio i [-]".into(),
        y_label: format!("{what} [{unit}]"),
        series: vec![
            Series {
                label: model.into(),
                points: c.model_line.iter().map(|&(x, y)| (x, y * scale)).collect(),
                style: Style::Line,
            },
            Series {
                label: predicted.into(),
                points: c.points.iter().map(|p| (p.slip, p.predicted * scale)).collect(),
                style: Style::HollowMarkers,
            },
            Series {
                label: "simulated testbed (F/T sensor, motion capture)".into(),
                points: c.points.iter().map(|p| (p.slip, p.measured * scale)).collect(),
                style: Style::Markers,
            },
        ]
        .into_iter()
        .chain((!c.second_model.is_empty()).then(|| Series {
            label: "RFT (analytic) at the measured sinkage".into(),
            points: c.second_model.iter().map(|&(x, y)| (x, y * scale)).collect(),
            style: Style::HollowMarkers,
        }))
        .collect(),
        ..Chart::default()
    }
}

/// LPTPT, RFT and the simulated testbed side by side, stroke by stroke: the total horizontal
/// force with the sole's part (Ho; RFT's plate dragged edgewise) and the face's (Fd + Ff;
/// RFT's face), LPTPT's Fa apart (the simulated shank meets no soil; the simulated total's
/// rest is the sole's tilt), at the measured slip and sinkage, and the net pull the carriage's
/// load cell reads.
fn models_table(s: &mut String, r: &SuiteResult) {
    if r.strokes.is_empty() {
        return;
    }
    s.push_str("\n| soil / foot | slip | sinkage [mm] | rake [°] | LPTPT total (sole, face; Fa) [N] | RFT total (sole, face) [N] | 3-D RFT total (sole, face + flanks) [N] | simulated total (sole, face) [N] | load cell [N] |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for (soil, foot, p) in &r.strokes {
        let [ho, fd, fa, ff] = p.predicted_components_n;
        let rft = match (p.rft.total_n, p.rft.face_n) {
            (Some(t), Some(f)) => format!("{t:.4} ({:.4}, {f:.4})", t - f),
            _ if p.rft.cohesion_share > crate::terramech::rft_leg::MAX_COHESION_SHARE => {
                format!(
                    "n/a: cohesion {:.1} % of Reece's force",
                    100.0 * p.rft.cohesion_share
                )
            }
            _ => "n/a: no measured ζ".to_string(),
        };
        // 3-D RFT needs no measured ζ (ξ_n from the record's density and tan φ); its face is
        // at the simulated face's rakes in the window.
        let rft_3d = match (p.rft.total_3d_n, p.rft.face_3d_n) {
            (Some(t), Some(f)) => format!("{t:.4} ({:.4}, {f:.4})", t - f),
            _ => "n/a".to_string(),
        };
        let [sim_ho, sim_fd, _, sim_ff] = p.simulated_components_n;
        let _ = writeln!(
            s,
            "| {soil} / {foot} | {:.3} | {:.3} | {:.0} | {:.4} ({ho:.4}, {:.4}; {fa:.4}) | {rft} | {rft_3d} | {:.4} ({sim_ho:.4}, {:.4}) | {:.4} |",
            p.slip,
            p.sinkage_m * 1e3,
            p.rft.stepping_angle_deg,
            p.predicted_force_n,
            fd + ff,
            p.force_n,
            sim_fd + sim_ff,
            p.load_cell_n
        );
    }
}

/// The soil's volume balance over the strokes and the trench runs (G1's conservation, gated at
/// every one).
fn volume_line(s: &mut String, r: &SuiteResult) {
    if r.strokes.is_empty() && r.trenches.is_empty() {
        return;
    }
    let points = (r.strokes.iter().map(|(_, _, p)| p)).chain(r.trenches.iter().map(|t| &t.second));
    let (mut worst, mut lost, mut runs) = (0.0_f64, 0, 0);
    for p in points {
        let x = p.volume_imbalance.abs();
        // (a NaN is the worst)
        if x.is_nan() || x > worst {
            worst = x;
        }
        lost += usize::from(!p.volume_kept());
        runs += 1;
    }
    let _ = writeln!(
        s,
        "\nVolume: the soil moved onto nodes against the soil taken to move it, worst |imbalance| {worst:.1e} of the moved volume over {} strokes and {} trench runs (tolerance {:.0e}): {}.",
        r.strokes.len(),
        runs - r.strokes.len(),
        super::results::VOLUME_TOLERANCE,
        if lost == 0 {
            "kept".to_string()
        } else {
            format!("{lost} runs FAILED")
        }
    );
}

/// The strokes into the previous stroke's trench: each push's sinkage and face beside LPTPT's
/// (at the sole's sinkage, as the paper would take it), and the second push's draught against
/// LPTPT's at its depth below the trench's floor (the trench-face curve).
fn trench_table(s: &mut String, r: &SuiteResult) {
    if r.trenches.is_empty() {
        return;
    }
    s.push_str(&format!("\n| trench run | soil / foot | push | slip | sinkage [mm] | floor ahead (its fall over {} face depths) [mm] | face depth: replayed / simulated [mm] | simulated Fd [N] | LPTPT Fd at the sinkage [N] | LPTPT Fd at the face's depth [N] | simulated / LPTPT Ff [N] | simulated / LPTPT total [N] | load cell [N] |\n", super::FLOOR_REACH));
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let gap = |a: f64, b: f64| format!("{b:.4} ({:+.1} %)", 100.0 * (a / b - 1.0));
    for t in &r.trenches {
        for (push, p) in [("1: fresh soil", &t.first), ("2: into the trench", &t.second)] {
            let (c, sim) = (&p.predicted_components_n, &p.simulated_components_n);
            let (floor, depth, at_depth) = if std::ptr::eq(p, &t.second) {
                (
                    format!("{:.3} ({:+.3})", t.floor_m * 1e3, t.floor_drop_m * 1e3),
                    format!("{:.3}", t.face_depth_below_floor_m * 1e3),
                    gap(sim[1], t.predicted_fd_n),
                )
            } else {
                ("0".into(), "–".into(), "–".into())
            };
            let _ = writeln!(
                s,
                "| {} | {} / {} | {push} | {:.3} | {:.3} | {floor} | {depth} / {:.3} | {:.4} | {} | {at_depth} | {:.4} / {:.4} | {:.4} / {:.4} | {:.4} |",
                t.name,
                t.soil,
                t.foot,
                p.slip,
                p.sinkage_m * 1e3,
                p.face_depth_m * 1e3,
                sim[1],
                gap(sim[1], c[1]),
                sim[3],
                c[3],
                p.force_n,
                p.predicted_force_n,
                p.load_cell_n
            );
        }
    }
}

/// File-name form of a curve.
fn stem(c: &Curve) -> String {
    format!("{}_{}_{}", c.soil, c.foot, c.kind.name())
}

/// Writes the report into `dir` (created); returns the files written.
pub fn write(r: &SuiteResult, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let plots = dir.join("plots");
    let scenarios = dir.join("scenarios");
    for d in [dir, &plots, &scenarios] {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
    }
    let mut files = Vec::new();
    let json = dir.join("validation.json");
    let text = serde_json::to_string_pretty(r)?;
    crate::output::write(&json, text + "\n")?;
    files.push(json);
    let md = dir.join("summary.md");
    let mut summary = markdown(r);
    summary.push_str("\n## Plots\n\n");
    for c in &r.curves {
        let _ = writeln!(summary, "![{}](plots/{}.png)", c.label(), stem(c));
    }
    crate::output::write(&md, summary)?;
    files.push(md);
    for c in &r.curves {
        files.extend(write_chart(&chart(c), &plots.join(stem(c)))?);
    }
    for (name, text) in &r.scenarios {
        let p = scenarios.join(name);
        crate::output::write(&p, text)?;

        files.push(p);
    }
    Ok(files)
}
