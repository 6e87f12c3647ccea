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

pub mod baseline;
pub mod capture;
pub mod equilibrium;
pub mod report;
pub mod suite;

use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;
use serde::Serialize;

pub use equilibrium::EquilibriumCheck;
pub use suite::{DynamicsRun, EquilibriumRun, Suite, SuiteFoot, Tolerances};

use crate::data::{SoilDb, VehicleDb};
use crate::sim::run::run;
use crate::sim::scenario::{ResolvedScenario, Scenario};
pub use crate::sim::soil_contact::SimMutation;
use crate::sim::testbed::{CarriageMode, ServoFeedback};
use crate::terramech::{LegState, Soil, bekker, evaluate_leg, lyasko};
use capture::{CaptureRecorder, Masses, Window, acceleration, masses, slope, window_mean};

/// A soil parameter that [`Perturbation`] can scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SoilField {
    /// Cohesion c.
    Cohesion,
    /// Friction angle φ.
    FrictionAngle,
    /// Shear deformation modulus K.
    ShearModulus,
    /// Bekker k_c.
    KC,
    /// Bekker k_φ.
    KPhi,
}

impl SoilField {
    /// The names `--perturb` accepts.
    pub const NAMES: [&str; 5] = ["cohesion", "friction_angle", "shear_modulus", "k_c", "k_phi"];

    /// Parses one of [`SoilField::NAMES`].
    pub fn parse(s: &str) -> Option<SoilField> {
        Some(match s {
            "cohesion" => SoilField::Cohesion,
            "friction_angle" => SoilField::FrictionAngle,
            "shear_modulus" => SoilField::ShearModulus,
            "k_c" => SoilField::KC,
            "k_phi" => SoilField::KPhi,
            _ => return None,
        })
    }
}

/// Scales one parameter of the *simulated* soil only, leaving the model's: a self-test showing
/// that the gate notices a soil that differs from its record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Perturbation {
    /// Which parameter.
    pub field: SoilField,
    /// Factor applied to it, > 0.
    pub factor: f64,
}

impl Perturbation {
    fn apply(&self, soil: &mut Soil) {
        let p = match self.field {
            SoilField::Cohesion => &mut soil.cohesion,
            SoilField::FrictionAngle => &mut soil.friction_angle,
            SoilField::ShearModulus => &mut soil.shear_modulus_ref,
            SoilField::KC => &mut soil.k_c,
            SoilField::KPhi => &mut soil.k_phi,
        };
        *p *= self.factor;
    }
}

/// A deliberate change of the simulation only, for the gates' self-tests: a perturbed soil
/// parameter, and/or a mutated law (G4).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SelfTest {
    /// A soil parameter of the simulated soil scaled.
    pub perturbation: Option<Perturbation>,
    /// A law of the simulated soil changed.
    pub mutation: Option<SimMutation>,
}

/// What a curve compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CurveKind {
    /// Horizontal force against slip: F/T sensor against Ho + Fd + Fa + Ff.
    ForceSlip,
    /// Sinkage against slip: motion capture against z₀ (1 + i)/(1 − 0.5 i).
    SlipSinkage,
    /// Sinkage at the end of the settle (slip 0): motion capture against Bekker's z₀ at the
    /// F/T sensor's load.
    StaticSinkage,
}

impl CurveKind {
    /// Short name used in file names and messages.
    pub fn name(self) -> &'static str {
        match self {
            CurveKind::ForceSlip => "force-slip",
            CurveKind::SlipSinkage => "slip-sinkage",
            CurveKind::StaticSinkage => "static-sinkage",
        }
    }
}

