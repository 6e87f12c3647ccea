//! The carriage's control input through a run: braked or free while the foot settles, then
//! the scenario's mode, a carriage driven by slip following the stroke's speed.

use crate::sim::scenario::ResolvedScenario;
use crate::sim::testbed::{CarriageMode, Phase, Testbed};

/// The carriage's control input: braked (or free) while the foot settles, then the scenario's
/// mode; a carriage driven by slip follows the stroke's speed.
///
/// The load servo keeps the foot at its height h below the hip (a flat stroke), so the foot
/// moves along the rails at Vt(θ) = h θ̇ / cos² θ; h is taken at release from the leg as it
/// stands (extended by the servo, sunk into the soil), as an operator would measure it. A
/// carriage driven by slip follows V = (1 − i) Vt(θ) through the whole stroke, so the slip is
/// i at every hip angle; the summary reports Vt at the vertical, h θ̇.
pub struct CarriageControl {
    mode: CarriageMode,
    slip: Option<f64>,
    release_s: f64,
    hip_rate: f64,
    /// The hip's height above the foot base [m], measured at release and at the start of
    /// each later push of a gait.
    pub(super) height: f64,
    /// The gait cycle `height` was measured in.
    cycle: u32,
    released: bool,
    /// The carriage speed the summary reports [m/s], once released.
    pub(super) speed: Option<f64>,
}

impl CarriageControl {
    /// The control of `resolved`'s carriage for the testbed `tb` built from it.
    pub fn new(resolved: &ResolvedScenario, tb: &Testbed) -> CarriageControl {
        CarriageControl {
            mode: resolved.mode,
            slip: resolved.slip,
            release_s: resolved.scenario.carriage.release_s,
            hip_rate: resolved.hip.rate,
            height: hip_to_foot(tb),
            cycle: 0,
            released: false,

            speed: None,
        }
    }

    /// Sets the carriage's mode for the coming step.
    pub fn apply(&mut self, tb: &mut Testbed) {
        if !self.released && tb.time >= self.release_s {
            self.height = hip_to_foot(tb);
            tb.set_carriage(self.mode);
            self.speed = match (self.mode, self.slip) {
                (CarriageMode::Driven { .. }, Some(i)) => Some((1.0 - i) * self.height * self.hip_rate),
                (CarriageMode::Driven { speed, .. }, None) => Some(speed),
                _ => None,
            };
            self.released = true;
        }
        if let (true, CarriageMode::Driven { max_force, .. }, Some(i), Some(g)) =
            (self.released, self.mode, self.slip, tb.gait())
        {
            // A gait's later pushes start from their own footprint: h is measured again.
            if g.cycle > self.cycle && g.phase == Phase::Push {
                self.height = hip_to_foot(tb);
                self.cycle = g.cycle;
            }
            // Only the push moves the carriage: it waits while a gait's foot returns.
            let rate = if g.phase == Phase::Push { g.hip_rate } else { 0.0 };
            let speed = (1.0 - i) * self.height * rate / g.hip_angle.cos().powi(2);
            tb.set_carriage(CarriageMode::Driven { speed, max_force });
        }
    }
}

/// The hip's height above the foot base [m].
fn hip_to_foot(tb: &Testbed) -> f64 {
    tb.hip_position().z - tb.foot_base_world().z
}
