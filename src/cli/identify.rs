//! `testbed-sim identify`: soil parameters from plate-sinkage and shear tests, as a soil
//! record (`--soils` reads it) or as JSON with every standard error and verdict.

use std::path::PathBuf;

use anyhow::{Context, bail};

use crate::identify::Identified;
use crate::identify::fit::Noise;
use crate::identify::record::{RecordMeta, samples, soil_record};
use crate::identify::rig::Rig;
use crate::identify::table::Table;
use crate::identify::{plate, shear};
use crate::terramech::error::check_range;

/// What `identify` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum IdentifyFormat {
    /// A `[[soil]]` record in the soil database's format.
    Toml,
    /// Every estimate with its standard error, verdict and reason, the correlations and the
    /// residual statistics.
    Json,
}

/// Arguments of `identify`.
#[derive(Debug, Clone, clap::Args)]
pub struct IdentifyArgs {
    /// Plate-sinkage CSV files: trial,plate_diameter_m,sinkage_m,force_n (or
    /// plate_width_m,plate_length_m for rectangular plates); rows in the order acquired.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    plate: Vec<PathBuf>,
    /// Shear-test CSV files: trial,normal_stress_pa,shear_displacement_m,shear_stress_pa.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    shear: Vec<PathBuf>,
    /// Testbed recordings (MCAP with the run's scenario and URDF attached): the settle is a
    /// plate test with the foot, the strokes' windows give tau_max; needs --analogue. Values
    /// are corrected for the closed-form fit's bias by re-simulating the recordings.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    recording: Vec<PathBuf>,
    /// Area of the shear plate or box the shear tests used [m²] (K belongs to it).
    #[arg(long, value_name = "M2")]
    shear_area_m2: Option<f64>,
    /// Database soil that supplies what the data do not identify.
    #[arg(long, value_name = "ID")]
    analogue: Option<String>,
    /// Measured bulk density [kg/m³] (plate and shear tests do not give it).
    #[arg(long, value_name = "KG_M3")]
    density_kg_m3: Option<f64>,
    /// The record's id (a plain name).
    #[arg(long, default_value = "identified-soil")]
    id: String,
    /// The record's name; default: "Soil identified from FILES".
    #[arg(long)]
    name: Option<String>,
    /// The record's body.
    #[arg(long, default_value = "earth")]
    body: String,
    /// real, simulant or terrestrial.
    #[arg(long, default_value = "terrestrial")]
    kind: String,
    /// Soil class; default: the analogue's, else `identified`.
    #[arg(long)]
    class: Option<String>,
    /// Confidence tag of the record (verified, secondary, unverified, assumption).
    #[arg(long, default_value = "unverified")]
    confidence: String,
    /// Smallest ratio of the largest to the smallest plate b (normal stress) that may
    /// separate kc from kphi (c from phi).
    #[arg(long, default_value_t = 1.5)]
    min_span: f64,
    /// Do not fit a zero offset per trial (for data already tared).
    #[arg(long)]
    no_offsets: bool,
    /// Where the plate tests' sinkages are measured from: `first-row` (each trial's first row
    /// is the plate resting unloaded on the surface: a transducer's zero is removed) or
    /// `as-given` (depth below the undisturbed surface; the first row may be loaded).
    /// Default `first-row`; `as-given` with `--unordered`.
    #[arg(long, value_enum)]
    sinkage_datum: Option<SinkageDatum>,
    /// Every row of a plate trial is on its loading branch, at its sinkage as given: points
    /// digitized from a figure, or sorted, whose order is not the order acquired.
    #[arg(long)]
    unordered: bool,
    /// Write the record even when the law does not describe the data (plate sizes whose
    /// pressures at equal sinkage no positive k_c, k_phi give, or the trial-level lack-of-fit
    /// F-test where trials repeat a plate size or a normal stress); the verdict heads it.
    #[arg(long)]
    accept_lack_of_fit: bool,
    /// The errors' model: `additive` (the same spread everywhere), `proportional` (a spread
    /// proportional to the force or stress), `auto` (σ ∝ |f|^p, p estimated from the
    /// residuals and reported as residuals.noise_power).
    #[arg(long, value_enum, default_value_t = NoiseArg::Additive)]
    noise: NoiseArg,
    /// The plate tests' sinkage reading error, 1σ [mm] (a digitized figure's, a transducer's):
    /// above 0 the plate fit is errors-in-variables (orthogonal distance regression), which
    /// takes out the bias a fit at the read sinkages has where the law curves over ±σ.
    #[arg(long, default_value_t = 0.0)]
    sinkage_sd_mm: f64,
    /// The 95 % intervals stated: `laplace` (±1.96 sandwich standard errors, robust to a
    /// wrong error model and to outliers) or `profile` (the profile likelihood's: weighted
    /// least squares at `--noise`'s spreads, asymmetric where that objective is; for few rows
    /// a trial or few trials, where the sandwich's is poor; it trusts `--noise`). The value
    /// stated stays the robust fit's; with `profile` it is identified when its interval lies
    /// within a factor of two of it. Plate and shear tests; the joint samples keep the
    /// sandwich's covariance.
    #[arg(long, value_enum, default_value_t = IntervalArg::Laplace)]
    interval: IntervalArg,
    #[arg(long, value_enum, default_value_t = IdentifyFormat::Toml)]
    format: IdentifyFormat,
    /// Also write charts of the data, the fit and the residuals (PNG and SVG) into DIR.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Also write samples of the identified parameters' joint distribution (CSV) to FILE,
    /// for `assess --soil-samples` (the record needs no flag: those soils carry the correlations).
    #[arg(long, value_name = "FILE")]
    samples: Option<PathBuf>,
    /// How many joint samples.
    #[arg(long, default_value_t = 2000)]
    samples_count: usize,
    /// Seed of the joint samples.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    #[command(flatten)]
    overwrite: super::OverwriteArgs,
    #[command(flatten)]
    db: super::DbArgs,
}

