//! The rover's description (issue 27): `[vehicle.rover]` in the vehicle database and
//! `testbed-sim rover urdf`. (The rover in rapier is tested in `rover_walk.rs`.)

mod common;

use testbed_sim::data::VehicleDb;

const VEHICLES: &str = include_str!("../assets/vehicles.toml");

// Bad rover sections are errors naming the vehicle, the field, the value and what is
// allowed, with the file's line: a leg pair without a hip, a length that is not positive, a
// joint range upside down, legs heavier than the vehicle, a value with neither source nor
// stated assumption, a key that is not a field.
#[test]
fn bad_rover_sections_are_clear_errors() {
    let cases = [
        (
            "hips_x_m = [0.06, 0.0, -0.06]",
            "hips_x_m = [0.06, 0.0]",
            "rover.hips_x_m has 2 finite values: allowed one per leg pair (3 for 6 legs)",
        ),
        (
            "femur = { length_m = 0.0325",
            "femur = { length_m = -0.0325",
            "rover.femur.length_m = -0.0325: allowed a finite number > 0",
        ),
        (
            "tibia = [0.0, 150.0] }\ntorque_limits_n_m = { coxa = 0.2",
            "tibia = [150.0, 0.0] }\ntorque_limits_n_m = { coxa = 0.2",
            "rover.joint_limits_deg.tibia = [150, 0]",
        ),
        (
            "torque_limits_n_m = { coxa = 0.2,",
            "torque_limits_n_m = { coxa = 0.0,",
            "rover.torque_limits_n_m.coxa = 0",
        ),
        (
            "foot_mass_kg = 0.003",
            "foot_mass_kg = 0.2",
            "leave the body -0.5900 kg of mass_kg = 0.85",
        ),
        (
            "\"rover.hips\" = \"assumption: three hips",
            "\"rover.hipz\" = \"assumption: three hips",
            "analogue names unknown field 'rover.hipz'",
        ),
        (
            "foot_mass_kg = 0.003",
            "foot_mass_kg = 0.003\ngait = \"wave\"",
            "unknown field `gait`",
        ),
        (
            "hips_x_m = [0.06, 0.0, -0.06]",
            "hips_x_m = [-0.06, 0.0, 0.06]",
            "allowed front to back",
        ),
    ];
    for (from, to, want) in cases {
        assert!(VEHICLES.contains(from), "{from}");
        let err = VehicleDb::parse("vehicles.toml", &VEHICLES.replacen(from, to, 1))
            .unwrap_err()
            .to_string();
        assert!(err.contains(want), "{want}: {err}");
        let line = err.split("vehicles.toml:").nth(1);
        assert!(
            line.is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit())),
            "no line: {err}"
        );
    }
    // Without the assumption and without a source: refused; with a source: accepted.
    // SAFER-1's hips assumption taken out (the first record's line).
    let line = VEHICLES
        .lines()
        .find(|l| l.starts_with("\"rover.hips\""))
        .unwrap();
    let without = VEHICLES.replacen(&format!("{line}\n"), "", 1);
    assert!(without.len() < VEHICLES.len());
    let err = VehicleDb::parse("vehicles.toml", &without)
        .unwrap_err()
        .to_string();
    assert!(err.contains("does not name `rover.hips`"), "{err}");
    let sourced = without.replacen(
        "foot_mass_kg = 0.003",
        "foot_mass_kg = 0.003\nsource = \"a measured rover\"",
        1,
    );
    assert!(VehicleDb::parse("vehicles.toml", &sourced).is_ok());
}

// The body's mass is what the legs leave: body + legs × leg = the vehicle's mass.
#[test]
fn the_masses_sum_to_the_vehicles() {
    for r in VehicleDb::builtin().records.iter() {
        if let Some(rover) = &r.rover {
            let total = rover.body_mass + rover.legs() as f64 * rover.leg_mass();
            assert!((total - r.vehicle.mass).abs() < 1e-12, "{}: {total}", r.id);
            assert_eq!(rover.legs(), r.vehicle.legs as usize);
        }
    }
}

