//! Running the `voltf` command line under test.

use std::process::{Command, Output};

/// The CLI binary under test: `tests/src/bin/voltf-under-test.rs`, which calls the same
/// `voltf::entry` as `app/src/main.rs` (Cargo only exposes a binary's path to tests of its own
/// package, hence the one-line twin).
pub fn voltf_exe() -> &'static str {
    env!("CARGO_BIN_EXE_voltf-under-test")
}

/// Runs `voltf ARGS…` and returns its output.
pub fn run_voltf(args: &[&str]) -> Output {
    Command::new(voltf_exe())
        .args(args)
        .output()
        .expect("cannot start the voltf binary")
}
