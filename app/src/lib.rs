//! The voltf application: CLI subcommands and the egui workbench.

pub mod cli;
pub mod gui;
