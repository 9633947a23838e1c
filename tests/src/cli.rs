//! Running the `voltf` command line under test.
//!
//! The binary is `tests/src/bin/voltf-under-test.rs`, which calls the same `voltf::entry` as
//! `app/src/main.rs`: Cargo only tells a package's own integration tests where its binaries
//! are, hence the one-line twin. Tests get its path with [`voltf_exe!`](crate::voltf_exe).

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

/// Runs `exe ARGS…` and asserts it succeeded, showing its stderr when not.
pub fn run_ok(exe: &str, args: &[&str]) -> Output {
    let out = run(exe, args);
    assert!(
        out.status.success(),
        "voltf {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs `exe ARGS…` and asserts the CLI's error contract: exit code 1, nothing on stdout, and
/// exactly one stderr line, starting `error: ` and containing `must_contain`.
pub fn assert_one_line_error(exe: &str, args: &[&str], must_contain: &str) {
    let out = run(exe, args);
    assert_eq!(
        out.status.code(),
        Some(1),
        "voltf {args:?} should fail with 1: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one line of error, got: {err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    assert!(
        lines[0].contains(must_contain),
        "{err} should name {must_contain}"
    );
    assert!(out.stdout.is_empty());
}

/// A path as the `&str` argument a command line takes (test paths are UTF-8).
pub fn arg(path: &std::path::Path) -> &str {
    path.to_str()
        .unwrap_or_else(|| panic!("{} is not UTF-8", path.display()))
}

/// A file of little-endian `f32`s, as the CLI's raw tables are written.
pub fn read_f32_le(path: &std::path::Path) -> Vec<f32> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(bytes.len() % 4, 0, "{} is not whole f32s", path.display());
    bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}
