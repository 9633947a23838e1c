//! The device: headless adapters, the optional features asked of it, and its health (loss and
//! uncaught errors).

pub mod features;
pub mod headless;
pub mod health;

pub use features::optional_features;
pub use headless::{AdapterPreference, HeadlessGpu, headless_gpu};
