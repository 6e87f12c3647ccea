//! Identification from testbed recordings: this project's MCAP, or a physical rig's with the
//! same topics and its scenario attached (the run's schedule: when the foot settles, when the
//! hip sweeps).
//!
//! Only the sensors are read: the F/T sensor (rotated into the bin frame with the sensor
//! link's pose on `/tf`, the rig's kinematics), the foot's weight below it (from the attached
//! URDF), the motion capture and the carriage encoder. The F/T sensor is taken as tared (a
//! configured `ft_force_bias_n` is not removed).
//!
//! - **The settle** (before the carriage is released and the hip sweeps): the foot presses
//!   into the soil under the leg servo's load, a plate test with one plate, the foot. Its
//!   normal load and sinkage give k_eq = k_c/b + k_φ and n ([`super::plate`]); feet of
//!   different sizes in several recordings separate k_c from k_φ.
//! - **The stroke**: over the window where the leg is within [`STROKE_WINDOW_DEG`](crate::validation::STROKE_WINDOW_DEG) of vertical (the
//!   validation's window, where the emergent rake agrees with the model's 90°), the slip from
//!   the encoder and the motion capture, the load, the sinkage and the horizontal force. One
//!   point per recording; over recordings at several slips LPTPT's whole leg force
//!   Ho + Fd + Fa + Ff at each point's slip, load and sinkage gives τ_max = c + σ tan φ (and c,
//!   φ apart from loads clearly apart). K, the density, δ and c_a are the analogue's, and the
//!   intervals are conditional on them.
//!
//! **Bias.** The closed-form model is misspecified on the testbed (a damped settle, a leaning
//! sole, the face's forces; the validation's G3 vouches for the force only at slip ≥ 0.7 on
//! δ = 0 soils), so its fit θ̂ is biased, and intervals that ignored that would lie. The
//! correction is indirect inference (Gouriéroux, Monfort & Renault 1993): the binding function
//! b(θ) is the same fit of the recordings' scenarios run again in memory at soil θ, averaged
//! over [`SIMULATIONS`] noise seeds that are not the recording's, and θ̃ solves b(θ̃) = θ̂; its
//! covariance is (1 + 1/S) J⁻¹ Σ̂ J⁻ᵀ. A parameter the fit does not follow makes the correction
//! fail, and then nothing is reported as identified. The correction trusts the emergent soil.

use std::path::Path;

use anyhow::{Context, bail};
use nalgebra::DMatrix;
use serde::Serialize;

use super::fit::{self, Curve, Fit};
use super::plate::{Options, PlateResult, PlateTrial};
use super::record::{Identified, RecordMeta};
use super::shear::ShearResult;
use super::{Estimate, ResidualStats, distinct};
use crate::data::{SoilDb, VehicleDb};
use crate::sim::replay::Replay;
use crate::sim::run::run;
use crate::sim::scenario::{ResolvedScenario, Scenario};
use crate::terramech::{LegModel, Soil};
use crate::validation::capture::{Capture, CaptureRecorder, Window, masses};

/// One recording, read.
pub struct Rig {
    /// The file.
    pub file: String,
    /// Its attached scenario, resolved against the databases.
    pub resolved: ResolvedScenario,
    /// The run's seed (from its metadata).
    pub seed: u64,
    /// The attached URDF.
    urdf: String,
    /// The sensor readings.
    pub capture: Capture,
    /// The foot's weight along the bin's normal [N] (the F/T sensor is above the foot).
    pub foot_weight: f64,
    /// A hash of the readings (the same recording given twice is refused; a recovered or
    /// re-chunked copy of it too).
    digest: u64,
}

/// A hash of the F/T readings and the markers.
fn digest(c: &Capture) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for w in &c.wrench {
        [w.t, w.force.x, w.force.y, w.force.z]
            .map(f64::to_bits)
            .hash(&mut h);
    }
    for m in &c.markers {
        [m.0, m.1, m.2].map(f64::to_bits).hash(&mut h);
    }
    h.finish()
}

/// The attachment of `replay` whose name ends in `ext`, as text.
fn attached<'r>(replay: &'r Replay, file: &str, ext: &str, what: &str) -> anyhow::Result<(&'r str, &'r str)> {
    let a = replay
        .attachments
        .iter()
        .find(|a| a.name.ends_with(ext))
        .with_context(|| {
            format!("{file}: no {what} attached (a `*{ext}` attachment); identify needs the run's {what}")
        })?;
    let text = std::str::from_utf8(&a.data)
        .with_context(|| format!("{file}: attachment {} is not UTF-8", a.name))?;
    Ok((a.name.as_str(), text))
}

