//! CLI subcommands (pending).
