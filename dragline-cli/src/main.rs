//! `dragline`: run any `.loop` file from the command line.
//!
//! Exit codes (see `docs/cli.md`): 0 success; 1 the run stopped (singular configuration, failed
//! solve, non-finite values); 2 usage or model error; 3 an output could not be written; 4 the
//! run stopped at a bound (`--stop-on-bound`).

use clap::{Parser, Subcommand};
use dragline_cli::{check, dynamics, eval, expand, integrate, output, report, solve, track, view};
use std::process::ExitCode;

/// Closed-loop rope mechanism kinematics from `.loop` files.
#[derive(Parser, Debug)]
#[command(name = "dragline", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Check a model: summary, warnings, dimensions.
    Check(check::CheckArgs),
    /// Evaluate G, J, G_t, G_tt, J_t and gamma at a configuration.
    Eval(eval::EvalArgs),
    /// Print the generated Rust code or the equations.
    Expand(expand::ExpandArgs),
    /// Solve a consistent configuration (and its velocities and accelerations) at one time.
    Solve(solve::SolveArgs),
    /// Track the motion along a time grid (Newton at every step).
    Track(track::TrackArgs),
    /// Integrate with Baumgarte stabilization.
    Integrate(integrate::IntegrateArgs),
    /// Inverse dynamics along a tracked run: rope tensions, drive and row forces, powers, energies.
    Dynamics(dynamics::DynamicsArgs),
    /// Forward dynamics of a model with free degrees of freedom (Baumgarte-stabilized).
    Simulate(dynamics::SimulateArgs),
    /// Figures and an HTML page of the model's experiments.
    Report(report::ReportArgs),
    /// Write the tracked run as one interactive HTML page (the mechanism moving, plots, events).
    View(view::ViewArgs),
}

fn main() -> ExitCode {
    if let Err(f) = output::standard_streams() {
        eprintln!("{}", f.message);
        return ExitCode::from(f.code);
    }
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Check(a) => check::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Expand(a) => expand::run(a),
        Command::Solve(a) => solve::run(a),
        Command::Track(a) => track::run(a),
        Command::Integrate(a) => integrate::run(a),
        Command::Dynamics(a) => dynamics::run_dynamics(a),
        Command::Simulate(a) => dynamics::run_simulate(a),
        Command::Report(a) => report::run(a),
        Command::View(a) => view::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("{}", f.message.trim_end());
            ExitCode::from(f.code)
        }
    }
}
