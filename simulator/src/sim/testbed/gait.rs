//! The testbed's stroke schedule: what the hip and the leg servo are told to do at each time.
//!
//! A single stroke (no [`GaitCycle`]): the leg loads at the hip's start angle for `hold`, the
//! hip pushes the foot back to its end angle at its rate, and holds there. A gait of N cycles
//! repeats the stance and adds the return: after every push but the last the leg servo lifts
//! the foot by `lift` at `lift_speed`, the hip swings back to the start angle at `swing_rate`
//! with the foot in the air, the servo lowers the foot at `lift_speed` until it touches, and
//! the next cycle loads it for `hold` and pushes. The carriage moves on in between (a free or
//! braked one by what the push gave it), so a later stroke steps onto fresh soil or into an
//! earlier footprint as the slip decides, and the soil's memory is what the next stance meets.
//! The schedule is a function of time only; every phase has a fixed length.

use super::HipProfile;

/// The return stroke of a walking leg on the testbed: lift, swing forward, place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitCycle {
    /// Pushes in the run, ≥ 1 (1: a single stroke).
    pub cycles: u32,
    /// How far the leg servo retracts the spring's base after a push [m], > 0. The foot rises
    /// by this less the spring's compression under load; it must clear the sinkage.
    pub lift: f64,
    /// Speed of the lift, and of the placing descent until touch-down [m/s], > 0.
    pub lift_speed: f64,
    /// Hip rate of the swing back to the start angle [rad/s], > 0.
    pub swing_rate: f64,
}

/// Where in the cycle the testbed is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// The foot is on the soil at the start angle and the servo brings the load up.
    Load,
    /// The hip sweeps the foot back: the stroke.
    Push,
    /// The servo retracts the foot.
    Lift,
    /// The hip swings the lifted foot forward.
    Swing,
    /// The servo lowers the foot until it touches, then regulates its load.
    Place,
    /// After the last push: the hip holds at its end angle under load.
    Hold,
}

/// What the schedule commands at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitState {
    /// The phase.
    pub phase: Phase,
    /// The cycle, from 0.
    pub cycle: u32,
    /// Hip angle target [rad].
    pub hip_angle: f64,
    /// Hip rate target [rad/s].
    pub hip_rate: f64,
}

impl GaitCycle {
    /// Duration of one cycle under `hip` [s]: load, push, lift, swing, place.
    pub fn period(&self, hip: &HipProfile) -> f64 {
        let sweep = hip.end - hip.start;
        hip.hold + sweep / hip.rate + 2.0 * self.lift / self.lift_speed + sweep / self.swing_rate
    }
}

/// The command at time `t` [s] for the sweep `hip` (rate > 0, end > start, as a scenario
/// checks) and, if any, the gait `gait`.
pub fn gait_at(hip: &HipProfile, gait: Option<&GaitCycle>, t: f64) -> GaitState {
    let (cycle, last, mut tau) = match gait {
        None => (0, true, t),
        Some(g) => {
            let period = g.period(hip);
            let k = ((t / period).floor().max(0.0) as u32).min(g.cycles.saturating_sub(1));
            (k, k + 1 >= g.cycles, t - f64::from(k) * period)
        }
    };
    let state = |phase, hip_angle, hip_rate| GaitState {
        phase,
        cycle,
        hip_angle,
        hip_rate,
    };
    if tau < hip.hold {
        return state(Phase::Load, hip.start, 0.0);
    }
    tau -= hip.hold;
    let a = hip.start + hip.rate * tau;
    if a < hip.end {
        return state(Phase::Push, a, hip.rate);
    }
    let Some(g) = gait.filter(|_| !last) else {
        return state(Phase::Hold, hip.end, 0.0);
    };
    tau -= (hip.end - hip.start) / hip.rate;
    let lift = g.lift / g.lift_speed;
    if tau < lift {
        return state(Phase::Lift, hip.end, 0.0);
    }
    let a = hip.end - g.swing_rate * (tau - lift);
    if a > hip.start {
        return state(Phase::Swing, a, -g.swing_rate);
    }
    state(Phase::Place, hip.start, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hip() -> HipProfile {
        HipProfile {
            start: -0.1,
            rate: 0.2,
            end: 0.1,
            hold: 0.5,
            stiffness: 2000.0,
            damping: 20.0,
        }
    }

    const GAIT: GaitCycle = GaitCycle {
        cycles: 3,
        lift: 0.02,
        lift_speed: 0.1,
        swing_rate: 0.4,
    };

    // One cycle: load 0.5 s, push 1 s, lift 0.2 s, swing 0.5 s, place 0.2 s (period 2.4 s);
    // the hip's target is continuous through it and the last push ends in a hold.
    #[test]
    fn the_schedule_runs_load_push_lift_swing_place_then_holds() {
        let h = hip();
        assert!((GAIT.period(&h) - 2.4).abs() < 1e-12);
        let at = |t| gait_at(&h, Some(&GAIT), t);
        let phases = [
            (0.2, Phase::Load, 0),
            (1.0, Phase::Push, 0),
            (1.6, Phase::Lift, 0),
            (2.0, Phase::Swing, 0),
            (2.3, Phase::Place, 0),
            (2.5, Phase::Load, 1),
            (3.4, Phase::Push, 1),
            (6.0, Phase::Push, 2),
            (6.9, Phase::Hold, 2),
            (100.0, Phase::Hold, 2),
        ];
        for (t, phase, cycle) in phases {
            let s = at(t);
            assert_eq!((s.phase, s.cycle), (phase, cycle), "t = {t}");
        }
        assert!((at(1.0).hip_angle - 0.0).abs() < 1e-12, "mid-push at 0");
        assert!((at(2.0).hip_angle - (0.1 - 0.4 * 0.3)).abs() < 1e-12);
        assert_eq!(at(2.0).hip_rate, -0.4);
        let mut t = 0.0;
        let mut prev = at(0.0).hip_angle;
        while t < 8.0 {
            t += 1e-3;
            let a = at(t).hip_angle;
            assert!(
                (a - prev).abs() <= 0.4 * 1e-3 + 1e-12,
                "jump at t = {t}: {prev} -> {a}"
            );
            prev = a;
        }
    }

    // Without a gait the schedule is the single stroke: load, push, hold for ever.
    #[test]
    fn a_single_stroke_holds_after_its_push() {
        let h = hip();
        for (t, phase) in [
            (0.4, Phase::Load),
            (1.4, Phase::Push),
            (1.6, Phase::Hold),
            (50.0, Phase::Hold),
        ] {
            let s = gait_at(&h, None, t);
            assert_eq!((s.phase, s.cycle), (phase, 0), "t = {t}");
        }
        let one = GaitCycle { cycles: 1, ..GAIT };
        for t in [0.4, 1.4, 1.6, 2.0, 50.0] {
            assert_eq!(gait_at(&h, Some(&one), t), gait_at(&h, None, t), "t = {t}");
        }
    }
}
