//! Plate-sinkage (bevameter) tests → Bekker k_c, k_φ, n (paper eq. 8; Bekker 1969).
//!
//! ```text
//! F = A (k_c / b + k_φ) zⁿ + o_trial
//! ```
//! F the plate force [N], A its area [m²], b the radius of a disc or the smaller side of a
//! rectangle [m] (as [`crate::terramech::bekker`] uses it), z the sinkage [m] measured from
//! the trial's first row (the plate resting on the surface), o_trial the load cell's zero
//! offset in that trial (fitted). Errors are taken to be in the force: the sinkage transducer
//! resolves micrometres while the force varies by percent.
//!
//! Only the loading branch is fitted: in file order, a row counts when its sinkage exceeds
//! every earlier one of its trial. Unloading, reloading below the previous maximum and holds
//! at one sinkage are data, but not of the virgin loading the law describes.
//!
//! With one plate size only k = k_c/b + k_φ and n are determined; close sizes leave k_c and
//! k_φ almost perfectly correlated (soil-contact.md, Identification).

use anyhow::bail;
use serde::Serialize;

mod estimates;

use estimates::{estimates, profiles};

use super::errors_in_variables::{XCurve, odr_fit};
use super::fit::{self, Curve, Fit};
use super::lack_of_fit::{self, LackOfFit};
use super::ordering;
use super::table::Table;
use super::{Correlation, Estimate, ResidualStats, distinct};

/// One plate trial as acquired.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateTrial {
    /// The file it came from.
    pub file: String,
    /// Its `trial` field.
    pub id: String,
    /// The line of its first row.
    pub line: usize,
    /// Bekker width b [m]: a disc's radius, a rectangle's smaller side.
    pub b: f64,
    /// Plate area [m²].
    pub area: f64,
    /// Sinkage readings [m], in file order.
    pub sinkage: Vec<f64>,
    /// Force readings [N], in file order.
    pub force: Vec<f64>,
    /// Every row is loading (a servo's monotone press, measured with noise): fit them all
    /// rather than the rows of record sinkage, which would pick the noise's upward jumps.
    pub all_loading: bool,
}

const COLUMNS: &str =
    "trial,plate_diameter_m,sinkage_m,force_n (or plate_width_m,plate_length_m for a rectangle)";

/// The trials of a plate-test table, in order of first appearance.
pub fn read(table: &Table) -> anyhow::Result<Vec<PlateTrial>> {
    let trial = table.column("trial", COLUMNS)?;
    let z = table.column("sinkage_m", COLUMNS)?;
    let f = table.column("force_n", COLUMNS)?;
    let disc = table.has("plate_diameter_m");
    let (g1, g2) = if disc {
        (table.column("plate_diameter_m", COLUMNS)?, None)
    } else {
        let w = table.column("plate_width_m", COLUMNS)?;
        (w, Some(table.column("plate_length_m", COLUMNS)?))
    };
    let mut trials: Vec<PlateTrial> = Vec::new();
    let mut index = std::collections::HashMap::new();
    for (line, row) in table.rows() {
        let (b, area) = match g2 {
            None => {
                let d = table.positive(line, row, g1)?;
                (d / 2.0, std::f64::consts::PI * d * d / 4.0)
            }
            Some(g2) => {
                let (w, l) = (table.positive(line, row, g1)?, table.positive(line, row, g2)?);
                (w.min(l), w * l)
            }
        };
        let (zv, fv) = (table.number(line, row, z)?, table.number(line, row, f)?);
        let id = &row[trial];
        let known = index.get(id.as_str()).copied();
        if known.is_none() {
            index.insert(id.clone(), trials.len());
        }
        match known.map(|k| &mut trials[k]) {
            Some(t) if t.b != b || t.area != area => bail!(
                "{} line {line}: trial `{id}` changes its plate (b = {} m here, {} m from line {})",
                table.file,
                b,
                t.b,
                t.line
            ),
            Some(t) => {
                t.sinkage.push(zv);
                t.force.push(fv);
            }
            None => trials.push(PlateTrial {
                file: table.file.clone(),
                id: id.clone(),
                line,
                b,
                area,
                sinkage: vec![zv],
                force: vec![fv],
                all_loading: false,
            }),
        }
    }
    Ok(trials)
}

/// Where a trial's sinkages are measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Datum {
    /// The trial's first row: the plate rests unloaded on the surface there (z = 0, where the
    /// law gives no force), and a transducer's zero is removed.
    #[default]
    FirstRow,
    /// As given: the depth below the undisturbed surface, the first row possibly already
    /// loaded (a campaign logged from its first load step). Re-zeroing such data on its first
    /// row shifts every sinkage by the first one and biases n (by +0.04 with offsets, −0.04
    /// without, on plates of 50–200 mm loaded from 0.5 mm: tests/identify.rs).
    AsGiven,
}

