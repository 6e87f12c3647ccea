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
//! - **The stroke**: over the window where the leg is within [`STROKE_WINDOW_DEG`](crate::readings::STROKE_WINDOW_DEG) of vertical (the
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

mod correction;
mod fits;
mod strokes;

use std::path::Path;

use anyhow::{Context, bail};
use nalgebra::DMatrix;
use serde::Serialize;

use super::fit::{Curve, Fit};
use super::plate::{Options, PlateResult, PlateTrial};
use super::record::RecordMeta;
use super::shear::ShearResult;
use super::{Estimate, Identified, ResidualStats, distinct};
use crate::data::{SoilDb, VehicleDb};
use crate::readings::{Capture, Window, capture_run, in_force_domain, masses};
use crate::sim::replay::Replay;
use crate::sim::scenario::{ResolvedScenario, Scenario};
use crate::terramech::{LegModel, Soil};
use correction::{Binding, Solved, annotated};
use fits::fit_all;
use strokes::hold_k;
pub use strokes::{StrokePoint, distinct_settles, stroke_point, strokes};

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
            foot_weight: resolved.foot_weight(foot),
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
        let (_, capture) = capture_run(&r, &self.urdf, seed).with_context(|| {
            format!(
                "{}: running its scenario again with the identified soil",
                self.file
            )
        })?;
        Rig::new(self.file.clone(), r, seed, self.urdf.clone(), capture)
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

    /// The first stroke's window: the hip within [`STROKE_WINDOW_DEG`](crate::readings::STROKE_WINDOW_DEG) of vertical.
    pub fn window(&self) -> anyhow::Result<Window> {
        Window::stroke(&self.capture, &self.resolved, self.foot_weight).with_context(|| self.file.clone())
    }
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
