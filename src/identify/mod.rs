//! Soil identification from measurements (issue 15): Bekker k_c, k_φ, n from plate-sinkage
//! (bevameter) tests and Mohr–Coulomb c, φ with Janosi–Hanamoto K from shear tests, each
//! with a standard error, the correlation matrix and a verdict on whether the data identify
//! it. Pure functions of the parsed data; the CSV reading is in [`table`], the command in
//! `cli::identify`.
//!
//! Identified means: the parameter's 95 % interval (±1.96 standard errors) is narrower than
//! its value (the data fix its sign and its size to within a factor of about two), or
//! narrower than 5 % of the scale the data set for it (a value pinned near zero, as the
//! cohesion of a dry sand). With `--interval profile` ([`profile`]) the interval is the
//! profile likelihood's, and the same rule reads: it lies within a factor of two of the value
//! (the symmetric rule's meaning), or is narrower than 10 % of that scale; both ends finite
//! and the value inside it. A parameter the data cannot separate from another (one plate
//! size, one normal stress) is not identifiable whatever its interval; the combination the
//! data do pin is reported instead.
//!
//! [`online`] is the on-line estimator that a run's `[estimator]` puts in the loop: it
//! observes the run through the simulator's `StepObserver`.

pub mod errors_in_variables;
pub mod fit;
pub mod lack_of_fit;
pub mod online;
pub mod ordering;
pub mod plate;
pub mod plots;
pub mod profile;
pub mod record;
pub mod rig;
pub mod shear;
pub mod synthetic;
pub mod table;

use serde::Serialize;

use crate::terramech::Soil;

/// How a verdict says that a fit needs a value no soil has (no record is written).
pub const NOT_A_SOIL: &str = ": not a soil";

/// A standard error from a variance; a missing, negative or non-finite one is infinite (not
/// determined), never zero.
pub fn stderr(var: Option<f64>) -> f64 {
    match var {
        Some(v) if v.is_finite() && v >= 0.0 => v.sqrt(),
        _ => f64::INFINITY,
    }
}

pub use crate::readings::Z95;

/// One identified quantity, in the units of the soil database.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// The soil database's field name (`kc`, `friction_angle_deg`, …), or the name of a
    /// combination (`k_eq`, `tau_max_pa`).
    pub name: String,
    /// Unit, as the database states it.
    pub unit: String,
    /// The fitted value (`None` where the fit could not give one).
    pub value: Option<f64>,
    /// Its standard error (`None` where the data do not determine it).
    pub stderr: Option<f64>,
    /// Its 95 % profile-likelihood interval [lo, hi] when asked for (`--interval profile`,
    /// [`profile`]): the interval stated in place of ±1.96 σ; a side the data do not bound
    /// at ±∞ (written as null).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile_interval: Option<[f64; 2]>,
    /// Whether the data identify it.
    pub identifiable: bool,
    /// Why (or why not), in words.
    pub reason: String,
}

impl Estimate {
    /// A value with its standard error, judged by the rule of the module: identified when
    /// 1.96 σ < max(|value|, 0.05 `scale`); `scale` is 0 for a quantity that cannot be zero.
    pub fn judged(name: &str, unit: &str, value: f64, stderr: f64, scale: f64) -> Estimate {
        Estimate::judged_in(name, unit, value, stderr, None, scale)
    }

    /// [`Estimate::judged`], on the profile interval `profile` when there is one (see
    /// [`profile_verdict`]).
    pub fn judged_in(
        name: &str,
        unit: &str,
        value: f64,
        stderr: f64,
        profile: Option<[f64; 2]>,
        scale: f64,
    ) -> Estimate {
        let (identifiable, reason) = match profile {
            Some(bounds) => profile_verdict(value, bounds, scale),
            None => laplace_verdict(value, stderr, scale),
        };
        Estimate {
            name: name.into(),
            unit: unit.into(),
            value: Some(value),
            stderr: Some(stderr),
            profile_interval: profile,
            identifiable,
            reason,
        }
    }

