//! Profile-likelihood intervals, for where the sandwich's ±1.96 σ is poor (few rows a trial,
//! few trials: the estimate's distribution is skewed there).
//!
//! ```text
//! Q(θ)  = Σ (rᵢ(θ) / vᵢ)²      weighted least squares at the fit's spreads vᵢ, held
//! S(ψ₀) = ν [ min over θ with cᵀθ = ψ₀ of Q  −  min Q ] / min Q,    ν = N − dim θ − offsets
//! 95 % interval of ψ = cᵀθ:   { ψ₀ : S(ψ₀) ≤ F₁,ν(0.95) }
//! ```
//! Q is the Gaussian likelihood when the spreads are right (they come from the robust fit's
//! error model and are not re-estimated along the profile; an `auto` power is not counted in
//! ν). The trials' offsets and the other parameters are re-fitted at every ψ₀; the scale is
//! profiled out. For a law linear in θ, S is least squares' F statistic and the interval the
//! t interval exactly, at any ν (tested); for a nonlinear law the interval follows the
//! likelihood where it is not quadratic, asymmetric where the estimate's distribution is
//! skewed, and the same in any parametrization (φ from tan φ; tested). This is the
//! profile-t interval of Bates & Watts (*Nonlinear Regression Analysis*, 1988, §6.1; Venzon
//! & Moolgavkar, Appl. Stat. 37, 1988). It is centred on the least-squares estimate, not on
//! the robust one that is reported.
//!
//! Why not the robust fit's own objective: the drop-in-dispersion statistic of Huber's loss
//! (Schrader & Hettmansperger, Biometrika 67, 1980) is χ²₁ only asymptotically, and at these
//! sample sizes it under-covered when tried. The price: the likelihood is not robust. Where
//! the robust fit's estimate falls outside it (outliers the Gaussian does not model), the
//! estimate is not called identified (`Estimate::judged_in`).

use statrs::distribution::{ContinuousCDF, FisherSnedecor};

use super::fit::{self, Curve, Fit};

/// The scale of a least-squares fit in [`fit::minimise_fixed`]: Huber's cut at infinity.
const LEAST_SQUARES: f64 = f64::INFINITY;

/// Doublings of the step searched outward for the threshold before a side is called open.
const EXPANSIONS: usize = 16;
/// Regula falsi steps (Illinois) on a bracketed bound.
const REFINES: usize = 60;

/// The largest power of the residuals' spread on the force (as `--noise auto` estimates it)
/// that an additive error model's profile is given: 300 additive campaigns reached 0.22,
/// 100 proportional ones (p = 1) went no lower than 0.92 (tests/identify.rs,
/// `the_noise_power_tells_additive_from_proportional_errors`).
const ADDITIVE_POWER_LIMIT: f64 = 0.5;

/// An error unless `noise` describes the residuals of `fit` well enough for a likelihood:
/// additive errors refused where the residuals grow with the force (on issue 28's
/// proportional campaign the additive model's profile intervals held the truth in 78–82 %).
/// Below 60 points the power cannot be estimated ([`fit::estimate_power`] gives 0) and the
/// check passes: the profile then trusts `noise` as given.
pub fn check_error_model(curve: &dyn Curve, fit: &Fit, noise: fit::Noise) -> anyhow::Result<()> {
    let p = fit::estimate_power(curve, fit);
    if noise == fit::Noise::Additive && p > ADDITIVE_POWER_LIMIT {
        anyhow::bail!(
            "--interval profile with --noise additive: the residuals' spread grows as |f|^{p:.2} (above {ADDITIVE_POWER_LIMIT}), and a profile likelihood trusts its error model, so its intervals would be too narrow; use --noise auto or proportional, or --interval laplace (robust to the error model)"
        );
    }
    Ok(())
}

/// The 95 % profile intervals of the quantities cᵀθ, one per row of `rows`, for the fit `fit`
/// of `curve` under the error model `noise`; an error where `noise` does not describe the
/// residuals ([`check_error_model`]).
pub fn intervals(
    curve: &dyn Curve,
    fit: &Fit,
    noise: fit::Noise,
    rows: &[Vec<f64>],
) -> anyhow::Result<Vec<[f64; 2]>> {
    check_error_model(curve, fit, noise)?;
    Ok(rows.iter().map(|c| interval(curve, fit, c)).collect())
}