impl Rig {
    /// Reads a recording; a truncated one is refused (`testbed-sim recover` finishes it).
    pub fn read(path: &Path, soils: &SoilDb, vehicles: &VehicleDb) -> anyhow::Result<Rig> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).with_context(|| format!("reading {file}"))?;
        let replay = Replay::read(&bytes, path)?;
        if let Some(why) = &replay.truncated {
            bail!(
                "{file}: the recording is truncated ({why}); `testbed-sim recover {file} OUT.mcap` finishes what it holds, and identify reads that"
            );
        }
        let (name, text) = attached(&replay, &file, ".toml", "scenario")?;
        let scenario = Scenario::parse(&format!("{file} (attached {name})"), text)?;
        let resolved = scenario
            .resolve(soils, vehicles)
            .with_context(|| format!("{file}: its attached scenario {name}"))?;
        let seed = match replay.metadata.get("run").and_then(|m| m.get("seed")) {
            Some(s) => s
                .parse()
                .with_context(|| format!("{file}: metadata run.seed `{s}` is not an integer"))?,
            None => resolved.scenario.seed,
        };
        let mut capture = Capture::default();
        for m in replay.messages() {
            let m = m?;
            capture.decode(&m.channel.topic, &m.data)?;
        }
        let urdf = attached(&replay, &file, ".urdf", "URDF")?.1.to_string();
        Rig::new(file, resolved, seed, urdf, capture)
    }

    fn new(
        file: String,
        resolved: ResolvedScenario,
        seed: u64,
        urdf: String,
        capture: Capture,
    ) -> anyhow::Result<Rig> {
        let foot = masses(&urdf)
            .with_context(|| format!("{file}: its attached URDF"))?
            .foot;
        Ok(Rig {
            foot_weight: foot * resolved.gravity * resolved.tilt.cos(),
            digest: digest(&capture),
            file,
            resolved,
            seed,
            urdf,
            capture,
        })
    }

    /// The same run in memory with `soil` in place of the simulated one and noise seed `seed`.
    pub fn simulate(&self, soil: &Soil, seed: u64) -> anyhow::Result<Rig> {
        let mut r = self.resolved.clone();
        r.contact.soil = soil.clone();
        r.estimator = None;
        let mut rec = CaptureRecorder::default();
        run(&r, &self.urdf, seed, &mut rec, &|_| {}, &|| false).with_context(|| {
            format!(
                "{}: running its scenario again with the identified soil",
                self.file
            )
        })?;
        Rig::new(self.file.clone(), r, seed, self.urdf.clone(), rec.capture)
    }

    /// The settle as a plate trial: the foot's sinkage from the motion capture and its normal
    /// load (F/T sensor plus the foot's weight) at each motion-capture frame, from the first
    /// frame with the whole sole in the soil to the end of the settle. The sole leans with the
    /// leg at the hip's start angle θ: its edge is ½ l sin θ deeper than its centre, and only
    /// below that depth is the foot a plate.
    pub fn settle(&self) -> PlateTrial {
        let c = &self.capture;
        let end = self.resolved.settle_end();
        let foot = &self.resolved.contact.leg.foot;
        let whole = self.resolved.whole_sole_depth();
        let (mut sinkage, mut force) = (Vec::new(), Vec::new());
        // Each frame with the F/T reading nearest in time (the readings are in time order),
        // within half their median gap (robust to a repeated stamp or jitter).
        let mut gaps: Vec<f64> = c
            .wrench
            .windows(2)
            .map(|w| w[1].t - w[0].t)
            .filter(|g| *g > 0.0)
            .collect();
        gaps.sort_by(f64::total_cmp);
        let period = gaps.get(gaps.len() / 2).copied().unwrap_or(0.0);
        let mut next = 0;
        for &(t, _, z) in c.markers.iter().filter(|p| p.0 < end) {
            while next + 1 < c.wrench.len() && c.wrench[next + 1].t <= t {
                next += 1;
            }
            let near = [next, next + 1]
                .into_iter()
                .filter_map(|i| c.wrench.get(i))
                .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()));
            let Some(w) = near.filter(|w| (w.t - t).abs() <= 0.5 * period + 1e-9) else {
                continue;
            };
            let load = w.force.z + self.foot_weight;
            if -z > whole && load > 0.0 || !sinkage.is_empty() {
                sinkage.push(-z);
                force.push(load);
            }
        }
        PlateTrial {
            file: self.file.clone(),
            id: "settle".into(),
            line: 0,
            b: foot.bekker_b(),
            area: foot.area(),
            sinkage,
            force,
            all_loading: true,
        }
    }

    /// The first stroke's window: the hip within [`STROKE_WINDOW_DEG`](crate::validation::STROKE_WINDOW_DEG) of vertical.
    pub fn window(&self) -> anyhow::Result<Window> {
        Window::stroke(&self.capture, &self.resolved, self.foot_weight).with_context(|| self.file.clone())
    }
}

/// One stroke window as the fit sees it.
#[derive(Debug, Clone, Serialize)]
pub struct StrokePoint {
    /// The recording.
    pub file: String,
    /// Its index in the recordings given.
    #[serde(skip)]
    pub rig: usize,
    /// Slip 1 − V/Vt (encoder, motion capture).
    pub slip: f64,
    /// Normal load [N].
    pub normal_n: f64,
    /// Sinkage [m].
    pub sinkage_m: f64,
    /// Horizontal soil force on the foot [N].
    pub force_n: f64,
    /// Inside the validation's G3 domain (slip ≥ 0.7, δ = 0), where the closed form and the
    /// emergent soil agree within 6 %.
    pub validated_domain: bool,
}

/// LPTPT's leg force at each stroke point, as a function of θ = [τ_ref, tan φ] (or [τ_max]
/// with the analogue's φ); K held at the analogue's, on the first recording's foot.
struct StrokeCurve<'a> {
    points: &'a [StrokePoint],
    /// Each recording's scenario (its foot, gravity, stepping angle).
    rigs: &'a [&'a ResolvedScenario],
    analogue: &'a Soil,
    /// The area K is stated at: the first recording's foot [m²].
    area: f64,
    /// K at `area`, held (the analogue's) [m].
    k: f64,
    sigma_ref: f64,
    split: bool,
}

