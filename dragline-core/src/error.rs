//! Typed errors of the solvers: what failed, where (coordinate or constraint by name) and when.
//!
//! Errors are built off the hot path: they own their names as `String`s and may run an SVD for
//! an exact condition number. The success path of every solver stays allocation-free.

use std::fmt;

use crate::bounds::BoundViolation;
use crate::linalg::singular_summary;
use crate::solver::{LinearSolver, SVD_MAX_N};
use crate::sparse::PatternError;
use crate::{Dims, Mechanism};

/// Which values a [`SolveError::NonFinite`] found NaN or infinity in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ValueKind {
    /// The coordinates q.
    Q,
    /// The velocities qd.
    Qd,
    /// The accelerations qdd.
    Qdd,
    /// A Newton step.
    Step,
    /// The constraint residual G.
    Residual,
    /// The Jacobian J.
    Jacobian,
    /// G_t.
    GT,
    /// J_t.
    JT,
    /// gamma, the acceleration right-hand side.
    Gamma,
    /// A supplied input.
    Input,
    /// The adaptive integrator's local error estimate of q.
    LocalErrorQ,
    /// The adaptive integrator's local error estimate of qd.
    LocalErrorQd,
}

impl ValueKind {
    /// The name messages use: `q`, `qd`, `qdd`, `step`, `residual`, `Jacobian`, `G_t`, `J_t`,
    /// `gamma`, `input`, `local error of q`, `local error of qd`.
    pub fn as_str(self) -> &'static str {
        match self {
            ValueKind::Q => "q",
            ValueKind::Qd => "qd",
            ValueKind::Qdd => "qdd",
            ValueKind::Step => "step",
            ValueKind::Residual => "residual",
            ValueKind::Jacobian => "Jacobian",
            ValueKind::GT => "G_t",
            ValueKind::JT => "J_t",
            ValueKind::Gamma => "gamma",
            ValueKind::Input => "input",
            ValueKind::LocalErrorQ => "local error of q",
            ValueKind::LocalErrorQd => "local error of qd",
        }
    }
}

impl fmt::Display for ValueKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which argument of a solver call had the wrong length ([`SolveError::Length`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Argument {
    /// The coordinates `q` (or a start `q0`; length n).
    Q,
    /// The velocities `qd` (or `qd0`; length n).
    Qd,
    /// The accelerations `qdd` (length n).
    Qdd,
    /// The supplied inputs `u` (one entry per supplied input).
    Inputs,
    /// A position guess (length n).
    Guess,
    /// A trajectory to write into (sized for n coordinates).
    Trajectory,
}

impl Argument {
    /// The argument's name in messages.
    pub fn as_str(self) -> &'static str {
        match self {
            Argument::Q => "q",
            Argument::Qd => "qd",
            Argument::Qdd => "qdd",
            Argument::Inputs => "u",
            Argument::Guess => "guess",
            Argument::Trajectory => "trajectory",
        }
    }

    /// `Err(`[`SolveError::Length`]`)` unless `got == expected`.
    ///
    /// # Errors
    /// [`SolveError::Length`] naming this argument when the lengths differ.
    #[inline]
    pub fn check(self, expected: usize, got: usize) -> Result<(), SolveError> {
        if expected == got {
            Ok(())
        } else {
            Err(SolveError::Length { what: self, expected, got })
        }
    }
}

impl fmt::Display for Argument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A position, velocity or acceleration solve failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    /// The Jacobian has no usable pivot in column `col` (coordinate `coord`).
    #[error("singular Jacobian at t = {t:.4} s (condition estimate {cond:.1e}) in column {coord}")]
    Singular {
        /// Time of the configuration.
        t: f64,
        /// 2-norm condition number of J there (SVD; infinite when exactly singular).
        cond: f64,
        /// 0-based column (coordinate index) where elimination found no pivot.
        col: usize,
        /// Name of that coordinate.
        coord: String,
    },
    /// Newton-Raphson stopped (iteration limit or stalled line search) above the tolerance.
    #[error(
        "Newton did not converge at t = {t:.4} s: max|G| = {residual:.3e} after {iterations} \
         iterations"
    )]
    NoConvergence {
        /// Time of the solve.
        t: f64,
        /// Iterations performed.
        iterations: usize,
        /// Best max|G| reached.
        residual: f64,
    },
    /// NaN or infinity in q, G, J or a right-hand side.
    #[error("non-finite {what} at t = {t:.4} s (entry {index}: {name})")]
    NonFinite {
        /// Time of the evaluation.
        t: f64,
        /// Which quantity.
        what: ValueKind,
        /// Index of the first offending entry (row-major for matrices).
        index: usize,
        /// Its name: the coordinate, the constraint row, or `row/column` for J.
        name: String,
    },
    /// A tracking step's solution does not continue the motion it started from: coordinate
    /// `coord` moved by `moved` between `t_from` and `t`, where the trapezoid rule on the
    /// velocities at both ends gives `expected` (Newton landed on another assembly branch, or
    /// the step is too large for the predictor near a fast motion).
    #[error(
        "the solution jumped in the step of {:.1e} s after t = {t_from:.4} s: {coord} moved by \
         {moved:.3e} where its velocities give {expected:.3e}",
        t - t_from
    )]
    Jump {
        /// The step's start.
        t_from: f64,
        /// The step's end, where the solve converged.
        t: f64,
        /// 0-based index of the coordinate.
        col: usize,
        /// Its name.
        coord: String,
        /// Its displacement over the step (across a wrap: the shorter way round).
        moved: f64,
        /// `h (qd_from + qd_to) / 2`.
        expected: f64,
    },
    /// The mechanism's Jacobian pattern does not fit its dimensions.
    #[error("unusable Jacobian pattern: {0}")]
    Pattern(#[from] PatternError),
    /// The solver needs as many constraints as coordinates.
    #[error(
        "square system needed: {m} constraints for {n} coordinates (use the least-squares \
         solver for non-square systems)"
    )]
    NotSquare {
        /// Coordinates.
        n: usize,
        /// Constraint rows.
        m: usize,
    },
    /// A slice argument's length does not fit the mechanism's dimensions.
    #[error("`{what}` has length {got}, the mechanism needs {expected}")]
    Length {
        /// Which argument.
        what: Argument,
        /// The length the mechanism's dimensions require.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A workspace (`Newton`, `Kinematics`, `Tracker`) was used with a mechanism of other
    /// dimensions than the one it was built for.
    #[error(
        "the workspace was built for a mechanism with n = {}, m = {}, {} supplied inputs, and \
         used with one with n = {}, m = {}, {} supplied inputs",
        built.n, built.m, built.supplied, given.n, given.m, given.supplied
    )]
    OtherMechanism {
        /// The dimensions the workspace was built for.
        built: Dims,
        /// The dimensions of the mechanism it was given.
        given: Dims,
    },
}

