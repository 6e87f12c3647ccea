//! Shear tests (shear box, annular or plate) → Mohr–Coulomb c, φ and Janosi–Hanamoto K
//! (paper eqs. 2–3; Janosi & Hanamoto 1961).
//!
//! ```text
//! τ = (c + σ tan φ) (1 − e^(−j/K)) + o_trial
//! ```
//! τ the shear stress [Pa], σ the normal stress of the row [Pa], j the shear displacement
//! from the trial's first row [m], o_trial the trial's zero offset (fitted). K belongs to the
//! area of the plate it was measured on (Godbole–Alcock, paper eq. 4): the caller states it.
//! Only rows of increasing displacement are fitted (a reversal is data, not mobilisation).
//! One normal stress fixes only τ_max = c + σ tan φ.

use anyhow::bail;
use serde::Serialize;

use super::fit::{self, Curve, Fit};
use super::lack_of_fit::{self, LackOfFit};
use super::plate::Options;
use super::table::Table;
use super::{Correlation, Estimate, ResidualStats, distinct, stderr};

/// One shear trial as acquired.
#[derive(Debug, Clone, PartialEq)]
pub struct ShearTrial {
    /// The file it came from.
    pub file: String,
    /// Its `trial` field.
    pub id: String,
    /// The line of its first row.
    pub line: usize,
    /// Normal stress [Pa], displacement [m], shear stress [Pa] per row, in file order.
    pub rows: Vec<(f64, f64, f64)>,
}

const COLUMNS: &str = "trial,normal_stress_pa,shear_displacement_m,shear_stress_pa";

/// The trials of a shear-test table, in order of first appearance.
pub fn read(table: &Table) -> anyhow::Result<Vec<ShearTrial>> {
    let trial = table.column("trial", COLUMNS)?;
    let s = table.column("normal_stress_pa", COLUMNS)?;
    let j = table.column("shear_displacement_m", COLUMNS)?;
    let t = table.column("shear_stress_pa", COLUMNS)?;
    let mut trials: Vec<ShearTrial> = Vec::new();
    let mut index = std::collections::HashMap::new();
    for (line, row) in table.rows() {
        let v = (
            table.positive(line, row, s)?,
            table.number(line, row, j)?,
            table.number(line, row, t)?,
        );
        let id = &row[trial];
        let known = index.get(id.as_str()).copied();
        if known.is_none() {
            index.insert(id.clone(), trials.len());
        }
        match known.map(|k| &mut trials[k]) {
            Some(t) => t.rows.push(v),
            None => trials.push(ShearTrial {
                file: table.file.clone(),
                id: id.clone(),
                line,
                rows: vec![v],
            }),
        }
    }
    Ok(trials)
}

/// A trial's loading rows: (σ, j from the first row, τ). The first row (j = 0, where the law
/// gives 0) is kept: it measures the trial's zero offset.
pub fn loading_branch(t: &ShearTrial) -> Vec<(f64, f64, f64)> {
    let (s0, j0, t0) = t.rows[0];
    let mut max = 0.0;
    let mut out = vec![(s0, 0.0, t0)];
    for &(s, j, tau) in &t.rows[1..] {
        if j - j0 > max {
            max = j - j0;
            out.push((s, max, tau));
        }
    }
    out
}

/// The shear law over every point, in the parameters the data pin best: θ = [τ_ref, tan φ, K]
/// with τ_max(σ) = τ_ref + (σ − σ_ref) tan φ, or [τ_ref, K] for one normal stress.
struct ShearCurve {
    /// (trial, σ, j, τ) per point.
    points: Vec<(usize, f64, f64, f64)>,
    trials: usize,
    split: bool,
    sigma_ref: f64,
}

impl Curve for ShearCurve {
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
        self.points[i].3
    }
    fn model(&self, th: &[f64], i: usize, g: &mut [f64]) -> f64 {
        let (_, s, j, _) = self.points[i];
        let last = self.dim() - 1;
        let k = th[last];
        let e = (-j / k).exp();
        let m = 1.0 - e;
        let ds = s - self.sigma_ref;
        let tmax = if self.split { th[0] + ds * th[1] } else { th[0] };
        g[0] = m;
        if self.split {
            g[1] = ds * m;
        }
        g[last] = -tmax * e * (j / k) / k;
        tmax * m
    }
}

