//! The preset library: the built-in presets ([`builtin`]) and the user's own, stored as native
//! preset files in one folder ([`UserLibrary`]).

pub mod builtin;
mod user;

pub use builtin::{BuiltIn, Modality};
pub use user::{UserLibrary, UserPreset, file_stem};