impl SolveError {
    /// The time the error refers to, if any.
    pub fn time(&self) -> Option<f64> {
        match self {
            SolveError::Singular { t, .. }
            | SolveError::NoConvergence { t, .. }
            | SolveError::NonFinite { t, .. }
            | SolveError::Jump { t, .. } => Some(*t),
            SolveError::NotSquare { .. }
            | SolveError::Pattern(_)
            | SolveError::Length { .. }
            | SolveError::OtherMechanism { .. } => None,
        }
    }

    /// `Err(`[`SolveError::OtherMechanism`]`)` unless `mech` has the dimensions `built`.
    #[inline]
    pub(crate) fn check_mechanism<M: Mechanism + ?Sized>(built: Dims, mech: &M) -> Result<(), SolveError> {
        let given = mech.dims();
        if given == built {
            Ok(())
        } else {
            Err(SolveError::OtherMechanism { built, given })
        }
    }

    /// A `Singular` error for the row-major n x n Jacobian `j`: the condition number from an
    /// SVD, the column from the failed pivot (or, if `None`, the weakest singular direction).
    pub(crate) fn singular<M: Mechanism + ?Sized>(
        mech: &M,
        t: f64,
        j: &[f64],
        col: Option<usize>,
    ) -> SolveError {
        let n = mech.dims().n;
        let s = singular_summary(j, n, n);
        let col = col.unwrap_or(s.weakest_column);
        SolveError::Singular {
            t,
            cond: if s.cond.is_nan() { f64::INFINITY } else { s.cond },
            col,
            coord: mech.coord_name(col).to_string(),
        }
    }

