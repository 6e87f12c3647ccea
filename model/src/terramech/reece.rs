//! Draught force Fd: Reece's fundamental earthmoving equation (paper eq. 2; Reece 1965,
//! after Terzaghi 1943), with the failure angle β chosen to minimise the total passive force.
//!
//! ```text
//! F   = w (γ z² N_γ + c z N_c + q z N_q + c_a z N_ca)      resultant on the leg face [N]
//! Fd  = F sin(α + δ)                                        horizontal component [N]
//! ```
//! w is the width of the face cutting the soil (the foot width across travel) [m], z the
//! sinkage [m], γ = ρ g [N/m³], c cohesion [Pa], q surcharge [Pa], c_a adhesion [Pa]. The
//! resultant acts at δ to the face normal, hence the horizontal component for a face at rake α
//! (McKyes 1985). The paper's eq. 2 writes z³ and z² for what is w z² and w z here: its
//! per-unit-width force times the width.
//!
//! **Failure angle.** β is not a soil property. It is the angle that minimises F(β) for the
//! actual γ, c, q, c_a and z (the stricter of the two rules in the reference notes; McKyes'
//! shortcut minimises N_γ alone). The search is a 1-D bounded one over the β where D(β) > 0: a
//! coarse grid brackets the minimum, then golden-section search refines it to 1e-10 rad.

use super::error::ParamError;
use super::mckyes::{self, NFactors};

/// Which N-factors to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DraughtModel {
    /// McKyes 2-D planar wedge (the default; what the paper's numbers are consistent with).
    #[default]
    Planar2d,
    /// McKyes–Ali 3-D wedge with side crescents, for narrow legs (w ≲ z).
    SideCrescent3d,
}

impl DraughtModel {
    /// Short name used in reports and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            DraughtModel::Planar2d => "mckyes-2d",
            DraughtModel::SideCrescent3d => "mckyes-ali-3d",
        }
    }
}

/// Everything Reece's equation needs for one leg face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DraughtInput {
    /// Rake angle α of the face from the horizontal [rad], in (0, π/2].
    pub rake: f64,
    /// Soil friction angle φ [rad].
    pub phi: f64,
    /// Soil–leg friction angle δ [rad].
    pub delta: f64,
    /// Unit weight γ = ρ g [N/m³].
    pub unit_weight: f64,
    /// Cohesion c [Pa].
    pub cohesion: f64,
    /// Adhesion c_a [Pa].
    pub adhesion: f64,
    /// Surcharge q [Pa] on the soil surface ahead of the leg.
    pub surcharge: f64,
    /// Working depth (sinkage) z [m] ≥ 0.
    pub depth: f64,
    /// Face width w [m] > 0.
    pub width: f64,
}

/// The solved draught: the optimal failure angle, its factors and the forces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Draught {
    /// Which factors were used.
    pub model: DraughtModel,
    /// β* as its solver gave it ([`Draught::failure_angle`]).
    beta: FailureAngle,
    /// The factors at β*.
    pub factors: NFactors,
    /// Resultant F on the face [N].
    pub resultant: f64,
    /// Horizontal component Fd = F sin(α + δ) [N].
    pub horizontal: f64,
    /// How far ahead of the leg the rupture surface reaches the surface, r = z (cot α + cot β*) [m].
    pub rupture_distance: f64,
}

/// Above this r/z the planar wedge is a sliver reaching far ahead of the leg. That is where
/// Coulomb-type planar factors are known to overpredict passive resistance badly (large δ + φ);
/// log-spiral factors (Hettiaratchi & Reece 1974) are much smaller there. Reports warn past it.
pub const RUPTURE_WARNING_RATIO: f64 = 10.0;

/// The failure angle β* as its solver found it: the closed form gives cot β*, the search β*
/// itself. The angle is computed when asked for (one atan2, about an eighth of a leg
/// evaluation), which a report does and a drawbar-pull study does not.
#[derive(Debug, Clone, Copy, PartialEq)]
enum FailureAngle {
    Cot(f64),
    Radians(f64),
}

impl Draught {
    /// Failure angle β* [rad] that minimises F.
    pub fn failure_angle(&self) -> f64 {
        match self.beta {
            FailureAngle::Cot(v) => 1.0f64.atan2(v),
            FailureAngle::Radians(beta) => beta,
        }
    }