impl StrokeCurve<'_> {
    /// The soil of θ ([τ_max] or [τ_ref, tan φ]; K held).
    fn soil(&self, th: &[f64]) -> Soil {
        let mut s = self.analogue.clone();
        let mut full = th.to_vec();
        full.push(self.k);
        super::shear_soil(&mut s, &full, self.sigma_ref, self.area);
        s
    }

    fn force(&self, th: &[f64], i: usize) -> f64 {
        let p = &self.points[i];
        let c = &self.rigs[p.rig].contact;
        let Ok(m) = LegModel::new(&self.soil(th), &c.leg, c.gravity, c.stepping_angle, &c.options) else {
            return f64::NAN;
        };
        m.forces(p.normal_n, p.slip.clamp(0.0, 1.0), p.sinkage_m.max(0.0), 0.0)
            .total()
    }
}

impl Curve for StrokeCurve<'_> {
    fn dim(&self) -> usize {
        if self.split { 2 } else { 1 }
    }
    fn count(&self) -> usize {
        self.points.len()
    }
    fn trials(&self) -> usize {
        1
    }
    fn trial(&self, _: usize) -> usize {
        0
    }
    fn observed(&self, i: usize) -> f64 {
        self.points[i].force_n
    }
    fn model(&self, theta: &[f64], i: usize, grad: &mut [f64]) -> f64 {
        // Central differences: the leg force's closed forms (wedge optimum, K scaling) are
        // smooth in θ away from the wedge's limit.
        let mut th = theta.to_vec();
        for k in 0..theta.len() {
            let h = 1e-6 * theta[k].abs().max(1e-9);
            th[k] = theta[k] + h;
            let up = self.force(&th, i);
            th[k] = theta[k] - h;
            let down = self.force(&th, i);
            th[k] = theta[k];
            grad[k] = (up - down) / (2.0 * h);
        }
        self.force(theta, i)
    }
}

/// What the strokes of a set of recordings identify (K held at the analogue's, on the first
/// recording's foot).
pub fn strokes(
    points: &[StrokePoint],
    rigs: &[&ResolvedScenario],
    analogue: &Soil,
    opt: &Options,
) -> anyhow::Result<ShearResult> {
    let slips = distinct(points.iter().map(|p| p.slip), 0.02);
    if slips.len() < 2 || points.len() < 3 {
        bail!(
            "{} stroke(s) at {} distinct slip(s): tau_max needs strokes at three or more recordings with two or more clearly different slips (as drawbar pull alone leaves cohesion unidentified, Hutangkabodee et al. 2006)",
            points.len(),
            slips.len()
        );
    }
    let area = rigs[0].contact.leg.foot.area();
    let sigmas: Vec<f64> = points
        .iter()
        .map(|p| p.normal_n / rigs[p.rig].contact.leg.foot.area())
        .collect();
    let stresses = distinct(sigmas.iter().copied(), 0.02);
    let sigma_ref = sigmas.iter().sum::<f64>() / sigmas.len() as f64;
    // Loads too close to separate c from φ are not fitted apart: their split would be
    // noise, and so would its bias correction.
    let span = stresses[stresses.len() - 1] / stresses[0];
    let mut curve = StrokeCurve {
        points,
        rigs,
        analogue,
        area,
        sigma_ref,
        k: analogue.shear_modulus_at(area),
        split: span >= opt.min_span,
    };
    let start = |c: &StrokeCurve| {
        let tau = analogue.cohesion + sigma_ref * analogue.friction_angle.tan();
        if c.split {
            vec![tau, analogue.friction_angle.tan()]
        } else {
            vec![tau]
        }
    };
    let mut fit = fit::huber_fit(&curve, &start(&curve), false)?;
    if curve.split && fit.cov.is_none() {
        curve.split = false;
        fit = fit::huber_fit(&curve, &start(&curve), false)?;
    }
    Ok(stroke_result(fit, &curve, stresses, opt))
}

/// Why the strokes' windows do not give K.
const K_NOT_SEEN: &str = "eq. 7 mobilises Ho over j = i x along the foot, the testbed's soil over each node's own slip, i times the stroke so far, so by the window the thrust is nearly saturated at any slip: when K was fitted there (commit 91b31b3), its binding function's sensitivity was -0.12 on SAFER-1 in viking-vl1, the fit not following the soil's K; K needs the force against shear displacement at the stroke's start";

/// Refuses K among a stroke fit's `parameters`: its zero variance is the hold's, not data.
fn hold_k(parameters: &mut [Estimate]) {
    for e in parameters.iter_mut().filter(|e| e.name == "shear_modulus_k_m") {
        *e = e.clone().refuse(format!(
            "not identified from the strokes' windows, held at the analogue's on this foot: {K_NOT_SEEN}"
        ));
    }
}

