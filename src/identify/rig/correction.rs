//! The bias correction by indirect inference: the binding function b(θ) from the recordings'
//! scenarios run again at soil θ, solved for b(θ̃) = θ̂ by Newton–Broyden steps.

use super::fits::fit_all;
use super::*;

/// Simulations per evaluation of the binding function, each with its own noise seed (none
/// the recording's): b(θ) is their fits' mean, and θ̃'s covariance carries their noise as the
/// factor 1 + 1/S (Gouriéroux, Monfort & Renault 1993). The same seeds at every θ (common
/// random numbers) keep b smooth for Newton's method.
pub(super) const SIMULATIONS: u64 = 2;

/// The noise seed of simulation `s` of a recording made with `seed`.
pub(super) fn simulation_seed(seed: u64, s: u64) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(7919 * s)
}

/// Newton steps of the bias correction, at most.
pub(super) const BIAS_ITERATIONS: usize = 8;

/// The correction has converged when θ̂ − b(θ̃) is below this many standard errors of θ̂.
pub(super) const BIAS_TOLERANCE: f64 = 0.05;

/// A Newton iteration that stalls within this many standard errors is taken as converged
/// (the misfit is reported).
pub(super) const STALL_TOLERANCE: f64 = 0.25;

/// The smallest ∂u(b)ₖ/∂uₖ of a component the correction solves for: below it the
/// closed-form fit barely follows the soil's value (a relative change of the soil's shows as a
/// quarter of it or less in the fit), so that inverting it would amplify the fit's error
/// fourfold or more: the recordings do not identify it.
pub(super) const MIN_SENSITIVITY: f64 = 0.25;

/// Relative step of the binding function's finite-difference Jacobian.
pub(super) const JACOBIAN_STEP: f64 = 0.01;

/// The binding function of a set of recordings: θ (the plate fit's θ, then the stroke fit's)
/// → the closed-form fit of their scenarios run again at the soil θ stands for.
pub(super) struct Binding<'a> {
    pub(super) rigs: &'a [Rig],
    pub(super) analogue: &'a Soil,
    pub(super) opt: &'a Options,
    pub(super) raw: &'a Identified,
    pub(super) plate_dim: usize,
    pub(super) theta: Vec<f64>,
    pub(super) sd: Vec<f64>,
    pub(super) cov: DMatrix<f64>,
    pub(super) coords: Coords,
}

/// The root of the binding function: θ̃, its covariance, and the diagonal of J (1: the fit
/// follows the soil unbiased; 0: it does not see the parameter).
pub(super) struct Solved {
    pub(super) theta: Vec<f64>,
    pub(super) cov: Option<DMatrix<f64>>,
    pub(super) sensitivity: Vec<f64>,
    /// The components solved for (the others held by construction: the strokes' K).
    pub(super) free: Vec<bool>,
    /// max |θ̂ − b(θ̃)| over them, in standard errors.
    pub(super) misfit: f64,
}

