//! Histogram benchmarks (pending).
fn main() {}
