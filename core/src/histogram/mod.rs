//! 1D and 2D histograms (pending).
