//! The first-order system `y' = f(t, y)`, `y = (q, qd)`, that the steppers ([`super::rk4`],
//! [`super::dopri`]) integrate: Baumgarte's stabilized kinematics and the dynamics' augmented
//! equations both implement it, so one RK4 and one Dormand-Prince serve both.

use super::Stats;

/// Why a stepper gave up (each system turns it into its own error type).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum StepStop {
    /// The step cap was reached at time `t` after `steps` steps.
    TooManySteps { t: f64, steps: usize },
    /// The step control asked for a step `h` below the minimum at time `t`.
    StepTooSmall { t: f64, h: f64 },
}

/// A right-hand side with its grid records.
pub(crate) trait System {
    /// The system's error.
    type Error;
    /// The number of coordinates n (the state has 2 n entries).
    fn n(&self) -> usize;
    /// `ydot = f(t, y)`.
    fn eval(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), Self::Error>;
    /// Records the grid point `(t, y)`.
    fn record(&mut self, t: f64, y: &[f64]) -> Result<(), Self::Error>;
    /// Records the grid point `(t, y)` right after [`System::eval`] at the same `t` and `y`
    /// (an RK4 step's first stage), which may reuse what that evaluation computed.
    fn record_evaluated(&mut self, t: f64, y: &[f64]) -> Result<(), Self::Error>;
    /// The error for a non-finite local error norm of the step to `y_new` at time `t`, with
    /// `scaled(i)` the scaled error of entry i.
    fn non_finite_error(&self, t: f64, y_new: &[f64], scaled: impl Fn(usize) -> f64) -> Self::Error;
    /// The error for a stepper that gave up.
    fn stopped(&self, stop: StepStop) -> Self::Error;
    /// The work counters the steppers update.
    fn stats(&mut self) -> &mut Stats;
}
