//! (being written) The table engine.
