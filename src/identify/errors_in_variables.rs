//! Errors in both variables: orthogonal distance regression with latent abscissae (Boggs,
//! Byrd & Schnabel, SIAM J. Sci. Stat. Comput. 8, 1987), for sinkages read with an error of
//! known σ_x (a digitized figure's ±0.5 mm, a displacement transducer's resolution).
//!
//! ```text
//! minimise Σ ρ((yᵢ − o_t − f(θ, x̂ᵢ)) / σᵢ) + Σ ((xᵢ − x̂ᵢ) / σ_x)²   over θ, offsets, x̂
//! ```
//! by blocks: the x̂ᵢ, each on its own at fixed θ (one-dimensional, a golden-section search
//! within ±6 σ_x of xᵢ, on the squared force misfit), then θ and the offsets by the robust fit
//! of [`fit`] at those x̂ᵢ (its own Huber scale and, proportional, its own spreads). The two
//! blocks do not minimise one objective exactly (squared misfit against Huber's), so this is a
//! fixed-point iteration, not a proven descent: it stops when a pass moves θ by under 10⁻⁶ of
//! itself or after [`PASSES`] (on the test campaign it usually takes them all: 0.6 s against
//! 0.01 s). A fit at the read xᵢ is biased where the law curves over ±σ_x (small sinkages
//! with n < 1); the latent x̂ᵢ take most of that error out (tests/identify.rs). A force
//! outlier drags its x̂ᵢ to the ±6 σ_x bound: the x̂-step is not robust.
//!
//! The force's σᵢ = s vᵢ (vᵢ the error model's relative spread). s is not the projected
//! residuals' scale, which the x̂ᵢ shrink (taking it would let s and the x̂ᵢ collapse onto
//! each other), but the one at which the residuals at the read xᵢ, over their effective σ,
//! √((s vᵢ)² + (f′ᵢ σ_x)²) (Orear, Am. J. Phys. 50, 1982), have unit robust scale. The
//! covariance is the sandwich of [`fit`] at the read xᵢ with those effective spreads: the
//! profile's score at x̂ᵢ is, to first order, the read point's over its effective variance.

use super::fit::{self, Curve, Fit, FitError, Noise};

/// A curve whose abscissa is read with error: the model at any abscissa of point `i`.
pub trait XCurve: Curve {
    /// Point `i`'s abscissa as the curve now holds it.
    fn x(&self, i: usize) -> f64;
    /// Moves point `i` to abscissa `x`.
    fn set_x(&mut self, i: usize, x: f64);
    /// The model of point `i` at abscissa `x` (the point not moved), as [`Curve::model`].
    fn model_x(&self, theta: &[f64], i: usize, x: f64, grad: &mut [f64]) -> f64;
}

/// Block passes at most; they stop when θ moves by under 10⁻⁶ of itself.
const PASSES: usize = 60;
/// Golden-section steps of each x̂ᵢ (0.618⁴⁰ of 12 σ_x).
const GOLDEN: usize = 40;

/// The errors-in-variables fit of `curve` (its abscissae the read ones) with abscissa error
/// `sigma_x` (> 0), from the robust fit at the read abscissae; the curve is left at them.
pub fn odr_fit(
    curve: &mut dyn XCurve,
    theta0: &[f64],
    offsets: bool,
    noise: Noise,
    sigma_x: f64,
) -> Result<Fit, FitError> {
    let read: Vec<f64> = (0..curve.count()).map(|i| curve.x(i)).collect();
    let mut fit = fit::huber_fit_noise(&*curve, theta0, offsets, noise)?;
    let mut s = force_scale(&*curve, &fit, sigma_x);
    for _ in 0..PASSES {
        let (theta, spread) = (fit.theta.clone(), fit.spread.clone());
        for (i, &x) in read.iter().enumerate() {
            let sigma = s * spread.get(i).copied().unwrap_or(1.0);
            let x_hat = latent(&*curve, &fit, i, x, sigma, sigma_x);
            curve.set_x(i, x_hat);
        }
        fit = fit::huber_fit_noise(&*curve, &theta, offsets, noise)?;
        for (i, &x) in read.iter().enumerate() {
            curve.set_x(i, x);
        }
        s = force_scale(&*curve, &at_read(&*curve, &fit), sigma_x);
        let settled = theta
            .iter()
            .zip(&fit.theta)
            .all(|(a, b)| (a - b).abs() <= 1e-6 * a.abs().max(1e-12));
        if settled {
            break;
        }
    }
    let relative = relative_spreads(&*curve, &fit, s, sigma_x);
    let mut out = fit::at_spread(&*curve, &fit.theta, &fit.offsets, s, &relative);
    out.power = fit.power;
    out.iterations = fit.iterations;
    Ok(out)
}