/// Checks the flags that do not depend on the data.
fn check_args(a: &IdentifyArgs) -> anyhow::Result<()> {
    if a.plate.is_empty() && a.shear.is_empty() && a.recording.is_empty() {
        bail!(
            "identify needs plate tests (--plate FILE...), shear tests (--shear FILE...) or both, or testbed recordings (--recording FILE...)"
        );
    }
    if !a.recording.is_empty() && !(a.plate.is_empty() && a.shear.is_empty()) {
        bail!("--recording cannot be combined with --plate or --shear: identify them in separate runs");
    }
    if !a.recording.is_empty() && a.plot.is_some() {
        bail!(
            "--plot: charts of a recording's identification are not drawn yet (the bias-corrected law is not a fit of the recorded curve, and a chart of the two needs its own design); use --format json for the strokes, the bias and the sensitivities"
        );
    }
    if a.interval == IntervalArg::Profile && !a.recording.is_empty() {
        bail!(
            "--interval profile with --recording: a recording's intervals come from its bias correction's re-simulations, not from one fit's objective; use --interval laplace"
        );
    }
    if a.interval == IntervalArg::Profile && a.sinkage_sd_mm > 0.0 {
        bail!(
            "--interval profile with --sinkage-sd-mm {}: profile intervals of the errors-in-variables fit are not built (holding its latent sinkages would narrow them); use --interval laplace",
            a.sinkage_sd_mm
        );
    }
    if !(a.min_span >= 1.0 && a.min_span.is_finite()) {
        bail!("--min-span {}: must be a finite ratio >= 1", a.min_span);
    }
    if a.samples.is_some() && !(10..=1_000_000).contains(&a.samples_count) {
        bail!("--samples-count {}: allowed 10 to 1000000", a.samples_count);
    }
    crate::names::check_file_stem("--id", &a.id)?;
    if a.out.is_some() && a.out == a.samples {
        bail!("--out and --samples name the same file");
    }
    let outputs = a.out.iter().chain(&a.samples).map(PathBuf::as_path);
    crate::output::refuse_existing(outputs, a.overwrite.force)
}

/// The record's description from the flags.
fn record_meta<'a>(a: &IdentifyArgs, analogue: Option<&'a crate::data::SoilRecord>) -> RecordMeta<'a> {
    let files: Vec<String> = [&a.plate, &a.shear, &a.recording]
        .into_iter()
        .flatten()
        .map(|p| p.display().to_string())
        .collect();
    RecordMeta {
        id: a.id.clone(),
        name: a
            .name
            .clone()
            .unwrap_or_else(|| format!("Soil identified from {}", files.join(", "))),
        body: a.body.clone(),
        kind: a.kind.clone(),
        class: a.class.clone(),
        confidence: a.confidence.clone(),
        density: a.density_kg_m3,
        analogue,
        accept_lack_of_fit: a.accept_lack_of_fit,
    }
}

