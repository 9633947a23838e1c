//! What the subcommands share: the one-line stderr note, the preset-format parser, the
//! pre-integrated table of a preset and the stdout result line.

/// Parses a `--from`/`--to` preset format name.
pub fn parse_preset_format(name: &str) -> Result<voltf_core::preset::PresetFormat, String> {
    use voltf_core::preset::PresetFormat;
    PresetFormat::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = PresetFormat::ALL.iter().map(|f| f.name()).collect();
        format!(
            "unknown preset format {name:?}; one of {}",
            names.join(", ")
        )
    })
}

/// A note on stderr, one line, so stdout stays the result: `note: PATH: TEXT`.
pub fn note(path: &std::path::Path, text: &str) {
    #[expect(
        clippy::print_stderr,
        reason = "notes say what was dropped or approximated"
    )]
    {
        eprintln!("note: {}: {text}", path.display());
    }
}

/// The pre-integrated table of `tf` and `iso` (preset `name` of file `path`), the error naming
/// both.
pub fn preintegrate_preset(
    path: &std::path::Path,
    name: &str,
    tf: &voltf_core::tf::Tf1d,
    iso: &[voltf_core::tf::IsoSurface],
    params: &voltf_core::preint::PreintParams,
    progress: &voltf_core::Progress,
) -> anyhow::Result<voltf_core::preint::PreintTable> {
    use anyhow::Context as _;
    voltf_core::preint::preintegrate_tf(tf, iso, params, progress)
        .with_context(|| format!("{}: cannot pre-integrate preset {name:?}", path.display()))
}

/// Prints one line of output on stdout (the CLI's results go there, errors to stderr).
pub fn print_line(text: &str) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    // A closed pipe (e.g. `| head`) is not worth an error message.
    let _ = writeln!(out, "{text}");
}