impl<'a> Binding<'a> {
    pub(super) fn new(
        rigs: &'a [Rig],
        raw: &'a Identified,
        analogue: &'a Soil,
        opt: &'a Options,
    ) -> Binding<'a> {
        let fits: Vec<&Fit> = raw
            .plate
            .iter()
            .map(|p| &p.fit)
            .chain(raw.shear.iter().map(|s| &s.fit))
            .collect();
        let plate_dim = raw.plate.as_ref().map_or(0, |p| p.fit.theta.len());
        let theta: Vec<f64> = fits.iter().flat_map(|f| f.theta.iter().copied()).collect();
        let d = theta.len();
        let mut cov = DMatrix::zeros(d, d);
        let mut at = 0;
        for f in &fits {
            let n = f.theta.len();
            let c = f
                .cov
                .clone()
                .unwrap_or_else(|| DMatrix::from_element(n, n, f64::NAN));
            cov.view_mut((at, at), (n, n)).copy_from(&c);
            at += n;
        }
        let sd = (0..d)
            .map(|k| crate::identify::stderr(Some(cov[(k, k)])))
            .collect();
        // θ: [k_eq, (k_c,) n], then [τ, (tan φ,) K]: all but k_c, n and tan φ are logarithms.
        let shear_dim = d - plate_dim;
        let log = (0..d)
            .map(|k| match k.checked_sub(plate_dim) {
                None => k == 0,
                Some(s) => s == 0 || s == shear_dim - 1,
            })
            .collect();
        let plate = raw.plate.as_ref().map(|p| {
            let zs: Vec<f64> = p.points.iter().map(|q| q.1).filter(|z| *z > 0.0).collect();
            let lz = zs.iter().map(|z| z.ln()).sum::<f64>() / zs.len().max(1) as f64;
            (plate_dim - 1, lz)
        });
        Binding {
            rigs,
            analogue,
            opt,
            raw,
            plate_dim,
            theta,
            sd,
            cov,
            coords: Coords { log, plate },
        }
    }

    /// The names of θ's components.
    pub(super) fn names(&self) -> Vec<String> {
        let plate = match self.plate_dim {
            3 => vec!["k_eq", "kc", "n"],
            _ => vec!["k_eq", "n"],
        };
        let shear = match self.theta.len() - self.plate_dim {
            3 => vec!["tau_ref_pa", "tan_phi", "shear_modulus_k_m"],
            2 => vec!["tau_max_pa", "shear_modulus_k_m"],
            _ => vec![],
        };
        plate.into_iter().chain(shear).map(String::from).collect()
    }

    /// The soil θ stands for: the analogue with the moduli, n, the shear strength and K of θ.
    pub(super) fn soil(&self, th: &[f64]) -> Soil {
        let mut s = self.analogue.clone();
        let np = self.plate_dim;
        if let Some(p) = &self.raw.plate {
            crate::identify::bekker_soil(&mut s, &th[..np], p.b_ref_m);
        }
        if let Some(sh) = &self.raw.shear {
            crate::identify::shear_soil(&mut s, &th[np..], sh.sigma_ref_pa, sh.plate_area_m2);
        }
        s
    }

    /// b(θ).
    pub(super) fn eval(&self, th: &[f64]) -> anyhow::Result<Vec<f64>> {
        let soil = self.soil(th);
        soil.validate()
            .map_err(|e| anyhow::anyhow!("the soil at θ = {th:?} is not a soil: {e}"))?;
        let mut out = vec![0.0; th.len()];
        for s in 1..=SIMULATIONS {
            let sims: Vec<Rig> = self
                .rigs
                .iter()
                .map(|r| r.simulate(&soil, simulation_seed(r.seed, s)))
                .collect::<anyhow::Result<_>>()?;
            let f = fit_all(&sims, self.analogue, self.opt)?;
            let theta: Vec<f64> = f
                .plate
                .fit
                .theta
                .iter()
                .chain(f.shear.iter().flat_map(|s| &s.fit.theta))
                .copied()
                .collect();
            if theta.len() != th.len() {
                bail!(
                    "the re-simulated recordings fit another form ({} parameters, not {})",
                    theta.len(),
                    th.len()
                );
            }
            for (o, t) in out.iter_mut().zip(theta) {
                *o += t / SIMULATIONS as f64;
            }
        }
        Ok(out)
    }

    /// ∂u(b)/∂u at `u` (where u(b) is `bu`), by forward differences in u, for the columns in
    /// `cols` (the others zero).
    pub(super) fn jacobian(&self, u: &[f64], bu: &[f64], cols: &[bool]) -> anyhow::Result<DMatrix<f64>> {
        let d = u.len();
        let mut j = DMatrix::zeros(d, d);
        for k in (0..d).filter(|&k| cols[k]) {
            let h = JACOBIAN_STEP * self.coords.scale(k, u[k]);
            let mut t = u.to_vec();
            t[k] += h;
            let b = self.coords.to_u(&self.eval(&self.coords.from_u(&t))?);
            for i in 0..d {
                j[(i, k)] = (b[i] - bu[i]) / h;
            }
        }
        Ok(j)
    }

    /// The largest |θ̂ − b| over the components in `free`, in standard errors of θ̂.
    pub(super) fn misfit(&self, b: &[f64], free: &[bool]) -> f64 {
        (0..b.len())
            .filter(|&k| free[k])
            .map(|k| ((self.theta[k] - b[k]) / self.sd[k]).abs())
            .fold(0.0, f64::max)
    }

    /// Newton's method on u(b(θ(u))) = u(θ̂), in the coordinates u ([`Coords`]) in which the
    /// binding function is nearly linear, each step halved until it fits better. A fitted
    /// component the fit does not follow (∂u(b)ₖ/∂uₖ < [`MIN_SENSITIVITY`] at θ̂) is an error.
    pub(super) fn solve(&self) -> anyhow::Result<Solved> {
        let c = &self.coords;
        let d = self.theta.len();
        let target = c.to_u(&self.theta);
        // A component the fit holds by construction (zero variance: the strokes' K) is left
        // out; every other must have a standard error and be followed by the fit.
        let free: Vec<bool> = (0..d).map(|k| self.sd[k] != 0.0).collect();
        let names = self.names();
        if let Some(k) = (0..d).find(|&k| free[k] && !self.sd[k].is_finite()) {
            bail!("the closed-form fit gives {} no standard error", names[k]);
        }
        let mut u = target.clone();
        let mut b = self.eval(&self.theta)?;
        let j0 = self.jacobian(&u, &c.to_u(&b), &free)?;
        let unseen: Vec<String> = (0..d)
            .filter(|&k| free[k] && j0[(k, k)] < MIN_SENSITIVITY)
            .map(|k| format!("{} (d u_fit / d u_soil = {:.3})", names[k], j0[(k, k)]))
            .collect();
        if !unseen.is_empty() {
            bail!(
                "the closed-form fit does not follow the soil's {} (below {MIN_SENSITIVITY}, u the log of a modulus or strength): inverting it would amplify its error fourfold or more",
                unseen.join(", ")
            );
        }
        // Broyden's update of J between steps; J afresh at the root for the covariance.
        let mut j = j0.clone();
        for _ in 0..BIAS_ITERATIONS {
            let bu = c.to_u(&b);
            if self.misfit(&b, &free) < BIAS_TOLERANCE {
                return self.root(&u, &b, free);
            }
            let r = nalgebra::DVector::from_fn(d, |k, _| if free[k] { target[k] - bu[k] } else { 0.0 });
            let step = decoupled(&j, &free)
                .try_inverse()
                .context("the binding function's Jacobian is singular")?
                * r;
            let mut lambda = 1.0;
            loop {
                let next: Vec<f64> = u.iter().zip(step.iter()).map(|(u, s)| u + lambda * s).collect();
                match self.eval(&c.from_u(&next)) {
                    Ok(nb) if self.misfit(&nb, &free) < self.misfit(&b, &free) => {
                        let nbu = c.to_u(&nb);
                        let diff = |x: &[f64], y: &[f64]| {
                            nalgebra::DVector::from_fn(d, |k, _| if free[k] { x[k] - y[k] } else { 0.0 })
                        };
                        broyden(&mut j, &diff(&next, &u), &diff(&nbu, &bu));
                        (u, b) = (next, nb);
                        break;
                    }
                    Err(e) if lambda < 1.0 / 32.0 => return Err(e),
                    // The fit's robust weights switch as the soil moves: b(θ) has steps,
                    // mostly of a few hundredths of a standard error (one of the twelve
                    // single-recording seeds of tests/identify_rig.rs stalls at 0.29),
                    // below which Newton stalls.
                    _ if lambda < 1.0 / 32.0 && self.misfit(&b, &free) < STALL_TOLERANCE => {
                        return self.root(&u, &b, free);
                    }
                    _ if lambda < 1.0 / 32.0 => bail!(
                        "Newton's method on the binding function stalled at a misfit of {:.3} standard errors",
                        self.misfit(&b, &free)
                    ),
                    _ => lambda *= 0.5,
                }
            }
        }
        bail!(
            "Newton's method on the binding function did not converge in {BIAS_ITERATIONS} steps (misfit {:.3} standard errors)",
            self.misfit(&b, &free)
        )
    }

    /// The solution at `u` (where b is `b`): J afresh there for the covariance.
    pub(super) fn root(&self, u: &[f64], b: &[f64], free: Vec<bool>) -> anyhow::Result<Solved> {
        let c = &self.coords;
        let j = self.jacobian(u, &c.to_u(b), &free)?;
        let misfit = self.misfit(b, &free);
        Ok(self.solved(c.from_u(u), &j, free, misfit))
    }

    /// θ̃ with its covariance (1 + 1/S) J_θ⁻¹ Σ̂ J_θ⁻ᵀ, J_θ = ∂b/∂θ from the u-space Jacobian
    /// `ju` (a component held by construction has zero variance, and stays so).
    pub(super) fn solved(&self, theta: Vec<f64>, ju: &DMatrix<f64>, free: Vec<bool>, misfit: f64) -> Solved {
        let c = &self.coords;
        let d = theta.len();
        // u(b) at θ̃ is u(θ̂): J_θ = T'(θ̂)⁻¹ J_u T'(θ̃).
        let jt = c
            .derivative(&self.theta)
            .try_inverse()
            .map(|ti| ti * decoupled(ju, &free) * c.derivative(&theta));
        let sigma = DMatrix::from_fn(
            d,
            d,
            |i, j| if free[i] && free[j] { self.cov[(i, j)] } else { 0.0 },
        );
        let inflation = 1.0 + 1.0 / SIMULATIONS as f64;
        let cov = jt
            .and_then(|j| j.try_inverse())
            .map(|inv| &inv * sigma * inv.transpose() * inflation)
            .filter(|m| m.iter().all(|x| x.is_finite()));
        Solved {
            sensitivity: (0..d).map(|k| if free[k] { ju[(k, k)] } else { 0.0 }).collect(),
            theta,
            cov,
            free,
            misfit,
        }
    }
}

