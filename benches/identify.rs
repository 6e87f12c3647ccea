//! `identify` on the shipped 30-trial plate campaign and the 9-trial shear campaign
//! (issue 15: under a second each), from parsed CSV text to estimates with verdicts; and on
//! testbed recordings, from the MCAP file to the bias-corrected estimates (the re-simulations
//! included): one 3 s recording (`scenarios/braked_slope.toml`), and the five 2.5 s
//! recordings of `scenarios/driven_slip_sweep/`.
//!
//! Run: `cargo bench --bench identify`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::identify::record::RecordMeta;
use testbed_sim::identify::rig::{self, Rig};
use testbed_sim::identify::synthetic::{plate_csv, sample_plate, sample_shear, shear_csv};
use testbed_sim::identify::table::Table;
use testbed_sim::identify::{plate, shear};

fn identify(c: &mut Criterion) {
    let (p, seed) = sample_plate();
    let plate_text = plate_csv(&p, seed);
    let (s, seed) = sample_shear();
    let shear_text = shear_csv(&s, seed);
    let opt = plate::Options::default();
    c.bench_function("identify plate (30 trials)", |b| {
        b.iter(|| {
            let t = Table::parse("plate.csv", plate_text.as_bytes()).unwrap();
            black_box(
                plate::identify(&plate::read(&t).unwrap(), &opt)
                    .unwrap()
                    .parameters,
            )
        })
    });
    c.bench_function("identify shear (9 trials)", |b| {
        b.iter(|| {
            let t = Table::parse("shear.csv", shear_text.as_bytes()).unwrap();
            black_box(
                shear::identify(&shear::read(&t).unwrap(), 0.01, &opt)
                    .unwrap()
                    .parameters,
            )
        })
    });
}

/// Records `scenario` into `dir`; returns the file.
fn record(dir: &std::path::Path, scenario: &str) -> std::path::PathBuf {
    use testbed_sim::sim::record::{McapRecorder, RecordingInfo};
    use testbed_sim::sim::run::{metadata, run, scenario_robot};
    let text = std::fs::read_to_string(scenario).unwrap();
    let r = testbed_sim::sim::scenario::Scenario::parse(scenario, &text)
        .unwrap()
        .resolve(&SoilDb::builtin(), &VehicleDb::builtin())
        .unwrap();
    let urdf = include_str!("../urdf/testbed.urdf");
    let out = dir.join(format!("{}.mcap", r.scenario.name));
    let info = RecordingInfo {
        scenario: ("scenario.toml".into(), text.clone()),
        urdf: (
            "testbed.urdf".into(),
            urdf_rs::write_to_string(&scenario_robot(&r, urdf).unwrap()).unwrap(),
        ),
        metadata: metadata(&r, r.scenario.seed),
    };
    let mut rec = McapRecorder::create(&out, &info).unwrap();
    run(&r, urdf, r.scenario.seed, &mut rec, &|_| {}, &|| false).unwrap();
    out
}

fn identify_recordings(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let (soils, vehicles) = (SoilDb::builtin(), VehicleDb::builtin());
    let one = vec![record(dir.path(), "scenarios/braked_slope.toml")];
    let sweep: Vec<_> = ["01", "03", "05", "07", "09"]
        .iter()
        .map(|i| record(dir.path(), &format!("scenarios/driven_slip_sweep/slip_{i}.toml")))
        .collect();
    let analogue = soils.get("viking-vl1").unwrap();
    let meta = RecordMeta {
        id: "bench".into(),
        name: "bench".into(),
        body: "mars".into(),
        kind: "real".into(),
        class: None,
        confidence: "unverified".into(),
        density: None,
        analogue: Some(analogue),
        accept_lack_of_fit: false,
    };
    let opt = plate::Options::default();
    let mut group = c.benchmark_group("identify_recording");
    group.sample_size(10);
    for (name, files) in [("one 3 s recording", &one), ("five 2.5 s recordings", &sweep)] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let rigs: Vec<Rig> = files
                    .iter()
                    .map(|f| Rig::read(f, &soils, &vehicles).unwrap())
                    .collect();
                black_box(rig::identify(&rigs, &meta, &opt).unwrap())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, identify, identify_recordings);
criterion_main!(benches);
