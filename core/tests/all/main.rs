//! voltf-core's integration tests, one test binary: the file formats, gradients and
//! histograms, bricks, transfer functions, pre-integration, presets and the OME-Zarr streaming
//! paths, and the suggestion on the real scans. `common` holds the OME-Zarr helpers (a static file server, a writer), `fault_server` a
//! server that misbehaves on purpose, `support` the
//! dense reference of the pre-integration tests. The mutation harness (`tests/hostile.rs`) is
//! its own binary: its counting global allocator would count every other test's allocations.

mod boundary;
mod bricks;
mod channels;
mod common;
mod environment;
mod fault_server;
mod histogram;
mod io_dicom;
mod io_metaimage;
mod io_nifti;
mod io_nrrd;
mod io_raw;
mod labels;
mod library;
mod paraview_colormaps;
mod preint;
mod preint_engine;
mod preint_tf;
mod preset_export;
mod preset_interchange;
mod preset_native;
mod remote;
mod samples;
mod streamed;
mod suggest_real;
mod support;
mod tf1d;
mod tf2d;
mod tiff;
mod vtk;
mod zarr;
