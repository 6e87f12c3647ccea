//! Campaigns over rover scenarios (issue 27): the axes reach each point's walk, one row per
//! point and tether level, and bad campaign input is exit 2 naming the key.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::{cli, temp_dir};

/// A short walk: two levels, one measured cycle each.
const BASE: &str = r#"
name = "short"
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

/// Writes the base and a campaign over it with `axes` (TOML) and `extra` lines.
fn campaign(dir: &Path, extra: &str, axes: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("base.toml"), BASE).unwrap();
    let text = format!("name = \"rc\"\nbase = \"base.toml\"\n{extra}\n{axes}");
    let path = dir.join("rc.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The CSV's rows as column → value maps.
fn rows(text: &str) -> Vec<BTreeMap<String, String>> {
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            head.iter()
                .map(|h| h.to_string())
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

const AXES: &str = r#"
[[axis]]
key = "gait.gait"
values = ["wave", "tripod"]
[[axis]]
key = "soil.tilt_deg"
values = [0.0, 10.0]
"#;

// Four points, each walked through its two levels: eight rows in point order (the first axis
// slowest). Point 1's rows (wave, 10°: its coordinates (0, 1) tell the axes' order apart) are
// what `rover run` gives for its scenario written out by hand (a consistency check: the axes'
// values reach the walk, in the order the rows say).
#[test]
fn a_rover_campaign_walks_every_point_with_its_axes_values() {
    let dir = temp_dir();
    let file = campaign(dir.path(), "", AXES);
    let out = dir.path().join("out");
    let o = cli(&[
        "campaign",
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("4 rover points walked"), "{text}");
    let rows = rows(&std::fs::read_to_string(out.join("summary.csv")).unwrap());
    assert_eq!(rows.len(), 8, "4 points × 2 levels");
    let cells = |k: &str| rows.iter().map(|r| r[k].as_str()).collect::<Vec<_>>();
    assert_eq!(cells("point"), ["0", "0", "1", "1", "2", "2", "3", "3"]);
    assert_eq!(
        cells("gait"),
        [
            "Wave", "Wave", "Wave", "Wave", "Tripod", "Tripod", "Tripod", "Tripod"
        ]
    );
    assert_eq!(cells("tilt_deg"), ["0", "0", "10", "10", "0", "0", "10", "10"]);
    let fraction = |i: usize| rows[i]["pull_over_weight"].parse::<f64>().unwrap();
    assert!(
        fraction(0) == 0.0 && (fraction(1) - 0.1).abs() < 1e-12,
        "{} {}",
        fraction(0),
        fraction(1)
    );
    assert!(out.join("plots/dbp_slip.png").exists() && out.join("plots/dbp_slip.svg").exists());
    // Point 1 by hand.
    let by_hand = dir.path().join("last.toml");
    let last = BASE
        .replace("id = \"viking-vl1\"", "id = \"viking-vl1\"\ntilt_deg = 10.0")
        .replace("gait = \"tripod\"", "gait = \"wave\"");
    std::fs::write(&by_hand, last).unwrap();
    let csv = dir.path().join("last.csv");
    let o = cli(&[
        "rover",
        "run",
        by_hand.to_str().unwrap(),
        "--no-record",
        "--quiet",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let alone = self::rows(&std::fs::read_to_string(&csv).unwrap());
    assert_eq!(alone.len(), 2);
    for (a, c) in alone.iter().zip(&rows[2..4]) {
        for k in [
            "pull_n",
            "speed_m_s",
            "slip",
            "sinkage_m",
            "soil_thrust_n",
            "swing_drag_n",
        ] {
            assert_eq!(a[k], c[k], "{k}");
        }
        assert_eq!(a["lptpt_dp_n"], c["lptpt_dp_n"]);
    }
    // On the slope the feet carry the tether and m g sin θ: P/W + tan θ.
    let carried = rows[3]["pull_plus_slope_over_weight"].parse::<f64>().unwrap();
    let pw = rows[3]["pull_over_weight"].parse::<f64>().unwrap();
    assert!(
        (carried - pw - 10f64.to_radians().tan()).abs() < 1e-12,
        "{carried} {pw}"
    );
    // The slope matters: the same gait walks slower across it.
    let speed = |i: usize| rows[i]["speed_m_s"].parse::<f64>().unwrap();
    assert!(
        speed(6) < speed(4),
        "tripod: {} on 10° against {} level",
        speed(6),
        speed(4)
    );
    // The outputs are not overwritten without --force.
    let o = cli(&[
        "campaign",
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
}

// Bad input: exit 2, the key or flag named, before any walk.
#[test]
fn bad_rover_campaigns_are_exit_2_naming_the_key() {
    let one = "[[axis]]\nkey = \"gait.gait\"\nvalues = [\"wave\", \"tripod\"]\n";
    let cases: [(&str, String, &[&str], &str); 6] = [
        ("seeds = [1, 2]", one.into(), &[], "seeds"),
        ("keep = \"recordings\"", one.into(), &[], "keep"),
        (
            "",
            "[[axis]]\nkey = \"gait.gait\"\nvalues = [\"wave\", \"gallop\"]\n".into(),
            &[],
            "gallop",
        ),
        (
            "",
            "[[axis]]\nkey = \"record_hz\"\nvalues = [100, 200]\n".into(),
            &[],
            "axis record_hz",
        ),
        (
            "",
            "[[axis]]\nkey = \"tether.levels\"\nvalues = [[0.0]]\n".into(),
            &[],
            "axis tether.levels",
        ),
        ("", one.into(), &["--shard", "1/2"], "--shard"),
    ];
    for (extra, axes, flags, named) in cases {
        let dir = temp_dir();
        let file = campaign(dir.path(), extra, &axes);
        let out = dir.path().join("out");
        let mut args = vec![
            "campaign",
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ];
        args.extend_from_slice(flags);
        let o = cli(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{named}: {err}");
        assert!(err.contains(named), "{named}: {err}");
        assert!(!out.exists(), "{named}: nothing written");
    }
}

// The shipped rover campaign loads: its four points resolved, each its own walk.
#[test]
fn the_shipped_rover_campaign_resolves() {
    use testbed_sim::campaign::rover::{RoverCampaign, is_rover_campaign};
    use testbed_sim::data::{SoilDb, VehicleDb};
    let path = Path::new("campaigns/rover_gait_slope.toml");
    assert!(is_rover_campaign(path).unwrap());
    assert!(!is_rover_campaign(Path::new("campaigns/driven_slip_load.toml")).unwrap());
    let c = RoverCampaign::load(path, &SoilDb::builtin(), &VehicleDb::builtin()).unwrap();
    assert_eq!(c.points.len(), 4);
    assert_eq!(c.label(1), "gait.gait = \"wave\", soil.tilt_deg = 10.0");
    assert!((c.points[1].config.tilt - 10f64.to_radians()).abs() < 1e-12);
}
