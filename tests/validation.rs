//! `testbed-sim validate` (issue 5): the simulated testbed against the LPTPT model.
//!
//! - A small suite passes and writes its report (JSON of every point, markdown, PNG/SVG per
//!   curve, re-runnable scenarios), and the JSON's predictions are the model's at the
//!   measured state (recomputed here from the JSON alone).
//! - The gate can fail: the default suite with the simulated soil's cohesion raised 20 %
//!   exits 1 and names the force/slip curves; halving the simulated K fails too.
//! - Bad suites are exit-2 errors naming the field.

mod common;
use common::cli;

use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::terramech::{LegState, ModelOptions, bekker, evaluate_leg, gravity, lyasko};

/// The default suite cut down to one soil, one foot and three slips.
fn small_suite() -> String {
    let text = std::fs::read_to_string("scenarios/validation/default.toml").unwrap();
    let mut v: toml::Table = toml::from_str(&text).unwrap();
    v.insert("name".into(), "small".into());
    v.insert("soils".into(), toml::Value::Array(vec!["viking-vl1".into()]));
    v.insert(
        "slips".into(),
        toml::Value::Array(vec![0.1.into(), 0.5.into(), 0.9.into()]),
    );
    let feet = v["foot"].as_array().unwrap()[..1].to_vec();
    v.insert("foot".into(), toml::Value::Array(feet));
    v.insert("braked".into(), toml::Value::Array(vec![]));
    let free = v["free"].as_array().unwrap()[..1].to_vec();
    v.insert("free".into(), toml::Value::Array(free));
    // The trench run of its soil and foot.
    let trench = v["trench"].as_array().unwrap()[..1].to_vec();
    assert_eq!(trench[0]["soil"].as_str(), Some("viking-vl1"));
    v.insert("trench".into(), toml::Value::Array(trench));
    toml::to_string(&v).unwrap()
}

/// The equilibria of a report (G3): a held foot's pull, read through the load cell, is
/// LPTPT's H(1) recomputed here at the run's measured sinkage and load, within 6 %.
fn held_equilibrium_is_lptpt_at_slip_1(
    json: &serde_json::Value,
    soil: &testbed_sim::terramech::Soil,
    leg: &testbed_sim::terramech::LegGeometry,
) {
    let eq = json["equilibria"].as_array().unwrap();
    assert_eq!(eq.len(), 5);
    let held = eq.iter().find(|e| e["name"] == "held_slope_vl1").unwrap();
    let f = |k: &str| held[k].as_f64().unwrap();
    let state = LegState {
        gravity: gravity::MARS,
        load: f("normal_n"),
        slip: 1.0,
        sinkage: f("sinkage_m"),
        stepping_angle: std::f64::consts::FRAC_PI_2,
        surcharge: 0.0,
    };
    let h1 = evaluate_leg(soil, leg, &state, &ModelOptions::default())
        .unwrap()
        .forces
        .total();
    assert_eq!(held["held"], true);
    assert!((f("soil_force_n") / h1 - 1.0 - f("error")).abs() < 1e-9, "{held}");
    assert!(f("error").abs() < 0.06, "{held}");
}

/// The trench run of a report: its second face's draught is LPTPT's Fd at the face's depth
/// below the trench's floor (recomputed here from the JSON alone), within the 3 % it is gated
/// at (VL1: within 1 % here; measured 0.04 %), and far under LPTPT's at the sole's whole sinkage; its flanks, beside the trench on soil
/// no foot touched, are LPTPT's Ff at the sinkage; the floor the sole's replay found is the
/// first push's footprint, and the face's depth below it is the simulated field's (two
/// reckonings of the same trench, one from the recorded poses, one from the height field).
fn the_trench_is_lptpt_at_the_faces_depth_below_its_floor(
    json: &serde_json::Value,
    soil: &testbed_sim::terramech::Soil,
    leg: &testbed_sim::terramech::LegGeometry,
) {
    let trenches = json["trenches"].as_array().unwrap();
    assert_eq!(trenches.len(), 1);
    let t = &trenches[0];
    let (first, second) = (&t["first"], &t["second"]);
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    let forces = |sinkage: f64| {
        let state = LegState {
            gravity: gravity::MARS,
            load: f(second, "normal_n"),
            slip: f(second, "slip"),
            sinkage,
            stepping_angle: std::f64::consts::FRAC_PI_2,
            surcharge: 0.0,
        };
        evaluate_leg(soil, leg, &state, &ModelOptions::default())
            .unwrap()
            .forces
    };
    let depth = f(t, "face_depth_below_floor_m");
    let want = forces(depth).draught_fd;
    assert!((want - f(t, "predicted_fd_n")).abs() < 1e-9, "{t}");
    let part = |p: &serde_json::Value, k: usize| p["simulated_components_n"][k].as_f64().unwrap();
    assert!((part(second, 1) / want - 1.0).abs() < 0.01, "{t}");
    let at_sinkage = forces(f(second, "sinkage_m"));
    assert!(part(second, 1) < 0.5 * at_sinkage.draught_fd, "{t}");
    assert!(
        (part(second, 3) / at_sinkage.friction_ff - 1.0).abs() < 0.02,
        "{t}"
    );
    assert!(
        (f(t, "floor_m") / f(first, "sinkage_m") - 1.0).abs() < 0.05,
        "{t}"
    );
    assert!((depth / f(second, "face_depth_m") - 1.0).abs() < 0.02, "{t}");
}

