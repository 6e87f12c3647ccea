//! The testbed's step loop: `scenarios/braked_slope.toml` (3 s simulated at dt = 1 ms), with
//! no recording and with the MCAP recording. Real-time factor = 3 s / the reported time.
//!
//! Run: `cargo bench --bench step_loop`.

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::sim::record::{McapRecorder, NullRecorder, Recorder, RecordingInfo};
use testbed_sim::sim::run::{metadata, run};
use testbed_sim::sim::scenario::Scenario;

const URDF: &str = include_str!("../urdf/testbed.urdf");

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
    group.bench_function("mcap_recording", |b| {
        b.iter(|| {
            let mut rec = McapRecorder::create(&path, &info).unwrap();
            run(&resolved, URDF, 1, &mut rec, &|_| {}, &|| false).unwrap()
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
