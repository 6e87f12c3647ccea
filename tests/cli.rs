//! The `testbed-sim` command line, run as a user would: outputs, and every bad input is a
//! one-line error naming the field, the value and what is allowed, with exit code 2.

use std::process::Output;

mod common;
use common::cli;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts exit code 2, no panic, and a stderr that contains every `needle`.
fn assert_bad_input(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "exit code 2 for bad input; stderr: {err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "no panic: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "stderr mentions '{n}': {err}");
    }
}

const TABLE1: [&str; 14] = [
    "predict",
    "--vehicle",
    "safer-1",
    "--soil",
    "viking-vl1",
    "--gravity",
    "mars",
    "--gait",
    "wave",
    "--sinkage-mm",
    "10",
    "--slip",
    "1.0",
    "--format",
];

fn predict_json(extra: &[&str]) -> serde_json::Value {
    let mut args: Vec<&str> = TABLE1.to_vec();
    args.push("json");
    args.extend_from_slice(extra);
    let o = cli(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("valid JSON")
}

#[test]
fn predict_json_has_the_documented_fields_and_is_recomputable() {
    let j = predict_json(&[]);
    for key in [
        "vehicle",
        "soil",
        "gravity_m_s2",
        "gait",
        "legs_in_stance",
        "leg_load_n",
        "slip",
        "sinkage_m",
        "stepping_angle_deg",
        "foot",
        "soil_params",
        "forces_n",
        "drawbar_pull_n",
        "static_sinkage_m",
        "slip_sinkage_m",
        "draught",
    ] {
        assert!(j.get(key).is_some(), "field {key}");
    }
    for key in ["shape", "length_m", "width_m", "area_m2"] {
        assert!(j["foot"].get(key).is_some(), "foot.{key}");
    }
    for key in [
        "cohesion_pa",
        "friction_angle_deg",
        "bulk_density_kg_m3",
        "kc",
        "kphi",
        "n",
        "shear_modulus_m",
        "soil_tool_friction_deg",
        "adhesion_pa",
    ] {
        assert!(j["soil_params"].get(key).is_some(), "soil_params.{key}");
    }
    for key in [
        "shear_ho",
        "draught_fd",
        "active_fa",
        "friction_ff",
        "soil_force_per_leg",
    ] {
        assert!(j["forces_n"].get(key).is_some(), "forces_n.{key}");
    }
    for key in [
        "model",
        "width_m",
        "depth_m",
        "failure_angle_deg",
        "n_gamma",
        "n_c",
        "n_q",
        "n_ca",
    ] {
        assert!(j["draught"].get(key).is_some(), "draught.{key}");
    }
    let f = |p: &str| {
        j.pointer(p)
            .and_then(|v| v.as_f64())
            .unwrap_or_else(|| panic!("{p}"))
    };
    // Recompute Ho from the JSON alone with eq. 7 (rectangle): (A c + W tan φ)(1 − K/il (1 − e^(−il/K))).
    let (a, c, w, phi) = (
        f("/foot/area_m2"),
        f("/soil_params/cohesion_pa"),
        f("/leg_load_n"),
        f("/soil_params/friction_angle_deg"),
    );
    let (i, l, k) = (f("/slip"), f("/foot/length_m"), f("/soil_params/shear_modulus_m"));
    let ho = (a * c + w * phi.to_radians().tan()) * (1.0 - k / (i * l) * (1.0 - (-i * l / k).exp()));
    assert!((ho - f("/forces_n/shear_ho")).abs() < 1e-12, "Ho recomputed {ho}");
    // Fd from the printed factors: w z (γ z Nγ + c Nc + q Nq + ca Nca) sin(α + δ).
    let gamma = f("/soil_params/bulk_density_kg_m3") * f("/gravity_m_s2");
    let (z, width) = (f("/draught/depth_m"), f("/draught/width_m"));
    let fd = width
        * z
        * (gamma * z * f("/draught/n_gamma")
            + c * f("/draught/n_c")
            + f("/soil_params/adhesion_pa") * f("/draught/n_ca"))
        * (f("/stepping_angle_deg") + f("/soil_params/soil_tool_friction_deg"))
            .to_radians()
            .sin();
    assert!(
        (fd - f("/forces_n/draught_fd")).abs() < 1e-12,
        "Fd recomputed {fd}"
    );
    let total = f("/forces_n/shear_ho")
        + f("/forces_n/draught_fd")
        + f("/forces_n/active_fa")
        + f("/forces_n/friction_ff");
    assert!((total - f("/forces_n/soil_force_per_leg")).abs() < 1e-12);
    assert!(
        (f("/drawbar_pull_n") - 5.0 * total).abs() < 1e-12,
        "DP = 5 legs × soil force"
    );
    assert_eq!(j["sinkage_source"], "given");
}

#[test]
fn omitted_sinkage_means_the_predicted_slip_sinkage() {
    let o = cli(&[
        "predict",
        "--vehicle",
        "safer-1",
        "--soil",
        "viking-vl1",
        "--slip",
        "0.5",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let z0 = j["static_sinkage_m"].as_f64().unwrap();
    assert!(
        (j["sinkage_m"].as_f64().unwrap() - 2.0 * z0).abs() < 1e-15,
        "Lyasko factor 2 at i = 0.5"
    );
    assert_eq!(
        j["gravity_m_s2"], 3.71,
        "gravity defaults to the soil's body (mars)"
    );
}

#[test]
fn table_and_csv_formats() {
    let mut args: Vec<&str> = TABLE1.to_vec();
    args.push("table");
    let o = cli(&args);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for needle in ["Ho", "Fd", "Fa", "Ff", "drawbar pull", "soil force per leg"] {
        assert!(text.contains(needle), "table shows {needle}");
    }
    let mut args: Vec<&str> = TABLE1.to_vec();
    args.push("csv");
    let o = cli(&args);
    let csv = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 2);
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(
        split_csv(lines[1]).len(),
        header.len(),
        "as many cells as columns"
    );
    assert!(header.contains(&"forces_n.shear_ho") && header.contains(&"draught.failure_angle_deg"));
    // Every column has a value (sources are quoted when they hold commas).
    let idx = header.iter().position(|h| *h == "drawbar_pull_n").unwrap();
    let value: f64 = split_csv(lines[1])[idx].parse().unwrap();
    assert!(value > 6.0 && value < 8.0);
}

/// Splits one CSV line, honouring quoted cells (RFC 4180).
fn split_csv(line: &str) -> Vec<String> {
    let (mut cells, mut cur, mut quoted, mut chars) =
        (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(ch) = chars.next() {
        match (ch, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    cells.push(cur);
    cells
}

#[test]
fn listings() {
    let o = cli(&["soils", "--format", "json"]);
    assert!(o.status.success());
    let soils: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(soils.as_array().unwrap().len() >= 25);
    let o = cli(&["vehicles", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.as_array().unwrap().len() >= 10);
    let o = cli(&["soils"]);
    assert!(String::from_utf8(o.stdout).unwrap().contains("viking-vl2"));
    let o = cli(&["soils", "--class", "lunar-regolith", "--format", "csv"]);
    assert!(
        String::from_utf8(o.stdout)
            .unwrap()
            .lines()
            .skip(1)
            .all(|l| l.contains("lunar-regolith"))
    );
    assert_bad_input(
        &cli(&["soils", "--class", "venus-mud"]),
        &["class", "venus-mud", "allowed", "mars-drift"],
    );
}

#[test]
fn unknown_ids_list_close_matches() {
    let o = cli(&[
        "predict",
        "--vehicle",
        "safer-1",
        "--soil",
        "viking-v1",
        "--slip",
        "1",
    ]);
    assert_bad_input(&o, &["unknown soil 'viking-v1'", "viking-vl1"]);
    let o = cli(&[
        "predict",
        "--vehicle",
        "safer1",
        "--soil",
        "viking-vl1",
        "--slip",
        "1",
    ]);
    assert_bad_input(&o, &["unknown vehicle 'safer1'", "safer-1"]);
}

#[test]
fn out_of_range_arguments_are_one_line_errors() {
    let base = ["predict", "--vehicle", "safer-1", "--soil", "viking-vl1"];
    let cases: [(&[&str], &[&str]); 8] = [
        (&["--slip", "1.5"], &["slip = 1.5", "[0, 1]"]),
        (&["--slip", "-0.1"], &["slip = -0.1"]),
        (&["--slip", "NaN"], &["slip = NaN"]),
        (
            &["--slip", "1", "--sinkage-mm", "-3"],
            &["sinkage_mm = -3", "allowed"],
        ),
        (
            &["--slip", "1", "--stepping-angle-deg", "120"],
            &["stepping_angle_deg = 120", "[20, 90]"],
        ),
        (&["--slip", "1", "--slope-deg", "90"], &["slope_deg = 90", "90)"]),
        (
            &["--slip", "1", "--gravity", "jupiterish"],
            &["gravity", "jupiterish", "earth, mars, moon"],
        ),
        (
            &["--slip", "1", "--gait", "gallop"],
            &["gait", "gallop", "wave, ripple, tripod"],
        ),
    ];
    for (extra, needles) in cases {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        let o = cli(&args);
        assert_bad_input(&o, needles);
        assert_eq!(stderr(&o).trim().lines().count(), 1, "one line: {}", stderr(&o));
    }
}

/// A user soil file with `field = value` substituted into a valid record.
fn soil_file(dir: &std::path::Path, name: &str, field_line: &str) -> std::path::PathBuf {
    let mut text = String::from(
        "[[soil]]\nid = \"my-sand\"\nname = \"My sand\"\nbody = \"earth\"\nkind = \"terrestrial\"\nclass = \"dry-sand\"\nconfidence = \"assumption\"\nsource = \"test\"\n",
    );
    let fields = [
        ("cohesion_pa", "100.0"),
        ("friction_angle_deg", "30.0"),
        ("bulk_density_kg_m3", "1600.0"),
        ("kc", "990.0"),
        ("kphi", "1528430.0"),
        ("n", "1.1"),
        ("shear_modulus_k_m", "0.025"),
        ("k_ref_plate_area_m2", "0.01"),
    ];
    let (bad_key, _) = field_line.split_once(" = ").unwrap_or((field_line, ""));
    for (k, v) in fields {
        if k == bad_key {
            text.push_str(field_line);
            text.push('\n');
        } else {
            text.push_str(&format!("{k} = {v}\n"));
        }
    }
    if !fields.iter().any(|(k, _)| *k == bad_key) {
        text.push_str(field_line);
        text.push('\n');
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn broken_user_soil_files_name_the_file_line_and_field() {
    let tmp = common::temp_dir();
    let dir = tmp.path().to_path_buf();
    std::fs::create_dir_all(&dir).unwrap();
    // (field line, expected line number, needles)
    let cases: [(&str, usize, &[&str]); 6] = [
        ("kphi = nan", 13, &["kphi = NaN", "my-sand"]),
        (
            "friction_angle_deg = 95.0",
            10,
            &["friction_angle_deg = 95", "(0, 90)"],
        ),
        ("n = 0.0", 14, &["n = 0", "(0, inf)"]),
        ("n = -1.0", 14, &["n = -1"]),
        ("colour = \"red\"", 17, &["colour"]),
        ("kc = \"soft\"", 12, &["kc"]),
    ];
    for (k, (line_text, line, needles)) in cases.iter().enumerate() {
        let path = soil_file(&dir, &format!("s{k}.toml"), line_text);
        let o = cli(&[
            "predict",
            "--vehicle",
            "safer-1",
            "--soil",
            "my-sand",
            "--slip",
            "0.5",
            "--soils",
            path.to_str().unwrap(),
        ]);
        let loc = format!("{}:{line}:", path.display());
        let mut all = vec![loc.as_str()];
        all.extend_from_slice(needles);
        assert_bad_input(&o, &all);
        assert_eq!(stderr(&o).trim().lines().count(), 1, "one line: {}", stderr(&o));
    }
    // A valid user file works and its soil is used.
    let good = soil_file(&dir, "good.toml", "cohesion_pa = 100.0");
    let o = cli(&[
        "predict",
        "--vehicle",
        "safer-1",
        "--soil",
        "my-sand",
        "--slip",
        "0.5",
        "--soils",
        good.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // Interface defaults (δ = 2φ/3, c_a = c/2) apply and are reported as analogues.
    assert!((j["soil_params"]["soil_tool_friction_deg"].as_f64().unwrap() - 20.0).abs() < 1e-9);
    assert_eq!(j["soil_params"]["adhesion_pa"], 50.0);
    assert!(
        j["analogues"]["soil.adhesion_pa"]
            .as_str()
            .unwrap()
            .contains("default")
    );
    // A missing file is a clear error too.
    let o = cli(&["soils", "--soils", "/nonexistent/soils.toml"]);
    assert_bad_input(&o, &["/nonexistent/soils.toml", "cannot read"]);
}

#[test]
fn broken_user_vehicle_file_names_the_line() {
    let tmp = common::temp_dir();
    let dir = tmp.path().to_path_buf();
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("v.toml");
    std::fs::write(
        &path,
        "[[vehicle]]\nid = \"bot\"\nname = \"Bot\"\nmass_kg = -2.0\nlegs = 6\nfoot = { shape = \"circle\", radius_m = 0.01 }\nleg_width_m = 0.005\nstepping_angle_deg = 90.0\ngaits = [\"wave\"]\nconfidence = \"assumption\"\nsource = \"test\"\n",
    )
    .unwrap();
    let o = cli(&["vehicles", "--vehicles", path.to_str().unwrap()]);
    assert_bad_input(&o, &[&format!("{}:4:", path.display()), "bot", "mass_kg = -2"]);
}

// A sweep writes CSV, JSON, PNG and SVG, and its points equal `predict` at the same inputs.
#[test]
fn sweep_writes_tables_and_plots_that_match_predict() {
    let tmp = common::temp_dir();
    let dir = tmp.path().to_path_buf();
    let o = cli(&[
        "sweep",
        "--vehicle",
        "safer-1",
        "--soil",
        "viking-vl1,viking-vl2",
        "--axis",
        "sinkage",
        "--from",
        "0",
        "--to",
        "20",
        "--steps",
        "5",
        "--slip",
        "1",
        "--gait",
        "wave",
        "--out",
        dir.to_str().unwrap(),
        "--name",
        "s",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for ext in ["csv", "json", "png", "svg"] {
        assert!(
            dir.join(format!("s.{ext}")).metadata().unwrap().len() > 100,
            "s.{ext} written"
        );
    }
    let png = std::fs::read(dir.join("s.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "a real PNG");
    let svg = std::fs::read_to_string(dir.join("s.svg")).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("sinkage z [mm]") && svg.contains("viking-vl2 / wave"),
        "axis label and legend in the SVG"
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    let points = doc["points"].as_array().unwrap();
    assert_eq!(points.len(), 10);
    // The 10 mm point on VL1 is Table 1's wave column.
    let p = points
        .iter()
        .find(|p| p["soil"] == "viking-vl1" && p["x"] == 10.0)
        .unwrap();
    let j = predict_json(&[]);
    for (sweep_key, predict_ptr) in [
        ("shear_ho_n", "/forces_n/shear_ho"),
        ("draught_fd_n", "/forces_n/draught_fd"),
        ("active_fa_n", "/forces_n/active_fa"),
        ("friction_ff_n", "/forces_n/friction_ff"),
        ("drawbar_pull_n", "/drawbar_pull_n"),
    ] {
        assert_eq!(
            p[sweep_key],
            *j.pointer(predict_ptr).unwrap(),
            "{sweep_key} equals predict"
        );
    }
    let csv = std::fs::read_to_string(dir.join("s.csv")).unwrap();
    assert_eq!(csv.lines().count(), 11, "header + 10 rows");
}

#[test]
fn sweep_bad_input() {
    let base = [
        "sweep",
        "--vehicle",
        "safer-1",
        "--soil",
        "viking-vl1",
        "--slip",
        "1",
        "--quiet",
        "--out",
    ];
    let tmp = common::temp_dir();
    let dir = tmp.path().to_path_buf();
    let d = dir.to_str().unwrap();
    let cases: [(&[&str], &[&str]); 5] = [
        (
            &["--axis", "temperature"],
            &[
                "axis = 'temperature'",
                "slip, sinkage, mass, stepping-angle, soil",
            ],
        ),
        (&["--axis", "slip", "--from", "-0.5"], &["from = -0.5", "[0, 1]"]),
        (&["--axis", "mass", "--from", "0"], &["mass kg", "= 0"]),
        (&["--axis", "sinkage", "--steps", "1"], &["steps = 1", "≥ 2"]),
        (&["--axis", "slip", "--slope-deg", "90"], &["slope_deg = 90"]),
    ];
    for (extra, needles) in cases {
        let mut args = base.to_vec();
        args.push(d);
        args.extend_from_slice(extra);
        assert_bad_input(&cli(&args), needles);
    }
    let o = cli(&[
        "sweep",
        "--vehicle",
        "safer-1",
        "--soil-class",
        "venus-mud",
        "--axis",
        "slip",
        "--out",
        d,
    ]);
    assert_bad_input(&o, &["soil-class = 'venus-mud'", "has no soils", "mars-drift"]);
    let o = cli(&[
        "sweep",
        "--vehicle",
        "safer-1",
        "--soil",
        "viking-vl1",
        "--axis",
        "sinkage",
        "--out",
        d,
    ]);
    assert_bad_input(&o, &["--slip is needed"]);
}

// `figures` regenerates every figure and Table 1 in one command.
#[test]
fn figures_writes_every_figure_and_table1() {
    let tmp = common::temp_dir();
    let dir = tmp.path().to_path_buf();
    let o = cli(&["figures", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for fig in ["fig3", "fig5", "fig6", "fig7", "fig9"] {
        for ext in ["png", "svg", "csv", "json"] {
            let f = dir.join(format!("{fig}.{ext}"));
            assert!(
                f.metadata().map(|m| m.len() > 100).unwrap_or(false),
                "{} written",
                f.display()
            );
        }
    }
    let md = std::fs::read_to_string(dir.join("table1.md")).unwrap();
    assert!(md.contains("| Vehicle DP |") && md.contains("(7.05)"), "{md}");
    assert!(dir.join("table1.csv").exists());
    // Fig. 3's trend (paper section 2.2): Fd rises markedly with sinkage, Ho does not change.
    let fig3: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fig3.json")).unwrap()).unwrap();
    let pts = fig3["points"].as_array().unwrap();
    let (first, last) = (&pts[1], pts.last().unwrap());
    assert!(last["draught_fd_n"].as_f64().unwrap() > 10.0 * first["draught_fd_n"].as_f64().unwrap());
    assert_eq!(first["shear_ho_n"], last["shear_ho_n"]);
}

// `assess`: exit 0 for GO, 3 for NO-GO, 2 for bad input; JSON carries the verdict and numbers.
#[test]
fn assess_exit_codes_and_json() {
    let go = cli(&[
        "assess",
        "--vehicle",
        "safer-1",
        "--soil-class",
        "mars-drift",
        "--slope-deg",
        "10",
    ]);
    assert_eq!(go.status.code(), Some(0), "{}", stderr(&go));
    assert!(String::from_utf8_lossy(&go.stdout).starts_with("GO"));
    let nogo = cli(&[
        "assess",
        "--vehicle",
        "safer-1",
        "--soil-class",
        "mars-drift",
        "--slope-deg",
        "60",
        "--format",
        "json",
    ]);
    assert_eq!(nogo.status.code(), Some(3), "{}", stderr(&nogo));
    let j: serde_json::Value = serde_json::from_slice(&nogo.stdout).unwrap();
    assert_eq!(j["verdict"], "NO-GO");
    for g in j["gaits"].as_array().unwrap() {
        assert!(g["available_thrust_n"].as_f64().unwrap() < g["required_thrust_n"].as_f64().unwrap());
        assert!(g["max_slope_deg"].as_f64().unwrap() < 60.0);
    }
    // Percentile mode is reproducible from its seed.
    let args = [
        "assess",
        "--vehicle",
        "safer-1",
        "--soil-class",
        "mars-crusty-cloddy",
        "--slope-deg",
        "20",
        "--percentile",
        "5",
        "--samples",
        "300",
        "--seed",
        "9",
        "--format",
        "json",
    ];
    assert_eq!(cli(&args).stdout, cli(&args).stdout);
    // A sinkage cap can turn GO into NO-GO.
    let capped = cli(&[
        "assess",
        "--vehicle",
        "safer-1",
        "--soil",
        "viking-vl1",
        "--slope-deg",
        "5",
        "--max-sinkage-mm",
        "1",
    ]);
    assert_eq!(capped.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&capped.stdout).contains("sinkage"));
    for (extra, needles) in [
        (
            &["--soil", "viking-vl1", "--slope-deg", "90"][..],
            &["slope_deg = 90", "90)"][..],
        ),
        (
            &["--soil", "viking-vl1", "--slope-deg", "-5"],
            &["slope_deg = -5"],
        ),
        (
            &["--soil-class", "nowhere", "--slope-deg", "5"],
            &["soil-class = 'nowhere'"],
        ),
        (
            &["--soil", "viking-vl1", "--slope-deg", "5", "--margin", "0.5"],
            &["margin = 0.5"],
        ),
        (
            &["--soil", "viking-vl1", "--slope-deg", "5", "--percentile", "120"],
            &["percentile = 120"],
        ),
        (&["--slope-deg", "5"], &["--soil", "--soil-class"]),
    ] {
        let mut args = vec!["assess", "--vehicle", "safer-1"];
        args.extend_from_slice(extra);
        assert_bad_input(&cli(&args), needles);
    }
}

// `grid` writes one CSV row per (soil, vehicle, slip, sinkage), each the drawbar pull that
// `predict` gives at the same inputs (to 1e-12 relative), and refuses bad steps with exit 2.
#[test]
fn grid_rows_equal_predict() {
    use testbed_sim::data::{SoilDb, VehicleDb};
    use testbed_sim::terramech::{Conditions, Gait, ModelOptions, gravity, predict};
    let tmp = common::temp_dir();
    let out = tmp.path().join("grid.csv");
    let o = cli(&[
        "grid",
        "--soil",
        "viking-vl1,viking-vl2",
        "--vehicle",
        "safer-1,dfki-scorpion",
        "--slip-steps",
        "5",
        "--sinkage-max-mm",
        "20",
        "--sinkage-steps",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 2 * 2 * 5 * 3);
    let (soils, vehicles) = (SoilDb::builtin(), VehicleDb::builtin());
    for row in rows {
        let f: Vec<&str> = row.split(',').collect();
        let v = &vehicles.get(f[1]).unwrap().vehicle;
        let cond = Conditions {
            gravity: gravity::MARS,
            gait: Gait::Wave,
            slip: f[3].parse().unwrap(),
            sinkage: Some(f[4].parse::<f64>().unwrap() * 1e-3),
            stepping_angle: v.stepping_angle,
            slope: 0.0,
            surcharge: 0.0,
        };
        let want = predict(v, &soils.get(f[0]).unwrap().soil, &cond, &ModelOptions::default())
            .unwrap()
            .drawbar_pull;
        let got: f64 = f[5].parse().unwrap();
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1e-9),
            "{row}: {got} vs {want}"
        );
    }
    let o = cli(&["grid", "--soil", "viking-vl1", "--slip-steps", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("slip_steps = 1"));
}

// Bounded work (issue 16): a run of more steps than --max-steps (default 2 000 000, which
// admits a 10-minute run at 1 ms) and a sweep, grid or Monte-Carlo population of more points
// than --max-points are refused before anything is allocated, saying how to allow them; a
// duration of 1e300 s cannot be allowed at all. A larger bound lets the same work through.
#[test]
fn unbounded_work_is_refused_before_it_starts() {
    let tmp = common::temp_dir();
    let text = std::fs::read_to_string("scenarios/braked_slope.toml").unwrap();
    let scenario = |duration: &str| {
        let p = tmp.path().join(format!("d{duration}.toml"));
        std::fs::write(
            &p,
            text.replace("duration_s = 3.0", &format!("duration_s = {duration}")),
        )
        .unwrap();
        p.to_str().unwrap().to_string()
    };
    let huge = scenario("1e300");
    assert_bad_input(
        &cli(&["run", &huge, "--no-record"]),
        &["1.000e300 s / 0.001 s", "no --max-steps can allow"],
    );
    let long = scenario("2500.0");
    assert_bad_input(
        &cli(&["run", &long, "--no-record"]),
        &[
            "2500000 steps exceed the bound of 2000000",
            "pass --max-steps 2500000",
        ],
    );
    let ten_minutes = scenario("600.0");
    let o = cli(&["run", &ten_minutes, "--no-record", "--max-steps", "1", "--quiet"]);
    assert_bad_input(&o, &["600000 steps exceed the bound of 1"]);
    let sweep = [
        "sweep",
        "--vehicle",
        "safer-1",
        "--soil",
        "viking-vl1",
        "--axis",
        "slip",
        "--no-plot",
    ];
    let out = tmp.path().join("sweep");
    let mut args = sweep.to_vec();
    args.extend(["--steps", "100000000", "--out", out.to_str().unwrap()]);
    assert_bad_input(
        &cli(&args),
        &[
            "sweep: 200000000 points exceed the bound of 2000000",
            "--max-points 200000000",
        ],
    );
    assert!(!out.exists(), "nothing written");
    let mut args = sweep.to_vec();
    args.extend([
        "--steps",
        "20",
        "--max-points",
        "40",
        "--out",
        out.to_str().unwrap(),
    ]);
    let o = cli(&args);
    assert!(o.status.success(), "{}", stderr(&o));

    let grid = cli(&[
        "grid",
        "--soil-class",
        "lunar-regolith",
        "--slip-steps",
        "100000",
        "--sinkage-max-mm",
        "50",
        "--sinkage-steps",
        "10000",
        "--out",
        tmp.path().join("g.csv").to_str().unwrap(),
    ]);
    assert_bad_input(&grid, &["grid: ", "points exceed the bound of 2000000"]);
    let mc = cli(&[
        "assess",
        "--vehicle",
        "safer-1",
        "--soil-class",
        "lunar-regolith",
        "--slope-deg",
        "5",
        "--percentile",
        "5",
        "--samples",
        "100000000",
    ]);
    assert_bad_input(&mc, &["Monte-Carlo samples: 100000000 points exceed the bound"]);
}

// One overwrite policy (issue 16): every command refuses to overwrite an existing output
// without --force, naming it, and overwrites with it.
#[test]
fn every_command_refuses_to_overwrite_without_force() {
    let tmp = common::temp_dir();
    let d = |name: &str| tmp.path().join(name).to_str().unwrap().to_string();
    let (grid, sweep, figures, report) = (d("grid.csv"), d("sweep"), d("figures"), d("report"));
    let (mcap, rrd) = (d("run.mcap"), d("run.rrd"));
    let commands: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["grid", "--soil", "viking-vl1", "--out", &grid],
            "grid.csv exists",
        ),
        (
            vec![
                "sweep",
                "--vehicle",
                "safer-1",
                "--soil",
                "viking-vl1",
                "--axis",
                "slip",
                "--no-plot",
                "--out",
                &sweep,
            ],
            ".csv exists",
        ),
        (vec!["figures", "--out", &figures], "holds files already"),
        (
            vec!["run", "scenarios/driven_level.toml", "--out", &mcap, "--quiet"],
            "run.mcap exists",
        ),
        (vec!["view", &mcap, "--rrd", &rrd], "run.rrd exists"),
    ];
    for (args, needle) in &commands {
        let first = cli(args);
        assert!(first.status.success(), "{args:?}: {}", stderr(&first));
        assert_bad_input(&cli(args), &[needle, "pass --force"]);
        let mut forced = args.clone();
        forced.push("--force");
        assert!(cli(&forced).status.success(), "{args:?} --force");
    }
    std::fs::create_dir_all(&report).unwrap();
    std::fs::write(tmp.path().join("report/old.txt"), "x").unwrap();
    let suite = tmp.path().join("s.toml");
    std::fs::write(&suite, "name = \"s\"").unwrap();
    let o = cli(&[
        "validate",
        suite.to_str().unwrap(),
        "--report",
        &report,
        "--quiet",
    ]);
    assert_bad_input(&o, &["report holds files already", "pass --force"]);
}

// The ripple: refused for a vehicle that does not list it (none of the database does), with
// the vehicle's gaits; predicted, four of six legs in stance, for a user file that lists it.
#[test]
fn predict_takes_the_ripple_for_a_vehicle_that_lists_it() {
    let base = [
        "predict",
        "--soil",
        "viking-vl1",
        "--slip",
        "0.5",
        "--gait",
        "ripple",
    ];
    let mut args = base.to_vec();
    args.extend_from_slice(&["--vehicle", "safer-1"]);
    let o = cli(&args);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("'ripple' is not one of vehicle 'safer-1''s gaits: allowed wave, tripod"));
    let text = include_str!("../assets/vehicles.toml");
    let start = text.find("[[vehicle]]\nid = \"safer-1\"").unwrap();
    let end = start + 10 + text[start + 10..].find("[[vehicle]]").unwrap();
    let record = text[start..end].replace(
        "gaits = [\"wave\", \"tripod\"]",
        "gaits = [\"wave\", \"ripple\", \"tripod\"]",
    );
    assert!(record.contains("\"ripple\""));
    let dir = common::temp_dir();
    let file = dir.path().join("vehicles.toml");
    std::fs::write(&file, record).unwrap();
    args.truncate(base.len());
    args.extend_from_slice(&["--vehicles", file.to_str().unwrap(), "--vehicle", "safer-1"]);
    let o = cli(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("gait ripple (4 of 6 legs in stance)"), "{out}");
    assert!(out.contains("drawbar pull (4 legs)"), "{out}");
}