/// A trial's virgin-loading rows: (sinkage [m], force [N]), the rows whose sinkage exceeds
/// every earlier one, measured from `datum`. The first row is kept: with the first-row datum
/// (z = 0, where the law gives 0) it measures the trial's zero offset.
pub fn loading_branch(t: &PlateTrial, datum: Datum) -> Vec<(f64, f64)> {
    let z0 = match datum {
        Datum::FirstRow => t.sinkage[0],
        Datum::AsGiven => 0.0,
    };
    let mut max = t.sinkage[0] - z0;
    let mut out = vec![(max, t.force[0])];
    for (&z, &f) in t.sinkage.iter().zip(&t.force).skip(1) {
        let z = z - z0;
        if z > max {
            out.push((z, f));
            max = z;
        }
    }
    out
}

/// The plate law over every loading point, in the parameters the data pin best:
/// θ = [k_eq, k_c, n] with k(b) = k_eq + k_c (1/b − 1/b_ref), or [k_eq, n] for one size
/// (k_eq = k_c/b_ref + k_φ, so its variance needs no cancelling terms).
struct PlateCurve {
    /// (trial, b, area, z, F) per point.
    points: Vec<(usize, f64, f64, f64, f64)>,
    trials: usize,
    split: bool,
    b_ref: f64,
}

impl Curve for PlateCurve {
    fn dim(&self) -> usize {
        if self.split { 3 } else { 2 }
    }
    fn count(&self) -> usize {
        self.points.len()
    }
    fn trials(&self) -> usize {
        self.trials
    }
    fn trial(&self, i: usize) -> usize {
        self.points[i].0
    }
    fn observed(&self, i: usize) -> f64 {
        self.points[i].4
    }
    fn model(&self, th: &[f64], i: usize, g: &mut [f64]) -> f64 {
        self.model_x(th, i, self.points[i].3, g)
    }
}

impl XCurve for PlateCurve {
    fn x(&self, i: usize) -> f64 {
        self.points[i].3
    }
    fn set_x(&mut self, i: usize, x: f64) {
        self.points[i].3 = x;
    }
    fn model_x(&self, th: &[f64], i: usize, z: f64, g: &mut [f64]) -> f64 {
        let (_, b, a, _, _) = self.points[i];
        let last = self.dim() - 1;
        let zn = if z > 0.0 { z.powf(th[last]) } else { 0.0 };
        let w = 1.0 / b - 1.0 / self.b_ref;
        let k = if self.split { th[0] + th[1] * w } else { th[0] };
        g[0] = a * zn;
        if self.split {
            g[1] = a * zn * w;
        }
        g[last] = if z > 0.0 { a * k * zn * z.ln() } else { 0.0 };
        a * k * zn
    }
}

/// One trial in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialSummary {
    /// File and trial id.
    pub file: String,
    /// The `trial` field.
    pub trial: String,
    /// Bekker width b [m].
    pub b_m: f64,
    /// Plate area [m²].
    pub area_m2: f64,
    /// Rows on the loading branch (fitted).
    pub loading_points: usize,
    /// Rows not on it (unloading, reloading, holds).
    pub other_points: usize,
    /// The fitted zero offset [N].
    pub offset_n: f64,
    /// Its size over the range of the fitted law's force over the trial's rows; above
    /// [`OFFSET_FLAG_FRACTION`](super::OFFSET_FLAG_FRACTION) it is flagged.
    pub offset_fraction: f64,
}

/// The identification from plate tests.
#[derive(Debug, Clone, Serialize)]
pub struct PlateResult {
    /// k_c, k_φ, n, then k_eq = k_c/b_ref + k_φ (the combination every plate pins).
    pub parameters: Vec<Estimate>,
    /// The b at which k_eq is stated: the geometric mean of the plate sizes [m].
    pub b_ref_m: f64,
    /// The distinct Bekker widths b tested [m].
    pub plate_b_m: Vec<f64>,
    /// Correlation of the fitted parameters.
    pub correlation: Option<Correlation>,
    /// The residuals (force, N).
    pub residuals: ResidualStats,
    /// Per trial.
    pub trials: Vec<TrialSummary>,
    /// The fit, for plots.
    #[serde(skip)]
    pub fit: Fit,
    /// (trial, z, F) of the fitted points, for plots.
    #[serde(skip)]
    pub points: Vec<(usize, f64, f64)>,
    /// Pairs of plate sizes whose pressures at equal sinkage no positive k_c, k_φ can give
    /// (the lack-of-fit verdict: no record is written unless it is accepted).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub misordered: Vec<ordering::Misordered>,
    /// The trial-level lack-of-fit F-tests, where trials repeat a plate size (`None`
    /// without repeats).
    pub lack_of_fit: Option<LackOfFit>,
}

