//! Mohr–Coulomb failure criterion (paper eq. 1; Bekker 1959, ref. 10 of the paper).
//!
//! ```text
//! τ_max = c + σ tan φ
//! ```
//! τ_max [Pa] is the shear strength of the soil under normal stress σ [Pa] ≥ 0, with cohesion
//! c [Pa] and internal friction angle φ [rad].

/// Shear strength τ_max [Pa] = c + σ tan φ.
pub fn shear_strength(cohesion: f64, normal_stress: f64, friction_angle: f64) -> f64 {
    shear_strength_tan(cohesion, normal_stress, friction_angle.tan())
}

/// [`shear_strength`] for a friction given as tan φ (a caller that needs tan φ elsewhere too
/// computes it once).
pub fn shear_strength_tan(cohesion: f64, normal_stress: f64, tan_phi: f64) -> f64 {
    cohesion + normal_stress * tan_phi
}

/// The largest shear force a contact of area A [m²] carrying normal load W [N] can develop:
/// A c + W tan φ [N]. It bounds the Janosi–Hanamoto thrust for any slip.
pub fn max_thrust(area: f64, cohesion: f64, load: f64, friction_angle: f64) -> f64 {
    max_thrust_tan(area, cohesion, load, friction_angle.tan())
}

/// [`max_thrust`] for a friction given as tan φ.
pub fn max_thrust_tan(area: f64, cohesion: f64, load: f64, tan_phi: f64) -> f64 {
    area * cohesion + load * tan_phi
}