/// The stroke fit as a shear result: θ with the held K appended (zero variance), K's
/// estimate refused with the reason.
fn stroke_result(mut fit: Fit, curve: &StrokeCurve, stresses: Vec<f64>, opt: &Options) -> ShearResult {
    let d = fit.theta.len();
    fit.theta.push(curve.k);
    fit.cov = fit.cov.map(|c| c.resize(d + 1, d + 1, 0.0));
    let (mut parameters, correlation) =
        super::shear::estimates(&fit, &stresses, curve.sigma_ref, curve.split, opt);
    hold_k(&mut parameters);
    ShearResult {
        parameters,
        sigma_ref_pa: curve.sigma_ref,
        normal_stresses_pa: stresses,
        plate_area_m2: curve.area,
        correlation,
        residuals: ResidualStats::of(&fit, "N"),
        offsets_pa: Vec::new(),
        points: curve
            .points
            .iter()
            .map(|p| {
                (
                    0,
                    p.normal_n / curve.rigs[p.rig].contact.leg.foot.area(),
                    p.slip,
                    p.force_n,
                )
            })
            .collect(),
        fit,
    }
}

/// The stroke point of `rig`, the `index`th recording, with `analogue`'s δ deciding the
/// validated domain.
pub fn stroke_point(rig: &Rig, index: usize, analogue: &Soil) -> anyhow::Result<StrokePoint> {
    let w = rig.window()?;
    Ok(StrokePoint {
        file: rig.file.clone(),
        rig: index,
        slip: w.slip,
        normal_n: w.normal,
        sinkage_m: w.sinkage,
        force_n: w.fx,
        validated_domain: crate::validation::in_force_domain(w.slip, analogue),
    })
}

/// Keeps one of each set of identical settles (recordings of one scenario at different slips
/// share their settle: counting it once per file would shrink its standard errors by a lie).
pub fn distinct_settles(trials: Vec<PlateTrial>) -> (Vec<PlateTrial>, usize) {
    let mut kept: Vec<PlateTrial> = Vec::new();
    let mut dropped = 0;
    for t in trials {
        if kept
            .iter()
            .any(|k| k.sinkage == t.sinkage && k.force == t.force && k.b == t.b)
        {
            dropped += 1;
        } else {
            kept.push(t);
        }
    }
    (kept, dropped)
}

/// One parameter's bias: the closed-form fit's value less the corrected one.
#[derive(Debug, Clone, Serialize)]
pub struct Bias {
    /// The parameter.
    pub name: String,
    /// θ̂ − θ̃ in the parameter's unit: at the root b(θ̃) − θ̃, what the closed-form fit adds
    /// to the soil's value.
    pub bias: f64,
    /// The bias in standard errors of the value.
    pub in_stderr: f64,
}

/// What the recordings add to the plate and stroke fits.
#[derive(Debug, Clone, Serialize)]
pub struct RigReport {
    /// Each recording's stroke window.
    pub strokes: Vec<StrokePoint>,
    /// Settles left out as identical to another recording's.
    pub duplicate_settles: usize,
    /// What was left out and why: strokes that could not be measured or fitted, a bias that
    /// could not be estimated.
    pub notes: Vec<String>,
    /// Each parameter's bias, by which its value is corrected.
    pub bias: Vec<Bias>,
    /// ∂uᵢ(b)/∂uᵢ of the binding function at the identified soil, per fitted parameter, u the
    /// logarithm of a modulus or strength and n or tan φ itself ([`Coords`]): 1 if the
    /// closed-form fit follows the soil unbiased, near 0 if it does not see it.
    pub sensitivity: Vec<(String, f64)>,
    /// max |θ̂ − b(θ̃)| at the correction's root, in standard errors of θ̂ (`None`: not
    /// corrected).
    pub binding_misfit: Option<f64>,
}

/// The uncorrected fits of a set of recordings.
struct Fits {
    plate: PlateResult,
    shear: Option<ShearResult>,
    report: RigReport,
}

fn fit_all(rigs: &[Rig], analogue: &Soil, opt: &Options) -> anyhow::Result<Fits> {
    let (settles, duplicate_settles) = distinct_settles(rigs.iter().map(Rig::settle).collect());
    // The F/T sensor with the foot's weight added reads the load itself: no zero offset.
    let tared = Options {
        offsets: false,
        ..*opt
    };
    let plate =
        super::plate::identify(&settles, &tared).context("the settles (a plate test with the foot)")?;
    let mut notes = Vec::new();
    let mut points = Vec::new();
    for (k, r) in rigs.iter().enumerate() {
        match stroke_point(r, k, analogue) {
            Ok(p) => points.push(p),
            Err(e) => notes.push(format!("no stroke: {e:#}")),
        }
    }
    let scenarios: Vec<&ResolvedScenario> = rigs.iter().map(|r| &r.resolved).collect();
    let shear = match strokes(&points, &scenarios, analogue, opt) {
        Ok(s) => Some(s),
        Err(e) => {
            notes.push(format!("the strokes identify nothing: {e:#}"));
            None
        }
    };
    let report = RigReport {
        strokes: points,
        duplicate_settles,
        notes,
        bias: Vec::new(),
        sensitivity: Vec::new(),
        binding_misfit: None,
    };
    Ok(Fits { plate, shear, report })
}

/// Simulations per evaluation of the binding function, each with its own noise seed (none
/// the recording's): b(θ) is their fits' mean, and θ̃'s covariance carries their noise as the
/// factor 1 + 1/S (Gouriéroux, Monfort & Renault 1993). The same seeds at every θ (common
/// random numbers) keep b smooth for Newton's method.
const SIMULATIONS: u64 = 2;

/// The noise seed of simulation `s` of a recording made with `seed`.
fn simulation_seed(seed: u64, s: u64) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(7919 * s)
}

/// Newton steps of the bias correction, at most.
const BIAS_ITERATIONS: usize = 8;