    /// A quantity the data do not determine at all, for `why`.
    pub fn undetermined(name: &str, unit: &str, why: &str) -> Estimate {
        Estimate {
            name: name.into(),
            unit: unit.into(),
            value: None,
            stderr: None,
            profile_interval: None,
            identifiable: false,
            reason: why.into(),
        }
    }

    /// Refused as not a soil unless its value is > 0 (n, K, φ, k_eq, τ_max).
    pub fn positive(self) -> Estimate {
        match self.value {
            Some(v) if v.is_nan() || v <= 0.0 => {
                let why = format!(
                    "the fit gives {} = {}, which must be > 0{NOT_A_SOIL}",
                    self.name,
                    short(v)
                );
                self.refuse(why)
            }
            _ => self,
        }
    }

    /// Refused as not a soil when its value and its whole 95 % interval are below zero (k_c,
    /// k_φ, c; a profile interval open below counts); a negative value whose interval reaches
    /// zero is consistent with zero.
    pub fn non_negative(self) -> Estimate {
        let top = self
            .profile_interval
            .map(|[_, hi]| hi)
            .or(self.interval().map(|[_, hi]| hi));
        match (self.value, top) {
            (Some(v), Some(hi)) if v < 0.0 && hi < 0.0 => {
                let why = format!(
                    "the fit needs {} = {} < 0 (its 95 % interval lies below zero){NOT_A_SOIL}",
                    self.name,
                    short(v)
                );
                self.refuse(why)
            }
            _ => self,
        }
    }

    /// The 95 % interval, when there is one with finite ends: the profile interval when it
    /// was asked for, else ±1.96 σ.
    pub fn interval(&self) -> Option<[f64; 2]> {
        if let Some([lo, hi]) = self.profile_interval {
            return (lo.is_finite() && hi.is_finite()).then_some([lo, hi]);
        }
        let (v, s) = (self.value?, self.stderr?);
        s.is_finite().then_some([v - Z95 * s, v + Z95 * s])
    }

    /// Marks it not identifiable for `why`, keeping the numbers.
    pub fn refuse(mut self, why: String) -> Estimate {
        self.identifiable = false;
        self.reason = why;
        self
    }
}

/// The rule of the module on ±1.96 σ: identified when 1.96 σ < max(|value|, 0.05 `scale`).
fn laplace_verdict(value: f64, stderr: f64, scale: f64) -> (bool, String) {
    let half = Z95 * stderr;
    if !half.is_finite() {
        (
            false,
            "the data do not determine it (its standard error is not finite)".to_string(),
        )
    } else if half < value.abs() {
        (
            true,
            format!("95 % interval ±{} is narrower than the value", short(half)),
        )
    } else if half < 0.05 * scale {
        (
            true,
            format!(
                "pinned near zero: 95 % interval ±{} is under 5 % of the data's scale {}",
                short(half),
                short(scale)
            ),
        )
    } else {
        (
            false,
            format!(
                "95 % interval ±{} is wider than the value {}",
                short(half),
                short(value)
            ),
        )
    }
}

/// The rule of the module on a profile interval [lo, hi]: identified when it lies within
/// (0, 2 value) (or (2 value, 0)): the data fix the sign and the size to a factor of two, as
/// 1.96 σ < |value| does for a symmetric one; or when it is narrower than 10 % of `scale` (a
/// value pinned near zero). Never with an open end, nor when it does not hold the value (the
/// robust fit's, which outliers can put outside the likelihood's interval).
fn profile_verdict(value: f64, [lo, hi]: [f64; 2], scale: f64) -> (bool, String) {
    let says = format!("95 % profile interval [{}, {}]", short(lo), short(hi));
    if !(lo.is_finite() && hi.is_finite()) {
        (false, format!("the data do not bound it: {says}"))
    } else if !(lo <= value && value <= hi) {
        let why = format!(
            "the robust fit's {} lies outside the least-squares likelihood's {says}: outliers the likelihood does not model (see the residuals; --interval laplace is robust to them)",
            short(value)
        );
        (false, why)
    } else if (lo > 0.0 && hi < 2.0 * value) || (hi < 0.0 && lo > 2.0 * value) {
        (true, format!("{says} lies within a factor of two of the value"))
    } else if hi - lo < 0.1 * scale {
        let why = format!(
            "pinned near zero: {says} is narrower than 10 % of the data's scale {}",
            short(scale)
        );
        (true, why)
    } else {
        (
            false,
            format!(
                "{says} is wider than a factor of two of the value {}",
                short(value)
            ),
        )
    }
}