/// Options of the identification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The smallest ratio of largest to smallest plate b (or normal stress) that may separate
    /// k_c from k_φ (or c from φ); Bekker's method uses sizes 1.5–2× apart or more.
    pub min_span: f64,
    /// Fit a zero offset per trial.
    pub offsets: bool,
    /// Where the sinkages are measured from.
    pub datum: Datum,
    /// How the errors' spread grows with the force (shear stress).
    pub noise: fit::Noise,
    /// Every row of a trial is on its loading branch, at its sinkage as given (digitized or
    /// pre-sorted data, whose order is not the order acquired).
    pub unordered: bool,
    /// The sinkages' reading error, 1σ [m]: above 0, the fit is errors-in-variables
    /// ([`super::errors_in_variables`]).
    pub sinkage_sd: f64,
    /// Which 95 % intervals are stated.
    pub interval: Interval,
}

/// Which 95 % intervals a fit states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Interval {
    /// ±1.96 of the sandwich's (HC3) standard error: robust to a wrong error model, symmetric.
    #[default]
    Laplace,
    /// The profile likelihood's ([`super::profile`]): follows the fit's objective where it is
    /// not quadratic (few rows, n near its bounds), trusts the error model.
    Profile,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            min_span: 1.5,
            offsets: true,
            datum: Datum::FirstRow,
            noise: fit::Noise::Additive,
            unordered: false,
            sinkage_sd: 0.0,
            interval: Interval::Laplace,
        }
    }
}

/// Identifies k_c, k_φ and n from `trials`.
pub fn identify(trials: &[PlateTrial], opt: &Options) -> anyhow::Result<PlateResult> {
    let mut points = Vec::new();
    let mut summaries = Vec::new();
    for (k, t) in trials.iter().enumerate() {
        let branch = if t.all_loading || opt.unordered {
            t.sinkage.iter().copied().zip(t.force.iter().copied()).collect()
        } else {
            loading_branch(t, opt.datum)
        };
        if branch.len() < 3 {
            bail!(
                "{} line {}: trial `{}` has {} rows on its loading branch (its first row and the rows of increasing sinkage; 3 or more are needed to fit it)",
                t.file,
                t.line,
                t.id,
                branch.len()
            );
        }
        summaries.push(TrialSummary {
            file: t.file.clone(),
            trial: t.id.clone(),
            b_m: t.b,
            area_m2: t.area,
            loading_points: branch.len(),
            other_points: t.sinkage.len() - branch.len(),
            offset_n: 0.0,
            offset_fraction: 0.0,
        });
        points.extend(branch.into_iter().map(|(z, f)| (k, t.b, t.area, z, f)));
    }
    let sizes = distinct(trials.iter().map(|t| t.b), 1e-9);
    let b_ref = (sizes.iter().map(|b| b.ln()).sum::<f64>() / sizes.len() as f64).exp();
    let mut curve = PlateCurve {
        points,
        trials: trials.len(),
        split: sizes.len() > 1,
        b_ref,
    };
    let mut fit = plate_fit(&mut curve, opt)?;
    if curve.split && fit.cov.is_none() {
        // Sizes so close that the split is singular: fit what the data pin.
        curve.split = false;
        fit = plate_fit(&mut curve, opt)?;
    }
    set_offsets(&mut summaries, &curve, &fit);
    let profiles = profiles(&curve, &fit, b_ref, opt)?;
    let (parameters, correlation) = estimates(&fit, &sizes, b_ref, opt, &profiles);
    // The pressures at equal sinkage, tared by the fitted offsets.
    let offset = |k: usize| fit.offsets.get(k).copied().unwrap_or(0.0);
    let pressures: Vec<(f64, f64, f64)> = curve
        .points
        .iter()
        .map(|&(k, b, a, z, f)| (b, z, (f - offset(k)) / a))
        .collect();
    let group = |b: f64| sizes.iter().position(|s| (s - b).abs() <= 1e-9 * b);
    let rows = lack_of_fit::rows(&fit, |i| {
        let p = &curve.points[i];
        Some((p.0, group(p.1)?, p.3))
    });
    Ok(PlateResult {
        parameters,
        misordered: ordering::misordered(&pressures, &sizes, fit.theta[fit.theta.len() - 1]),
        lack_of_fit: lack_of_fit::tests(&rows, if curve.split { 2 } else { 1 }, opt.offsets),
        b_ref_m: b_ref,
        plate_b_m: sizes,
        correlation,
        residuals: ResidualStats::of(&fit, "N"),
        trials: summaries,
        points: curve.points.iter().map(|p| (p.0, p.3, p.4)).collect(),
        fit,
    })
}