/// One driven stroke, measured and predicted.
#[derive(Debug, Clone, Serialize)]
pub struct StrokePoint {
    /// Carriage slip set-point.
    pub slip_set: f64,
    /// Slip measured from the encoder and motion capture, 1 − V/Vt.
    pub slip: f64,
    /// Carriage speed V [m/s] and the foot's stroke speed Vt [m/s], measured.
    pub carriage_speed_m_s: f64,
    /// Stroke speed Vt [m/s].
    pub stroke_speed_m_s: f64,
    /// Normal load from the F/T sensor plus the foot's weight [N].
    pub normal_n: f64,
    /// Horizontal force from the F/T sensor [N] (on the foot, opposing its slip: positive).
    pub force_n: f64,
    /// LPTPT force at the measured slip, sinkage and load [N].
    pub predicted_force_n: f64,
    /// The prediction's components Ho, Fd, Fa, Ff [N].
    pub predicted_components_n: [f64; 4],
    /// Sinkage from motion capture [m].
    pub sinkage_m: f64,
    /// z₀ (1 + i)/(1 − 0.5 i) at the measured load and slip [m].
    pub predicted_sinkage_m: f64,
    /// Bekker static sinkage z₀ at the measured load [m].
    pub static_sinkage_m: f64,
    /// Samples averaged (F/T, motion capture).
    pub samples: [usize; 2],
    /// Wall-clock time of the run [s].
    pub wall_s: f64,
}

/// One compared point of a curve.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct CurvePoint {
    /// Measured slip.
    pub slip: f64,
    /// Measured value (N or m).
    pub measured: f64,
    /// Predicted value (N or m).
    pub predicted: f64,
    /// (measured − predicted) / predicted.
    pub error: f64,
    /// Inside G3's domain: the curve's verdict counts it.
    pub gated: bool,
}

/// A curve of one soil and foot, with its verdict.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    /// What is compared.
    pub kind: CurveKind,
    /// Soil id.
    pub soil: String,
    /// Foot name.
    pub foot: String,
    /// The compared points, by slip.
    pub points: Vec<CurvePoint>,
    /// The analytic curve at the foot's nominal load over slip (for the plot): (slip, value).
    pub model_line: Vec<(f64, f64)>,
    /// RMS relative error.
    pub rms_error: f64,
    /// Largest |relative error|.
    pub worst_error: f64,
    /// The tolerances applied (RMS, worst).
    pub tolerance: [f64; 2],
    /// Whether both are within tolerance.
    pub pass: bool,
}

impl CurvePoint {
    /// A point, its relative error computed.
    fn new(slip: f64, measured: f64, predicted: f64, gated: bool) -> CurvePoint {
        CurvePoint {
            slip,
            measured,
            predicted,
            error: measured / predicted - 1.0,
            gated,
        }
    }
}

impl Curve {
    /// A curve of `points`, judged on its gated ones against `tolerance` (RMS, worst).
    fn judged(
        kind: CurveKind,
        soil: &str,
        foot: &str,
        points: Vec<CurvePoint>,
        model_line: Line,
        tolerance: [f64; 2],
    ) -> Curve {
        let (rms, worst) = errors(&points);
        Curve {
            kind,
            soil: soil.to_string(),
            foot: foot.to_string(),
            points,
            model_line,
            rms_error: rms,
            worst_error: worst,
            tolerance,
            pass: rms <= tolerance[0] && worst <= tolerance[1],
        }
    }

    /// `soil / foot / kind`, the curve's name in messages.
    pub fn label(&self) -> String {
        format!("{} / {} / {}", self.soil, self.foot, self.kind.name())
    }
}

/// What a free or braked run checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DynamicsKind {
    /// A free carriage accelerating downhill.
    Free,
    /// A free carriage that bearing friction holds.
    FreeHold,
    /// A braked carriage that the brake holds.
    BrakedHold,
    /// A braked carriage slipping downhill.
    BrakedSlip,
}

impl DynamicsKind {
    /// As in the report: `free`, `free-hold`, `braked-hold` or `braked-slip`.
    pub fn name(self) -> &'static str {
        match self {
            DynamicsKind::Free => "free",
            DynamicsKind::FreeHold => "free-hold",
            DynamicsKind::BrakedHold => "braked-hold",
            DynamicsKind::BrakedSlip => "braked-slip",
        }
    }

    /// A held carriage, whose check is its travel rather than its acceleration.
    pub fn is_hold(self) -> bool {
        matches!(self, DynamicsKind::FreeHold | DynamicsKind::BrakedHold)
    }
}

