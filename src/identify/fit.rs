//! Robust nonlinear least squares: Levenberg–Marquardt on the Huber loss, and the sandwich
//! covariance that is valid for it.
//!
//! ```text
//! minimise Σ ρ(rᵢ / s),   rᵢ = yᵢ − f(θ, xᵢ) − o_trial(i),   ρ Huber with c = 1.345
//! Cov(θ) = n/(n−p) · A⁻¹ B A⁻¹,   A = Σ ψ'(rᵢ) gᵢ gᵢᵀ,   B = Σ ψ(rᵢ)² gᵢ gᵢᵀ
//! ```
//! s is the residuals' robust scale (1.4826 × the median absolute residual), re-estimated
//! until it settles; gᵢ = ∂f/∂θ at point i; ψ(r) = r inside ±c s and ±c s outside. With
//! Gaussian errors and no outliers ψ(r) = r almost everywhere and the sandwich is White's
//! heteroscedasticity-consistent covariance (HC0 with the n/(n−p) correction); A⁻¹ alone,
//! scaled by s², would be the Gauss–Newton covariance the robust loss no longer justifies
//! (Huber 1967; Huber & Ronchetti, *Robust Statistics*, 2009, §7.6).
//!
//! `o_trial` is an optional constant per trial (a load cell's tare, a zero offset): nuisance
//! parameters fitted with θ and left out of what is reported.

use nalgebra::{DMatrix, DVector};

/// The most trials fitted with an offset each: the normal equations are dense in θ and the
/// offsets, (3 + trials)² numbers per point.
pub const MAX_OFFSET_TRIALS: usize = 1000;

/// Huber's tuning constant: 95 % efficiency at the normal distribution.
pub const HUBER_C: f64 = 1.345;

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
    /// More trials than the dense fit of one offset each admits.
    #[error(
        "{trials} trials, each with a fitted zero offset, exceed the bound of {MAX_OFFSET_TRIALS} (the fit is dense in them); pass --no-offsets for tared data, or split the campaign"
    )]
    TooManyTrials {
        /// Trials given.
        trials: usize,
    },
    /// The model returned a non-finite value at the start.
    #[error("the model is not finite at the starting values")]
    NotFinite,
}

/// Fits `curve` from `theta0`, with per-trial offsets when `offsets` is true.
pub fn huber_fit(curve: &dyn Curve, theta0: &[f64], offsets: bool) -> Result<Fit, FitError> {
    if offsets && curve.trials() > MAX_OFFSET_TRIALS {
        return Err(FitError::TooManyTrials {
            trials: curve.trials(),
        });
    }
    let p = curve.dim() + if offsets { curve.trials() } else { 0 };
    let n = curve.count();
    if n <= p {
        return Err(FitError::TooFewPoints { points: n, params: p });
    }
    let mut x = DVector::zeros(p);
    x.rows_mut(0, curve.dim()).copy_from_slice(theta0);
    let mut scale = f64::INFINITY; // plain least squares first
    let mut iterations = 0;
    for _ in 0..30 {
        iterations += minimise(curve, &mut x, scale, offsets)?;
        let r = residuals(curve, &x, offsets);
        let new_scale = robust_scale(&r);
        let settled = (new_scale - scale).abs() <= 1e-4 * new_scale;
        scale = new_scale;
        if settled {
            break;
        }
    }
    iterations += minimise(curve, &mut x, scale, offsets)?;
    Ok(finish(curve, x, scale, offsets, iterations))
}

/// The residuals, covariance and counts at the optimum `x`.
fn finish(curve: &dyn Curve, x: DVector<f64>, scale: f64, offsets: bool, iterations: usize) -> Fit {
    let r = residuals(curve, &x, offsets);
    let cut = HUBER_C * scale;
    let (a, b) = sandwich_parts(curve, &x, &r, cut, offsets);
    let n = r.len() as f64;
    let p = x.len() as f64;
    let cov = inverse_scaled(&a).map(|ai| &ai * b * &ai * (n / (n - p)));
    let dim = curve.dim();
    let cov = cov.map(|c| c.view((0, 0), (dim, dim)).into_owned());
    Fit {
        theta: x.rows(0, dim).iter().copied().collect(),
        offsets: x.rows(dim, x.len() - dim).iter().copied().collect(),
        cov,
        downweighted: r.iter().filter(|v| v.abs() > cut).count(),
        residuals: r,
        scale,
        iterations,
    }
}

