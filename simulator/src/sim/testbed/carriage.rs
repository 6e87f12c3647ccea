//! The forces on the carriage along the rails: the brake, the drive and the bearings' friction,
//! computed here and applied as explicit forces, so that the load cell reads the force that is
//! actually applied (rapier does not report the impulses of a multibody's internal motors).
//!
//! Stiction is regularised by a pre-sliding spring (the bristle of the Dahl and LuGre friction
//! models): a held carriage sits on a spring k and damper c to an anchor, which slides once
//! the force reaches the friction limit, so there is no creep while held, only the spring's
//! deflection F/k (≤ 12 µm per newton at the defaults). The drive is a PD servo on a set-point
//! moving at the set speed, whose set-point follows the carriage while the drive saturates.
//!
//! The gains are explicit (forces from the state at the start of the step) and sized to the
//! moving mass M: c = M / (2 dt) and k = 0.086 M / dt², where the symplectic Euler step of
//! M ẍ = −k x − c ẋ is critically damped (λ² − (2 − α − β) λ + 1 − α = 0 has a double root
//! at α = c dt / M = 0.5, β = k dt² / M = 3/2 − √2). In driven mode the bearings' spring sits
//! in parallel with the drive's (α = 1, β = 0.17 while they stick: roots 0 and 0.83, stable,
//! not critically damped).

use super::CarriageMode;

/// Critical damping of the explicit step at α = 0.5: β = 3/2 − √2.
const BETA: f64 = 1.5 - std::f64::consts::SQRT_2;

/// The carriage's friction and drive state: per run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CarriageState {
    /// Anchor of the brake's (or the drive's) pre-sliding spring [m along the rail].
    tow_anchor: f64,
    /// Anchor of the bearings' pre-sliding spring [m].
    bearing_anchor: f64,
    /// The forces applied this step.
    pub load_cell: LoadCell,
}

/// What the carriage's load cell and bearings carry this step [N, along +X].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoadCell {
    /// The brake's or the drive's force on the carriage: what the load cell reads.
    pub tow: f64,
    /// The bearings' friction on the carriage.
    pub bearing: f64,
}

impl LoadCell {
    /// Both together: every force on the carriage along the rails besides the leg.
    pub fn total(&self) -> f64 {
        self.tow + self.bearing
    }
}

/// Pre-sliding gains (k [N/m], c [N·s/m]) for moving mass `mass` [kg] at step `dt` [s].
pub fn gains(mass: f64, dt: f64) -> (f64, f64) {
    (BETA * mass / (dt * dt), 0.5 * mass / dt)
}

/// A friction force of limit `limit` [N] on a pre-sliding spring (k, c) to `anchor`, at
/// carriage position `x` [m] and velocity `v` [m/s].
fn stiction(limit: f64, (k, c): (f64, f64), anchor: &mut f64, x: f64, v: f64) -> f64 {
    let trial = -k * (x - *anchor) - c * v;
    if trial.abs() <= limit {
        return trial;
    }
    let f = limit.copysign(trial);
    // Slipping: the anchor follows, the spring holding the full friction.
    *anchor = x + f / k;
    f
}

impl CarriageState {
    /// A carriage held where it stands at `x` [m].
    pub fn at(x: f64) -> CarriageState {
        CarriageState {
            tow_anchor: x,
            bearing_anchor: x,
            load_cell: LoadCell::default(),
        }
    }

