//! The on-line soil estimator in the run loop (issue 15, paper §4): an EKF fed only by the
//! sensors, publishing `/testbed/estimate` and a live GO/NO-GO.
//!
//! The simulated soil is in no database (viking-vl1 with other k_c, k_φ, n and c); the
//! estimator's prior is viking-vl1 with its means deliberately off, so what it ends with
//! must come from the sensors.

mod common;

use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::identify::online::{Estimator, EstimatorSpec, Rig};
use testbed_sim::sim::msgs::{self, SoilEstimate, topic};
use testbed_sim::sim::record::{NullRecorder, Recorder};
use testbed_sim::sim::run::{build, run_built};
use testbed_sim::sim::scenario::{ResolvedScenario, Scenario};

const URDF: &str = include_str!("../urdf/testbed.urdf");

use common::truth::{COHESION, KC, KPHI, N};

fn soils() -> SoilDb {
    SoilDb::parse("soils.toml", &common::truth::soils_toml("est-truth")).unwrap()
}

/// `scenarios/estimator_driven.toml` on the truth soil at `slip`, seed `seed`.
fn scenario(slip: f64, seed: u64) -> ResolvedScenario {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/estimator_driven.toml"
    ))
    .unwrap()
    .replace("id = \"viking-vl1\"", "id = \"est-truth\"")
    .replace("slip = 0.8", &format!("slip = {slip:?}"))
    .replace("seed = 1", &format!("seed = {seed}"));
    Scenario::parse("estimator_driven.toml", &text)
        .unwrap()
        .resolve(&soils(), &VehicleDb::builtin())
        .unwrap()
}

/// Keeps the decoded `/testbed/estimate` messages: (t, values, sigmas, verdict).
#[derive(Default)]
struct Estimates(Vec<(f64, Vec<f64>, Vec<f64>, String, Vec<bool>)>);

impl Recorder for Estimates {
    fn record(&mut self, topic: &'static str, t: f64, payload: &[u8]) -> anyhow::Result<()> {
        if topic == topic::ESTIMATE {
            let m: SoilEstimate = msgs::decode(payload)?;
            assert_eq!(m.names, ["k_eq", "n", "tau_max_pa"]);
            self.0
                .push((t, m.values, m.sigmas, m.verdict.to_string(), m.identified));
        }
        Ok(())
    }
    fn finish(&mut self) -> anyhow::Result<()> {
        Ok(())
    }
}

type Published = Vec<(f64, Vec<f64>, Vec<f64>, String, Vec<bool>)>;

fn estimates(r: &ResolvedScenario, seed: u64) -> Published {
    estimates_with(r, seed, |_| {})
}

/// The estimates of a run of `r` whose `[estimator]`, resolved, is changed by `edit`.
fn estimates_with(r: &ResolvedScenario, seed: u64, edit: impl FnOnce(&mut EstimatorSpec)) -> Published {
    let mut spec = EstimatorSpec::of(r, &soils(), &VehicleDb::builtin())
        .unwrap()
        .unwrap();
    edit(&mut spec);
    let tb = build(r, URDF).unwrap();
    let mut estimator = Estimator::new(spec, Rig::of(r, &tb));
    let mut rec = Estimates::default();
    run_built(r, tb, seed, &mut rec, &mut estimator, &|_| {}, &|| false).unwrap();
    rec.0
}

fn covers(value: f64, sd: f64, truth: f64) -> bool {
    (value - truth).abs() <= 1.959_964 * sd
}