/// `fit`'s θ and offsets with residuals at the curve's abscissae (its spreads kept).
fn at_read(curve: &dyn Curve, fit: &Fit) -> Fit {
    let mut f = fit::at_spread(curve, &fit.theta, &fit.offsets, fit.scale, &fit.spread);
    f.power = fit.power;
    f
}

/// The latent abscissa of point `i` read at `x`: the minimum of its force misfit over
/// `sigma` and its abscissa's over `sigma_x`, within ±6 σ_x.
fn latent(curve: &dyn XCurve, fit: &Fit, i: usize, x: f64, sigma: f64, sigma_x: f64) -> f64 {
    let y = curve.observed(i) - fit.offsets.get(curve.trial(i)).copied().unwrap_or(0.0);
    let mut g = vec![0.0; curve.dim()];
    let mut cost = |u: f64| {
        let f = curve.model_x(&fit.theta, i, u, &mut g);
        ((y - f) / sigma).powi(2) + ((x - u) / sigma_x).powi(2)
    };
    let (mut a, mut b) = (x - 6.0 * sigma_x, x + 6.0 * sigma_x);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (cost(c), cost(d));
    for _ in 0..GOLDEN {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = cost(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = cost(d);
        }
    }
    0.5 * (a + b)
}

/// f′ at each point's abscissa by central differences (σ_x / 10 wide).
fn slopes(curve: &dyn XCurve, theta: &[f64], sigma_x: f64) -> Vec<f64> {
    let mut g = vec![0.0; curve.dim()];
    let h = 0.1 * sigma_x;
    (0..curve.count())
        .map(|i| {
            let x = curve.x(i);
            (curve.model_x(theta, i, x + h, &mut g) - curve.model_x(theta, i, x - h, &mut g)) / (2.0 * h)
        })
        .collect()
}

/// The force scale s at which the residuals at the read abscissae over √((s vᵢ)² + (f′ᵢ σ_x)²)
/// have unit robust scale (bisection in ln s; the smallest s tried when the abscissa's error
/// alone explains them).
fn force_scale(curve: &dyn XCurve, fit: &Fit, sigma_x: f64) -> f64 {
    let slope = slopes(curve, &fit.theta, sigma_x);
    let v = |i: usize| fit.spread.get(i).copied().unwrap_or(1.0);
    let scale_at = |s: f64| {
        let r: Vec<f64> = fit
            .residuals
            .iter()
            .enumerate()
            .map(|(i, r)| r / (s * v(i)).hypot(slope[i] * sigma_x))
            .collect();
        fit::robust_scale(&r)
    };
    let top = 10.0 * fit::robust_scale(&fit.standardized());
    let (mut lo, mut hi) = ((top * 1e-9).ln(), top.ln());
    if scale_at(lo.exp()) <= 1.0 {
        return lo.exp();
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if scale_at(mid.exp()) > 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi.exp()
}

/// Each point's effective spread relative to s: √(vᵢ² + (f′ᵢ σ_x / s)²).
fn relative_spreads(curve: &dyn XCurve, fit: &Fit, s: f64, sigma_x: f64) -> Vec<f64> {
    let slope = slopes(curve, &fit.theta, sigma_x);
    (0..curve.count())
        .map(|i| {
            fit.spread
                .get(i)
                .copied()
                .unwrap_or(1.0)
                .hypot(slope[i] * sigma_x / s)
        })
        .collect()
}
