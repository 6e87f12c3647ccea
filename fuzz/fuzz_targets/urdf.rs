//! The URDF: parsed and built into the testbed's constant model.
#![no_main]
use libfuzzer_sys::fuzz_target;
use testbed_sim::sim::testbed::{TestbedConfig, TestbedModel};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = TestbedModel::from_urdf_str("fuzz.urdf", &text, TestbedConfig::default());
});
