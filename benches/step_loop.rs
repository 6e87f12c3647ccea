//! The testbed's step loop: `scenarios/braked_slope.toml` (3 s simulated at dt = 1 ms), with
//! no recording, with the on-line soil estimator, and with the MCAP recording, and beside it
//! the floor: the testbed's mechanism
//! alone in rapier (`examples/rapier_chain.rs`), 3 s at dt = 1 ms. Real-time factor = 3 s /
//! the reported time.
//!
//! Run: `cargo bench --bench step_loop`.

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::identify::online::Online;
use testbed_sim::sim::record::{McapRecorder, NullRecorder, Recorder, RecordingInfo};
use testbed_sim::sim::run::{build, metadata, run, run_built};
use testbed_sim::sim::scenario::Scenario;

const URDF: &str = include_str!("../urdf/testbed.urdf");

// The example's `main` is not used here.
#[allow(dead_code)]
#[path = "../examples/rapier_chain.rs"]
mod rapier_chain;

/// The `[estimator]` of `scenarios/estimator_driven.toml`, on braked_slope.
const ESTIMATOR: &str =
    "\n[estimator]\nprior_soil = \"viking-vl1\"\nvehicle = \"safer-1\"\nslope_deg = 10.0\n";

fn step_loop(c: &mut Criterion) {
    let text = std::fs::read_to_string("scenarios/braked_slope.toml").unwrap();
    let resolved = Scenario::parse("braked_slope.toml", &text)
        .unwrap()
        .resolve(&SoilDb::builtin(), &VehicleDb::builtin())
        .unwrap();
    let mut group = c.benchmark_group("braked_slope_3s_dt1ms");
    group.sample_size(10).measurement_time(Duration::from_secs(15));
    group.bench_function("no_recording", |b| {
        b.iter(|| run(&resolved, URDF, 1, &mut NullRecorder, &|_| {}, &|| false).unwrap())
    });
    // The on-line soil estimator in the loop (it reads every sensor, so they are all sampled).
    let estimating = Scenario::parse("braked_slope.toml", &(text.clone() + ESTIMATOR))
        .unwrap()
        .resolve(&SoilDb::builtin(), &VehicleDb::builtin())
        .unwrap();
    let (soils, vehicles) = (SoilDb::builtin(), VehicleDb::builtin());
    let online = Online {
        soils: &soils,
        vehicles: &vehicles,
    };
    group.bench_function("no_recording_with_estimator", |b| {
        b.iter(|| {
            let tb = build(&estimating, URDF).unwrap();
            let mut est = online.estimator(&estimating, &tb).unwrap().unwrap();
            run_built(&estimating, tb, 1, &mut NullRecorder, &mut est, &|_| {}, &|| {
                false
            })
            .unwrap()
        })
    });
    // Every message built, none written: what the recording costs the step loop itself.
    struct BuildOnly;
    impl Recorder for BuildOnly {
        fn record(&mut self, _: &'static str, _: f64, payload: &[u8]) -> anyhow::Result<()> {
            std::hint::black_box(payload);
            Ok(())
        }
        fn finish(&mut self) -> anyhow::Result<()> {
            Ok(())
        }
    }
    group.bench_function("messages_built_not_written", |b| {
        b.iter(|| run(&resolved, URDF, 1, &mut BuildOnly, &|_| {}, &|| false).unwrap())
    });
    let path = std::env::temp_dir().join(format!("testbed-sim-bench-{}.mcap", std::process::id()));
    let info = RecordingInfo {
        scenario: ("braked_slope.toml".into(), text.clone()),
        urdf: ("testbed.urdf".into(), URDF.into()),
        metadata: metadata(&resolved, 1),
    };
    // A new file each time, as a campaign writes them: renaming over an existing file makes
    // ext4 write the new one's blocks out at once (its `auto_da_alloc`), which here cost
    // up to 2 ms more.
    group.bench_function("mcap_recording", |b| {
        b.iter_batched(
            || std::fs::remove_file(&path).ok(),
            |_| {
                let mut rec = McapRecorder::create(&path, &info).unwrap();
                run(&resolved, URDF, 1, &mut rec, &|_| {}, &|| false).unwrap()
            },
            criterion::BatchSize::PerIteration,
        )
    });
    group.bench_function("mechanism_alone_in_rapier", |b| {
        let steps = (rapier_chain::DURATION_S / rapier_chain::DT_S).round() as usize;
        b.iter(|| {
            let mut world = rapier_chain::chain(4);
            for _ in 0..steps {
                world.step();
            }
            world
        })
    });
    group.finish();
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    println!(
        "recording size: {size} bytes for 3 s simulated ({:.1} kB per simulated second)",
        size as f64 / 3e3
    );
    std::fs::remove_file(&path).ok();
}

criterion_group!(steps, step_loop);
criterion_main!(steps);
