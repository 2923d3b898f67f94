//! Atomic output files (helper fills in).
