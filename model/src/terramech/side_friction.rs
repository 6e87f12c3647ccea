//! Side friction Ff between the soil and the two flanks of the foot/leg (paper section 2.2
//! (iv); adhesion plus friction under at-rest lateral pressure, Jáky 1944 for K₀).
//!
//! ```text
//! K₀ = 1 − sin φ
//! Ff = 2 l [ c_a z + K₀ tan δ (q z + ½ γ z²) ]
//! ```
//! l is the flank length along travel (the foot length; a disc's diameter) [m], z the sinkage
//! [m], c_a the soil–leg adhesion [Pa], δ the soil–leg friction angle, γ = ρ g [N/m³], q the
//! surcharge [Pa]. At a high stepping angle (α ≈ 90°) the paper takes friction to come chiefly
//! from the sides and to depend on cohesion, geometry and sinkage, which this form does.
//! Friction on the loaded face is already inside Reece's resultant (δ, N_ca), so it is not
//! counted again here.

/// Side friction on one leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideFriction {
    /// At-rest earth pressure coefficient K₀ [-].
    pub k0: f64,
    /// Flank length l [m].
    pub side_length: f64,
    /// Ff [N].
    pub force: f64,
}

/// Jáky's at-rest coefficient K₀ = 1 − sin φ.
pub fn at_rest_coefficient(phi: f64) -> f64 {
    1.0 - phi.sin()
}

/// Ff on both flanks of length `side_length` [m] to depth `depth` [m].
pub fn side_friction(
    adhesion: f64,
    delta: f64,
    phi: f64,
    unit_weight: f64,
    surcharge: f64,
    depth: f64,
    side_length: f64,
) -> SideFriction {
    let k0 = at_rest_coefficient(phi);
    SideFriction {
        k0,
        side_length,
        force: side_friction_force(
            adhesion,
            k0 * delta.tan(),
            unit_weight,
            surcharge,
            depth,
            side_length,
        ),
    }
}

/// Ff [N] for a given K₀ tan δ (a prepared model computes it once).
#[inline]
pub fn side_friction_force(
    adhesion: f64,
    k0_tan_delta: f64,
    unit_weight: f64,
    surcharge: f64,
    depth: f64,
    side_length: f64,
) -> f64 {
    2.0 * side_length
        * (adhesion * depth + k0_tan_delta * (surcharge * depth + 0.5 * unit_weight * depth * depth))
}
