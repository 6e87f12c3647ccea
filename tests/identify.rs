//! Soil identification (issue 15): coverage of the stated intervals on synthetic campaigns
//! from known parameters, recovery from messy data, the degenerate cases' verdicts, the record
//! read back by the database and `predict`, and bad input.
//!
//! References: Bekker's pressure–sinkage law (paper eq. 8), Mohr–Coulomb with Janosi–Hanamoto
//! mobilisation (paper eqs. 2–3); identifiability of k_c/k_φ and c/φ: soil-contact.md
//! (Identification).

use testbed_sim::data::SoilDb;
use testbed_sim::identify::Identified;
use testbed_sim::identify::fit;
use testbed_sim::identify::plate::{self, Options};
use testbed_sim::identify::record::{RecordMeta, soil_record};
use testbed_sim::identify::synthetic::{PlateCampaign, ShearCampaign, plate_csv, shear_csv};
use testbed_sim::identify::table::Table;
use testbed_sim::identify::{Estimate, shear};

mod common;
use common::cli;

/// A lunar-analogue plate campaign (LRV soil values, Lunar Sourcebook Table 9.14 as in
/// assets/soils.toml): discs of 50, 100 and 150 mm, two trials each, 30 mm deep, 1 % noise.
fn plates() -> PlateCampaign {
    PlateCampaign {
        kc: 1400.0,
        kphi: 820_000.0,
        n: 1.0,
        diameters_m: vec![0.05, 0.10, 0.15],
        trials_per_plate: 2,
        z_max_m: 0.03,
        points: 20,
        noise_n: 2.0,
        messy: false,
        z_min_m: 0.0,
        relative_noise: 0.0,
        gain_error: 0.0,
        unload_rows: 0,
        sinkage_noise_m: 0.0,
    }
}

/// A shear campaign at 2, 5 and 10 kPa on a c = 800 Pa, φ = 30°, K = 18 mm soil.
fn shears() -> ShearCampaign {
    ShearCampaign {
        c_pa: 800.0,
        phi_deg: 30.0,
        k_m: 0.018,
        normal_stresses_pa: vec![2000.0, 5000.0, 10000.0],
        trials_per_stress: 2,
        j_max_m: 0.08,
        points: 30,
        noise_pa: 40.0,
        messy: false,
    }
}

fn plate_fit(c: &PlateCampaign, seed: u64) -> plate::PlateResult {
    let t = Table::parse("synthetic.csv", plate_csv(c, seed).as_bytes()).unwrap();
    plate::identify(&plate::read(&t).unwrap(), &Options::default()).unwrap()
}

fn shear_fit(c: &ShearCampaign, seed: u64) -> shear::ShearResult {
    let t = Table::parse("synthetic.csv", shear_csv(c, seed).as_bytes()).unwrap();
    shear::identify(&shear::read(&t).unwrap(), 0.01, &Options::default()).unwrap()
}

/// An identification from plate tests alone, read from `file`.
fn plate_only(file: &str, r: plate::PlateResult) -> Identified {
    Identified {
        files: vec![file.into()],
        plate: Some(r),
        shear: None,
        rig: None,
    }
}

fn get<'a>(p: &'a [Estimate], name: &str) -> &'a Estimate {
    p.iter().find(|e| e.name == name).unwrap()
}

/// Whether `e`'s stated interval holds `truth` (a profile interval's open side holds
/// everything beyond it).
fn covers(e: &Estimate, truth: f64) -> bool {
    let [lo, hi] = e.profile_interval.or(e.interval()).unwrap();
    lo <= truth && truth <= hi
}

/// The stated 95 % intervals contain the truth in 92–98 % of 500 seeded campaigns (issue 28's
/// bar; asserted 92.4–98 %, so that the plain sandwich's 92.0 % fails), with the default
/// additive model and with `auto` (measured 94.2–95.2 % and 93.8–95.0 %; the plain sandwich
/// with n/(n − p) had k_eq at 92.0 %, n 92.4 %, auto 91.0 %), the mean standardized error
/// within ±0.1. Catches a covariance that ignores the data's
/// scatter, a missing square root, or intervals of ±1 σ (68 %).
#[test]
fn plate_intervals_cover_the_truth_about_95_percent_of_the_time() {
    for noise in [fit::Noise::Additive, fit::Noise::Auto] {
        let opt = Options {
            noise,
            ..Options::default()
        };
        let c = coverage(&plates(), &opt, 500);
        eprintln!("{noise:?}: 500 seeds (hits, mean z) of kc, kphi, n, k_eq: {c:?}");
        for (k, (hits, z)) in c.into_iter().enumerate() {
            assert!((462..=490).contains(&hits), "{noise:?} {k}: {hits} of 500");
            assert!(z.abs() < 0.1, "{noise:?} {k}: mean standardized error {z}");
        }
    }
    let r = plate_fit(&plates(), 0);
    for name in ["kc", "kphi", "n", "k_eq"] {
        let e = get(&r.parameters, name);
        assert!(e.identifiable, "{name}: {}", e.reason);
    }
}

#[test]
fn shear_intervals_cover_the_truth_about_95_percent_of_the_time() {
    let c = shears();
    let mut hits = [0usize; 4];
    for seed in 0..200 {
        let r = shear_fit(&c, seed);
        let tmax = c.c_pa + r.sigma_ref_pa * c.phi_deg.to_radians().tan();
        let truths = [
            ("cohesion_pa", c.c_pa),
            ("friction_angle_deg", c.phi_deg),
            ("shear_modulus_k_m", c.k_m),
            ("tau_max_pa", tmax),
        ];
        for (k, (name, truth)) in truths.iter().enumerate() {
            let e = get(&r.parameters, name);
            assert!(e.identifiable, "seed {seed}: {name}: {}", e.reason);
            hits[k] += covers(e, *truth) as usize;
        }
    }
    eprintln!("shear coverage of c, phi, K, tau_max over 200 seeds: {hits:?}");
    for h in hits {
        assert!(
            (182..=196).contains(&h),
            "coverage {h}/200 outside 91-98 %: {hits:?}"
        );
    }
}

/// Messy data (tares and transducer zeros per trial, holds, an unload–reload cycle on the
/// rebound line, 2 % one-sided outliers at +20 σ), 200 seeds: the robust fit of the loading
/// branch still holds the truth in ≥ 90 % of its 95 % intervals (measured 1140/1200 = 95.0 %;
/// 1122 before the HC3 covariance).
/// A least-squares fit (biased by the outliers) or one that kept the rebound rows would not.
#[test]
fn messy_campaigns_are_recovered_within_their_intervals() {
    let c = PlateCampaign {
        messy: true,
        ..plates()
    };
    let s = ShearCampaign {
        messy: true,
        ..shears()
    };
    let (mut ok, mut total, mut outliers) = (0, 0, 0);
    for seed in 0..200 {
        let r = plate_fit(&c, seed);
        for (name, truth) in [("kc", c.kc), ("kphi", c.kphi), ("n", c.n)] {
            ok += covers(get(&r.parameters, name), truth) as usize;
            total += 1;
        }
        outliers += r.residuals.beyond_4_scales;
        assert!(
            r.trials.iter().all(|t| t.other_points > 0),
            "holds and unloading are set aside"
        );
        let r = shear_fit(&s, seed);
        for (name, truth) in [
            ("cohesion_pa", s.c_pa),
            ("friction_angle_deg", s.phi_deg),
            ("shear_modulus_k_m", s.k_m),
        ] {
            ok += covers(get(&r.parameters, name), truth) as usize;
            total += 1;
        }
    }
    eprintln!("messy coverage: {ok}/{total}");
    assert!(
        ok as f64 >= 0.90 * total as f64,
        "{ok}/{total} intervals contain the truth"
    );
    assert!(outliers >= 20, "the outliers are seen: {outliers}");
}

/// One plate size: k_c and k_φ are not identifiable and the verdict says why; k_eq and n are.
#[test]
fn one_plate_size_pins_only_the_combination() {
    let c = PlateCampaign {
        diameters_m: vec![0.10],
        trials_per_plate: 4,
        ..plates()
    };
    let r = plate_fit(&c, 1);
    for name in ["kc", "kphi"] {
        let e = get(&r.parameters, name);
        assert!(
            !e.identifiable && e.reason.contains("one plate size"),
            "{name}: {e:?}"
        );
    }
    let k_eq = get(&r.parameters, "k_eq");
    assert!(k_eq.identifiable, "{k_eq:?}");
    assert!(covers(k_eq, c.kc / 0.05 + c.kphi), "{k_eq:?}");
    assert!(get(&r.parameters, "n").identifiable);
}

/// Plates of 40 and 45 mm: the split is reported as not identifiable, with the correlation.
#[test]
fn close_plate_sizes_cannot_separate_kc_from_kphi() {
    let c = PlateCampaign {
        diameters_m: vec![0.040, 0.045],
        trials_per_plate: 3,
        ..plates()
    };
    let r = plate_fit(&c, 2);
    let corr = r.correlation.as_ref().unwrap().get("kc", "kphi").unwrap();
    assert!(corr < -0.8, "kc and kphi strongly correlated: {corr}");
    for name in ["kc", "kphi"] {
        let e = get(&r.parameters, name);
        assert!(!e.identifiable && e.reason.contains("too close"), "{name}: {e:?}");
    }
    assert!(get(&r.parameters, "k_eq").identifiable);
}

