//! The `dss-nn` binary from outside: exit codes, messages and written files of `run`,
//! `design`, `sweep` and `merge`, their plots and reports, and clean stops on SIGINT / SIGTERM.

mod cli;
mod cli_interrupt;
mod export_cli;
mod plots_cli;
mod sweep_cli;
