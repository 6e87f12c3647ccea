//! `testbed-sim run SCENARIO.toml`: one simulated testbed run, recorded to MCAP.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use super::{DbArgs, progress_bar};
use crate::identify::online::{Estimate, Estimator, EstimatorSpec, NAMES};
use crate::sim::observe::StepObserver;
use crate::sim::record::{McapRecorder, NullRecorder, Recorder, RecordingInfo};
use crate::sim::run::{RunSummary, StrokeSummary, metadata, run_built};

use crate::sim::scenario::{ResolvedScenario, Scenario};

/// The testbed URDF, compiled in (the recording attaches it).
pub const TESTBED_URDF: &str = include_str!("../../urdf/testbed.urdf");

/// Arguments of `run`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Scenario file (see scenarios/).
    scenario: PathBuf,
    /// Recording to write; default out/<scenario name>.mcap.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    overwrite: super::OverwriteArgs,
    /// Noise seed (default: the scenario's).
    #[arg(long)]
    seed: Option<u64>,
    /// Print only the summary.
    #[arg(long)]
    quiet: bool,
    /// Run without writing a recording.
    #[arg(long)]
    no_record: bool,
    /// Also write a rich Rerun recording (.rrd) of the run (see `testbed-sim view`).
    #[arg(long)]
    rrd: Option<PathBuf>,
    /// Refuse a run of more time steps than this (duration_s / dt_s; the default admits 33
    /// minutes at 1 ms).
    #[arg(long, value_name = "N", default_value_t = crate::sim::run::DEFAULT_MAX_STEPS)]
    max_steps: u64,
    #[command(flatten)]
    db: DbArgs,
}

pub(super) fn run(a: &RunArgs) -> anyhow::Result<String> {
    let file = a.scenario.display().to_string();
    let text =
        std::fs::read_to_string(&a.scenario).with_context(|| format!("cannot read scenario {file}"))?;
    let scenario = Scenario::parse(&file, &text)?;
    crate::identify::online::check_section(&file, &text)?;
    let (soils, vehicles) = (a.db.soils()?, a.db.vehicles()?);
    let resolved = scenario
        .resolve(&soils, &vehicles)
        .with_context(|| format!("scenario {file}"))?;
    // The `[estimator]` is checked with the rest of the scenario, before anything runs.
    let spec = EstimatorSpec::of(&resolved, &soils, &vehicles).with_context(|| format!("scenario {file}"))?;
    check_steps(&resolved.scenario, a.max_steps)?;
    // The testbed is built (and its stability at dt checked) before any file is created.
    let tb = crate::sim::run::build(&resolved, TESTBED_URDF)?;
    let mut estimator = spec.map(|s| Estimator::for_run(s, &resolved, &tb));
    let seed = a.seed.unwrap_or(resolved.scenario.seed);

    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}.mcap", resolved.scenario.name)));
    if a.rrd.is_some() && a.no_record {
        bail!("--rrd needs the MCAP recording: drop --no-record");
    }
    let mut recorder = recorder(a, &out, &resolved, &text, seed)?;

    let steps = (resolved.scenario.duration_s / resolved.scenario.dt_s).round() as u64;
    let bar = progress_bar(steps, a.quiet);
    bar.set_message(resolved.scenario.name.clone());
    // Ctrl-C finishes the recording instead of killing the process mid-chunk.
    let interrupted = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        // A handler may already be set (a second run in one process): then Ctrl-C keeps its
        // default meaning, which is acceptable outside the command line.
        let _ = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst));
    }
    let stop = || interrupted.load(std::sync::atomic::Ordering::SeqCst);
    let progress = |n| bar.inc(n);
    let observer: &mut dyn StepObserver = match &mut estimator {
        Some(e) => e,
        None => &mut (),
    };
    let result = run_built(&resolved, tb, seed, recorder.as_mut(), observer, &progress, &stop);
    bar.finish_and_clear();
    recorder.finish()?;
    let s = result?;
    let rrd_line = match &a.rrd {
        Some(rrd) => {
            let v = crate::viewer::mcap_to_rrd(&out, rrd)?;
            format!("  Rerun recording {} ({} messages)\n", rrd.display(), v.messages)
        }
        None => String::new(),
    };
    let recording = if a.no_record {
        "not recorded".to_string()
    } else {
        format!("recording {}", out.display())
    };
    Ok(format!(
        "{}: {recording}\n{}{rrd_line}",
        resolved.scenario.name,
        summary_text(&s, estimator.as_ref().and_then(Estimator::last))
    ))
}

/// An error if the scenario's `duration_s / dt_s` steps exceed `max_steps` (`--max-steps`).
fn check_steps(sc: &Scenario, max_steps: u64) -> anyhow::Result<()> {
    let steps = sc.duration_s / sc.dt_s;
    if steps.round() > max_steps as f64 {
        let d = sc.duration_s;
        let d = if d < 1e12 {
            format!("{d}")
        } else {
            format!("{d:.3e}")
        };
        let what = format!("duration_s / dt_s = {d} s / {} s", sc.dt_s);
        return Err(super::over_bound(
            &what,
            steps.round(),
            "steps",
            max_steps,
            "--max-steps",
        ));
    }
    Ok(())
}

