//! Helpers shared by the integration tests that run the binary as a user would.

use std::process::{Command, Output};

/// Runs `testbed-sim` with `args` and returns its output (exit status, stdout, stderr).
pub fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_testbed-sim"))
        .args(args)
        .output()
        .expect("binary runs")
}

/// A fresh temporary directory, removed when the guard drops, also when the test fails.
#[allow(dead_code)] // not every test crate that includes this module writes files
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("testbed-sim-")
        .tempdir()
        .expect("a temporary directory")
}
