//! The `dragline` binary run as a process: every command, every shipped model, field-data
//! inputs, exit codes. One binary; `common` runs the command.

mod cli_all_models;
mod cli_basic;
mod cli_dynamics;
mod cli_field_data;
mod cli_runs;
mod common;
mod events;
mod hostile;
mod view;