    /// Whether the wedge is long enough (r/z > [`RUPTURE_WARNING_RATIO`]) to distrust Fd.
    pub fn is_degenerate(&self, depth: f64) -> bool {
        depth > 0.0 && self.rupture_distance > RUPTURE_WARNING_RATIO * depth
    }
}

/// Factors of `model` at `beta`, or `None` where the wedge is not physical.
pub fn factors_at(model: DraughtModel, input: &DraughtInput, beta: f64) -> Option<NFactors> {
    match model {
        DraughtModel::Planar2d => mckyes::planar_factors(input.rake, beta, input.phi, input.delta),
        DraughtModel::SideCrescent3d => {
            mckyes::side_crescent_factors(input.rake, beta, input.phi, input.delta, input.depth, input.width)
        }
    }
}

/// F(β) / (w z): the objective, finite at z = 0 so that β* has a limit as z → 0.
fn objective(input: &DraughtInput, f: &NFactors) -> f64 {
    input.unit_weight * input.depth * f.n_gamma
        + input.cohesion * f.n_c
        + input.surcharge * f.n_q
        + input.adhesion * f.n_ca
}

/// Objective at `beta`, +∞ where the wedge is not physical.
fn objective_at(model: DraughtModel, input: &DraughtInput, beta: f64, weighted: bool) -> f64 {
    match factors_at(model, input, beta) {
        Some(f) if weighted => objective(input, &f),
        Some(f) => f.n_gamma,
        None => f64::INFINITY,
    }
}

/// Grid points used to bracket the minimum before golden-section refinement.
pub const BETA_GRID_POINTS: usize = 64;

/// Solves for β* over the physical range (0, min(90°, β_max)).
///
/// For the 2-D factors, dF/dβ is analytic, negative as β → 0 (cot β grows) and positive as
/// β → β_max (D → 0): Brent's method finds its root to ~1e-15 rad in a dozen evaluations. If
/// the slope does not change sign in the range (the minimum sits at 90°), or for the 3-D
/// factors, a grid brackets the minimum and golden section refines it (to ~1e-8 rad, the √ε
/// limit of a search on function values; F itself is then exact to rounding).
///
/// If all the weights of the objective vanish (z = 0 in a soil with no cohesion, adhesion or
/// surcharge) the force is zero for every β and McKyes' rule (minimise N_γ) picks β*.
pub fn optimal_failure_angle(model: DraughtModel, input: &DraughtInput) -> f64 {
    if model == DraughtModel::Planar2d
        && let Some(beta) = planar_optimum(input)
    {
        return beta;
    }
    optimal_failure_angle_by_search(model, input)
}

/// β* of the 2-D wedge in closed form, or `None` where it does not apply (φ ≈ 0, or the
/// minimum on the boundary β = 90°), in which case the search decides.
///
/// With v = cot β, p = cot φ, a = cot α, A = α + δ and W = γ z / 2 + q, the objective is a
/// quadratic over a linear function of v (multiply N and D by v + p, using
/// cot(β + φ) = (v p − 1)/(v + p)):
/// ```text
/// G(v) = (A₂ v² + A₁ v + A₀) / (B₁ v + B₀)
/// A₂ = W + c p,  A₁ = W (a + p) + c_a (1 − a p),  A₀ = W a p + c p + c_a (p + a)
/// B₁ = cos A + p sin A,  B₀ = p cos A − sin A          (B₁ v + B₀ = D (v + p) > 0)
/// ```
/// dG/dv = 0 is the quadratic A₂B₁ v² + 2 A₂B₀ v + (A₁B₀ − A₀B₁) = 0, whose root with
/// B₁ v + B₀ > 0 is the minimum. (The unweighted case, McKyes' min N_γ, is W = 1, c = c_a = 0.)
pub fn planar_optimum(input: &DraughtInput) -> Option<f64> {
    let (_, v) = closed_optimum(input, input.phi.tan())?;
    Some(1.0f64.atan2(v))
}

/// The wedge of `input` and cot β* of its closed-form optimum ([`planar_optimum`]'s), the
/// weights those of the objective, or McKyes' min N_γ where all of them vanish; `tan_phi` is
/// tan φ of `input`.
fn closed_optimum(input: &DraughtInput, tan_phi: f64) -> Option<(PlanarWedge, f64)> {
    let wedge = PlanarWedge::with_tan_phi(input.rake, input.phi, tan_phi, input.delta)?;
    let weighted = input.unit_weight * input.depth + input.cohesion + input.surcharge + input.adhesion > 0.0;
    let (v, _) = if weighted {
        wedge.optimum(
            0.5 * input.unit_weight * input.depth + input.surcharge,
            input.cohesion,
            input.adhesion,
        )?
    } else {
        wedge.optimum(1.0, 0.0, 0.0)?
    };
    Some((wedge, v))
}

