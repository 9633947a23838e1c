//! `voltf`: the workbench (no subcommand) and its CLI.
fn main() {}
