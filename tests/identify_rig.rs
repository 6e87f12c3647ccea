//! `identify --recording`: soil parameters from testbed recordings of the emergent soil.
//!
//! The truth is a soil that is in no database (viking-vl1 with its Bekker moduli, n and
//! cohesion changed), recorded by `testbed-sim run --soils`; identification gets viking-vl1 as
//! the analogue, so every value it identifies must come from the recordings. References: the
//! bias correction is indirect inference (Gouriéroux, Monfort & Renault 1993, J. Applied
//! Econometrics 8); "drawbar pull alone leaves cohesion unidentified" is Hutangkabodee et al.,
//! ICRA 2006.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_testbed-sim"))
}

use common::truth::{COHESION, KC, KPHI, N, PHI_DEG};

/// SAFER-1's foot: 10 mm × 12.5 mm, b = 10 mm.
const B: f64 = 0.010;

fn soils(dir: &Path) -> PathBuf {
    let path = dir.join("soils.toml");
    std::fs::write(&path, common::truth::soils_toml("rig-truth")).unwrap();
    path
}

/// A driven stroke at `slip` (None: braked) of the truth soil, recorded with `seed`.
fn record(dir: &Path, db: &Path, slip: Option<f64>, seed: u64) -> PathBuf {
    let carriage = match slip {
        Some(i) => format!("mode = \"driven\"\nslip = {i:?}"),
        None => "mode = \"braked\"\nbrake_force_n = 0.3".into(),
    };
    let name = format!(
        "rig_{}_{seed}",
        slip.map_or("braked".into(), |i| format!("{:02}", (i * 10.0) as u32))
    );
    let scenario = format!(
        r#"name = "{name}"
duration_s = 2.5
seed = {seed}
[soil]
id = "rig-truth"
[foot]
vehicle = "safer-1"
[carriage]
{carriage}
release_s = 1.5
[leg]
spring_n_m = 500.0
damping_n_s_m = 2.0
load_n = 0.63
[hip]
start_deg = -6.0
end_deg = 6.0
rate_deg_s = 11.46
hold_s = 1.5
[sensors]
ft_force_noise_n = 0.002
ft_torque_noise_n_m = 0.00005
pot_noise_mm = 0.005
mocap_noise_mm = 0.05
"#
    );
    let toml = dir.join(format!("{name}.toml"));
    std::fs::write(&toml, scenario).unwrap();
    let out = dir.join(format!("{name}.mcap"));
    let o = bin()
        .args(["run", "--soils"])
        .arg(db)
        .arg(&toml)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn identify(db: &Path, recordings: &[PathBuf]) -> Value {
    let o = bin()
        .args([
            "identify",
            "--format",
            "json",
            "--analogue",
            "viking-vl1",
            "--soils",
        ])
        .arg(db)
        .arg("--recording")
        .args(recordings)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn param<'a>(v: &'a Value, fit: &str, name: &str) -> &'a Value {
    v[fit]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == name)
        .unwrap_or_else(|| panic!("{fit}.{name} in {v}"))
}

/// (value, stderr) of an identified parameter.
fn identified(v: &Value, fit: &str, name: &str) -> (f64, f64) {
    let p = param(v, fit, name);
    assert_eq!(p["identifiable"], true, "{p}");
    (p["value"].as_f64().unwrap(), p["stderr"].as_f64().unwrap())
}

fn covers((value, sd): (f64, f64), truth: f64) -> bool {
    (value - truth).abs() <= 1.959_964 * sd
}

/// The uncorrected (closed-form) fit's value and standard error, from the reported bias.
fn uncorrected(v: &Value, name: &str) -> (f64, f64) {
    let b = v["rig"]["bias"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["name"] == name)
        .unwrap();
    let value = param(v, "plate", name)["value"].as_f64().unwrap();
    let (bias, sigmas) = (b["bias"].as_f64().unwrap(), b["in_stderr"].as_f64().unwrap());
    (value + bias, (bias / sigmas).abs())
}

// Five driven strokes at slips 0.1–0.9: the settle (one foot) gives k_eq = k_c/b + k_φ and n,
// the strokes τ_max at the strokes' mean normal stress; the corrected 95 % intervals contain
// the truth. Without the correction they do not (the closed form is misspecified for the
// testbed's settle: loaded in 1.5 s through a damped soil, the sole leaning 6°), so the test
// fails if the correction is left out. K is reported not identified:
// the closed-form fit does not follow it. One normal stress: c and φ are not separated.
#[test]
fn recordings_give_back_the_soil_that_made_them() {
    let dir = tempfile::tempdir().unwrap();
    let db = soils(dir.path());
    let recs: Vec<PathBuf> = [0.1, 0.3, 0.5, 0.7, 0.9]
        .iter()
        .map(|&i| record(dir.path(), &db, Some(i), 1))
        .collect();
    let v = identify(&db, &recs);
    let k_eq = KC / B + KPHI;
    let sigma_ref = v["shear"]["sigma_ref_pa"].as_f64().unwrap();
    let tau = COHESION + sigma_ref * PHI_DEG.to_radians().tan();
    for (fit, name, truth) in [
        ("plate", "k_eq", k_eq),
        ("plate", "n", N),
        ("shear", "tau_max_pa", tau),
    ] {
        let e = identified(&v, fit, name);
        assert!(covers(e, truth), "{name}: {e:?} against the truth {truth}");
    }
    // The settle's closed form is far off; the strokes' (in G3's domain at 0.7 and 0.9) is
    // within about a standard error, and no claim is made about it.
    for (name, truth) in [("k_eq", k_eq), ("n", N)] {
        let raw = uncorrected(&v, name);
        assert!(
            !covers(raw, truth),
            "{name}: the uncorrected fit {raw:?} already covers {truth}"
        );
    }
    let k = param(&v, "shear", "shear_modulus_k_m");
    assert_eq!(k["identifiable"], false);
    assert!(
        k["reason"].as_str().unwrap().contains("held at the analogue's"),
        "{k}"
    );
    // K is held, not solved for: the binding's sensitivities are the three fitted values'.
    let solved: Vec<&str> = v["rig"]["sensitivity"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[0].as_str().unwrap())
        .collect();
    assert_eq!(solved, ["k_eq", "n", "tau_max_pa"]);
    for name in ["cohesion_pa", "friction_angle_deg"] {
        let p = param(&v, "shear", name);
        assert_eq!(p["identifiable"], false, "{p}");
        assert!(p["reason"].as_str().unwrap().contains("c from phi"), "{p}");
    }
    // The five recordings share their settle: it is counted once.
    assert_eq!(v["rig"]["duplicate_settles"], 4);
    assert_eq!(param(&v, "plate", "kc")["identifiable"], false);
}