/// The planar wedge of one face, with what depends only on α, φ and δ computed once: the
/// closed-form optimum of [`planar_optimum`] without trigonometry per call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarWedge {
    /// p = cot φ.
    p: f64,
    /// a = cot α.
    a: f64,
    /// B₁ = cos A + p sin A and B₀ = p cos A − sin A, A = α + δ.
    b1: f64,
    b0: f64,
    /// sin A and cos A.
    sa: f64,
    ca: f64,
    /// The smallest admissible cot β: cot(min(90°, β_max)).
    v_min: f64,
}

impl PlanarWedge {
    /// The wedge of a face at rake `rake` in soil with friction `phi` and interface friction
    /// `delta` [rad]; `None` where the closed form does not apply (φ ≈ 0, or no wedge).
    pub fn new(rake: f64, phi: f64, delta: f64) -> Option<PlanarWedge> {
        PlanarWedge::with_tan_phi(rake, phi, phi.tan(), delta)
    }

    /// [`PlanarWedge::new`] with tan φ given (`tan_phi`, of `phi`) by a caller that needs it
    /// elsewhere too.
    pub fn with_tan_phi(rake: f64, phi: f64, tan_phi: f64, delta: f64) -> Option<PlanarWedge> {
        let beta_max = std::f64::consts::PI - (rake + delta + phi);
        if phi < 1e-6 || beta_max <= 1e-6 {
            return None;
        }
        let p = 1.0 / tan_phi;
        let (sa, ca) = (rake + delta).sin_cos();
        // The smallest admissible cot β, just inside (0, min(90°, β_max)): at 90°,
        // cot(π/2 (1 − 1e-9)) = tan(π/2 · 1e-9), its argument to rounding; at β_max =
        // π − (A + φ), cot β_max = −cot(A + φ) = (1 − p cot A)/(cot A + p), nudged inside
        // by 1e-9 of its size (no trigonometry).
        let v_min = if beta_max >= std::f64::consts::FRAC_PI_2 {
            std::f64::consts::FRAC_PI_2 * 1e-9
        } else {
            let cot_a = ca / sa;
            let v = (1.0 - p * cot_a) / (cot_a + p);
            v + 1e-9 * v.abs().max(1.0)
        };
        Some(PlanarWedge {
            p,
            a: mckyes::cot(rake),
            b1: ca + p * sa,
            b0: p * ca - sa,
            sa,
            ca,
            v_min,
        })
    }

    /// The 2-D factors at cot β = `v` from the wedge's constants alone (no trigonometry:
    /// cot(β + φ) = (v p − 1)/(v + p)); `None` where D(β) ≤ 0. [`mckyes::planar_factors`]'s.
    pub fn factors(&self, v: f64) -> Option<NFactors> {
        let u = (v * self.p - 1.0) / (v + self.p);
        let d = self.ca + self.sa * u;
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let a = self.a;
        Some(NFactors {
            n_gamma: (a + v) / (2.0 * d),
            n_c: (1.0 + v * u) / d,
            n_q: (a + v) / d,
            n_ca: (1.0 - a * u) / d,
        })
    }

    /// sin(α + δ): the horizontal share of the resultant, Fd = F sin(α + δ).
    pub fn sin_rake_delta(&self) -> f64 {
        self.sa
    }

    /// (cot β*, G(β*)) for the weights W = γ z / 2 + q, c and c_a, where G = F / (w z) is the
    /// objective; `None` when the minimum is not interior (the search decides then).
    pub fn optimum(&self, w: f64, c: f64, ca: f64) -> Option<(f64, f64)> {
        let (p, a) = (self.p, self.a);
        let (a2, a1, a0) = (
            w + c * p,
            w * (a + p) + ca * (1.0 - a * p),
            w * a * p + c * p + ca * (p + a),
        );
        let (qa, qb, qc) = (a2 * self.b1, a2 * self.b0, a1 * self.b0 - a0 * self.b1);
        if qa <= 0.0 {
            return None;
        }
        let disc = qb * qb - qa * qc;
        if disc < 0.0 {
            return None;
        }
        // Of the two roots, the larger has B₁ v + B₀ > 0 (qa > 0): the minimum. The second
        // form avoids cancellation when qb > 0.
        let v = if qb <= 0.0 {
            (-qb + disc.sqrt()) / qa
        } else {
            qc / (-qb - disc.sqrt())
        };
        let den = self.b1 * v + self.b0;
        // β* in (1e-9, hi): v below cot(1e-9) ≈ 1e9 and above v_min.
        (den > 0.0 && v > self.v_min && v < 1e9).then(|| (v, (a2 * v * v + a1 * v + a0) / den))
    }
}

