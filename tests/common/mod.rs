//! Helpers shared by the integration tests that run the binary as a user would.

use std::process::{Command, Output};

/// Runs `testbed-sim` with `args` and returns its output (exit status, stdout, stderr).
pub fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_testbed-sim"))
        .args(args)
        .output()
        .expect("binary runs")
}
