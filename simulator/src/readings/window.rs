//! A stroke's state over a window of its readings, and the window and domain in which the
//! analytic model and the emergent soil are compared: the validation gates the force there,
//! identify fits its strokes there and the on-line estimator updates there, so the three
//! share one definition.

use super::capture::Capture;
use super::stats::slope;
use crate::sim::scenario::ResolvedScenario;
use crate::terramech::{LegState, Soil};

/// The default suite's G3 domain, where the emergent soil's force agrees with LPTPT's within
/// 6 %: a measured slip of at least this (`tolerances.force_domain_min_slip` of
/// `scenarios/validation/default.toml`), on a soil with δ = 0.
pub const FORCE_DOMAIN_MIN_SLIP: f64 = 0.7;

/// The default suite's stroke window: the leg within this angle of vertical [deg]
/// (`stroke.window_start_deg` and `window_end_deg`), where the emergent rake agrees with the
/// model's 90°; identify and the on-line estimator measure their strokes there.
pub const STROKE_WINDOW_DEG: f64 = 2.0;

/// Whether a stroke at `slip` on `soil` is inside the default suite's G3 domain. The suite
/// gates viking-vl1 and viking-vl2 with its two feet; other δ = 0 soils and feet are an
/// extrapolation of it (the reason it holds, δ = 0 making the wedge's vertical reaction vanish
/// at a vertical leg, is the soil's, not the two soils').
pub fn in_force_domain(slip: f64, soil: &Soil) -> bool {
    slip >= FORCE_DOMAIN_MIN_SLIP && soil.soil_tool_friction == 0.0
}

/// The model's leg state at the window's load and sinkage, at slip `slip`.
pub fn leg_state(w: &Window, r: &ResolvedScenario, slip: f64) -> LegState {
    LegState {
        gravity: r.gravity,
        load: w.normal,
        slip: slip.clamp(0.0, 1.0),
        sinkage: w.sinkage.max(0.0),
        stepping_angle: r.contact.stepping_angle,
        surcharge: 0.0,
    }
}

/// Mean of `f` over the samples with time in [t0, t1].
pub fn window_mean<T>(
    samples: &[T],
    t: impl Fn(&T) -> f64,
    f: impl Fn(&T) -> f64,
    t0: f64,
    t1: f64,
) -> (f64, usize) {
    let (mut s, mut n) = (0.0, 0usize);
    for x in samples.iter().filter(|x| (t0..=t1).contains(&t(x))) {
        s += f(x);
        n += 1;
    }
    (s / n.max(1) as f64, n)
}

/// A stroke's state over a window of time, from its sensors.
#[derive(Debug, Clone, Copy)]
pub struct Window {
    /// The window's start [s].
    pub t0: f64,
    /// Its end [s].
    pub t1: f64,
    /// Slip 1 − V/Vt.
    pub slip: f64,
    /// Carriage speed V [m/s].
    pub v: f64,
    /// Stroke speed Vt: the foot's speed relative to the carriage [m/s].
    pub vt: f64,
    /// Horizontal force on the foot [N].
    pub fx: f64,
    /// Normal load on the foot [N].
    pub normal: f64,
    /// Sinkage [m].
    pub sinkage: f64,
    /// Samples averaged (F/T, motion capture).
    pub samples: [usize; 2],
}

impl Window {
    /// The first stroke's window of a run of `r`: the hip within
    /// [`STROKE_WINDOW_DEG`] of vertical, after the carriage's release.
    pub fn stroke(c: &Capture, r: &ResolvedScenario, foot_weight: f64) -> anyhow::Result<Window> {
        let deg = STROKE_WINDOW_DEG;
        let h = &r.hip;
        let Some((t0, t1)) = r.vertical_window(deg.to_radians()) else {
            anyhow::bail!(
                "the hip sweeps {:.1} to {:.1} deg, so the leg is never within ±{deg} deg of vertical (where the stroke is measured)",
                h.start.to_degrees(),
                h.end.to_degrees()
            );
        };
        let release = r.scenario.carriage.release_s;
        if t0 < release {
            anyhow::bail!(
                "the leg passes vertical at {t0:.3} s, before the carriage's release at {release} s"
            );
        }
        Window::between(c, t0, t1, foot_weight)
    }

    /// The window [t0, t1] [s] of `c`: the F/T sensor's mean force (the normal with the
    /// foot's weight along the bin's normal, `foot_weight` [N]), the encoder's and the
    /// markers' slopes, the markers' mean sinkage.
    pub fn between(c: &Capture, t0: f64, t1: f64, foot_weight: f64) -> anyhow::Result<Window> {
        let (fx, n_ft) = window_mean(&c.wrench, |w| w.t, |w| w.force[0], t0, t1);
        let (fz, _) = window_mean(&c.wrench, |w| w.t, |w| w.force[2], t0, t1);
        let (marker_z, n_mocap) = window_mean(&c.markers, |p| p.0, |p| p.2, t0, t1);
        let inside = |t: f64| (t0..=t1).contains(&t);
        let v = slope(c.encoder.iter().copied().filter(|p| inside(p.0)));
        let vt = slope(c.markers.iter().filter(|p| inside(p.0)).map(|p| (p.0, -p.1)));
        let (Some(v), Some(vt)) = (v, vt) else {
            anyhow::bail!("the window [{t0:.3}, {t1:.3}] s holds too few encoder or motion-capture samples");
        };
        if n_ft == 0 || vt <= 0.0 {
            anyhow::bail!("no F/T samples or no stroke in the window [{t0:.3}, {t1:.3}] s");
        }
        Ok(Window {
            t0,
            t1,
            slip: 1.0 - v / vt,
            v,
            vt,
            fx,
            normal: fz + foot_weight,
            sinkage: -marker_z,
            samples: [n_ft, n_mocap],
        })
    }
}
