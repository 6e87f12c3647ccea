//! The lack-of-fit F-tests with the trial as the replicate (issue 28, item 2).
//!
//! The rows of one trial share a soil bed, a placement and a zero, so their errors are
//! serially correlated and a row-level test would flag every real campaign. Here each trial is
//! one replicate: its residuals (over their spreads and the fit's scale, clipped at the Huber
//! cut as the fit clips them) are fitted against u = ln x − ū (x the sinkage or the shear
//! displacement, ū the middle of the range its group shares) by a + b u + c u², and the trial
//! is reduced to its level a, tilt b and curvature c. The trials that repeat a plate size (a
//! normal stress) are the replicates that give the pure error. Under the law, each group's mean
//! level, tilt and curvature is zero, bar what the law's parameters absorb:
//! - level: G − 2 degrees of freedom when the law's two moduli (k_c, k_φ; c, φ) are fitted to
//!   the groups' levels, G − 1 with one; not tested when every trial has its own zero offset,
//!   which takes its level;
//! - tilt: G − 1 (mostly the exponent n, or the modulus K, shared by every group);
//! - curvature: G (none of the law's parameters is mainly a curvature; n moves it a little,
//!   which makes this test somewhat conservative).
//!
//! These counts are the approximate number of directions the law's parameters take out of
//! each summary, not an exact projection.
//!
//! F = (Σ_g n_g m̄_g² / q) / (Σ_g Σ_t (m_t − m̄_g)² / (N − G)) against F(q, N − G), with N
//! trials in G groups; the verdict is at 95 % over the tests made (Bonferroni). The law's
//! parameters are the row-level fit's, not a least-squares fit to these summaries, so the
//! F distribution is an approximation; the false-alarm rate is measured in tests/identify.rs.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, FisherSnedecor};

/// The level of the whole verdict: a test rejects at `ALPHA / tests`.
pub const ALPHA: f64 = 0.05;

/// One F-test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FTest {
    /// What the trials are compared on: `level`, `tilt` or `curvature`.
    pub summary: &'static str,
    /// The F statistic.
    pub f: f64,
    /// Its degrees of freedom: (q, N − G).
    pub dof: [usize; 2],
    /// P(F(q, N − G) ≥ f).
    pub p_value: f64,
}

/// The trial-level lack-of-fit verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LackOfFit {
    /// The groups (plate sizes or normal stresses) and the trials compared.
    pub groups: usize,
    /// See `groups`.
    pub trials: usize,
    /// Trials left out: fewer than 4 rows in the range their group shares.
    pub trials_left_out: usize,
    /// The tests made.
    pub tests: Vec<FTest>,
    /// Each test's level: `ALPHA` over the number of tests.
    pub alpha_each: f64,
    /// Whether a test rejects the law.
    pub rejected: bool,
}

impl LackOfFit {
    /// The evidence, in a line, when the law is rejected.
    pub fn describe(&self, groups: &str) -> Option<String> {
        let failed: Vec<String> = self
            .tests
            .iter()
            .filter(|t| t.p_value < self.alpha_each)
            .map(|t| {
                format!(
                    "{} F({}, {}) = {:.2}, p = {:.2e}",
                    t.summary, t.dof[0], t.dof[1], t.f, t.p_value
                )
            })
            .collect();
        (!failed.is_empty()).then(|| {
            format!(
                "the {} trials' residuals differ between the {} {groups} more than their repeats allow (trial-level lack-of-fit test at {:.0} %, each at {:.4}): {}",
                self.trials,
                self.groups,
                100.0 * (1.0 - ALPHA),
                self.alpha_each,
                failed.join("; ")
            )
        })
    }
}

/// One fitted row: its trial, its group, x > 0 (sinkage or displacement) and its residual
/// over its spread and the fit's scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// The trial's index.
    pub trial: usize,
    /// The group's index (plate size, normal stress).
    pub group: usize,
    /// Sinkage [m] or shear displacement [m].
    pub x: f64,
    /// The standardized residual.
    pub r: f64,
}

/// The tests on `rows`, the law fitting `level_moduli` parameters to the groups' levels
/// (`offsets`: every trial has its own zero, no level test); `None` without replicates (N = G)
/// or with nothing to test.
pub fn tests(rows: &[Row], level_moduli: usize, offsets: bool) -> Option<LackOfFit> {
    let groups = 1 + rows.iter().map(|r| r.group).max()?;
    let trials = 1 + rows.iter().map(|r| r.trial).max()?;
    let summaries: Vec<Option<(usize, [f64; 3])>> = (0..trials).map(|t| summary(rows, t)).collect();
    let used: Vec<(usize, [f64; 3])> = summaries.iter().flatten().copied().collect();
    let n = used.len();
    let g = (0..groups).filter(|&k| used.iter().any(|s| s.0 == k)).count();
    if n <= g {
        return None;
    }
    let mut out = Vec::new();
    let absorbed = [(!offsets).then_some(level_moduli), Some(1), Some(0)];
    for (m, name) in ["level", "tilt", "curvature"].into_iter().enumerate() {
        let Some(q) = absorbed[m].and_then(|a| g.checked_sub(a)).filter(|&q| q > 0) else {
            continue;
        };
        if let Some(t) = f_test(&used, m, q, n - g) {
            out.push(FTest { summary: name, ..t });
        }
    }
    if out.is_empty() {
        return None;
    }
    let alpha_each = ALPHA / out.len() as f64;
    Some(LackOfFit {
        groups: g,
        trials: n,
        trials_left_out: summaries.iter().filter(|s| s.is_none()).count(),
        rejected: out.iter().any(|t| t.p_value < alpha_each),
        tests: out,
        alpha_each,
    })
}

