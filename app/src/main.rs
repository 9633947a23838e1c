//! `voltf`: the transfer-function workbench (no subcommand) and its CLI (`voltf --help`).

fn main() -> std::process::ExitCode {
    voltf::entry()
}
