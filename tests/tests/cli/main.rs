//! End-to-end runs of the `voltf` binary's subcommands, one module per subcommand group (one
//! test binary, so one link).

mod atomic;
mod balance;
mod general;
mod memory;
mod preintegrate;
mod preset;
mod render;
mod render_channels;
mod render_labels;
mod render_query;