/// One normal stress: c and φ are not identifiable; τ_max and K are.
#[test]
fn one_normal_stress_cannot_separate_c_from_phi() {
    let c = ShearCampaign {
        normal_stresses_pa: vec![5000.0],
        trials_per_stress: 4,
        ..shears()
    };
    let r = shear_fit(&c, 3);
    for name in ["cohesion_pa", "friction_angle_deg"] {
        let e = get(&r.parameters, name);
        assert!(
            !e.identifiable && e.reason.contains("one normal stress"),
            "{name}: {e:?}"
        );
    }
    let tmax = get(&r.parameters, "tau_max_pa");
    assert!(
        tmax.identifiable && covers(tmax, 800.0 + 5000.0 * 30f64.to_radians().tan()),
        "{tmax:?}"
    );
    assert!(get(&r.parameters, "shear_modulus_k_m").identifiable);
}

/// Data that need a negative k_c: reported as such, and no record is written.
#[test]
fn a_fit_needing_a_negative_modulus_is_not_written_as_a_soil() {
    let c = PlateCampaign {
        kc: -8000.0,
        ..plates()
    };
    let r = plate_fit(&c, 4);
    let kc = get(&r.parameters, "kc");
    assert!(!kc.identifiable && kc.reason.contains("not a soil"), "{kc:?}");
    let ident = plate_only("neg.csv", r);
    let db = SoilDb::builtin();
    let err = soil_record(&ident, &meta(Some(db.get("lunar-lrv-soil").unwrap()))).unwrap_err();
    assert!(err.to_string().contains("not a soil"), "{err}");
}

fn meta(analogue: Option<&testbed_sim::data::SoilRecord>) -> RecordMeta<'_> {
    RecordMeta {
        id: "my-soil".into(),
        name: "test soil".into(),
        body: "earth".into(),
        kind: "terrestrial".into(),
        class: None,
        confidence: "unverified".into(),
        density: Some(1500.0),
        analogue,
        accept_lack_of_fit: false,
    }
}

