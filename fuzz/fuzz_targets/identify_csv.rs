//! The CSV inputs of `identify`: the same bytes read as a plate-test and as a shear-test
//! table, and every table that parses fitted.
#![no_main]
use libfuzzer_sys::fuzz_target;
use testbed_sim::identify::table::Table;
use testbed_sim::identify::{plate, shear};

fuzz_target!(|data: &[u8]| {
    let Ok(t) = Table::parse("fuzz.csv", data) else {
        return;
    };
    let opt = plate::Options::default();
    if let Ok(trials) = plate::read(&t) {
        let _ = plate::identify(&trials, &opt);
    }
    if let Ok(trials) = shear::read(&t) {
        let _ = shear::identify(&trials, 0.01, &opt);
    }
});
