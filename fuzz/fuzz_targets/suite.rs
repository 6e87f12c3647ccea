//! A validation suite: parsed, then checked.
#![no_main]
use libfuzzer_sys::fuzz_target;
use testbed_sim::validation::Suite;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = Suite::parse("suite.toml", &text) {
        let _ = s.validate();
    }
});
