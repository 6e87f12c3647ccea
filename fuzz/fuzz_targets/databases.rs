//! The soil and the vehicle databases (the same bytes given to both parsers).
#![no_main]
use libfuzzer_sys::fuzz_target;
use testbed_sim::data::{SoilDb, VehicleDb};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = SoilDb::parse("soils.toml", &text);
    let _ = VehicleDb::parse("vehicles.toml", &text);
});