/// Four significant figures.
pub fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    if v.abs() >= 1e7 || v.abs() < 1e-4 {
        format!("{v:.3e}")
    } else {
        format!("{v:.digits$}")
    }
}

/// The residuals of a fit, summarised.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResidualStats {
    /// Points fitted.
    pub points: usize,
    /// Root mean square residual, in the observed quantity's unit.
    pub rms: f64,
    /// The robust scale (1.4826 × median |r|) the Huber loss used.
    pub robust_scale: f64,
    /// Points beyond ±1.345 robust scales, down-weighted by the loss.
    pub downweighted: usize,
    /// Points beyond ±4 robust scales: likely outliers.
    pub beyond_4_scales: usize,
    /// The unit of the residuals.
    pub unit: String,
    /// The error model's exponent p, σᵢ ∝ |fᵢ|^p, when it is not additive (`--noise`); the
    /// robust scale and the counts are then of the standardized residuals.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_power: Option<f64>,
}

impl ResidualStats {
    /// The statistics of `fit`'s residuals, in `unit`.
    pub fn of(fit: &fit::Fit, unit: &str) -> ResidualStats {
        let r = &fit.residuals;
        let e = fit.standardized();
        ResidualStats {
            points: r.len(),
            rms: (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt(),
            robust_scale: fit.scale,
            downweighted: fit.downweighted,
            beyond_4_scales: e.iter().filter(|v| v.abs() > 4.0 * fit.scale).count(),
            unit: unit.into(),
            noise_power: (!fit.spread.is_empty()).then_some(fit.power),
        }
    }
}

/// A correlation matrix with its parameters' names.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correlation {
    /// Row and column names.
    pub names: Vec<String>,
    /// The matrix, row by row.
    pub matrix: Vec<Vec<f64>>,
}

impl Correlation {
    /// From a covariance of parameters named `names`.
    pub fn of(names: &[&str], cov: &nalgebra::DMatrix<f64>) -> Correlation {
        let (_, c) = fit::correlation(cov);
        Correlation {
            names: names.iter().map(|s| s.to_string()).collect(),
            matrix: (0..c.nrows())
                .map(|i| c.row(i).iter().copied().collect())
                .collect(),
        }
    }

    /// The correlation of `a` and `b`.
    pub fn get(&self, a: &str, b: &str) -> Option<f64> {
        let i = self.names.iter().position(|n| n == a)?;
        let j = self.names.iter().position(|n| n == b)?;
        Some(self.matrix[i][j])
    }
}

/// A fitted zero offset larger than this fraction of its trial's range of force (stress) is
/// flagged: an offset that size is a tare or a contact point the data should show, not
/// something to absorb silently (issue 28).
pub const OFFSET_FLAG_FRACTION: f64 = 0.1;

/// The range (largest − smallest) of `v`; 0 when empty.
pub fn range(v: impl IntoIterator<Item = f64>) -> f64 {
    let (lo, hi) = v
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
            (l.min(x), h.max(x))
        });
    if hi >= lo { hi - lo } else { 0.0 }
}

/// |offset| / range: 0 for no offset, infinite for an offset on a trial whose fitted law does
/// not change.
pub fn fraction(offset: f64, range: f64) -> f64 {
    match (offset == 0.0, range > 0.0) {
        (true, _) => 0.0,
        (false, true) => offset.abs() / range,
        (false, false) => f64::INFINITY,
    }
}