/// The robust fit of `curve` under `opt`'s error model, errors-in-variables when the
/// sinkages have a reading error.
fn plate_fit(curve: &mut PlateCurve, opt: &Options) -> Result<Fit, fit::FitError> {
    let theta0 = start(curve);
    if !(opt.sinkage_sd >= 0.0 && opt.sinkage_sd.is_finite()) {
        return Err(fit::FitError::NotFinite);
    }
    if opt.sinkage_sd > 0.0 {
        odr_fit(curve, &theta0, opt.offsets, opt.noise, opt.sinkage_sd)
    } else {
        fit::huber_fit_noise(curve, &theta0, opt.offsets, opt.noise)
    }
}

/// Each trial's fitted offset, and its size against the range of the fitted law over the
/// trial (outliers do not widen it).
fn set_offsets(summaries: &mut [TrialSummary], curve: &PlateCurve, fit: &Fit) {
    for (k, s) in summaries.iter_mut().enumerate() {
        s.offset_n = fit.offsets.get(k).copied().unwrap_or(0.0);
        let of = curve.points.iter().zip(&fit.residuals).filter(|(p, _)| p.0 == k);
        let law = super::range(of.map(|(p, r)| p.4 - r - s.offset_n));
        s.offset_fraction = super::fraction(s.offset_n, law);
    }
}

/// Starting values: n from a log–log line through every point of positive sinkage and force,
/// then the moduli by linear least squares at that n.
fn start(c: &PlateCurve) -> Vec<f64> {
    let logs: Vec<(f64, f64)> = c
        .points
        .iter()
        .filter(|p| p.3 > 0.0 && p.4 > 0.0)
        .map(|&(_, _, a, z, f)| (z.ln(), (f / a).ln()))
        .collect();
    let n = slope(&logs)
        .filter(|n| n.is_finite() && *n > 0.05 && *n < 5.0)
        .unwrap_or(1.0);
    // F/A = k_eq zⁿ + k_c w zⁿ: the 2 × 2 normal equations (1 × 1 for one size).
    let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(_, b, a, z, f) in &c.points {
        let zn = if z > 0.0 { z.powf(n) } else { 0.0 };
        let (u, v, y) = (zn, zn * (1.0 / b - 1.0 / c.b_ref), f / a);
        (s11, s12, s22, r1, r2) = (s11 + u * u, s12 + u * v, s22 + v * v, r1 + u * y, r2 + v * y);
    }
    let det = s11 * s22 - s12 * s12;
    match (c.split, det.abs() > 1e-9 * s11 * s22) {
        (true, true) => vec![(r1 * s22 - r2 * s12) / det, (s11 * r2 - s12 * r1) / det, n],
        (true, false) => vec![r1 / s11, 0.0, n],
        (false, _) => vec![r1 / s11, n],
    }
}

/// The least-squares slope of (x, y).
fn slope(xy: &[(f64, f64)]) -> Option<f64> {
    let n = xy.len() as f64;
    let (mx, my) = xy.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (sxy, sxx) = xy.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mx) * (p.1 - my), b + (p.0 - mx).powi(2))
    });
    (sxx > 0.0).then(|| sxy / sxx)
}

impl PlateResult {
    /// The result with θ and its covariance replaced (a bias correction): the estimates and
    /// verdicts follow them, the residuals are the fit's.
    pub fn with_fit(
        mut self,
        theta: Vec<f64>,
        cov: Option<nalgebra::DMatrix<f64>>,
        opt: &Options,
    ) -> PlateResult {
        self.fit.theta = theta;
        self.fit.cov = cov;
        let (p, c) = estimates(&self.fit, &self.plate_b_m, self.b_ref_m, opt, &[]);
        self.parameters = p;
        self.correlation = c;
        self
    }

    /// The trials' fitted offsets larger than [`OFFSET_FLAG_FRACTION`](super::OFFSET_FLAG_FRACTION)
    /// of the range their fitted law spans, as lines.
    pub fn offset_warnings(&self) -> Vec<String> {
        let trials = self.trials.iter();
        super::offset_warnings(
            trials.map(|t| (t.trial.as_str(), t.offset_n, t.offset_fraction)),
            "N",
        )
    }

    /// The fitted law's force [N] on a plate of width `b` [m] and area `area` [m²] at sinkage
    /// `z` [m] (offsets excluded).
    pub fn model_force(&self, b: f64, area: f64, z: f64) -> f64 {
        let th = &self.fit.theta;
        let k = if th.len() == 3 {
            th[0] + th[1] * (1.0 / b - 1.0 / self.b_ref_m)
        } else {
            th[0]
        };
        area * k * z.max(0.0).powf(th[th.len() - 1])
    }
}