/// Broyden's update of `j` for a step `du` that moved u(b) by `db`:
/// J += (Δb − J Δu) Δuᵀ / Δuᵀ Δu.
pub(super) fn broyden(j: &mut DMatrix<f64>, du: &nalgebra::DVector<f64>, db: &nalgebra::DVector<f64>) {
    let norm = du.dot(du);
    if norm > 0.0 {
        *j += (db - &*j * du) * du.transpose() / norm;
    }
}

/// `j` with the rows and columns of the components not in `free` replaced by the identity's.
pub(super) fn decoupled(j: &DMatrix<f64>, free: &[bool]) -> DMatrix<f64> {
    DMatrix::from_fn(j.nrows(), j.ncols(), |r, c| match (free[r], free[c]) {
        (true, true) => j[(r, c)],
        _ if r == c => 1.0,
        _ => 0.0,
    })
}

/// The coordinates u of θ the correction works in: the logarithm of each modulus, K and τ
/// (relative changes), and for the plate ln p_ref = ln k_eq + n ln z_ref, the pressure at the
/// data's typical sinkage z_ref, in place of ln k_eq (k_eq is stated at z = 1 m, so that it
/// and n are nearly collinear over millimetres of sinkage).
pub(super) struct Coords {
    /// Which components are logarithms.
    pub(super) log: Vec<bool>,
    /// The index of n and ln z_ref, for u₀ (`None` without a plate fit).
    pub(super) plate: Option<(usize, f64)>,
}

