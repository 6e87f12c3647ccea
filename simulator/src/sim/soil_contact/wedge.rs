//! The face's element law: the passive force on one strip of a face, from a trial-wedge search
//! over the actual soil profile ahead of it (Coulomb's wedge, searched as Culmann's graphical
//! construction does; the force balance of McKyes, *Soil Cutting and Tillage*, 1985, ch. 4).
//!
//! ```text
//! the strip: a face of rake α (from the horizontal on the side it pushes), tip at depth H₀ below
//!   the surface just ahead; the surface ahead is H(ξ) above the tip, ξ the distance ahead
//! a trial rupture plane η = ξ tan β from the tip meets the surface at ξ_e (H(ξ_e) = ξ_e tan β)
//! wedge weight   W   = γ [ ∫₀^ξe (H(ξ) − ξ tan β) dξ + H₀² cot α / 2 ]   per unit width
//! cohesion       C   = c ξ_e / cos β              along the rupture plane
//! adhesion       C_a = c_a H₀ / sin α              along the face
//! balance        P_n (n_f − tan δ t_f) + R_n (n_r − tan φ t_r) = W ĵ + C t_r + C_a t_f
//!   n_f = (sin α, cos α), t_f = (−cos α, sin α)    the face's normal into the soil and its up-slope
//!   n_r = (−sin β, cos β), t_r = (cos β, sin β)    the rupture plane's, the wedge rising along t_r
//! passive        P(β) = P_n / cos δ,  P = min over β of P(β)
//! on the foot    horizontal P sin(α + δ), vertical −P cos(α + δ) (up)
//! ```
//! Everything above the rupture plane and below the actual surface is the wedge's weight, so a
//! berm ahead of the face is its surcharge and a trench under the strip takes weight and
//! cohesion away. On a flat surface, H(ξ) = H₀, this is McKyes' planar wedge term for term:
//! P = γ H₀² N_γ + c H₀ N_c + c_a H₀ N_ca (the tests compare it with `model/`'s factors).
//! β* is searched over (0, min(90°, 180° − α − δ − φ)): a grid brackets the minimum (a real
//! profile need not give a unimodal P(β)), golden section refines it.

/// What the wedge law needs of the soil, per run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WedgeSoil {
    /// Unit weight γ = ρ g [N/m³].
    pub unit_weight: f64,
    /// Cohesion c [Pa].
    pub cohesion: f64,
    /// Soil–face adhesion c_a [Pa].
    pub adhesion: f64,
    /// Friction angle φ [rad].
    pub phi: f64,
    /// Soil–face friction angle δ [rad].
    pub delta: f64,
}

/// The surface ahead of one strip: heights above the strip's tip [m] sampled at
/// ξ = first + k·step (k = 0, 1, …), held at the first value back to the face and at the last
/// beyond the samples.
#[derive(Debug, Clone, Copy)]
pub struct Profile<'a> {
    /// ξ of the first sample [m], > 0.
    pub first: f64,
    /// Sample spacing [m], > 0.
    pub step: f64,
    /// Heights [m]; the first is the face's depth H₀.
    pub heights: &'a [f64],
}

/// The strip's passive force per unit width [N/m].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WedgeForce {
    /// The resultant P on the face.
    pub resultant: f64,
    /// Its horizontal component P sin(α + δ).
    pub horizontal: f64,
    /// Its vertical component on the face, up: −P cos(α + δ).
    pub vertical: f64,
    /// The failure angle β* [rad].
    pub failure_angle: f64,
}

/// Grid points bracketing β* before the golden-section refinement.
const GRID: usize = 12;
/// Golden-section steps: the bracket (two grid cells, 0.26 rad at most) shrinks to
/// 0.618¹³ ≈ 2e-3 of itself, 5e-4 rad, so P, flat at its minimum, is found to about 1e-7
/// relative (the flat-surface test holds it to McKyes' closed form at that).
const GOLDEN: usize = 13;

impl Profile<'_> {
    /// ∫₀^ξe (H − ξ t) dξ and ξ_e, for the rupture plane of slope t = tan β > 0.
    fn cut(&self, t: f64) -> (f64, f64) {
        let h = self.heights;
        let h0 = h[0];
        // Back to the face the surface is held at H₀.
        if h0 <= t * self.first {
            let xe = h0 / t;
            return (h0 * xe - 0.5 * t * xe * xe, xe);
        }
        let mut area = h0 * self.first - 0.5 * t * self.first * self.first;
        let mut x = self.first;
        let mut g = h0 - t * x;
        for &hk in &h[1..] {
            let x1 = x + self.step;
            let g1 = hk - t * x1;
            if g1 <= 0.0 {
                let xe = x + g / (g - g1) * self.step;
                return (area + 0.5 * g * (xe - x), xe);
            }
            area += 0.5 * (g + g1) * self.step;
            (x, g) = (x1, g1);
        }
        // Beyond the samples the surface is held at the last height.
        let xe = h[h.len() - 1] / t;
        (area + 0.5 * g * (xe - x), xe)
    }
}

