//! Running a campaign: one run measured as the testbed's operator would (the first stroke's
//! window of the sensors, LPTPT at the state measured there), and a shard's runs over the
//! cores — one testbed model built per point and shared by its seeds, each run its own state.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, bail};
use rayon::prelude::*;

use super::shard::Shard;
use super::spec::{Campaign, Keep, RunId};
use super::table::{Cell, Header, Manifest, OUTPUTS, Row, output, read_manifest};
use crate::readings::{Capture, CaptureRecorder, Window, leg_state, window_mean};
use crate::sim::observe::Observers;
use crate::sim::record::{McapRecorder, Recorder, RecordingInfo};
use crate::sim::run::{RunSummary, build, metadata, run_built, scenario_robot};
use crate::sim::scenario::ResolvedScenario;
use crate::sim::testbed::{Testbed, TestbedModel};
use crate::terramech::{bekker, evaluate_leg, lyasko};

/// The manifest's name in a shard's directory.
pub const MANIFEST: &str = "manifest.jsonl";

/// The directory of `shard` under a campaign's `out`: `out` itself for a whole campaign,
/// `out/shard-K-of-N` for a slice.
pub fn shard_dir(out: &Path, shard: Shard) -> PathBuf {
    if shard == Shard::ALL {
        out.to_path_buf()
    } else {
        out.join(format!("shard-{}-of-{}", shard.index, shard.count))
    }
}

/// The manifest header of `c`'s `shard`.
pub fn header(c: &Campaign, shard: Shard) -> Header {
    Header {
        campaign: c.name.clone(),
        digest: c.digest.clone(),
        shard: [shard.index, shard.count],
        runs: c.runs(),
        axes: c.axes.iter().map(|a| (a.key.clone(), a.numeric())).collect(),
    }
}

/// What a shard's run did.
#[derive(Debug)]
pub struct ShardOutcome {
    /// The header of its files.
    pub header: Header,
    /// Every row of the shard, sorted by run.
    pub rows: Vec<Row>,
    /// Runs done now.
    pub ran: usize,
    /// Runs found done in the manifest and not redone.
    pub resumed: usize,
}

/// Runs the runs of `shard` not yet in its manifest under `dir` (`fresh`: start the
/// manifest anew), `progress` called after each; returns the shard's rows.
pub fn run_shard(
    c: &Campaign,
    shard: Shard,
    dir: &Path,
    urdf: &str,
    fresh: bool,
    observers: &dyn Observers,
    progress: &(dyn Fn() + Sync),
) -> anyhow::Result<ShardOutcome> {
    let header = header(c, shard);
    let (manifest, done) = Manifest::open(&dir.join(MANIFEST), &header, fresh)?;
    let done: HashSet<u64> = done.iter().map(|r| r.run).collect();
    let mut pending: BTreeMap<usize, Vec<RunId>> = BTreeMap::new();
    for id in (0..c.runs()).filter(|&r| shard.holds(r) && !done.contains(&(r as u64))) {
        let id = c.run_id(id);
        pending.entry(id.point).or_default().push(id);
    }
    let ran: usize = pending.values().map(Vec::len).sum();
    pending
        .par_iter()
        .try_for_each(|(&p, ids)| -> anyhow::Result<()> {
            // One model per point, shared by its seeds; a point whose testbed cannot be built
            // (unstable at its dt) stops each of its runs with the reason.
            let built = build(&c.points[p], urdf).map(|tb| Built {
                model: tb.model().clone(),
                foot_mass: tb.foot_mass(),
            });
            ids.par_iter().try_for_each(|id| {
                manifest.append(&run_row(c, *id, built.as_ref(), dir, urdf, observers)?)?;
                progress();
                Ok(())
            })
        })?;
    drop(manifest);
    let (_, mut rows) = read_manifest(&dir.join(MANIFEST), Some(shard))?;
    rows.sort_by_key(|r| r.run);
    check_complete(&header, shard, &rows, &dir.join(MANIFEST))?;
    Ok(ShardOutcome {
        header,
        rows,
        ran,
        resumed: done.len(),
    })
}

/// Checks that `rows` are exactly `shard`'s runs, each once.
pub fn check_complete(header: &Header, shard: Shard, rows: &[Row], file: &Path) -> anyhow::Result<()> {
    let expected: Vec<u64> = (0..header.runs)
        .filter(|&r| shard.holds(r))
        .map(|r| r as u64)
        .collect();
    let found: Vec<u64> = rows.iter().map(|r| r.run).collect();
    if found != expected {
        let have: HashSet<&u64> = found.iter().collect();
        let missing = expected.iter().filter(|r| !have.contains(r)).count();
        bail!(
            "{}: holds {} rows for the {} runs of shard {}/{} ({missing} missing, or some twice): run the shard again to finish it",
            file.display(),
            found.len(),
            expected.len(),
            shard.index,
            shard.count
        );
    }
    Ok(())
}