/// The identification from shear tests.
#[derive(Debug, Clone, Serialize)]
pub struct ShearResult {
    /// cohesion_pa, friction_angle_deg, shear_modulus_k_m, then tau_max_pa at σ_ref.
    pub parameters: Vec<Estimate>,
    /// The normal stress at which τ_max is stated: the trials' mean [Pa].
    pub sigma_ref_pa: f64,
    /// The distinct normal stresses tested (trial means, within 2 %) [Pa].
    pub normal_stresses_pa: Vec<f64>,
    /// The area of the shear plate K belongs to [m²] (as given).
    pub plate_area_m2: f64,
    /// Correlation of the fitted parameters (c, tan φ, K or τ_max, K).
    pub correlation: Option<Correlation>,
    /// The residuals (shear stress, Pa).
    pub residuals: ResidualStats,
    /// The fitted zero offset of each trial [Pa].
    pub offsets_pa: Vec<(String, f64)>,
    /// The offsets larger than [`OFFSET_FLAG_FRACTION`](super::OFFSET_FLAG_FRACTION) of their
    /// trial's range of shear stress.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub offset_warnings: Vec<String>,
    /// The fit, for plots.
    #[serde(skip)]
    pub fit: Fit,
    /// (trial, σ, j, τ) of the fitted points, for plots.
    #[serde(skip)]
    pub points: Vec<(usize, f64, f64, f64)>,
    /// The trial-level lack-of-fit F-tests, where trials repeat a normal stress (`None`
    /// without repeats).
    pub lack_of_fit: Option<LackOfFit>,
}

/// Identifies c, φ and K from `trials` on a plate of `area` [m²].
pub fn identify(trials: &[ShearTrial], area: f64, opt: &Options) -> anyhow::Result<ShearResult> {
    let mut points = Vec::new();
    let mut sigmas = Vec::new();
    for (k, t) in trials.iter().enumerate() {
        let branch = loading_branch(t);
        if branch.len() < 3 {
            bail!(
                "{} line {}: trial `{}` has {} rows on its loading branch (its first row and the rows of increasing displacement; 3 or more are needed to fit it)",
                t.file,
                t.line,
                t.id,
                branch.len()
            );
        }
        sigmas.push(branch.iter().map(|p| p.0).sum::<f64>() / branch.len() as f64);
        points.extend(branch.into_iter().map(|(s, j, tau)| (k, s, j, tau)));
    }
    let stresses = distinct(sigmas.iter().copied(), 0.02);
    let sigma_ref = sigmas.iter().sum::<f64>() / sigmas.len() as f64;
    let mut curve = ShearCurve {
        points,
        trials: trials.len(),
        split: stresses.len() > 1,
        sigma_ref,
    };
    let mut fit = fit::huber_fit_noise(&curve, &start(&curve), opt.offsets, opt.noise)?;
    if curve.split && fit.cov.is_none() {
        curve.split = false;
        fit = fit::huber_fit_noise(&curve, &start(&curve), opt.offsets, opt.noise)?;
    }
    let profiles = profiles(&curve, &fit, opt)?;
    let (parameters, correlation) = estimates(&fit, &stresses, sigma_ref, curve.split, opt, &profiles);
    // The cluster `distinct` put the trial in: the largest representative not above it (each
    // is its cluster's smallest member).
    let group = |k: usize| stresses.iter().rposition(|s| *s <= sigmas[k]);
    let rows = lack_of_fit::rows(&fit, |i| {
        let p = &curve.points[i];
        Some((p.0, group(p.0)?, p.2))
    });
    // Each trial's range of the fitted law (outliers do not widen it).
    let ranges: Vec<f64> = (0..trials.len())
        .map(|k| {
            let of = curve.points.iter().zip(&fit.residuals).filter(|(p, _)| p.0 == k);
            super::range(of.map(|(p, r)| p.3 - r - fit.offsets.get(k).copied().unwrap_or(0.0)))
        })
        .collect();
    let offset_warnings = super::offset_warnings(
        trials
            .iter()
            .zip(&fit.offsets)
            .zip(&ranges)
            .map(|((t, o), r)| (t.id.as_str(), *o, super::fraction(*o, *r))),
        "Pa",
    );
    Ok(ShearResult {
        offset_warnings,
        lack_of_fit: lack_of_fit::tests(&rows, if curve.split { 2 } else { 1 }, opt.offsets),
        parameters,
        sigma_ref_pa: sigma_ref,
        normal_stresses_pa: stresses,
        plate_area_m2: area,
        correlation,
        residuals: ResidualStats::of(&fit, "Pa"),
        offsets_pa: trials
            .iter()
            .map(|t| t.id.clone())
            .zip(fit.offsets.iter().copied())
            .collect(),
        points: curve.points,
        fit,
    })
}

