//! The device: headless adapters, its health (loss and uncaught errors) and the context that
//! shares its uploads between renderers.

pub mod context;
pub mod headless;
pub mod health;

pub use headless::{AdapterPreference, HeadlessGpu, headless_gpu};
