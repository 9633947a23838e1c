//! The `voltf` CLI for the end-to-end tests: the same entry point as `app/src/main.rs`.

fn main() -> std::process::ExitCode {
    voltf::entry()
}
