//! Placeholder until the owning issue adds its benchmarks.
fn main() {}