/// β* by search: Brent on the analytic slope for the 2-D factors, a grid and golden section
/// for the 3-D ones (and wherever the slope does not change sign). The reference the closed
/// form is tested against.
pub fn optimal_failure_angle_by_search(model: DraughtModel, input: &DraughtInput) -> f64 {
    let weighted = input.unit_weight * input.depth + input.cohesion + input.surcharge + input.adhesion > 0.0;
    let (lo, hi) = (
        1e-9,
        physical_beta_max(input).min(std::f64::consts::FRAC_PI_2) * (1.0 - 1e-9),
    );
    if model == DraughtModel::Planar2d
        && let Some(beta) = derivative_root(input, lo, hi, weighted)
    {
        return beta;
    }
    let step = (hi - lo) / (BETA_GRID_POINTS - 1) as f64;
    let mut best = (f64::INFINITY, 0usize);
    for k in 0..BETA_GRID_POINTS {
        let v = objective_at(model, input, lo + step * k as f64, weighted);
        if v < best.0 {
            best = (v, k);
        }
    }
    let a = lo + step * best.1.saturating_sub(1) as f64;
    let b = (lo + step * (best.1 + 1) as f64).min(hi);
    golden_section(a, b, 1e-10, |beta| objective_at(model, input, beta, weighted))
}

/// The largest failure angle with D(β) > 0: β < π − (α + δ + φ), since D(β) = 0 where
/// cot(β + φ) = −cot(α + δ). No planar wedge exists when this is ≤ 0.
pub fn physical_beta_max(input: &DraughtInput) -> f64 {
    std::f64::consts::PI - (input.rake + input.delta + input.phi)
}

/// Checks that a planar failure wedge exists: α + δ + φ < 180°.
pub fn check_wedge(input: &DraughtInput) -> Result<(), ParamError> {
    if physical_beta_max(input) > 1e-6 {
        Ok(())
    } else {
        Err(ParamError::new(
            "stepping_angle_deg + soil_tool_friction_deg + friction_angle_deg",
            (input.rake + input.delta + input.phi).to_degrees(),
            "< 180 (otherwise no planar failure wedge exists in front of the leg, McKyes 1985)",
        ))
    }
}

/// dG/dβ of the 2-D objective, or `None` where the wedge is not physical.
fn objective_slope(input: &DraughtInput, beta: f64, weighted: bool) -> Option<f64> {
    let (_, d) = mckyes::planar_factors_with_derivative(input.rake, beta, input.phi, input.delta)?;
    Some(if weighted { objective(input, &d) } else { d.n_gamma })
}