/// The 95 % profile interval of ψ = cᵀθ for the fit `fit` of `curve`, at its spreads: [lo,
/// hi], a side at ±∞ where the statistic stays under the threshold out to 2¹⁵ Laplace
/// half-widths, or up to where the law cannot be fitted (the data do not bound it there);
/// both at ±∞ where the likelihood cannot be maximised from the fit. `c` has `curve.dim()`
/// entries, not all zero.
pub fn interval(curve: &dyn Curve, fit: &Fit, c: &[f64]) -> [f64; 2] {
    match Profile::new(curve, fit, c, 0.95) {
        Some(p) => [p.bound(-1.0), p.bound(1.0)],
        None => [f64::NEG_INFINITY, f64::INFINITY],
    }
}

/// θ with its `j`-th entry solved from cᵀθ = ψ: the curve of the other entries.
struct Restricted<'a> {
    curve: &'a dyn Curve,
    c: &'a [f64],
    j: usize,
    psi: f64,
}

impl Restricted<'_> {
    /// The full θ of the free entries `u`.
    fn theta(&self, u: &[f64]) -> Vec<f64> {
        let mut th = Vec::with_capacity(u.len() + 1);
        th.extend_from_slice(&u[..self.j]);
        th.push(0.0);
        th.extend_from_slice(&u[self.j..]);
        let rest: f64 = (0..th.len())
            .filter(|&k| k != self.j)
            .map(|k| self.c[k] * th[k])
            .sum();
        th[self.j] = (self.psi - rest) / self.c[self.j];
        th
    }
}

impl Curve for Restricted<'_> {
    fn dim(&self) -> usize {
        self.curve.dim() - 1
    }
    fn count(&self) -> usize {
        self.curve.count()
    }
    fn trials(&self) -> usize {
        self.curve.trials()
    }
    fn trial(&self, i: usize) -> usize {
        self.curve.trial(i)
    }
    fn observed(&self, i: usize) -> f64 {
        self.curve.observed(i)
    }
    fn model(&self, u: &[f64], i: usize, g: &mut [f64]) -> f64 {
        let th = self.theta(u);
        let mut full = vec![0.0; th.len()];
        let f = self.curve.model(&th, i, &mut full);
        // ∂θⱼ/∂θₖ = −cₖ / cⱼ.
        let dj = full[self.j] / self.c[self.j];
        for (m, k) in (0..th.len()).filter(|&k| k != self.j).enumerate() {
            g[m] = full[k] - dj * self.c[k];
        }
        f
    }
}

/// A restricted fit's free entries and offsets, to start the next one from.
type Start = (Vec<f64>, Vec<f64>);

struct Profile<'a> {
    curve: &'a dyn Curve,
    spread: &'a [f64],
    c: &'a [f64],
    /// The entry of θ solved from the constraint: the one ψ moves most (|cₖ| σₖ largest).
    j: usize,
    /// The likelihood's maximum: ψ, the free entries and offsets there, and min Q / 2.
    psi_hat: f64,
    start: Start,
    objective: f64,
    /// The first step outward: the Laplace half-width (a fraction of |ψ̂| without one).
    step: f64,
    /// min Q / ν: the residual variance.
    dispersion: f64,
    threshold: f64,
}