/// Starting values: τ_max of each trial as the mean of its last quarter, the Mohr–Coulomb
/// line through them, K where the mean trial reaches 63 % of its τ_max.
fn start(c: &ShearCurve) -> Vec<f64> {
    let mut by_trial: Vec<Vec<&(usize, f64, f64, f64)>> = vec![Vec::new(); c.trials];
    for p in &c.points {
        by_trial[p.0].push(p);
    }
    let mut per_trial: Vec<(f64, f64, f64)> = Vec::new(); // (σ, τ_max, K guess)
    for p in by_trial {
        let tail = &p[p.len() * 3 / 4..];
        let tmax = tail.iter().map(|p| p.3).sum::<f64>() / tail.len() as f64;
        let k = p
            .iter()
            .find(|q| q.3 >= 0.632 * tmax)
            .map_or(p[p.len() / 2].2, |q| q.2);
        per_trial.push((p[0].1, tmax, k.max(1e-6)));
    }
    let k = per_trial.iter().map(|q| q.2).sum::<f64>() / per_trial.len() as f64;
    let n = per_trial.len() as f64;
    let (ms, mt) = per_trial
        .iter()
        .fold((0.0, 0.0), |(a, b), q| (a + q.0 / n, b + q.1 / n));
    if !c.split {
        return vec![mt, k];
    }
    let (sst, sss) = per_trial.iter().fold((0.0, 0.0), |(a, b), q| {
        (a + (q.0 - ms) * (q.1 - mt), b + (q.0 - ms).powi(2))
    });
    let tan = if sss > 0.0 { (sst / sss).max(0.01) } else { 0.5 };
    vec![mt + tan * (c.sigma_ref - ms), tan, k]
}

