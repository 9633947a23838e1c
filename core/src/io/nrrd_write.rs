//! NRRD writer: not yet written.
