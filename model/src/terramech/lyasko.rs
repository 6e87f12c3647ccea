//! Slip sinkage (paper eqs. 9–10; Lyasko 2010, J. Terramechanics 47(1):21–31).
//!
//! ```text
//! z = K_ss z₀,     K_ss = (1 + i) / (1 − 0.5 i)
//! ```
//! z₀ is the static (Bekker) sinkage [m] and i the slip ratio, 0 ≤ i ≤ 1. K_ss is 1 at i = 0,
//! rises monotonically and is 4 at i = 1: sinkage stays finite at full slip, one of the paper's
//! reasons for this law. Applying it to discrete foot strokes is an LPTPT assumption.

/// The slip-sinkage factor K_ss [-] at slip `slip` ∈ [0, 1].
pub fn slip_sinkage_factor(slip: f64) -> f64 {
    (1.0 + slip) / (1.0 - 0.5 * slip)
}

/// Sinkage [m] at slip `slip` from the static sinkage `z0` [m].
pub fn slip_sinkage(z0: f64, slip: f64) -> f64 {
    z0 * slip_sinkage_factor(slip)
}