/// The warnings of offsets larger than [`OFFSET_FLAG_FRACTION`] of their trial's range:
/// (trial, offset, its fraction, unit).
pub fn offset_warnings<'a>(
    offsets: impl IntoIterator<Item = (&'a str, f64, f64)>,
    unit: &str,
) -> Vec<String> {
    offsets
        .into_iter()
        .filter(|o| o.2 > OFFSET_FLAG_FRACTION)
        .map(|(trial, offset, fraction)| {
            format!(
                "trial `{trial}`: its fitted zero offset, {offset:.4} {unit}, is {:.0} % of the trial's range (more than {:.0} %): a tare, or a first contact, that large should be checked, not absorbed",
                100.0 * fraction,
                100.0 * OFFSET_FLAG_FRACTION
            )
        })
        .collect()
}

/// The distinct values of `v` (within a relative `tol`), sorted.
pub fn distinct(v: impl IntoIterator<Item = f64>, tol: f64) -> Vec<f64> {
    let mut all: Vec<f64> = v.into_iter().collect();
    all.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::new();
    for x in all {
        if out
            .last()
            .is_none_or(|&l| (x - l).abs() > tol * l.abs().max(x.abs()))
        {
            out.push(x);
        }
    }
    out
}

/// Sets the Bekker moduli and n of `s` from a plate fit's θ ([k_eq, n], split as in `s`, or
/// [k_eq, k_c, n]) at `b_ref` [m].
pub fn bekker_soil(s: &mut Soil, th: &[f64], b_ref: f64) {
    let n = th[th.len() - 1];
    if th.len() == 3 {
        s.k_c = th[1];
        s.k_phi = th[0] - th[1] / b_ref;
    } else {
        let f = (s.k_c / b_ref) / (s.k_c / b_ref + s.k_phi);
        s.k_c = f * th[0] * b_ref;
        s.k_phi = (1.0 - f) * th[0];
    }
    s.n = n;
}

/// Sets c, φ and K of `s` from a stroke or shear fit's θ ([τ_max, K] with the φ of `s`, or
/// [τ_ref, tan φ, K]) at normal stress `sigma_ref` [Pa], K on a plate of `area` [m²]; the
/// adhesion c_a keeps its proportion to c (it may not exceed c).
pub fn shear_soil(s: &mut Soil, th: &[f64], sigma_ref: f64, area: f64) {
    let tan = if th.len() == 3 {
        th[1]
    } else {
        s.friction_angle.tan()
    };
    let c = th[0] - sigma_ref * tan;
    if s.cohesion > 0.0 {
        s.adhesion *= c.max(0.0) / s.cohesion;
    }
    s.friction_angle = tan.atan();
    s.cohesion = c;
    s.shear_modulus_ref = th[th.len() - 1];
    s.shear_ref_area = area;
}

/// Everything identified from one set of files.
#[derive(Debug, Clone, Serialize)]
pub struct Identified {
    /// The input files.
    pub files: Vec<String>,
    /// From the plate tests.
    pub plate: Option<plate::PlateResult>,
    /// From the shear tests (or the recordings' strokes).
    pub shear: Option<shear::ShearResult>,
    /// From recordings: their strokes, what was left out and the bias corrected.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rig: Option<rig::RigReport>,
}

impl Identified {
    fn estimates(&self) -> impl Iterator<Item = &Estimate> {
        let p = self.plate.iter().flat_map(|r| &r.parameters);
        p.chain(self.shear.iter().flat_map(|r| &r.parameters))
    }

    fn estimate(&self, name: &str) -> Option<&Estimate> {
        self.estimates().find(|e| e.name == name)
    }

