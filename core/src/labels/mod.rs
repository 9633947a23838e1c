//! Label maps (segmentations): an integer volume naming a structure per voxel, shown with a
//! scalar volume — a CT and its AI segmentation. [`LabelMap`] checks the file's values and puts
//! them on the scalar volume's grid; [`color_table`] reads the names and colours Slicer and
//! ITK-SNAP keep beside a segmentation; a [`LabelStyle`] (a preset's `labels` entry) says how a
//! label is drawn.

pub mod color_table;
mod map;
mod style;

pub use map::{LabelError, LabelMap, MAX_LABEL};
pub use style::{LabelStyle, default_label_styles};