/// A point's testbed model and its foot's mass [kg].
struct Built {
    model: Arc<TestbedModel>,
    foot_mass: f64,
}

/// Run `id`'s row: its inputs, then what it measured, or why it stopped. A run that fails is
/// a row (`stopped`); failing to create a kept recording stops the shard instead, so that the
/// run is redone when the disk is fixed.
fn run_row(
    c: &Campaign,
    id: RunId,
    built: Result<&Built, &anyhow::Error>,
    dir: &Path,
    urdf: &str,
    observers: &dyn Observers,
) -> anyhow::Result<Row> {
    let r = &c.points[id.point];
    let (idx, draw) = c.coordinates(id.point);
    let mut row = Row {
        run: id.run as u64,
        point: id.point as u64,
        seed: c.seeds[id.seed],
        axes: c
            .axes
            .iter()
            .zip(&idx)
            .map(|(a, &i)| Cell::of(&a.values[i]))
            .collect(),
        soil: c.draws.as_ref().map_or(r.soil_id.clone(), |d| d.class.clone()),
        soil_draw: draw.map(|d| d as u64),
        mode: r.mode.name().into(),
        status: "completed".into(),
        reason: String::new(),
        outputs: vec![None; OUTPUTS.len()],
    };
    set_soil(&mut row, r);
    row.outputs[output("slip_set")] = r.slip;
    let mut mcap = match (c.keep, built) {
        (Keep::Recordings, Ok(_)) => Some(recording(c, id, r, dir, urdf)?),
        _ => None,
    };
    let measured = built
        .map_err(|e| anyhow::anyhow!("{e:#}"))
        .and_then(|tb| simulate(c, id, tb, mcap.as_mut(), observers));
    match measured {
        Ok((summary, capture)) => {
            set_summary(&mut row, &summary);
            let foot_weight = r.foot_weight(built.map_or(0.0, |b| b.foot_mass));
            if let Err(e) = set_window(&mut row, r, &capture, foot_weight) {
                row.reason = format!("{e:#}");
            }
        }
        // The disk, not the run: stop the shard, so that the run is redone on resume.
        Err(e) if e.chain().any(|c| c.is::<RecordingFailed>()) => return Err(e),
        Err(e) => {
            row.status = "stopped".into();
            row.reason = format!("{e:#}");
        }
    }
    Ok(row)
}

/// Writing a kept recording failed (a full disk, say): an error of the machine, not of the run.
#[derive(Debug)]
struct RecordingFailed(anyhow::Error);

impl std::fmt::Display for RecordingFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "writing the run's recording: {:#}", self.0)
    }
}

impl std::error::Error for RecordingFailed {}

/// One run from a fresh state on `tb`'s model, recorded into memory (and into `mcap`): its
/// summary and its sensors' readings.
fn simulate(
    c: &Campaign,
    id: RunId,
    tb: &Built,
    mcap: Option<&mut McapRecorder>,
    observers: &dyn Observers,
) -> anyhow::Result<(RunSummary, Capture)> {
    let r = &c.points[id.point];
    let tb = Testbed::new(tb.model.clone());
    let mut observer = observers.make(r, &tb)?;
    let mut capture = CaptureRecorder::default();
    let mut tee = Tee {
        capture: &mut capture,
        mcap,
    };
    let summary = run_built(
        r,
        tb,
        c.seeds[id.seed],
        &mut tee,
        observer.as_mut(),
        &|_| {},
        &|| false,
    )?;
    Ok((summary, capture.capture))
}

/// The MCAP recorder of a kept run: `dir/runs/run-NNNNNN.mcap`, its point's scenario attached.
fn recording(
    c: &Campaign,
    id: RunId,
    r: &ResolvedScenario,
    dir: &Path,
    urdf: &str,
) -> anyhow::Result<McapRecorder> {
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs).with_context(|| format!("creating {}", runs.display()))?;
    let info = RecordingInfo {
        scenario: (
            format!("{}-point-{}.toml", c.name, id.point),
            c.texts[id.point].clone(),
        ),
        urdf: (
            "testbed.urdf".into(),
            urdf_rs::write_to_string(&scenario_robot(r, urdf)?)?,
        ),
        metadata: metadata(r, c.seeds[id.seed]),
    };
    McapRecorder::create(&runs.join(format!("run-{:06}.mcap", id.run)), &info)
}

