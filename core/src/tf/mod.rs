//! The transfer-function model: what the user edits, before any table is computed.
//!
//! - [`one_d`]: the 1D TF over data values — colour nodes and opacity nodes kept apart as
//!   ParaView/VTK keep them, with vtkPiecewiseFunction's midpoint/sharpness curve, colour
//!   interpolation spaces ([`color_space`]), additive Gaussian opacity primitives ([`gaussian`]),
//!   and rasterization to lookup tables ([`lut`]).
//! - [`colormap`]: the library of named colour maps.
//! - [`two_d`]: the 2D TF over (value, gradient magnitude): Kniss-style widgets, their
//!   rasterization, hit-testing and handles.
//! - [`iso`]: the iso-surface table (value, front colour, back colour).
//! - [`suggest`]: TFs suggested by the data's boundary statistics (Kindlmann & Durkin).
//! - [`balance`]: the 1D TF's features and their opacity balanced by what a frame shows of
//!   them (Correa & Ma's visibility histogram).
//!
//! Positions are data values (the scalar as the volume stores it after rescale), gradient
//! magnitudes are data units per world unit. Colours are floats in [0, 1] meant as VTK means
//! them: display RGB, which the Lab and Diverging interpolations decode with the sRGB curve
//! (as `vtkMath::RGBToLab` does), and which are otherwise used as given — emission in the
//! renderer, interpolation in RGB and HSV.

pub mod balance;
pub mod color_space;
pub mod colormap;
pub mod gaussian;
pub mod iso;
pub mod lut;
pub mod one_d;
pub mod opacity;
pub mod suggest;
pub mod two_d;

pub use color_space::ColorSpace;
pub use gaussian::Gaussian;
pub use iso::{IsoSurface, IsoTable, MAX_ISO_SURFACES};
pub use lut::Lut1d;
pub use one_d::{ColorNode, Tf1d, TfError};
pub use opacity::{MAX_OPACITY, OpacityNode, extinction};
pub use two_d::{Domain2d, Table2d, Tf2d, Tf2dError, Widget2d, WidgetShape};
