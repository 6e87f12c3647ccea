//! The plate fit's estimates and verdicts: k_c, k_φ, n and k_eq from θ, with the sandwich's
//! standard errors and, when asked for, the profile intervals ([`crate::identify::profile`]).

use anyhow::bail;

use super::{Interval, Options};
use crate::identify::fit::{Curve, Fit};
use crate::identify::{Correlation, Estimate, stderr};

/// The rows c of the reported quantities cᵀθ: (k_c, k_φ, n, k_eq) of θ = [k_eq, k_c, n], or
/// (k_eq, n) of θ = [k_eq, n].
pub(super) fn combinations(dim: usize, b_ref: f64) -> Vec<Vec<f64>> {
    if dim == 3 {
        let rows = [
            [0.0, 1.0, 0.0],
            [1.0, -1.0 / b_ref, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
        ];
        rows.iter().map(|r| r.to_vec()).collect()
    } else {
        vec![vec![1.0, 0.0], vec![0.0, 1.0]]
    }
}

/// The profile intervals of [`combinations`] when `opt` asks for them (none otherwise).
pub(super) fn profiles(
    curve: &dyn Curve,
    fit: &Fit,
    b_ref: f64,
    opt: &Options,
) -> anyhow::Result<Vec<[f64; 2]>> {
    if opt.interval == Interval::Laplace {
        return Ok(Vec::new());
    }
    if opt.sinkage_sd > 0.0 {
        bail!(
            "profile intervals of an errors-in-variables fit are not built (its latent sinkages would be held at their fitted values, which narrows the interval); use the sandwich's"
        );
    }
    let rows = combinations(fit.theta.len(), b_ref);
    crate::identify::profile::intervals(curve, fit, opt.noise, &rows)
}

fn mm(b: f64) -> String {
    format!("{:.1} mm", b * 1e3)
}

/// The estimates of a fit of θ = [k_eq, k_c, n] (several sizes) or [k_eq, n] (one).
/// `profiles`: the profile intervals of [`combinations`], or empty.
pub(super) fn estimates(
    fit: &Fit,
    sizes: &[f64],
    b_ref: f64,
    opt: &Options,
    profiles: &[[f64; 2]],
) -> (Vec<Estimate>, Option<Correlation>) {
    if fit.theta.len() == 3 {
        split_estimates(fit, sizes, b_ref, opt, profiles)
    } else {
        one_size_estimates(fit, sizes, b_ref, profiles)
    }
}

/// One plate size (or a split the data cannot make): k_eq and n; k_c and k_φ without values.
fn one_size_estimates(
    fit: &Fit,
    sizes: &[f64],
    b_ref: f64,
    profiles: &[[f64; 2]],
) -> (Vec<Estimate>, Option<Correlation>) {
    let th = &fit.theta;
    let pr = |k: usize| profiles.get(k).copied();
    let sd = |k: usize| stderr(fit.cov.as_ref().map(|c| c[(k, k)]));
    let why = if sizes.len() == 1 {
        format!(
            "one plate size (b = {}): only k_eq = kc/b + kphi is determined; plates of clearly different sizes (1.5-2x apart) separate kc from kphi",
            mm(sizes[0])
        )
    } else {
        format!(
            "plate sizes too close to separate kc from kphi at all (b = {} to {}); only k_eq at b = {} is determined",
            mm(sizes[0]),
            mm(sizes[sizes.len() - 1]),
            mm(b_ref)
        )
    };
    let k_eq = Estimate::judged_in("k_eq", "N/m^(n+2)", th[0], sd(0), pr(0), 0.0).positive();
    let n = Estimate::judged_in("n", "-", th[1], sd(1), pr(1), 0.0).positive();
    let corr = fit.cov.as_ref().map(|c| Correlation::of(&["k_eq", "n"], c));
    let kc = Estimate::undetermined("kc", "N/m^(n+1)", &why);
    let kphi = Estimate::undetermined("kphi", "N/m^(n+2)", &why);
    (vec![kc, kphi, n, k_eq], corr)
}

/// Several plate sizes: k_c = θ₁, k_φ = θ₀ − θ₁/b_ref, n = θ₂, and k_eq = θ₀.
fn split_estimates(
    fit: &Fit,
    sizes: &[f64],
    b_ref: f64,
    opt: &Options,
    profiles: &[[f64; 2]],
) -> (Vec<Estimate>, Option<Correlation>) {
    let th = &fit.theta;
    // (kc, kphi, n, k_eq) = L θ.
    let l = nalgebra::DMatrix::from_row_slice(4, 3, &combinations(3, b_ref).concat());
    let pr = |k: usize| profiles.get(k).copied();
    let v = l.clone() * nalgebra::DVector::from_column_slice(th);
    let cov = fit.cov.as_ref().map(|c| &l * c * l.transpose());
    let sd = |k: usize| stderr(cov.as_ref().map(|c| c[(k, k)]));
    let k_eq = v[3];
    let mut kc =
        Estimate::judged_in("kc", "N/m^(n+1)", v[0], sd(0), pr(0), k_eq.abs() * b_ref).non_negative();
    let mut kphi = Estimate::judged_in("kphi", "N/m^(n+2)", v[1], sd(1), pr(1), k_eq.abs()).non_negative();
    let n = Estimate::judged_in("n", "-", v[2], sd(2), pr(2), 0.0).positive();
    let k_eq = Estimate::judged_in("k_eq", "N/m^(n+2)", k_eq, sd(3), pr(3), 0.0).positive();
    let corr = cov.map(|c| Correlation::of(&["kc", "kphi", "n"], &c.view((0, 0), (3, 3)).into_owned()));
    let r = corr
        .as_ref()
        .and_then(|c| c.get("kc", "kphi"))
        .unwrap_or(f64::NAN);
    let span = sizes[sizes.len() - 1] / sizes[0];
    for e in [&mut kc, &mut kphi] {
        if span < opt.min_span && !e.reason.contains(crate::identify::NOT_A_SOIL) {
            let why = format!(
                "plate sizes too close (b = {} to {}, a span of {span:.2}x < {}x): corr(kc, kphi) = {r:.4}; only k_eq at b = {} is determined",
                mm(sizes[0]),
                mm(sizes[sizes.len() - 1]),
                opt.min_span,
                mm(b_ref)
            );
            *e = e.clone().refuse(why);
        } else if !e.identifiable {
            e.reason = format!("{}; corr(kc, kphi) = {r:.4}", e.reason);
        }
    }
    (vec![kc, kphi, n, k_eq], corr)
}
