//! Rover scenarios and `testbed-sim rover run` (issue 27): every shipped `scenarios/rover_*.toml`
//! resolves; a run records every rover topic, decodable with the simulator's own message
//! definitions, byte-identical on a second run; the recorded feet carry the tether (the body's
//! momentum balance along X, from the recording alone); bad files are exit 2 naming the field.

use std::collections::BTreeMap;

mod common;
use common::{cli, temp_dir};

use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::sim::msgs::rover::{self as m, topic};
use testbed_sim::sim::msgs::{TfMessage, decode};
use testbed_sim::sim::rover::scenario::RoverScenario;

/// A short walk: SAFER-1's tripod on VL1, a quarter second standing, then two levels of one
/// measured cycle each.
const SHORT: &str = r#"
name = "short"
record_hz = 200
[rover]
vehicle = "safer-1"
[gait]
gait = "tripod"
stand_s = 0.25
[tether]
levels = [0.0, 0.1]
settle_cycles = 0
measure_cycles = 1
[soil]
id = "viking-vl1"
"#;

#[test]
fn every_shipped_rover_scenario_resolves() {
    let (soils, vehicles) = (SoilDb::builtin(), VehicleDb::builtin());
    let mut n = 0;
    for e in std::fs::read_dir("scenarios").unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if !(name.starts_with("rover_") && name.ends_with(".toml")) {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let r = RoverScenario::parse(&name, &text)
            .unwrap()
            .resolve(&soils, &vehicles);
        let r = r.unwrap_or_else(|e| panic!("{name}: {e:#}"));
        assert_eq!(
            format!("{}.toml", r.scenario.name),
            name,
            "the name is the file's"
        );
        n += 1;
    }
    assert!(n >= 4, "{n} rover scenarios");
}

/// Each topic's payloads, in order.
fn messages(bytes: &[u8]) -> BTreeMap<String, Vec<(u64, Vec<u8>)>> {
    let mut out: BTreeMap<String, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    for msg in mcap::MessageStream::new(bytes).unwrap() {
        let msg = msg.unwrap();
        let entry = out.entry(msg.channel.topic.clone()).or_default();
        entry.push((msg.log_time, msg.data.into_owned()));
    }
    out
}