// `rover urdf`: stdout, or a file written atomically and not overwritten without --force; a
// vehicle without a rover, or an unknown one, exits 2 naming it.
#[test]
fn rover_urdf_writes_or_refuses() {
    let o = common::cli(&["rover", "urdf", "--vehicle", "safer-1"]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8(o.stdout).unwrap();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    assert_eq!(robot.joints.len(), 24);
    let dir = common::temp_dir();
    let out = dir.path().join("safer.urdf");
    let path = out.to_str().unwrap();
    let write = |force: &[&str]| {
        let args = [
            &["rover", "urdf", "--vehicle", "safer-1", "--out", path][..],
            force,
        ]
        .concat();
        common::cli(&args)
    };
    assert_eq!(write(&[]).status.code(), Some(0));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    // The second time the file exists: refused without --force, written with it.
    let o = write(&[]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let o = write(&["--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    for (id, want) in [
        ("eth-spacebok", "vehicle 'eth-spacebok' has no [vehicle.rover]"),
        ("nope", "unknown vehicle 'nope'"),
    ] {
        let o = common::cli(&["rover", "urdf", "--vehicle", id]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "{err}");
    }
}

// `rover dbp`: bad input is exit 2 naming the argument and the value, before any walking; a
// short run writes its CSV (one row per level walked, LPTPT's column filled for the tripod).
#[test]
fn rover_dbp_refuses_bad_input_and_writes_its_csv() {
    let base = ["rover", "dbp", "--vehicle", "safer-1", "--soil", "viking-vl1"];
    for (extra, want) in [
        (
            &["--levels", "0.2,0.1"][..],
            "--levels = [0.2, 0.1]: allowed rising",
        ),
        (
            &["--levels", "-0.1,0.1"][..],
            "--levels = [-0.1, 0.1]: allowed rising fractions",
        ),
        (
            &["--speed-mm-s", "0"][..],
            "--speed-mm-s = 0: allowed a speed in (0, 10000]",
        ),
        (&["--measure-cycles", "0"][..], "--measure-cycles = 0"),
        (
            &["--csv", "/nonexistent/dir/dbp.csv"][..],
            "its folder does not exist",
        ),
        (&["--soil", "nope"][..], "nope"),
        (
            &["--gait", "crawl"][..],
            "gait = 'crawl' for 'safer-1': the crawl is laid out for four legs, not 6",
        ),
    ] {
        let mut args = base.to_vec();
        if extra[0] == "--soil" {
            args.truncate(4);
        }
        args.extend_from_slice(extra);
        let o = common::cli(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    let o = common::cli(&[
        "rover",
        "dbp",
        "--vehicle",
        "eth-spacebok",
        "--soil",
        "viking-vl1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("has no [vehicle.rover]"));
    let dir = common::temp_dir();
    let csv = dir.path().join("dbp.csv");
    let mut args = base.to_vec();
    let path = csv.to_str().unwrap();
    args.extend_from_slice(&[
        "--gait",
        "tripod",
        "--levels",
        "0,0.1",
        "--settle-cycles",
        "0",
        "--measure-cycles",
        "1",
        "--csv",
        path,
    ]);
    let o = common::cli(&args);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 3, "{text}");
    assert!(
        rows[0].starts_with("vehicle,soil,gait,commanded_speed_m_s,pull_n"),
        "{text}"
    );
    assert!(
        rows[1..]
            .iter()
            .all(|r| r.starts_with("safer-1,viking-vl1,Tripod,0.016,")),
        "{text}"
    );
    // LPTPT at the vehicle's stepping angle in every row; at the stance feet's rake where the
    // model's range [20°, 90°] holds it, or within 5° past it (held at 90°), empty where the
    // shank leaned further past vertical; a column per field.
    let header: Vec<&str> = rows[0].split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (ff, rake, rake_ff) = (
        column("lptpt_ff_n"),
        column("stance_rake_rad"),
        column("lptpt_rake_ff_n"),
    );
    for r in &rows[1..] {
        let cells: Vec<&str> = r.split(',').collect();
        assert_eq!(cells.len(), header.len(), "{text}");
        assert!(!cells[ff].is_empty(), "LPTPT's column is empty: {text}");
        let alpha: f64 = cells[rake].parse().unwrap();
        assert_eq!(
            cells[rake_ff].is_empty(),
            alpha > std::f64::consts::FRAC_PI_2 + 5f64.to_radians(),
            "{text}"
        );
    }
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("LPTPT at the stance feet's mean face rake"),
        "{table}"
    );
    // The testbed's table: a row per level, each with the rig's stroke (three legs for the
    // tripod) or the reason there is none.
    let rig = table
        .split("The single-leg testbed at the rover's slip")
        .nth(1)
        .unwrap_or_else(|| panic!("no testbed table: {table}"));
    let rows: Vec<&str> = rig.lines().skip(2).take_while(|l| !l.trim().is_empty()).collect();
    assert_eq!(rows.len(), 2, "{rig}");
    for r in rows {
        let cells: Vec<&str> = r.split_whitespace().collect();
        assert!(
            cells.len() == 15 && cells[10] == "3" || r.contains("— ("),
            "{rig}"
        );
    }
    // The CSV exists now: refused without --force (before walking), written with it.
    let o = common::cli(&args);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    args.push("--force");
    let o = common::cli(&args);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

// The ripple's LPTPT: four of SAFER-1's six legs in stance (the model's `Gait::Ripple`), so
// the CSV's drawbar pull is four times the leg's terms, and the same as `predict` gives for
// the ripple at the slip and sinkage the rover reached (Mars' gravity, VL1, the vehicle's
// 90°). Fails if the rover's ripple were summed as another gait (5 or 3 legs) or not at all.
#[test]
fn the_ripple_is_compared_with_lptpts_ripple() {
    use testbed_sim::data::SoilDb;
    use testbed_sim::terramech::{Conditions, Gait, ModelOptions, predict};
    let dir = common::temp_dir();
    let csv = dir.path().join("ripple.csv");
    let args = [
        "rover",
        "dbp",
        "--vehicle",
        "safer-1",
        "--soil",
        "viking-vl1",
        "--gait",
        "ripple",
        "--levels",
        "0",
        "--settle-cycles",
        "0",
        "--measure-cycles",
        "1",
        "--csv",
    ];
    let mut args = args.to_vec();
    args.push(csv.to_str().unwrap());
    let o = common::cli(&args);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    let value = |name: &str| -> f64 {
        let k = rows[0].iter().position(|h| *h == name).unwrap();
        rows[1][k]
            .parse()
            .unwrap_or_else(|e| panic!("{name}: {e}: {text}"))
    };
    let terms: f64 = ["lptpt_ho_n", "lptpt_fd_n", "lptpt_fa_n", "lptpt_ff_n"]
        .iter()
        .map(|n| value(n))
        .sum();
    let dp = value("lptpt_dp_n");
    assert!(
        (dp / (4.0 * terms) - 1.0).abs() < 1e-12,
        "{dp} against 4 × {terms}"
    );
    let vehicle = &VehicleDb::builtin().get("safer-1").unwrap().vehicle.clone();
    let soils = SoilDb::builtin();
    let cond = Conditions {
        gravity: 3.71,
        gait: Gait::Ripple,
        slip: value("slip").clamp(0.0, 1.0),
        sinkage: Some(value("sinkage_m")),
        stepping_angle: vehicle.stepping_angle,
        slope: 0.0,
        surcharge: 0.0,
    };
    let p = predict(
        vehicle,
        &soils.get("viking-vl1").unwrap().soil,
        &cond,
        &ModelOptions::default(),
    )
    .unwrap();
    assert_eq!(p.legs_in_stance, 4);
    assert!(
        (p.drawbar_pull / dp - 1.0).abs() < 1e-9,
        "{} against {dp}",
        p.drawbar_pull
    );
    // The single-leg testbed's column: the validation suite's driven stroke at the rover's
    // slip, SAFER-1's foot loaded with a quarter of the weight (four legs in stance), times
    // four. Run again here through the library, it gives the same force to the bit; fails if
    // the stroke were run at another slip or load, or multiplied by another count of legs.
    assert_eq!(value("testbed_legs"), 4.0);
    let leg = value("testbed_leg_force_n");
    assert_eq!(value("testbed_dp_n"), 4.0 * leg);
    let suite = testbed_sim::validation::Suite::parse(
        "default",
        include_str!("../scenarios/validation/default.toml"),
    )
    .unwrap();
    let urdf = include_str!("../urdf/testbed.urdf");
    let record = VehicleDb::builtin().get("safer-1").unwrap().clone();
    // The stroke at the rover's slip and a quarter of its weight, under gravity `g`.
    let stroke_under = |g: f64| {
        testbed_sim::validation::testbed_stroke(
            &suite,
            &soils,
            &VehicleDb::builtin(),
            urdf,
            ("viking-vl1", "safer-1"),
            g,
            record.vehicle.mass * 3.71 / 4.0,
            value("slip"),
        )
        .unwrap()
    };
    assert_eq!(stroke_under(3.71).force_n, leg, "{text}");
    assert!(leg > 0.0, "{text}");
    // The rig drives the slip it is given (to its window's 0.02 here).
    assert!((value("testbed_slip") - value("slip")).abs() < 0.05, "{text}");
    // The gravity given reaches the rig's soil (VL1's own body is Mars: the same stroke under
    // Earth's gravity, at the same load, is another stroke).
    let earth = stroke_under(9.81);
    assert_ne!(earth.force_n, leg, "{text}");
}