    /// The forces this step for `mode`, bearing friction `bearing` [N], gains `(k, c)`, the
    /// carriage at `x` [m] moving at `v` [m/s]; `dt` [s] advances the drive's set-point.
    pub fn forces(
        &mut self,
        mode: CarriageMode,
        bearing: f64,
        (k, c): (f64, f64),
        x: f64,
        v: f64,
        dt: f64,
    ) -> LoadCell {
        let cell = match mode {
            CarriageMode::Free => LoadCell {
                tow: 0.0,
                bearing: stiction(bearing, (k, c), &mut self.bearing_anchor, x, v),
            },
            CarriageMode::Braked { force } => {
                // Two frictions in parallel share the spring in proportion to their limits, so
                // that they slip together.
                let share = if force + bearing > 0.0 {
                    force / (force + bearing)
                } else {
                    0.5
                };
                let (kt, ct, kb, cb) = (k * share, c * share, k * (1.0 - share), c * (1.0 - share));
                LoadCell {
                    tow: stiction(force, (kt, ct), &mut self.tow_anchor, x, v),
                    bearing: stiction(bearing, (kb, cb), &mut self.bearing_anchor, x, v),
                }
            }
            CarriageMode::Driven { speed, max_force } => {
                self.tow_anchor += speed * dt;
                let trial = k * (self.tow_anchor - x) + c * (speed - v);
                let tow = trial.clamp(-max_force, max_force);
                if tow != trial {
                    self.tow_anchor = x + (tow - c * (speed - v)) / k;
                }
                LoadCell {
                    tow,
                    bearing: stiction(bearing, (k, c), &mut self.bearing_anchor, x, v),
                }
            }
        };
        self.load_cell = cell;
        cell
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point mass M on the rail under a constant push, stepped as rapier does (symplectic
    /// Euler), with the carriage forces.
    fn simulate(mode: CarriageMode, push: f64, steps: usize) -> (Vec<f64>, Vec<f64>, CarriageState) {
        let (m, dt, bearing) = (1.2, 1e-3, 0.05);
        let g = gains(m, dt);
        let (mut x, mut v, mut s) = (0.0, 0.0, CarriageState::at(0.0));
        let (mut xs, mut fs) = (Vec::new(), Vec::new());
        for _ in 0..steps {
            let f = s.forces(mode, bearing, g, x, v, dt).total();
            v += dt * (push + f) / m;
            x += dt * v;
            xs.push(x);
            fs.push(f);
        }
        (xs, fs, s)
    }

    // A brake holds a push below its limit with no creep: the carriage comes to rest within
    // push / k and stays (the last second moves it by less than a nanometre), and the load
    // cell then reads the push (static balance).
    #[test]
    fn a_brake_holds_below_its_limit_without_creep() {
        let (xs, fs, _) = simulate(CarriageMode::Braked { force: 2.0 }, 1.5, 3000);
        let k = gains(1.2, 1e-3).0;
        assert!(
            xs.iter().all(|x| x.abs() <= 1.5 / k * 1.01),
            "deflection within push/k"
        );
        assert!(
            (xs[2999] - xs[1999]).abs() < 1e-9,
            "creep {}",
            xs[2999] - xs[1999]
        );
        assert!((fs[2999] + 1.5).abs() < 1e-9, "load cell {}", fs[2999]);
    }

    // Above the limit it slips at the Coulomb deceleration: a = (push − F_brake − F_b) / M.
    #[test]
    fn a_brake_slips_above_its_limit_at_the_coulomb_force() {
        let (xs, fs, _) = simulate(CarriageMode::Braked { force: 1.0 }, 1.5, 2000);
        assert!(
            fs[1000..].iter().all(|f| (f + 1.05).abs() < 1e-12),
            "friction = -(1 + 0.05) N"
        );
        let a = (xs[1999] - 2.0 * xs[1499] + xs[999]) / (0.5f64 * 0.5);
        assert!((a - 0.45 / 1.2).abs() < 1e-6, "a = {a}");
    }

    // The drive holds its set speed against a load below its limit with no steady error, and
    // its load cell reads that load; past the limit it saturates at the limit.
    #[test]
    fn a_drive_holds_its_speed_and_saturates_at_its_limit() {
        let mode = CarriageMode::Driven {
            speed: 0.02,
            max_force: 5.0,
        };
        let (xs, fs, s) = simulate(mode, -3.0, 3000);
        let v = (xs[2999] - xs[1999]) / 1.0;
        assert!((v - 0.02).abs() < 1e-9, "speed {v}");
        assert!(
            (s.load_cell.tow - 3.05).abs() < 1e-6,
            "tow {} (3 N load + 0.05 N bearing)",
            s.load_cell.tow
        );
        let (_, fs2, _) = simulate(mode, -8.0, 3000);
        assert!(
            (fs2[2999] - (5.0 + 0.05)).abs() < 1e-9,
            "saturated: {}",
            fs2[2999]
        );
        let _ = fs;
    }
}
