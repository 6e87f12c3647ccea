//! Robust nonlinear least squares: Levenberg–Marquardt on the Huber loss, and the sandwich
//! covariance that is valid for it.
//!
//! ```text
//! minimise Σ ρ(rᵢ / s),   rᵢ = yᵢ − f(θ, xᵢ) − o_trial(i),   ρ Huber with c = 1.345
//! Cov(θ) = A⁻¹ B A⁻¹,   A = Σ ψ'(rᵢ) gᵢ gᵢᵀ,   B = Σ ψ(rᵢ)² / (1 − hᵢᵢ)² gᵢ gᵢᵀ
//! ```
//! s is the residuals' robust scale (1.4826 × the median absolute residual), re-estimated
//! until it settles; gᵢ = ∂f/∂θ at point i; ψ(r) = r inside ±c s and ±c s outside. With
//! Gaussian errors and no outliers ψ(r) = r almost everywhere and the sandwich is White's
//! heteroscedasticity-consistent covariance, here in its HC3 form (each term over (1 − hᵢᵢ)²,
//! hᵢᵢ the point's leverage: MacKinnon & White, J. Econometrics 29, 1985; Long & Ervin, Am.
//! Stat. 54, 2000, recommend it below a few hundred points); A⁻¹ alone,
//! scaled by s², would be the Gauss–Newton covariance the robust loss no longer justifies
//! (Huber 1967; Huber & Ronchetti, *Robust Statistics*, 2009, §7.6).
//!
//! `o_trial` is an optional constant per trial (a load cell's tare, a zero offset): nuisance
//! parameters fitted with θ and left out of what is reported.
//!
//! **The error model** ([`Noise`]): the errors' spread may grow with the observed quantity,
//! σᵢ ∝ vᵢ = (max(|fᵢ|, f_floor) / f_ref)^p — additive p = 0 (the default), proportional p = 1
//! (a load cell's calibration scatter, the soil's), or p estimated from the residuals
//! (`auto`). The fit is then iteratively reweighted (Carroll & Ruppert, *Transformation and
//! Weighting in Regression*, 1988, ch. 2): the Huber loss and its scale act on the
//! standardized residuals rᵢ / vᵢ with vᵢ at the last fit's values, and the sandwich takes gᵢ / vᵢ.
//! p is the Theil–Sen slope of the binned medians of ln|rᵢ| against ln|fᵢ| (for any symmetric
//! error law E ln|r| = ln σ + a constant), clamped to [0, 1.5].

use nalgebra::{DMatrix, DVector};

/// Huber's tuning constant: 95 % efficiency at the normal distribution.
pub const HUBER_C: f64 = 1.345;

/// How the errors' spread grows with the observed quantity (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Noise {
    /// The same spread at every point (p = 0).
    #[default]
    Additive,
    /// A spread proportional to the value (p = 1).
    Proportional,
    /// p estimated from the residuals.
    Auto,
}

/// Reweighting passes of a non-additive error model (p settles in two or three).
const NOISE_PASSES: usize = 4;
/// Bins of the fitted values in which p's medians are taken.
const POWER_BINS: usize = 20;

/// A curve to fit: n points, each with an observed value, a trial, and the model's value and
/// gradient at any θ.
pub trait Curve {
    /// Number of model parameters θ (offsets not counted).
    fn dim(&self) -> usize;
    /// Number of points.
    fn count(&self) -> usize;
    /// Number of trials (offsets, when fitted).
    fn trials(&self) -> usize;
    /// The trial of point `i`, in `0..trials()`.
    fn trial(&self, i: usize) -> usize;
    /// The observed value at point `i`.
    fn observed(&self, i: usize) -> f64;
    /// The model at point `i`; writes ∂f/∂θ into `grad` (length `dim()`).
    fn model(&self, theta: &[f64], i: usize, grad: &mut [f64]) -> f64;
}

