//! The gait cycle on the testbed (issue 14): place, load, push, lift, swing forward, place
//! again, with the soil's memory between the strokes. Runs `scenarios/gait_braked_level.toml`
//! through the same path as `testbed-sim run` (its passivity and momentum balance are in
//! `soil_invariants.rs`).

use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::sim::run::{CarriageControl, build};
use testbed_sim::sim::scenario::{ResolvedScenario, Scenario};
use testbed_sim::sim::testbed::{Phase, names};

const URDF: &str = include_str!("../urdf/testbed.urdf");
const GAIT: &str = "scenarios/gait_braked_level.toml";

fn resolve(text: &str) -> ResolvedScenario {
    let s = Scenario::parse(GAIT, text).unwrap();
    s.resolve(&SoilDb::builtin(), &VehicleDb::builtin()).unwrap()
}

/// What one walk did.
#[derive(Debug, Default)]
struct Walk {
    /// Per push: slip 1 − (carriage travel) / (the foot's stroke relative to the carriage).
    slips: Vec<f64>,
    /// Steps of a swing in which any soil node or the face touched the foot.
    swing_contacts: u64,
    /// The largest carriage travel from a swing's start to the next load [m].
    return_travel: f64,
    /// The largest hip-angle error at the end of a swing [rad].
    swing_error: f64,
    /// Placings that ended without touch-down (leg load below half its set-point).
    missed_touchdowns: u32,
}

/// Runs the scenario; `forget` gives the soil a fresh height field at every lift-off, as a
/// soil without memory between stances would be.
fn walk(r: &ResolvedScenario, forget: bool) -> Walk {
    let mut tb = build(r, URDF).unwrap();
    let mut control = CarriageControl::new(r, &tb);
    let hip = tb.model().joint_id(names::HIP).unwrap();
    let set = r.spring.load_setpoint.unwrap();
    let steps = (r.scenario.duration_s / r.scenario.dt_s).round() as u64;
    let mut w = Walk::default();
    let (mut last, mut push_start, mut return_start) = (Phase::Load, None, 0.0);
    for _ in 0..steps {
        control.apply(&mut tb);
        let g = tb.gait().unwrap();
        let foot_rel = tb.foot_base_world().x - tb.carriage_position();
        match (last, g.phase) {
            (Phase::Load, Phase::Push) => push_start = Some((tb.carriage_position(), foot_rel)),
            (Phase::Push, Phase::Lift | Phase::Hold) => {
                let (x0, f0) = push_start.take().unwrap();
                w.slips
                    .push(1.0 - (tb.carriage_position() - x0) / (f0 - foot_rel));
            }
            (Phase::Lift, Phase::Swing) => {
                return_start = tb.carriage_position();
                if forget {
                    tb.soil_state = r.contact.fresh_soil();
                }
            }
            (Phase::Swing, Phase::Place) => {
                w.swing_error = w.swing_error.max((tb.joint_position(hip) - r.hip.start).abs());
            }
            (Phase::Place, Phase::Load) => {
                w.missed_touchdowns += u32::from(tb.potentiometer_load() < 0.5 * set);
                let travel = (tb.carriage_position() - return_start).abs();
                w.return_travel = w.return_travel.max(travel);
            }
            _ => {}
        }
        last = g.phase;
        let wrench = tb.step();
        let c = &wrench.contact;
        if g.phase == Phase::Swing && (c.nodes > 0 || c.face_depth > 0.0) {
            w.swing_contacts += 1;
        }
    }
    w
}

// The cycle works as a rig's would: four pushes; the lifted foot clears the soil through every
// swing (no node nor the face touches it); the hip is back at its start angle within 0.5°
// when the foot is placed; every placing touches down; the brake holds the carriage from the
// swing to the next load (under 0.5 mm: the swing's reaction on it; the carriage coasts to a
// stop during the lift). A lift that did not clear the trench, or a servo that never came
// down, fails here.
#[test]
fn the_foot_lifts_clear_swings_back_and_touches_down_again() {
    let r = resolve(&std::fs::read_to_string(GAIT).unwrap());
    let w = walk(&r, false);
    eprintln!("{w:?}");
    assert_eq!(w.slips.len(), 4, "pushes");
    assert_eq!(w.swing_contacts, 0, "steps of a swing touching the soil");
    assert!(
        w.swing_error < 0.5f64.to_radians(),
        "hip off its start by {} rad",
        w.swing_error
    );
    assert_eq!(w.missed_touchdowns, 0);
    assert!(
        w.return_travel < 5e-4,
        "carriage moved {} m during a return",
        w.return_travel
    );
}

