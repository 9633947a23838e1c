//! Running the `voltf` command line under test.
//!
//! The binary is `tests/src/bin/voltf-under-test.rs`, which calls the same `voltf::entry` as
//! `app/src/main.rs`: Cargo only tells a package's own integration tests where its binaries
//! are, hence the one-line twin. Tests get its path with [`voltf_exe!`].

use std::process::{Command, Output};

/// The path of the CLI binary under test (expands to `env!` inside the integration test).
#[macro_export]
macro_rules! voltf_exe {
    () => {
        env!("CARGO_BIN_EXE_voltf-under-test")
    };
}

/// Runs `exe ARGS…` and returns its output.
pub fn run(exe: &str, args: &[&str]) -> Output {
    Command::new(exe)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot start {exe}: {e}"))
}