    /// The evidence that the law does not describe the data: plate sizes whose pressures at
    /// equal sinkage no positive moduli give, and the trial-level F-tests that reject it.
    pub fn lack_of_fit(&self) -> Vec<String> {
        let ordering = self
            .plate
            .iter()
            .flat_map(|p| p.misordered.iter().map(|m| m.describe()));
        let plate = self
            .plate
            .iter()
            .filter_map(|p| p.lack_of_fit.as_ref()?.describe("plate sizes"));
        let shear = self
            .shear
            .iter()
            .filter_map(|s| s.lack_of_fit.as_ref()?.describe("normal stresses"));
        ordering.chain(plate).chain(shear).collect()
    }

    /// The fitted zero offsets larger than [`OFFSET_FLAG_FRACTION`]
    /// of their trial's range, as lines.
    pub fn offset_warnings(&self) -> Vec<String> {
        let plate = self.plate.iter().flat_map(|p| p.offset_warnings());
        plate
            .chain(self.shear.iter().flat_map(|s| s.offset_warnings.clone()))
            .collect()
    }

    /// The verdicts that make the fit not a soil (a negative modulus, φ ≤ 0, …), as lines.
    pub fn not_a_soil(&self) -> Vec<String> {
        self.estimates()
            .filter(|e| e.reason.contains(NOT_A_SOIL))
            .map(|e| format!("{}: {}", e.name, e.reason))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The symmetric rule's verdicts are unchanged by the profile's (the same strings).
    #[test]
    fn the_sandwich_verdicts_read_as_before() {
        let e = Estimate::judged("n", "-", 1.0, 0.1, 0.0);
        assert!(e.identifiable);
        assert_eq!(e.reason, "95 % interval ±0.1960 is narrower than the value");
        let e = Estimate::judged("kc", "N/m^(n+1)", 10.0, 100.0, 1e6);
        assert_eq!(
            e.reason,
            "pinned near zero: 95 % interval ±196.0 is under 5 % of the data's scale 1000000"
        );
        let e = Estimate::judged("kc", "N/m^(n+1)", 10.0, 100.0, 0.0);
        assert!(!e.identifiable && e.reason.contains("is wider than the value 10.00"));
    }

    // A profile interval is judged as the symmetric rule means it: within a factor of two of
    // the value, both ends finite, the value inside. Catches "excludes zero" in place of the
    // factor of two, an open end taken as bounded, and a value outside left unsaid.
    #[test]
    fn a_profile_interval_is_judged_on_a_factor_of_two() {
        let judged = |b: [f64; 2]| Estimate::judged_in("n", "-", 0.9, 0.1, Some(b), 0.0);
        assert!(judged([0.6, 1.5]).identifiable);
        assert!(judged([-1.5, -0.6]).reason.contains("lies outside"));
        assert!(!judged([0.02, 3.5]).identifiable, "sign fixed, size not");
        assert!(!judged([0.6, f64::INFINITY]).identifiable);
        assert!(judged([0.95, 1.2]).reason.contains("lies outside"));
        let e = Estimate::judged_in("kc", "N", -800.0, 100.0, Some([-1500.0, -500.0]), 0.0);
        assert!(e.identifiable, "{}", e.reason);
    }

    // A quantity whose profile interval lies below zero, open below, is no soil, as its
    // symmetric interval below zero is; one whose robust value is positive is not called so.
    #[test]
    fn an_open_profile_below_zero_is_not_a_soil() {
        let open = [f64::NEG_INFINITY, -300.0];
        let e = Estimate::judged_in("kc", "N/m^(n+1)", -800.0, 100.0, Some(open), 0.0).non_negative();
        assert!(e.reason.contains(NOT_A_SOIL), "{}", e.reason);
        let e =
            Estimate::judged_in("kc", "N/m^(n+1)", 50.0, 100.0, Some([-900.0, -300.0]), 0.0).non_negative();
        assert!(!e.reason.contains(NOT_A_SOIL), "{}", e.reason);
        let e = Estimate::judged("kc", "N/m^(n+1)", -800.0, 100.0, 0.0).non_negative();
        assert!(e.reason.contains(NOT_A_SOIL), "{}", e.reason);
    }
}
