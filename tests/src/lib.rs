//! Shared helpers for voltf's end-to-end tests.
