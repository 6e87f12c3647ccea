//! McKyes planar-wedge N-factors for Reece's earthmoving equation, in 2-D and with the
//! McKyes–Ali 3-D side-crescent correction for narrow tools.
//!
//! Sources: McKyes, *Soil Cutting and Tillage* (Elsevier 1985) ch. 4; the closed forms as used
//! by Wilkinson & DeGennaro 2007 (J. Terramechanics 44:133); McKyes & Ali 1977, "The
//! cutting of soil by narrow blades" (J. Terramechanics 14:43), for the 3-D crescents.
//!
//! ```text
//! D(β) = cos(α+δ) + sin(α+δ) cot(β+φ)
//! N_γ  = (cot α + cot β) / (2 D)
//! N_c  = [1 + cot β cot(β+φ)] / D
//! N_q  = (cot α + cot β) / D
//! N_ca = [1 − cot α cot(β+φ)] / D
//! ```
//! α is the rake angle of the leg from the horizontal (= the stepping angle; 90° is vertical),
//! β the angle of the planar rupture surface from the horizontal, φ the soil friction angle,
//! δ the soil–leg friction angle, all in radians. The factors are only physical where D > 0.
//!
//! McKyes–Ali (narrow tool of width w at depth z), with r = z (cot α + cot β) the forward
//! rupture distance and cos ρ = cot α / (cot α + cot β):
//! ```text
//! N_γ = (r / 2z) [1 + (2r / 3w) sin ρ] / D
//! N_c = [1 + cot β cot(β+φ)] [1 + (r / w) sin ρ] / D
//! N_q = (r / z) [1 + (r / w) sin ρ] / D
//! ```
//! N_ca has no crescent term (adhesion acts on the leg face only) and keeps its 2-D value.
//! The 3-D factors are tagged [unverified] in the reference notes: they are offered as an
//! option, never the default.

/// The four dimensionless factors of Reece's equation at one failure angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NFactors {
    /// Weight factor N_γ [-].
    pub n_gamma: f64,
    /// Cohesion factor N_c [-].
    pub n_c: f64,
    /// Surcharge factor N_q [-].
    pub n_q: f64,
    /// Adhesion factor N_ca [-].
    pub n_ca: f64,
}

/// The wedge denominator D(β); the factors are physical only where it is positive.
pub fn wedge_denominator(rake: f64, beta: f64, phi: f64, delta: f64) -> f64 {
    (rake + delta).cos() + (rake + delta).sin() / (beta + phi).tan()
}

/// cot α, exactly 0 at α = 90° (`tan(π/2)` is finite in floating point, its inverse is not 0).
pub(crate) fn cot(x: f64) -> f64 {
    if (x - std::f64::consts::FRAC_PI_2).abs() < 1e-15 {
        0.0
    } else {
        1.0 / x.tan()
    }
}

/// 2-D planar-wedge factors at failure angle `beta`; `None` where D(β) ≤ 0.
pub fn planar_factors(rake: f64, beta: f64, phi: f64, delta: f64) -> Option<NFactors> {
    let d = wedge_denominator(rake, beta, phi, delta);
    if d <= 0.0 || !d.is_finite() {
        return None;
    }
    let (cot_a, cot_b, cot_bp) = (cot(rake), cot(beta), cot(beta + phi));
    Some(NFactors {
        n_gamma: (cot_a + cot_b) / (2.0 * d),
        n_c: (1.0 + cot_b * cot_bp) / d,
        n_q: (cot_a + cot_b) / d,
        n_ca: (1.0 - cot_a * cot_bp) / d,
    })
}

/// The 2-D factors and their derivatives with respect to β at `beta`; `None` where D(β) ≤ 0.
///
/// With A = α + δ, u = cot(β+φ), v = cot β, a = cot α: D' = −sin A (1 + u²), v' = −(1 + v²),
/// and each factor's derivative follows by the quotient rule. Used to find β* as a root of
/// dF/dβ, which locates it to rounding rather than to √ε as a function-value search would.
pub fn planar_factors_with_derivative(
    rake: f64,
    beta: f64,
    phi: f64,
    delta: f64,
) -> Option<(NFactors, NFactors)> {
    let f = planar_factors(rake, beta, phi, delta)?;
    let (s, co) = ((rake + delta).sin(), (rake + delta).cos());
    let (a, v, u) = (cot(rake), cot(beta), cot(beta + phi));
    let d = co + s * u;
    let du = -(1.0 + u * u);
    let dv = -(1.0 + v * v);
    let dd = s * du;
    let d2 = d * d;
    let n_gamma = (dv * d - (a + v) * dd) / (2.0 * d2);
    let df = NFactors {
        n_gamma,
        n_c: ((dv * u + v * du) * d - (1.0 + v * u) * dd) / d2,
        n_q: 2.0 * n_gamma,
        n_ca: (-a * du * d - (1.0 - a * u) * dd) / d2,
    };
    Some((f, df))
}

/// McKyes–Ali 3-D factors for a tool of `width` [m] at `depth` [m]; `None` where D(β) ≤ 0.
pub fn side_crescent_factors(
    rake: f64,
    beta: f64,
    phi: f64,
    delta: f64,
    depth: f64,
    width: f64,
) -> Option<NFactors> {
    let flat = planar_factors(rake, beta, phi, delta)?;
    let d = wedge_denominator(rake, beta, phi, delta);
    let (cot_a, cot_b, cot_bp) = (cot(rake), cot(beta), cot(beta + phi));
    // r/z and sin ρ depend on angles only, so the 3-D factors stay finite as z → 0.
    let r_over_z = cot_a + cot_b;
    let cos_rho = cot_a / r_over_z;
    let sin_rho = (1.0 - cos_rho * cos_rho).max(0.0).sqrt();
    let r_over_w = r_over_z * depth / width;
    Some(NFactors {
        n_gamma: 0.5 * r_over_z * (1.0 + 2.0 / 3.0 * r_over_w * sin_rho) / d,
        n_c: (1.0 + cot_b * cot_bp) * (1.0 + r_over_w * sin_rho) / d,
        n_q: r_over_z * (1.0 + r_over_w * sin_rho) / d,
        n_ca: flat.n_ca,
    })
}
