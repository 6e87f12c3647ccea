//! Campaigns (issue 17): sharding, merging and resuming give the same summary as one whole
//! run; each row is what a single `testbed-sim run` of its point measures; the Monte-Carlo
//! draws stay within the class's published ranges; bad campaign input is a clear error.

mod common;

use std::path::{Path, PathBuf};

use common::{cli, temp_dir};
use testbed_sim::campaign::exec::{MANIFEST, run_shard};
use testbed_sim::campaign::table::{OUTPUTS, output, read_manifest, read_parquet};
use testbed_sim::campaign::{Campaign, Shard};
use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::identify::online::Online;
use testbed_sim::identify::rig::Rig;
use testbed_sim::readings::{CaptureRecorder, Window};
use testbed_sim::sim::observe::NoObservers;
use testbed_sim::terramech::evaluate_leg;

const URDF: &str = include_str!("../urdf/testbed.urdf");

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A 12-run campaign: 3 slips × 2 loads × 2 seeds, with sensor noise (so seeds differ).
fn small_campaign(dir: &Path) -> PathBuf {
    let text = format!(
        r#"name = "small"
base = "{}"
seeds = [3, 4]

[set]
"sensors.ft_force_noise_n" = 0.002
"sensors.mocap_noise_mm" = 0.05
"soil.tilt_deg" = 5.0

[[axis]]
key = "carriage.slip"
values = [0.2, 0.5, 0.8]

[[axis]]
key = "leg.load_n"
from = 0.5
to = 0.63
steps = 2
"#,
        repo("scenarios/driven_level.toml").display()
    );
    let path = dir.join("small.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn run_cli(args: &[&str]) -> String {
    let o = cli(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The issue's gate on sharding: N shards merged equal one unsharded campaign, byte for byte
/// in the CSV and as equal tables in Parquet. Catches a partition that drops or repeats a
/// run, a merge that orders rows by shard, a row that depends on its thread or shard.
#[test]
fn shards_merged_equal_the_whole_campaign() {
    let tmp = temp_dir();
    let file = small_campaign(tmp.path());
    let (whole, sharded) = (tmp.path().join("whole"), tmp.path().join("sharded"));
    let f = file.to_str().unwrap();
    run_cli(&[
        "campaign",
        "run",
        f,
        "--out",
        whole.to_str().unwrap(),
        "--quiet",
        "--threads",
        "2",
    ]);
    for k in 1..=5 {
        let shard = format!("{k}/5");
        let out = run_cli(&[
            "campaign",
            "run",
            f,
            "--out",
            sharded.to_str().unwrap(),
            "--shard",
            &shard,
            "--threads",
            "1",
            "--quiet",
        ]);
        assert!(out.contains(&format!("shard {k}/5")), "{out}");
    }
    let merged = run_cli(&["campaign", "merge", sharded.to_str().unwrap()]);
    assert!(merged.contains("merged 5 shards, 12 runs"), "{merged}");
    let csv = |d: &Path| std::fs::read(d.join("summary.csv")).unwrap();
    assert_eq!(csv(&whole), csv(&sharded));
    let (a, b) = (
        read_parquet(&whole.join("summary.parquet")).unwrap(),
        read_parquet(&sharded.join("summary.parquet")).unwrap(),
    );
    assert_eq!(a, b);
    assert_eq!(a.iter().map(|x| x.num_rows()).sum::<usize>(), 12);
    assert_eq!(a[0].num_columns(), 3 + 2 + 5 + OUTPUTS.len());
    // Numbers are numbers in the Parquet (a reader gets floats, not text), ids are text.
    let schema = a[0].schema();
    let ty = |n: &str| schema.field_with_name(n).unwrap().data_type().to_string();
    assert_eq!(
        (ty("carriage.slip"), ty("leg.load_n"), ty("force_x_n")),
        ("Float64".into(), "Float64".into(), "Float64".into())
    );
    assert_eq!((ty("soil"), ty("run")), ("Utf8".into(), "UInt64".into()));
    // Every run completed, seeds differ (the noise), and the plots are there.
    let text = String::from_utf8(csv(&whole)).unwrap();
    assert_eq!(
        text.lines().filter(|l| l.contains(",completed,")).count(),
        12,
        "{text}"
    );
    for stem in [
        "carriage.slip_force",
        "carriage.slip_sinkage",
        "leg.load_n_force",
        "leg.load_n_sinkage",
    ] {
        for ext in ["png", "svg"] {
            assert!(
                whole.join("plots").join(format!("{stem}.{ext}")).exists(),
                "{stem}.{ext}"
            );
        }
    }
    // A copy of a shard under another name would merge its rows twice: refused.
    let copy = sharded.join("shard-01-of-5");
    std::fs::create_dir_all(&copy).unwrap();
    std::fs::copy(sharded.join("shard-1-of-5").join(MANIFEST), copy.join(MANIFEST)).unwrap();
    let o = cli(&["campaign", "merge", sharded.to_str().unwrap(), "--force"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("not a shard directory"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::remove_dir_all(&copy).unwrap();
    // A merge of an incomplete partition is refused, naming the missing shard.
    std::fs::remove_dir_all(sharded.join("shard-4-of-5")).unwrap();
    let o = cli(&["campaign", "merge", sharded.to_str().unwrap(), "--force"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("shard 4/5 is missing"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A pre-empted shard resumes: the runs in its manifest are not redone (a row marked in the
/// manifest survives into the summary), a line torn by the kill is redone, and the summary
/// then equals one uninterrupted run's. Catches a resume that redoes everything, or that
/// trusts a torn line.
#[test]
fn a_killed_shard_resumes_without_redoing_its_runs() {
    let tmp = temp_dir();
    let file = small_campaign(tmp.path());
    let (soils, vehicles) = (SoilDb::builtin(), VehicleDb::builtin());
    let c = Campaign::load(&file, &soils, &vehicles, &NoObservers).unwrap();
    let (whole, resumed) = (tmp.path().join("whole"), tmp.path().join("resumed"));
    let all = run_shard(&c, Shard::ALL, &whole, URDF, false, &NoObservers, &|| {}).unwrap();
    assert_eq!((all.ran, all.resumed, all.rows.len()), (12, 0, 12));

    // The kill: 5 runs finished, a sixth half written; one finished row marked.
    std::fs::create_dir_all(&resumed).unwrap();
    let text = std::fs::read_to_string(whole.join(MANIFEST)).unwrap();
    let mut lines: Vec<String> = text.lines().take(6).map(String::from).collect();
    let marked = lines[2].replace(
        "\"status\":\"completed\"",
        "\"status\":\"completed\",\"reason\":\"MARK\"",
    );
    let marked = marked.replacen(",\"reason\":\"\"", "", 1);
    lines[2] = marked;
    let torn = &text.lines().nth(6).unwrap()[..40];
    std::fs::write(resumed.join(MANIFEST), lines.join("\n") + "\n" + torn).unwrap();

    let again = run_shard(&c, Shard::ALL, &resumed, URDF, false, &NoObservers, &|| {}).unwrap();
    assert_eq!((again.ran, again.resumed), (7, 5));
    let marked_rows: Vec<_> = again.rows.iter().filter(|r| r.reason == "MARK").collect();
    assert_eq!(marked_rows.len(), 1, "the finished run was redone");
    let clean: Vec<_> = again
        .rows
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r.reason.clear();
            r
        })
        .collect();
    assert_eq!(clean, all.rows);
    // The torn line is gone from the manifest: it reads back whole.
    let (_, rows) = read_manifest(&resumed.join(MANIFEST), None).unwrap();
    assert_eq!(rows.len(), 12);
    // A row given twice alike is read once; twice differently, or a row of another shard, is
    // an error that says how to recover (catches a check_complete or a reader that lets
    // duplicates through).
    let path = resumed.join(MANIFEST);
    let text = std::fs::read_to_string(&path).unwrap();
    let second = text.lines().nth(2).unwrap().to_string();
    std::fs::write(&path, format!("{text}{second}\n")).unwrap();
    assert_eq!(read_manifest(&path, None).unwrap().1.len(), 12);
    std::fs::write(
        &path,
        format!("{text}{}\n", second.replace("\"seed\":", "\"seed\":9")),
    )
    .unwrap();
    let err = format!("{:#}", read_manifest(&path, None).unwrap_err());
    assert!(
        err.contains("in the manifest twice, differently") && err.contains("--force"),
        "{err}"
    );
    let mut narrow: serde_json::Value = serde_json::from_str(&second).unwrap();
    narrow["outputs"].as_array_mut().unwrap().pop();
    std::fs::write(&path, format!("{text}{narrow}\n")).unwrap();
    let err = format!("{:#}", read_manifest(&path, None).unwrap_err());
    assert!(err.contains("is not a row of shard 1/1"), "{err}");
    let header = read_manifest(&whole.join(MANIFEST), None).unwrap().0;
    let err = format!(
        "{:#}",
        read_manifest(&whole.join(MANIFEST), Some(Shard { index: 2, count: 3 })).unwrap_err()
    );
    assert!(err.contains("is not a row of shard 2/3"), "{err}");
    let rows = &all.rows[..11];
    let err = format!(
        "{:#}",
        testbed_sim::campaign::exec::check_complete(&header, Shard::ALL, rows, &path).unwrap_err()
    );
    assert!(
        err.contains("holds 11 rows for the 12 runs of shard 1/1 (1 missing"),
        "{err}"
    );
}

/// Each row is what its recording says (a consistency check against an independent reader:
/// identify's `Rig`, which decodes the kept MCAP, re-resolves its attached scenario text and
/// takes the foot's weight from its attached URDF): the sensor slip, normal load and force of
/// the stroke window to the bit, and the ground truth against a fresh `run` of the point's
/// text. Catches an axis value set on the wrong key, a seed not passed (the sensors' slip
/// depends on the seed's noise), a wrong foot weight, state leaking between the runs that
/// share a point's model, a recording left unfinished.
#[test]
fn a_row_is_what_its_recording_says() {
    let tmp = temp_dir();
    let file = small_campaign(tmp.path());
    let text = std::fs::read_to_string(&file)
        .unwrap()
        .replace("seeds = [3, 4]", "seeds = [3, 4]\nkeep = \"recordings\"");
    std::fs::write(&file, text).unwrap();
    let (soils, vehicles) = (SoilDb::builtin(), VehicleDb::builtin());
    let c = Campaign::load(&file, &soils, &vehicles, &NoObservers).unwrap();
    let done = run_shard(&c, Shard::ALL, tmp.path(), URDF, false, &NoObservers, &|| {}).unwrap();
    for row in &done.rows {
        let rec = tmp.path().join("runs").join(format!("run-{:06}.mcap", row.run));
        let rig = Rig::read(&rec, &soils, &vehicles).unwrap();
        let w = rig.window().unwrap();
        let get = |n: &str| row.outputs[output(n)].unwrap();
        assert_eq!(
            (get("slip"), get("normal_n"), get("force_x_n")),
            (w.slip, w.normal, w.fx),
            "run {}",
            row.run
        );
        assert_eq!(get("sinkage_m"), w.sinkage);
        assert_eq!(rig.seed, row.seed);
        assert_eq!(row.mode, "driven");
        let r = &rig.resolved;
        assert_eq!(r.slip, row.outputs[output("slip_set")]);
        assert_eq!(Some(r.scenario.leg.load_n), row.axes[1].as_number());
        assert_eq!(get("soil_cohesion_pa"), r.contact.soil.cohesion);
        assert_eq!(get("soil_n"), r.contact.soil.n);
        let mut fresh = CaptureRecorder::default();
        let s = testbed_sim::sim::run::run(r, URDF, row.seed, &mut fresh, &|_| {}, &|| false).unwrap();
        // The run of the row's own seed gives the row's sensor slip (a permuted seed would not).
        assert_eq!(
            Window::stroke(&fresh.capture, r, rig.foot_weight).unwrap().slip,
            get("slip")
        );
        assert_eq!(get("peak_horizontal_n"), s.peak_horizontal_n);
        assert_eq!(get("carriage_travel_m"), s.carriage_travel_m);
        // LPTPT's force is the sum of its four parts (a consistency check of the columns).
        let parts: f64 = [
            "lptpt_shear_ho_n",
            "lptpt_draught_fd_n",
            "lptpt_active_fa_n",
            "lptpt_friction_ff_n",
        ]
        .iter()
        .map(|n| get(n))
        .sum();
        assert!((get("lptpt_force_n") - parts).abs() < 1e-12);
        assert!(
            !tmp.path()
                .join("runs")
                .join(format!("run-{:06}.partial.mcap", row.run))
                .exists()
        );
    }
    // Momentum along the rails at constant driven speed, over the window: the load cell's
    // pull balances the soil's force on the foot (F/T) less the weight of everything on the
    // rails along the 5° slope and the bearings' friction. Catches a pull of the wrong sign
    // or scale, a slope ignored.
    let m = testbed_sim::readings::masses(URDF).unwrap();
    for row in &done.rows {
        let r = &c.points[row.point as usize];
        let (pull, fx) = (
            row.outputs[output("load_cell_pull_n")].unwrap(),
            row.outputs[output("force_x_n")].unwrap(),
        );
        let expected = fx - m.moving * r.gravity * r.tilt.sin() - m.bearing_friction;
        assert!(
            (pull - expected).abs() < 0.03,
            "run {}: pull {pull} N, balance {expected} N",
            row.run
        );
    }
    // The two seeds of a point see different noise, hence different sensor slips.
    let slip = output("slip");
    assert_eq!(done.rows[0].point, done.rows[1].point);
    assert_ne!(done.rows[0].outputs[slip], done.rows[1].outputs[slip]);
}

/// A Monte-Carlo campaign simulates and predicts with each drawn soil: the row's soil columns
/// are the draw's, and LPTPT differs between draws. Catches the draw not put in place or
/// LPTPT evaluated on the class's first member.
#[test]
fn a_soil_class_campaign_uses_its_draws() {
    let tmp = temp_dir();
    let file = tmp.path().join("mc.toml");
    let text = format!(
        "name = \"mc\"\nbase = \"{}\"\n[soil_class]\nclass = \"mars-drift\"\ndraws = 4\nseed = 2\n",
        repo("scenarios/braked_slope.toml").display()
    );
    std::fs::write(&file, text).unwrap();
    let (soils, vehicles) = (SoilDb::builtin(), VehicleDb::builtin());
    let c = Campaign::load(&file, &soils, &vehicles, &NoObservers).unwrap();
    let done = run_shard(&c, Shard::ALL, tmp.path(), URDF, false, &NoObservers, &|| {}).unwrap();
    let draws = &c.draws.as_ref().unwrap().soils;
    for (row, soil) in done.rows.iter().zip(draws) {
        assert_eq!(row.soil, "mars-drift");
        assert_eq!(row.outputs[output("soil_cohesion_pa")], Some(soil.cohesion));
        assert_eq!(
            row.outputs[output("soil_friction_angle_deg")],
            Some(soil.friction_angle.to_degrees())
        );
        assert_eq!(row.status, "completed", "{}", row.reason);
    }
    // LPTPT at each row's measured state with its own draw, not with the class's first member.
    let first = &soils.class("mars-drift")[0].soil;
    let mut differs = false;
    for (row, (p, soil)) in done.rows.iter().zip(c.points.iter().zip(draws)) {
        let get = |n: &str| row.outputs[output(n)].unwrap();
        let state = testbed_sim::terramech::LegState {
            gravity: p.gravity,
            load: get("normal_n"),
            slip: get("lptpt_slip"),
            sinkage: get("sinkage_m").max(0.0),
            stepping_angle: p.contact.stepping_angle,
            surcharge: 0.0,
        };
        let with = |s| {
            evaluate_leg(s, &p.contact.leg, &state, &p.contact.options)
                .unwrap()
                .forces
                .total()
        };
        assert_eq!(get("lptpt_force_n"), with(soil));
        differs |= with(first) != with(soil);
    }
    assert!(differs, "every draw predicts like the class's first member");
}

/// The Monte-Carlo draws of a `[soil_class]`: reproducible from the seed, each parameter within
/// the published range of some member of the class (analysis::population's rule).
#[test]
fn soil_class_draws_stay_in_the_published_ranges() {
    let tmp = temp_dir();
    let file = tmp.path().join("mc.toml");
    let text = format!(
        "name = \"mc\"\nbase = \"{}\"\n[soil_class]\nclass = \"mars-drift\"\ndraws = 12\nseed = 5\n",
        repo("scenarios/braked_slope.toml").display()
    );
    std::fs::write(&file, text).unwrap();
    let (soils, vehicles) = (SoilDb::builtin(), VehicleDb::builtin());
    let a = Campaign::load(&file, &soils, &vehicles, &NoObservers).unwrap();
    let b = Campaign::load(&file, &soils, &vehicles, &NoObservers).unwrap();
    let draws = &a.draws.as_ref().unwrap().soils;
    assert_eq!(draws, &b.draws.as_ref().unwrap().soils);
    assert_eq!(a.runs(), 12);
    let members = soils.class("mars-drift");
    for (k, s) in draws.iter().enumerate() {
        assert_eq!(a.points[k].contact.soil, *s, "draw {k} is not the simulated soil");
        let phi = s.friction_angle.to_degrees();
        let within = members.iter().any(|m| {
            let [lo, hi] = m
                .range
                .get("friction_angle_deg")
                .copied()
                .unwrap_or([m.soil.friction_angle.to_degrees(); 2]);
            (lo - 1e-9..=hi + 1e-9).contains(&phi)
        });
        assert!(within, "draw {k}: φ = {phi}° outside every member's range");
    }
    assert!(draws.windows(2).any(|w| w[0] != w[1]), "the draws are all alike");
}

/// Bad campaign input is an exit-2 error naming the field and what is allowed.
#[test]
fn bad_campaigns_are_clear_errors() {
    let tmp = temp_dir();
    let base = repo("scenarios/driven_level.toml");
    let cases: &[(&str, &str)] = &[
        (
            "[[axis]]\nkey = \"leg.load_n\"\nfrom = 0.4\nto = 0.8\nsteps = 400\n[[axis]]\nkey = \"carriage.slip\"\nfrom = 0.1\nto = 0.9\nsteps = 400",
            "160000 runs (points × seeds): allowed at most 100000",
        ),
        ("[[axis]]\nkey = \"carriage.slipp\"\nvalues = [0.1]", "slipp"),
        (
            "[[axis]]\nkey = \"carriage.slip\"\nvalues = []",
            "values = []: allowed one value or more",
        ),
        (
            "[[axis]]\nkey = \"carriage.slip\"\nvalues = [1.5]",
            "carriage.slip = 1.5",
        ),
        (
            "[[axis]]\nkey = \"carriage.slip\"\nfrom = 0.1",
            "give values = [...], or from, to and steps",
        ),
        (
            "[[axis]]\nkey = \"duration_s.x\"\nvalues = [1]",
            "'duration_s' is a value of the scenario, not a section",
        ),
        (
            "[[axis]]\nkey = \"seed\"\nvalues = [1]",
            "give the seeds as `seeds = [...]`",
        ),
        ("seeds = []", "seeds = []: allowed one seed or more"),
        (
            "[soil_class]\nclass = \"mud\"\ndraws = 3",
            "soil_class.class = 'mud' has no soils",
        ),
        (
            "[soil_class]\nclass = \"mars-drift\"\ndraws = 0",
            "soil_class.draws = 0",
        ),
        ("colour = 3", "unknown field `colour`"),
        (
            "[[axis]]\nkey = \"foot.length_mm\"\nvalues = [5, 10]",
            "axis foot.length_mm: values 5 and 10 give the same run",
        ),
        (
            "[[axis]]\nkey = \"carriage.brake_force_n\"\nvalues = [0.1, 0.2]",
            "give the same run",
        ),
        (
            "[[axis]]\nkey = \"leg.load_n\"\nvalues = [0.5]\n[[axis]]\nkey = \"leg.load_n\"\nvalues = [0.6]",
            "key leg.load_n is given twice",
        ),
        (
            "[set]\n\"leg.load_n\" = 0.5\n[[axis]]\nkey = \"leg.load_n\"\nvalues = [0.6]",
            "key leg.load_n is given twice",
        ),
        (
            "[[axis]]\nkey = \"leg.load_n\"\nvalues = [nan]",
            "a value is not finite",
        ),
        ("[set]\nseed = 7", "give the seeds as `seeds = [...]`"),
        ("seeds = [1, 1]", "seeds: 1 is given twice"),
        (
            "keep = \"recordings\"\n[soil_class]\nclass = \"mars-drift\"\ndraws = 2",
            "keep = \"recordings\" with a [soil_class]",
        ),
        (
            "[set]\n\"soil.id\" = \"mpf-drift\"\n[soil_class]\nclass = \"mars-drift\"\ndraws = 2",
            "key soil.id with a [soil_class]",
        ),
        ("duration_s = 1e9", "unknown field `duration_s`"),
        (
            "[set]\nduration_s = 1e6",
            "steps (duration_s / dt_s) exceed the bound",
        ),
        (
            "[set.leg]\nload_n = 0.5\n[[axis]]\nkey = \"leg.load_n\"\nvalues = [0.6]",
            "key leg.load_n is given twice",
        ),
        (
            "[set.soil]\nid = \"mpf-drift\"\n[soil_class]\nclass = \"mars-drift\"\ndraws = 2",
            "key soil.id with a [soil_class]",
        ),
    ];
    for (k, (extra, expect)) in cases.iter().enumerate() {
        let file = tmp.path().join(format!("bad{k}.toml"));
        std::fs::write(
            &file,
            format!("name = \"bad\"\nbase = \"{}\"\n{extra}\n", base.display()),
        )
        .unwrap();
        let o = cli(&[
            "campaign",
            "run",
            file.to_str().unwrap(),
            "--out",
            tmp.path().join("o").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "case {k}: {err}");
        assert!(err.contains(expect), "case {k}: expected '{expect}' in: {err}");
        assert_eq!(err.lines().count(), 1, "case {k}: {err}");
    }
    let file = small_campaign(tmp.path());
    for shard in ["0/3", "4/3", "a/b", "3"] {
        let o = cli(&[
            "campaign",
            "run",
            file.to_str().unwrap(),
            "--shard",
            shard,
            "--out",
            tmp.path().join("o").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains(&format!("shard = '{shard}': allowed K/N")));
    }
    // The manifest of another campaign is refused, not appended to.
    let out = tmp.path().join("shared");
    run_cli(&[
        "campaign",
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let other = tmp.path().join("other.toml");
    std::fs::write(
        &other,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace("[0.2, 0.5, 0.8]", "[0.3]"),
    )
    .unwrap();
    let o = cli(&[
        "campaign",
        "run",
        other.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is the manifest of campaign 'small'"));
}

/// `[set]` as a table sets its leaves, not the whole section (`[set.sensors]` keeps the base's
/// other sensor settings); an axis that matters for some values of another axis passes in any
/// order of the values (a brake force with a mode axis).
#[test]
fn set_tables_and_conditional_axes() {
    let tmp = temp_dir();
    let base = repo("scenarios/braked_slope.toml");
    let (soils, vehicles) = (SoilDb::builtin(), VehicleDb::builtin());
    let load = |extra: &str| {
        let file = tmp.path().join("c.toml");
        std::fs::write(
            &file,
            format!("name = \"c\"\nbase = \"{}\"\n{extra}\n", base.display()),
        )
        .unwrap();
        Campaign::load(&file, &soils, &vehicles, &NoObservers)
    };
    let table = load("[set.sensors]\nft_force_noise_n = 0.004").unwrap();
    let dotted = load("[set]\n\"sensors.ft_force_noise_n\" = 0.004").unwrap();
    assert_eq!(
        format!("{:?}", table.points[0].sensors),
        format!("{:?}", dotted.points[0].sensors)
    );
    assert_ne!(
        table.points[0].sensors.mocap_noise, 0.0,
        "the base's mocap noise was dropped"
    );
    for modes in ["[\"driven\", \"braked\"]", "[\"braked\", \"driven\"]"] {
        let extra = format!(
            "[set]\n\"carriage.slip\" = 0.5\n[[axis]]\nkey = \"carriage.mode\"\nvalues = {modes}\n[[axis]]\nkey = \"carriage.brake_force_n\"\nvalues = [0.1, 0.2]"
        );
        let c = load(&extra).unwrap_or_else(|e| panic!("{modes}: {e:#}"));
        assert_eq!(c.runs(), 4);
    }
}

/// A point whose testbed cannot be built (the soil's elastic column unstable at dt) is a
/// `stopped` row with the reason, and the campaign goes on with the others; with
/// `keep = "recordings"` no recording is left for it.
#[test]
fn an_unbuildable_point_is_a_stopped_row() {
    let tmp = temp_dir();
    let file = tmp.path().join("c.toml");
    let text = format!(
        "name = \"c\"\nbase = \"{}\"\nkeep = \"recordings\"\n[[axis]]\nkey = \"soil.elastic_modulus_pa_m\"\nvalues = [5e7, 1e12]\n",
        repo("scenarios/driven_level.toml").display()
    );
    std::fs::write(&file, text).unwrap();
    let (soils, vehicles) = (SoilDb::builtin(), VehicleDb::builtin());
    let c = Campaign::load(&file, &soils, &vehicles, &NoObservers).unwrap();
    let done = run_shard(&c, Shard::ALL, tmp.path(), URDF, false, &NoObservers, &|| {}).unwrap();
    assert_eq!(done.rows[0].status, "completed", "{}", done.rows[0].reason);
    assert_eq!(done.rows[1].status, "stopped");
    assert!(
        done.rows[1].reason.contains("soil.elastic_modulus_pa_m"),
        "{}",
        done.rows[1].reason
    );
    assert!(done.rows[1].outputs[output("force_x_n")].is_none());
    assert!(tmp.path().join("runs/run-000000.mcap").exists());
    assert!(!tmp.path().join("runs/run-000001.mcap").exists());
}

// A campaign's digest covers its runs' observers as resolved, not only the scenario's text:
// over a base with an [estimator], the digest changes when the database gives the
// estimator's GO/NO-GO vehicle another mass (nothing else of the runs reads it), and differs
// from the same campaign run without observers. A bad [estimator] is refused at load, naming
// the point and the field.
#[test]
fn the_digest_covers_the_runs_observers() {
    let tmp = temp_dir();
    let file = tmp.path().join("est.toml");
    let text = format!(
        "name = \"est\"\nbase = \"{}\"\n[[axis]]\nkey = \"carriage.slip\"\nvalues = [0.7, 0.9]\n",
        repo("scenarios/estimator_driven.toml").display()
    );
    std::fs::write(&file, &text).unwrap();
    let soils = SoilDb::builtin();
    let vehicles = VehicleDb::builtin();
    let vtext = std::fs::read_to_string(repo("assets/vehicles.toml")).unwrap();
    assert_eq!(vtext.matches("mass_kg = 0.85").count(), 1, "SAFER-1's mass moved");
    let heavier = VehicleDb::parse("v.toml", &vtext.replace("mass_kg = 0.85", "mass_kg = 0.95")).unwrap();
    let digest = |v: &VehicleDb| {
        let online = Online {
            soils: &soils,
            vehicles: v,
        };
        Campaign::load(&file, &soils, v, &online).unwrap().digest
    };
    let plain = Campaign::load(&file, &soils, &vehicles, &NoObservers)
        .unwrap()
        .digest;
    assert_ne!(digest(&vehicles), digest(&heavier));
    assert_ne!(digest(&vehicles), plain);
    assert_eq!(digest(&vehicles), digest(&vehicles));
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, text + "[set]\n\"estimator.slope_deg\" = 95.0\n").unwrap();
    let online = Online {
        soils: &soils,
        vehicles: &vehicles,
    };
    let err = format!(
        "{:#}",
        Campaign::load(&bad, &soils, &vehicles, &online).unwrap_err()
    );
    assert!(
        err.contains("point 0") && err.contains("estimator.slope_deg"),
        "{err}"
    );
}
