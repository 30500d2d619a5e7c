//! The `dragline` command-line tool as a library: every subcommand's arguments and its run,
//! and the run layer other front ends share (the Python package, the viewer), so their columns,
//! events and messages are the CLI's by construction.
//!
//! - [`track::compute`] and [`integrate::compute`]: a run as the CLI's table and events, without
//!   printing or writing files; [`track::run_events`]: the events of a tracked run;
//! - [`check::report`]: the `check --json` object;
//! - [`run::assign_inputs`], [`run::require_square`], [`run::start_guess`]: a model's supplied
//!   inputs from any source, and the checks every run makes.
//!
//! Exit codes (see `docs/cli.md`): 0 success; 1 the run stopped (singular configuration, failed
//! solve, non-finite values); 2 usage or model error; 3 an output could not be written; 4 the
//! run stopped at a bound (`--stop-on-bound`).

pub mod args;
pub mod check;
pub mod drawing;
pub mod dynamics;
pub mod eval;
pub mod events;
pub mod expand;
pub mod field_data;
pub mod integrate;
pub mod output;
pub mod plot;
pub mod report;
pub mod run;
pub mod shape;
pub mod solve;
pub mod table;
pub mod track;
pub mod view;

/// A failure with its exit code; the message is printed to stderr.
#[derive(Debug)]
pub struct Failure {
    /// Exit code.
    pub code: u8,
    /// One or more lines for stderr.
    pub message: String,
}

impl Failure {
    /// A usage or model error (exit 2).
    pub fn usage(message: impl Into<String>) -> Self {
        Failure { code: 2, message: message.into() }
    }

    /// A run that could not go on (exit 1).
    pub fn stopped(message: impl Into<String>) -> Self {
        Failure { code: 1, message: message.into() }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.message.trim_end())
    }
}

impl std::error::Error for Failure {}