/// A finished fit.
#[derive(Debug, Clone)]
pub struct Fit {
    /// The model parameters θ.
    pub theta: Vec<f64>,
    /// The fitted per-trial offsets (empty when not fitted).
    pub offsets: Vec<f64>,
    /// Sandwich covariance of θ (offsets marginalised); `None` when A is singular (a
    /// combination of parameters the data do not determine at all).
    pub cov: Option<DMatrix<f64>>,
    /// Residuals yᵢ − model, in point order.
    pub residuals: Vec<f64>,
    /// The robust scale s of the residuals at the end.
    pub scale: f64,
    /// Points whose residual lies outside ±c s (down-weighted by the loss).
    pub downweighted: usize,
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
    /// The error model's exponent p (0: additive), and each point's relative spread vᵢ
    /// (empty when additive: all 1).
    pub power: f64,
    /// See `power`.
    pub spread: Vec<f64>,
}

impl Fit {
    /// The residuals over their points' relative spreads (the raw residuals when additive):
    /// what the loss and the robust scale see.
    pub fn standardized(&self) -> Vec<f64> {
        standardize(&self.residuals, &self.spread)
    }
}

fn standardize(r: &[f64], spread: &[f64]) -> Vec<f64> {
    if spread.is_empty() {
        return r.to_vec();
    }
    r.iter().zip(spread).map(|(r, v)| r / v).collect()
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Too few points for the parameters.
    #[error("{points} points cannot determine {params} parameters")]
    TooFewPoints {
        /// Points given.
        points: usize,
        /// Parameters (with offsets).
        params: usize,
    },
    /// The model returned a non-finite value at the start.
    #[error("the model is not finite at the starting values")]
    NotFinite,
}

/// Fits `curve` from `theta0`, with per-trial offsets when `offsets` is true, additive errors.
pub fn huber_fit(curve: &dyn Curve, theta0: &[f64], offsets: bool) -> Result<Fit, FitError> {
    huber_fit_noise(curve, theta0, offsets, Noise::Additive)
}

/// [`huber_fit`] under the error model `noise`: additive is one fit; otherwise the fit is
/// reweighted [`NOISE_PASSES`] times, each at the spreads of the last (and, `auto`, its p).
pub fn huber_fit_noise(
    curve: &dyn Curve,
    theta0: &[f64],
    offsets: bool,
    noise: Noise,
) -> Result<Fit, FitError> {
    let mut fit = weighted_fit(curve, theta0, offsets, &[])?;
    if noise == Noise::Additive {
        return Ok(fit);
    }
    for _ in 0..NOISE_PASSES {
        let power = match noise {
            Noise::Proportional => 1.0,
            _ => estimate_power(curve, &fit),
        };
        let spread = spreads(curve, &fit.theta, power);
        let theta = fit.theta.clone();
        fit = weighted_fit(curve, &theta, offsets, &spread)?;
        fit.power = power;
    }
    Ok(fit)
}

/// Each point's relative spread vᵢ = (max(|fᵢ|, f_floor) / f_ref)^p at θ: f_ref the median
/// non-zero |fᵢ|, f_floor their 5 % quantile (at least 10⁻³ of the largest), so that the
/// points near zero force do not take all the weight.
fn spreads(curve: &dyn Curve, theta: &[f64], power: f64) -> Vec<f64> {
    let mut g = vec![0.0; curve.dim()];
    let f: Vec<f64> = (0..curve.count())
        .map(|i| curve.model(theta, i, &mut g).abs())
        .collect();
    // The quantiles of the non-zero values: rows at zero force (a first row at z = 0, a shear
    // test's start) would otherwise pull the floor to nothing and take all the weight.
    let mut sorted: Vec<f64> = f.iter().copied().filter(|&v| v > 0.0).collect();
    sorted.sort_by(f64::total_cmp);
    if sorted.is_empty() {
        return vec![1.0; f.len()];
    }
    let top = sorted[sorted.len() - 1];
    let floor = sorted[sorted.len() / 20].max(1e-3 * top);
    let reference = sorted[sorted.len() / 2].max(floor);
    f.iter()
        .map(|&v| (v.max(floor) / reference).powf(power))
        .collect()
}

