//! The walking rover (issue 27): SAFER-1 walking the wave gait for 2 s simulated at dt = 1 ms
//! (after its 1 s standing start, which is in the measured time too: 3 s in all), on the
//! emergent soil (viking-vl1, Mars gravity) and on the rigid floor, side by side; and the soil
//! stage alone per foot per step is the difference over the foot-steps. Real-time factor = 3 s
//! / the reported time.
//!
//! Run: `cargo bench --bench rover`.

use std::sync::Arc;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::sim::rover::gait::RoverGait;
use testbed_sim::sim::rover::{Floor, RoverConfig, RoverModel, RoverRun};
use testbed_sim::sim::soil_contact::ContactModel;

const MARS: f64 = 3.71;

fn model(floor: Floor) -> Arc<RoverModel> {
    let db = VehicleDb::builtin();
    let record = db.get("safer-1").unwrap();
    let c = RoverConfig::for_rover(record.rover.as_ref().unwrap(), RoverGait::Wave, floor, MARS);
    Arc::new(RoverModel::new(record, c).unwrap())
}

fn walk(model: &Arc<RoverModel>) -> f64 {
    let mut run = RoverRun::new(model.clone());
    for _ in 0..3000 {
        run.step();
    }
    run.body_pose().0.x
}

fn rover(c: &mut Criterion) {
    let db = VehicleDb::builtin();
    let record = db.get("safer-1").unwrap();
    let soil = SoilDb::builtin().get("viking-vl1").unwrap().soil.clone();
    let contact = ContactModel::with_defaults(soil, record.vehicle.leg, MARS, record.vehicle.stepping_angle);
    let (on_soil, rigid) = (model(Floor::Soil(contact)), model(Floor::Rigid { friction: 0.8 }));
    let mut group = c.benchmark_group("safer1_wave_3s_dt1ms");
    group.sample_size(10).measurement_time(Duration::from_secs(20));
    group.bench_function("soil", |b| b.iter(|| walk(&on_soil)));
    group.bench_function("rigid_floor", |b| b.iter(|| walk(&rigid)));
    group.finish();
}

criterion_group!(benches, rover);
criterion_main!(benches);
