//! The subcommands of the `dss-nn` binary.

pub mod design;
pub mod interrupt;
pub mod run;
pub mod sweep;