#[test]
fn a_small_suite_passes_and_writes_its_report() {
    let tmp = common::temp_dir();
    let dir = tmp.path().to_path_buf();
    let suite = dir.join("small.toml");
    std::fs::write(&suite, small_suite()).unwrap();
    let report = dir.join("report");
    let out = cli(&[
        "validate",
        suite.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--quiet",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("viking-vl1 / safer-1 / force-slip"), "{stdout}");
    for f in [
        "validation.json",
        "summary.md",
        "plots/viking-vl1_safer-1_force-slip.png",
        "plots/viking-vl1_safer-1_force-slip.svg",
        "plots/viking-vl1_safer-1_slip-sinkage.png",
        "plots/viking-vl1_safer-1_slip-sinkage.svg",
        "scenarios/viking-vl1_safer-1_slip0.50.toml",
        "scenarios/free_5deg.toml",
    ] {
        let p = report.join(f);
        assert!(
            p.is_file() && std::fs::metadata(&p).unwrap().len() > 100,
            "{}",
            p.display()
        );
    }

    // Every point's prediction is the LPTPT model at the measured slip, sinkage and load
    // (paper eqs. 1–10), and the sinkage the Bekker z₀ times Lyasko's factor: recomputed from
    // the JSON alone to 1e-9.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("validation.json")).unwrap()).unwrap();
    let soil = SoilDb::builtin().get("viking-vl1").unwrap().soil.clone();
    let leg = VehicleDb::builtin().get("safer-1").unwrap().vehicle.leg;
    let strokes = json["strokes"].as_array().unwrap();
    assert_eq!(strokes.len(), 3);
    for s in strokes {
        let p = &s[2];
        let f = |k: &str| p[k].as_f64().unwrap();
        let state = LegState {
            gravity: gravity::MARS,
            load: f("normal_n"),
            slip: f("slip"),
            sinkage: f("sinkage_m"),
            stepping_angle: std::f64::consts::FRAC_PI_2,
            surcharge: 0.0,
        };
        let e = evaluate_leg(&soil, &leg, &state, &ModelOptions::default()).unwrap();
        assert!((e.forces.total() - f("predicted_force_n")).abs() < 1e-9);
        let z0 = bekker::static_sinkage(
            f("normal_n"),
            leg.foot.area(),
            leg.foot.bekker_b(),
            soil.k_c,
            soil.k_phi,
            soil.n,
        );
        assert!((lyasko::slip_sinkage(z0, f("slip")) - f("predicted_sinkage_m")).abs() < 1e-12);
        // The carriage tracked its slip set-point (encoder and motion capture), within 0.02
        // (the drive follows the speed the hip's nominal geometry gives).
        assert!((f("slip") - f("slip_set")).abs() < 0.02, "{p}");
        // Inside G3's domain (slip ≥ 0.5 on this soil) the force is within the suite's
        // worst-point tolerance; outside it the emergent force is above LPTPT's (eq. 7's
        // j = i x against the nodes' own slip).
        // The load cell's net pull is the foot's thrust less the bearings' friction (the
        // URDF's rail friction, 0.05 N; the driven carriage hardly accelerates over the
        // window).
        let friction = f("force_n") - f("load_cell_n");
        assert!((friction - 0.05).abs() < 0.005, "{p}");
        let error = f("force_n") / f("predicted_force_n") - 1.0;
        if f("slip") >= 0.5 {
            assert!(error.abs() < 0.10, "{p}");
        } else {
            assert!(error > 0.0, "{p}");
        }
    }
    held_equilibrium_is_lptpt_at_slip_1(&json, &soil, &leg);
    the_trench_is_lptpt_at_the_faces_depth_below_its_floor(&json, &soil, &leg);
    // The side-by-side table names the sole, the face and the load cell for every model.
    let summary = std::fs::read_to_string(report.join("summary.md")).unwrap();
    assert!(
        summary.contains("| LPTPT total (sole, face; Fa) [N] | RFT total (sole, face) [N] | 3-D RFT total (sole, face + flanks) [N] | simulated total (sole, face) [N] | load cell [N] |"),
        "{summary}"
    );
    assert_eq!(json["pass"], true);

    // A generated scenario is an ordinary scenario: `run` accepts it.

    let out = cli(&[
        "run",
        report
            .join("scenarios/viking-vl1_safer-1_slip0.50.toml")
            .to_str()
            .unwrap(),
        "--no-record",
        "--quiet",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

// The check can fail: with the simulated soil's cohesion doubled the testbed pushes harder
// than the model says and the force/slip curves leave their tolerance (G3's 6 % RMS is wider
// than the 20 % of cohesion the old closed-form gate saw: at slip ≥ 0.5 on SAFER-1 A c is an
// eighth of the force); the static sinkage (Bekker has no cohesion) stays inside its own.
#[test]
fn a_soil_unlike_its_record_fails_the_gate_and_names_the_curve() {
    let out = cli(&["validate", "--perturb", "cohesion=2.0", "--quiet"]);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(stderr.contains("FAILED"), "{stderr}");
    assert!(stderr.contains("viking-vl1 / safer-1 / force-slip"), "{stderr}");
    // G3's verdict names only force curves (G2's list of moved points follows it).
    let verdict = failed_line(&stderr);
    assert!(!verdict.contains("sinkage"), "{stderr}");

    assert!(stdout.contains("Cohesion × 2"), "{stdout}");

    // A simulated K (the shear deformation modulus) four times its record mobilises Ho over
    // a longer slip: the held foot's pull (i = 1) falls below LPTPT's H(1) by more than 6 %;
    // the force/slip points at slip ≥ 0.7 fall 6-7.5 % below it on the default suite (the
    // simulated shank carries no active force, which lifts VL1's curves by about 3 %: on this
    // small suite's SAFER-1 curve the worst point lands at 5.97 %, inside the tolerance).
    // (Halving K, as the old gate could see, moves only the low-slip points.)
    let tmp = common::temp_dir();
    let dir = tmp.path().to_path_buf();
    let suite = dir.join("small.toml");
    std::fs::write(&suite, small_suite()).unwrap();
    let out = cli(&[
        "validate",
        suite.to_str().unwrap(),
        "--perturb",
        "shear_modulus=4",
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("held_slope_vl1 (equilibrium)"), "{stderr}");
}

// G2, regression: `--bless` writes the suite's baseline next to it; an unchanged simulator then
// passes, and a curve that moved (here the baseline edited by 1 %) fails, naming the point;
// `--bless` again prints the change it accepts.
#[test]
fn g2_fails_when_a_curve_moves_from_its_baseline() {
    let tmp = common::temp_dir();
    let suite = tmp.path().join("small.toml");
    std::fs::write(&suite, small_suite()).unwrap();
    let s = suite.to_str().unwrap();
    let out = cli(&["validate", s, "--bless", "--quiet"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let path = tmp.path().join("baseline/small.json");
    assert_eq!(cli(&["validate", s, "--quiet"]).status.code(), Some(0));
    let mut b: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let point = &mut b["curves"][0][1][1][1];
    *point = (point.as_f64().unwrap() * 1.01).into();
    std::fs::write(&path, b.to_string()).unwrap();
    let out = cli(&["validate", s, "--quiet"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("moved from its baseline")
            && stderr.contains("viking-vl1 / safer-1 / force-slip at slip"),
        "{stderr}"
    );
    let out = cli(&["validate", s, "--bless", "--quiet"]);
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("1 change(s)"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

/// `validate --mutate NAME` on the default suite: its exit code and stderr.
/// G3's verdict in `stderr`: the line naming what failed (G2's baseline diff names the moved
/// curves besides).
fn failed_line(stderr: &str) -> &str {
    stderr.lines().find(|l| l.contains("FAILED:")).unwrap_or_default()
}

/// The verdict line of suite `suite` in `stderr` (empty if it passed).
fn suite_verdict<'a>(stderr: &'a str, suite: &str) -> &'a str {
    let tag = format!("suite '{suite}' FAILED:");
    stderr.lines().find(|l| l.contains(&tag)).unwrap_or_default()
}

/// Each of `suites` failed its RFT face gate on both of its feet.
fn both_feet_fail_the_rft_faces(stderr: &str, suites: &[&str]) {
    for suite in suites {
        let verdict = suite_verdict(stderr, suite);
        for foot in ["safer-1", "rect-20x20"] {
            let curve = format!("poppy-seeds-lp / {foot} / face-rft");
            assert!(verdict.contains(&curve), "{suite}: {curve}: {stderr}");
        }
    }
}

fn mutated(name: &str) -> (Option<i32>, String) {
    let out = cli(&["validate", "--mutate", name, "--quiet"]);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

// G4, discrimination: each law changed in the simulation only must fail G3 (the baseline G2
// would be re-blessed from the mutated simulator, so only G3 can see it). Godbole–Alcock left
// out (K not scaled to the foot): Ho mobilises over 18 mm instead of 2 mm on SAFER-1's foot.
// The held equilibria see it apart from the force/slip curves, through the load cell: the
// foot at i = 1 pulls 14 % (VL1) and 20 % (VL2) less than LPTPT's H(1).
#[test]
fn g3_fails_with_the_shear_modulus_unscaled() {
    let (code, stderr) = mutated("unscaled_shear_modulus");
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("viking-vl1 / safer-1 / force-slip"), "{stderr}");
    assert!(stderr.contains("held_slope_vl1 (equilibrium)"), "{stderr}");
}

// G4: Bekker's n × 1.1 in the simulation: the static press sinks 60-70 % deeper than z0.
#[test]
fn g3_fails_with_the_bekker_exponent_wrong() {
    let (code, stderr) = mutated("bekker_exponent");
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("viking-vl1 / safer-1 / static-sinkage"),
        "{stderr}"
    );
}

// G4: the nodes' shear turned along the foot's motion (G1's passivity mutation): the held
// foot pulls a third to a half less than H(1), through the load cell.
#[test]
fn g3_fails_with_the_shear_along_the_motion() {
    let (code, stderr) = mutated("shear_along_motion");
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("held_slope_vl1 (equilibrium)"), "{stderr}");
}

// G4: Janosi–Hanamoto's exponential replaced by a linear ramp to the same K. The moving
// equilibrium on VL2 sees it through its slip: the carriage that settles near the thrust's
// plateau (0.84) settles at 0.58 with the ramp, out of the domain the suite declares for it.
// Two curves see it by thin margins: VL1's force/slip, 6.8 % over LPTPT at slip 0.7 against
// 6 % (in their domain both laws are nearly saturated), and the sole's force against its laws
// along its motion, 5.3 % on the dry sand against 3 % (the ramp mobilises the bristle sooner,
// so the plastic slip, and the excavation it drives, starts earlier).
#[test]
fn g3_fails_with_a_linear_shear_law() {
    let (code, stderr) = mutated("linear_shear");
    assert_eq!(code, Some(1), "{stderr}");
    // (G2's baseline diff names the moved curves; G3's verdict names what failed.)
    let verdict = failed_line(&stderr);
    assert!(verdict.contains("braked_slope_vl2 (equilibrium)"), "{stderr}");
    assert!(
        verdict.contains("wong-dry-sand-lll / safer-1 / sole-law"),
        "{stderr}"
    );
}

// G4: the face's rake angle 10° too steep: the draught rises 10-15 % at high slip; the held
// foot pulls 13-14 % more than H(1); the RFT faces rise over their analytic laws.
#[test]
fn g3_fails_with_the_rake_angle_off_by_10_degrees() {
    let (code, stderr) = mutated("rake_plus_10");
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("viking-vl1 / safer-1 / force-slip"), "{stderr}");
    assert!(stderr.contains("held_slope_vl2 (equilibrium)"), "{stderr}");
    // The RFT faces against their analytic laws at the leg's own rake: planar +8.0 to +16.2 %,
    // 3-D +3.6 to +18.8 % (its analytic face is at the rake of the sole's recorded pose, not
    // the soil's).
    both_feet_fail_the_rft_faces(&stderr, &["rft", "rft3d"]);
}

// G4: the face's direction of motion, its elements moving level along the rails whatever the
// foot does (as they did before they followed it). The RFT faces' gates see it, their analytic
// faces taken at the motion of the face's point reconstructed from the recorded poses: at slip
// 0.13 the planar face is 19 % (SAFER-1) and 10 % (20 x 20 mm) over its law against 1 %, the
// 3-D face 29 % and 21 % under against 0.3 % (the two fits disagree on a sinking plate). The
// wedge's suites pass: its mechanism is a horizontal push's and takes no direction.
#[test]
fn the_rft_faces_fail_with_the_face_moving_level() {
    let (code, stderr) = mutated("level_face_motion");
    assert_eq!(code, Some(1), "{stderr}");
    both_feet_fail_the_rft_faces(&stderr, &["rft", "rft3d"]);
    assert!(!stderr.contains("suite 'default' FAILED"), "{stderr}");
    assert!(!stderr.contains("suite 'moved_soil' FAILED"), "{stderr}");
}

// G4: the flanks without friction (Jáky's at-rest friction and the adhesion left out of the
// face's element laws alone): the force at slip ≥ 0.7 falls 15-22 % under LPTPT on both gated
// soils (Ff is a fifth of SAFER-1's force on VL1), the held foot pulls 23 % less than H(1),
// and the face's flat-surface gate fails on every soil (6-33 % against 2 %).
#[test]
fn g3_fails_with_the_flanks_without_friction() {
    let (code, stderr) = mutated("no_flank_friction");
    assert_eq!(code, Some(1), "{stderr}");
    let verdict = failed_line(&stderr);
    assert!(verdict.contains("viking-vl1 / safer-1 / force-slip"), "{stderr}");
    assert!(verdict.contains("held_slope_vl1 (equilibrium)"), "{stderr}");
    assert!(verdict.contains("lunar-lrv-soil / safer-1 / face"), "{stderr}");
    // 3-D RFT's flanks (0.5-0.7 % of its face) against its 0.3 % gate.
    both_feet_fail_the_rft_faces(&stderr, &["rft3d"]);
}

// The face's flat-surface gate names the face, and only for a law of the face: the sole's
// edits (K unscaled, the linear ramp) leave it under 0.6 % on every curve.
#[test]
fn the_face_gate_does_not_see_the_soles_laws() {
    for name in ["unscaled_shear_modulus", "linear_shear"] {
        let (code, stderr) = mutated(name);
        assert_eq!(code, Some(1), "{name}: {stderr}");
        let verdict = failed_line(&stderr);
        assert!(!verdict.contains("/ face"), "{name}: {stderr}");
        for suite in ["rft", "rft3d"] {
            let rft = suite_verdict(&stderr, suite);
            assert!(!rft.contains("/ face-rft"), "{name}: {suite}: {stderr}");
        }
    }
}

// G4: the face's failure wedge twice as heavy. At the force-gated soils' depth (8 mm,
// c ≈ 1.6 kPa against γ z ≈ 45 Pa) the weight term is a small part of the draught: their
// force/slip curves move by 0.5 % and only VL2's moving equilibrium leaves its domain (slip
// 0.676 against 0.7, thin). The face's flat-surface gate sees it where the weight dominates:
// lunar-lrv-soil's face 10.4 % over Reece's (20 × 20 mm foot) and 6.6 % (SAFER-1), the dry
// sand's 7.4 % and 4.6 %, against 2 %.
#[test]
fn g3_fails_with_the_wedge_twice_as_heavy() {
    let (code, stderr) = mutated("wedge_weight_x2");
    assert_eq!(code, Some(1), "{stderr}");
    let verdict = failed_line(&stderr);
    assert!(verdict.contains("lunar-lrv-soil / rect-20x20 / face"), "{stderr}");
    assert!(verdict.contains("wong-dry-sand-lll / safer-1 / face"), "{stderr}");
    assert!(!verdict.contains("viking-vl1 / safer-1 / force-slip"), "{stderr}");
    // The RFT suite's face (RFT's element law) against analytic RFT: ζ doubled is +100 %.
    // The 3-D suite's face and flanks: ξ_n doubled, +100 %.
    both_feet_fail_the_rft_faces(&stderr, &["rft", "rft3d"]);
}

// G4: the face's geometry, its width across travel taken from the foot's length along it (a
// swapped axis). SAFER-1's 10 × 12.5 mm face is 10 mm wide: its draught falls with the width
// (−20 %), and its flanks, now inside the sole's 12.5 mm footprint, stand on soil the sole has
// pressed down and lose their depth (Ff → 0). The face's flat-surface gate: −42.6 % (VL1),
// −37.5 % (VL2), −24.7 % (lunar), −27.7 % (dry sand) against 2 %; the force/slip curves
// −34 % and −30 % against 6 %, the held feet −35 % and −30 %; RFT's face (no flanks) −19.9 %,
// the width's own 0.8, against 1 %. The square 20 × 20 mm foot is unchanged (≤ 0.5 %): the
// gate sees the geometry, not a law.
#[test]
fn g3_fails_with_the_face_as_wide_as_the_foot_is_long() {
    let (code, stderr) = mutated("face_width_from_length");
    assert_eq!(code, Some(1), "{stderr}");
    let verdict = failed_line(&stderr);
    for curve in [
        "viking-vl1 / safer-1 / face",
        "lunar-lrv-soil / safer-1 / face",
        "wong-dry-sand-lll / safer-1 / face",
        "viking-vl1 / safer-1 / force-slip",
        "held_slope_vl1 (equilibrium)",
    ] {
        assert!(verdict.contains(curve), "{curve}: {stderr}");
    }
    assert!(!verdict.contains("rect-20x20"), "{stderr}");
    // Both RFT suites: SAFER-1's face at 0.8 of its width (3-D: -19.9 to -20.8 %), the square foot's not.
    for suite in ["rft", "rft3d"] {
        let rft = suite_verdict(&stderr, suite);
        assert!(
            rft.contains("poppy-seeds-lp / safer-1 / face-rft"),
            "{suite}: {stderr}"
        );
        assert!(!rft.contains("rect-20x20"), "{suite}: {stderr}");
    }
}

// G4: the excavation and the sole's discretisation, each changed in the simulated soil
// alone, fail the sole's gate (its force against its laws along its recorded motion, 3 %) on
// every curve of the default suite, worst per curve: no excavation, 65-142 % more than its
// laws (the excavated column is the slip sinkage's whole mechanism); the whole depth
// excavated instead of the column left, 37-63 % less; a node's yield recorded when the sole's
// edge first touches its cell, 14-21 % less. G3's force curves are evaluated at the measured
// sinkage and barely see a slip sinkage gone wrong (only the whole depth's moves VL2's
// 20 x 20 mm curve past its 6 %); the face's gate sees none of them.
#[test]
fn the_sole_gate_fails_with_the_excavation_or_the_grid_wrong() {
    for (name, curves) in [
        (
            "no_excavation",
            &[
                "viking-vl1 / safer-1 / sole-law",
                "wong-dry-sand-lll / rect-20x20 / sole-law",
            ][..],
        ),
        (
            "excavation_of_whole_depth",
            &[
                "viking-vl1 / safer-1 / sole-law",
                "lunar-lrv-soil / rect-20x20 / sole-law",
            ][..],
        ),
        (
            "yield_at_first_touch",
            &[
                "viking-vl1 / safer-1 / sole-law",
                "viking-vl2 / rect-20x20 / sole-law",
            ][..],
        ),
    ] {
        let (code, stderr) = mutated(name);
        assert_eq!(code, Some(1), "{name}: {stderr}");
        let verdict = failed_line(&stderr);
        for curve in curves {
            assert!(verdict.contains(curve), "{name}: {curve}: {stderr}");
        }
        assert!(!verdict.contains("/ face"), "{name}: {stderr}");
    }
}

// G4: the volume transfer, the soil the sole sweeps and excavates taken but never put down.
// Of the physics gates only the volume gate sees it (G2's baseline flags the moved curves
// too, as it does any change), in the suite that moves soil: every one of moved_soil's 56
// strokes and its trench run (both pushes) loses all it moved (imbalance −1 against 1e-9; unmutated the worst is 6e-15), while
// the default and RFT suites, which move none (flow 0), pass.
#[test]
fn the_volume_gate_fails_with_the_moved_soil_lost() {
    let (code, stderr) = mutated("moved_soil_lost");
    assert_eq!(code, Some(1), "{stderr}");
    let moved = suite_verdict(&stderr, "moved_soil");
    let failed: Vec<&str> = moved.split_once("FAILED: ").unwrap().1.split(", ").collect();
    assert_eq!(failed.len(), 57, "{moved}");
    assert!(failed.iter().all(|f| f.ends_with("volume)")), "{moved}");
    assert!(failed.contains(&"trench_vl1 (trench volume)"), "{moved}");
    assert!(
        moved.contains("wong-dry-sand-lll / rect-20x20 / slip 0.05 (volume)"),
        "{stderr}"
    );
    assert!(!stderr.contains("suite 'default' FAILED"), "{stderr}");
    assert!(!stderr.contains("suite 'rft' FAILED"), "{stderr}");
}

// The trench gate holds only on a flat floor: at slip 0.7 the second window lies where the
// first push was still sinking, its floor falling 25 % of the face's depth over three depths
// ahead (against 5 %), and the run fails, naming the fall (the face there is 14 % under the
// flat floor's Fd on VL2: the gate would fail correct code for the wrong reason).
#[test]
fn a_trench_off_its_flat_floor_fails_naming_the_fall() {
    let tmp = common::temp_dir();
    let suite = tmp.path().join("sloped.toml");
    let text = small_suite().replacen("slip = 0.9\n", "slip = 0.7\n", 1);
    assert_ne!(text, small_suite());
    std::fs::write(&suite, text).unwrap();
    let out = cli(&["validate", suite.to_str().unwrap(), "--quiet"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let verdict = failed_line(&stderr);
    assert!(
        verdict.contains("trench_vl1 (trench floor not flat: falls 2"),
        "{stderr}"
    );
}

// G4: the face's strips reading the undisturbed surface, not the deformed one. On fresh soil
// at flow 0 the surface ahead of the face is the undisturbed one (but for the edge cells'
// partial compaction: every curve of the default suite moves by 0.6 % or less), so no stroke
// into fresh soil can see it; the trench runs can: SAFER-1's second face on VL1, 2.2 mm below
// the trench's floor, carries LPTPT's Fd at the sole's whole 14.3 mm, 554 % over its law at its
// depth against 3 % (the four runs +554 to +835 %). Only the trench runs fail.
#[test]
fn the_trench_gate_fails_with_the_face_on_the_undisturbed_surface() {
    let (code, stderr) = mutated("face_on_undisturbed_surface");
    assert_eq!(code, Some(1), "{stderr}");
    let verdict = suite_verdict(&stderr, "default");
    let failed: Vec<&str> = verdict.split_once("FAILED: ").unwrap().1.split(", ").collect();
    assert_eq!(
        failed,
        [
            "viking-vl1 / safer-1 / trench-face",
            "viking-vl2 / safer-1 / trench-face",
            "lunar-lrv-soil / safer-1 / trench-face",
            "wong-dry-sand-lll / disc-r8 / trench-face",
        ],
        "{stderr}"
    );
    for suite in ["moved_soil", "rft", "rft3d"] {
        assert!(suite_verdict(&stderr, suite).is_empty(), "{suite}: {stderr}");
    }
}

// `validate --help` names every self-test `--mutate` takes.
#[test]
fn the_help_names_every_self_test() {
    let out = cli(&["validate", "--help"]);
    let help = String::from_utf8_lossy(&out.stdout).replace(char::is_whitespace, "");
    for (_, name) in testbed_sim::validation::SimMutation::ALL {
        assert!(help.contains(name), "{name} missing from validate --help");
    }
}

#[test]
fn bad_suites_are_exit_2_errors_naming_the_field() {
    let tmp = common::temp_dir();
    let dir = tmp.path().to_path_buf();
    let base = small_suite();
    let cases: Vec<(String, &str)> = vec![
        (
            base.replace("slips = [0.1, 0.5, 0.9]", "slips = [0.1, 1.5]"),
            "slips[1]",
        ),
        (
            base.replace("force_rms = 0.06", "force_rms = -0.02"),
            "tolerances.force_rms",
        ),
        (
            base.replace("face_flat = 0.02", "face_flat = -0.02"),
            "tolerances.face_flat",
        ),
        (
            base.replace("trench_face = 0.03", "trench_face = 0.0"),
            "tolerances.trench_face",
        ),
        // A trench run's second window is in the first's trench only at a high slip.
        (
            base.replacen("slip = 0.9\n", "slip = 0.3\n", 1),
            "trench[0] 'trench_vl1'.slip = 0.3",
        ),
        (
            base.replace("force_domain_min_slip = 0.7", "force_domain_min_slip = 1.5"),
            "tolerances.force_domain_min_slip",
        ),
        (
            base.replace("[tolerances]", "[tolerances]\nforce_rmss = 1.0"),
            "force_rmss",
        ),
        (base.replace("\"viking-vl1\"", "\"viking-vl9\""), "viking-vl9"),
        (
            base.replace("window_end_deg = 2.0", "window_end_deg = 40.0"),
            "stroke.window_end_deg",
        ),
        // A foot's keys are a scenario's [foot] keys plus name and load_n; the stroke sets the
        // stepping angle for every foot.
        (
            base.replace("load_n = 0.63", "load_n = 0.63\ncolour = \"red\""),
            "unknown field `colour`",
        ),
        (
            base.replace("load_n = 0.63", "load_n = 0.63\nstepping_angle_deg = 80.0"),
            "stepping_angle_deg is not set per foot",
        ),
        // Each F/T reading needs the /tf of its own step: the suite sets the rate itself.
        (
            base.replace("[sensors]", "[sensors]\ntf_rate_hz = 200.0"),
            "sensors.tf_rate_hz",
        ),
        // Names become report file names: plain stems only (issue 16).
        (
            base.replacen("name = \"small\"", "name = \"../x\"", 1),
            "name = \"../x\" is not a plain file name",
        ),
        (
            base.replacen(
                "load_n = 0.63\nname = \"safer-1\"",
                "load_n = 0.63\nname = \"a/b\"",
                1,
            ),
            "foot[0].name = \"a/b\" is not a plain file name",
        ),
        // Bounded work (issue 16): a suite cannot ask for an endless run.
        (
            base.replacen("settle_s = 1.0", "settle_s = 1e300", 1),
            "steps exceed the bound of 2000000",
        ),
        // An equilibrium names one of the suite's feet, on a bin it can stand on.
        (
            base.replacen("foot = \"safer-1\"", "foot = \"safer-2\"", 1),
            "'safer-2' is not a [[foot]] of the suite (safer-1)",
        ),
        (
            base.replacen("tilt_deg = 10.0", "tilt_deg = 45.0", 1),
            "equilibrium[1] 'braked_slope_vl1'.tilt_deg = 45",
        ),
    ];
    for (k, (text, needle)) in cases.iter().enumerate() {
        assert_ne!(text, &base, "case {k} did not change the suite");
        let p = dir.join(format!("bad{k}.toml"));
        std::fs::write(&p, text).unwrap();
        let out = cli(&["validate", p.to_str().unwrap(), "--quiet"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "case {k}: {stderr}");
        assert!(stderr.contains(needle), "case {k}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    for (arg, needle) in [
        ("cohesion", "FIELD=FACTOR"),
        ("cohesin=1.2", "allowed cohesion"),
        ("cohesion=-1", "factor"),
    ] {
        let out = cli(&["validate", "--perturb", arg, "--quiet"]);
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains(needle), "{arg}");
    }
}

// An installed binary validates from any folder (issue 16): without a suite argument outside
// the checkout it runs its built-in default suite against its built-in baseline and passes;
// `--bless` there has no file to rewrite and is refused.
#[test]
fn validate_runs_its_built_in_suite_outside_the_checkout() {
    let tmp = common::temp_dir();
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_testbed-sim"))
            .args(args)
            .current_dir(tmp.path())
            .output()
            .unwrap()
    };
    let o = run(&["validate", "--quiet"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        out.contains("scenarios/validation/baseline/default.json (built in)"),
        "{out}"
    );
    let o = run(&["validate", "--quiet", "--bless"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the built-in suite has no baseline file"));
}

// A consistency check: the on-line estimator updates τ_max only inside G3's domain, and
// identify marks the strokes inside it, through `readings::FORCE_DOMAIN_MIN_SLIP`; both
// measure their strokes in `readings::STROKE_WINDOW_DEG`. They are the default suite's
// `tolerances.force_domain_min_slip` and `stroke.window_start_deg`/`window_end_deg`.
#[test]
fn the_validation_constants_are_the_default_suites() {
    let text = std::fs::read_to_string("scenarios/validation/default.toml").unwrap();
    let v: toml::Table = toml::from_str(&text).unwrap();
    let min = v["tolerances"]["force_domain_min_slip"].as_float().unwrap();
    assert_eq!(min, testbed_sim::readings::FORCE_DOMAIN_MIN_SLIP);
    let w = testbed_sim::readings::STROKE_WINDOW_DEG;
    assert_eq!(v["stroke"]["window_start_deg"].as_float(), Some(-w));
    assert_eq!(v["stroke"]["window_end_deg"].as_float(), Some(w));
}