impl<'a> Profile<'a> {
    /// `None` where least squares cannot start from the fit (not finite there), or `c` is 0.
    fn new(curve: &'a dyn Curve, fit: &'a Fit, c: &'a [f64], level: f64) -> Option<Profile<'a>> {
        let th = &fit.theta;
        let sd = |k: usize| match &fit.cov {
            Some(m) => m[(k, k)].max(0.0).sqrt(),
            None => th[k].abs(),
        };
        // Only an entry c moves can be solved for; a NaN weight ranks last.
        let weight = |k: usize| {
            let w = c[k].abs() * sd(k);
            if w.is_nan() { 0.0 } else { w }
        };
        let j = (0..th.len())
            .filter(|&k| c[k] != 0.0)
            .max_by(|&a, &b| weight(a).total_cmp(&weight(b)))?;
        let (theta, offsets, objective) =
            fit::minimise_fixed(curve, th, &fit.offsets, LEAST_SQUARES, &fit.spread).ok()?;
        let psi_hat: f64 = c.iter().zip(&theta).map(|(c, t)| c * t).sum();
        let laplace = fit.cov.as_ref().map(|m| {
            let v = nalgebra::DVector::from_column_slice(c);
            (v.transpose() * m * &v)[(0, 0)].max(0.0).sqrt()
        });
        let nu = (fit.residuals.len() - th.len() - fit.offsets.len()).max(1) as f64;
        let threshold = FisherSnedecor::new(1.0, nu).map_or(f64::NAN, |f| f.inverse_cdf(level));
        let step = match laplace {
            Some(s) if s.is_finite() && s > 0.0 => s * threshold.sqrt(),
            _ => 0.1 * psi_hat.abs().max(1e-9),
        };
        let mut free = theta;
        free.remove(j);
        Some(Profile {
            curve,
            spread: &fit.spread,
            c,
            j,
            psi_hat,
            start: (free, offsets),
            objective,
            step,
            dispersion: 2.0 * objective / nu,
            threshold,
        })
    }

    /// S(ψ) and the restricted fit, from `start`; `None` where that fit fails.
    fn statistic(&self, psi: f64, start: &Start) -> Option<(f64, Start)> {
        let r = Restricted {
            curve: self.curve,
            c: self.c,
            j: self.j,
            psi,
        };
        let (u, offsets, loss) =
            fit::minimise_fixed(&r, &start.0, &start.1, LEAST_SQUARES, self.spread).ok()?;
        let s = 2.0 * (loss - self.objective) / self.dispersion;
        s.is_finite().then_some((s, (u, offsets)))
    }

    /// The bound on the side `dir` (±1): outward in doubling steps until S passes the
    /// threshold, then regula falsi (Illinois) on S − threshold.
    fn bound(&self, dir: f64) -> f64 {
        let mut inside = (self.psi_hat, -self.threshold, self.start.clone());
        let mut dist = self.step;
        for _ in 0..EXPANSIONS {
            let psi = self.psi_hat + dir * dist;
            match self.statistic(psi, &inside.2) {
                Some((s, start)) if s < self.threshold => inside = (psi, s - self.threshold, start),
                outside => {
                    let b = (psi, outside.map(|o| o.0 - self.threshold));
                    return self.refine(inside, b).unwrap_or(dir * f64::INFINITY);
                }
            }
            dist *= 2.0;
        }
        dir * f64::INFINITY
    }

    /// The root of S − threshold between `a` (below it) and `b` (above it, or a failed fit,
    /// at +∞: bisected towards `a`), to 10⁻⁶ of the first step; `None` where the bracket
    /// closes on a failed fit (the law cannot be fitted before the data bound ψ).
    fn refine(&self, a: (f64, f64, Start), b: (f64, Option<f64>)) -> Option<f64> {
        let (mut a, mut b) = (a, (b.0, b.1.unwrap_or(f64::INFINITY)));
        let tol = 1e-6 * self.step;
        let mut kept = 0; // which end stayed last: −1 a, +1 b (Illinois halves it)
        for _ in 0..REFINES {
            if (b.0 - a.0).abs() <= tol {
                break;
            }
            let x = if b.1.is_finite() {
                a.0 - a.1 * (b.0 - a.0) / (b.1 - a.1)
            } else {
                0.5 * (a.0 + b.0)
            };
            match self.statistic(x, &a.2) {
                Some((s, start)) if s < self.threshold => {
                    a = (x, s - self.threshold, start);
                    if kept == 1 && b.1.is_finite() {
                        b.1 *= 0.5;
                    }
                    kept = 1;
                }
                other => {
                    b = (x, other.map_or(f64::INFINITY, |o| o.0 - self.threshold));
                    if kept == -1 && b.1.is_finite() {
                        a.1 *= 0.5;
                    }
                    kept = -1;
                }
            }
        }
        b.1.is_finite().then_some(0.5 * (a.0 + b.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use statrs::distribution::StudentsT;

    /// y = θ₀ x + θ₁ x² (+ a trial's offset): linear in θ.
    struct Quadratic {
        x: Vec<f64>,
        y: Vec<f64>,
        trials: usize,
    }

    impl Curve for Quadratic {
        fn dim(&self) -> usize {
            2
        }
        fn count(&self) -> usize {
            self.x.len()
        }
        fn trials(&self) -> usize {
            self.trials
        }
        fn trial(&self, i: usize) -> usize {
            i % self.trials
        }
        fn observed(&self, i: usize) -> f64 {
            self.y[i]
        }
        fn model(&self, th: &[f64], i: usize, g: &mut [f64]) -> f64 {
            let x = self.x[i];
            g[0] = x;
            g[1] = x * x;
            th[0] * x + th[1] * x * x
        }
    }

    /// y = e^θ₀ x + θ₁ x²: the same law in ln of its first coefficient.
    struct LogQuadratic(Quadratic);

    impl Curve for LogQuadratic {
        fn dim(&self) -> usize {
            2
        }
        fn count(&self) -> usize {
            self.0.count()
        }
        fn trials(&self) -> usize {
            self.0.trials
        }
        fn trial(&self, i: usize) -> usize {
            self.0.trial(i)
        }
        fn observed(&self, i: usize) -> f64 {
            self.0.y[i]
        }
        fn model(&self, th: &[f64], i: usize, g: &mut [f64]) -> f64 {
            let f = self.0.model(&[th[0].exp(), th[1]], i, g);
            g[0] *= th[0].exp();
            f
        }
    }

    /// Nine points a trial of a law with a mild curvature, errors of ±0.3 to ±0.5.
    fn data(trials: usize) -> Quadratic {
        let e = [0.3, -0.4, -0.3, 0.5, 0.4, -0.5, -0.3, 0.4, 0.3, -0.4, 0.35, -0.35];
        let x: Vec<f64> = (0..9 * trials).map(|i| 1.0 + (i / trials) as f64 * 0.5).collect();
        let y = x
            .iter()
            .enumerate()
            .map(|(i, &x)| 2.0 * x + 0.3 * x * x + e[i % e.len()] + 1.5 * (i % trials) as f64)
            .collect();
        Quadratic { x, y, trials }
    }

    /// Least squares of `q` with its trials' offsets: θ̂ and the t interval of cᵀθ.
    fn t_interval(q: &Quadratic, offsets: bool, c: &[f64]) -> [f64; 2] {
        let cols = 2 + if offsets { q.trials } else { 0 };
        let x = DMatrix::from_fn(q.count(), cols, |i, k| match k {
            0 => q.x[i],
            1 => q.x[i] * q.x[i],
            t => (q.trial(i) == t - 2) as u8 as f64,
        });
        let y = DVector::from_column_slice(&q.y);
        let xtx_inv = (x.transpose() * &x).try_inverse().unwrap();
        let beta = &xtx_inv * x.transpose() * &y;
        let r = &y - &x * &beta;
        let nu = (q.count() - cols) as f64;
        let s2 = r.norm_squared() / nu;
        let mut cv = DVector::zeros(cols);
        cv[0] = c[0];
        cv[1] = c[1];
        let psi = cv.dot(&beta);
        let se = (s2 * (cv.transpose() * &xtx_inv * &cv)[(0, 0)]).sqrt();
        let t = StudentsT::new(0.0, 1.0, nu).unwrap().inverse_cdf(0.975);
        [psi - t * se, psi + t * se]
    }

    // A linear law: the profile interval is the t interval of least squares exactly, with
    // and without trials' offsets, for coordinates and combinations whose solved coefficient
    // is not 1 (from the robust fit's θ̂, which with 2 and 3 trials is not least squares').
    // Catches χ² for F, ν without the offsets, a missing factor 2, the variance over N
    // instead of ν, the search centred on the robust θ̂, offsets held rather than re-fitted,
    // and θⱼ or its gradient multiplied by cⱼ instead of divided.
    #[test]
    fn a_linear_laws_profile_interval_is_its_t_interval() {
        for (trials, offsets) in [(1, false), (2, true), (3, true)] {
            let q = data(trials);
            let fit = fit::huber_fit(&q, &[1.0, 0.0], offsets).unwrap();
            for c in [[1.0, 0.0], [0.0, 1.0], [1.0, 4.0], [0.0, 2.5], [3.0, -1.0]] {
                let got = interval(&q, &fit, &c);
                let want = t_interval(&q, offsets, &c);
                let width = want[1] - want[0];
                for k in 0..2 {
                    assert!(
                        (got[k] - want[k]).abs() < 1e-5 * width,
                        "{trials} trials, c {c:?}: profile {got:?}, t interval {want:?}"
                    );
                }
            }
        }
    }

    // The interval of e^θ₀ in the log law is the interval of θ₀ in the linear law mapped
    // through exp (the profile follows the objective, not its parametrization), where the
    // sandwich's ±1.96 σ is symmetric in each and so disagrees between them.
    #[test]
    fn a_profile_interval_is_the_same_in_any_parametrization() {
        let q = data(2);
        let lin = fit::huber_fit(&q, &[1.0, 0.0], true).unwrap();
        let log = LogQuadratic(data(2));
        let fit_log = fit::huber_fit(&log, &[0.0, 0.0], true).unwrap();
        let a = interval(&q, &lin, &[1.0, 0.0]);
        let b = interval(&log, &fit_log, &[1.0, 0.0]).map(f64::exp);
        for k in 0..2 {
            assert!((a[k] - b[k]).abs() < 1e-5 * (a[1] - a[0]), "{a:?} against {b:?}");
        }
        // θ₁ is the same parameter in both laws; profiled with the nonlinear θ₀ free.
        let a1 = interval(&q, &lin, &[0.0, 1.0]);
        let b1 = interval(&log, &fit_log, &[0.0, 1.0]);
        for k in 0..2 {
            assert!(
                (a1[k] - b1[k]).abs() < 1e-5 * (a1[1] - a1[0]),
                "{a1:?} against {b1:?}"
            );
        }
        let sd = fit_log.cov.as_ref().unwrap()[(0, 0)].sqrt();
        let laplace = [fit_log.theta[0] - 1.96 * sd, fit_log.theta[0] + 1.96 * sd].map(f64::exp);
        let centre = lin.theta[0];
        assert!(
            ((laplace[1] - centre) - (centre - laplace[0])).abs() > 1e-3 * (a[1] - a[0]),
            "the log law's sandwich interval should be asymmetric in e^θ: {laplace:?}"
        );
    }

    /// y = θ₀, with θ₁ entering only as 0 · ln θ₁: unbounded by the data, and the law
    /// cannot be evaluated at θ₁ ≤ 0.
    struct Flat(Vec<f64>);

    impl Curve for Flat {
        fn dim(&self) -> usize {
            2
        }
        fn count(&self) -> usize {
            self.0.len()
        }
        fn trials(&self) -> usize {
            1
        }
        fn trial(&self, _: usize) -> usize {
            0
        }
        fn observed(&self, i: usize) -> f64 {
            self.0[i]
        }
        fn model(&self, th: &[f64], _: usize, g: &mut [f64]) -> f64 {
            g[0] = 1.0;
            g[1] = 0.0;
            th[0] + 0.0 * th[1].ln()
        }
    }

    fn flat() -> (Flat, Fit) {
        let curve = Flat(vec![1.0, 1.2, 0.9, 1.1, 0.8, 1.05, 0.95]);
        let mut fit = fit::huber_fit(&curve, &[1.0, 1.0], false).unwrap();
        fit.cov = None;
        (curve, fit)
    }

    // A parameter the data do not bound gets an open interval on both sides, never a finite
    // number past which the data would fit as well: above, the search runs out; below, the
    // law cannot be fitted at θ₁ ≤ 0, and that edge is not a bound the data set.
    #[test]
    fn an_unbounded_side_is_open() {
        let (curve, fit) = flat();
        let b = interval(&curve, &fit, &[0.0, 1.0]);
        assert_eq!(b, [f64::NEG_INFINITY, f64::INFINITY]);
        // ψ = −θ₁: the search runs out below, the law fails above.
        let b = interval(&curve, &fit, &[0.0, -1.0]);
        assert_eq!(b, [f64::NEG_INFINITY, f64::INFINITY]);
        // θ₀ is bounded, and the search solves for it, not for θ₁ (c₁ = 0 there).
        let a = interval(&curve, &fit, &[1.0, 0.0]);
        assert!(a[0] < 1.0 && a[1] > 1.0 && a[1] - a[0] > 0.1, "{a:?}");
    }

    // The entry solved from the constraint is one that c moves, whatever the weights say: a
    // zero variance on θ₀ would otherwise pick θ₁ (c₁ = 0) and collapse the interval.
    #[test]
    fn the_solved_entry_is_one_the_combination_moves() {
        let q = data(2);
        let mut fit = fit::huber_fit(&q, &[1.0, 0.0], true).unwrap();
        let want = interval(&q, &fit, &[1.0, 0.0]);
        fit.cov = Some(DMatrix::from_diagonal(&DVector::from_vec(vec![0.0, 1.0])));
        let got = interval(&q, &fit, &[1.0, 0.0]);
        for k in 0..2 {
            assert!(
                (got[k] - want[k]).abs() < 1e-5 * (want[1] - want[0]),
                "{got:?} against {want:?}"
            );
        }
    }

    // A first step far inside the interval (a sandwich σ a thousand times too small) is
    // doubled out to the bound, on a law whose interval is thousands wide: the same interval.
    // Catches the outward search not taken, its steps not doubled, and its guard inverted.
    #[test]
    fn a_short_first_step_is_doubled_out_to_the_bound() {
        let mut q = data(2);
        q.y.iter_mut().for_each(|y| *y *= 1e4);
        let mut fit = fit::huber_fit(&q, &[1e4, 0.0], true).unwrap();
        let want = interval(&q, &fit, &[1.0, 0.0]);
        assert!(want[1] - want[0] > 1e3, "{want:?}");
        fit.cov = fit.cov.map(|m| m * 1e-6);
        let got = interval(&q, &fit, &[1.0, 0.0]);
        for k in 0..2 {
            assert!(
                (got[k] - want[k]).abs() < 1e-5 * (want[1] - want[0]),
                "{got:?} against {want:?}"
            );
        }
    }
}
