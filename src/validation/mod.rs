//! Validation: the simulated testbed against the analytic model, as a CI gate.
//!
//! A [`Suite`] lists soils, feet and slips. Each (soil, foot, slip) is one driven stroke of the
//! testbed, run through the ordinary scenario path and read from its recorded sensor messages
//! ([`capture`]): the F/T sensor (rotated into the bin frame with the sensor link's /tf pose)
//! gives the horizontal force and the normal load, the encoder and motion capture give the
//! slip 1 − V/Vt, and motion capture gives the sinkage, all averaged while the hip is in the
//! suite's window. Each point is compared with
//! - the LPTPT force Ho + Fd + Fa + Ff at the measured slip, sinkage and load (paper Fig. 5);
//! - the slip sinkage z₀ (1 + i)/(1 − 0.5 i) at the measured load and slip (Bekker z₀, Lyasko).
//!
//! Free and braked runs with the leg lifted are compared with the carriage's closed-form
//! dynamics. Every curve has an RMS and a worst relative error, checked against the suite's
//! tolerances.

//!
//! - [`results`]: what a suite's run reports (points, curves, checks, the self-test);
//! - this file: the suite's runs as jobs over the cores, and the result they make;
//! - [`measure`]: one run measured from its readings; [`curves`]: the points into curves
//!   against the model; [`equilibrium`]: driven strokes at their equilibrium slip;
//! - [`suite`]: the suite file; [`baseline`]: the blessed numbers; [`mutation`]: G4's named
//!   self-tests; [`report`]: the report's text and charts.

pub mod baseline;
mod curves;
pub mod equilibrium;
mod measure;
pub mod mutation;
pub mod report;
pub mod results;
mod scenario_files;
pub mod sole_law;
pub mod suite;

use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;

use curves::{curves_of, static_curve, trench_curves};
pub use equilibrium::EquilibriumCheck;
pub use measure::StaticPoint;
use measure::{measure_dynamics, measure_static, measure_stroke, measure_trench};
pub use mutation::SimMutation;
pub use results::*;
pub use suite::{DynamicsRun, EquilibriumRun, Suite, SuiteFoot, Tolerances, TrenchRun};

use crate::data::{SoilDb, VehicleDb};
use crate::readings::{Masses, masses};
use crate::sim::scenario::{ResolvedScenario, Scenario};
use crate::sim::soil_contact::LawEdits;
use crate::terramech::Soil;

/// What one run of the suite measures.
enum JobKind<'a> {
    Stroke { soil: String, foot: usize, slip: f64 },
    Static { soil: String, foot: usize },
    Dynamics { run: &'a DynamicsRun, braked: bool },
    Equilibrium { run: &'a EquilibriumRun, foot: usize },
    Trench { run: &'a TrenchRun, foot: usize },
}

/// One run of the suite: what it measures, its generated scenario file and that scenario
/// resolved (with the perturbation applied to the simulated soil).
struct Job<'a> {
    kind: JobKind<'a>,
    file: String,
    text: String,
    resolved: ResolvedScenario,
}

/// What a run measured: a stroke with its soil and foot names, or a dynamics check.
enum Outcome {
    Stroke(String, String, StrokePoint),
    Static(String, String, StaticPoint),
    Dynamics(DynamicsCheck),
    Equilibrium(EquilibriumCheck),
    Trench(TrenchPoint),
}

/// What the suite runs: per soil and foot a static press and a stroke per slip, then the
/// free, braked and equilibrium runs.
fn job_kinds<'a>(suite: &'a Suite, soils: &SoilDb) -> anyhow::Result<Vec<JobKind<'a>>> {
    let mut kinds = Vec::new();
    for soil in &suite.soils {
        soils.get(soil).with_context(|| "in the suite's soils")?;
        for foot in 0..suite.feet.len() {
            kinds.push(JobKind::Static {
                soil: soil.clone(),
                foot,
            });
            for &slip in &suite.slips {
                let soil = soil.clone();
                kinds.push(JobKind::Stroke { soil, foot, slip });
            }
        }
    }
    kinds.extend(
        suite
            .free
            .iter()
            .map(|run| JobKind::Dynamics { run, braked: false }),
    );
    kinds.extend(
        suite
            .braked
            .iter()
            .map(|run| JobKind::Dynamics { run, braked: true }),
    );
    for run in &suite.equilibrium {
        let foot = run_foot(suite, soils, ("equilibrium", &run.name), &run.soil, &run.foot)?;
        kinds.push(JobKind::Equilibrium { run, foot });
    }
    for run in &suite.trench {
        let foot = run_foot(suite, soils, ("trench", &run.name), &run.soil, &run.foot)?;
        kinds.push(JobKind::Trench { run, foot });
    }
    Ok(kinds)
}

