//! `testbed-sim figures`: the paper's figures, regenerated from the model.
//!
//! | file | paper | what |
//! |---|---|---|
//! | fig3 | Fig. 3 | 20 kg hexapod, lunar granular soil: forces vs sinkage (slip 1) |
//! | fig5 | Fig. 5 | the same: forces vs slip, at the predicted slip sinkage |
//! | fig6 | Fig. 6 | force per leg vs slip for rover masses 5–80 kg (cube-root scaling) |
//! | fig7 | Fig. 7 | bounds of the force per leg over the lunar-regolith class vs slip |
//! | fig9 | Fig. 9 | SAFER-1, wave gait, VL1: forces vs sinkage, static sinkage marked |
//! | table1 | Table 1 | SAFER-1 forces, VL1/VL2 × wave/tripod, model beside paper |
//!
//! The paper does not say which gait Figs. 3–7 use; tripod is used here and named in titles.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use serde::Serialize;

use super::DbArgs;
use super::sweep::{Row, write_tables};
use crate::analysis::population::bounds;
use crate::analysis::sweep::{Axis, SweepPoint, SweepSpec, linspace};
use crate::plot::{Band, Chart, Series, Style, write_chart};
use crate::terramech::{Conditions, Gait, ModelOptions, Soil, Vehicle, gravity, predict};

/// Arguments of `figures`.
#[derive(Debug, Clone, clap::Args)]
pub struct FiguresArgs {
    /// Output directory.
    #[arg(long, default_value = "out/figures")]
    out: PathBuf,
    #[command(flatten)]
    db: DbArgs,
}

fn conditions(g: f64, gait: Gait, slip: f64, sinkage: Option<f64>) -> Conditions {
    Conditions {
        gravity: g,
        gait,
        slip,
        sinkage,
        stepping_angle: std::f64::consts::FRAC_PI_2,
        slope: 0.0,
        surcharge: 0.0,
    }
}

/// The four force components and their total vs x, from a one-series sweep.
fn components(points: &[SweepPoint], to_edge: f64, with_fa: bool) -> Vec<Series> {
    let line = |label: &str, f: fn(&SweepPoint) -> f64| Series {
        label: label.into(),
        points: points.iter().map(|p| (p.x / to_edge, f(p))).collect(),
        style: Style::Line,
    };
    let mut s = vec![
        line("Ho soil shear thrust", |p| p.prediction.leg.forces.shear_ho),
        line("Fd draught", |p| p.prediction.leg.forces.draught_fd),
    ];
    if with_fa {
        s.push(line("Fa active", |p| p.prediction.leg.forces.active_fa));
    }
    s.push(line("Ff side friction", |p| p.prediction.leg.forces.friction_ff));
    s.push(line("total soil force per leg", |p| {
        p.prediction.leg.forces.total()
    }));
    s
}

fn rows<'a>(
    vehicle: &'a str,
    soils: &[&'a str],
    axis: Axis,
    to_edge: f64,
    points: &[SweepPoint],
) -> Vec<Row<'a>> {
    points
        .iter()
        .map(|p| Row::new(vehicle, soils[p.soil], axis, p.x / to_edge, p))
        .collect()
}

#[derive(Serialize)]
struct Table1Row {
    soil: String,
    gait: String,
    force: String,
    model_n: f64,
    paper_n: f64,
    deviation_pct: f64,
}

