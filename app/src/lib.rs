//! The voltf application: the egui workbench ([`gui`]) and the command-line subcommands
//! ([`cli`]) over voltf-core (data, TFs, tables) and voltf-render (the GPU renderer).
//! `main.rs` only calls [`entry`].

pub mod cli;
pub mod gui;
pub mod large_image;
pub mod png;

use std::process::ExitCode;

/// Parses the command line and runs the workbench (no subcommand) or a CLI subcommand.
///
/// Errors print as one line on stderr (`error: …`) and give exit code 1; bad arguments give
/// clap's message and exit code 2.
pub fn entry() -> ExitCode {
    use clap::Parser as _;
    let args = match cli::Cli::try_parse() {
        Ok(args) => args,
        Err(e) => {
            // Help and version are not errors.
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match args.command {
        Some(command) => cli::run(command),
        None => open_workbench(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let message = format!("{e:#}").replace('\n', " ");
            #[expect(clippy::print_stderr, reason = "the CLI's one-line error contract")]
            {
                eprintln!("error: {message}");
            }
            ExitCode::from(1)
        }
    }
}

/// Opens the workbench on the command line's volume (the built-in sample without one), with its
/// GPU budget, MiB, and its preset.
fn open_workbench(args: &cli::Cli) -> anyhow::Result<()> {
    let max_texture_bytes = match args.max_texture_mib {
        Some(mib) => {
            anyhow::ensure!(
                mib.is_finite() && mib > 0.0,
                "--max-texture-mib {mib}: needs a positive size"
            );
            Some((mib * 1_048_576.0) as u64)
        }
        None => None,
    };
    // Read before the window opens, so a bad file is the command line's one-line error.
    let preset = match &args.preset {
        Some(path) => Some(args.preset_choice.load(path)?.preset),
        None => None,
    };
    gui::run(gui::Launch {
        volume: args.volume.as_deref().unwrap_or(gui::DEFAULT_VOLUME),
        max_texture_bytes,
        preset,
        labels: args.labels.clone(),
    })
}
