//! Janosi–Hanamoto shear stress–displacement law and the soil thrust Ho of a foot
//! (paper eqs. 3, 6, 7; Janosi & Hanamoto 1961, Wong, *Theory of Ground Vehicles* ch. 2).
//!
//! ```text
//! τ(j) = τ_max (1 − e^(−j/K))                                   (eq. 3)
//! Ho   = ∫_A τ_max (1 − e^(−j/K)) dA,   j = i x                  (eq. 6)
//! Ho   = (A c + W tan φ) [1 − (K / i l)(1 − e^(−i l / K))]       (eq. 7, rectangle)
//! ```
//! j is the shear displacement [m] at a point a distance x [m] behind the foot's leading edge,
//! i the slip ratio (0 ≤ i ≤ 1), K the shear deformation modulus [m] (already scaled to the
//! foot, see [`super::godbole_alcock`]), l the foot length along travel [m]. The normal stress
//! W/A is taken as uniform, so τ_max is uniform too. For a disc the chord behind each lateral
//! position y has length L(y) = 2√(R² − y²); the integral along each chord is closed-form and
//! the integral across y is done numerically (Gauss–Legendre on y = R sin θ).

use super::foot::FootShape;
use super::mohr_coulomb;

/// Shear stress τ [Pa] at shear displacement `j` [m] ≥ 0 (eq. 3).
pub fn shear_stress(tau_max: f64, j: f64, k: f64) -> f64 {
    tau_max * -(-j / k).exp_m1()
}

/// The mobilised fraction of eq. 7: `1 − (1 − e^(−x)) / x` with x = i l / K ≥ 0.
///
/// Tends to x/2 as x → 0 (linear in slip) and to 1 as x → ∞. Evaluated with a series near
/// zero so that it is exact to rounding for every x ≥ 0 (no 0/0 at zero slip).
pub fn mobilised_fraction(x: f64) -> f64 {
    if x < 1e-4 {
        // 1 − (1 − e^−x)/x = x/2 − x²/6 + x³/24 − …
        x * (0.5 - x * (1.0 / 6.0 - x / 24.0))
    } else {
        1.0 + (-x).exp_m1() / x
    }
}

/// Integral along one chord of length `chord` [m] of (1 − e^(−i x/K)) dx [m].
fn chord_integral(chord: f64, slip: f64, k: f64) -> f64 {
    chord * mobilised_fraction(slip * chord / k)
}

/// Soil thrust Ho [N] of a flat foot under load `load` [N] at slip `slip` ∈ [0, 1].
///
/// `k` is the shear modulus scaled to this foot [m]. Rectangles use eq. 7; discs integrate
/// eq. 6 numerically (see the module docs).
pub fn foot_thrust(
    foot: &FootShape,
    cohesion: f64,
    friction_angle: f64,
    load: f64,
    slip: f64,
    k: f64,
) -> f64 {
    foot_thrust_tan(foot, cohesion, friction_angle.tan(), load, slip, k)
}

/// [`foot_thrust`] for a friction given as tan φ (a caller that needs tan φ elsewhere too
/// computes it once).
pub fn foot_thrust_tan(foot: &FootShape, cohesion: f64, tan_phi: f64, load: f64, slip: f64, k: f64) -> f64 {
    let area = foot.area();
    match *foot {
        FootShape::Rectangle { length, .. } => {
            mohr_coulomb::max_thrust_tan(area, cohesion, load, tan_phi)
                * mobilised_fraction(slip * length / k)
        }
        FootShape::Circle { radius } => {
            let tau_max = mohr_coulomb::shear_strength_tan(cohesion, load / area, tan_phi);
            tau_max * disc_integral(radius, slip, k)
        }
    }
}

/// ∫∫_disc (1 − e^(−i x/K)) dA [m²] for a disc of radius `r`, x measured from the leading edge
/// along each chord. With y = r sin θ, dy = r cos θ dθ, the integrand is smooth in θ and
/// vanishes like cos³θ at the edges, so Gauss–Legendre converges fast.
pub fn disc_integral(r: f64, slip: f64, k: f64) -> f64 {
    // The integrand is even in θ: integrate θ ∈ [0, π/2] and double.
    let half = std::f64::consts::FRAC_PI_4;
    let mut sum = 0.0;
    for &(node, weight) in gauss_legendre() {
        let theta = half + half * node;
        let cos = theta.cos();
        sum += weight * chord_integral(2.0 * r * cos, slip, k) * r * cos;
    }
    2.0 * half * sum
}

/// Number of Gauss–Legendre points used for the disc integral.
pub const DISC_QUADRATURE_POINTS: usize = 32;

/// Nodes and weights of the Gauss–Legendre rule on [−1, 1], computed once by Newton's method
/// on the Legendre polynomial P_N (Golub–Welsch would do too; Newton is simpler here).
pub fn gauss_legendre() -> &'static [(f64, f64); DISC_QUADRATURE_POINTS] {
    static RULE: std::sync::OnceLock<[(f64, f64); DISC_QUADRATURE_POINTS]> = std::sync::OnceLock::new();
    RULE.get_or_init(|| {
        let n = DISC_QUADRATURE_POINTS;
        let mut rule = [(0.0, 0.0); DISC_QUADRATURE_POINTS];
        for (i, slot) in rule.iter_mut().enumerate() {
            // Chebyshev-like initial guess for the i-th root, then Newton on P_n.
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (p, d) = legendre(n, x);
                dp = d;
                let dx = p / d;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, d) = legendre(n, x);
            dp = if d != 0.0 { d } else { dp };
            *slot = (x, 2.0 / ((1.0 - x * x) * dp * dp));
        }
        rule
    })
}

/// P_n(x) and P_n'(x) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}