    /// A `Singular` error for J given by `values` in `lu`'s layout. Up to [`SVD_MAX_N`]
    /// unknowns as [`SolveError::singular`] (an SVD of the dense J); above, no SVD (too slow
    /// for an error path that tracking's bisection may take dozens of times): the condition
    /// number is `cond` (an estimate the caller has) or infinite, and a missing `col` is the
    /// column of the smallest pivot of `lu`'s factorization if it has one.
    pub(crate) fn singular_values<M: Mechanism + ?Sized>(
        mech: &M,
        t: f64,
        lu: &LinearSolver,
        values: &[f64],
        col: Option<usize>,
        cond: Option<f64>,
    ) -> SolveError {
        let n = lu.n();
        if n <= SVD_MAX_N {
            return match lu.pattern() {
                None => SolveError::singular(mech, t, values, col),
                Some(_) => SolveError::singular(mech, t, &lu.dense_matrix(values), col),
            };
        }
        let col = col.unwrap_or_else(|| if lu.is_factored() { lu.min_pivot().1 } else { 0 });
        SolveError::Singular {
            t,
            cond: cond.filter(|c| !c.is_nan()).unwrap_or(f64::INFINITY),
            col,
            coord: mech.coord_name(col).to_string(),
        }
    }

    /// [`SolveError::check_finite`] for J's values in the layout of `pattern` (None: dense
    /// row-major); a bad entry is named by its row and column either way.
    #[inline]
    pub(crate) fn check_finite_jacobian<M: Mechanism + ?Sized>(
        mech: &M,
        t: f64,
        values: &[f64],
        pattern: Option<&[(u32, u32)]>,
    ) -> Result<(), SolveError> {
        match pattern {
            None => SolveError::check_finite(mech, t, ValueKind::Jacobian, values),
            Some(p) => SolveError::check_finite(mech, t, ValueKind::Jacobian, values).map_err(|e| match e {
                SolveError::NonFinite { t, what, index, .. } => {
                    let (r, c) = p.get(index).map_or((0, 0), |&(r, c)| (r as usize, c as usize));
                    let index = r * mech.dims().n + c;
                    SolveError::NonFinite { t, what, index, name: entry_name(mech, what, index) }
                }
                other => other,
            }),
        }
    }

    /// A `NonFinite` error if any entry of `v` is NaN or infinite.
    #[inline]
    pub(crate) fn check_finite<M: Mechanism + ?Sized>(
        mech: &M,
        t: f64,
        what: ValueKind,
        v: &[f64],
    ) -> Result<(), SolveError> {
        if all_finite(v) {
            return Ok(());
        }
        Err(Self::non_finite(mech, t, what, v))
    }

    #[cold]
    #[inline(never)]
    fn non_finite<M: Mechanism + ?Sized>(mech: &M, t: f64, what: ValueKind, v: &[f64]) -> SolveError {
        let index = v.iter().position(|x| !x.is_finite()).unwrap_or(0);
        SolveError::NonFinite { t, what, index, name: entry_name(mech, what, index) }
    }
}

/// Whether every entry is finite: `0 * x` is 0 for a finite x and NaN otherwise, so one
/// well-predicted branch per slice.
#[inline]
pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.iter().fold(0.0, |acc, x| acc + 0.0 * x) == 0.0
}

/// The name of entry `index` of quantity `what` (see [`SolveError::NonFinite`]).
fn entry_name<M: Mechanism + ?Sized>(mech: &M, what: ValueKind, index: usize) -> String {
    let d = mech.dims();
    match what {
        ValueKind::Q | ValueKind::Qd | ValueKind::Qdd | ValueKind::Step => mech.coord_name(index).to_string(),
        ValueKind::Jacobian | ValueKind::JT if d.n > 0 => {
            format!("{} / {}", mech.constraint_name(index / d.n), mech.coord_name(index % d.n))
        }
        ValueKind::Input => mech.input_name(mech.supplied_input(index)).to_string(),
        _ if index < d.m => mech.constraint_name(index).to_string(),
        _ => index.to_string(),
    }
}

/// Why tracking located a singularity (see [`TrackError::Singular`]).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SingularityKind {
    /// No regular solution exists past the located time: the branch folds away (a limit
    /// point, e.g. a dead centre) or J turns singular, so Newton failed.
    BranchLost {
        /// The grid time whose solve failed.
        t_fail: f64,
        /// How it failed there.
        cause: Box<SolveError>,
    },
    /// Newton still converged at the next grid point, but `det J` changed sign there: the
    /// branch passed through a singular configuration. (A condition estimate above the limit
    /// counts as a singular J, hence as [`SingularityKind::BranchLost`].)
    DetSignChange {
        /// The grid time past the singularity.
        t_after: f64,
    },
    /// The start itself is a singular configuration (to within Newton's tolerance), and no
    /// step from it continues the motion: re-solved there with a 100 times tighter residual
    /// tolerance, the condition number of J grows from `cond` to `cond_tight`, as at a double
    /// root, where Newton approaches a singular J only linearly; at a regular start it stays.
    SingularStart {
        /// The condition number at the start as solved.
        cond: f64,
        /// The condition number after the tighter solve.
        cond_tight: f64,
        /// The grid time whose step failed.
        t_fail: f64,
    },
}