/// The correction has converged when θ̂ − b(θ̃) is below this many standard errors of θ̂.
const BIAS_TOLERANCE: f64 = 0.05;

/// A Newton iteration that stalls within this many standard errors is taken as converged
/// (the misfit is reported).
const STALL_TOLERANCE: f64 = 0.25;

/// The smallest ∂u(b)ₖ/∂uₖ of a component the correction solves for: below it the
/// closed-form fit barely follows the soil's value (a relative change of the soil's shows as a
/// quarter of it or less in the fit), so that inverting it would amplify the fit's error
/// fourfold or more: the recordings do not identify it.
const MIN_SENSITIVITY: f64 = 0.25;

/// Relative step of the binding function's finite-difference Jacobian.
const JACOBIAN_STEP: f64 = 0.01;

/// Identifies the soil of `rigs`, corrected for the bias of the closed-form fit by indirect
/// inference (Gouriéroux, Monfort & Renault 1993): the closed-form fit θ̂ of the recordings
/// is the auxiliary estimate, its binding function b(θ) the same fit of the recordings'
/// scenarios run again at soil θ ([`SIMULATIONS`] noise seeds of their own), and θ̃ solves
/// b(θ̃) = θ̂ (Newton's method, J = ∂b/∂θ by finite differences); its covariance is
/// (1 + 1/S) J⁻¹ Σ̂ J⁻ᵀ, Σ̂ the closed-form fit's. A parameter the fit does not follow fails the
/// correction, and then no estimate is reported as identified. `meta.analogue` supplies what
/// the recordings do not identify.
pub fn identify(rigs: &[Rig], meta: &RecordMeta, opt: &Options) -> anyhow::Result<Identified> {
    let Some(analogue) = meta.analogue else {
        bail!(
            "identify --recording needs --analogue ID: the stroke's LPTPT force needs the soil's density, delta and c_a, which a recording does not identify"
        );
    };
    for (k, a) in rigs.iter().enumerate() {
        if let Some(b) = rigs[..k].iter().find(|b| b.digest == a.digest) {
            bail!(
                "{} and {} are the same recording: counting it twice would halve its errors' variance by a lie",
                b.file,
                a.file
            );
        }
    }
    let first = fit_all(rigs, &analogue.soil, opt)?;
    let raw = Identified {
        files: rigs.iter().map(|r| r.file.clone()).collect(),
        plate: Some(first.plate),
        shear: first.shear,
        rig: Some(first.report),
    };
    let binding = Binding::new(rigs, &raw, &analogue.soil, opt);
    Ok(match binding.solve() {
        Ok(solved) => corrected(&raw, solved, &binding.names(), binding.plate_dim, opt),
        Err(e) => uncorrected(raw, format!("{e:#}")),
    })
}

/// `raw` at the binding function's root: the fits' θ and covariance replaced (which judges
/// the estimates afresh), each bias in its estimate's reason, the strokes' K held again.
fn corrected(raw: &Identified, solved: Solved, names: &[String], np: usize, opt: &Options) -> Identified {
    let Solved {
        theta,
        cov,
        sensitivity,
        free,
        misfit,
    } = solved;
    let mut cur = raw.clone();
    let (cp, cs) = split_cov(cov, np);
    cur.plate = cur.plate.map(|p| p.with_fit(theta[..np].to_vec(), cp, opt));
    cur.shear = cur.shear.map(|s| s.with_fit(theta[np..].to_vec(), cs, opt));
    let mut cur = annotated(raw, cur);
    if let Some(s) = cur.shear.as_mut() {
        hold_k(&mut s.parameters);
    }
    if let Some(r) = cur.rig.as_mut() {
        r.sensitivity = (0..names.len())
            .filter(|&k| free[k])
            .map(|k| (names[k].clone(), sensitivity[k]))
            .collect();
        r.binding_misfit = Some(misfit);
    }
    cur
}

/// `raw` with every estimate refused: the closed-form fit is biased on the testbed, and
/// without its correction (`why`) its values are not an identification.
fn uncorrected(mut raw: Identified, why: String) -> Identified {
    let reason = format!(
        "the closed-form fit's bias could not be corrected ({why}): its value is biased on the testbed and is not reported as identified"
    );
    for e in raw
        .plate
        .iter_mut()
        .flat_map(|p| &mut p.parameters)
        .chain(raw.shear.iter_mut().flat_map(|s| &mut s.parameters))
    {
        if e.identifiable {
            *e = e.clone().refuse(reason.clone());
        }
    }
    note(&mut raw, format!("bias not corrected: {why}"));
    raw
}

fn note(ident: &mut Identified, why: String) {
    if let Some(r) = ident.rig.as_mut() {
        r.notes.push(why);
    }
}

/// The plate block and the shear block of a joint covariance (their cross terms are dropped:
/// the record's samples draw the two fits independently).
fn split_cov(cov: Option<DMatrix<f64>>, np: usize) -> (Option<DMatrix<f64>>, Option<DMatrix<f64>>) {
    match cov {
        Some(c) => {
            let n = c.nrows();
            (
                Some(c.view((0, 0), (np, np)).into_owned()),
                (n > np).then(|| c.view((np, np), (n - np, n - np)).into_owned()),
            )
        }
        None => (None, None),
    }
}