// At slip 0.8 (inside G3's domain), with the scenario's sensor noise (F/T 2 mN, motion
// capture 0.05 mm), over twenty noise seeds: the estimates differ from seed to seed, and the
// last estimate's 95 % intervals contain the truth for k_eq (= kc/b + kphi, b = 10 mm) and n
// from the settle and τ_max (= c + σ_ref tan φ) from the stroke in at least 17 of 20 seeds
// each (binomial at 95 %: P(fewer than 17) = 1.6 %), each far from the prior's mean; the
// relative σ shrinks to under half the prior's; the verdict is UNDECIDED while τ_max is the
// prior's and GO once the stroke pins it. A filter whose load dropped the foot's weight,
// read the body's mass, or estimated the rate with the stiffness (all tried) fails here.
#[test]
fn the_estimate_converges_to_the_soil_that_made_it() {
    let truth = [
        KC / 0.01 + KPHI,
        N,
        COHESION + 0.63 / 1.25e-4 * 18f64.to_radians().tan(),
    ];
    let (mut covered, mut ns, mut z2) = ([0; 3], Vec::new(), [0.0; 3]);
    for seed in 1..=20 {
        let r = scenario(0.8, seed);
        let e = estimates(&r, seed);
        let (first, last) = (&e[0], e.last().unwrap());
        for k in 0..3 {
            covered[k] += covers(last.1[k], last.2[k], truth[k]) as usize;
            z2[k] += ((last.1[k] - truth[k]) / last.2[k]).powi(2) / 20.0;
            let relative = |e: &(f64, Vec<f64>, Vec<f64>, String, Vec<bool>)| e.2[k] / e.1[k];
            assert!(
                relative(last) < 0.5 * relative(first),
                "seed {seed}, parameter {k}: relative σ {:?}",
                (relative(first), relative(last))
            );
        }
        ns.push(last.1[1]);
        assert!(!covers(2.9e6, last.2[0], truth[0]) && !covers(6500.0, last.2[2], truth[2]));
        assert_eq!(first.3, "UNDECIDED", "seed {seed}");
        assert_eq!(last.3, "GO", "seed {seed}");
        assert!(!first.4[2], "seed {seed}: τ_max identified before the stroke");
        assert_eq!(last.4, [true, true, true], "seed {seed}");
    }
    ns.dedup();
    assert_eq!(ns.len(), 20, "the seeds gave equal estimates: {ns:?}");
    assert!(covered.iter().all(|&c| c >= 17), "covered {covered:?} of 20");
    // k_eq and n: not too wide either (mean z² in [0.3, 2]). τ_max's σ is the 5 % model
    // error's floor, wider than its error here (−1.3 %, common to the seeds): conservative.
    assert!(
        z2[..2].iter().all(|&m| (0.3..=2.0).contains(&m)),
        "mean z² {z2:?}"
    );
    assert!(z2[2] < 1.0, "mean z² {z2:?}");
}

// The estimator reads every sensor whether or not the run is recorded: a run with nothing
// kept (NullRecorder, as `run --no-record`) ends with the last estimate the recorded run
// published. An observer that did not ask for the F/T readings would see none and never
// update.
#[test]
fn the_estimate_does_not_depend_on_recording() {
    let r = scenario(0.8, 3);
    let recorded = estimates(&r, 3).pop().unwrap();
    let spec = EstimatorSpec::of(&r, &soils(), &VehicleDb::builtin())
        .unwrap()
        .unwrap();
    let tb = build(&r, URDF).unwrap();
    let mut estimator = Estimator::for_run(spec, &r, &tb);
    run_built(&r, tb, 3, &mut NullRecorder, &mut estimator, &|_| {}, &|| false).unwrap();
    let last = estimator.last().expect("no estimate without a recording");
    assert_eq!(last.values.to_vec(), recorded.1);
    assert_eq!(last.sigmas.to_vec(), recorded.2);
    assert_eq!(last.verdict, recorded.3);
}

// At slip 0.3 (outside G3's domain, where LPTPT is 10–26 % off the emergent soil) the stroke
// does not update τ_max: it keeps the prior's mean and σ, and the verdict stays UNDECIDED.
#[test]
fn tau_max_is_not_estimated_outside_the_validated_domain() {
    let e = estimates(&scenario(0.3, 1), 1);
    let last = e.last().unwrap();
    assert_eq!(last.1[2], 6500.0);
    assert_eq!(last.2[2], 6500.0);
    assert_eq!(last.3, "UNDECIDED");
    assert_eq!(last.4, [true, true, false]);
}

// A parameter left out of `estimator.parameters` is held at the prior's mean with σ 0, and is
// not reported as identified (the prior is not data). Held at the soil's own τ_max, the
// others are identified; held at the prior's (2 × the truth), the stroke's innovations say
// the held value does not describe the data: lack of fit, nothing identified.
#[test]
fn a_held_parameter_is_not_identified() {
    let r = scenario(0.8, 1);
    let tau = COHESION + 0.63 / 1.25e-4 * 18f64.to_radians().tan();
    let last = estimates_with(&r, 1, |s| {
        s.prior_sigma[2] = 0.0;
        s.prior_mean[2] = Some(tau);
    })
    .pop()
    .unwrap();
    assert_eq!((last.1[2], last.2[2]), (tau, 0.0));
    assert_eq!(last.4, [true, true, false]);
    let last = estimates_with(&r, 1, |s| s.prior_sigma[2] = 0.0).pop().unwrap();
    assert_eq!((last.1[2], last.2[2]), (6500.0, 0.0));
    assert_eq!((last.3.as_str(), last.4), ("UNDECIDED", vec![false; 3]));
}

