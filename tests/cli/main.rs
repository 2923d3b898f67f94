//! The `dss-nn` binary from outside: exit codes, messages and written files of `run`,
//! `design`, `sweep`, `merge` and `compare`, their plots and reports, clean stops on SIGINT /
//! SIGTERM, resource limits, input sanity, self-describing outputs and resumed sweeps.

mod adaptation_cli;
mod cli;
mod cli_interrupt;
mod component_columns_cli;
mod disk_full_cli;
mod diverged_cli;
mod export_cli;
mod export_fuzz_cli;
mod export_rths_cli;
mod first_scenario_cli;
mod kill_cli;
mod limits_cli;
mod lock_cli;
mod memory_cli;
mod overrides_cli;
mod plots_cli;
mod provenance_cli;
mod resume_cli;
mod rths_day_cli;
mod sanity_cli;
mod sweep_cli;
mod sweep_inputs_cli;
mod sweep_sample_cli;
