//! Memory of a 10-minute multi-stroke run (issue 14: under 100 MB, active nodes only). Alone
//! in its test binary, so that the process's peak resident set is this run's.

use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::sim::record::{McapRecorder, RecordingInfo};
use testbed_sim::sim::run::{metadata, run};
use testbed_sim::sim::scenario::Scenario;

const URDF: &str = include_str!("../urdf/testbed.urdf");
const GAIT: &str = "scenarios/gait_braked_level.toml";

/// The process's peak resident set [bytes] (Linux: VmHWM in /proc/self/status).
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

// Ten minutes of walking, recorded to MCAP: the gait at a 0.9 N brake walks at slip ≈ 0.24,
// 51 mm a stroke onto fresh soil, so every stroke adds footprint to the height field (the
// worst case for its memory). The rig's 0.5 m of rail would stop it after ten strokes, so
// here the rails are 20 m long (the URDF's limit only) and so is the bin. The walk must cover
// more than 5 m in over 150 strokes — the test cannot pass by not walking — and the whole
// process, recorder included, stays under 100 MB.

#[test]
fn a_ten_minute_walk_stays_under_100_mb() {
    let text = std::fs::read_to_string(GAIT)
        .unwrap()
        .replace("duration_s = 14.5", "duration_s = 600.0")
        .replace("cycles = 4", "cycles = 1000")
        .replace("brake_force_n = 1.0", "brake_force_n = 0.9")
        .replace("tilt_deg = 0.0", "tilt_deg = 0.0\nbin_length_m = 20.0");
    let rail = r#"<limit lower="-0.5" upper="0.5" effort="200" velocity="1.0"/>"#;
    assert!(URDF.contains(rail));
    let urdf = URDF.replace(
        rail,
        r#"<limit lower="-10" upper="10" effort="200" velocity="1.0"/>"#,
    );
    let r = Scenario::parse(GAIT, &text)
        .unwrap()
        .resolve(&SoilDb::builtin(), &VehicleDb::builtin())
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let info = RecordingInfo {
        scenario: ("gait.toml".into(), text.clone()),
        urdf: ("testbed.urdf".into(), urdf.clone()),
        metadata: metadata(&r, 1),
    };
    let mut rec = McapRecorder::create(&dir.path().join("walk.mcap"), &info).unwrap();
    let s = run(&r, &urdf, 1, &mut rec, &|_| {}, &|| false).unwrap();
    let rss = peak_rss().expect("/proc/self/status");
    let strokes = s.strokes.len();
    eprintln!(
        "{strokes} strokes, carriage travel {:.2} m, peak RSS {:.1} MB",
        s.carriage_travel_m,
        rss as f64 / 1e6
    );
    assert!(strokes > 150, "strokes: {strokes}");
    assert!(
        s.carriage_travel_m > 5.0,
        "the walk covered {} m",
        s.carriage_travel_m
    );
    assert!(rss < 100_000_000, "peak RSS {rss} bytes");
}
