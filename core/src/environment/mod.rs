//! Light from the whole environment (Engel & Ertl, EG 2002 STAR, §5.3, Figures 24–26): an
//! equirectangular map of the radiance arriving from every direction ([`EnvironmentMap`]),
//! read from a Radiance `.hdr` or PNG file ([`read`]) or built in ([`Builtin`]), and
//! pre-filtered once into a diffuse map looked up with the normal and specular maps looked up
//! with the reflection vector ([`Prefiltered`]), so shading costs a dependent fetch or two.
//!
//! Directions are in the scene's frame: y up, and with the default camera x to the right and
//! z towards the viewer. Column u of a map is the longitude φ = atan2(x, −z) (u = ½ faces −z,
//! u = ¾ faces +x) and row v the polar angle from +y (v = 0 straight up).

pub mod builtin;
pub mod error;
pub mod importance;
pub mod map;
pub mod prefilter;
pub mod read;
pub mod source;

pub use builtin::Builtin;
pub use error::EnvironmentError;
pub use importance::Importance;
pub use map::EnvironmentMap;
pub use prefilter::Prefiltered;
pub use source::EnvironmentSource;