/// The binding function of a set of recordings: θ (the plate fit's θ, then the stroke fit's)
/// → the closed-form fit of their scenarios run again at the soil θ stands for.
struct Binding<'a> {
    rigs: &'a [Rig],
    analogue: &'a Soil,
    opt: &'a Options,
    raw: &'a Identified,
    plate_dim: usize,
    theta: Vec<f64>,
    sd: Vec<f64>,
    cov: DMatrix<f64>,
    coords: Coords,
}

/// The root of the binding function: θ̃, its covariance, and the diagonal of J (1: the fit
/// follows the soil unbiased; 0: it does not see the parameter).
struct Solved {
    theta: Vec<f64>,
    cov: Option<DMatrix<f64>>,
    sensitivity: Vec<f64>,
    /// The components solved for (the others held by construction: the strokes' K).
    free: Vec<bool>,
    /// max |θ̂ − b(θ̃)| over them, in standard errors.
    misfit: f64,
}

impl<'a> Binding<'a> {
    fn new(rigs: &'a [Rig], raw: &'a Identified, analogue: &'a Soil, opt: &'a Options) -> Binding<'a> {
        let fits: Vec<&Fit> = raw
            .plate
            .iter()
            .map(|p| &p.fit)
            .chain(raw.shear.iter().map(|s| &s.fit))
            .collect();
        let plate_dim = raw.plate.as_ref().map_or(0, |p| p.fit.theta.len());
        let theta: Vec<f64> = fits.iter().flat_map(|f| f.theta.iter().copied()).collect();
        let d = theta.len();
        let mut cov = DMatrix::zeros(d, d);
        let mut at = 0;
        for f in &fits {
            let n = f.theta.len();
            let c = f
                .cov
                .clone()
                .unwrap_or_else(|| DMatrix::from_element(n, n, f64::NAN));
            cov.view_mut((at, at), (n, n)).copy_from(&c);
            at += n;
        }
        let sd = (0..d).map(|k| super::stderr(Some(cov[(k, k)]))).collect();
        // θ: [k_eq, (k_c,) n], then [τ, (tan φ,) K]: all but k_c, n and tan φ are logarithms.
        let shear_dim = d - plate_dim;
        let log = (0..d)
            .map(|k| match k.checked_sub(plate_dim) {
                None => k == 0,
                Some(s) => s == 0 || s == shear_dim - 1,
            })
            .collect();
        let plate = raw.plate.as_ref().map(|p| {
            let zs: Vec<f64> = p.points.iter().map(|q| q.1).filter(|z| *z > 0.0).collect();
            let lz = zs.iter().map(|z| z.ln()).sum::<f64>() / zs.len().max(1) as f64;
            (plate_dim - 1, lz)
        });
        Binding {
            rigs,
            analogue,
            opt,
            raw,
            plate_dim,
            theta,
            sd,
            cov,
            coords: Coords { log, plate },
        }
    }

    /// The names of θ's components.
    fn names(&self) -> Vec<String> {
        let plate = match self.plate_dim {
            3 => vec!["k_eq", "kc", "n"],
            _ => vec!["k_eq", "n"],
        };
        let shear = match self.theta.len() - self.plate_dim {
            3 => vec!["tau_ref_pa", "tan_phi", "shear_modulus_k_m"],
            2 => vec!["tau_max_pa", "shear_modulus_k_m"],
            _ => vec![],
        };
        plate.into_iter().chain(shear).map(String::from).collect()
    }

    /// The soil θ stands for: the analogue with the moduli, n, the shear strength and K of θ.
    fn soil(&self, th: &[f64]) -> Soil {
        let mut s = self.analogue.clone();
        let np = self.plate_dim;
        if let Some(p) = &self.raw.plate {
            super::bekker_soil(&mut s, &th[..np], p.b_ref_m);
        }
        if let Some(sh) = &self.raw.shear {
            super::shear_soil(&mut s, &th[np..], sh.sigma_ref_pa, sh.plate_area_m2);
        }
        s
    }

    /// b(θ).
    fn eval(&self, th: &[f64]) -> anyhow::Result<Vec<f64>> {
        let soil = self.soil(th);
        soil.validate()
            .map_err(|e| anyhow::anyhow!("the soil at θ = {th:?} is not a soil: {e}"))?;
        let mut out = vec![0.0; th.len()];
        for s in 1..=SIMULATIONS {
            let sims: Vec<Rig> = self
                .rigs
                .iter()
                .map(|r| r.simulate(&soil, simulation_seed(r.seed, s)))
                .collect::<anyhow::Result<_>>()?;
            let f = fit_all(&sims, self.analogue, self.opt)?;
            let theta: Vec<f64> = f
                .plate
                .fit
                .theta
                .iter()
                .chain(f.shear.iter().flat_map(|s| &s.fit.theta))
                .copied()
                .collect();
            if theta.len() != th.len() {
                bail!(
                    "the re-simulated recordings fit another form ({} parameters, not {})",
                    theta.len(),
                    th.len()
                );
            }
            for (o, t) in out.iter_mut().zip(theta) {
                *o += t / SIMULATIONS as f64;
            }
        }
        Ok(out)
    }

    /// ∂u(b)/∂u at `u` (where u(b) is `bu`), by forward differences in u, for the columns in
    /// `cols` (the others zero).
    fn jacobian(&self, u: &[f64], bu: &[f64], cols: &[bool]) -> anyhow::Result<DMatrix<f64>> {
        let d = u.len();
        let mut j = DMatrix::zeros(d, d);
        for k in (0..d).filter(|&k| cols[k]) {
            let h = JACOBIAN_STEP * self.coords.scale(k, u[k]);
            let mut t = u.to_vec();
            t[k] += h;
            let b = self.coords.to_u(&self.eval(&self.coords.from_u(&t))?);
            for i in 0..d {
                j[(i, k)] = (b[i] - bu[i]) / h;
            }
        }
        Ok(j)
    }

    /// The largest |θ̂ − b| over the components in `free`, in standard errors of θ̂.
    fn misfit(&self, b: &[f64], free: &[bool]) -> f64 {
        (0..b.len())
            .filter(|&k| free[k])
            .map(|k| ((self.theta[k] - b[k]) / self.sd[k]).abs())
            .fold(0.0, f64::max)
    }

    /// Newton's method on u(b(θ(u))) = u(θ̂), in the coordinates u ([`Coords`]) in which the
    /// binding function is nearly linear, each step halved until it fits better. A fitted
    /// component the fit does not follow (∂u(b)ₖ/∂uₖ < [`MIN_SENSITIVITY`] at θ̂) is an error.
    fn solve(&self) -> anyhow::Result<Solved> {
        let c = &self.coords;
        let d = self.theta.len();
        let target = c.to_u(&self.theta);
        // A component the fit holds by construction (zero variance: the strokes' K) is left
        // out; every other must have a standard error and be followed by the fit.
        let free: Vec<bool> = (0..d).map(|k| self.sd[k] != 0.0).collect();
        let names = self.names();
        if let Some(k) = (0..d).find(|&k| free[k] && !self.sd[k].is_finite()) {
            bail!("the closed-form fit gives {} no standard error", names[k]);
        }
        let mut u = target.clone();
        let mut b = self.eval(&self.theta)?;
        let j0 = self.jacobian(&u, &c.to_u(&b), &free)?;
        let unseen: Vec<String> = (0..d)
            .filter(|&k| free[k] && j0[(k, k)] < MIN_SENSITIVITY)
            .map(|k| format!("{} (d u_fit / d u_soil = {:.3})", names[k], j0[(k, k)]))
            .collect();
        if !unseen.is_empty() {
            bail!(
                "the closed-form fit does not follow the soil's {} (below {MIN_SENSITIVITY}, u the log of a modulus or strength): inverting it would amplify its error fourfold or more",
                unseen.join(", ")
            );
        }
        // Broyden's update of J between steps; J afresh at the root for the covariance.
        let mut j = j0.clone();
        for _ in 0..BIAS_ITERATIONS {
            let bu = c.to_u(&b);
            if self.misfit(&b, &free) < BIAS_TOLERANCE {
                return self.root(&u, &b, free);
            }
            let r = nalgebra::DVector::from_fn(d, |k, _| if free[k] { target[k] - bu[k] } else { 0.0 });
            let step = decoupled(&j, &free)
                .try_inverse()
                .context("the binding function's Jacobian is singular")?
                * r;
            let mut lambda = 1.0;
            loop {
                let next: Vec<f64> = u.iter().zip(step.iter()).map(|(u, s)| u + lambda * s).collect();
                match self.eval(&c.from_u(&next)) {
                    Ok(nb) if self.misfit(&nb, &free) < self.misfit(&b, &free) => {
                        let nbu = c.to_u(&nb);
                        let diff = |x: &[f64], y: &[f64]| {
                            nalgebra::DVector::from_fn(d, |k, _| if free[k] { x[k] - y[k] } else { 0.0 })
                        };
                        broyden(&mut j, &diff(&next, &u), &diff(&nbu, &bu));
                        (u, b) = (next, nb);
                        break;
                    }
                    Err(e) if lambda < 1.0 / 32.0 => return Err(e),
                    // The fit's robust weights switch as the soil moves: b(θ) has steps of
                    // a few hundredths of a standard error, below which Newton stalls.
                    _ if lambda < 1.0 / 32.0 && self.misfit(&b, &free) < STALL_TOLERANCE => {
                        return self.root(&u, &b, free);
                    }
                    _ if lambda < 1.0 / 32.0 => bail!(
                        "Newton's method on the binding function stalled at a misfit of {:.3} standard errors",
                        self.misfit(&b, &free)
                    ),
                    _ => lambda *= 0.5,
                }
            }
        }
        bail!(
            "Newton's method on the binding function did not converge in {BIAS_ITERATIONS} steps (misfit {:.3} standard errors)",
            self.misfit(&b, &free)
        )
    }

    /// The solution at `u` (where b is `b`): J afresh there for the covariance.
    fn root(&self, u: &[f64], b: &[f64], free: Vec<bool>) -> anyhow::Result<Solved> {
        let c = &self.coords;
        let j = self.jacobian(u, &c.to_u(b), &free)?;
        let misfit = self.misfit(b, &free);
        Ok(self.solved(c.from_u(u), &j, free, misfit))
    }

    /// θ̃ with its covariance (1 + 1/S) J_θ⁻¹ Σ̂ J_θ⁻ᵀ, J_θ = ∂b/∂θ from the u-space Jacobian
    /// `ju` (a component held by construction has zero variance, and stays so).
    fn solved(&self, theta: Vec<f64>, ju: &DMatrix<f64>, free: Vec<bool>, misfit: f64) -> Solved {
        let c = &self.coords;
        let d = theta.len();
        // u(b) at θ̃ is u(θ̂): J_θ = T'(θ̂)⁻¹ J_u T'(θ̃).
        let jt = c
            .derivative(&self.theta)
            .try_inverse()
            .map(|ti| ti * decoupled(ju, &free) * c.derivative(&theta));
        let sigma = DMatrix::from_fn(
            d,
            d,
            |i, j| if free[i] && free[j] { self.cov[(i, j)] } else { 0.0 },
        );
        let inflation = 1.0 + 1.0 / SIMULATIONS as f64;
        let cov = jt
            .and_then(|j| j.try_inverse())
            .map(|inv| &inv * sigma * inv.transpose() * inflation)
            .filter(|m| m.iter().all(|x| x.is_finite()));
        Solved {
            sensitivity: (0..d).map(|k| if free[k] { ju[(k, k)] } else { 0.0 }).collect(),
            theta,
            cov,
            free,
            misfit,
        }
    }
}

