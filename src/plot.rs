//! Line charts as PNG and SVG (plotters), for sweeps and the paper's figures.
//!
//! Text is drawn with DejaVu Sans, compiled in (`assets/fonts/`, Bitstream Vera licence), so
//! plots need no system font library and look the same on every machine.

use crate::output::{commit, partial_path};
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// One line on a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points, in plot units.
    pub points: Vec<(f64, f64)>,
    /// How the points are drawn.
    pub style: Style,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A line through the points (a model curve).
    Line,
    /// A line with a marker at each point (sparse data).
    LineAndMarkers,
    /// Filled markers only (measurements).
    Markers,
    /// Hollow markers only (a model evaluated at measured states).
    HollowMarkers,
    /// Small filled markers in palette colour `k` (one group of measurements beside the
    /// line of the same colour, e.g. one plate size and its fit).
    MarkersIn(usize),
    /// A line in palette colour `k`.
    LineIn(usize),
}

/// A shaded band between two curves (e.g. the bounds over a soil class).
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Legend text.
    pub label: String,
    /// (x, lower, upper).
    pub points: Vec<(f64, f64, f64)>,
}

/// A chart: title, axis labels with units, lines, an optional band and vertical markers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x-axis label, with its unit.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Optional band, drawn under the lines.
    pub band: Option<Band>,
    /// Vertical marker lines (x, label).
    pub markers: Vec<(f64, String)>,
    /// Category names for x = 0, 1, 2, … (a sweep over soils).
    pub x_categories: Option<Vec<String>>,
    /// Lines of text under the plot, in red (verdicts: a law the data contradict).
    pub notes: Vec<String>,
}

const SIZE: (u32, u32) = (1100, 720);
static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        // The font is compiled in and checked by the plot test; failure would be a build defect.
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans font is valid"));
    });
}

/// Writes `stem.png` and `stem.svg`; returns both paths.
pub fn write_chart(chart: &Chart, stem: &Path) -> anyhow::Result<Vec<PathBuf>> {
    register_font();
    let png = crate::output::with_ext(stem, "png");
    let svg = crate::output::with_ext(stem, "svg");
    // Both are drawn under their temporary names (`crate::output`), then both renamed: a
    // failure leaves neither half a chart nor a PNG without its SVG, and no temporary file.
    let (png_tmp, svg_tmp) = (partial_path(&png), partial_path(&svg));
    let drawn = (|| -> anyhow::Result<()> {
        let root = BitMapBackend::new(&png_tmp, SIZE).into_drawing_area();
        draw(&root, chart).map_err(|e| anyhow::anyhow!("drawing {}: {e}", png.display()))?;
        root.present()
            .map_err(|e| anyhow::anyhow!("writing {}: {e}", png.display()))?;
        let root = SVGBackend::new(&svg_tmp, SIZE).into_drawing_area();
        draw(&root, chart).map_err(|e| anyhow::anyhow!("drawing {}: {e}", svg.display()))?;
        root.present()
            .map_err(|e| anyhow::anyhow!("writing {}: {e}", svg.display()))?;
        Ok(())
    })();
    if drawn.is_err() {
        let _ = (std::fs::remove_file(&png_tmp), std::fs::remove_file(&svg_tmp));
    }
    drawn?;
    commit(&png_tmp, &png)?;
    commit(&svg_tmp, &svg)?;
    Ok(vec![png, svg])
}

/// The most lines of notes drawn under a chart (the plot keeps 480 of its 720 px).
const MAX_NOTE_LINES: usize = 12;

/// `notes` as lines of at most `width` characters, broken at spaces.
fn wrap(notes: &[String], width: usize) -> Vec<String> {
    let mut out = Vec::new();
    for note in notes {
        let mut line = String::new();
        for word in note.split(' ') {
            if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
                out.push(std::mem::take(&mut line));
                line.push_str("    ");
            } else if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
        out.push(line);
    }
    out
}

