//! The subcommands of the `dss-nn` binary.

pub mod compare;
pub mod design;
pub mod interrupt;
pub mod outputs;
pub mod run;
pub mod sweep;