/// Broyden's update of `j` for a step `du` that moved u(b) by `db`:
/// J += (Δb − J Δu) Δuᵀ / Δuᵀ Δu.
fn broyden(j: &mut DMatrix<f64>, du: &nalgebra::DVector<f64>, db: &nalgebra::DVector<f64>) {
    let norm = du.dot(du);
    if norm > 0.0 {
        *j += (db - &*j * du) * du.transpose() / norm;
    }
}

/// `j` with the rows and columns of the components not in `free` replaced by the identity's.
fn decoupled(j: &DMatrix<f64>, free: &[bool]) -> DMatrix<f64> {
    DMatrix::from_fn(j.nrows(), j.ncols(), |r, c| match (free[r], free[c]) {
        (true, true) => j[(r, c)],
        _ if r == c => 1.0,
        _ => 0.0,
    })
}

/// The coordinates u of θ the correction works in: the logarithm of each modulus, K and τ
/// (relative changes), and for the plate ln p_ref = ln k_eq + n ln z_ref, the pressure at the
/// data's typical sinkage z_ref, in place of ln k_eq (k_eq is stated at z = 1 m, so that it
/// and n are nearly collinear over millimetres of sinkage).
struct Coords {
    /// Which components are logarithms.
    log: Vec<bool>,
    /// The index of n and ln z_ref, for u₀ (`None` without a plate fit).
    plate: Option<(usize, f64)>,
}