/// The data range with 5 % padding (and a unit span if flat).
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// The axes' spans: every series, band and marker, with the zero line for forces when it is
/// close.
fn axis_ranges(chart: &Chart) -> ((f64, f64), (f64, f64)) {
    let xs = chart.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let band_x = chart.band.iter().flat_map(|b| b.points.iter().map(|p| p.0));
    let (x0, x1) = span(xs.chain(band_x).chain(chart.markers.iter().map(|m| m.0)));
    let ys = chart.series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let band_y = chart
        .band
        .iter()
        .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2]));
    let (mut y0, y1) = span(ys.chain(band_y));
    if y0 > 0.0 && y0 < 0.3 * y1 {
        y0 = 0.0; // forces: show the zero line when it is close
    }
    ((x0, x1), (y0, y1))
}

type Plot<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One series in its style, with its legend entry; series `k` takes the palette's k-th colour.
fn draw_series<DB: DrawingBackend>(
    c: &mut Plot<'_, DB>,
    k: usize,
    s: &Series,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    // Measurements in dark blue and model-at-measured-state in orange, so that they stand
    // out from the palette's lines whatever their order.
    let color = match s.style {
        Style::Markers => RGBColor(20, 60, 160).to_rgba(),
        Style::HollowMarkers => RGBColor(230, 120, 0).to_rgba(),
        Style::Line | Style::LineAndMarkers => Palette99::pick(k).to_rgba(),
        Style::MarkersIn(g) | Style::LineIn(g) => Palette99::pick(g).to_rgba(),
    };
    match s.style {
        Style::Line | Style::LineAndMarkers | Style::LineIn(_) => {
            c.draw_series(LineSeries::new(s.points.clone(), color.stroke_width(2)))?
                .label(s.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            if s.style == Style::LineAndMarkers {
                c.draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
            }
        }
        Style::Markers => {
            c.draw_series(s.points.iter().map(|&p| Circle::new(p, 5, color.filled())))?
                .label(s.label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, color.filled()));
        }
        Style::MarkersIn(_) => {
            c.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, color.filled())))?
                .label(s.label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
        }
        Style::HollowMarkers => {
            c.draw_series(s.points.iter().map(|&p| Circle::new(p, 7, color.stroke_width(2))))?
                .label(s.label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 7, color.stroke_width(2)));
        }
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let mut lines = wrap(&chart.notes, 135);
    if lines.len() > MAX_NOTE_LINES {
        let more = lines.len() - (MAX_NOTE_LINES - 1);
        lines.truncate(MAX_NOTE_LINES - 1);
        lines.push(format!("... and {more} more lines (the report has them all)"));
    }
    let root = if lines.is_empty() {
        root.clone()
    } else {
        let (plot, text) = root.split_vertically(SIZE.1 as i32 - 10 - 20 * lines.len() as i32);
        let style = ("sans-serif", 15).into_font().color(&RGBColor(190, 0, 0));
        for (k, line) in lines.iter().enumerate() {
            text.draw(&Text::new(line.clone(), (20, 20 * k as i32), style.clone()))?;
        }
        plot
    };
    let root = &root;
    let ((x0, x1), (y0, y1)) = axis_ranges(chart);
    let mut c = ChartBuilder::on(root)
        .caption(&chart.title, ("sans-serif", 26))
        .margin(18)
        .x_label_area_size(55)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let categories = chart.x_categories.clone().unwrap_or_default();
    let fmt_cat = |x: &f64| {
        let k = x.round();
        if (x - k).abs() < 1e-6 && k >= 0.0 {
            categories.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let mut mesh = c.configure_mesh();
    mesh.x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18));
    if chart.x_categories.is_some() {
        mesh.x_labels(categories.len().max(2) * 4)
            .x_label_formatter(&fmt_cat);
    }
    mesh.draw()?;

    if let Some(band) = &chart.band {
        let mut outline: Vec<(f64, f64)> = band.points.iter().map(|p| (p.0, p.2)).collect();
        outline.extend(band.points.iter().rev().map(|p| (p.0, p.1)));
        let fill = RGBColor(120, 150, 200).mix(0.25);
        c.draw_series(std::iter::once(Polygon::new(outline, fill.filled())))?
            .label(band.label.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], fill.filled()));
    }
    for (k, s) in chart.series.iter().enumerate() {
        draw_series(&mut c, k, s)?;
    }
    for (x, label) in &chart.markers {
        c.draw_series(LineSeries::new(vec![(*x, y0), (*x, y1)], BLACK.stroke_width(1)))?
            .label(label.clone())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    Ok(())
}