/// A named run's foot, as its index in the suite's feet, its soil checked to be in the
/// database: errors name the run's kind and name, and the soil or foot not found.
fn run_foot(
    suite: &Suite,
    soils: &SoilDb,
    (kind, name): (&str, &str),
    soil: &str,
    foot: &str,
) -> anyhow::Result<usize> {
    soils.get(soil).with_context(|| format!("in {kind} '{name}'"))?;
    let index = suite.feet.iter().position(|f| f.name == foot);
    index.with_context(|| format!("{kind} '{name}': no foot '{foot}'"))
}

/// Every run of the suite, each scenario generated and resolved before anything runs: bad
/// input fails fast, naming the file.
fn jobs<'a>(
    suite: &'a Suite,
    soils: &SoilDb,
    vehicles: &VehicleDb,
    change: SelfTest,
) -> anyhow::Result<Vec<Job<'a>>> {
    let kinds = job_kinds(suite, soils)?;
    kinds
        .into_iter()
        .map(|kind| {
            let (file, text) = match &kind {
                JobKind::Stroke { soil, foot, slip } => {
                    let f = &suite.feet[*foot];
                    let file = format!("{soil}_{}_slip{:.2}.toml", f.name, slip);
                    let text = suite.stroke_scenario(soil, f, *slip);
                    (file.clone(), text.with_context(|| format!("generating {file}"))?)
                }
                JobKind::Static { soil, foot } => {
                    let f = &suite.feet[*foot];
                    let file = format!("{soil}_{}_static.toml", f.name);
                    let text = suite.static_scenario(soil, f);
                    (file.clone(), text.with_context(|| format!("generating {file}"))?)
                }
                JobKind::Dynamics { run, braked } => {
                    let file = format!("{}.toml", run.name);
                    let text = suite.dynamics_scenario(run, *braked, &suite.soils[0], &suite.feet[0]);
                    (file.clone(), text.with_context(|| format!("generating {file}"))?)
                }
                JobKind::Equilibrium { run, foot } => {
                    let file = format!("{}.toml", run.name);
                    let text = suite.equilibrium_scenario(run, &suite.feet[*foot]);
                    (file.clone(), text.with_context(|| format!("generating {file}"))?)
                }
                JobKind::Trench { run, foot } => {
                    let file = format!("{}.toml", run.name);
                    let text = suite.trench_scenario(run, &suite.feet[*foot]);
                    (file.clone(), text.with_context(|| format!("generating {file}"))?)
                }
            };
            let mut resolved = Scenario::parse(&file, &text)?
                .resolve(soils, vehicles)
                .with_context(|| format!("generated scenario {file}"))?;
            let steps = (resolved.scenario.duration_s / resolved.scenario.dt_s).round();
            if steps > crate::sim::run::DEFAULT_MAX_STEPS as f64 {
                anyhow::bail!(
                    "generated scenario {file}: {} steps exceed the bound of {} (the suite's stroke.settle_s, hip angles and rate, or the run's duration_s, are too long)",
                    crate::query::count(steps),
                    crate::sim::run::DEFAULT_MAX_STEPS
                );
            }
            resolved.contact.edits = change.mutation.map_or(LawEdits::NONE, SimMutation::edits);
            if let Some(p) = change.perturbation {
                p.apply(&mut resolved.contact.soil);
                let soil = &resolved.contact.soil;
                soil.validate()
                    .with_context(|| format!("the perturbed soil of {file}"))?;
            }
            Ok(Job {
                kind,
                file,
                text,
                resolved,
            })
        })
        .collect()
}

