//! The workbench's read-mostly panels: the volume's metadata and histograms, the undo history,
//! the help, and the preset files (open, save, import, export).

pub mod help;
pub mod histogram_1d;
pub mod histogram_2d;
pub mod history;
pub mod info;
pub mod preset_files;