/// Records into memory and, for a kept run, to its MCAP.
struct Tee<'a> {
    capture: &'a mut CaptureRecorder,
    mcap: Option<&'a mut McapRecorder>,
}

impl Recorder for Tee<'_> {
    fn record(&mut self, topic: &'static str, t: f64, payload: &[u8]) -> anyhow::Result<()> {
        self.capture.record(topic, t, payload)?;
        match self.mcap.as_mut() {
            Some(m) => m.record(topic, t, payload).map_err(|e| RecordingFailed(e).into()),
            None => Ok(()),
        }
    }
    fn finish(&mut self) -> anyhow::Result<()> {
        self.capture.finish()?;
        match self.mcap.as_mut() {
            Some(m) => m.finish().map_err(|e| RecordingFailed(e).into()),
            None => Ok(()),
        }
    }
}

/// The run's soil parameters (the record's, or the Monte-Carlo draw's).
fn set_soil(row: &mut Row, r: &ResolvedScenario) {
    let s = &r.contact.soil;
    let values = [
        ("soil_cohesion_pa", s.cohesion),
        ("soil_friction_angle_deg", s.friction_angle.to_degrees()),
        ("soil_bulk_density_kg_m3", s.bulk_density),
        ("soil_kc", s.k_c),
        ("soil_kphi", s.k_phi),
        ("soil_n", s.n),
        ("soil_shear_modulus_k_m", s.shear_modulus_ref),
        ("soil_k_ref_plate_area_m2", s.shear_ref_area),
        ("soil_tool_friction_deg", s.soil_tool_friction.to_degrees()),
        ("soil_adhesion_pa", s.adhesion),
    ];
    for (name, v) in values {
        row.outputs[output(name)] = Some(v);
    }
}

/// The whole run's values (ground truth and travel).
fn set_summary(row: &mut Row, s: &RunSummary) {
    for (name, v) in [
        ("slip_soil", s.mean_slip),
        ("max_sinkage_m", s.max_sinkage_m),
        ("peak_horizontal_n", s.peak_horizontal_n),
        ("carriage_travel_m", s.carriage_travel_m),
    ] {
        row.outputs[output(name)] = v.is_finite().then_some(v);
    }
}

/// The stroke window's measurements, then LPTPT at the state they describe (at the measured
/// slip clamped to [0, 1], `lptpt_slip`: a carriage sliding back has a slip above 1).
fn set_window(row: &mut Row, r: &ResolvedScenario, c: &Capture, foot_weight: f64) -> anyhow::Result<()> {
    let w = Window::stroke(c, r, foot_weight).context("no stroke window")?;
    // The load cell reads the brake's or drive's force on the carriage; the leg's pull on the
    // carriage is its opposite.
    let (tow, _) = window_mean(&c.tow, |p| p.0, |p| p.1, w.t0, w.t1);
    let put = |row: &mut Row, name: &str, v: f64| row.outputs[output(name)] = v.is_finite().then_some(v);
    for (name, v) in [
        ("slip", w.slip),
        ("sinkage_m", w.sinkage),
        ("normal_n", w.normal),
        ("force_x_n", w.fx),
        ("load_cell_pull_n", 0.0 - tow),
    ] {
        put(row, name, v);
    }
    let model = &r.contact;
    let state = leg_state(&w, r, w.slip);
    put(row, "lptpt_slip", state.slip);
    let e = evaluate_leg(&model.soil, &model.leg, &state, &model.options)
        .context("LPTPT at the window's state")?;
    let (foot, soil) = (&model.leg.foot, &model.soil);
    let z0 = bekker::static_sinkage(
        state.load,
        foot.area(),
        foot.bekker_b(),
        soil.k_c,
        soil.k_phi,
        soil.n,
    );
    let f = &e.forces;
    for (name, v) in [
        ("lptpt_force_n", f.total()),
        ("lptpt_shear_ho_n", f.shear_ho),
        ("lptpt_draught_fd_n", f.draught_fd),
        ("lptpt_active_fa_n", f.active_fa),
        ("lptpt_friction_ff_n", f.friction_ff),
        ("lptpt_sinkage_m", lyasko::slip_sinkage(z0, state.slip)),
    ] {
        put(row, name, v);
    }
    Ok(())
}
