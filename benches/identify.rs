//! `identify` on the shipped 30-trial plate campaign and the 9-trial shear campaign
//! (issue 15: under a second each), from parsed CSV text to estimates with verdicts.
//!
//! Run: `cargo bench --bench identify`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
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

criterion_group!(benches, identify);
criterion_main!(benches);