// The recording: every topic at its rate, every message decodes, the names are the URDF's, the
// tether's pull steps through its levels, and a second run writes the same bytes.
#[test]
fn a_rover_run_records_every_topic_and_is_deterministic() {
    let dir = temp_dir();
    let file = dir.path().join("short.toml");
    std::fs::write(&file, SHORT).unwrap();
    let (a, b) = (dir.path().join("a.mcap"), dir.path().join("b.mcap"));
    for out in [&a, &b] {
        let o = cli(&[
            "rover",
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            text.contains("rover safer-1 on viking-vl1, Tripod gait"),
            "{text}"
        );
    }
    let bytes = std::fs::read(&a).unwrap();
    assert_eq!(
        bytes,
        std::fs::read(&b).unwrap(),
        "same scenario: byte-identical recordings"
    );
    let all = messages(&bytes);
    let topics: Vec<&str> = all.keys().map(String::as_str).collect();
    assert_eq!(
        topics,
        [
            "/rover/feet",
            "/rover/joint_states",
            "/rover/soil/height_field",
            "/rover/status",
            "/rover/tether/load_cell",
            "/tf"
        ]
    );
    // 200 Hz at dt = 1 ms: every 5th step; the footprints every 0.1 s.
    let n = all[topic::STATUS].len();
    assert_eq!(all[topic::JOINT_STATES].len(), n);
    let last = all[topic::STATUS][n - 1].0 as f64 * 1e-9;
    assert!(
        (n as f64 - last / 5e-3).abs() <= 1.0,
        "{n} messages over {last} s"
    );
    assert!((all[topic::HEIGHT_FIELD].len() as f64 - last / 0.1).abs() <= 1.0);

    let tf = decode::<TfMessage>(&all["/tf"][0].1).unwrap();
    let links: Vec<&str> = tf.transforms.iter().map(|t| t.child_frame_id).collect();
    assert!(
        links.contains(&"base_link") && links.contains(&"l1_foot"),
        "{links:?}"
    );
    let joints = decode::<m::JointState>(&all[topic::JOINT_STATES][0].1).unwrap();
    assert_eq!(joints.name.len(), 18);
    assert!(
        joints.name.iter().all(|j| links.contains(j)),
        "a joint is named for its child link"
    );
    let pulls: Vec<f64> = all[topic::TETHER]
        .iter()
        .map(|(_, d)| decode::<m::TetherLoadCell>(d).unwrap().fraction_of_weight)
        .collect();
    assert_eq!(pulls.first(), Some(&0.0));
    assert!((pulls.last().unwrap() - 0.1).abs() < 1e-12, "{:?}", pulls.last());
    let status = decode::<m::RoverStatus>(&all[topic::STATUS][n - 1].1).unwrap();
    assert_eq!(status.gait, "tripod");
    assert!(status.slip.is_finite() && status.phase > 1.0, "{status:?}");
}

// The body's momentum balance along X from the recording alone: over the last level's cycle,
// the feet's mean soil force (every foot, swing drag included) equals the tether's pull, plus
// on a slope the weight's part down it, m g sin θ (from the recorded share: n × m g cos θ / n ×
// tan θ), plus the rover's change of momentum over the time, m Δv / T (small for a steady
// walk). A sign flipped on the feet's forces or the tether's breaks it by twice the pull; a foot
// left out by about a sixth of it; the tilt's gravity with the wrong sign, or forces recorded in
// the body's frame instead of the bin's, by 2 m g sin θ (1.1 N at 10°), on the tilted walk.
#[test]
fn the_recorded_feet_carry_the_tether_and_the_slope() {
    for tilt in [0.0, 10.0] {
        let (thrust, pull, slope, inertial) = balance(tilt);
        assert!(pull > 0.05, "{pull}");
        // Measured level: feet 0.3149 N against 0.3154 − 0.0004 N (0.03 % of the pull).
        let carried = pull + slope + inertial;
        assert!(
            (thrust - carried).abs() < 0.01 * (pull + slope),
            "tilt {tilt}°: feet {thrust} vs pull {pull} + slope {slope} + {inertial}"
        );
    }
}

/// The feet's mean X force, the tether's pull, m g sin θ and m Δv / T over the last level of
/// the short walk at `tilt_deg` [N].
fn balance(tilt_deg: f64) -> (f64, f64, f64, f64) {
    let dir = temp_dir();
    let file = dir.path().join("short.toml");
    let text = SHORT.replace("record_hz = 200", "record_hz = 1000").replace(
        "id = \"viking-vl1\"",
        &format!("id = \"viking-vl1\"\ntilt_deg = {tilt_deg}"),
    );
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("r.mcap");
    let (f, o) = (file.to_str().unwrap(), out.to_str().unwrap());
    let run = cli(&["rover", "run", f, "--out", o, "--quiet"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let all = messages(&std::fs::read(&out).unwrap());
    let tether: Vec<f64> = all[topic::TETHER]
        .iter()
        .map(|(_, d)| decode::<m::TetherLoadCell>(d).unwrap().pull_n)
        .collect();
    let pull = *tether.last().unwrap();
    let at_pull: Vec<usize> = (0..tether.len()).filter(|&k| tether[k] == pull).collect();
    let (mut thrust, mut share, mut n) = (0.0, 0.0, 0.0);
    for &k in &at_pull {
        let feet = decode::<m::RoverFeet>(&all[topic::FEET][k].1).unwrap();
        thrust += feet.feet.iter().map(|f| f.force_n.x).sum::<f64>();
        (share, n) = (feet.equal_share_n, feet.feet.len() as f64);
    }
    thrust /= at_pull.len() as f64;
    let speed = |k: usize| {
        decode::<m::RoverStatus>(&all[topic::STATUS][k].1)
            .unwrap()
            .body_velocity_m_s
            .x
    };
    let (first, last) = (at_pull[0], *at_pull.last().unwrap());
    let duration = (all[topic::STATUS][last].0 - all[topic::STATUS][first].0) as f64 * 1e-9;
    let theta = tilt_deg.to_radians();
    // m from the share: n × m g cos θ / n over g cos θ (Mars, the soil's body).
    let mass = n * share / (3.71 * theta.cos());
    let inertial = mass * (speed(last) - speed(first)) / duration;
    let slope = n * share * theta.tan();
    eprintln!(
        "tilt {tilt_deg}°: pull {pull:.4} N, slope {slope:.4} N, feet {thrust:.4} N, m dv/T {inertial:.2e} N over {duration:.3} s"
    );
    (thrust, pull, slope, inertial)
}

// `view` on a rover's recording: the rover's layout, not the testbed's (no bin, no single foot),
// every link posed and drawn, the feet's force arrows and the tether, and the plots the layout
// names; `rerun rrd verify` runs on one in CI.
#[test]
fn view_draws_a_rover_recording() {
    let dir = temp_dir();
    let file = dir.path().join("short.toml");
    std::fs::write(&file, SHORT).unwrap();
    let (mcap, rrd) = (dir.path().join("r.mcap"), dir.path().join("r.rrd"));
    let o = cli(&[
        "rover",
        "run",
        file.to_str().unwrap(),
        "--out",
        mcap.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = cli(&["view", mcap.to_str().unwrap(), "--rrd", rrd.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let found = common::rrd_archetypes(&rrd);
    for (entity, archetype) in [
        ("/world", "Transform3D"),
        ("/world/links/base_link", "Transform3D"),
        ("/world/links/base_link/visual0", "Boxes3D"),
        ("/world/links/r3_foot", "Transform3D"),
        ("/world/links/r3_foot/visual0", "Boxes3D"),
        ("/world/foot_forces", "Arrows3D"),
        ("/world/tether", "Arrows3D"),
        ("/world/soil_surface", "Points3D"),
        ("/plots/drawbar_n/feet_sum", "Scalars"),
        ("/plots/drawbar_n/tether", "Scalars"),
        ("/plots/feet/force_x_n/l1_foot", "Scalars"),
        ("/plots/feet/normal_n/r3_foot", "Scalars"),
        ("/plots/feet/normal_n/equal_share", "Scalars"),
        ("/plots/feet/sinkage_mm/l2_foot", "Scalars"),
        ("/plots/slip", "Scalars"),
        ("/plots/loaded_feet", "Scalars"),
        ("/plots/stability_margin_mm", "Scalars"),
        ("/plots/body/height_mm", "Scalars"),
        ("/plots/body/pitch_deg", "Scalars"),
    ] {
        let got = found
            .get(entity)
            .map(|a| a.iter().any(|x| x.ends_with(archetype)));
        assert_eq!(
            got,
            Some(true),
            "{entity}: {archetype} expected, found {:?}",
            found.get(entity)
        );
    }
    let joints = found
        .keys()
        .filter(|k| k.starts_with("/plots/joints_rad/"))
        .count();
    assert_eq!(joints, 18, "a plot per joint");
    for testbed_only in ["/world/bin", "/world/mocap", "/plots/leg_load_n"] {
        assert!(
            !found.contains_key(testbed_only),
            "{testbed_only} in a rover's view"
        );
    }
    assert_eq!(common::rrd_view_count(&rrd), 12, "the 3-D view and eleven plots");
    assert!(found.contains_key("/plots/feet/normal_n/lptpt_stance_share"));
    assert!(
        !found.contains_key("/plots/drawbar_n/tether_plus_slope"),
        "level: no slope term"
    );
}

// Bad input: exit 2 with the field named, before anything is written.
#[test]
fn bad_rover_scenarios_are_exit_2_naming_the_field() {
    let dir = temp_dir();
    let cases = [
        ("levels = [0.0, 0.1]", "levels = [0.0, -0.1]", "tether.levels"),
        (
            "stand_s = 0.25",
            "stand_s = 0.25\nstride = 3",
            "unknown field `stride`",
        ),
        (
            "vehicle = \"safer-1\"",
            "vehicle = \"viking-lander\"",
            "rover.vehicle: unknown vehicle 'viking-lander'",
        ),
        (
            "id = \"viking-vl1\"",
            "id = \"viking-vl1\"\ntilt_deg = 60",
            "soil.tilt_deg",
        ),
        (
            "gait = \"tripod\"",
            "gait = \"tripod\"\nsway_mm = -1",
            "gait.sway_mm = -1 is out of range",
        ),
        (
            "gait = \"tripod\"",
            "gait = \"crawl\"",
            "gait = 'crawl' for 'safer-1': the crawl is laid out for four legs, not 6",
        ),
    ];
    for (from, to, named) in cases {
        assert!(SHORT.contains(from), "{from}");
        let file = dir.path().join("bad.toml");
        std::fs::write(&file, SHORT.replacen(from, to, 1)).unwrap();
        let out = dir.path().join("bad.mcap");
        let o = cli(&[
            "rover",
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        assert!(err.contains(named), "{to}: {err}");
        assert!(!out.exists() && !dir.path().join("bad.partial.mcap").exists());
    }
    // A testbed scenario is not a rover scenario.
    let o = cli(&[
        "rover",
        "run",
        "scenarios/braked_slope.toml",
        "--no-record",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown field"));
    // An existing recording is kept without --force.
    let file = dir.path().join("short.toml");
    std::fs::write(&file, SHORT).unwrap();
    let out = dir.path().join("kept.mcap");
    std::fs::write(&out, "keep").unwrap();
    let o = cli(&[
        "rover",
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep");
}