impl fmt::Display for SingularityKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SingularityKind::BranchLost { t_fail, cause } => write!(
                f,
                "no regular solution past this time (the solve at t = {t_fail:.4} s failed: \
                 {cause})"
            ),
            SingularityKind::DetSignChange { t_after } => write!(
                f,
                "det(J) changes sign before t = {t_after:.4} s: the branch passes a singular \
                 configuration"
            ),
            SingularityKind::SingularStart { cond, cond_tight, t_fail } => write!(
                f,
                "the start is a singular configuration (solved with a 100 times tighter \
                 tolerance, the condition number grows from {cond:.1e} to {cond_tight:.1e}; at \
                 a regular start it stays), and no step toward t = {t_fail:.4} s continues \
                 from it: start slightly away from it"
            ),
        }
    }
}

/// Why feedforward tracking stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrackError {
    /// A solve failed without a singularity to locate: at the start (no consistent initial
    /// configuration, a non-square model) or on non-finite supplied inputs.
    #[error("tracking stopped: {0}")]
    Solve(#[source] SolveError),
    /// The Jacobian becomes singular: `t` is the last time (to the location tolerance)
    /// where a solution with a regular J exists.
    #[error("singular Jacobian at t = {t:.4} s (condition estimate {cond:.1e}) in column {coord}: {kind}")]
    Singular {
        /// The located time (the last regular one, within the location tolerance).
        t: f64,
        /// 2-norm condition number of J at `t` (SVD).
        cond: f64,
        /// Coordinate with the largest weight in J's weakest singular direction at `t`.
        col: usize,
        /// Its name.
        coord: String,
        /// The final bracket `[regular, singular or past]` around the singularity.
        bracket: (f64, f64),
        /// The configuration at `t`.
        q: Vec<f64>,
        /// Branch lost or det sign change.
        kind: SingularityKind,
    },
    /// The corrector lost the solution between two points, yet J stays regular up to the
    /// located time `t` (its condition does not grow toward it, so no singularity is near):
    /// a jump of the inputs, a step too large for the predictor, or Newton landing on
    /// another assembly branch. A smaller step usually helps.
    #[error(
        "solution lost after t = {t:.4} s with J regular there (condition estimate \
         {cond:.1e}); at t = {t_fail:.4} s {}",
        lost_reason(.cause)
    )]
    Lost {
        /// The last time (to the location tolerance) the solution was followed.
        t: f64,
        /// The grid time whose solve failed or jumped.
        t_fail: f64,
        /// 2-norm condition number of J at `t`.
        cond: f64,
        /// The failed solve, or `None` when Newton converged onto another branch
        /// (`det J` changed sign without a singularity in between).
        #[source]
        cause: Option<Box<SolveError>>,
    },
    /// A bound was violated and [`crate::TrackOptions::stop_on_bound`] is set.
    #[error("tracking stopped: {0}")]
    Bound(BoundViolation),
    /// The time grid is empty or its step is not positive and finite.
    #[error("invalid time grid: t0 = {t0} s, t_end = {t_end} s, dt = {dt} s")]
    Grid {
        /// Start time.
        t0: f64,
        /// End time.
        t_end: f64,
        /// Step.
        dt: f64,
    },
    /// [`crate::Tracker::step`] called before a successful [`crate::Tracker::start`].
    #[error("Tracker::step called before a successful Tracker::start")]
    NotStarted,
}

fn lost_reason(cause: &Option<Box<SolveError>>) -> String {
    match cause {
        Some(e) => format!("the solve failed: {e}"),
        None => "Newton converged onto another branch (det J changed sign)".to_string(),
    }
}

impl TrackError {
    /// The located time of a singularity, if this is one.
    pub fn singular_time(&self) -> Option<f64> {
        match self {
            TrackError::Singular { t, .. } => Some(*t),
            _ => None,
        }
    }
}

/// [`crate::Trajectory::sample`] was asked for a time outside the stored span.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("t = {t} s lies outside the trajectory's span [{start}, {end}] s")]
pub struct SampleError {
    /// Requested time.
    pub t: f64,
    /// First stored time (NaN when empty).
    pub start: f64,
    /// Last stored time (NaN when empty).
    pub end: f64,
}
