//! The campaign's charts: for each axis, the soil force per leg and the sinkage of every
//! completed run against the axis value, with LPTPT at each run's measured state and its
//! mean at each value as a line. A `[soil_class]` campaign also gets them against the drawn
//! friction angle.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::table::{Cell, Header, Row, output};
use crate::plot::{Chart, Series, Style, write_chart};

/// A row's x on a chart (None: not on it).
type RowX = Box<dyn Fn(&Row) -> Option<f64>>;

/// An x-axis of the charts: its label, the x of a row (None: not on this chart), and its
/// category names for a text axis.
struct XAxis {
    key: String,
    label: String,
    x: RowX,
    /// The row's values on the other axes, as a legend tag (its group).
    others: Box<dyn Fn(&Row) -> String>,
    categories: Option<Vec<String>>,
}

/// Writes the charts of `rows` to `dir` (PNG and SVG each); returns the files.
pub fn write_plots(header: &Header, rows: &[Row], dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("creating {}: {e}", dir.display()))?;
    let mut files = Vec::new();
    for axis in x_axes(header, rows) {
        for (what, unit, sim, model, scale) in [
            ("soil force per leg", "N", "force_x_n", "lptpt_force_n", 1.0),
            ("sinkage", "mm", "sinkage_m", "lptpt_sinkage_m", 1e3),
        ] {
            let chart = chart(
                &axis,
                rows,
                (what, unit),
                (output(sim), output(model)),
                scale,
                &header.campaign,
            );
            let stem = dir.join(format!(
                "{}_{}",
                axis.key,
                if scale == 1.0 { "force" } else { "sinkage" }
            ));
            files.extend(write_chart(&chart, &stem)?);
        }
    }
    Ok(files)
}

/// The axes of the campaign, and the drawn friction angle of a soil-class campaign.
fn x_axes(header: &Header, rows: &[Row]) -> Vec<XAxis> {
    let mut axes: Vec<XAxis> = header
        .axes
        .iter()
        .enumerate()
        .map(|(k, (key, numeric))| {
            let categories = (!numeric).then(|| {
                let mut seen: Vec<String> = Vec::new();
                for r in rows {
                    if let Some(Cell::Text(s)) = r.axes.get(k)
                        && !seen.contains(s)
                    {
                        seen.push(s.clone());
                    }
                }
                seen
            });
            let cats = categories.clone();
            XAxis {
                key: key.clone(),
                label: key.clone(),
                x: Box::new(move |r: &Row| match (r.axes.get(k), &cats) {
                    (Some(Cell::Number(x)), None) => Some(*x),
                    (Some(Cell::Text(s)), Some(c)) => c.iter().position(|t| t == s).map(|i| i as f64),
                    _ => None,
                }),
                others: others(header, Some(k)),
                categories,
            }
        })
        .collect();
    if rows.iter().any(|r| r.soil_draw.is_some()) {
        let phi = output("soil_friction_angle_deg");
        axes.push(XAxis {
            key: "soil_friction_angle_deg".into(),
            label: "drawn friction angle φ [deg]".into(),
            x: Box::new(move |r: &Row| r.outputs[phi]),
            others: others(header, None),
            categories: None,
        });
    }
    axes
}

/// A legend tag and its simulated and LPTPT points.
type Group = (String, Vec<(f64, f64)>, Vec<(f64, f64)>);

/// The most groups (combinations of the other axes) drawn as lines of their own; more are
/// drawn as one mean line.
const MAX_GROUPS: usize = 8;

/// The legend tag of a row's values on every axis but `skip`.
fn others(header: &Header, skip: Option<usize>) -> Box<dyn Fn(&Row) -> String> {
    let keys: Vec<(usize, String)> = header
        .axes
        .iter()
        .enumerate()
        .filter(|(k, _)| Some(*k) != skip)
        .map(|(k, (key, _))| (k, key.clone()))
        .collect();
    Box::new(move |r: &Row| {
        let parts: Vec<String> = keys
            .iter()
            .map(|(k, key)| match r.axes.get(*k) {
                Some(Cell::Number(x)) => format!("{key} = {x}"),
                Some(Cell::Text(s)) => format!("{key} = {s}"),
                None => String::new(),
            })
            .collect();
        parts.join(", ")
    })
}

/// One chart: the simulated value and LPTPT's (columns `cols`, times `scale`) against `axis`;
/// one colour per combination of the other axes' values, with LPTPT's mean over its runs at
/// each x as the line.
fn chart(
    axis: &XAxis,
    rows: &[Row],
    (what, unit): (&str, &str),
    cols: (usize, usize),
    scale: f64,
    name: &str,
) -> Chart {
    // (legend tag, simulated points, LPTPT points) per combination of the other axes.
    let mut groups: Vec<Group> = Vec::new();
    for r in rows.iter().filter(|r| r.status == "completed") {
        let (Some(x), Some(s), Some(m)) = ((axis.x)(r), r.outputs[cols.0], r.outputs[cols.1]) else {
            continue;
        };
        let key = (axis.others)(r);
        let k = match groups.iter().position(|g| g.0 == key) {
            Some(k) => k,
            None => {
                groups.push((key, Vec::new(), Vec::new()));
                groups.len() - 1
            }
        };
        groups[k].1.push((x, s * scale));
        groups[k].2.push((x, m * scale));
    }
    if groups.len() > MAX_GROUPS {
        let all = groups
            .drain(..)
            .fold((String::new(), Vec::new(), Vec::new()), |mut a, g| {
                a.1.extend(g.1);
                a.2.extend(g.2);
                a
            });
        groups.push(all);
    }
    let mut series = Vec::new();
    for (k, (key, sim, model)) in groups.iter().enumerate() {
        let tag = if key.is_empty() {
            String::new()
        } else {
            format!(", {key}")
        };
        series.push(Series {
            label: format!("simulated testbed{tag}"),
            points: sim.clone(),
            style: Style::MarkersIn(k),
        });
        series.push(Series {
            label: format!("LPTPT at the measured states{tag}"),
            points: mean_by_x(model),
            style: Style::LineIn(k),
        });
    }
    Chart {
        title: format!("campaign {name}: {what} against {}", axis.key),
        x_label: axis.label.clone(),
        y_label: format!("{what} [{unit}]"),
        series,
        x_categories: axis.categories.clone(),
        ..Chart::default()
    }
}

/// The mean y at each distinct x, in x order.
fn mean_by_x(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut by_x: BTreeMap<u64, (f64, f64, usize)> = BTreeMap::new();
    for &(x, y) in points {
        let e = by_x.entry(x.to_bits()).or_insert((x, 0.0, 0));
        e.1 += y;
        e.2 += 1;
    }
    let mut line: Vec<(f64, f64)> = by_x.values().map(|&(x, sum, n)| (x, sum / n as f64)).collect();
    line.sort_by(|a, b| a.0.total_cmp(&b.0));
    line
}