/// A free or braked run against closed-form dynamics.
#[derive(Debug, Clone, Serialize)]
pub struct DynamicsCheck {
    /// Run name.
    pub name: String,
    /// What it checks.
    pub kind: DynamicsKind,
    /// What is compared, with its unit.
    pub quantity: String,
    /// Measured from the encoder.
    pub measured: f64,
    /// Closed form.
    pub expected: f64,
    /// Relative error (acceleration) or travel [mm] (hold).
    pub error: f64,
    /// Tolerance on `error`.
    pub tolerance: f64,
    /// Within tolerance.
    pub pass: bool,
    /// The closed form used.
    pub formula: String,
}

/// The suite's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct SuiteResult {
    /// Suite name.
    pub suite: String,
    /// The simulation's deliberate change, if any.
    pub self_test: SelfTest,
    /// Tolerances used.
    #[serde(skip)]
    pub tolerances: Option<Tolerances>,
    /// Every stroke: (soil, foot, point).
    pub strokes: Vec<(String, String, StrokePoint)>,
    /// Force/slip and slip/sinkage curves.
    pub curves: Vec<Curve>,
    /// Free and braked runs.
    pub dynamics: Vec<DynamicsCheck>,
    /// Strokes with a free or braked carriage against LPTPT's equilibrium slip.
    pub equilibria: Vec<EquilibriumCheck>,
    /// The generated scenario files: (file name, text).
    #[serde(skip)]
    pub scenarios: Vec<(String, String)>,
    /// Wall-clock time of the whole suite [s].
    pub wall_s: f64,
    /// Every curve and run within tolerance.
    pub pass: bool,
}

impl SuiteResult {
    /// The names of the curves and runs outside tolerance.
    pub fn failures(&self) -> Vec<String> {
        let mut f: Vec<String> = self
            .curves
            .iter()
            .filter(|c| !c.pass)
            .map(|c| c.label())
            .collect();
        f.extend(
            self.dynamics
                .iter()
                .filter(|d| !d.pass)
                .map(|d| format!("{} ({})", d.name, d.kind.name())),
        );
        let equilibria = self.equilibria.iter().filter(|e| !e.pass);
        f.extend(equilibria.map(|e| format!("{} (equilibrium)", e.name)));
        f
    }
}

