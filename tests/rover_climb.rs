//! The steepest slope a rover climbs (issue 27), walked: on a rigid Coulomb floor against the
//! closed form tan θ = μ, and on the soil through `rover climb` beside `assess`.

mod common;

use testbed_sim::data::VehicleDb;
use testbed_sim::sim::rover::climb::{ClimbSpec, steepest_slope};
use testbed_sim::sim::rover::gait::RoverGait;
use testbed_sim::sim::rover::{Floor, RoverConfig};

use common::{cli, temp_dir};

/// A short search: 2° brackets, one measured cycle.
fn spec(max_slip: f64) -> ClimbSpec {
    ClimbSpec {
        max_slip,
        resolution: 2f64.to_radians(),
        max_tilt: 40f64.to_radians(),
        settle_cycles: 1,
        measure_cycles: 1,
    }
}

// On a rigid floor of Coulomb friction μ no rover climbs a slope with tan θ > μ: advancing
// steadily its feet need Σ F_t = m g sin θ, and Σ|F_t| ≤ μ ΣF_n = μ m g cos θ (the whole
// body's friction cone). So every tilt walked that climbs is at most atan μ, with no slack, for
// any μ; and where friction is what binds (μ = 0.2, atan μ = 11.31°: measured, climbs at 10.00°,
// not at 11.25°) the steepest climbed is within 3° of it. At μ = 0.4 (atan μ = 21.8°) the tripod
// stops at 17.5°/18.75°, below the floor's limit: something of the rover binds first (not
// separated here), so only the upper bound is asserted there. A friction about 10 % too high
// (a combine rule averaging the foot's with the floor's) fails the bound at μ = 0.2; a flipped
// tilt makes the 40° walk climb (no bracket: the unwrap fails).
#[test]
fn on_a_coulomb_floor_no_slope_steeper_than_atan_mu_is_climbed() {
    let vehicles = VehicleDb::builtin();
    let record = vehicles.get("safer-1").unwrap();
    let rover = record.rover.as_ref().unwrap();
    for (mu, binds) in [(0.2, true), (0.4, false)] {
        let floor = Floor::Rigid { friction: mu };
        let mut base = RoverConfig::for_rover(rover, RoverGait::Tripod, floor, 3.71);
        base.stand = 0.25;
        let climb = steepest_slope(record, &base, &spec(0.2)).unwrap();
        let (lo, hi) = (climb.climbed.unwrap(), climb.failed.unwrap());
        let expected = f64::atan(mu);
        let deg = |x: f64| x.to_degrees();
        eprintln!(
            "μ = {mu}: climbs at {:.2}°, not at {:.2}°; atan μ = {:.2}°",
            deg(lo),
            deg(hi),
            deg(expected)
        );
        let at_most = lo <= expected;
        let at_least = !binds || lo + 3f64.to_radians() >= expected;
        assert!(
            at_most && at_least,
            "μ = {mu}: climbs at {:.1}°, not at {:.1}°; atan μ = {:.1}°; walks {:?}",
            deg(lo),
            deg(hi),
            deg(expected),
            climb
                .walks
                .iter()
                .map(|w| (deg(w.tilt), w.point.map(|p| p.slip)))
                .collect::<Vec<_>>()
        );
    }
}

// `rover climb` on the soil: the bracket it prints is the one its walks show (the CSV: climbs
// at the lower end, not at the upper), and `assess`'s steepest slope stands beside it.
#[test]
fn rover_climb_reports_its_bracket_and_assess_beside_it() {
    let dir = temp_dir();
    let csv = dir.path().join("climb.csv");
    let o = cli(&[
        "rover",
        "climb",
        "--vehicle",
        "safer-1",
        "--soil",
        "viking-vl1",
        "--gait",
        "tripod",
        "--resolution-deg",
        "4",
        "--max-tilt-deg",
        "30",
        "--measure-cycles",
        "1",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("LPTPT (assess, margin 1, slip 1,"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    // (tilt, slip, body contact steps, climbs); a diverged walk has no slip (NaN).
    let walks: Vec<(f64, f64, f64, bool)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let num = |k: usize| c[k].parse().unwrap_or(f64::NAN);
            (num(0), num(2), num(7), c[8] == "true")
        })
        .collect();
    assert!(walks.len() >= 3, "{text}");
    // Each verdict follows from its walk: climbing ⇔ advancing (slip < 1), the body off the
    // floor (the default --max-slip, 1).
    for (tilt, slip, touching, climbs) in &walks {
        assert_eq!(
            *climbs,
            *slip < 1.0 && *touching == 0.0,
            "tilt {tilt}: slip {slip}"
        );
    }
    let lo = walks.iter().filter(|w| w.3).map(|w| w.0).fold(f64::NAN, f64::max);
    let hi = walks
        .iter()
        .filter(|w| !w.3)
        .map(|w| w.0)
        .fold(f64::NAN, f64::min);
    let said = format!(
        "climbs at {:.2}°, not at {:.2}°",
        lo.to_degrees(),
        hi.to_degrees()
    );
    assert!(out.contains(&said), "{said} in {out}");
    // Steeper is harder: the slip rises from the level floor to the failed tilt (a diverged
    // walk, no slip, has failed too).
    let level = walks.iter().find(|w| w.0 == 0.0).unwrap();
    let failed = walks.iter().find(|w| w.0 == hi).unwrap();
    assert!(failed.1.is_nan() || failed.1 > level.1, "{text}");
}

// Bad input: exit 2 naming the flag, before any walk.
#[test]
fn bad_climb_arguments_are_exit_2() {
    let base = ["rover", "climb", "--vehicle", "safer-1", "--soil", "viking-vl1"];
    for (flag, value, named) in [
        ("--max-slip", "0", "--max-slip"),
        ("--max-slip", "1.5", "--max-slip"),
        ("--max-tilt-deg", "45", "--max-tilt-deg"),
        ("--resolution-deg", "0", "--resolution-deg"),
        ("--measure-cycles", "0", "--measure-cycles"),
        ("--speed-mm-s", "-1", "--speed-mm-s"),
    ] {
        let mut args = base.to_vec();
        args.extend([flag, value]);
        let o = cli(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(named), "{flag} {value}: {err}");
    }
}