// One recording per noise seed (a braked stroke, F/T noise 2 mN, motion capture 0.05 mm):
// its settle alone identifies k_eq and n. Over twelve seeds the estimates differ (the noise
// is real), the 95 % intervals hold the truth in at least ten (binomial at 95 %:
// P(fewer than 10 of 12) = 2 %; a seed refused counts as not holding it) and the mean squared
// z-score is in [0.3, 2]; the single stroke identifies nothing, with the reason. At most one
// seed may be refused, and only because the bias correction stalled: the binding function
// has steps where the robust fit's weights switch (seed 5 stalls at 0.289 standard errors,
// over the 0.25 the correction accepts, since the sole shears in its own plane).
#[test]
fn one_recording_identifies_its_settle_with_honest_intervals() {
    let dir = tempfile::tempdir().unwrap();
    let db = soils(dir.path());
    let k_eq = KC / B + KPHI;
    let (mut covered, mut values, mut z2, mut refused) = ([0; 2], Vec::new(), [0.0; 2], 0);
    for seed in 1..=12 {
        let rec = record(dir.path(), &db, None, seed);
        let v = identify(&db, &[rec]);
        if param(&v, "plate", "k_eq")["identifiable"] == false {
            let reason = param(&v, "plate", "k_eq")["reason"].to_string();
            assert!(reason.contains("stalled at a misfit"), "seed {seed}: {reason}");
            refused += 1;
            continue;
        }
        let (k, n) = (identified(&v, "plate", "k_eq"), identified(&v, "plate", "n"));
        covered[0] += covers(k, k_eq) as usize;
        covered[1] += covers(n, N) as usize;
        z2[0] += ((k.0 - k_eq) / k.1).powi(2);
        z2[1] += ((n.0 - N) / n.1).powi(2);
        values.push(n.0);
        assert!(v["shear"].is_null());
        let notes = v["rig"]["notes"].to_string();
        assert!(notes.contains("Hutangkabodee"), "{notes}");
    }
    assert!(refused <= 1, "{refused} seeds refused");
    let z2 = z2.map(|s| s / (12 - refused) as f64);
    values.dedup();
    assert_eq!(
        values.len(),
        12 - refused,
        "the seeds gave equal estimates: {values:?}"
    );
    assert!(covered.iter().all(|&c| c >= 10), "covered {covered:?} of 12");
    // Not only not too narrow: not too wide either (intervals ten times too wide would cover
    // every time). The settle's model error is common to the seeds, so the binomial odds
    // above are a guide, not a bound.
    assert!(z2.iter().all(|&m| (0.3..=2.0).contains(&m)), "mean z² {z2:?}");
}

// Bad input: a truncated recording, a recording without --analogue, recordings with plate
// tests, a file that is not a recording, charts of a recording, one recording given twice:
// each a clear error, exit 2.
#[test]
fn bad_recording_input_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let db = soils(dir.path());
    let rec = record(dir.path(), &db, None, 1);
    let bytes = std::fs::read(&rec).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let text = dir.path().join("not.mcap");
    std::fs::write(&text, "trial,x\n").unwrap();
    let s = |p: &Path| p.display().to_string();
    let soils = s(&db);
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--analogue".into(),
                "viking-vl1".into(),
                "--recording".into(),
                s(&cut),
            ],
            "truncated",
        ),
        (vec!["--recording".into(), s(&rec)], "needs --analogue"),
        (
            vec![
                "--analogue".into(),
                "viking-vl1".into(),
                "--recording".into(),
                s(&rec),
                "--plate".into(),
                s(&text),
            ],
            "cannot be combined",
        ),
        (
            vec![
                "--analogue".into(),
                "viking-vl1".into(),
                "--recording".into(),
                s(&text),
            ],
            "not.mcap",
        ),
        (
            vec![
                "--analogue".into(),
                "viking-vl1".into(),
                "--recording".into(),
                s(&rec),
                "--plot".into(),
                s(dir.path()),
            ],
            "charts",
        ),
        (
            vec![
                "--analogue".into(),
                "viking-vl1".into(),
                "--recording".into(),
                s(&rec),
                s(&rec),
            ],
            "the same recording",
        ),
    ];
    for (args, want) in cases {
        let o = bin()
            .args(["identify", "--soils", &soils])
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}
