//! Active force Fa: Rankine active earth pressure on the leg's trailing face (Terzaghi 1943,
//! *Theoretical Soil Mechanics*; the paper's section 2.2 (iii)).
//!
//! ```text
//! K_a   = tan²(45° − φ/2)
//! σ_a(s) = (γ s + q) K_a − 2 c √K_a                      at depth s below the surface
//! Fa    = w ∫₀ᶻ σ_a ds = w (½ γ z² K_a + q z K_a − 2 c z √K_a)      (tension allowed)
//! ```
//! **Tension.** By default tension is allowed, as the paper's Table 1 implies: its Fa is small
//! and negative on both (cohesive) Viking soils, which only the tension-allowed resultant
//! gives. With tension disallowed the negative part of σ_a is dropped (the tension crack of
//! depth z_c = (2c√K_a − qK_a)/(γK_a)); at centimetre depth in a cohesive soil that Fa is 0.
//!
//! **Sign.** Fa is reported with the sign of the resultant and added to the total with that
//! sign, as Table 1 does (0.31 + 0.81 − 0.03 + 0.32 = 1.41). The paper describes the active
//! force as reducing traction; the tension-allowed resultant does so only where cohesion
//! dominates (z < 4c/(γ√K_a)) and becomes positive in a cohesionless soil. We keep the
//! paper's convention and flag it here rather than silently change it.
//!
//! **Face.** The trailing face is taken to be the leg shank (width w = leg width), smooth and
//! vertical (δ = 0, α = 90°). On the full foot width the paper's Fa would be about 9× larger
//! than printed (reference notes §(b)), so LPTPT's Fa cannot act on the foot.

/// The active force on one trailing face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Active {
    /// Rankine active coefficient K_a [-].
    pub ka: f64,
    /// Resultant Fa [N] (negative when cohesion dominates and tension is allowed).
    pub force: f64,
    /// Whether the tension zone was kept.
    pub tension_allowed: bool,
}

/// K_a = tan²(45° − φ/2) = (1 − sin φ)/(1 + sin φ).
pub fn active_coefficient(phi: f64) -> f64 {
    (1.0 - phi.sin()) / (1.0 + phi.sin())
}

/// The active resultant per unit width [N/m] for K_a = `ka` (and its square root, passed in
/// so that a prepared model computes it once): σ_a(s) = K_a (q + γ s) − 2 c √K_a integrated
/// over the depth, the tension zone kept or dropped (then from the crack depth down).
#[inline]
pub fn active_force_per_width(
    ka: f64,
    sqrt_ka: f64,
    unit_weight: f64,
    cohesion: f64,
    surcharge: f64,
    depth: f64,
    allow_tension: bool,
) -> f64 {
    let slope = unit_weight * ka; // dσ_a/ds [Pa/m]
    let top = surcharge * ka - 2.0 * cohesion * sqrt_ka; // σ_a at the surface [Pa]
    if allow_tension || top >= 0.0 {
        0.5 * slope * depth * depth + top * depth
    } else if slope > 0.0 {
        let crack = -top / slope;
        if depth > crack {
            0.5 * slope * (depth - crack).powi(2)
        } else {
            0.0
        }
    } else {
        0.0
    }
}

/// Rankine active resultant on a face of `width` [m] and `depth` [m].
pub fn active_force(
    unit_weight: f64,
    cohesion: f64,
    phi: f64,
    surcharge: f64,
    depth: f64,
    width: f64,
    allow_tension: bool,
) -> Active {
    let ka = active_coefficient(phi);
    let per_width = active_force_per_width(
        ka,
        ka.sqrt(),
        unit_weight,
        cohesion,
        surcharge,
        depth,
        allow_tension,
    );
    Active {
        ka,
        force: width * per_width,
        tension_allowed: allow_tension,
    }
}