/// The face at rake α.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WedgeFace {
    soil: WedgeSoil,
    sin_a: f64,
    cos_a: f64,
    a: [f64; 2],
    tan_phi: f64,
    beta_hi: f64,
    sin_ad: f64,
    cos_ad: f64,
}

impl WedgeFace {
    /// The face of rake `rake` [rad]; `None` where no wedge exists (α + δ + φ ≥ 180°).
    pub fn new(soil: &WedgeSoil, rake: f64) -> Option<WedgeFace> {
        let beta_max = std::f64::consts::PI - rake - soil.delta - soil.phi;
        if beta_max <= 1e-6 {
            return None;
        }
        let (sin_a, cos_a) = rake.sin_cos();
        let tan_d = soil.delta.tan();
        let (sin_ad, cos_ad) = (rake + soil.delta).sin_cos();
        Some(WedgeFace {
            soil: *soil,
            sin_a,
            cos_a,
            a: [sin_a + tan_d * cos_a, cos_a - tan_d * sin_a],
            tan_phi: soil.phi.tan(),
            beta_hi: beta_max.min(std::f64::consts::FRAC_PI_2) * (1.0 - 1e-9),
            sin_ad,
            cos_ad,
        })
    }

    /// P(β) for the trial plane at `beta` [rad]; +∞ where the balance has no positive solution.
    pub fn trial(&self, profile: &Profile, beta: f64) -> f64 {
        let s = &self.soil;
        let (sb, cb) = beta.sin_cos();
        let (area, xe) = profile.cut(sb / cb);
        let h0 = profile.heights[0];
        let weight = s.unit_weight * (area + 0.5 * h0 * h0 * self.cos_a / self.sin_a);
        let c = s.cohesion * xe / cb;
        let ca = s.adhesion * h0 / self.sin_a;
        let b = [-sb - self.tan_phi * cb, cb - self.tan_phi * sb];
        let r = [c * cb - ca * self.cos_a, weight + c * sb + ca * self.sin_a];
        let det = self.a[0] * b[1] - self.a[1] * b[0];
        let pn = (r[0] * b[1] - r[1] * b[0]) / det;
        // A wedge of negative weight (an overhang past 90° over a drop: the triangle taken
        // off is not there) or pulling on the face is no trial.
        if det > 0.0 && weight >= 0.0 && pn >= 0.0 && pn.is_finite() {
            pn / self.soil.delta.cos()
        } else {
            f64::INFINITY
        }
    }

