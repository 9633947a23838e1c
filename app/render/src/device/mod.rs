//! The device: headless adapters and its health (loss and uncaught errors).

pub mod headless;
pub mod health;

pub use headless::{AdapterPreference, HeadlessGpu, headless_gpu};
