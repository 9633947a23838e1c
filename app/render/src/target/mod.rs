//! Where frames go: an offscreen target with read-back, or a viewport inside a host's window.

pub mod offscreen;
pub mod viewport_target;