/// p from `fit`'s raw residuals: the Theil–Sen slope of the medians of ln|rᵢ| against those
/// of ln|fᵢ| over [`POWER_BINS`] bins of equal count in |fᵢ|, clamped to [0, 1.5]; 0 when the
/// data span too little force to tell.
pub fn estimate_power(curve: &dyn Curve, fit: &Fit) -> f64 {
    let mut g = vec![0.0; curve.dim()];
    let mut pts: Vec<(f64, f64)> = (0..curve.count())
        .filter_map(|i| {
            let f = curve.model(&fit.theta, i, &mut g).abs();
            let r = fit.residuals[i].abs();
            (f > 0.0 && r > 0.0).then(|| (f.ln(), r.ln()))
        })
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let per = pts.len() / POWER_BINS;
    if per < 3 {
        return 0.0;
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let bins: Vec<(f64, f64)> = pts
        .chunks(per)
        .filter(|c| c.len() == per)
        .map(|c| {
            (
                median(c.iter().map(|p| p.0).collect()),
                median(c.iter().map(|p| p.1).collect()),
            )
        })
        .collect();
    let mut slopes = Vec::new();
    for (i, a) in bins.iter().enumerate() {
        for b in &bins[i + 1..] {
            if b.0 - a.0 > 1e-9 {
                slopes.push((b.1 - a.1) / (b.0 - a.0));
            }
        }
    }
    if slopes.is_empty() {
        return 0.0;
    }
    median(slopes).clamp(0.0, 1.5)
}

/// One fit at fixed relative spreads `spread` (empty: all 1).
fn weighted_fit(curve: &dyn Curve, theta0: &[f64], offsets: bool, spread: &[f64]) -> Result<Fit, FitError> {
    let trials = if offsets { curve.trials() } else { 0 };
    let n = curve.count();
    if n <= curve.dim() + trials {
        return Err(FitError::TooFewPoints {
            points: n,
            params: curve.dim() + trials,
        });
    }
    let mut x = Params {
        theta: DVector::from_column_slice(theta0),
        offsets: DVector::zeros(trials),
    };
    let mut scale = f64::INFINITY; // plain least squares first
    let mut iterations = 0;
    for _ in 0..MAX_SCALE_PASSES {
        iterations += minimise(curve, &mut x, scale, spread)?;
        let new_scale = robust_scale(&standardize(&residuals(curve, &x), spread));
        let settled = (new_scale - scale).abs() <= 1e-4 * new_scale;
        scale = new_scale;
        if settled {
            break;
        }
    }
    iterations += minimise(curve, &mut x, scale, spread)?;
    Ok(finish(curve, x, scale, iterations, spread))
}

/// Point `i`'s relative spread (1 when additive).
fn spread_of(spread: &[f64], i: usize) -> f64 {
    spread.get(i).copied().unwrap_or(1.0)
}

/// The fit at fixed θ and offsets, its residuals and sandwich covariance taken with the
/// relative spreads `spread` and robust scale `scale`: for an estimate made another way (the
/// errors-in-variables fit's, [`super::errors_in_variables`]) whose points have the spreads
/// given.
pub fn at_spread(curve: &dyn Curve, theta: &[f64], offsets: &[f64], scale: f64, spread: &[f64]) -> Fit {
    let x = Params {
        theta: DVector::from_column_slice(theta),
        offsets: DVector::from_column_slice(offsets),
    };
    finish(curve, x, scale, 0, spread)
}

/// The objective minimised from (θ₀, offsets₀) at a fixed `scale` (∞: least squares) and
/// fixed relative spreads `spread` (a profile's fits, [`super::profile`]): θ, the offsets
/// (as many as given; none, none fitted) and Σ ρ(rᵢ / vᵢ) there (½ Σ (rᵢ / vᵢ)² at ∞).
pub fn minimise_fixed(
    curve: &dyn Curve,
    theta0: &[f64],
    offsets0: &[f64],
    scale: f64,
    spread: &[f64],
) -> Result<(Vec<f64>, Vec<f64>, f64), FitError> {
    let mut x = Params {
        theta: DVector::from_column_slice(theta0),
        offsets: DVector::from_column_slice(offsets0),
    };
    minimise(curve, &mut x, scale, spread)?;
    let cost = loss(&standardize(&residuals(curve, &x), spread), HUBER_C * scale);
    Ok((
        x.theta.iter().copied().collect(),
        x.offsets.iter().copied().collect(),
        cost,
    ))
}

/// Re-estimations of the robust scale (it settles in a handful on any data seen).
const MAX_SCALE_PASSES: usize = 15;
/// Levenberg–Marquardt iterations per scale.
const MAX_ITERATIONS: usize = 100;

/// The parameters: θ, and one offset per trial (none when offsets are not fitted).
#[derive(Debug, Clone)]
struct Params {
    theta: DVector<f64>,
    offsets: DVector<f64>,
}

/// Normal equations in arrow form: each point's gradient is gθ and a 1 in its trial's offset,
/// so the offsets couple only to θ and their block is diagonal; eliminating them (the Schur
/// complement) costs O(trials · dim²) instead of O((dim + trials)³).
struct Arrow {
    /// Σ w gθ gθᵀ.
    tt: DMatrix<f64>,
    /// Column t: Σ over trial t of w gθ.
    to: DMatrix<f64>,
    /// Σ over trial t of w.
    oo: DVector<f64>,
    /// Σ w r gθ.
    bt: DVector<f64>,
    /// Σ over trial t of w r.
    bo: DVector<f64>,
}

impl Arrow {
    /// Accumulates Σ wᵢ gᵢgᵢᵀ and Σ vᵢ gᵢ over the points, weights from `w(i)`.
    fn build(curve: &dyn Curve, x: &Params, w: &dyn Fn(usize) -> (f64, f64)) -> Arrow {
        let (d, t) = (curve.dim(), x.offsets.len());
        let mut a = Arrow {
            tt: DMatrix::zeros(d, d),
            to: DMatrix::zeros(d, t),
            oo: DVector::zeros(t),
            bt: DVector::zeros(d),
            bo: DVector::zeros(t),
        };
        let mut g = DVector::zeros(d);
        for i in 0..curve.count() {
            curve.model(x.theta.as_slice(), i, g.as_mut_slice());
            let (wi, vi) = w(i);
            a.tt.ger(wi, &g, &g, 1.0);
            a.bt.axpy(vi, &g, 1.0);
            if t > 0 {
                let k = curve.trial(i);
                a.to.column_mut(k).axpy(wi, &g, 1.0);
                a.oo[k] += wi;
                a.bo[k] += vi;
            }
        }
        a
    }

    /// The Schur complement S = tt − Σ_t to_t to_tᵀ / oo_t (the θ block of the inverse is
    /// S⁻¹), with the diagonal scaled by 1 + λ (Marquardt); `None` if an offset has no weight.
    fn schur(&self, lambda: f64) -> Option<(DMatrix<f64>, DVector<f64>)> {
        let mut s = self.tt.clone();
        for k in 0..s.nrows() {
            s[(k, k)] *= 1.0 + lambda;
        }
        let oo = self.oo.map(|v| v * (1.0 + lambda));
        if oo.iter().any(|&v| v.is_nan() || v <= 0.0) {
            return None;
        }
        for t in 0..oo.len() {
            s.ger(-1.0 / oo[t], &self.to.column(t), &self.to.column(t), 1.0);
        }
        Some((s, oo))
    }

    /// The damped step (δθ, δoffsets).
    fn step(&self, lambda: f64) -> Option<Params> {
        let (s, oo) = self.schur(lambda)?;
        let mut rhs = self.bt.clone();
        for t in 0..oo.len() {
            rhs.axpy(-self.bo[t] / oo[t], &self.to.column(t), 1.0);
        }
        let theta = s.cholesky()?.solve(&rhs);
        let offsets = DVector::from_fn(oo.len(), |t, _| {
            (self.bo[t] - self.to.column(t).dot(&theta)) / oo[t]
        });
        Some(Params { theta, offsets })
    }
}

/// The residuals, covariance and counts at the optimum `x`. The sandwich's θ block is
/// S⁻¹ (Σ (ψ(rᵢ)/vᵢ)² / (1 − hᵢᵢ)² hᵢhᵢᵀ) S⁻¹ with hᵢ = gθᵢ − to_t/oo_t (the rows of A⁻¹
/// that θ takes, so the offsets are marginalised exactly) and hᵢᵢ the point's leverage (HC3).
fn finish(curve: &dyn Curve, x: Params, scale: f64, iterations: usize, spread: &[f64]) -> Fit {
    let raw = residuals(curve, &x);
    let r = standardize(&raw, spread);
    let cut = HUBER_C * scale;
    let v = |i: usize| spread_of(spread, i);
    let a = Arrow::build(curve, &x, &|i| {
        (
            if r[i].abs() <= cut {
                1.0 / (v(i) * v(i))
            } else {
                0.0
            },
            0.0,
        )
    });
    let d = curve.dim();
    let cov = a.schur(0.0).and_then(|(s, oo)| {
        let s_inv = inverse_scaled(&s)?;
        let mut b = DMatrix::zeros(d, d);
        let mut h = DVector::zeros(d);
        for (i, &ri) in r.iter().enumerate() {
            curve.model(x.theta.as_slice(), i, h.as_mut_slice());
            if !oo.is_empty() {
                let t = curve.trial(i);
                h.axpy(-1.0 / oo[t], &a.to.column(t), 1.0);
            }
            // HC3 (MacKinnon & White 1985): each point's term over (1 − hᵢᵢ)², hᵢᵢ its
            // leverage in (θ, offsets), the offsets' block eliminated as in the Schur
            // complement. The plain sandwich with n/(n − p) covered k_eq 92.0 % and n 92.4 %
            // of 500 Gaussian campaigns; HC3 94.2 %, 94.6 % (tests/identify.rs).
            let w = if ri.abs() <= cut { 1.0 / (v(i) * v(i)) } else { 0.0 };
            let own = if oo.is_empty() {
                0.0
            } else {
                1.0 / oo[curve.trial(i)]
            };
            let leverage = (w * (h.dot(&(&s_inv * &h)) + own)).min(0.99);
            b.ger((psi(ri, cut) / v(i) / (1.0 - leverage)).powi(2), &h, &h, 1.0);
        }
        Some(&s_inv * b * &s_inv)
    });
    Fit {
        theta: x.theta.iter().copied().collect(),
        offsets: x.offsets.iter().copied().collect(),
        cov,
        downweighted: r.iter().filter(|v| v.abs() > cut).count(),
        residuals: raw,
        scale,
        iterations,
        power: 0.0,
        spread: spread.to_vec(),
    }
}

/// Levenberg–Marquardt on the Huber loss at a fixed scale (∞: least squares), by IRLS steps
/// (W = ψ(r)/r); returns the iterations taken. Marquardt's scaling (damping on diag JᵀWJ)
/// makes it indifferent to the parameters' units (k_φ ~ 10⁶, n ~ 1).
fn minimise(curve: &dyn Curve, x: &mut Params, scale: f64, spread: &[f64]) -> Result<usize, FitError> {
    let cut = HUBER_C * scale;
    let loss_at = |x: &Params| loss(&standardize(&residuals(curve, x), spread), cut);
    let mut cost = loss_at(x);
    if !cost.is_finite() {
        return Err(FitError::NotFinite);
    }
    let mut lambda = 1e-3;
    for it in 0..MAX_ITERATIONS {
        let raw = residuals(curve, x);
        let r = standardize(&raw, spread);
        // Huber's weight on the standardized residual, over the spread squared: the IRLS
        // step of Σ ρ(rᵢ / vᵢ) in the raw residuals (vᵢ = 1 when additive).
        let weight = |i: usize| {
            let w = if r[i].abs() <= cut { 1.0 } else { cut / r[i].abs() };
            let w = if spread.is_empty() {
                w
            } else {
                w / (spread[i] * spread[i])
            };
            (w, w * raw[i])
        };
        let a = Arrow::build(curve, x, &weight);
        let mut improved = false;
        while lambda < 1e12 {
            let Some(step) = a.step(lambda) else {
                lambda *= 10.0;
                continue;
            };
            let trial = Params {
                theta: &x.theta + step.theta,
                offsets: &x.offsets + step.offsets,
            };
            let c = loss_at(&trial);
            if c.is_finite() && c <= cost {
                improved = (cost - c) > 1e-14 * cost.max(1e-300);
                *x = trial;
                cost = c;
                lambda = (lambda / 10.0).max(1e-12);
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            return Ok(it + 1);
        }
    }
    Ok(MAX_ITERATIONS)
}

/// Huber loss Σ ρ(rᵢ) with threshold `cut` (∞: half the sum of squares).
fn loss(r: &[f64], cut: f64) -> f64 {
    r.iter()
        .map(|&v| {
            let a = v.abs();
            if a <= cut {
                0.5 * v * v
            } else {
                cut * a - 0.5 * cut * cut
            }
        })
        .sum()
}

/// ψ(r): the residual, clipped at ±cut.
fn psi(r: f64, cut: f64) -> f64 {
    r.clamp(-cut, cut)
}

/// yᵢ − (model + the trial's offset), in point order.
fn residuals(curve: &dyn Curve, x: &Params) -> Vec<f64> {
    let mut g = vec![0.0; curve.dim()];
    (0..curve.count())
        .map(|i| {
            let f = curve.model(x.theta.as_slice(), i, &mut g);
            let o = if x.offsets.is_empty() {
                0.0
            } else {
                x.offsets[curve.trial(i)]
            };
            curve.observed(i) - f - o
        })
        .collect()
}

/// The inverse of a symmetric positive semi-definite `a`, computed on its unit-diagonal
/// scaling (the parameters' units differ by 10⁶); `None` when it is singular to working
/// precision (reciprocal condition of the scaled matrix below 1e-13).
pub fn inverse_scaled(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let d: Vec<f64> = (0..a.nrows()).map(|k| a[(k, k)]).collect();
    if d.iter().any(|&v| v.is_nan() || v <= 0.0 || v.is_infinite()) {
        return None;
    }
    let s = DVector::from_iterator(d.len(), d.iter().map(|v| 1.0 / v.sqrt()));
    let scaled = DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] * s[i] * s[j]);
    let eig = scaled.clone().symmetric_eigen();
    let (lo, hi) = eig
        .eigenvalues
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &e| (lo.min(e), hi.max(e)));
    if lo.is_nan() || lo <= 1e-13 * hi {
        return None;
    }
    let inv = scaled.cholesky()?.inverse();
    Some(DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| {
        inv[(i, j)] * s[i] * s[j]
    }))
}

/// 1.4826 × the median |rᵢ|: the normal-consistent robust scale of residuals centred on zero.
pub fn robust_scale(r: &[f64]) -> f64 {
    let mut a: Vec<f64> = r.iter().map(|v| v.abs()).collect();
    a.sort_by(f64::total_cmp);
    let m = a.len() / 2;
    let med = if a.len() % 2 == 1 {
        a[m]
    } else {
        0.5 * (a[m - 1] + a[m])
    };
    (1.4826 * med).max(f64::MIN_POSITIVE)
}

/// Standard deviations and the correlation matrix of a covariance.
pub fn correlation(cov: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let sd: Vec<f64> = (0..cov.nrows()).map(|k| cov[(k, k)].max(0.0).sqrt()).collect();
    let corr = DMatrix::from_fn(cov.nrows(), cov.ncols(), |i, j| {
        if i == j {
            1.0
        } else {
            cov[(i, j)] / (sd[i] * sd[j])
        }
    });
    (sd, corr)
}
