//! The subcommands of the `dss-nn` binary.

pub mod design;
pub mod run;
pub mod sweep;
