//! Gradients by central differences (pending).