/// The fit's options from the flags.
fn plate_options(a: &IdentifyArgs) -> anyhow::Result<plate::Options> {
    Ok(plate::Options {
        min_span: a.min_span,
        offsets: !a.no_offsets,
        datum: match (a.sinkage_datum, a.unordered) {
            (Some(SinkageDatum::AsGiven) | None, true) | (Some(SinkageDatum::AsGiven), false) => {
                plate::Datum::AsGiven
            }
            (Some(SinkageDatum::FirstRow), true) => {
                bail!(
                    "--sinkage-datum first-row with --unordered: unordered rows have no first row to measure from"
                )
            }
            (Some(SinkageDatum::FirstRow) | None, false) => plate::Datum::FirstRow,
        },
        unordered: a.unordered,
        sinkage_sd: {
            check_range("sinkage_sd_mm", a.sinkage_sd_mm, 0.0, false, 100.0, false)?;
            if a.sinkage_sd_mm > 0.0 && !a.unordered {
                // Re-zeroed on a first row, the errors are differences sharing that row's;
                // picked by the loading-branch rule, the rows read high are kept: neither is
                // the independent reading error the fit models.
                bail!(
                    "--sinkage-sd-mm {} needs --unordered (every row at its sinkage as given, as digitized data are): the loading-branch rule and the first-row datum would select and correlate the sinkages' errors",
                    a.sinkage_sd_mm
                );
            }
            a.sinkage_sd_mm * 1e-3
        },
        noise: match a.noise {
            NoiseArg::Additive => Noise::Additive,
            NoiseArg::Proportional => Noise::Proportional,
            NoiseArg::Auto => Noise::Auto,
        },
        interval: match a.interval {
            IntervalArg::Laplace => plate::Interval::Laplace,
            IntervalArg::Profile => plate::Interval::Profile,
        },
    })
}

pub(super) fn run(a: &IdentifyArgs) -> anyhow::Result<String> {
    check_args(a)?;
    let opt = plate_options(a)?;
    let db = a.db.soils()?;
    let analogue = a.analogue.as_deref().map(|id| db.get(id)).transpose()?;
    let meta = record_meta(a, analogue);
    let ident = if a.recording.is_empty() {
        identify(a, &opt)?
    } else {
        let vehicles = a.db.vehicles()?;
        let rigs: Vec<Rig> = a
            .recording
            .iter()
            .map(|p| Rig::read(p, &db, &vehicles))
            .collect::<anyhow::Result<_>>()?;
        crate::identify::rig::identify(&rigs, &meta, &opt)?
    };
    let record = soil_record(&ident, &meta);
    // Samples only of a record that stands; charts only of a fit that is a soil.
    if let (Err(e), true) = (&record, a.samples.is_some()) {
        bail!("no joint samples without a record: {e:#}");
    }
    if !ident.not_a_soil().is_empty() && a.plot.is_some() {
        bail!("no charts of a fit that is not a soil (see its verdicts with --format json)");
    }
    let text = match a.format {
        IdentifyFormat::Json => serde_json::to_string_pretty(&ident)? + "\n",
        IdentifyFormat::Toml => record?,
    };
    let mut notes = match &a.plot {
        Some(dir) => plots(&ident, dir, a.overwrite.force)?,
        None => String::new(),
    };
    for line in ident.offset_warnings() {
        notes.push_str(&format!("warning: {line}\n"));
    }
    let plate_files = a.recording.is_empty();
    if let (Some(p), false, plate::Datum::FirstRow, true) =
        (&ident.plate, opt.offsets, opt.datum, plate_files)
    {
        notes.push_str(&loaded_first_rows(p));
    }
    if let Some(path) = &a.samples {
        crate::output::write(path, samples(&ident, &meta, a.samples_count, a.seed)?)?;
        notes.push_str(&format!(
            "  {} joint samples {}\n",
            a.samples_count,
            path.display()
        ));
    }
    match &a.out {
        Some(out) => {
            crate::output::write(out, &text)?;
            Ok(format!(
                "identified {} → {}\n{notes}",
                ident.files.join(", "),
                out.display()
            ))
        }
        None => {
            eprint!("{notes}");
            Ok(text)
        }
    }
}