pub(super) fn run(a: &FiguresArgs) -> anyhow::Result<String> {
    let soils = a.db.soils()?;
    let vehicles = a.db.vehicles()?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let options = ModelOptions::default();
    let mut written = Vec::new();
    let none = |_: u64| {};

    let hex = vehicles.get("lptpt-hexapod-20kg")?;
    let lunar = soils.get("lunar-lrv-soil")?;
    let lunar_ids = [lunar.id.as_str()];
    fn one_series<'a>(
        vehicle: &'a Vehicle,
        soil: (&'a str, &'a Soil),
        axis: Axis,
        values: Vec<f64>,
        base: Conditions,
    ) -> SweepSpec<'a> {
        SweepSpec {
            vehicle,
            soils: vec![soil],
            gaits: vec![base.gait],
            axis,
            values,
            base,
            options: ModelOptions::default(),
        }
    }
    let lunar_soil = (lunar.id.as_str(), &lunar.soil);

    // Fig. 3: forces vs sinkage, 20 kg hexapod, lunar granular soil.
    let spec = one_series(
        &hex.vehicle,
        lunar_soil,
        Axis::Sinkage,
        linspace(0.0, 0.03, 61),
        conditions(gravity::MOON, Gait::Tripod, 1.0, None),
    );
    let pts = spec.run(&none)?;
    let stem = a.out.join("fig3");
    written.extend(write_tables(
        &stem,
        &serde_json::json!({"figure": "Fig. 3"}),
        &rows(&hex.id, &lunar_ids, Axis::Sinkage, 1e-3, &pts),
    )?);
    written.extend(write_chart(
        &Chart {
            title: "Fig. 3 — 20 kg hexapod, lunar-lrv-soil, Moon, tripod, slip 1".into(),
            x_label: "sinkage z [mm]".into(),
            y_label: "horizontal force per leg [N]".into(),
            series: components(&pts, 1e-3, true),
            ..Chart::default()
        },
        &stem,
    )?);

    // Fig. 5: forces vs slip at the predicted slip sinkage.
    let spec = one_series(
        &hex.vehicle,
        lunar_soil,
        Axis::Slip,
        linspace(0.0, 1.0, 101),
        conditions(gravity::MOON, Gait::Tripod, 0.0, None),
    );
    let pts = spec.run(&none)?;
    let stem = a.out.join("fig5");
    written.extend(write_tables(
        &stem,
        &serde_json::json!({"figure": "Fig. 5"}),
        &rows(&hex.id, &lunar_ids, Axis::Slip, 1.0, &pts),
    )?);
    written.extend(write_chart(
        &Chart {
            title: "Fig. 5 — force / slip, 20 kg hexapod, lunar-lrv-soil, Moon, tripod".into(),
            x_label: "slip ratio i [-] (sinkage: Bekker + Lyasko)".into(),
            y_label: "horizontal force per leg [N]".into(),
            series: components(&pts, 1.0, true),
            ..Chart::default()
        },
        &stem,
    )?);

    // Fig. 6: force per leg vs slip for several masses (dimensions ∝ mass^(1/3)).
    let mut series = Vec::new();
    let mut all_rows = Vec::new();
    let masses = [5.0, 10.0, 20.0, 40.0, 80.0];
    let scaled: Vec<Vehicle> = masses.iter().map(|&m| hex.vehicle.scaled_to_mass(m)).collect();
    for v in &scaled {
        let spec = one_series(
            v,
            lunar_soil,
            Axis::Slip,
            linspace(0.0, 1.0, 51),
            conditions(gravity::MOON, Gait::Tripod, 0.0, None),
        );
        let pts = spec.run(&none)?;
        series.push(Series {
            label: format!("{:.0} kg", v.mass),
            points: pts
                .iter()
                .map(|p| (p.x, p.prediction.leg.forces.total()))
                .collect(),
            style: Style::Line,
        });
        all_rows.extend(rows(&hex.id, &lunar_ids, Axis::Slip, 1.0, &pts));
    }
    let stem = a.out.join("fig6");
    written.extend(write_tables(
        &stem,
        &serde_json::json!({"figure": "Fig. 6", "masses_kg": masses}),
        &all_rows,
    )?);
    written.extend(write_chart(
        &Chart {
            title: "Fig. 6 — mass effect: lptpt-hexapod-20kg scaled by (m/20 kg)^(1/3), lunar-lrv-soil"
                .into(),
            x_label: "slip ratio i [-]".into(),
            y_label: "total soil force per leg [N]".into(),
            series,
            ..Chart::default()
        },
        &stem,
    )?);

    // Fig. 7: bounds over every soil of the lunar-regolith class.
    let class = soils.class("lunar-regolith");
    let class_ids: Vec<&str> = class.iter().map(|r| r.id.as_str()).collect();
    let slips = linspace(0.0, 1.0, 51);
    let spec = SweepSpec {
        vehicle: &hex.vehicle,
        soils: class.iter().map(|r| (r.id.as_str(), &r.soil)).collect(),
        gaits: vec![Gait::Tripod],
        axis: Axis::Slip,
        values: slips.clone(),
        base: conditions(gravity::MOON, Gait::Tripod, 0.0, None),
        options,
    };
    let pts = spec.run(&none)?;
    let mut band = Vec::new();
    for (k, &x) in slips.iter().enumerate() {
        let vals: Vec<f64> = (0..class.len())
            .map(|s| pts[s * slips.len() + k].prediction.leg.forces.total())
            .collect();
        let b = bounds(&class_ids, &vals).context("bounds of an empty class")?;
        band.push((x, b.lower, b.upper));
    }
    let members: Vec<Series> = (0..class.len())
        .map(|s| Series {
            label: class_ids[s].to_string(),
            points: pts[s * slips.len()..(s + 1) * slips.len()]
                .iter()
                .map(|p| (p.x, p.prediction.leg.forces.total()))
                .collect(),
            style: Style::Line,
        })
        .collect();
    let stem = a.out.join("fig7");
    written.extend(write_tables(
        &stem,
        &serde_json::json!({"figure": "Fig. 7", "class": "lunar-regolith"}),
        &rows(&hex.id, &class_ids, Axis::Slip, 1.0, &pts),
    )?);
    written.extend(write_chart(
        &Chart {
            title: "Fig. 7 — bounds over the lunar-regolith class, 20 kg hexapod, tripod".into(),
            x_label: "slip ratio i [-]".into(),
            y_label: "total soil force per leg [N]".into(),
            series: members,
            band: Some(Band {
                label: "lower–upper bound of the class".into(),
                points: band,
            }),
            ..Chart::default()
        },
        &stem,
    )?);

    // Fig. 9: SAFER-1, wave gait, VL1, forces vs sinkage; Fa omitted as in the paper.
    let safer = vehicles.get("safer-1")?;
    let vl1 = soils.get("viking-vl1")?;
    let spec = SweepSpec {
        vehicle: &safer.vehicle,
        soils: vec![(vl1.id.as_str(), &vl1.soil)],
        gaits: vec![Gait::Wave],
        axis: Axis::Sinkage,
        values: linspace(0.0, 0.02, 81),
        base: conditions(gravity::MARS, Gait::Wave, 1.0, None),
        options,
    };
    let pts = spec.run(&none)?;
    let z0 = pts[0].prediction.static_sinkage;
    let stem = a.out.join("fig9");
    written.extend(write_tables(
        &stem,
        &serde_json::json!({"figure": "Fig. 9", "static_sinkage_m": z0}),
        &rows(&safer.id, &[vl1.id.as_str()], Axis::Sinkage, 1e-3, &pts),
    )?);
    written.extend(write_chart(
        &Chart {
            title: "Fig. 9 — SAFER-1, wave gait, viking-vl1, Mars, slip 1 (Fa omitted, as in the paper)"
                .into(),
            x_label: "sinkage z [mm]".into(),
            y_label: "horizontal force per leg [N]".into(),
            series: components(&pts, 1e-3, false),
            markers: vec![(z0 * 1e3, format!("static sinkage {:.2} mm (Bekker)", z0 * 1e3))],
            ..Chart::default()
        },
        &stem,
    )?);

    // Table 1 as markdown and CSV, model beside paper.
    let paper = [
        ("viking-vl1", Gait::Wave, [0.31, 0.81, -0.03, 0.32, 1.41, 7.05]),
        ("viking-vl1", Gait::Tripod, [0.41, 0.81, -0.03, 0.32, 1.51, 4.53]),
        ("viking-vl2", Gait::Wave, [0.44, 0.76, -0.01, 0.22, 1.41, 7.05]),
        ("viking-vl2", Gait::Tripod, [0.67, 0.76, -0.01, 0.22, 1.64, 4.92]),
    ];
    let names = ["Ho", "Fd", "Fa", "Ff", "Soil force on leg", "Vehicle DP"];
    let mut md = String::from(
        "# Table 1 — SAFER-1 forces, Mars gravity, α = 90°, 10 mm sinkage, slip 1\n\nModel (paper) in N; regenerated by `testbed-sim figures`.\n\n| Force | VL1 wave | VL1 tripod | VL2 wave | VL2 tripod |\n|---|---|---|---|---|\n",
    );
    let mut model = Vec::new();
    let mut trows = Vec::new();
    for (soil, gait, vals) in &paper {
        let p = predict(
            &safer.vehicle,
            &soils.get(soil)?.soil,
            &conditions(gravity::MARS, *gait, 1.0, Some(0.01)),
            &options,
        )?;
        let f = p.leg.forces;
        let m = [
            f.shear_ho,
            f.draught_fd,
            f.active_fa,
            f.friction_ff,
            f.total(),
            p.drawbar_pull,
        ];
        for (k, name) in names.iter().enumerate() {
            trows.push(Table1Row {
                soil: soil.to_string(),
                gait: gait.name().into(),
                force: name.to_string(),
                model_n: m[k],
                paper_n: vals[k],
                deviation_pct: (m[k] / vals[k] - 1.0) * 100.0,
            });
        }
        model.push(m);
    }
    for (k, name) in names.iter().enumerate() {
        let cells: Vec<String> = (0..4)
            .map(|c| format!("{:.2} ({:.2})", model[c][k], paper[c].2[k]))
            .collect();
        let _ = writeln!(md, "| {name} | {} |", cells.join(" | "));
    }
    let md_path = a.out.join("table1.md");
    std::fs::write(&md_path, md).with_context(|| format!("writing {}", md_path.display()))?;
    written.push(md_path);
    let stem = a.out.join("table1");
    written.extend(write_tables(
        &stem,
        &serde_json::json!({"table": "Table 1"}),
        &trows,
    )?);

    let mut out = format!("{} files written:\n", written.len());
    for f in written {
        let _ = writeln!(out, "  {}", f.display());
    }
    Ok(out)
}