// Bad [estimator] sections: a clear error naming the field, exit 2.
#[test]
fn bad_estimator_sections_are_clear_errors() {
    let dir = common::temp_dir();
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/estimator_driven.toml"
    ))
    .unwrap();
    let cases = [
        (
            "vehicle = \"safer-1\"\nslope",
            "vehicle = \"nope\"\nslope",
            "estimator.vehicle",
        ),
        (
            "prior_soil = \"viking-vl1\"",
            "prior_soil = \"viking-vl1\"\nparameters = [\"k_eq\", \"c\"]",
            "estimator.parameters",
        ),
        ("slope_deg = 30.0", "slope_deg = 95.0", "estimator.slope_deg"),
        ("prior_n = 0.8", "prior_n = -0.8", "estimator.prior_n"),
        (
            "slope_deg = 30.0",
            "slope_deg = 30.0\ngait = \"gallop\"",
            "estimator.gait",
        ),
        (
            "prior_soil = \"viking-vl1\"",
            "prior_soil = \"nope\"",
            "estimator.prior_soil",
        ),
        (
            "slope_deg = 30.0",
            "slope_deg = 30.0\nprior_k_log_sigma = 0.0",
            "estimator.prior_k_log_sigma",
        ),
        // The section's own shape, with the file's line, as the rest of the scenario's.
        (
            "slope_deg = 30.0",
            "slope_deg = \"x\"",
            "bad.toml:49: field slope_deg",
        ),
        (
            "slope_deg = 30.0",
            "slope_deg = 30.0\nbogus = 1",
            "bad.toml:50: unknown field `bogus`",
        ),
    ];
    for (from, to, want) in cases {
        assert!(base.contains(from), "{from}");
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, base.replacen(from, to, 1)).unwrap();
        let o = common::cli(&["run", "--no-record", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{want}: {err}");
        assert!(err.contains(want), "{want}: {err}");
    }
}

/// The last estimate of a run of `scenario(0.8, seed)` whose F/T noise has a part
/// `fraction` proportional to the force, the filter told `told` of it and given the soil's
/// rate coefficient times `rate`.
fn last_estimate(seed: u64, fraction: f64, told: f64, rate: f64) -> testbed_sim::identify::online::Estimate {
    let mut r = scenario(0.8, seed);
    r.sensors.ft_force_noise_fraction = fraction;
    let mut spec = EstimatorSpec::of(&r, &soils(), &VehicleDb::builtin())
        .unwrap()
        .unwrap();
    spec.rate *= rate;
    let tb = build(&r, URDF).unwrap();
    let mut rig = Rig::of(&r, &tb);
    rig.ft_noise_fraction = told;
    let mut estimator = Estimator::new(spec, rig);
    run_built(&r, tb, seed, &mut NullRecorder, &mut estimator, &|_| {}, &|| {
        false
    })
    .unwrap();
    estimator.last().unwrap().clone()
}

/// Over seeds 1..=`seeds` of [`last_estimate`]: how many 95 % intervals hold the truth, per
/// parameter, and how many runs ended in lack of fit.
fn coverage(seeds: u64, fraction: f64, told: f64, rate: f64) -> ([usize; 3], usize) {
    let truth = [
        KC / 0.01 + KPHI,
        N,
        COHESION + 0.63 / 1.25e-4 * 18f64.to_radians().tan(),
    ];
    let (mut covered, mut rejected) = ([0; 3], 0);
    for seed in 1..=seeds {
        let e = last_estimate(seed, fraction, told, rate);
        for k in 0..3 {
            covered[k] += covers(e.values[k], e.sigmas[k], truth[k]) as usize;
        }
        if e.innovations.rejected {
            rejected += 1;
            assert_eq!(
                (e.verdict, e.identified),
                ("UNDECIDED", [false; 3]),
                "seed {seed}"
            );
        }
    }
    (covered, rejected)
}

// Issue 28, item 5: the 95 % intervals on both noise models, 200 seeds each (the scenario's
// 2 mN F/T noise alone, and with 10 % of the force on top, the filter told of it). Measured:
// k_eq / n / τ_max covered 198 / 199 / 200 and 197 / 197 / 200 of 200, no lack of fit; the
// bound, 184 of 200, fails a 95 % interval with P = 2.4 % (τ_max conservatively: its σ is the model
// error's floor). k_eq covered only 179 and 174 while the sole's nodes sheared in the bin
// plane: a sole leaning with its leg sinks along the leg's axis, so it moves over the nodes
// by z tan(lean), and the nodes took that as shear, whose plastic slip excavated them (n −2.7 %
// then, k_eq, extrapolated to z = 1 m, −17 %). They shear in the sole's plane now (issue 26);
// `the_settles_bias_by_lean_and_mechanism` gives what is left.
#[test]
fn the_intervals_cover_on_both_noise_models() {
    for fraction in [0.0, 0.1] {
        let (covered, rejected) = coverage(200, fraction, fraction, 1.0);
        eprintln!("F/T noise fraction {fraction}: covered {covered:?} of 200, {rejected} rejected");
        assert!(
            covered.iter().all(|&c| c >= 184),
            "F/T noise fraction {fraction}: covered {covered:?} of 200"
        );
        assert!(
            rejected <= 10,
            "fraction {fraction}: {rejected} false alarms of 200"
        );
    }
}

