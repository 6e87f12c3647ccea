//! A scenario file: parsed, then resolved against the built-in databases.
#![no_main]
use libfuzzer_sys::fuzz_target;
use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::identify::online::EstimatorSpec;
use testbed_sim::sim::scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = Scenario::parse("fuzz.toml", &text) {
        // Its [estimator] too, as `run` resolves it.
        if let Ok(r) = s.resolve(&SoilDb::builtin(), &VehicleDb::builtin()) {
            let _ = EstimatorSpec::of(&r, &SoilDb::builtin(), &VehicleDb::builtin());
        }
    }
});