/// The rows c of the profiled quantities cᵀθ: (c, tan φ, K, τ_max) of θ = [τ_ref, tan φ, K],
/// or (K, τ_max) of θ = [τ_ref, K].
fn combinations(split: bool, sigma_ref: f64) -> Vec<Vec<f64>> {
    if split {
        let rows = [
            [1.0, -sigma_ref, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
        ];
        rows.iter().map(|r| r.to_vec()).collect()
    } else {
        vec![vec![0.0, 1.0], vec![1.0, 0.0]]
    }
}

/// The profile intervals of [`combinations`] when `opt` asks for them (none otherwise).
fn profiles(curve: &ShearCurve, fit: &Fit, opt: &Options) -> anyhow::Result<Vec<[f64; 2]>> {
    if opt.interval == super::plate::Interval::Laplace {
        return Ok(Vec::new());
    }
    let rows = combinations(curve.split, curve.sigma_ref);
    super::profile::intervals(curve, fit, opt.noise, &rows)
}

/// The estimates and their verdicts: c = τ_ref − σ_ref tan φ, φ = atan(tan φ), K, and
/// τ_max(σ_ref) = τ_ref.
pub(super) fn estimates(
    fit: &Fit,
    stresses: &[f64],
    sigma_ref: f64,
    split: bool,
    opt: &Options,
    profiles: &[[f64; 2]],
) -> (Vec<Estimate>, Option<Correlation>) {
    let th = &fit.theta;
    let last = th.len() - 1;
    let raw_sd = |k: usize| stderr(fit.cov.as_ref().map(|c| c[(k, k)]));
    // The profiles of (c, tan φ, K, τ_max), or of (K, τ_max).
    let pr = |k: usize| profiles.get(if split { k } else { k - 2 }).copied();
    let k = Estimate::judged_in("shear_modulus_k_m", "m", th[last], raw_sd(last), pr(2), 0.0).positive();
    let tmax = Estimate::judged_in("tau_max_pa", "Pa", th[0], raw_sd(0), pr(3), 0.0).positive();
    if !split {
        let why = if stresses.len() == 1 {
            format!(
                "one normal stress ({:.0} Pa): only tau_max = c + sigma tan(phi) is determined; tests at two or more clearly different normal stresses separate c from phi",
                stresses[0]
            )
        } else {
            format!(
                "normal stresses too close to separate c from phi at all; only tau_max at {sigma_ref:.0} Pa is determined"
            )
        };
        let corr = fit
            .cov
            .as_ref()
            .map(|c| Correlation::of(&["tau_max_pa", "shear_modulus_k_m"], c));
        let c = Estimate::undetermined("cohesion_pa", "Pa", &why);
        let p = Estimate::undetermined("friction_angle_deg", "deg", &why);
        return (vec![c, p, k, tmax], corr);
    }
    // (c, tan φ, K) = L θ.
    let l = nalgebra::DMatrix::from_row_slice(3, 3, &[1.0, -sigma_ref, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    let cov = fit.cov.as_ref().map(|c| &l * c * l.transpose());
    let sd = |k: usize| stderr(cov.as_ref().map(|c| c[(k, k)]));
    let cohesion = th[0] - sigma_ref * th[1];
    let phi = th[1].atan().to_degrees();
    let sd_phi = (sd(1) / (1.0 + th[1] * th[1])).to_degrees();
    let mut c = Estimate::judged_in("cohesion_pa", "Pa", cohesion, sd(0), pr(0), th[0].abs()).non_negative();
    // φ's profile is tan φ's through atan: a profile interval is the same in any parametrization.
    let phi_profile = pr(1).map(|b| b.map(|t| if t.is_finite() { t.atan().to_degrees() } else { t }));
    let mut p = Estimate::judged_in("friction_angle_deg", "deg", phi, sd_phi, phi_profile, 0.0).positive();
    let corr = cov.map(|m| Correlation::of(&["cohesion_pa", "tan_phi", "shear_modulus_k_m"], &m));
    let r = corr
        .as_ref()
        .and_then(|m| m.get("cohesion_pa", "tan_phi"))
        .unwrap_or(f64::NAN);
    let span = stresses[stresses.len() - 1] / stresses[0];
    for e in [&mut c, &mut p] {
        if span < opt.min_span && !e.reason.contains(super::NOT_A_SOIL) {
            let why = format!(
                "normal stresses too close ({:.0} to {:.0} Pa, a span of {span:.2}x < {}x): corr(c, tan phi) = {r:.4}; only tau_max at {sigma_ref:.0} Pa is determined",
                stresses[0],
                stresses[stresses.len() - 1],
                opt.min_span
            );
            *e = e.clone().refuse(why);
        }
    }
    (vec![c, p, k, tmax], corr)
}

impl ShearResult {
    /// The result with θ and its covariance replaced (a bias correction): the estimates and
    /// verdicts follow them, the residuals are the fit's.
    pub fn with_fit(
        mut self,
        theta: Vec<f64>,
        cov: Option<nalgebra::DMatrix<f64>>,
        opt: &Options,
    ) -> ShearResult {
        self.fit.theta = theta;
        self.fit.cov = cov;
        let split = self.fit.theta.len() == 3;
        let (p, c) = estimates(
            &self.fit,
            &self.normal_stresses_pa,
            self.sigma_ref_pa,
            split,
            opt,
            &[],
        );
        self.parameters = p;
        self.correlation = c;
        self
    }

    /// The fitted law's shear stress [Pa] at normal stress `sigma` [Pa] and displacement `j`
    /// [m] (offsets excluded).
    pub fn model_stress(&self, sigma: f64, j: f64) -> f64 {
        let th = &self.fit.theta;
        let tmax = if th.len() == 3 {
            th[0] + (sigma - self.sigma_ref_pa) * th[1]
        } else {
            th[0]
        };
        tmax * (1.0 - (-j / th[th.len() - 1]).exp())
    }
}