// The lack-of-fit test on the innovations (20 seeds each; measured on 40). Under 30 % of the
// force as F/T noise: the filter told of it covers τ_max in 40 of 40 with no lack of fit, and
// one whose variance is taken at the reading rather than at the prediction (weighing low
// readings up) covered it in 26 of 40 (τ_max −8 %); the filter not told of it rejects its own
// model in 38 of 40; one given 10 × the soil's rate coefficient in 40 of 40 (its k_eq
// −68 %). A rejected estimate names no parameter identified and gives no GO.
#[test]
fn the_innovations_reject_a_filter_whose_model_is_wrong() {
    let (covered, rejected) = coverage(20, 0.3, 0.3, 1.0);
    assert!(
        covered[2] >= 18 && rejected <= 2,
        "told: covered {covered:?}, rejected {rejected}"
    );
    let (_, rejected) = coverage(20, 0.3, 0.0, 1.0);
    assert!(rejected >= 16, "not told: rejected {rejected} of 20");
    let (_, rejected) = coverage(20, 0.0, 0.0, 10.0);
    assert!(rejected >= 18, "rate x 10: rejected {rejected} of 20");
}

/// The noise-free run's last estimate of n and k_eq, relative to the truth, with the
/// scenario changed by `edit`.
fn noise_free_bias(edit: impl FnOnce(&mut ResolvedScenario)) -> (f64, f64) {
    let mut r = scenario(0.8, 1);
    r.sensors.ft_force_noise = 1e-9;
    r.sensors.ft_torque_noise = 1e-12;
    r.sensors.pot_noise = 1e-12;
    r.sensors.mocap_noise = 1e-9;
    edit(&mut r);
    let spec = EstimatorSpec::of(&r, &soils(), &VehicleDb::builtin())
        .unwrap()
        .unwrap();
    let tb = build(&r, URDF).unwrap();
    let mut estimator = Estimator::new(spec, Rig::of(&r, &tb));
    run_built(&r, tb, 1, &mut NullRecorder, &mut estimator, &|_| {}, &|| false).unwrap();
    let e = estimator.last().unwrap();
    (e.values[1] / N - 1.0, e.values[0] / (KC / 0.01 + KPHI) - 1.0)
}

// What is left of the settle's bias (`-- --ignored --nocapture the_settles_bias`), noise free:
// n −0.8 / +1.4 / +0.05 / −0.3 % and k_eq −4.4 / +8.3 / −0.4 / −3.3 % at a lean of
// 0 / 3 / 6 / 9°; at 6° with the soil's shear excavation off, n +0.1 % and k_eq +0.1 %; with
// the node spacing halved, n −0.06 %, k_eq −1.1 %. Before the sole sheared in its own plane
// the 6° lean gave n −2.0 %, k_eq −15.4 %. At 3° the excavation is not the cause (off, n
// +1.46 %), nor the shear force's direction (applied in the bin plane, +1.41 %): the old
// +0.4 % there was the excavation's artefact cancelling a residual whose cause is not found.
#[test]
#[ignore]
fn the_settles_bias_by_lean_and_mechanism() {
    for lean in [0.0, 3.0, 6.0, 9.0] {
        let b = noise_free_bias(|r| r.hip.start = -f64::to_radians(lean));
        eprintln!("lean {lean} deg: n {:+.4}, k_eq {:+.4}", b.0, b.1);
    }
    let b = noise_free_bias(|r| r.contact.excavation = 0.0);
    eprintln!("6 deg, no excavation: n {:+.4}, k_eq {:+.4}", b.0, b.1);
    let b = noise_free_bias(|r| {
        r.hip.start = -f64::to_radians(3.0);
        r.contact.excavation = 0.0;
    });
    eprintln!("3 deg, no excavation: n {:+.4}, k_eq {:+.4}", b.0, b.1);
    let b = noise_free_bias(|r| r.contact.node_spacing *= 0.5);
    eprintln!("6 deg, node spacing / 2: n {:+.4}, k_eq {:+.4}", b.0, b.1);
}
