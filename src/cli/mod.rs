//! The subcommands of the `dss-nn` binary, one file each (`run`, `design`, `sweep`,
//! `merge`, `compare`), and what they share: the scenario with its `--set` /
//! `--controllers` overrides ([`scenario`]), progress bars ([`progress`]), the provenance
//! files ([`provenance`]), the one write path of every output folder ([`write`]) and the
//! Ctrl-C flag ([`interrupt`]).

pub mod compare;
pub mod design;
pub mod interrupt;
pub mod merge;
pub mod progress;
pub mod provenance;
pub mod run;
pub mod scenario;
pub mod sweep;
pub mod write;
