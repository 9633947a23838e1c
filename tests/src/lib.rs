//! Shared helpers for voltf's end-to-end tests: a GPU context that prefers the CPU adapter
//! (lavapipe in CI), paths to the real test data, and the CLI under test.

pub mod atomic;
pub mod cli;
pub mod data;
pub mod gpu;
pub mod snapshot;
