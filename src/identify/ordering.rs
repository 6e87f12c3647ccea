//! The lack-of-fit verdict on plate sizes: Bekker's law with k_c, k_φ ≥ 0 orders the pressures
//! of two plate sizes at equal sinkage, p(b₁)/p(b₂) = (k_c/b₁ + k_φ)/(k_c/b₂ + k_φ) in
//! [1, b₂/b₁] for b₁ < b₂; data outside that order no positive moduli describe (issue 28).

use serde::Serialize;

/// Two plate sizes whose pressures at one sinkage are out of the order Bekker's law allows:
/// with k_c, k_φ ≥ 0, p(b₁)/p(b₂) = (k_c/b₁ + k_φ)/(k_c/b₂ + k_φ) lies in [1, b₂/b₁] for b₁ < b₂
/// (the smaller plate needs at least the larger one's pressure, at most b₂/b₁ times it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Misordered {
    /// The smaller and the larger plate's b [m].
    pub b_small_m: f64,
    /// See `b_small_m`.
    pub b_large_m: f64,
    /// The sinkage compared at: the geometric middle of the sinkages both plates reached [m].
    pub sinkage_m: f64,
    /// p(b_small) / p(b_large) at equal sinkage, at the fit's exponent n.
    pub ratio: f64,
    /// Its standard error (delta method over the two sizes' amplitudes).
    pub ratio_stderr: f64,
    /// What the law allows: [1, b_large / b_small].
    pub allowed: [f64; 2],
}

impl Misordered {
    /// The evidence, in a line.
    pub fn describe(&self) -> String {
        format!(
            "at {:.1} mm of sinkage the {:.1} mm plate needs {:.3} ± {:.3} times the pressure of the {:.1} mm plate; Bekker's law with k_c, k_φ ≥ 0 allows {:.3} to {:.3}",
            self.sinkage_m * 1e3,
            self.b_small_m * 1e3,
            self.ratio,
            1.96 * self.ratio_stderr,
            self.b_large_m * 1e3,
            self.allowed[0],
            self.allowed[1]
        )
    }
}

/// The standard normal's `p` quantile (Acklam's rational approximation, |error| < 1.2e-9).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383577518672690e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The pairs of plate sizes of `points` ((b, z, p), tared) whose pressures at equal sinkage are
/// out of Bekker's order, each pair tested two-sided at 95 % with a Bonferroni correction over
/// the pairs, the standard errors heteroscedasticity-consistent (the rows within a trial are
/// taken as independent: a trial's serial correlation is not in them). At the fit's exponent `n` each
/// size's pressure is a_b zⁿ, a_b by least squares over its points (its standard error from
/// their scatter about it), so the ratio of two sizes' pressures is a_small / a_large at every
/// sinkage; it is reported at the geometric middle of the sinkages both reached.
pub(super) fn misordered(points: &[(f64, f64, f64)], sizes: &[f64], n: f64) -> Vec<Misordered> {
    let fits: Vec<Option<(f64, f64, [f64; 2])>> = sizes
        .iter()
        .map(|&b| {
            let pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| (p.0 - b).abs() <= 1e-9 * b && p.1 > 0.0)
                .map(|p| (p.1, p.2))
                .collect();
            if pts.len() < 3 {
                return None;
            }
            let szz: f64 = pts.iter().map(|p| p.0.powf(2.0 * n)).sum();
            let a = pts.iter().map(|p| p.1 * p.0.powf(n)).sum::<f64>() / szz;
            // White's heteroscedasticity-consistent variance of a (the errors grow with the
            // force), with the n/(n − 1) correction.
            let m = pts.len() as f64;
            let meat: f64 = pts
                .iter()
                .map(|p| (p.0.powf(n) * (p.1 - a * p.0.powf(n))).powi(2))
                .sum();
            let var = meat / (szz * szz) * m / (m - 1.0);
            let lo = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
            let hi = pts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
            (a > 0.0 && szz > 0.0).then(|| (a, var.sqrt(), [lo, hi]))
        })
        .collect();
    // Two-sided at 95 % over all the pairs (Bonferroni).
    let pairs = sizes.len() * sizes.len().saturating_sub(1) / 2;
    let z = normal_quantile(1.0 - 0.025 / pairs.max(1) as f64);
    let mut out = Vec::new();
    for i in 0..sizes.len() {
        for j in i + 1..sizes.len() {
            let (Some(fi), Some(fj)) = (fits[i], fits[j]) else {
                continue;
            };
            let ((small, fs), (large, fl)) = if sizes[i] < sizes[j] {
                ((i, fi), (j, fj))
            } else {
                ((j, fj), (i, fi))
            };
            let ratio = fs.0 / fl.0;
            // Delta method on a ratio of independent estimates.
            let se = ratio * ((fs.1 / fs.0).powi(2) + (fl.1 / fl.0).powi(2)).sqrt();
            let allowed = [1.0, sizes[large] / sizes[small]];
            if ratio + z * se < allowed[0] || ratio - z * se > allowed[1] {
                let (lo, hi) = (fs.2[0].max(fl.2[0]), fs.2[1].min(fl.2[1]));
                out.push(Misordered {
                    b_small_m: sizes[small],
                    b_large_m: sizes[large],
                    sinkage_m: (lo * hi).sqrt(),
                    ratio,
                    ratio_stderr: se,
                    allowed,
                });
            }
        }
    }
    out
}
