//! Label maps (segmentations): an integer volume naming a structure per voxel, shown with a
//! scalar volume — a CT and its AI segmentation. [`LabelMap`] checks the file's values and puts
//! them on the scalar volume's grid; [`color_table`] reads the names and colours Slicer and
//! ITK-SNAP keep beside a segmentation. A preset's `labels` list ([`crate::preset::LabelStyle`])
//! says how each label is drawn.

pub mod color_table;
mod map;

pub use map::{LabelError, LabelMap, MAX_LABEL};
