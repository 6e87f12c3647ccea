//! G3's equilibria: the suite's stroke with a free or braked carriage, so that the slip is an
//! outcome, against LPTPT's slip i* at which the thrust balances the carriage's resistance.
//!
//! The soil's force comes from what the rig measures apart from the foot, the carriage's
//! momentum along the rails: F = M a − F_lc + M g sin θ, with F_lc the load cell's brake force
//! plus the bearings' friction (both as applied, recorded on `/testbed/carriage/load_cell`) and
//! a the carriage's acceleration over the window (a quadratic fit to the encoder). The carriage
//! is braked hard while the foot settles, so that a tilted bin does not slide it downhill
//! before the stroke. LPTPT's force at the window's measured sinkage and load,
//! H(i) = Ho + Fd + Fa + Ff, is solved for H(i*) = F and i − i* reported.
//!
//! The gate is the same balance in force, F / H(i) − 1 at the measured slip i, within the
//! suite's `force_worst`: near the thrust's plateau, where the in-domain equilibria sit, H is
//! flat and a slip difference says little (a tolerance carried through H'(i*) there would
//! admit almost any slip), while the force stays well-conditioned. A held carriage (the foot at
//! i = 1, Table 1's condition) is the case i = 1. A run is gated when the suite declares it
//! (`gated = true`, on a soil of G3's domain); one that then leaves the domain (measured slip
//! below its minimum) fails, so a stronger soil cannot turn a gated run into a reported one.

use serde::Serialize;

use super::suite::EquilibriumRun;
use super::{Suite, model_soil};
use crate::data::SoilDb;
use crate::readings::{Masses, acceleration, capture_run, leg_state, window_mean};
use crate::sim::scenario::ResolvedScenario;
use crate::terramech::evaluate_leg;

/// A slip above this is a held carriage (V under 1 % of Vt).
const HELD_SLIP: f64 = 0.99;

/// One equilibrium run, measured and predicted.
#[derive(Debug, Clone, Serialize)]
pub struct EquilibriumCheck {
    /// Run name.
    pub name: String,
    /// Soil id.
    pub soil: String,
    /// Foot name.
    pub foot: String,
    /// `free` or `braked`.
    pub carriage: &'static str,
    /// Held by its brake (the foot at slip 1).
    pub held: bool,
    /// Slip 1 − V/Vt measured over the window.
    pub slip: f64,
    /// LPTPT's i* at the measured sinkage and load.
    pub model_slip: f64,
    /// Sinkage over the window [m].
    pub sinkage_m: f64,
    /// Normal load over the window [N].
    pub normal_n: f64,
    /// The soil's force from the carriage's balance, M a − F_lc + M g sin θ [N].
    pub soil_force_n: f64,
    /// LPTPT's force at the measured slip [N].
    pub model_force_n: f64,
    /// i − i*.
    pub slip_error: f64,
    /// F / H(i) − 1 at the measured slip: the gated error.
    pub error: f64,
    /// Tolerance on |error|.
    pub tolerance: f64,
    /// Declared in G3's domain by the suite.
    pub gated: bool,
    /// The measured slip is inside the domain (at least its minimum).
    pub in_domain: bool,
    /// Within tolerance and inside the domain (always true when not gated).
    pub pass: bool,
}

/// LPTPT's i* ∈ [0, 1] with H(i*) = `force`, by bisection (H rises with slip at a fixed
/// sinkage: only Ho depends on it); 0 if H(0) already exceeds it, 1 if H(1) falls short.
fn model_slip(h: impl Fn(f64) -> anyhow::Result<f64>, force: f64) -> anyhow::Result<f64> {
    if h(0.0)? >= force {
        return Ok(0.0);
    }
    if h(1.0)? <= force {
        return Ok(1.0);
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if h(mid)? < force { lo = mid } else { hi = mid }
    }
    Ok(0.5 * (lo + hi))
}

/// Runs one equilibrium stroke and compares it with LPTPT.
pub(super) fn measure(
    suite: &Suite,
    e: &EquilibriumRun,
    r: &ResolvedScenario,
    urdf: &str,
    m: Masses,
    soils: &SoilDb,
) -> anyhow::Result<EquilibriumCheck> {
    let (_, c) = capture_run(r, urdf, suite.seed)?;
    let c = &c;
    let w = super::measure::suite_window(suite, c, r.foot_weight(m.foot))?;
    let inside: Vec<(f64, f64)> = c
        .encoder
        .iter()
        .copied()
        .filter(|p| (w.t0..=w.t1).contains(&p.0))
        .collect();
    let a = acceleration(&inside).unwrap_or(0.0);
    let (load_cell, _) = window_mean(&c.load_cell, |p| p.0, |p| p.1, w.t0, w.t1);
    let force = m.moving * a - load_cell + m.moving * r.gravity * r.tilt.sin();
    let soil = model_soil(soils, r)?;
    let model = &r.contact;
    let h = |i: f64| -> anyhow::Result<f64> {
        Ok(
            evaluate_leg(soil, &model.leg, &leg_state(&w, r, i), &model.options)?
                .forces
                .total(),
        )
    };
    let i_star = model_slip(h, force)?;
    let model_force = h(w.slip)?;
    let error = force / model_force - 1.0;
    let t = &suite.tolerances;
    let in_domain = w.slip >= t.force_domain_min_slip;
    let pass = !e.gated || (in_domain && error.abs() <= t.force_worst);
    Ok(EquilibriumCheck {
        name: e.name.clone(),
        soil: e.soil.clone(),
        foot: e.foot.clone(),
        carriage: if e.brake_force_n.is_some() {
            "braked"
        } else {
            "free"
        },
        held: w.slip > HELD_SLIP,
        slip: w.slip,
        model_slip: i_star,
        sinkage_m: w.sinkage,
        normal_n: w.normal,
        soil_force_n: force,
        model_force_n: model_force,
        slip_error: w.slip - i_star,
        error,
        tolerance: t.force_worst,
        gated: e.gated,
        in_domain,
        pass,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // The bisection finds the root of a rising curve, and clamps where there is none.
    #[test]
    fn model_slip_solves_a_rising_curve() {
        let h = |i: f64| Ok(0.2 + 1.0 - (-5.0 * i).exp());
        let i = model_slip(h, 0.9).unwrap();
        assert!((i - (-(0.3f64).ln() / 5.0)).abs() < 1e-12, "{i}");
        assert_eq!(model_slip(h, 0.1).unwrap(), 0.0);
        assert_eq!(model_slip(h, 5.0).unwrap(), 1.0);
    }
}