/// The F-test on summary `m` of the trials (group, summaries) with `q` and `dof` degrees of
/// freedom; `None` when the trials of every group agree exactly (no pure error).
fn f_test(used: &[(usize, [f64; 3])], m: usize, q: usize, dof: usize) -> Option<FTest> {
    let groups = 1 + used.iter().map(|s| s.0).max()?;
    let (mut between, mut within) = (0.0, 0.0);
    for k in 0..groups {
        let v: Vec<f64> = used.iter().filter(|s| s.0 == k).map(|s| s.1[m]).collect();
        if v.is_empty() {
            continue;
        }
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        between += v.len() as f64 * mean * mean;
        within += v.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
    }
    if !(within > 0.0) {
        return None;
    }
    let f = (between / q as f64) / (within / dof as f64);
    let p_value = FisherSnedecor::new(q as f64, dof as f64).ok()?.sf(f);
    Some(FTest {
        summary: "",
        f,
        dof: [q, dof],
        p_value,
    })
}

/// The fewest rows of a trial in its group's shared range, and the narrowest shared range
/// (largest x over smallest) a tilt and a curvature are taken over.
const MIN_ROWS: usize = 4;
const MIN_SPAN: f64 = 1.5;

/// Trial `t`'s group and its level, tilt and curvature over the range of ln x its group
/// shares, u = (ln x − middle) / half-width in [−1, 1] so that every group's summaries are on
/// one scale; `None` with fewer than [`MIN_ROWS`] rows there, rows at fewer than 3 distinct
/// x, or a shared range narrower than [`MIN_SPAN`].
fn summary(rows: &[Row], t: usize) -> Option<(usize, [f64; 3])> {
    let group = rows.iter().find(|r| r.trial == t)?.group;
    let (lo, hi) = shared_range(rows, group)?;
    let (mid, half) = (0.5 * (lo.ln() + hi.ln()), 0.5 * (hi.ln() - lo.ln()));
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.trial == t && r.x >= lo && r.x <= hi)
        .map(|r| ((r.x.ln() - mid) / half, r.r))
        .collect();
    let mut xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    if pts.len() < MIN_ROWS || xs.len() < 3 {
        return None;
    }
    quadratic(&pts).map(|c| (group, c))
}

/// The range of x every trial of `group` with at least [`MIN_ROWS`] rows reached (a short
/// trial, left out, does not narrow it); `None` when narrower than [`MIN_SPAN`].
fn shared_range(rows: &[Row], group: usize) -> Option<(f64, f64)> {
    let mut trials: Vec<usize> = rows
        .iter()
        .filter(|r| r.group == group)
        .map(|r| r.trial)
        .collect();
    trials.sort_unstable();
    trials.dedup();
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for t in trials {
        let x: Vec<f64> = rows.iter().filter(|r| r.trial == t).map(|r| r.x).collect();
        if x.len() >= MIN_ROWS {
            lo = lo.max(x.iter().copied().fold(f64::INFINITY, f64::min));
            hi = hi.min(x.iter().copied().fold(0.0, f64::max));
        }
    }
    (lo > 0.0 && hi >= MIN_SPAN * lo && hi.is_finite()).then_some((lo, hi))
}

/// Least squares of r on (1, u, u²), u in [−1, 1]: the coefficients, `None` when the normal
/// matrix is ill-conditioned (its smallest eigenvalue under 10⁻⁸ of its largest).
fn quadratic(pts: &[(f64, f64)]) -> Option<[f64; 3]> {
    let mut a = nalgebra::Matrix3::<f64>::zeros();
    let mut y = nalgebra::Vector3::<f64>::zeros();
    for &(u, r) in pts {
        let basis = nalgebra::Vector3::new(1.0, u, u * u);
        a += basis * basis.transpose();
        y += basis * r;
    }
    let eig = a.symmetric_eigenvalues();
    if !(eig.min() > 1e-8 * eig.max()) {
        return None;
    }
    let c = a.try_inverse()? * y;
    c.iter().all(|v| v.is_finite()).then(|| [c[0], c[1], c[2]])
}

