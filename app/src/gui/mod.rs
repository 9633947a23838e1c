//! The egui workbench (pending).
