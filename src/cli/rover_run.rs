//! `testbed-sim rover run SCENARIO.toml`: a rover scenario's drawbar protocol walked and
//! recorded to MCAP (see [`crate::sim::rover::scenario`] and [`crate::sim::msgs::rover`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Context;

use super::dbp_tables::{dbp_csv, dbp_table, gap_table, lptpt_columns, rake_table};
use super::{DbArgs, OverwriteArgs, progress_bar};
use crate::sim::msgs;
use crate::sim::record::{McapRecorder, NullRecorder, Recorder, RecordingInfo};
use crate::sim::rover::drawbar::{self, DrawbarPoint};
use crate::sim::rover::publish::RoverPublisher;
use crate::sim::rover::scenario::{ResolvedRover, RoverScenario};
use crate::sim::rover::{Floor, RoverModel};
use crate::sim::run::{Interrupted, soil_metadata};

/// Arguments of `rover run`.
#[derive(Debug, Clone, clap::Args)]
pub struct RoverRunArgs {
    /// Rover scenario file (see scenarios/rover_*.toml).
    scenario: PathBuf,
    /// Recording to write; default out/<scenario name>.mcap.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    overwrite: OverwriteArgs,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Run without writing a recording.
    #[arg(long)]
    no_record: bool,
    /// Also write the drawbar points as CSV to FILE (atomically; `rover dbp`'s columns, the
    /// testbed's left empty).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    #[command(flatten)]
    db: DbArgs,
}

pub(super) fn run(a: &RoverRunArgs) -> anyhow::Result<String> {
    let file = a.scenario.display().to_string();
    let text =
        std::fs::read_to_string(&a.scenario).with_context(|| format!("cannot read scenario {file}"))?;
    let (soils, vehicles) = (a.db.soils()?, a.db.vehicles()?);
    let resolved = RoverScenario::parse(&file, &text)?
        .resolve(&soils, &vehicles)
        .with_context(|| format!("scenario {file}"))?;
    // Built (its servos checked at dt) before any file is created.
    let model = Arc::new(RoverModel::new(&resolved.vehicle, resolved.config.clone())?);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}.mcap", resolved.scenario.name)));
    if let Some(csv) = &a.csv {
        crate::output::refuse_existing([csv.as_path()], a.overwrite.force)?;
    }
    let mut recorder = recorder(a, &out, &resolved, &text)?;
    let steps = (resolved.max_duration(model.plan.duty) / resolved.config.dt).ceil() as u64;
    let bar = progress_bar(steps, a.quiet);
    bar.set_message(resolved.scenario.name.clone());
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        // A handler may already be set (a second run in one process): Ctrl-C then keeps its
        // default meaning.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    }
    let mut publisher = RoverPublisher::new(&model, resolved.record_every);
    let mut observe = |run: &crate::sim::rover::RoverRun| -> anyhow::Result<()> {
        if interrupted.load(Ordering::SeqCst) {
            return Err(Interrupted { t: run.time }.into());
        }
        bar.inc(1);
        publisher.step(recorder.as_mut(), run)
    };
    let points = drawbar::measure_observed(&model, &resolved.protocol, &mut observe);
    bar.finish_and_clear();
    recorder.finish()?;
    let points = points?;
    report(a, &resolved, &model, &points, &out)
}

/// The drawbar table (and CSV) of the points walked.
fn report(
    a: &RoverRunArgs,
    resolved: &ResolvedRover,
    model: &RoverModel,
    points: &[DrawbarPoint],
    out: &Path,
) -> anyhow::Result<String> {
    let (lptpt, at_rake) = lptpt_columns(model, &resolved.vehicle, points)?;
    let soil = resolved.soil_id.as_deref().unwrap_or("the rigid floor");
    let gaps = drawbar::gaps(model, &resolved.vehicle, points)?;
    let plan = model
        .config()
        .gait
        .model_gait()
        .legs_in_stance(resolved.vehicle.vehicle.legs);
    if let Some(csv) = &a.csv {
        let none = vec![Err("not run by rover run".to_string()); points.len()];
        let text = dbp_csv(model, soil, points, &lptpt, &at_rake, &none, gaps.as_deref());
        crate::output::write(csv, text)?;
    }
    let recording = if a.no_record {
        "not recorded".to_string()
    } else {
        format!("recording {}", out.display())
    };
    Ok(format!(
        "{}: {recording}\n{}{}{}",
        resolved.scenario.name,
        dbp_table(model, soil, points, &lptpt),
        rake_table(points, &at_rake),
        gap_table(points, gaps.as_deref(), plan)
    ))
}

/// Nothing with `--no-record`, else a new MCAP file at `out` (an existing one only with
/// `--force`), with the scenario and the rover's URDF attached.
fn recorder(
    a: &RoverRunArgs,
    out: &Path,
    resolved: &ResolvedRover,
    text: &str,
) -> anyhow::Result<Box<dyn Recorder>> {
    if a.no_record {
        return Ok(Box::new(NullRecorder));
    }
    let partial = crate::output::partial_path(out);
    crate::output::refuse_existing([out, partial.as_path()], a.overwrite.force)?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let name = a
        .scenario
        .file_name()
        .map_or("rover.toml".into(), |n| n.to_string_lossy().into_owned());
    let v = &resolved.vehicle;
    let info = RecordingInfo {
        scenario: (name, text.to_string()),
        urdf: (format!("{}.urdf", v.id), crate::sim::rover::urdf::rover_urdf(v)?),
        metadata: metadata(resolved),
    };
    Ok(Box::new(McapRecorder::create_with(
        out,
        &info,
        msgs::rover::topics(),
    )?))
}

/// The run, the vehicle and the soil as recording metadata.
fn metadata(r: &ResolvedRover) -> BTreeMap<String, BTreeMap<String, String>> {
    let c = &r.config;
    let pairs = |v: &[(&str, String)]| v.iter().map(|(k, x)| (k.to_string(), x.clone())).collect();
    let mut m = BTreeMap::new();
    m.insert(
        "run".into(),
        pairs(&[
            (
                "tool",
                concat!("testbed-sim ", env!("CARGO_PKG_VERSION")).to_string(),
            ),
            ("scenario", r.scenario.name.clone()),
            ("dt_s", c.dt.to_string()),
            ("gravity_m_s2", c.gravity.to_string()),
            ("tilt_deg", c.tilt.to_degrees().to_string()),
            ("tether_levels", format!("{:?}", r.protocol.levels)),
        ]),
    );
    m.insert(
        "rover".into(),
        pairs(&[
            ("vehicle", r.vehicle.id.clone()),
            ("gait", format!("{:?}", c.gait).to_lowercase()),
            ("speed_m_s", c.speed.to_string()),
            ("stride_m", c.stride.to_string()),
            ("lift_m", c.lift.to_string()),
            ("body_height_m", c.body_height.to_string()),
        ]),
    );
    if let (Floor::Soil(contact), Some(id)) = (&c.floor, &r.soil_id) {
        m.insert("soil".into(), soil_metadata(id, &contact.soil));
    }
    m
}