/// Levenberg–Marquardt on the Huber loss at a fixed scale (∞: least squares); returns the
/// iterations taken. Marquardt's scaling (damping on diag JᵀWJ) makes it indifferent to
/// the parameters' units (k_φ ~ 10⁶, n ~ 1).
fn minimise(curve: &dyn Curve, x: &mut DVector<f64>, scale: f64, offsets: bool) -> Result<usize, FitError> {
    let cut = HUBER_C * scale;
    let mut cost = loss(&residuals(curve, x, offsets), cut);
    if !cost.is_finite() {
        return Err(FitError::NotFinite);
    }
    let mut lambda = 1e-3;
    for it in 0..200 {
        let r = residuals(curve, x, offsets);
        let (jtwj, jtwr) = normal_equations(curve, x, &r, cut, offsets);
        let mut improved = false;
        while lambda < 1e12 {
            let mut m = jtwj.clone();
            for k in 0..m.nrows() {
                m[(k, k)] += lambda * jtwj[(k, k)].max(1e-300);
            }
            let Some(step) = m.cholesky().map(|c| c.solve(&jtwr)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = &*x + &step;
            let c = loss(&residuals(curve, &trial, offsets), cut);
            if c.is_finite() && c <= cost {
                let small = (cost - c) <= 1e-14 * cost.max(1e-300);
                *x = trial;
                cost = c;
                lambda = (lambda / 10.0).max(1e-12);
                improved = !small;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            return Ok(it + 1);
        }
    }
    Ok(200)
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

/// The full gradient row gᵢ of point `i` (θ part, then the trial's offset).
fn gradient(curve: &dyn Curve, x: &DVector<f64>, i: usize, offsets: bool, g: &mut DVector<f64>) -> f64 {
    let dim = curve.dim();
    g.fill(0.0);
    let f = curve.model(&x.as_slice()[..dim], i, &mut g.as_mut_slice()[..dim]);
    if offsets {
        let t = curve.trial(i);
        g[dim + t] = 1.0;
        f + x[dim + t]
    } else {
        f
    }
}

fn residuals(curve: &dyn Curve, x: &DVector<f64>, offsets: bool) -> Vec<f64> {
    let mut g = DVector::zeros(x.len());
    (0..curve.count())
        .map(|i| curve.observed(i) - gradient(curve, x, i, offsets, &mut g))
        .collect()
}

/// IRLS normal equations: JᵀWJ and JᵀWr with W = ψ(r)/r.
fn normal_equations(
    curve: &dyn Curve,
    x: &DVector<f64>,
    r: &[f64],
    cut: f64,
    offsets: bool,
) -> (DMatrix<f64>, DVector<f64>) {
    let p = x.len();
    let (mut jtwj, mut jtwr) = (DMatrix::zeros(p, p), DVector::zeros(p));
    let mut g = DVector::zeros(p);
    for (i, &ri) in r.iter().enumerate() {
        gradient(curve, x, i, offsets, &mut g);
        let w = if ri.abs() <= cut { 1.0 } else { cut / ri.abs() };
        jtwj.ger(w, &g, &g, 1.0);
        jtwr.axpy(w * ri, &g, 1.0);
    }
    (jtwj, jtwr)
}

/// A = Σ ψ'(rᵢ) gᵢgᵢᵀ and B = Σ ψ(rᵢ)² gᵢgᵢᵀ.
fn sandwich_parts(
    curve: &dyn Curve,
    x: &DVector<f64>,
    r: &[f64],
    cut: f64,
    offsets: bool,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let p = x.len();
    let (mut a, mut b) = (DMatrix::zeros(p, p), DMatrix::zeros(p, p));
    let mut g = DVector::zeros(p);
    for (i, &ri) in r.iter().enumerate() {
        gradient(curve, x, i, offsets, &mut g);
        if ri.abs() <= cut {
            a.ger(1.0, &g, &g, 1.0);
        }
        b.ger(psi(ri, cut).powi(2), &g, &g, 1.0);
    }
    (a, b)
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
