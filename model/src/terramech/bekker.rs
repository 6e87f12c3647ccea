//! Bernstein–Bekker pressure–sinkage law (paper eq. 8; Bekker 1959, ref. 10 of the paper).
//!
//! ```text
//! p = (k_c / b + k_φ) zⁿ          ⇒   z₀ = [ W / (A (k_c / b + k_φ)) ]^(1/n)
//! ```
//! p is the mean contact pressure [Pa], z the sinkage [m], b the smaller dimension of the
//! contact patch (the radius of a disc) [m], k_c [N/m^(n+1)], k_φ [N/m^(n+2)], n [-].
//! Gravity enters only through the load W [N].

/// Pressure [Pa] at sinkage `z` [m] ≥ 0.
pub fn pressure(k_c: f64, k_phi: f64, n: f64, b: f64, z: f64) -> f64 {
    (k_c / b + k_phi) * z.powf(n)
}

/// Static sinkage z₀ [m] of a contact of area `area` [m²] and Bekker width `b` [m] under `load` [N].
pub fn static_sinkage(load: f64, area: f64, b: f64, k_c: f64, k_phi: f64, n: f64) -> f64 {
    let p = load / area;
    (p / (k_c / b + k_phi)).powf(1.0 / n)
}