impl Coords {
    fn to_u(&self, th: &[f64]) -> Vec<f64> {
        let mut u: Vec<f64> = th
            .iter()
            .zip(&self.log)
            .map(|(t, &l)| if l { t.ln() } else { *t })
            .collect();
        if let Some((n, lz)) = self.plate {
            u[0] += th[n] * lz;
        }
        u
    }

    fn from_u(&self, u: &[f64]) -> Vec<f64> {
        let mut v = u.to_vec();
        if let Some((n, lz)) = self.plate {
            v[0] -= u[n] * lz;
        }
        v.iter()
            .zip(&self.log)
            .map(|(x, &l)| if l { x.exp() } else { *x })
            .collect()
    }

    /// ∂u/∂θ at θ.
    fn derivative(&self, th: &[f64]) -> DMatrix<f64> {
        let d = th.len();
        let mut m = DMatrix::from_fn(d, d, |i, j| match (i == j, self.log[i]) {
            (true, true) => 1.0 / th[i],
            (true, false) => 1.0,
            _ => 0.0,
        });
        if let Some((n, lz)) = self.plate {
            m[(0, n)] += lz;
        }
        m
    }

    /// The size of a step in u_k: 1 for a logarithm, else |u_k| (at least 1e-3).
    fn scale(&self, k: usize, u: f64) -> f64 {
        if self.log[k] { 1.0 } else { u.abs().max(1e-3) }
    }
}

/// `cur` with each estimate's bias (the uncorrected value less the corrected one) in its
/// reason and in the report.
fn annotated(raw: &Identified, mut cur: Identified) -> Identified {
    let mut bias = Vec::new();
    if let (Some(r), Some(c)) = (&raw.plate, cur.plate.as_mut()) {
        annotate(&r.parameters, &mut c.parameters, &mut bias);
    }
    if let (Some(r), Some(c)) = (&raw.shear, cur.shear.as_mut()) {
        annotate(&r.parameters, &mut c.parameters, &mut bias);
    }
    if let Some(r) = cur.rig.as_mut() {
        r.bias = bias;
    }
    cur
}

fn annotate(raw: &[Estimate], cur: &mut [Estimate], bias: &mut Vec<Bias>) {
    for (e, r) in cur.iter_mut().zip(raw) {
        let (Some(v), Some(sd), Some(now)) = (r.value, r.stderr, e.value) else {
            continue;
        };
        // A value held by construction (no variance) is not corrected.
        if !(sd > 0.0 && sd.is_finite()) {
            continue;
        }
        let b = v - now;
        let in_stderr = b / sd;
        let what = if in_stderr.abs() > 1.0 {
            "the closed-form model is misspecified here"
        } else {
            "within one standard error"
        };
        e.reason = format!(
            "{}; bias of the closed-form fit {} ({in_stderr:+.2} sigma: {what}), corrected",
            e.reason,
            super::short(b)
        );
        bias.push(Bias {
            name: e.name.clone(),
            bias: b,
            in_stderr,
        });
    }
}