    /// The passive force per width on a strip whose surface ahead is `profile`.
    pub fn passive(&self, profile: &Profile) -> WedgeForce {
        if profile.heights.first().is_none_or(|&h0| h0 <= 0.0) {
            return WedgeForce::default();
        }
        let cell = self.beta_hi / GRID as f64;
        let (mut best, mut value) = (cell, f64::INFINITY);
        for k in 1..=GRID {
            let beta = k as f64 * cell;
            let p = self.trial(profile, beta.min(self.beta_hi));
            if p < value {
                (best, value) = (beta, p);
            }
        }
        let (mut lo, mut hi) = ((best - cell).max(1e-9), (best + cell).min(self.beta_hi));
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        let (mut x1, mut x2) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
        let (mut f1, mut f2) = (self.trial(profile, x1), self.trial(profile, x2));
        for _ in 0..GOLDEN {
            if f1 <= f2 {
                (hi, x2, f2) = (x2, x1, f1);
                x1 = hi - ratio * (hi - lo);
                f1 = self.trial(profile, x1);
            } else {
                (lo, x1, f1) = (x1, x2, f2);
                x2 = lo + ratio * (hi - lo);
                f2 = self.trial(profile, x2);
            }
        }
        let (beta, p) = [(best, value), (x1, f1), (x2, f2)]
            .into_iter()
            .fold((best, value), |m, c| if c.1 < m.1 { c } else { m });
        if !p.is_finite() {
            return WedgeForce::default();
        }
        WedgeForce {
            resultant: p,
            horizontal: p * self.sin_ad,
            vertical: -p * self.cos_ad,
            failure_angle: beta,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terramech::mckyes::planar_factors;
    use crate::terramech::reece::{DraughtInput, DraughtModel, draught};

    fn soil(c: f64, ca: f64, phi: f64, delta: f64) -> WedgeSoil {
        WedgeSoil {
            unit_weight: 1500.0 * 1.62,
            cohesion: c,
            adhesion: ca,
            phi: phi.to_radians(),
            delta: delta.to_radians(),
        }
    }

    proptest::proptest! {
        // Any surface, any admitted rake (past 90° too, over drops and piles): the passive
        // force is finite and ≥ 0, and raising the surface beyond the face's top lowers no
        // trial plane's force (the wedge's weight and its rupture length only grow, and P(β)
        // grows with both: ∂P/∂W = (sin β + tan φ cos β)/det, ∂P/∂C = 1/det, det > 0).
        #[test]
        fn the_passive_force_is_non_negative_and_grows_with_the_surface(
            heights in proptest::collection::vec(-0.02f64..0.03, 2..60),
            bump in proptest::collection::vec(0.0f64..0.01, 60),
            first in 0.0005f64..0.0015,
            h0 in 0.0005f64..0.03,
            rake in 20.0f64..101.0,
            c in 0.0f64..2000.0,
        ) {
            let s = soil(c, 0.3 * c, 33.0, 15.0);
            let face = WedgeFace::new(&s, rake.to_radians()).unwrap();
            let mut low = heights.clone();
            low[0] = h0;
            let high: Vec<f64> = low.iter().zip(&bump).enumerate()
                .map(|(k, (v, b))| if k == 0 { *v } else { v + b }).collect();
            fn profile(first: f64, heights: &[f64]) -> Profile<'_> {
                Profile { first, step: 1e-3, heights }
            }
            let p = face.passive(&profile(first, &low)).resultant;
            proptest::prop_assert!(p.is_finite() && p >= 0.0, "{p}");
            for k in 1..40 {
                let beta = k as f64 / 40.0 * face.beta_hi;
                let (a, b) = (face.trial(&profile(first, &low), beta), face.trial(&profile(first, &high), beta));
                // (A trial the lower surface refuses, a wedge of negative weight, may become one.)
                proptest::prop_assert!(!a.is_finite() || b >= a * (1.0 - 1e-12), "β {beta}: {b} < {a}");
            }
        }
    }

    fn flat(h0: f64) -> Vec<f64> {
        vec![h0; 64]
    }

    // On a flat surface the trial wedge is McKyes' planar wedge (the reference `model/`
    // solves in closed form): the same β* and the same force, for rakes from 30° past 90°,
    // with and without cohesion and adhesion.
    #[test]
    fn on_a_flat_surface_the_wedge_is_mckyes_planar_wedge() {
        for (c, ca, phi, delta) in [
            (0.0, 0.0, 35.0, 20.0),
            (170.0, 50.0, 30.0, 15.0),
            (1600.0, 0.0, 25.0, 10.0),
        ] {
            let s = soil(c, ca, phi, delta);
            for rake in [30.0f64, 60.0, 90.0, 100.0] {
                for z in [0.002, 0.01, 0.03] {
                    let face = WedgeFace::new(&s, rake.to_radians()).unwrap();
                    let heights = flat(z);
                    let got = face.passive(&Profile {
                        first: 1e-3,
                        step: 1e-3,
                        heights: &heights,
                    });
                    let input = DraughtInput {
                        rake: rake.to_radians(),
                        phi: s.phi,
                        delta: s.delta,
                        unit_weight: s.unit_weight,
                        cohesion: c,
                        adhesion: ca,
                        surcharge: 0.0,
                        depth: z,
                        width: 1.0,
                    };
                    let reference = draught(DraughtModel::Planar2d, &input).unwrap();
                    let f = planar_factors(input.rake, reference.failure_angle(), s.phi, s.delta).unwrap();
                    let by_factors = s.unit_weight * z * z * f.n_gamma + c * z * f.n_c + ca * z * f.n_ca;
                    assert!((reference.resultant - by_factors).abs() < 1e-9 * by_factors);
                    let tag = format!("c {c}, α {rake}, z {z}");
                    assert!(
                        (got.resultant - reference.resultant).abs() < 1e-7 * reference.resultant,
                        "{tag}: {} vs {}",
                        got.resultant,
                        reference.resultant
                    );
                    assert!(
                        (got.horizontal - reference.horizontal).abs() < 1e-7 * reference.horizontal,
                        "{tag}"
                    );
                    assert!(
                        (got.failure_angle - reference.failure_angle()).abs() < 1e-3,
                        "{tag}"
                    );
                }
            }
        }
    }
}