/// The rows of a fit: its residuals over their spreads and its scale, clipped at the Huber
/// cut; `at(i)` gives row i's (trial, group, x), `None` to leave it out (x ≤ 0).
pub fn rows(fit: &super::fit::Fit, at: impl Fn(usize) -> Option<(usize, usize, f64)>) -> Vec<Row> {
    let scale = if fit.scale > 0.0 { fit.scale } else { 1.0 };
    let cut = super::fit::HUBER_C;
    fit.standardized()
        .into_iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let (trial, group, x) = at(i)?;
            (x > 0.0).then(|| Row {
                trial,
                group,
                x,
                r: (r / scale).clamp(-cut, cut),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Published critical values (F tables, e.g. NIST/SEMATECH e-Handbook 1.3.6.7.3): the upper
    /// 5 % point of F(1, 10) is 4.965, of F(2, 3) 9.552, of F(3, 6) 4.757.
    #[test]
    fn the_f_tail_matches_the_tables() {
        for (d1, d2, x) in [(1.0, 10.0, 4.965), (2.0, 3.0, 9.552), (3.0, 6.0, 4.757)] {
            let p = FisherSnedecor::new(d1, d2).unwrap().sf(x);
            assert!((p - 0.05).abs() < 2e-4, "F({d1}, {d2}) at {x}: {p}");
        }
    }

    fn campaign(shift: f64, seed: u64) -> Vec<Row> {
        curved(shift, 0.0, seed)
    }

    /// As `campaign`, with `bend` × (ln x − the middle)² added to every group.
    fn curved(shift: f64, bend: f64, seed: u64) -> Vec<Row> {
        // Three groups, three trials each, 12 rows from x = 1 mm to 30 mm; residuals of unit
        // noise plus a trial effect, and `shift` added to group 2's tilt.
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut noise = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0
        };
        let mut rows = Vec::new();
        for trial in 0..9 {
            let group = trial / 3;
            let effect = 0.3 * noise();
            for k in 0..12 {
                let x = 0.001 * 30f64.powf(k as f64 / 11.0);
                let tilt = if group == 2 {
                    shift * (x / 0.0055).ln()
                } else {
                    0.0
                };
                let u = (x / 0.0055).ln();
                rows.push(Row {
                    trial,
                    group,
                    x,
                    r: effect + tilt + bend * u * u + 0.3 * noise(),
                });
            }
        }
        rows
    }

    /// A tilt in one group is rejected, and a curvature common to every group (which no law
    /// parameter takes); neither is not (at most 10 % of 200 seeds). Catches a between-group
    /// sum taken about the grand mean (the common curvature would hide), or a test of the
    /// wrong tail.
    #[test]
    fn a_group_with_its_own_tilt_is_rejected() {
        let rejected = (0..50)
            .filter(|&s| tests(&campaign(0.3, s), 0, false).unwrap().rejected)
            .count();
        assert!(rejected >= 45, "{rejected} of 50");
        let bent = (0..50)
            .filter(|&s| tests(&curved(0.0, 0.15, s), 0, false).unwrap().rejected)
            .count();
        assert!(bent >= 45, "{bent} of 50");
        let alarms = (0..200)
            .filter(|&s| tests(&campaign(0.0, s), 0, false).unwrap().rejected)
            .count();
        assert!(alarms <= 20, "{alarms} of 200");
        let r = tests(&campaign(0.3, 1), 0, false).unwrap();
        assert_eq!((r.groups, r.trials, r.trials_left_out), (3, 9, 0));
        assert_eq!(r.tests.len(), 3);
        assert_eq!(r.tests[0].dof, [3, 6]);
        assert_eq!(r.tests[1].dof, [2, 6]);
        assert_eq!(r.tests[2].dof, [3, 6]);
        assert!(r.describe("plate sizes").unwrap().contains("tilt F(2, 6)"));
        // With offsets there is no level test.
        let r = tests(&campaign(0.0, 1), 2, true).unwrap();
        assert!(r.tests.iter().all(|t| t.summary != "level"));
    }

    /// A group whose trials are all too short is left out of G and of the degrees of
    /// freedom; its trials are counted as left out.
    #[test]
    fn a_group_without_usable_trials_is_not_counted() {
        let rows: Vec<Row> = campaign(0.0, 2)
            .into_iter()
            .filter(|r| r.group != 1 || r.x < 0.002)
            .collect();
        let r = tests(&rows, 0, false).unwrap();
        assert_eq!((r.groups, r.trials, r.trials_left_out), (2, 6, 3));
        assert_eq!(r.tests[0].dof, [2, 4]);
    }

    /// One trial per group gives no pure error: no test.
    #[test]
    fn no_repeats_no_test() {
        let rows: Vec<Row> = campaign(0.0, 3)
            .into_iter()
            .filter(|r| r.trial % 3 == 0)
            .collect();
        assert!(tests(&rows, 2, false).is_none());
    }
}