/// The errors' model (`--noise`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum NoiseArg {
    /// The same spread at every point.
    Additive,
    /// A spread proportional to the force (shear stress).
    Proportional,
    /// σ ∝ |f|^p, p estimated from the residuals.
    Auto,
}

/// Which intervals are stated (`--interval`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum IntervalArg {
    /// ±1.96 sandwich (HC3) standard errors.
    Laplace,
    /// The profile likelihood's.
    Profile,
}

/// Where the sinkages of plate tests are measured from (`--sinkage-datum`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SinkageDatum {
    /// Each trial's first row: the plate resting unloaded on the surface.
    FirstRow,
    /// As given: the depth below the undisturbed surface.
    AsGiven,
}

/// A warning line per tared trial (no offsets fitted) whose first row, taken as the plate
/// resting unloaded on the surface, carries a load: more than 1 % of the trial's largest
/// force and more than twice the fit's robust scale (so that noise about a true zero is not
/// flagged). The sinkages are then likely depths below the surface, and re-zeroing them on
/// that row biases n.
fn loaded_first_rows(p: &plate::PlateResult) -> String {
    let mut out = String::new();
    for (k, t) in p.trials.iter().enumerate() {
        let forces = p.points.iter().filter(|q| q.0 == k).map(|q| q.2);
        let at = p.points.iter().position(|q| q.0 == k);
        let first = at.map_or(0.0, |i| p.points[i].2);
        // The first row's own noise: the robust scale times its relative spread (1 additive).
        let spread = at.and_then(|i| p.fit.spread.get(i)).copied().unwrap_or(1.0);
        let peak = forces.fold(0.0, f64::max);
        if peak > 0.0 && first > 0.01 * peak && first > 2.0 * p.residuals.robust_scale * spread {
            out.push_str(&format!(
                "  warning: trial `{}` starts loaded ({first:.4} N, {:.1} % of its largest force) but its first row is taken as the plate resting on the surface: if the sinkages are depths below the undisturbed surface, give --sinkage-datum as-given\n",
                t.trial,
                100.0 * first / peak
            ));
        }
    }
    out
}

/// Writes the charts into `dir`; returns a line per file.
fn plots(ident: &Identified, dir: &std::path::Path, force: bool) -> anyhow::Result<String> {
    use crate::identify::plots::{plate_charts, shear_charts};
    let mut charts = Vec::new();
    if let Some(p) = &ident.plate {
        let [fit, res] = plate_charts(p);
        charts.extend([("plate_fit", fit), ("plate_residuals", res)]);
    }
    if let Some(s) = &ident.shear {
        let [fit, res] = shear_charts(s);
        charts.extend([("shear_fit", fit), ("shear_residuals", res)]);
    }
    let paths: Vec<PathBuf> = charts
        .iter()
        .flat_map(|(stem, _)| ["png", "svg"].map(|e| dir.join(format!("{stem}.{e}"))))
        .collect();
    crate::output::refuse_existing(paths.iter().map(PathBuf::as_path), force)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut lines = String::new();
    for (stem, chart) in &charts {
        for p in crate::plot::write_chart(chart, &dir.join(stem))? {
            lines.push_str(&format!("  chart {}\n", p.display()));
        }
    }
    Ok(lines)
}

/// Reads every file and fits.
fn identify(a: &IdentifyArgs, opt: &plate::Options) -> anyhow::Result<Identified> {
    let mut files = Vec::new();
    let mut plates = Vec::new();
    for p in &a.plate {
        plates.extend(plate::read(&Table::read(p)?)?);
        files.push(p.display().to_string());
    }
    let mut shears = Vec::new();
    for p in &a.shear {
        shears.extend(shear::read(&Table::read(p)?)?);
        files.push(p.display().to_string());
    }
    let plate = (!plates.is_empty())
        .then(|| plate::identify(&plates, opt).context("plate tests"))
        .transpose()?;
    let shear = if shears.is_empty() {
        None
    } else {
        let area = match a.shear_area_m2 {
            Some(v) if v > 0.0 && v.is_finite() => v,
            Some(v) => bail!("--shear-area-m2 {v}: must be > 0"),
            None => bail!(
                "--shear-area-m2 is needed with --shear: K belongs to the area of the plate it was measured on (paper eq. 4)"
            ),
        };
        Some(shear::identify(&shears, area, opt).context("shear tests")?)
    };
    Ok(Identified {
        files,
        plate,
        shear,
        rig: None,
    })
}