/// What one run of the suite measures.
enum JobKind<'a> {
    Stroke { soil: String, foot: usize, slip: f64 },
    Static { soil: String, foot: usize },
    Dynamics { run: &'a DynamicsRun, braked: bool },
    Equilibrium { run: &'a EquilibriumRun, foot: usize },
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
        soils
            .get(&run.soil)
            .with_context(|| format!("in equilibrium '{}'", run.name))?;
        let foot = suite.feet.iter().position(|f| f.name == run.foot);
        let foot = foot.with_context(|| format!("equilibrium '{}': no foot '{}'", run.name, run.foot))?;
        kinds.push(JobKind::Equilibrium { run, foot });
    }
    Ok(kinds)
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
            };
            let mut resolved = Scenario::parse(&file, &text)?
                .resolve(soils, vehicles)
                .with_context(|| format!("generated scenario {file}"))?;
            let steps = (resolved.scenario.duration_s / resolved.scenario.dt_s).round();
            if steps > crate::sim::run::DEFAULT_MAX_STEPS as f64 {
                anyhow::bail!(
                    "generated scenario {file}: {} steps exceed the bound of {} (the suite's stroke.settle_s, hip angles and rate, or the run's duration_s, are too long)",
                    crate::cli::count(steps),
                    crate::sim::run::DEFAULT_MAX_STEPS
                );
            }
            resolved.contact.mutation = change.mutation;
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
            let r = &job.resolved;
            let out = match &job.kind {
                JobKind::Stroke { soil, foot, slip } => measure_stroke(suite, r, urdf, m, *slip, soils)
                    .map(|p| Outcome::Stroke(soil.clone(), suite.feet[*foot].name.clone(), p)),
                JobKind::Static { soil, foot } => measure_static(suite, r, urdf, m, soils)
                    .map(|p| Outcome::Static(soil.clone(), suite.feet[*foot].name.clone(), p)),
                JobKind::Dynamics { run, braked } => {
                    measure_dynamics(suite, run, *braked, r, urdf, m).map(Outcome::Dynamics)
                }
                JobKind::Equilibrium { run, .. } => {
                    equilibrium::measure(suite, run, r, urdf, m, soils).map(Outcome::Equilibrium)
                }
            };
            done();
            out.with_context(|| format!("running {}", job.file))
        })
        .collect::<anyhow::Result<_>>()?;
    let (mut strokes, mut statics, mut dynamics) = (Vec::new(), Vec::new(), Vec::new());
    let mut equilibria = Vec::new();
    for o in outcomes {
        match o {
            Outcome::Stroke(soil, foot, p) => strokes.push((soil, foot, p)),
            Outcome::Static(soil, foot, p) => statics.push((soil, foot, p)),
            Outcome::Dynamics(d) => dynamics.push(d),
            Outcome::Equilibrium(e) => equilibria.push(e),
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
    let pass =
        curves.iter().all(|c| c.pass) && dynamics.iter().all(|d| d.pass) && equilibria.iter().all(|e| e.pass);
    Ok(SuiteResult {
        suite: suite.name.clone(),
        self_test: change,
        tolerances: Some(suite.tolerances.clone()),
        strokes,
        curves,
        dynamics,
        equilibria,
        scenarios: jobs.into_iter().map(|j| (j.file, j.text)).collect(),
        wall_s: start.elapsed().as_secs_f64(),
        pass,
    })
}

/// The model's soil: the record's, whatever perturbation or mutation the simulated one has.
fn model_soil<'a>(soils: &'a SoilDb, r: &ResolvedScenario) -> anyhow::Result<&'a Soil> {
    Ok(&soils.get(&r.soil_id)?.soil)
}

/// The static press of one soil and foot: sinkage and load at the end of the settle.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct StaticPoint {
    /// Sinkage from motion capture over the last 50 ms [m].
    pub sinkage_m: f64,
    /// The F/T sensor's load plus the foot's weight [N].
    pub normal_n: f64,
    /// Bekker's z₀ at that load [m].
    pub bekker_m: f64,
}

/// Runs a static press: the sole flat and loading slowly along the Bekker curve, so the
/// sinkage is z₀ at the load of the moment (less the damper's share).
fn measure_static(
    suite: &Suite,
    r: &ResolvedScenario,
    urdf: &str,
    m: Masses,
    soils: &SoilDb,
) -> anyhow::Result<StaticPoint> {
    let mut rec = CaptureRecorder::default();
    run(r, urdf, suite.seed, &mut rec, &|_| {}, &|| false)?;
    let c = rec.capture;
    let t1 = suite.stroke.settle_s;
    let t0 = t1 - 0.05;
    let (base_z, n) = window_mean(&c.markers, |p| p.0, |p| p.2, t0, t1);
    let (fz, _) = window_mean(&c.wrench, |w| w.t, |w| w.force[2], t0, t1);
    let window = c.markers.iter().filter(|p| (t0..=t1).contains(&p.0));
    let Some(rise) = slope(window.map(|p| (p.0, p.2))) else {
        anyhow::bail!("no motion-capture samples in the last 50 ms of the static press");
    };
    let (soil, foot) = (model_soil(soils, r)?, &r.contact.leg.foot);
    let _ = n;
    // The sole carries the load less what the contact's damper takes at the sinking speed
    // (the simulation's regulariser, c_n A ż: a known difference, measured here).
    let normal = fz + m.foot * r.gravity + r.contact.damping * foot.area() * rise;
    Ok(StaticPoint {
        sinkage_m: -base_z,
        normal_n: normal,
        bekker_m: bekker::static_sinkage(normal, foot.area(), foot.bekker_b(), soil.k_c, soil.k_phi, soil.n),
    })
}

