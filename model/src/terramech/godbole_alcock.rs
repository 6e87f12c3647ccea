//! Scaling of the shear deformation modulus K with contact size (paper eq. 4; Godbole &
//! Alcock 1995, J. Terramechanics 32(4):199–204).
//!
//! ```text
//! K₁ / K₂ = √(A₁ / A₂)
//! ```
//! K₂ [m] is the laboratory value measured on a plate of area A₂ [m²]; K₁ is the value for a
//! contact of area A₁. K therefore grows with the linear size of the contact. The law's
//! validity range is not stated in the paper; extrapolating a plate value to a centimetre foot
//! is the paper's practice, kept here.

/// K [m] for a contact of area `area` [m²], from `k_ref` [m] measured on `ref_area` [m²].
pub fn scaled_shear_modulus(k_ref: f64, ref_area: f64, area: f64) -> f64 {
    k_ref * (area / ref_area).sqrt()
}