/// The record parses as a database, carries the identified values with their intervals as
/// ranges, and names every value it took from the analogue.
#[test]
fn the_record_reads_back_as_a_soil_with_its_ranges_and_analogues() {
    let db = SoilDb::builtin();
    let (p, s) = (plate_fit(&plates(), 5), shear_fit(&shears(), 5));
    let ident = Identified {
        files: vec!["p.csv".into(), "s.csv".into()],
        plate: Some(p),
        shear: Some(s),
        rig: None,
    };
    let text = soil_record(&ident, &meta(None)).unwrap();
    let rec = SoilDb::parse("out.toml", &text).unwrap().records.remove(0);
    assert!(
        (rec.soil.k_phi / 820_000.0 - 1.0).abs() < 0.05,
        "{}",
        rec.soil.k_phi
    );
    assert!((rec.soil.friction_angle.to_degrees() - 30.0).abs() < 2.0);
    assert!(rec.range.contains_key("kc") && rec.range.contains_key("cohesion_pa"));
    // Everything identified: the analogue table holds only the database's own defaults.
    assert!(
        rec.analogue
            .keys()
            .all(|k| k == "adhesion_pa" || k == "soil_tool_friction_deg"),
        "{:?}",
        rec.analogue
    );
    // One plate size: kc from the analogue, kphi keeps the measured k_eq.
    let one = plate_fit(
        &PlateCampaign {
            diameters_m: vec![0.10],
            ..plates()
        },
        6,
    );
    let k_eq = get(&one.parameters, "k_eq").value.unwrap();
    let ident = plate_only("p.csv", one);
    let lrv = db.get("lunar-lrv-soil").unwrap();
    let rec = SoilDb::parse("o.toml", &soil_record(&ident, &meta(Some(lrv))).unwrap())
        .unwrap()
        .records
        .remove(0);
    // One plate size: k_eq kept, split at b = 50 mm in the analogue's proportion.
    let b = 0.05;
    assert!(
        (rec.soil.k_c / b + rec.soil.k_phi - k_eq).abs() < 1e-6 * k_eq,
        "k_eq kept"
    );
    let share = |kc: f64, kphi: f64| (kc / b) / (kc / b + kphi);
    assert!((share(rec.soil.k_c, rec.soil.k_phi) - share(lrv.soil.k_c, lrv.soil.k_phi)).abs() < 1e-9);
    assert!(rec.analogue["kphi"].contains("k_eq") && rec.analogue.contains_key("cohesion_pa"));
    // Without an analogue, what is not identified is an error naming it.
    let err = soil_record(&ident, &meta(None)).unwrap_err().to_string();
    assert!(
        err.contains("kc, kphi and n are not all identified") && err.contains("--analogue"),
        "{err}"
    );
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// The command: a record that `predict --soils` reads, and JSON with every verdict.
#[test]
fn identify_writes_a_record_that_predict_reads() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        &dir,
        "plate.csv",
        &plate_csv(
            &PlateCampaign {
                messy: true,
                ..plates()
            },
            7,
        ),
    );
    let s = write(
        &dir,
        "shear.csv",
        &shear_csv(
            &ShearCampaign {
                messy: true,
                ..shears()
            },
            7,
        ),
    );
    let out = dir.path().join("mine.toml").display().to_string();
    let o = cli(&[
        "identify",
        "--plate",
        &p,
        "--shear",
        &s,
        "--shear-area-m2",
        "0.01",
        "--density-kg-m3",
        "1500",
        "--id",
        "mine",
        "--out",
        &out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = cli(&[
        "predict",
        "--soils",
        &out,
        "--soil",
        "mine",
        "--vehicle",
        "safer-1",
        "--slip",
        "0.5",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let charts = dir.path().join("charts");
    let o = cli(&[
        "identify",
        "--plate",
        &p,
        "--shear",
        &s,
        "--shear-area-m2",
        "0.01",
        "--format",
        "json",
        "--plot",
        &charts.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for stem in ["plate_fit", "plate_residuals", "shear_fit", "shear_residuals"] {
        for ext in ["png", "svg"] {
            let f = charts.join(format!("{stem}.{ext}"));
            assert!(
                std::fs::metadata(&f).map(|m| m.len() > 1000).unwrap_or(false),
                "{}",
                f.display()
            );
        }
    }
    let o = cli(&["identify", "--plate", &p, "--format", "json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let kc = &j["plate"]["parameters"][0];
    assert_eq!(kc["name"], "kc");
    for key in ["value", "stderr", "identifiable", "reason"] {
        assert!(!kc[key].is_null(), "{key}: {kc}");
    }
    assert!(j["plate"]["correlation"]["matrix"].is_array() && j["plate"]["residuals"]["rms"].is_number());
}

/// Bad input: one-line errors naming the file, the line and the field; exit 2.
#[test]
fn bad_identification_input_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let head = "trial,plate_diameter_m,sinkage_m,force_n\n";
    let cases: [(&str, String, &[&str]); 6] = [
        ("empty.csv", String::new(), &["empty.csv", "empty file"]),
        (
            "nocol.csv",
            "trial,plate_diameter_m,force_n\na,0.1,3\n".into(),
            &["nocol.csv line 1", "sinkage_m"],
        ),
        (
            "nan.csv",
            format!("{head}a,0.1,0.001,1\na,0.1,NaN,2\n"),
            &["nan.csv line 3", "sinkage_m", "NaN"],
        ),
        (
            "neg.csv",
            format!("{head}a,-0.1,0.001,1\n"),
            &["neg.csv line 2", "plate_diameter_m", "> 0"],
        ),
        (
            "one.csv",
            format!("{head}a,0.1,0.001,1\n"),
            &["one.csv line 2", "trial `a`", "3 or more"],
        ),
        (
            "short.csv",
            format!("{head}a,0.1,0.001\n"),
            &["short.csv", "line 2", "3 fields"],
        ),
    ];
    for (name, text, needles) in cases {
        let f = write(&dir, name, &text);
        let o = cli(&["identify", "--plate", &f]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        for n in needles {
            assert!(err.contains(n), "{name}: `{n}` in {err}");
        }
    }
    let p = write(&dir, "p.csv", &plate_csv(&plates(), 1));
    let o = cli(&["identify", "--plate", &p, "--sinkage-sd-mm=-0.5"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("sinkage_sd_mm = -0.5") && err.contains("[0, 100]"),
        "{err}"
    );
    let s = write(&dir, "s.csv", &shear_csv(&shears(), 1));
    let o = cli(&["identify", "--shear", &s]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shear-area-m2"));
    let refused: [(&[&str], &str); 2] = [
        (
            &["--plate", &p, "--unordered", "--sinkage-sd-mm", "0.5"],
            "--interval profile with --sinkage-sd-mm 0.5",
        ),
        (
            &["--recording", "run.mcap"],
            "--interval profile with --recording",
        ),
    ];
    for (args, needle) in refused {
        let o = cli(&[&["identify", "--interval", "profile"], args].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(needle), "{err}");
    }
}

// `--interval profile` states each quantity's profile interval (JSON `profile_interval`, the
// record's verdict lines and its source), where the default states ±1.96 σ.
#[test]
fn identify_states_profile_intervals_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(&dir, "p.csv", &plate_csv(&plates(), 1));
    let s = write(&dir, "s.csv", &shear_csv(&shears(), 1));
    let both = ["--plate", &p, "--shear", &s, "--shear-area-m2", "0.01"];
    let json = ["identify", "--interval", "profile", "--format", "json"];
    let o = cli(&[&json[..], &both[..]].concat());
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let plate = j["plate"]["parameters"].as_array().unwrap();
    for e in plate.iter().chain(j["shear"]["parameters"].as_array().unwrap()) {
        let b = e["profile_interval"].as_array().unwrap();
        let (lo, hi, v) = (
            b[0].as_f64().unwrap(),
            b[1].as_f64().unwrap(),
            e["value"].as_f64().unwrap(),
        );
        assert!(lo < v && v < hi, "{e}");
    }
    let record = ["--interval", "profile", "--id", "mine", "--density-kg-m3", "1500"];
    let o = cli(&[&["identify"][..], &both[..], &record[..]].concat());
    let (record, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(
        record.contains("profile-likelihood 95 % intervals"),
        "{record}{err}"
    );
    assert!(record.contains("(95 % profile interval "), "{record}");
    let o = cli(&["identify", "--plate", &p, "--format", "json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["plate"]["parameters"][0].get("profile_interval").is_none());
}

/// The shipped samples (README, "Identify your soil") are what the generator writes from the
/// stated truth; `BLESS=1` rewrites them.
#[test]
fn the_shipped_samples_are_the_generators_output() {
    use testbed_sim::identify::synthetic::{sample_header, sample_plate, sample_shear};
    let (p, ps) = sample_plate();
    let (s, ss) = sample_shear();
    let files = [
        (
            "assets/samples/plate_synthetic.csv",
            sample_header(&format!(
                "kc {} N/m^2, kphi {} N/m^3, n {} (seed {ps})",
                p.kc, p.kphi, p.n
            )) + &plate_csv(&p, ps),
        ),
        (
            "assets/samples/shear_synthetic.csv",
            sample_header(&format!(
                "c {} Pa, phi {} deg, K {} m (seed {ss})",
                s.c_pa, s.phi_deg, s.k_m
            )) + &shear_csv(&s, ss),
        ),
    ];
    for (path, want) in files {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
        if std::env::var_os("BLESS").is_some() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &want).unwrap();
        }
        let have = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            have == want,
            "{} differs from the generator (BLESS=1 rewrites it)",
            path.display()
        );
    }
}

/// The generator evaluates the laws as the model does (a hand-computed row each): disc of
/// 100 mm (b = 50 mm, A = 7.854e-3 m²) at z = 10 mm on k_c 1400, k_φ 820 000, n 1:
/// F = A (1400/0.05 + 820 000) 0.01 = 66.6018 N; shear at σ 5 kPa, j = K = 18 mm on c 800 Pa,
/// φ 30°: τ = (800 + 5000 tan 30°)(1 − e⁻¹) = 3686.751 × 0.632121 = 2330.471 Pa.
#[test]
fn the_synthetic_rows_are_the_laws_by_hand() {
    let p = PlateCampaign {
        diameters_m: vec![0.1],
        trials_per_plate: 1,
        z_max_m: 0.02,
        points: 2,
        noise_n: 0.0,
        ..plates()
    };
    let csv = plate_csv(&p, 1);
    assert_eq!(csv.lines().nth(2), Some("p1,0.1,0.0100000,66.6018"), "{csv}");
    let s = ShearCampaign {
        normal_stresses_pa: vec![5000.0],
        trials_per_stress: 1,
        j_max_m: 0.036,
        points: 2,
        noise_pa: 0.0,
        ..shears()
    };
    let csv = shear_csv(&s, 1);
    assert_eq!(csv.lines().nth(2), Some("s1,5000,0.0180000,2330.471"), "{csv}");
}

/// Rectangular plates: b is the smaller side (Bekker 1969), A = w l.
#[test]
fn rectangular_plates_use_the_smaller_side() {
    let mut csv = String::from("trial,plate_width_m,plate_length_m,sinkage_m,force_n\n");
    for (t, &(w, l)) in [(0.05f64, 0.25f64), (0.25, 0.10), (0.15, 0.30)]
        .iter()
        .enumerate()
    {
        for k in 0..=20 {
            let z = 0.002 * k as f64;
            let f = w * l * (1400.0 / w.min(l) + 820_000.0) * z + 0.3 * ((7 * k + t) as f64).sin();
            csv.push_str(&format!("r{t},{w},{l},{z},{f}\n"));
        }
    }
    let t = Table::parse("rect.csv", csv.as_bytes()).unwrap();
    let r = plate::identify(&plate::read(&t).unwrap(), &Options::default()).unwrap();
    // (b the larger side would give k_c several times off.)
    let (kc, kphi) = (
        get(&r.parameters, "kc").value.unwrap(),
        get(&r.parameters, "kphi").value.unwrap(),
    );
    assert!(
        (kc / 1400.0 - 1.0).abs() < 0.05 && (kphi / 820_000.0 - 1.0).abs() < 0.01,
        "{:?}",
        r.parameters
    );
    assert_eq!(r.plate_b_m, vec![0.05, 0.10, 0.15]);
}

/// A cohesionless sand (c = 0): c is identified as pinned near zero and written as >= 0; a
/// soil that would need c < 0 is refused.
#[test]
fn cohesion_near_zero_is_identified_and_a_negative_one_refused() {
    let sand = ShearCampaign {
        c_pa: 0.0,
        phi_deg: 35.0,
        ..shears()
    };
    let r = shear_fit(&sand, 8);
    let c = get(&r.parameters, "cohesion_pa");
    assert!(c.identifiable && covers(c, 0.0), "{c:?}");
    let ident = Identified {
        files: vec!["sand.csv".into()],
        plate: Some(plate_fit(&plates(), 8)),
        shear: Some(r),
        rig: None,
    };
    let rec = SoilDb::parse("o.toml", &soil_record(&ident, &meta(None)).unwrap())
        .unwrap()
        .records
        .remove(0);
    assert!(
        rec.soil.cohesion >= 0.0 && rec.range["cohesion_pa"][0] == 0.0,
        "{:?}",
        rec.range
    );
    let bad = ShearCampaign {
        c_pa: -1500.0,
        ..shears()
    };
    let r = shear_fit(&bad, 9);
    let c = get(&r.parameters, "cohesion_pa");
    assert!(!c.identifiable && c.reason.contains("not a soil"), "{c:?}");
}

/// The joint samples (Laplace approximation) reproduce the fit: their means are the
/// estimates, their spreads the standard errors and their kc–kphi correlation the reported
/// one (2000 samples: a correlation to ±0.06, a standard deviation to ±8 %). Sampling each
/// field alone, or the fit's raw parameters without the record's mapping, would not.
#[test]
fn joint_samples_carry_the_fits_covariance() {
    use testbed_sim::identify::record::samples;
    let p = plate_fit(&plates(), 11);
    let s = shear_fit(&shears(), 11);
    let r_kc_kphi = p.correlation.as_ref().unwrap().get("kc", "kphi").unwrap();
    let est: Vec<Estimate> = p.parameters.iter().chain(&s.parameters).cloned().collect();
    let ident = Identified {
        files: vec!["p.csv".into(), "s.csv".into()],
        plate: Some(p),
        shear: Some(s),
        rig: None,
    };
    let csv = samples(&ident, &meta(None), 2000, 3).unwrap();
    let t = Table::parse("samples.csv", csv.as_bytes()).unwrap();
    let col = |name: &str| -> Vec<f64> {
        let c = t.column(name, "").unwrap();
        t.rows().map(|(l, r)| t.number(l, r, c).unwrap()).collect()
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let sd = |v: &[f64]| (v.iter().map(|x| (x - mean(v)).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt();
    for name in [
        "kc",
        "kphi",
        "n",
        "cohesion_pa",
        "friction_angle_deg",
        "shear_modulus_k_m",
    ] {
        let (v, e) = (col(name), get(&est, name));
        let (value, stderr) = (e.value.unwrap(), e.stderr.unwrap());
        assert!(
            (mean(&v) - value).abs() < 0.1 * stderr,
            "{name}: mean {} vs {value}",
            mean(&v)
        );
        assert!(
            (sd(&v) / stderr - 1.0).abs() < 0.08,
            "{name}: sd {} vs {stderr}",
            sd(&v)
        );
    }
    let (kc, kphi) = (col("kc"), col("kphi"));
    let cov = kc
        .iter()
        .zip(&kphi)
        .map(|(a, b)| (a - mean(&kc)) * (b - mean(&kphi)))
        .sum::<f64>()
        / 1999.0;
    let r = cov / (sd(&kc) * sd(&kphi));
    assert!((r - r_kc_kphi).abs() < 0.06, "sample corr {r} vs fit {r_kc_kphi}");
}

/// `assess --soil-samples`: the percentile over the joint samples of the one identified soil.
#[test]
fn assess_takes_the_joint_samples() {
    let dir = tempfile::tempdir().unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    let (rec, smp) = (dir.path().join("mine.toml"), dir.path().join("mine.csv"));
    let (rec, smp) = (rec.display().to_string(), smp.display().to_string());
    let o = cli(&[
        "identify",
        "--plate",
        &format!("{root}/assets/samples/plate_synthetic.csv"),
        "--shear",
        &format!("{root}/assets/samples/shear_synthetic.csv"),
        "--shear-area-m2",
        "0.01",
        "--density-kg-m3",
        "1500",
        "--id",
        "mine",
        "--out",
        &rec,
        "--samples",
        &smp,
        "--samples-count",
        "200",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let base = [
        "assess",
        "--soils",
        &rec,
        "--soil",
        "mine",
        "--vehicle",
        "safer-1",
        "--slope-deg",
        "10",
    ];
    let o = cli(&[
        &base[..],
        &["--percentile", "5", "--soil-samples", &smp, "--format", "json"],
    ]
    .concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        j["statistic"]
            .as_str()
            .unwrap()
            .contains("200 joint samples of mine"),
        "{j}"
    );
    let o = cli(&[&base[..], &["--soil-samples", &smp]].concat());
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--percentile"));
}

/// `assess --soil-samples` puts each row's fields into the selected record: rows that all hold
/// the lunar LRV analogue's values (assets/soils.toml) give, as their 5th percentile, the
/// LRV soil's own lower bound (to 0.2 %: δ and c_a follow by the record's default ratios,
/// LRV's file rounds them). Samples of another soil, or a column no sample may set, are refused.
#[test]
fn assess_puts_the_samples_fields_into_the_record() {
    let dir = tempfile::tempdir().unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    let rec = dir.path().join("mine.toml").display().to_string();
    let o = cli(&[
        "identify",
        "--plate",
        &format!("{root}/assets/samples/plate_synthetic.csv"),
        "--shear",
        &format!("{root}/assets/samples/shear_synthetic.csv"),
        "--shear-area-m2",
        "0.01",
        "--density-kg-m3",
        "1500",
        "--id",
        "mine",
        "--out",
        &rec,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lrv = "170,35,1500,1400,820000,1,0.018,0.01";
    let head = "soil,cohesion_pa,friction_angle_deg,bulk_density_kg_m3,kc,kphi,n,shear_modulus_k_m,k_ref_plate_area_m2\n";
    let smp = write(
        &dir,
        "lrv.csv",
        &format!("{head}{}", format!("mine,{lrv}\n").repeat(20)),
    );
    let common = [
        "--vehicle",
        "safer-1",
        "--slope-deg",
        "10",
        "--gravity",
        "9.81",
        "--format",
        "json",
    ];
    let thrust = |args: &[&str]| -> f64 {
        let o = cli(&[&["assess"][..], args, &common].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        j["gaits"][0]["available_thrust_n"].as_f64().unwrap()
    };
    let from_samples = thrust(&[
        "--soils",
        &rec,
        "--soil",
        "mine",
        "--percentile",
        "5",
        "--soil-samples",
        &smp,
    ]);
    let lrv_itself = thrust(&["--soil", "lunar-lrv-soil"]);
    let record_itself = thrust(&["--soils", &rec, "--soil", "mine"]);
    assert!(
        (from_samples / lrv_itself - 1.0).abs() < 2e-3,
        "{from_samples} vs LRV {lrv_itself}"
    );
    assert!(
        (record_itself / lrv_itself - 1.0).abs() > 1e-2,
        "the record differs: {record_itself}"
    );
    for (name, text, needle) in [
        (
            "other.csv",
            format!("{head}someone-else,{lrv}\n"),
            "samples of soil `someone-else`",
        ),
        (
            "col.csv",
            "soil,adhesion_pa\nmine,3\n".to_string(),
            "column `adhesion_pa`",
        ),
    ] {
        let f = write(&dir, name, &text);
        let o = cli(&[
            &[
                "assess",
                "--soils",
                &rec,
                "--soil",
                "mine",
                "--percentile",
                "5",
                "--soil-samples",
                &f,
            ][..],
            &common,
        ]
        .concat());
        assert_eq!(o.status.code(), Some(2), "{name}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(needle),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// A cohesionless sand: the record writes c = max(0, ĉ) and the samples, clamped the same
/// way, have that as their median, while φ keeps its mean (no draws rejected for c < 0,
/// which would drag φ through their correlation).
#[test]
fn joint_samples_of_a_sand_centre_on_the_record() {
    use testbed_sim::identify::record::samples;
    let s = shear_fit(
        &ShearCampaign {
            c_pa: 0.0,
            phi_deg: 35.0,
            ..shears()
        },
        12,
    );
    let (c_hat, c_sd) = (
        get(&s.parameters, "cohesion_pa").value.unwrap(),
        get(&s.parameters, "cohesion_pa").stderr.unwrap(),
    );
    let (phi_hat, phi_sd) = (
        get(&s.parameters, "friction_angle_deg").value.unwrap(),
        get(&s.parameters, "friction_angle_deg").stderr.unwrap(),
    );
    let ident = Identified {
        files: vec!["p.csv".into(), "s.csv".into()],
        plate: Some(plate_fit(&plates(), 12)),
        shear: Some(s),
        rig: None,
    };
    let csv = samples(&ident, &meta(None), 4000, 5).unwrap();
    assert!(
        csv.starts_with("# Joint samples of my-soil") && csv.contains("; 0 draws that were not soils"),
        "{}",
        &csv[..200]
    );
    let t = Table::parse("s.csv", csv.as_bytes()).unwrap();
    let col = |name: &str| -> Vec<f64> {
        let c = t.column(name, "").unwrap();
        let mut v: Vec<f64> = t.rows().map(|(l, r)| t.number(l, r, c).unwrap()).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let (c, phi) = (col("cohesion_pa"), col("friction_angle_deg"));
    assert!(
        (c[c.len() / 2] - c_hat.max(0.0)).abs() < 0.1 * c_sd,
        "median c {} vs {c_hat}",
        c[c.len() / 2]
    );
    let mean = phi.iter().sum::<f64>() / phi.len() as f64;
    assert!(
        (mean - phi_hat).abs() < 0.1 * phi_sd,
        "mean phi {mean} vs {phi_hat}"
    );
}

/// A campaign of 1500 trials (each with its own fitted offset) is fitted, not refused: the
/// offsets are eliminated by the Schur complement of their diagonal block, so the work grows
/// with trials × dim², and the estimates still hold the truth.
#[test]
fn many_trials_each_with_an_offset_are_fitted() {
    let c = PlateCampaign {
        trials_per_plate: 500,
        points: 6,
        ..plates()
    };
    let r = plate_fit(&c, 13);
    assert_eq!(r.trials.len(), 1500);
    for (name, truth) in [("kc", c.kc), ("kphi", c.kphi), ("n", c.n)] {
        let e = get(&r.parameters, name);
        let z = (e.value.unwrap() - truth) / e.stderr.unwrap();
        assert!(z.abs() < 4.0, "{name}: {e:?}");
    }
}

/// The charts' curves are the fitted law: at every fitted point, data − offset − the curve
/// the charts draw is the fit's own residual (catches a plotted law that is not the fitted
/// one; a consistency check of two evaluations of one law).
#[test]
fn the_charted_law_is_the_fitted_one() {
    let p = plate_fit(&plates(), 14);
    for (i, &(t, z, f)) in p.points.iter().enumerate() {
        let tr = &p.trials[t];
        let curve = p.model_force(tr.b_m, tr.area_m2, z);
        assert!(
            (f - tr.offset_n - curve - p.fit.residuals[i]).abs() < 1e-9 * f.abs().max(1.0),
            "point {i}"
        );
    }
    let s = shear_fit(&shears(), 14);
    for (i, &(t, sigma, j, tau)) in s.points.iter().enumerate() {
        let curve = s.model_stress(sigma, j);
        let r = tau - s.offsets_pa[t].1 - curve;
        assert!(
            (r - s.fit.residuals[i]).abs() < 1e-9 * tau.abs().max(1.0),
            "point {i}"
        );
    }
}

/// Issue 28's campaign: discs of 50, 100 and 200 mm, two trials each, 60 loading rows from
/// 0.5 to 30 mm (logged from the first load step: the first row is already loaded), force
/// noise 3 % of the force, no zero offset, an unloading tail of 8 rows; Viking Lander 1 drift's
/// k_c 1400, k_φ 820 000 with n 0.7. Returns, for n and k_φ over `seeds`, the coverage of the
/// 95 % intervals and the mean standardized error (estimate − truth) / stderr.
fn proportional_campaign(opt: &Options, seeds: u64) -> [(f64, f64); 2] {
    let c = issue_campaign();
    let mut acc = [(0.0, 0.0); 2];
    for seed in 0..seeds {
        let t = Table::parse("synthetic.csv", plate_csv(&c, seed).as_bytes()).unwrap();
        let r = plate::identify(&plate::read(&t).unwrap(), opt).unwrap();
        assert!(
            r.trials
                .iter()
                .all(|t| t.loading_points == 60 && t.other_points == 8)
        );
        for (k, (name, truth)) in [("n", c.n), ("kphi", c.kphi)].into_iter().enumerate() {
            let e = get(&r.parameters, name);
            acc[k].0 += covers(e, truth) as u8 as f64 / seeds as f64;
            acc[k].1 += (e.value.unwrap() - truth) / e.stderr.unwrap() / seeds as f64;
        }
    }
    acc
}

/// The campaign of [`proportional_campaign`].
fn issue_campaign() -> PlateCampaign {
    PlateCampaign {
        kc: 1400.0,
        kphi: 820_000.0,
        n: 0.7,
        diameters_m: vec![0.05, 0.10, 0.20],
        trials_per_plate: 2,
        z_max_m: 0.03,
        points: 59,
        noise_n: 0.0,
        messy: false,
        z_min_m: 0.0005,
        relative_noise: 0.03,
        gain_error: 0.0,
        unload_rows: 8,
        sinkage_noise_m: 0.0,
    }
}

// The sinkage datum (issue 28): the reported bias on proportional-noise campaigns was the
// re-zeroing of each trial on its first row, taken as the plate resting unloaded on the
// surface. With --sinkage-datum as-given, 200 seeds, n and k_φ are unbiased (mean
// standardized error within ±0.3; measured −0.03 to −0.06) with and without offsets, and
// covered 92–98 % of the time with offsets (measured 94.5 %, 92.5 %); re-zeroed, n is covered
// under half the time with a mean error below −2 σ (measured 0 %, −7.5 σ over 50 seeds; the
// issue: 0 %, −6.4). Catches a datum that is ignored or a shift applied to the as-given
// sinkages. Without offsets the coverage is 90.5 % (asserted ≥ 88 %): the unweighted Huber
// fit's sandwich under-covers a little on errors this heteroscedastic; the noise model the
// data choose (the rest of issue 28) is what should bring it to 92–98 %.
#[test]
fn the_sinkage_datum_removes_the_bias_on_proportional_noise() {
    let as_given = Options {
        datum: plate::Datum::AsGiven,
        offsets: false,
        ..Options::default()
    };
    for (k, (coverage, z)) in proportional_campaign(&as_given, 200).into_iter().enumerate() {
        eprintln!("as given, no offsets, parameter {k}: coverage {coverage:.3}, mean z {z:+.2}");
        assert!(coverage >= 0.88, "parameter {k}: coverage {coverage}");
        assert!(z.abs() < 0.3, "parameter {k}: mean standardized error {z}");
    }
    let with_offsets = Options {
        offsets: true,
        ..as_given
    };
    for (k, (coverage, z)) in proportional_campaign(&with_offsets, 200).into_iter().enumerate() {
        eprintln!("as given, offsets, parameter {k}: coverage {coverage:.3}, mean z {z:+.2}");
        assert!(
            (0.92..=0.98).contains(&coverage),
            "parameter {k}: coverage {coverage}"
        );
        assert!(z.abs() < 0.3, "parameter {k}: mean standardized error {z}");
    }
    let rezeroed = Options {
        datum: plate::Datum::FirstRow,
        ..as_given
    };
    let [(n_coverage, n_z), _] = proportional_campaign(&rezeroed, 50);
    eprintln!("re-zeroed, no offsets: n coverage {n_coverage:.3}, mean z {n_z:+.2}");
    assert!(
        n_coverage < 0.5 && n_z < -2.0,
        "n coverage {n_coverage}, mean z {n_z}"
    );
}

// The command line: tared plate data (--no-offsets) whose trials start loaded are flagged
// when read with the first-row datum, not when read as given; a bad datum is refused.
#[test]
fn a_loaded_first_row_is_flagged_on_tared_data() {
    let c = PlateCampaign {
        diameters_m: vec![0.05, 0.10],
        z_min_m: 0.0005,
        relative_noise: 0.03,
        noise_n: 0.0,
        ..plates()
    };
    let dir = common::temp_dir();
    let file = dir.path().join("loaded.csv");
    std::fs::write(&file, plate_csv(&c, 1)).unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["identify", "--plate", file.to_str().unwrap(), "--no-offsets"];
        args.extend(["--density-kg-m3", "1500", "--id", "x", "--format", "json"]);
        args.extend(extra);
        common::cli(&args)
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("starts loaded") && err.contains("--sinkage-datum as-given"),
        "{err}"
    );
    let o = run(&["--sinkage-datum", "as-given"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("starts loaded"));
    let o = run(&["--sinkage-datum", "surface"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("first-row"));
}

// The error model (issue 28, item 1): on the proportional-noise campaign read as given, 500
// seeds, the reweighted fit (--noise proportional, or auto with p estimated) covers every
// parameter (k_c, k_φ, n, k_eq) 92–98 % of the time with and without offsets (measured
// 93.8–97.4 %: HC3; the plain sandwich 93.6–96.0 %), its mean standardized error within ±0.1
// (measured −0.05 to −0.01), also over 1000 seeds; auto estimates p near 0 on additive noise
// (the Gaussian campaign of the coverage test above; measured mean 0.04). Catches weights
// that are not squared, a scale taken on the raw residuals, or a sandwich without the
// spreads (the unweighted fit covers 90.5 % here).
#[test]
fn the_noise_model_covers_proportional_noise() {
    for noise in [fit::Noise::Proportional, fit::Noise::Auto] {
        for offsets in [false, true] {
            let opt = Options {
                datum: plate::Datum::AsGiven,
                offsets,
                noise,
                ..Options::default()
            };
            let c = coverage(&issue_campaign(), &opt, 500);
            eprintln!("{noise:?}, offsets {offsets}, 500 seeds (hits, mean z) of kc, kphi, n, k_eq: {c:?}");
            for (k, (hits, z)) in c.into_iter().enumerate() {
                assert!(
                    (460..=490).contains(&hits),
                    "{noise:?} {offsets} {k}: {hits} of 500"
                );
                assert!(
                    z.abs() < 0.1,
                    "{noise:?} {offsets} {k}: mean standardized error {z}"
                );
            }
        }
    }
    // The issue's bar for the bias: within ±0.1 standard errors over 1000 seeds.
    let auto_as_given = Options {
        datum: plate::Datum::AsGiven,
        offsets: false,
        noise: fit::Noise::Auto,
        ..Options::default()
    };
    for (k, (coverage, z)) in proportional_campaign(&auto_as_given, 1000)
        .into_iter()
        .enumerate()
    {
        eprintln!("Auto, 1000 seeds, parameter {k}: coverage {coverage:.3}, mean z {z:+.3}");
        assert!(
            z.abs() < 0.1,
            "parameter {k}: mean standardized error {z} over 1000 seeds"
        );
    }
    // auto finds p near 1 on the proportional campaign (20 seeds).
    let p: f64 = (0..20)
        .map(|seed| {
            plate_fit_with(&issue_campaign(), seed, &auto_as_given)
                .residuals
                .noise_power
                .unwrap()
        })
        .sum::<f64>()
        / 20.0;
    eprintln!("auto p on proportional noise: mean {p:.3}");
    assert!((0.8..=1.2).contains(&p), "p on proportional noise: {p}");
    let auto = Options {
        noise: fit::Noise::Auto,
        ..Options::default()
    };
    let powers: Vec<f64> = (0..20)
        .map(|seed| {
            plate_fit_with(&plates(), seed, &auto)
                .residuals
                .noise_power
                .unwrap()
        })
        .collect();
    let mean = powers.iter().sum::<f64>() / powers.len() as f64;
    eprintln!("auto p on additive noise: mean {mean:.3}");
    assert!(mean < 0.25, "p on additive noise: {powers:?}");
}

fn plate_fit_with(c: &PlateCampaign, seed: u64, opt: &Options) -> plate::PlateResult {
    let t = Table::parse("synthetic.csv", plate_csv(c, seed).as_bytes()).unwrap();
    plate::identify(&plate::read(&t).unwrap(), opt).unwrap()
}

// The lack-of-fit verdict (issue 28, item 2): a campaign no positive k_c, k_φ can describe
// (k_c < 0: the smaller plate needs less pressure than the larger at equal sinkage, as in
// the public campaign the issue describes) is flagged with its evidence in at least 45 of 50
// seeds, and the record is refused (accepted, its negative k_c is still not a soil; a
// verdict on a fit that is a soil is written with the verdict at the record's head); a campaign that obeys the law (the coverage test's, 200
// seeds) is flagged in at most 10 % of them (each pair is tested two-sided at 95 % against
// an interval the truth lies inside). Catches a test of the wrong side, a ratio taken the
// wrong way round, or no test.
#[test]
fn a_law_the_data_contradict_gets_the_lack_of_fit_verdict() {
    let bad = PlateCampaign {
        kc: -20_000.0,
        kphi: 820_000.0,
        ..plates()
    };
    let flagged = (0..50)
        .filter(|&s| !plate_fit(&bad, s).misordered.is_empty())
        .count();
    assert!(flagged >= 45, "flagged {flagged} of 50");
    let r = plate_fit(&bad, 1);
    let m = r.misordered[0].clone();
    assert!(m.ratio < 1.0 && m.allowed[0] == 1.0, "{m:?}");
    assert!(m.describe().contains("times the pressure"), "{}", m.describe());
    let ident = plate_only("bad.csv", r);
    let err = soil_record(&ident, &meta(None)).unwrap_err().to_string();
    assert!(
        err.contains("does not describe") && err.contains("--accept-lack-of-fit"),
        "{err}"
    );
    let accepted = RecordMeta {
        accept_lack_of_fit: true,
        ..meta(None)
    };
    // Accepted, a contradiction that drove k_c below zero is still not a soil.
    let err = soil_record(&ident, &accepted).unwrap_err().to_string();
    assert!(err.contains("not a soil"), "{err}");
    // A verdict on a fit that stays a soil: refused, or written with the verdict at its head.
    let mut good = plate_fit(&plates(), 1);
    assert!(good.misordered.is_empty());
    good.misordered.push(m.clone());
    let ident = Identified {
        plate: Some(good),
        ..ident
    };
    let db = SoilDb::builtin();
    let lrv = db.get("lunar-lrv-soil").unwrap();
    let err = soil_record(&ident, &meta(Some(lrv))).unwrap_err().to_string();
    assert!(err.contains("does not describe"), "{err}");
    let accepted = RecordMeta {
        accept_lack_of_fit: true,
        ..meta(Some(lrv))
    };
    let record = soil_record(&ident, &accepted).unwrap();
    assert!(record.starts_with("# LACK OF FIT, accepted"), "{record}");
    // On the boundary (k_c = 0: equal pressures at equal sinkage, the ratio 1), with 3 %
    // proportional noise read as given: each pair's false alarm is 2.5 %/3 by construction,
    // so about 2.5 % a campaign at most; at most 8 % of 200.
    let edge = PlateCampaign {
        kc: 0.0,
        ..issue_campaign()
    };
    let as_given = Options {
        datum: plate::Datum::AsGiven,
        offsets: false,
        noise: fit::Noise::Auto,
        ..Options::default()
    };
    let edge_alarms = (0..200)
        .filter(|&s| !plate_fit_with(&edge, s, &as_given).misordered.is_empty())
        .count();
    eprintln!("false alarms at k_c = 0: {edge_alarms} of 200");
    assert!(edge_alarms <= 16, "false alarms at k_c = 0: {edge_alarms} of 200");
    let alarms = (0..200)
        .filter(|&s| !plate_fit(&plates(), s).misordered.is_empty())
        .count();
    eprintln!("false alarms: {alarms} of 200; flagged: {flagged} of 50");
    assert!(alarms <= 20, "false alarms {alarms} of 200");
}

// The real campaign shipped with its source (assets/samples/kls1_plate_lim2021.csv, KLS-1
// digitized from Lim, Le & Bahati 2021): read --unordered, every point is used (202 rows),
// and the largest plate needs the highest pressure, which only a negative k_c gives (the
// authors' fit has k_c = −44 kN/m^(n+1)): the verdict says so and no record is written; the
// fit, accepted, is not a soil either.
#[test]
fn the_kls1_campaign_gets_the_ordering_verdict() {
    let root = env!("CARGO_MANIFEST_DIR");
    let file = format!("{root}/assets/samples/kls1_plate_lim2021.csv");
    let base = [
        "identify",
        "--plate",
        &file,
        "--unordered",
        "--no-offsets",
        "--noise",
        "auto",
        "--density-kg-m3",
        "1602",
        "--id",
        "kls-1",
    ];
    let o = cli(&[&base[..], &["--format", "json"]].concat());
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let trials = v["plate"]["trials"].as_array().unwrap();
    let used: u64 = trials.iter().map(|t| t["loading_points"].as_u64().unwrap()).sum();
    assert_eq!(used, 202);
    let mis = v["plate"]["misordered"].as_array().unwrap();
    assert!(!mis.is_empty(), "{v}");
    assert!(mis.iter().all(|m| m["ratio"].as_f64().unwrap() < 1.0), "{mis:?}");
    let o = cli(&base);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("does not describe") && err.contains("plate needs"),
        "{err}"
    );
    // Accepted, the fit it leads to is still not a soil: k_c < 0, as the authors' own.
    let o = cli(&[&base[..], &["--accept-lack-of-fit"]].concat());
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("kc = -") && err.contains("not a soil"), "{err}");
}

/// A fit of `c`'s campaign at `seed` with each trial edited first by `edit(trial, index)`.
fn plate_fit_edited(
    c: &PlateCampaign,
    seed: u64,
    opt: &Options,
    edit: &dyn Fn(&mut plate::PlateTrial, usize),
) -> plate::PlateResult {
    let t = Table::parse("synthetic.csv", plate_csv(c, seed).as_bytes()).unwrap();
    let mut trials = plate::read(&t).unwrap();
    for (k, trial) in trials.iter_mut().enumerate() {
        edit(trial, k);
    }
    plate::identify(&trials, opt).unwrap()
}

/// A standard normal deviate from (seed, k), for edits the generator does not make.
fn deviate(seed: u64, k: usize) -> f64 {
    let mut s = (seed ^ 0x9e37_79b9_7f4a_7c15).wrapping_mul(k as u64 * 2 + 1);
    let mut u = [0.0; 2];
    for v in &mut u {
        s ^= s >> 33;
        s = s.wrapping_mul(0xff51_afd7_ed55_8ccd);
        s ^= s >> 33;
        *v = ((s >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    }
    (-2.0 * u[0].ln()).sqrt() * (std::f64::consts::TAU * u[1]).cos()
}

fn rejected(r: &plate::PlateResult) -> bool {
    r.lack_of_fit.as_ref().is_some_and(|l| l.rejected)
}

// The trial-level lack-of-fit F-tests (issue 28, item 2). False alarms on campaigns that obey
// the law, over the coverage seeds (about 5 % at the 95 % level; at most 10 % of 200 asserted):
// additive noise (the coverage test's campaign, offsets fitted: measured 10 of 200),
// proportional noise (the issue's campaign, auto, no offsets: 14), the same with a load-cell
// gain that differs from trial to trial by 5 % (one σ; a row-level test would take it for
// lack of fit: 9), and the shear coverage campaign (13). Caught: an exponent 0.1 larger on the
// largest plate (n that depends on the plate's size; 50 of 50 on both campaigns, asserted
// ≥ 45), and a peak before the residual stress at the highest normal stress (a dense soil's
// hump, which Janosi–Hanamoto has not; 50 of 50). Catches a test of the wrong tail, degrees of
// freedom at row level, or summaries that ignore the group.
#[test]
fn the_lack_of_fit_test_takes_the_trial_as_the_replicate() {
    let auto = Options {
        datum: plate::Datum::AsGiven,
        offsets: false,
        noise: fit::Noise::Auto,
        ..Options::default()
    };
    let additive = (0..200).filter(|&s| rejected(&plate_fit(&plates(), s))).count();
    let proportional = (0..200)
        .filter(|&s| rejected(&plate_fit_with(&issue_campaign(), s, &auto)))
        .count();
    let gains = |s: u64| {
        move |t: &mut plate::PlateTrial, k: usize| {
            let g = 1.0 + 0.05 * deviate(s, k);
            t.force.iter_mut().for_each(|f| *f *= g);
        }
    };
    let gained = (0..200)
        .filter(|&s| rejected(&plate_fit_edited(&issue_campaign(), s, &auto, &gains(s))))
        .count();
    eprintln!("false alarms of 200: additive {additive}, proportional {proportional}, gains {gained}");
    for alarms in [additive, proportional, gained] {
        assert!(alarms <= 20, "{alarms} false alarms of 200");
    }
    // An exponent 0.1 larger on the largest plate (n depends on the plate's size).
    let steeper = |t: &mut plate::PlateTrial, _k: usize| {
        if t.b > 0.07 {
            for (f, z) in t.force.iter_mut().zip(&t.sinkage) {
                *f *= (z.max(1e-4) / 0.005).powf(0.1);
            }
        }
    };
    let caught = (0..50)
        .filter(|&s| rejected(&plate_fit_edited(&issue_campaign(), s, &auto, &steeper)))
        .count();
    let caught_additive = (0..50)
        .filter(|&s| rejected(&plate_fit_edited(&plates(), s, &Options::default(), &steeper)))
        .count();
    eprintln!(
        "n + 0.1 on the largest plate, caught of 50: proportional {caught}, additive {caught_additive}"
    );
    assert!(
        caught >= 45 && caught_additive >= 45,
        "{caught}, {caught_additive}"
    );
    let r = plate_fit_edited(&issue_campaign(), 1, &auto, &steeper);
    let l = r.lack_of_fit.as_ref().unwrap();
    assert_eq!((l.groups, l.trials), (3, 6));
    assert!(
        l.tests.iter().any(|t| t.summary == "tilt" && t.dof == [2, 3]),
        "{l:?}"
    );
    let [chart, _] = testbed_sim::identify::plots::plate_charts(&r);
    assert!(
        chart
            .notes
            .iter()
            .any(|n| n.starts_with("LACK OF FIT") && n.contains("tilt")),
        "{:?}",
        chart.notes
    );
    let ident = plate_only("steeper.csv", r);
    let err = soil_record(&ident, &meta(None)).unwrap_err().to_string();
    assert!(
        err.contains("lack-of-fit test") && err.contains("tilt F(2, 3)"),
        "{err}"
    );
    let shear_alarms = (0..200)
        .filter(|&s| {
            shear_fit(&shears(), s)
                .lack_of_fit
                .as_ref()
                .is_some_and(|l| l.rejected)
        })
        .count();
    // A peak before the residual stress (a dense soil's hump, which Janosi–Hanamoto has
    // not) at the highest normal stress.
    let humped = |seed: u64| {
        let t = Table::parse("synthetic.csv", shear_csv(&shears(), seed).as_bytes()).unwrap();
        let mut trials = shear::read(&t).unwrap();
        for t in &mut trials {
            for row in t.rows.iter_mut().filter(|r| r.0 > 8000.0) {
                let u = row.1 / 0.02;
                row.2 *= 1.0 + 0.2 * u * (1.0 - u).exp();
            }
        }
        shear::identify(&trials, 0.01, &Options::default()).unwrap()
    };
    let humps = (0..50)
        .filter(|&s| humped(s).lack_of_fit.as_ref().is_some_and(|l| l.rejected))
        .count();
    eprintln!("shear: false alarms {shear_alarms} of 200, humps caught {humps} of 50");
    assert!(shear_alarms <= 20 && humps >= 45, "{shear_alarms}, {humps}");
}

// A fitted zero offset larger than 10 % of its trial's range of force is flagged, in the
// result, the record's head and the charts, not silently absorbed (issue 28, item 2): a tare of
// 20 % of one trial's largest force is named; the clean campaign has none over 10 % (its
// largest measured 1.4 %). Catches a flag never raised, or raised against the wrong trial.
#[test]
fn a_large_zero_offset_is_flagged() {
    let tare = |t: &mut plate::PlateTrial, k: usize| {
        if k == 3 {
            let top = t.force.iter().copied().fold(0.0, f64::max);
            t.force.iter_mut().for_each(|f| *f += 0.2 * top);
        }
    };
    let clean = plate_fit(&plates(), 1);
    let largest = clean.trials.iter().map(|t| t.offset_fraction).fold(0.0, f64::max);
    eprintln!("largest offset fraction, clean: {largest:.3}");
    assert!(largest < 0.1, "{largest}");
    let r = plate_fit_edited(&plates(), 1, &Options::default(), &tare);
    let flagged: Vec<&str> = r
        .trials
        .iter()
        .filter(|t| t.offset_fraction > 0.1)
        .map(|t| t.trial.as_str())
        .collect();
    assert_eq!(flagged, [r.trials[3].trial.as_str()]);
    assert!(
        (r.trials[3].offset_fraction - 0.2).abs() < 0.03,
        "{}",
        r.trials[3].offset_fraction
    );
    let [chart, _] = testbed_sim::identify::plots::plate_charts(&r);
    assert!(
        chart
            .notes
            .iter()
            .any(|n| n.contains("WARNING") && n.contains(&r.trials[3].trial))
    );
    let ident = plate_only("tared.csv", r);
    let db = SoilDb::builtin();
    let lrv = db.get("lunar-lrv-soil").unwrap();
    let record = soil_record(&ident, &meta(Some(lrv))).unwrap();
    assert!(record.starts_with("# WARNING: trial"), "{record}");
}

/// Over `seeds` campaigns of `c` read with `opt`: per parameter (k_c, k_φ, n, k_eq) the
/// coverage of the 95 % intervals and the mean standardized error.
fn coverage(c: &PlateCampaign, opt: &Options, seeds: u64) -> [(usize, f64); 4] {
    let mut acc = [(0, 0.0); 4];
    for seed in 0..seeds {
        let r = plate_fit_with(c, seed, opt);
        let k_eq = c.kc / r.b_ref_m + c.kphi;
        for (k, (name, truth)) in [("kc", c.kc), ("kphi", c.kphi), ("n", c.n), ("k_eq", k_eq)]
            .into_iter()
            .enumerate()
        {
            let e = get(&r.parameters, name);
            acc[k].0 += covers(e, truth) as usize;
            acc[k].1 += (e.value.unwrap() - truth) / e.stderr.unwrap() / seeds as f64;
        }
    }
    acc
}

/// Over `seeds` of issue 28's campaign with sinkages read with error `sd` [m] (every row
/// loading, no tail: `--unordered`, as-given datum, proportional noise, no offsets), fitted
/// with `--sinkage-sd` `told` [m]: for n and k_φ the coverage and the mean standardized error.
fn eiv_campaign(sd: f64, told: f64, seeds: u64) -> [(f64, f64); 2] {
    let c = PlateCampaign {
        unload_rows: 0,
        sinkage_noise_m: sd,
        ..issue_campaign()
    };
    let opt = Options {
        datum: plate::Datum::AsGiven,
        unordered: true,
        offsets: false,
        noise: testbed_sim::identify::fit::Noise::Proportional,
        sinkage_sd: told,
        ..Options::default()
    };
    let mut acc = [(0.0, 0.0); 2];
    for seed in 0..seeds {
        let r = plate_fit_with(&c, seed, &opt);
        for (k, (name, truth)) in [("n", c.n), ("kphi", c.kphi)].into_iter().enumerate() {
            let e = get(&r.parameters, name);
            acc[k].0 += covers(e, truth) as u8 as f64 / seeds as f64;
            acc[k].1 += (e.value.unwrap() - truth) / e.stderr.unwrap() / seeds as f64;
        }
    }
    acc
}

// Errors in the sinkage (issue 28, item 4): issue 28's campaign with every sinkage read with
// a 0.5 mm error (a digitized figure's). Fitted at the read sinkages, n and k_φ lean low
// (200 seeds: mean standardized error −0.63 / −0.66, coverage 91 % / 91 %); the
// errors-in-variables fit (`--sinkage-sd-mm 0.5`) takes that out (200 seeds: +0.11 / +0.10,
// 95 % / 95 %). On exact sinkages told 0.5 mm it over-corrects, conservatively (+0.32 / +0.32,
// 98 % / 97 %): functional ODR is not consistent in a nonlinear law. 60 seeds here (standard
// error of a mean standardized error 0.13): catches a fit that ignores the option, and one
// whose latent sinkages are not moved (both stay at the naive −0.6).
// The 200-seed measurement the comment above and the README quote:
// `cargo test --release --test identify -- --ignored --nocapture errors_in_the_sinkage_over`.
#[test]
#[ignore]
fn errors_in_the_sinkage_over_200_seeds() {
    for (sd, told) in [(0.0005, 0.0), (0.0005, 0.0005), (0.0, 0.0005)] {
        let r = eiv_campaign(sd, told, 200);
        eprintln!(
            "read ±{sd} m, told {told} m: n coverage {:.3}, mean z {:+.2}; k_phi {:.3}, {:+.2}",
            r[0].0, r[0].1, r[1].0, r[1].1
        );
    }
}

#[test]
fn errors_in_the_sinkage_are_taken_out_by_the_odr_fit() {
    let naive = eiv_campaign(0.0005, 0.0, 60);
    let odr = eiv_campaign(0.0005, 0.0005, 60);
    for k in 0..2 {
        eprintln!("parameter {k}: naive {:?}, odr {:?}", naive[k], odr[k]);
        assert!(naive[k].1 < -0.3, "parameter {k}: naive {:?}", naive[k]);
        assert!(odr[k].1.abs() < 0.35, "parameter {k}: odr {:?}", odr[k]);
        assert!(odr[k].0 >= 0.88, "parameter {k}: odr {:?}", odr[k]);
    }
}

/// Over 400 seeds of two plates (50, 100 mm), one trial each, `points + 1` rows from 0 to 30
/// mm, Gaussian noise `noise_n` [N], Bekker's n = `n` (k_φ set so that the force at 30 mm is
/// the n = 1 campaign's): coverage and mean standardized error of n, k_φ, k_c, with the
/// intervals `interval`, and how many intervals had an open side.
fn few_trials(n: f64, points: usize, noise_n: f64, interval: plate::Interval) -> ([f64; 3], [f64; 3], usize) {
    let c = PlateCampaign {
        n,
        kphi: 820_000.0 * 0.03f64.powf(1.0 - n),
        diameters_m: vec![0.05, 0.10],
        trials_per_plate: 1,
        points,
        noise_n,
        ..plates()
    };
    let (mut covered, mut z, mut open, seeds) = ([0.0; 3], [0.0; 3], 0, 400);
    let opt = Options {
        interval,
        ..Options::default()
    };
    for seed in 0..seeds {
        let r = plate_fit_with(&c, seed, &opt);
        for (k, (name, truth)) in [("n", c.n), ("kphi", c.kphi), ("kc", c.kc)]
            .into_iter()
            .enumerate()
        {
            let e = get(&r.parameters, name);
            covered[k] += covers(e, truth) as u8 as f64 / seeds as f64;
            z[k] += (e.value.unwrap() - truth) / e.stderr.unwrap() / seeds as f64;
            open += e
                .profile_interval
                .is_some_and(|b| b.iter().any(|v| v.is_infinite())) as usize;
        }
    }
    (covered, z, open)
}

// Issue 28: where the curvature could make the Laplace (sandwich) interval poor. Few trials
// (two plates, one trial each, 11 rows) with n at the ends of the soils' range, 400 seeds:
// n / k_φ / k_c covered 98.7 / 95.7 / 95.5 % at n = 0.3 and 94.0 / 95.0 / 94.2 % at n = 1.8,
// mean standardized errors within ±0.09. Where it does break down is measured below, not
// gated: with 6 rows a trial and 10 N of noise at n = 1.8, k_φ is covered 92.7 % with a mean
// standardized error of −0.44 and k_c 99.7 %: the interval is symmetric where the estimate's
// distribution is not (`--interval profile` covers it: below).
#[test]
fn few_trials_at_extreme_n_are_covered() {
    for n in [0.3, 1.8] {
        let (covered, z, _) = few_trials(n, 10, 2.0, plate::Interval::Laplace);
        for k in 0..3 {
            assert!(
                (0.92..=0.99).contains(&covered[k]),
                "n {n}, parameter {k}: coverage {covered:?}"
            );
            assert!(z[k].abs() < 0.15, "n {n}, parameter {k}: mean z {z:?}");
        }
    }
}

// Where the sandwich breaks down (above: two plates of 6 rows, 10 N, n = 1.8; k_φ 92.7 %,
// k_c 99.7 %), the profile likelihood's intervals (`--interval profile`) cover n / k_φ / k_c
// in 96.2 / 95.2 / 94.0 % of 400 campaigns, and 94.5–96.2 % in the other three cases of
// the measurement below; no interval has an open side (which would count as covering).
// Catches the χ²₁ threshold in place of F₁,ν (3.84 against 5.59 at ν = 7) and the offsets
// held at their fit (the unit tests in src/identify/profile.rs catch finer errors).
#[test]
fn profile_intervals_cover_where_the_sandwich_breaks_down() {
    let (covered, _, open) = few_trials(1.8, 5, 10.0, plate::Interval::Profile);
    assert_eq!(open, 0);
    for k in 0..3 {
        assert!(
            (0.93..=0.975).contains(&covered[k]),
            "parameter {k}: coverage {covered:?}"
        );
    }
}

// The measurement of the comments above (`-- --ignored --nocapture few_trials_where`).
#[test]
#[ignore]
fn few_trials_where_the_interval_breaks_down() {
    for (n, points, noise_n) in [(0.3, 10, 2.0), (1.8, 10, 2.0), (0.3, 5, 10.0), (1.8, 5, 10.0)] {
        for interval in [plate::Interval::Laplace, plate::Interval::Profile] {
            let (covered, z, _) = few_trials(n, points, noise_n, interval);
            eprintln!(
                "n {n}, {} rows a trial, noise {noise_n} N, {interval:?}: coverage n / kphi / kc {covered:.3?}, mean z {z:+.2?}",
                points + 1
            );
        }
    }
}

// The profile intervals on the coverage campaigns (`-- --ignored --nocapture
// profile_intervals_over`): the plate campaign of the coverage gate (additive, auto), issue
// 28's proportional-noise campaign (told so), the shear campaign.
#[test]
#[ignore]
fn profile_intervals_over_the_coverage_campaigns() {
    let profile = Options {
        interval: plate::Interval::Profile,
        ..Options::default()
    };
    for noise in [fit::Noise::Additive, fit::Noise::Auto] {
        let opt = Options { noise, ..profile };
        let c = coverage(&plates(), &opt, 500);
        eprintln!("plates, {noise:?}, profile: 500 seeds (hits, mean z) of kc, kphi, n, k_eq: {c:?}");
    }
    let opt = Options {
        datum: plate::Datum::AsGiven,
        noise: fit::Noise::Proportional,
        ..profile
    };
    let c = proportional_campaign(&opt, 200);
    eprintln!("issue 28's campaign, proportional, profile: 200 seeds (coverage, mean z) of n, kphi: {c:?}");
    let c = shears();
    let mut hits = [0usize; 4];
    for seed in 0..200 {
        let t = Table::parse("synthetic.csv", shear_csv(&c, seed).as_bytes()).unwrap();
        let r = shear::identify(&shear::read(&t).unwrap(), 0.01, &profile).unwrap();
        let tmax = c.c_pa + r.sigma_ref_pa * c.phi_deg.to_radians().tan();
        let truths = [c.c_pa, c.phi_deg, c.k_m, tmax];
        for (k, name) in [
            "cohesion_pa",
            "friction_angle_deg",
            "shear_modulus_k_m",
            "tau_max_pa",
        ]
        .iter()
        .enumerate()
        {
            hits[k] += covers(get(&r.parameters, name), truths[k]) as usize;
        }
    }
    eprintln!("shears, profile: 200 seeds, hits of c, phi, K, tau_max: {hits:?}");
    let messy = PlateCampaign {
        messy: true,
        ..plates()
    };
    let (mut hits, mut outside) = ([0usize; 3], 0);
    for seed in 0..200 {
        let r = plate_fit_with(&messy, seed, &profile);
        for (k, (name, truth)) in [("kc", messy.kc), ("kphi", messy.kphi), ("n", messy.n)]
            .into_iter()
            .enumerate()
        {
            let e = get(&r.parameters, name);
            hits[k] += covers(e, truth) as usize;
            outside += e.reason.contains("lies outside") as usize;
        }
    }
    eprintln!(
        "messy plates (2 % outliers at +20 σ), profile: 200 seeds, hits of kc, kphi, n: {hits:?}, robust value outside the interval {outside} times"
    );
}

// A profile likelihood trusts its error model: told additive errors where the residuals grow
// with the force (issue 28's proportional campaign), it is refused, naming the power (its
// intervals held the truth in 78–82 % of 200 such campaigns before this check); on additive
// data (the coverage campaign) it is not.
#[test]
fn an_additive_profile_is_refused_where_the_errors_grow_with_the_force() {
    let opt = Options {
        datum: plate::Datum::AsGiven,
        interval: plate::Interval::Profile,
        ..Options::default()
    };
    let t = Table::parse("synthetic.csv", plate_csv(&issue_campaign(), 3).as_bytes()).unwrap();
    let err = plate::identify(&plate::read(&t).unwrap(), &opt)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("--noise additive") && err.contains("grows as |f|^"),
        "{err}"
    );
    let told = Options {
        noise: fit::Noise::Proportional,
        ..opt
    };
    assert!(plate::identify(&plate::read(&t).unwrap(), &told).is_ok());
    let r = plate_fit_with(
        &plates(),
        3,
        &Options {
            interval: plate::Interval::Profile,
            ..Options::default()
        },
    );
    for e in &r.parameters {
        let ([lo, hi], v) = (e.profile_interval.unwrap(), e.value.unwrap());
        assert!(
            lo < v && v < hi && e.identifiable,
            "{}: {v} in {lo}..{hi}: {}",
            e.name,
            e.reason
        );
    }
}

// What `--interval profile`'s check of the error model stands on: the power `auto` estimates
// on the coverage campaign's additive errors and on issue 28's proportional ones (measured
// over 300 and 100 seeds: at most 0.22, at least 0.92), against the 0.5 it refuses above.
#[test]
fn the_noise_power_tells_additive_from_proportional_errors() {
    let auto = Options {
        noise: fit::Noise::Auto,
        ..Options::default()
    };
    let additive = (0..50).map(|s| plate_fit_with(&plates(), s, &auto).fit.power);
    let top = additive.fold(0.0, f64::max);
    let as_given = Options {
        datum: plate::Datum::AsGiven,
        ..auto
    };
    let proportional = (0..50).map(|s| plate_fit_with(&issue_campaign(), s, &as_given).fit.power);
    let bottom = proportional.fold(f64::INFINITY, f64::min);
    assert!(
        top < 0.35 && bottom > 0.75,
        "additive up to {top}, proportional from {bottom}"
    );
}

// One plate size (k_eq, n) and one normal stress (K, τ_max): the profile intervals of what
// such data determine, each holding the truth on these seeds, and none of the quantities the
// data cannot separate.
#[test]
fn profile_intervals_of_what_one_size_or_one_stress_determines() {
    let profile = Options {
        interval: plate::Interval::Profile,
        ..Options::default()
    };
    let c = PlateCampaign {
        diameters_m: vec![0.10],
        ..plates()
    };
    let r = plate_fit_with(&c, 2, &profile);
    let k_eq = c.kc / 0.05 + c.kphi;
    for (name, truth) in [("k_eq", k_eq), ("n", c.n)] {
        let e = get(&r.parameters, name);
        assert!(covers(e, truth) && e.identifiable, "{name}: {e:?}");
    }
    assert!(get(&r.parameters, "kc").profile_interval.is_none());
    let s = ShearCampaign {
        normal_stresses_pa: vec![5000.0],
        ..shears()
    };
    let t = Table::parse("synthetic.csv", shear_csv(&s, 2).as_bytes()).unwrap();
    let r = shear::identify(&shear::read(&t).unwrap(), 0.01, &profile).unwrap();
    let tmax = s.c_pa + r.sigma_ref_pa * s.phi_deg.to_radians().tan();
    for (name, truth) in [("shear_modulus_k_m", s.k_m), ("tau_max_pa", tmax)] {
        let e = get(&r.parameters, name);
        assert!(covers(e, truth) && e.identifiable, "{name}: {e:?}");
    }
    assert!(get(&r.parameters, "cohesion_pa").profile_interval.is_none());
}