/// The model's leg state at the window's load and sinkage, at slip `slip`.
pub fn leg_state(w: &Window, r: &ResolvedScenario, slip: f64) -> LegState {
    LegState {
        gravity: r.gravity,
        load: w.normal,
        slip: slip.clamp(0.0, 1.0),
        sinkage: w.sinkage.max(0.0),
        stepping_angle: r.contact.stepping_angle,
        surcharge: 0.0,
    }
}

/// The suite's window of `c` (the hip between `window_start_deg` and `window_end_deg`).
pub(super) fn suite_window(suite: &Suite, c: &capture::Capture, foot_weight: f64) -> anyhow::Result<Window> {
    let t0 = suite.time_at_hip(suite.stroke.window_start_deg);
    let t1 = suite.time_at_hip(suite.stroke.window_end_deg);
    Window::between(c, t0, t1, foot_weight)
}

fn measure_stroke(
    suite: &Suite,
    r: &ResolvedScenario,
    urdf: &str,
    m: Masses,
    slip_set: f64,
    soils: &SoilDb,
) -> anyhow::Result<StrokePoint> {
    let mut rec = CaptureRecorder::default();
    let summary = run(r, urdf, suite.seed, &mut rec, &|_| {}, &|| false)?;
    let w = suite_window(suite, &rec.capture, m.foot * r.gravity * r.tilt.cos())?;
    let model = &r.contact;
    // The model's soil is the record's, whatever perturbation the simulated soil carries.
    let soil = model_soil(soils, r)?;
    let state = leg_state(&w, r, w.slip);
    let e = evaluate_leg(soil, &model.leg, &state, &model.options)?;
    let foot = &model.leg.foot;
    let (normal, slip, sinkage) = (w.normal, w.slip, w.sinkage);
    let z0 = bekker::static_sinkage(normal, foot.area(), foot.bekker_b(), soil.k_c, soil.k_phi, soil.n);
    Ok(StrokePoint {
        slip_set,
        slip,
        carriage_speed_m_s: w.v,
        stroke_speed_m_s: w.vt,
        normal_n: normal,
        // The sensor reads the foot's push on it, which is the soil's force on the foot; the
        // soil resists the backward slip, so it is forward (+x) on a slipping foot.
        force_n: w.fx,

        predicted_force_n: e.forces.total(),
        predicted_components_n: [
            e.forces.shear_ho,
            e.forces.draught_fd,
            e.forces.active_fa,
            e.forces.friction_ff,
        ],
        sinkage_m: sinkage,
        predicted_sinkage_m: lyasko::slip_sinkage(z0, state.slip),
        static_sinkage_m: z0,
        samples: w.samples,
        wall_s: summary.wall_s,
    })
}

