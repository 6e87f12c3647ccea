//! Charts of an identification: the data (offsets removed) with the fitted law, and the
//! residuals, per plate size and per normal stress.

use super::plate::PlateResult;
use super::shear::ShearResult;
use crate::plot::{Chart, Series, Style};

/// Force against sinkage and the residuals, one series per plate size.
pub fn plate_charts(r: &PlateResult) -> [Chart; 2] {
    let mut data = Chart {
        title: "Plate sinkage: data (zero offsets removed) and the fitted Bekker law".into(),
        x_label: "sinkage z [mm]".into(),
        y_label: "plate force F [N]".into(),
        ..Chart::default()
    };
    let mut res = Chart {
        title: "Plate sinkage: residuals (data - fit)".into(),
        x_label: "sinkage z [mm]".into(),
        y_label: "residual [N]".into(),
        ..Chart::default()
    };
    for (g, &b) in r.plate_b_m.iter().enumerate() {
        let of_size: Vec<usize> = (0..r.points.len())
            .filter(|&i| (r.trials[r.points[i].0].b_m - b).abs() <= 1e-9 * b)
            .collect();
        let label = format!("b = {:.1} mm", b * 1e3);
        let pts = |f: &dyn Fn(usize) -> f64| of_size.iter().map(|&i| (r.points[i].1 * 1e3, f(i))).collect();
        let offset = |i: usize| r.fit.offsets.get(r.points[i].0).copied().unwrap_or(0.0);
        data.series.push(Series {
            label: label.clone(),
            points: pts(&|i| r.points[i].2 - offset(i)),
            style: Style::MarkersIn(g),
        });
        res.series.push(Series {
            label: label.clone(),
            points: pts(&|i| r.fit.residuals[i]),
            style: Style::MarkersIn(g),
        });
        let area = of_size.first().map_or(0.0, |&i| r.trials[r.points[i].0].area_m2);
        let z_max = of_size.iter().map(|&i| r.points[i].1).fold(0.0, f64::max);
        let line = (0..=50).map(|k| {
            let z = z_max * k as f64 / 50.0;
            (z * 1e3, r.model_force(b, area, z))
        });
        data.series.push(Series {
            label: format!("fit, {label}"),
            points: line.collect(),
            style: Style::LineIn(g),
        });
    }
    data.notes = plate_verdict(r);
    [data, res]
}

/// The lack-of-fit verdict and the flagged offsets of a plate fit, as chart notes.
fn plate_verdict(r: &PlateResult) -> Vec<String> {
    let mut notes: Vec<String> = r
        .misordered
        .iter()
        .map(|m| format!("LACK OF FIT: {}", m.describe()))
        .collect();
    if let Some(line) = r.lack_of_fit.as_ref().and_then(|l| l.describe("plate sizes")) {
        notes.push(format!("LACK OF FIT: {line}"));
    }
    notes.extend(r.offset_warnings().into_iter().map(|w| format!("WARNING: {w}")));
    notes
}

/// Shear stress against displacement and the residuals, one series per normal stress.
pub fn shear_charts(r: &ShearResult) -> [Chart; 2] {
    let mut data = Chart {
        title: "Shear: data (zero offsets removed) and the fitted Mohr-Coulomb / Janosi-Hanamoto law".into(),
        x_label: "shear displacement j [mm]".into(),
        y_label: "shear stress [kPa]".into(),
        ..Chart::default()
    };
    let mut res = Chart {
        title: "Shear: residuals (data - fit)".into(),
        x_label: "shear displacement j [mm]".into(),
        y_label: "residual [Pa]".into(),
        ..Chart::default()
    };
    for (g, &s) in r.normal_stresses_pa.iter().enumerate() {
        let near = |sigma: f64| (sigma - s).abs() <= 0.02 * s;
        let of: Vec<usize> = (0..r.points.len()).filter(|&i| near(r.points[i].1)).collect();
        let label = format!("sigma = {:.2} kPa", s * 1e-3);
        let offset = |i: usize| r.fit.offsets.get(r.points[i].0).copied().unwrap_or(0.0);
        let pts = |f: &dyn Fn(usize) -> f64| of.iter().map(|&i| (r.points[i].2 * 1e3, f(i))).collect();
        data.series.push(Series {
            label: label.clone(),
            points: pts(&|i| (r.points[i].3 - offset(i)) * 1e-3),
            style: Style::MarkersIn(g),
        });
        res.series.push(Series {
            label: label.clone(),
            points: pts(&|i| r.fit.residuals[i]),
            style: Style::MarkersIn(g),
        });
        let j_max = of.iter().map(|&i| r.points[i].2).fold(0.0, f64::max);
        let line = (0..=50).map(|k| {
            let j = j_max * k as f64 / 50.0;
            (j * 1e3, r.model_stress(s, j) * 1e-3)
        });
        data.series.push(Series {
            label: format!("fit, {label}"),
            points: line.collect(),
            style: Style::LineIn(g),
        });
    }
    let verdict = r.lack_of_fit.as_ref().and_then(|l| l.describe("normal stresses"));
    data.notes = verdict.map(|l| format!("LACK OF FIT: {l}")).into_iter().collect();
    data.notes
        .extend(r.offset_warnings.iter().map(|w| format!("WARNING: {w}")));
    [data, res]
}