/// Root of dG/dβ on [a, b] by Brent's method (inverse quadratic interpolation safeguarded
/// by bisection); `None` unless the slope is < 0 at a and > 0 at b.
fn derivative_root(input: &DraughtInput, a: f64, b: f64, weighted: bool) -> Option<f64> {
    let g = |beta: f64| objective_slope(input, beta, weighted);
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (g(a)?, g(b)?);
    if !(fa < 0.0 && fb > 0.0) {
        return None;
    }
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..100 {
        if fb.signum() == fc.signum() {
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, b, c) = (b, c, b);
            (fa, fb, fc) = (fb, fc, fb);
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 1e-16;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Some(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            // Interpolate: secant when only two points are distinct, inverse quadratic otherwise.
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let (q0, r) = (fa / fc, fb / fc);
                (
                    s * (2.0 * m * q0 * (q0 - r) - (b - a) * (r - 1.0)),
                    (q0 - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = g(b)?;
    }
    Some(b)
}

/// Minimises a unimodal `f` on [a, b] to an interval narrower than `tol`.
fn golden_section(mut a: f64, mut b: f64, tol: f64, f: impl Fn(f64) -> f64) -> f64 {
    let inv_phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - inv_phi * (b - a);
    let mut d = a + inv_phi * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while (b - a).abs() > tol {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - inv_phi * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + inv_phi * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// The 2-D draught from the closed-form optimum, its factors, horizontal share and rupture
/// distance all from the wedge's constants ([`PlanarWedge`]: trigonometry once, and one atan2
/// for β* when it is asked for); `None` where the closed form does not apply (the search
/// decides then). `tan_phi` is tan φ of `input`.
fn planar_draught(input: &DraughtInput, tan_phi: f64) -> Option<Draught> {
    let (wedge, v) = closed_optimum(input, tan_phi)?;
    let factors = wedge.factors(v)?;
    let resultant = input.width * input.depth * objective(input, &factors);
    Some(Draught {
        model: DraughtModel::Planar2d,
        beta: FailureAngle::Cot(v),
        factors,
        resultant,
        horizontal: resultant * wedge.sin_rake_delta(),
        rupture_distance: input.depth * (wedge.a + v),
    })
}

/// Draught on a leg face: β*, the factors there, the resultant and its horizontal component.
///
/// Errors when no planar wedge exists ([`check_wedge`]).
pub fn draught(model: DraughtModel, input: &DraughtInput) -> Result<Draught, ParamError> {
    draught_tan(model, input, input.phi.tan())
}

/// [`draught`] with tan φ given (`tan_phi`, of `input.phi`) by a caller that needs it
/// elsewhere too (a leg's Mohr–Coulomb thrust).
pub fn draught_tan(model: DraughtModel, input: &DraughtInput, tan_phi: f64) -> Result<Draught, ParamError> {
    check_wedge(input)?;
    if model == DraughtModel::Planar2d
        && let Some(d) = planar_draught(input, tan_phi)
    {
        return Ok(d);
    }
    let beta = optimal_failure_angle(model, input);
    // β* lies strictly inside (0, β_max), where D > 0, so the factors exist.
    let factors = factors_at(model, input, beta).ok_or_else(|| {
        ParamError::new(
            "failure_angle_deg",
            beta.to_degrees(),
            "a physical wedge (internal error: please report)",
        )
    })?;
    let resultant = input.width * input.depth * objective(input, &factors);
    Ok(Draught {
        model,
        beta: FailureAngle::Radians(beta),
        factors,
        resultant,
        horizontal: resultant * (input.rake + input.delta).sin(),
        rupture_distance: input.depth * (mckyes::cot(input.rake) + mckyes::cot(beta)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(rake_deg: f64, phi_deg: f64, delta_deg: f64, c: f64, z: f64) -> DraughtInput {
        DraughtInput {
            rake: rake_deg.to_radians(),
            phi: phi_deg.to_radians(),
            delta: delta_deg.to_radians(),
            unit_weight: 1150.0 * 3.71,
            cohesion: c,
            adhesion: 0.5 * c,
            surcharge: 0.0,
            depth: z,
            width: 0.0125,
        }
    }

    // The wedge's factors without trigonometry are McKyes' with it, at any cot β where the
    // wedge stands (and none where it does not).
    #[test]
    fn the_wedges_factors_are_mckyes() {
        for (rake, phi, delta) in [
            (90.0, 18.0, 0.0),
            (60.0, 35.0, 20.0),
            (25.0, 30.0, 10.0),
            (89.0, 45.0, 30.0),
        ] {
            let w = PlanarWedge::new(
                f64::to_radians(rake),
                f64::to_radians(phi),
                f64::to_radians(delta),
            )
            .unwrap();
            for beta_deg in [5.0, 20.0, 36.0, 55.0, 80.0] {
                let beta = f64::to_radians(beta_deg);
                let (v, t) = (
                    1.0 / beta.tan(),
                    mckyes::planar_factors(rake.to_radians(), beta, phi.to_radians(), delta.to_radians()),
                );
                match (w.factors(v), t) {
                    (Some(a), Some(b)) => {
                        for (x, y) in [
                            (a.n_gamma, b.n_gamma),
                            (a.n_c, b.n_c),
                            (a.n_q, b.n_q),
                            (a.n_ca, b.n_ca),
                        ] {
                            assert!(
                                (x - y).abs() <= 1e-12 * y.abs().max(1.0),
                                "{rake} {phi} {delta} {beta_deg}: {x} vs {y}"
                            );
                        }
                    }
                    (None, None) => {}
                    (a, b) => panic!("{rake} {phi} {delta} {beta_deg}: {a:?} vs {b:?}"),
                }
            }
            assert!((w.sin_rake_delta() - f64::to_radians(rake + delta).sin()).abs() < 1e-15);
        }
    }

    // Where the search decides (the 3-D factors; φ = 0, where the closed form does not
    // apply), the draught reports the search's β* and the rupture distance at it.
    #[test]
    fn the_searched_failure_angle_is_reported() {
        for (model, inp) in [
            (DraughtModel::SideCrescent3d, input(75.0, 30.0, 15.0, 50.0, 0.008)),
            (DraughtModel::Planar2d, input(90.0, 0.0, 0.0, 1600.0, 0.01)),
        ] {
            let d = draught(model, &inp).unwrap();
            let beta = optimal_failure_angle(model, &inp);
            assert!(
                beta > 0.1 && beta < std::f64::consts::FRAC_PI_2,
                "{model:?}: {beta}"
            );
            assert_eq!(d.failure_angle(), beta, "{model:?}");
            let r = inp.depth * (mckyes::cot(inp.rake) + mckyes::cot(beta));
            assert_eq!(d.rupture_distance, r, "{model:?}");
        }
    }

    // The closed-form draught is the search's: β* to 1e-9 rad, the force to 1e-12, its
    // horizontal share and rupture distance by their definitions; where the minimum sits on
    // β = 90° (a cohesive soil at a small rake and depth) the closed form declines, and the
    // smallest admissible cot β is cot β_max nudged inside.
    #[test]
    fn the_closed_form_draught_is_the_searchs() {
        let surcharged = DraughtInput {
            surcharge: 300.0,
            ..input(75.0, 30.0, 15.0, 50.0, 0.008)
        };
        let unweighted = input(80.0, 30.0, 15.0, 0.0, 0.0);
        for inp in [
            input(90.0, 18.0, 0.0, 1600.0, 0.01),
            input(60.0, 35.0, 20.0, 170.0, 0.02),
            input(30.0, 30.0, 10.0, 0.0, 0.005),
            surcharged,
            unweighted,
        ] {
            let d = planar_draught(&inp, inp.phi.tan()).unwrap();
            let beta = optimal_failure_angle_by_search(DraughtModel::Planar2d, &inp);
            assert!(
                (d.failure_angle() - beta).abs() < 1e-9,
                "{} vs {beta}",
                d.failure_angle()
            );
            let f = mckyes::planar_factors(inp.rake, beta, inp.phi, inp.delta).unwrap();
            let want = inp.width * inp.depth * objective(&inp, &f);
            assert!(
                (d.resultant - want).abs() <= 1e-12 * want,
                "{} vs {want}",
                d.resultant
            );
            assert!((d.horizontal - d.resultant * (inp.rake + inp.delta).sin()).abs() <= 1e-15 * d.resultant);
            let r = inp.depth * (mckyes::cot(inp.rake) + mckyes::cot(d.failure_angle()));
            assert!(
                (d.rupture_distance - r).abs() <= 1e-11 * r,
                "{} vs {r}",
                d.rupture_distance
            );
            // The factors themselves at β* (the unweighted case's too: McKyes' min N_γ).
            assert!(
                (d.factors.n_gamma - f.n_gamma).abs() <= 1e-9 * f.n_gamma,
                "{:?} vs {f:?}",
                d.factors
            );
            assert_eq!(draught(DraughtModel::Planar2d, &inp).unwrap(), d);
        }
        let w = PlanarWedge::new(60f64.to_radians(), 35f64.to_radians(), 20f64.to_radians()).unwrap();
        let cot_max = 1.0 / (std::f64::consts::PI - 115f64.to_radians()).tan();
        assert!(
            w.v_min > cot_max && w.v_min < cot_max + 1e-8,
            "{} vs {cot_max}",
            w.v_min
        );
        // β_max = 105° ≥ 90°: cot of 90° less 1e-9 of it (to the 4e-8 relative that
        // rounding π/2 leaves in the tan's argument).
        let w90 = PlanarWedge::new(45f64.to_radians(), 20f64.to_radians(), 10f64.to_radians()).unwrap();
        let want = 1.0 / (std::f64::consts::FRAC_PI_2 * (1.0 - 1e-9)).tan();
        assert!((w90.v_min / want - 1.0).abs() < 1e-6, "{} vs {want}", w90.v_min);
    }
}