fn measure_dynamics(
    suite: &Suite,
    d: &DynamicsRun,
    braked: bool,
    r: &ResolvedScenario,
    urdf: &str,
    m: Masses,
) -> anyhow::Result<DynamicsCheck> {
    let mut rec = CaptureRecorder::default();
    run(r, urdf, suite.seed, &mut rec, &|_| {}, &|| false)?;
    let enc = &rec.capture.encoder;
    let (g, theta) = (r.gravity, r.tilt);
    let pull = m.moving * g * theta.sin(); // downhill along −x for θ > 0
    let resist = m.bearing_friction
        + match r.mode {
            CarriageMode::Braked { force } => force,
            _ => 0.0,
        };
    let tol = &suite.tolerances;
    if resist >= pull.abs() {
        // Held (by the brake, or by bearing friction on a shallow tilt): compare travel.
        let travel = enc.iter().map(|p| p.1.abs()).fold(0.0, f64::max) * 1e3;
        return Ok(DynamicsCheck {
            name: d.name.clone(),
            kind: if braked {
                DynamicsKind::BrakedHold
            } else {
                DynamicsKind::FreeHold
            },
            quantity: "largest carriage travel [mm]".into(),
            measured: travel,
            expected: 0.0,
            error: travel,
            tolerance: tol.hold_travel_mm,
            pass: travel <= tol.hold_travel_mm,
            formula: format!(
                "held: F_brake + F_bearing = {resist:.4} N ≥ M g sin θ = {:.4} N",
                pull.abs()
            ),
        });
    }
    // Slipping: pull > resist, so the expected acceleration is non-zero.
    let expected = -(pull.abs() - resist) * pull.signum() / m.moving;
    let measured = acceleration(enc).unwrap_or(f64::NAN);
    let error = measured / expected - 1.0;
    Ok(DynamicsCheck {
        name: d.name.clone(),
        kind: if braked {
            DynamicsKind::BrakedSlip
        } else {
            DynamicsKind::Free
        },
        quantity: "carriage acceleration [m/s²]".into(),
        measured,
        expected,
        error,
        tolerance: tol.acceleration,
        pass: error.abs() <= tol.acceleration,
        formula: format!(
            "a = −sign(θ) (M g |sin θ| − F_brake − F_bearing) / M, M = {:.4} kg, F_bearing = {:.3} N",
            m.moving, m.bearing_friction
        ),
    })
}

/// RMS and worst |relative error| of the gated points (0 when none is gated).
fn errors(points: &[CurvePoint]) -> (f64, f64) {
    let gated: Vec<f64> = points.iter().filter(|p| p.gated).map(|p| p.error).collect();
    let n = gated.len().max(1) as f64;
    let rms = (gated.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    let worst = gated.iter().map(|e| e.abs()).fold(0.0, f64::max);
    (rms, worst)
}

/// What one curve compares: measured and predicted values of a stroke, and whether G3 gates
/// the point.
struct CurveSpec<'a> {
    kind: CurveKind,
    measured: fn(&StrokePoint) -> f64,
    predicted: fn(&StrokePoint) -> f64,
    gated: &'a dyn Fn(&StrokePoint) -> bool,
    line: Line,
    tolerance: [f64; 2],
}

/// The default suite's G3 domain, where the emergent soil's force agrees with LPTPT's within
/// 6 %: a measured slip of at least this (`tolerances.force_domain_min_slip` of
/// `scenarios/validation/default.toml`), on a soil with δ = 0.
pub const FORCE_DOMAIN_MIN_SLIP: f64 = 0.7;

/// The default suite's stroke window: the leg within this angle of vertical [deg]
/// (`stroke.window_start_deg` and `window_end_deg`), where the emergent rake agrees with the
/// model's 90°; identify and the on-line estimator measure their strokes there.
pub const STROKE_WINDOW_DEG: f64 = 2.0;

/// Whether a stroke at `slip` on `soil` is inside the default suite's G3 domain. The suite
/// gates viking-vl1 and viking-vl2 with its two feet; other δ = 0 soils and feet are an
/// extrapolation of it (the reason it holds, δ = 0 making the wedge's vertical reaction vanish
/// at a vertical leg, is the soil's, not the two soils').
pub fn in_force_domain(slip: f64, soil: &Soil) -> bool {
    slip >= FORCE_DOMAIN_MIN_SLIP && soil.soil_tool_friction == 0.0
}