/// The recorder of a run: nothing with `--no-record`, else a new MCAP file at `out` (an
/// existing one only with `--force`), with the scenario and URDF attached.
fn recorder(
    a: &RunArgs,
    out: &Path,
    resolved: &ResolvedScenario,
    text: &str,
    seed: u64,
) -> anyhow::Result<Box<dyn Recorder>> {
    if a.no_record {
        return Ok(Box::new(NullRecorder));
    }
    // The temporary name too: a killed run's recording waits there for `view` or `recover`.
    let partial = crate::output::partial_path(out);
    let rrd = a.rrd.as_deref().into_iter();
    let outputs = [out, partial.as_path()].into_iter().chain(rrd);
    crate::output::refuse_existing(outputs, a.overwrite.force)?;

    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let scenario_name = a
        .scenario
        .file_name()
        .map_or(a.scenario.display().to_string(), |n| {
            n.to_string_lossy().into_owned()
        });
    let info = RecordingInfo {
        scenario: (scenario_name, text.to_string()),
        // The URDF as simulated: its foot is the scenario's.
        urdf: (
            "testbed.urdf".into(),
            urdf_rs::write_to_string(&crate::sim::run::scenario_robot(resolved, TESTBED_URDF)?)?,
        ),

        metadata: metadata(resolved, seed),
    };
    Ok(Box::new(McapRecorder::create(out, &info)?))
}

/// The run's summary lines: time, slip, sinkage, force, travel, and the on-line estimator's
/// last estimate `estimate`.
fn summary_text(s: &RunSummary, estimate: Option<&Estimate>) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "  simulated {:.3} s in {} steps, real-time factor {:.1}×",
        s.simulated_s, s.steps, s.real_time_factor
    );
    let slip = s.stroke_slip.map_or("-".into(), |i| format!("{i:.3}"));
    let _ = writeln!(
        t,
        "  slip: mean {:.3} (soil state), stroke {slip} (1 − V/Vt from encoder and mocap)",
        s.mean_slip
    );
    let sink = s
        .stroke_sinkage_m
        .map_or("-".into(), |z| format!("{:.2} mm", z * 1e3));
    let _ = writeln!(
        t,
        "  sinkage: max {:.2} mm, end of stroke {sink} (mocap)",
        s.max_sinkage_m * 1e3
    );
    let _ = writeln!(
        t,
        "  peak horizontal soil force {:.3} N, carriage travel {:.2} mm",
        s.peak_horizontal_n,
        s.carriage_travel_m * 1e3
    );
    if s.strokes.len() > 1 {
        t.push_str(&strokes_table(&s.strokes));
    }
    if s.swing_contact_steps > 0 {
        let _ = writeln!(
            t,
            "  warning: the lifted foot touched the soil in {} steps of its swings ([gait] lift_mm \
             does not clear the trench)",
            s.swing_contact_steps
        );
    }
    if let Some(e) = estimate {
        let values: Vec<String> = NAMES
            .iter()
            .enumerate()
            .map(|(k, n)| {
                let mark = if e.identified[k] { "" } else { " (not identified)" };
                format!("{n} {:.4} ± {:.2}{mark}", e.values[k], e.sigmas[k])
            })
            .collect();
        let _ = writeln!(t, "  estimate (sensors only, 1σ): {}", values.join(", "));
        let i = &e.innovations;
        let _ = writeln!(
            t,
            "  innovations: chi2 {:.1} over {} updates (p = {:.3}): {}",
            i.chi2,
            i.count,
            i.p_value(),
            if e.innovations.rejected {
                "LACK OF FIT, the filter's model does not describe the data: nothing identified"
            } else {
                "consistent with the filter's model"
            }
        );
        let _ = writeln!(
            t,
            "  live verdict: {} (available {:.3} N, 95 %: {:.3} to {:.3} N; required {:.3} N)",
            e.verdict, e.available, e.available_low, e.available_high, e.required
        );
    }
    t
}

/// One line per push of a gait: the slip and sinkage measured, the peak force, the travel.
fn strokes_table(strokes: &[StrokeSummary]) -> String {
    let mut t = String::from(
        "  stroke  slip (sensors)  slip (soil)  sinkage end [mm]  max [mm]  peak Fx [N]  travel [mm]\n",
    );
    let or_dash = |v: Option<f64>, scale: f64, digits: usize| {
        v.map_or("-".into(), |x| format!("{:.*}", digits, x * scale))
    };
    for s in strokes {
        let _ = writeln!(
            t,
            "  {:>6}  {:>14}  {:>11.3}  {:>16}  {:>8.2}  {:>11.3}  {:>11.2}",
            s.cycle + 1,
            or_dash(s.slip, 1.0, 3),
            s.mean_slip,
            or_dash(s.sinkage_m, 1e3, 2),
            s.max_sinkage_m * 1e3,
            s.peak_horizontal_n,
            s.carriage_travel_m * 1e3
        );
    }
    t
}
