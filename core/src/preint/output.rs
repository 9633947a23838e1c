//! (being written) GPU output formats.