impl Coords {
    pub(super) fn to_u(&self, th: &[f64]) -> Vec<f64> {
        let mut u: Vec<f64> = th
            .iter()
            .zip(&self.log)
            .map(|(t, &l)| if l { t.ln() } else { *t })
            .collect();
        if let Some((n, lz)) = self.plate {
            u[0] += th[n] * lz;
        }
        u
    }

    pub(super) fn from_u(&self, u: &[f64]) -> Vec<f64> {
        let mut v = u.to_vec();
        if let Some((n, lz)) = self.plate {
            v[0] -= u[n] * lz;
        }
        v.iter()
            .zip(&self.log)
            .map(|(x, &l)| if l { x.exp() } else { *x })
            .collect()
    }

    /// ∂u/∂θ at θ.
    pub(super) fn derivative(&self, th: &[f64]) -> DMatrix<f64> {
        let d = th.len();
        let mut m = DMatrix::from_fn(d, d, |i, j| match (i == j, self.log[i]) {
            (true, true) => 1.0 / th[i],
            (true, false) => 1.0,
            _ => 0.0,
        });
        if let Some((n, lz)) = self.plate {
            m[(0, n)] += lz;
        }
        m
    }

    /// The size of a step in u_k: 1 for a logarithm, else |u_k| (at least 1e-3).
    pub(super) fn scale(&self, k: usize, u: f64) -> f64 {
        if self.log[k] { 1.0 } else { u.abs().max(1e-3) }
    }
}

/// `cur` with each estimate's bias (the uncorrected value less the corrected one) in its
/// reason and in the report.
pub(super) fn annotated(raw: &Identified, mut cur: Identified) -> Identified {
    let mut bias = Vec::new();
    if let (Some(r), Some(c)) = (&raw.plate, cur.plate.as_mut()) {
        annotate(&r.parameters, &mut c.parameters, &mut bias);
    }
    if let (Some(r), Some(c)) = (&raw.shear, cur.shear.as_mut()) {
        annotate(&r.parameters, &mut c.parameters, &mut bias);
    }
    if let Some(r) = cur.rig.as_mut() {
        r.bias = bias;
    }
    cur
}

pub(super) fn annotate(raw: &[Estimate], cur: &mut [Estimate], bias: &mut Vec<Bias>) {
    for (e, r) in cur.iter_mut().zip(raw) {
        let (Some(v), Some(sd), Some(now)) = (r.value, r.stderr, e.value) else {
            continue;
        };
        // A value held by construction (no variance) is not corrected.
        if !(sd > 0.0 && sd.is_finite()) {
            continue;
        }
        let b = v - now;
        let in_stderr = b / sd;
        let what = if in_stderr.abs() > 1.0 {
            "the closed-form model is misspecified here"
        } else {
            "within one standard error"
        };
        e.reason = format!(
            "{}; bias of the closed-form fit {} ({in_stderr:+.2} sigma: {what}), corrected",
            e.reason,
            crate::identify::short(b)
        );
        bias.push(Bias {
            name: e.name.clone(),
            bias: b,
            in_stderr,
        });
    }
}