/// Runs the whole suite; `done()` is called after each run (from any thread).
pub fn run_suite(
    suite: &Suite,
    soils: &SoilDb,
    vehicles: &VehicleDb,
    urdf: &str,
    change: SelfTest,
    done: &(dyn Fn() + Sync),
) -> anyhow::Result<SuiteResult> {
    suite.validate()?;
    let m = masses(urdf)?;
    let jobs = jobs(suite, soils, vehicles, change)?;
    let start = Instant::now();
    let outcomes: Vec<Outcome> = jobs
        .par_iter()
        .map(|job| {
            let out = measure_job(suite, job, urdf, m, soils);
            done();
            out.with_context(|| format!("running {}", job.file))
        })
        .collect::<anyhow::Result<_>>()?;
    let (mut strokes, mut statics, mut dynamics) = (Vec::new(), Vec::new(), Vec::new());
    let (mut equilibria, mut trenches) = (Vec::new(), Vec::new());
    for o in outcomes {
        match o {
            Outcome::Stroke(soil, foot, p) => strokes.push((soil, foot, p)),
            Outcome::Static(soil, foot, p) => statics.push((soil, foot, p)),
            Outcome::Dynamics(d) => dynamics.push(d),
            Outcome::Equilibrium(e) => equilibria.push(e),
            Outcome::Trench(t) => trenches.push(t),
        }
    }
    let mut curves = Vec::new();
    for soil in &suite.soils {
        for (k, foot) in suite.feet.iter().enumerate() {
            let pts: Vec<&StrokePoint> = strokes
                .iter()
                .filter(|(s, f, _)| s == soil && *f == foot.name)
                .map(|(_, _, p)| p)
                .collect();
            let first = jobs.iter().find(
                |j| matches!(&j.kind, JobKind::Stroke { soil: s, foot, .. } if s == soil && *foot == k),
            );
            let job = first.context("a curve without strokes")?;
            curves.extend(curves_of(suite, soils, soil, &foot.name, &job.resolved, m, &pts)?);
            let press = statics.iter().filter(|(s, f, _)| s == soil && *f == foot.name);
            curves.push(static_curve(suite, soil, &foot.name, press.map(|(_, _, p)| p)));
        }
    }
    curves.extend(trenches.iter().flat_map(|t| trench_curves(suite, t)));
    let mut result = SuiteResult {
        suite: suite.name.clone(),
        self_test: change,
        tolerances: Some(suite.tolerances.clone()),
        strokes,
        curves,
        dynamics,
        equilibria,
        trenches,
        scenarios: jobs.into_iter().map(|j| (j.file, j.text)).collect(),
        wall_s: start.elapsed().as_secs_f64(),
        pass: false,
    };
    // Every gate's verdict, as `failures` names them.
    result.pass = result.failures().is_empty();
    Ok(result)
}

/// Runs one job of the suite and measures it.
fn measure_job(suite: &Suite, job: &Job, urdf: &str, m: Masses, soils: &SoilDb) -> anyhow::Result<Outcome> {
    let r = &job.resolved;
    Ok(match &job.kind {
        JobKind::Stroke { soil, foot, slip } => {
            let p = measure_stroke(suite, r, urdf, m, *slip, soils)?;
            Outcome::Stroke(soil.clone(), suite.feet[*foot].name.clone(), p)
        }
        JobKind::Static { soil, foot } => {
            let p = measure_static(suite, r, urdf, m, soils)?;
            Outcome::Static(soil.clone(), suite.feet[*foot].name.clone(), p)
        }
        JobKind::Dynamics { run, braked } => {
            Outcome::Dynamics(measure_dynamics(suite, run, *braked, r, urdf, m)?)
        }
        JobKind::Equilibrium { run, .. } => {
            Outcome::Equilibrium(equilibrium::measure(suite, run, r, urdf, m, soils)?)
        }
        JobKind::Trench { run, .. } => Outcome::Trench(measure_trench(suite, run, r, urdf, m, soils)?),
    })
}

/// One driven stroke of the single-leg testbed under `suite`'s protocol (issue 27: the
/// testbed's force beside the walking rover's): `vehicle`'s foot and shank on `soil` under
/// gravity `gravity` [m/s²], its leg loaded to `load_n` [N], the carriage driven at slip
/// `slip`, measured as the suite measures its strokes (the soil unperturbed, its laws as given).
#[allow(clippy::too_many_arguments)]
pub fn testbed_stroke(
    suite: &Suite,
    soils: &SoilDb,
    vehicles: &VehicleDb,
    urdf: &str,
    (soil, vehicle): (&str, &str),
    gravity: f64,
    load_n: f64,
    slip: f64,
) -> anyhow::Result<StrokePoint> {
    let foot = SuiteFoot {
        name: vehicle.to_string(),
        load_n,
        foot: crate::sim::scenario::FootSection {
            vehicle: Some(vehicle.to_string()),
            shape: None,
            length_mm: None,
            width_mm: None,
            radius_mm: None,
            leg_width_mm: None,
            stepping_angle_deg: None,
        },
    };
    let mut table: toml::Table = toml::from_str(&suite.stroke_scenario(soil, &foot, slip)?)?;
    if let Some(t) = table.get_mut("soil").and_then(toml::Value::as_table_mut) {
        t.insert("gravity".into(), gravity.into());
    }
    let file = format!("testbed stroke of {vehicle} on {soil} at slip {slip}");
    let r = Scenario::parse(&file, &toml::to_string(&table)?)?
        .resolve(soils, vehicles)
        .with_context(|| file.clone())?;
    measure_stroke(suite, &r, urdf, masses(urdf)?, slip, soils).with_context(|| file)
}

/// The model's soil: the record's, whatever perturbation or mutation the simulated one has.
fn model_soil<'a>(soils: &'a SoilDb, r: &ResolvedScenario) -> anyhow::Result<&'a Soil> {
    Ok(&soils.get(&r.soil_id)?.soil)
}