/// The force/slip, slip/sinkage and static-sinkage curves of one soil and foot.
///
/// G3's domain: the force at a measured slip of at least `force_domain_min_slip` on the listed
/// soils. There the nodes' shear history (each node sheared over up to a foot length) gives an
/// Ho 10 % above eq. 7's j = i x at i = 0.7 and 2.5 % at 0.9 (l/K ≈ 5 on these feet), a few
/// per cent of the force; the suite's tolerance adds that to the rake and sole-tilt bounds.
/// The slip/sinkage curve against Lyasko is reported, not gated: the excavation's z(i) is the
/// simulation's own.
fn curves_of(
    suite: &Suite,
    soils: &SoilDb,
    soil_id: &str,
    foot: &str,
    r: &ResolvedScenario,
    m: Masses,
    points: &[&StrokePoint],
) -> anyhow::Result<Vec<Curve>> {
    let tol = &suite.tolerances;
    let soil = &soils.get(soil_id)?.soil;
    let (force_line, sink_line) = model_lines(soil, r, m)?;
    let listed = tol.force_domain_soils.iter().any(|s| s == soil_id);
    let in_domain = |p: &StrokePoint| listed && p.slip >= tol.force_domain_min_slip;

    let specs = [
        CurveSpec {
            kind: CurveKind::ForceSlip,
            measured: |p| p.force_n,
            predicted: |p| p.predicted_force_n,
            gated: &in_domain,
            line: force_line,
            tolerance: [tol.force_rms, tol.force_worst],
        },
        CurveSpec {
            kind: CurveKind::SlipSinkage,
            measured: |p| p.sinkage_m,
            predicted: |p| p.predicted_sinkage_m,
            gated: &|_| false,
            line: sink_line,
            tolerance: [0.0, 0.0],
        },
    ];
    Ok(specs
        .into_iter()
        .map(|s| curve(s, soil_id, foot, points))
        .collect())
}

/// The static press's sinkage against Bekker's z₀ at its load (G3, gated). A consistency check
/// more than a validation: the nodes apply Bekker, so this tests their coverage of the sole,
/// the servo, the damper's share and the sensors; it catches a Bekker law that differs between
/// the simulation and the model (G4's n × 1.1), not one wrong in both.
fn static_curve<'a>(
    suite: &Suite,
    soil: &str,
    foot: &str,
    points: impl Iterator<Item = &'a StaticPoint>,
) -> Curve {
    let pts = points
        .map(|p| CurvePoint::new(0.0, p.sinkage_m, p.bekker_m, true))
        .collect();
    let t = suite.tolerances.static_sinkage;
    Curve::judged(CurveKind::StaticSinkage, soil, foot, pts, Vec::new(), [t, t])
}

fn curve(s: CurveSpec, soil: &str, foot: &str, points: &[&StrokePoint]) -> Curve {
    let pts = points
        .iter()
        .map(|p| CurvePoint::new(p.slip, (s.measured)(p), (s.predicted)(p), (s.gated)(p)))
        .collect();
    Curve::judged(s.kind, soil, foot, pts, s.line, s.tolerance)
}

/// The model's force/slip and slip/sinkage lines at the nominal load, slip 0.01 to 0.98.
type Line = Vec<(f64, f64)>;

/// LPTPT's force and Lyasko's sinkage against slip at the stroke's nominal load: the servo's
/// set-point, plus the weight below the spring when the servo holds the spring's axial load.
fn model_lines(soil: &Soil, r: &ResolvedScenario, m: Masses) -> anyhow::Result<(Line, Line)> {
    let model = &r.contact;
    let f = &model.leg.foot;
    let g = r.gravity;
    let set = r.spring.load_setpoint.unwrap_or(0.0);
    let load = match r.spring.servo_feedback {
        ServoFeedback::VerticalLoad => set,
        ServoFeedback::Potentiometer => set + m.lower_leg * g,
    };
    let z0 = bekker::static_sinkage(load, f.area(), f.bekker_b(), soil.k_c, soil.k_phi, soil.n);
    let (mut force_line, mut sink_line) = (Vec::new(), Vec::new());
    for i in (1..=98).map(|k| k as f64 * 0.01) {
        let z = lyasko::slip_sinkage(z0, i);
        let state = LegState {
            gravity: g,
            load,
            slip: i,
            sinkage: z,
            stepping_angle: model.stepping_angle,
            surcharge: 0.0,
        };
        let force = evaluate_leg(soil, &model.leg, &state, &model.options)?
            .forces
            .total();
        force_line.push((i, force));
        sink_line.push((i, z));
    }
    Ok((force_line, sink_line))
}