// The soil remembers between strokes, and it matters. The brake (1.0 N) is close to what the
// first push on fresh soil can pull, which makes 31 mm at slip ≈ 0.5; the second push starts
// on fresh soil 30 mm ahead, but its rear face runs into the first stroke's trench, finds no
// soil above the trench floor to push against, and the foot slides back at slip > 0.85; from
// then on every push reruns the same trench at slip ≈ 1. With a fresh height field at every
// lift-off (a soil that forgets, as the 1-D stance state before issue 14 did) the later pushes
// all land on soil as fresh as the first and repeat one another within 0.05 at slip < 0.5.
// (They differ from the first, 0.38 against 0.53: the first starts from the settle, a foot let
// down from 2 mm by the slow load servo; the later ones are placed at the lift speed and start
// 0.7 mm deeper, with more draught.)
#[test]
fn a_later_stroke_steps_into_the_trench_of_an_earlier_one() {
    let r = resolve(&std::fs::read_to_string(GAIT).unwrap());
    let (remembers, forgets) = (walk(&r, false), walk(&r, true));
    eprintln!(
        "slips with memory {:?}, without {:?}",
        remembers.slips, forgets.slips
    );
    let (s, f) = (&remembers.slips, &forgets.slips);
    assert!(
        (0.35..0.7).contains(&s[0]),
        "first push on fresh soil: slip {}",
        s[0]
    );
    assert!(s[1] > 0.85 && s[3] > 0.95, "pushes into the trench: {s:?}");
    let (lo, hi) = f[1..]
        .iter()
        .fold((1.0f64, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
    assert!(hi - lo < 0.05 && hi < 0.5, "a soil without memory: {f:?}");

    assert!(
        (f[0] - s[0]).abs() < 1e-12,
        "the first push is the same either way"
    );
}

// A carriage driven by slip through a gait follows (1 − i) Vt during each push and waits
// while the foot returns: every push measures the slip set (0.5, within 0.03), and the
// carriage does not move from a swing's start to the next load. Driven by the hip's rate
// instead of its push, it would run backward through every swing.
#[test]
fn a_driven_gait_holds_its_slip_and_waits_through_the_returns() {
    let text = std::fs::read_to_string(GAIT).unwrap().replace(
        "mode = \"braked\"\nbrake_force_n = 1.0",
        "mode = \"driven\"\nslip = 0.5",
    );
    assert!(text.contains("slip = 0.5"));
    let w = walk(&resolve(&text), false);
    eprintln!("{w:?}");
    assert_eq!(w.slips.len(), 4);
    for s in &w.slips {
        assert!((s - 0.5).abs() < 0.03, "slips {:?}", w.slips);
    }
    assert!(
        w.return_travel < 1e-4,
        "carriage moved {} m during a return",
        w.return_travel
    );
    assert_eq!(w.swing_contacts, 0);
}

// The run's summary counts the steps in which a swing's foot touched the soil (and `run`
// warns): none with the scenario's 30 mm lift, many with 5 mm, which leaves the foot in the
// 10 mm trench.
#[test]
fn a_lift_that_does_not_clear_the_trench_is_reported() {
    let base = std::fs::read_to_string(GAIT).unwrap();
    for (lift, touches) in [("30.0", false), ("5.0", true)] {
        let text = base.replace("lift_mm = 30.0", &format!("lift_mm = {lift}"));
        let r = resolve(&text);
        let null = &mut testbed_sim::sim::record::NullRecorder;
        let s = testbed_sim::sim::run::run(&r, URDF, 1, null, &|_| {}, &|| false).unwrap();
        assert_eq!(
            s.swing_contact_steps > 0,
            touches,
            "lift {lift} mm: {}",
            s.swing_contact_steps
        );
    }
}
