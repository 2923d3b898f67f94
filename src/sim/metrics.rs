//! Synchronization metrics (helper fills in).
