//! Rates of the analytic model: one full leg evaluation, and a sweep over slip × sinkage.
//!
//! Run: `cargo bench --bench leg_evaluation`. Criterion reports time per iteration; the
//! sweep's throughput is reported in elements (leg evaluations) per second, through
//! `evaluate_leg` (the reference) and through the prepared `LegModel`.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::terramech::{
    Conditions, Gait, LegModel, LegState, ModelOptions, evaluate_leg, gravity, predict,
};

fn benches(c: &mut Criterion) {
    let soils = SoilDb::builtin();
    let vehicles = VehicleDb::builtin();
    let soil = soils.get("viking-vl1").unwrap().soil.clone();
    let vehicle = vehicles.get("safer-1").unwrap().vehicle.clone();
    let options = ModelOptions::default();

    // One leg: Ho, Fd with its failure-angle optimisation, Fa, Ff, plus sinkage.
    let cond = Conditions {
        gravity: gravity::MARS,
        gait: Gait::Wave,
        slip: 0.6,
        sinkage: None,
        stepping_angle: 90f64.to_radians(),
        slope: 0.0,
        surcharge: 0.0,
    };
    c.bench_function("predict/one_leg_with_sinkage", |b| {
        b.iter(|| predict(black_box(&vehicle), black_box(&soil), black_box(&cond), &options).unwrap())
    });

    // A 101 × 101 slip × sinkage sweep of the leg evaluation.
    let mut group = c.benchmark_group("sweep");
    group.throughput(Throughput::Elements(101 * 101));
    group.bench_function("slip_x_sinkage_101x101", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for i in 0..=100 {
                for k in 0..=100 {
                    let state = LegState {
                        gravity: gravity::MARS,
                        load: 0.63,
                        slip: i as f64 / 100.0,
                        sinkage: k as f64 * 2e-4,
                        stepping_angle: std::f64::consts::FRAC_PI_2,
                        surcharge: 0.0,
                    };
                    acc += evaluate_leg(&soil, &vehicle.leg, black_box(&state), &options)
                        .unwrap()
                        .forces
                        .total();
                }
            }
            acc
        })
    });

    // The same sweep through the prepared model (constants once, β* in closed form).
    let model = LegModel::new(
        &soil,
        &vehicle.leg,
        gravity::MARS,
        std::f64::consts::FRAC_PI_2,
        &options,
    )
    .unwrap();
    group.bench_function("prepared_slip_x_sinkage_101x101", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for i in 0..=100 {
                for k in 0..=100 {
                    acc += black_box(&model)
                        .forces(0.63, i as f64 / 100.0, k as f64 * 2e-4, 0.0)
                        .total();
                }
            }
            acc
        })
    });
    group.finish();
}

criterion_group!(leg, benches);
criterion_main!(leg);
