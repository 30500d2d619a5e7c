//! Position analysis: solve G(q, t) = 0 for q at a fixed time by Newton-Raphson.
//!
//! Each iteration solves `J(q) dq = -G(q)` by LU with partial pivoting ([`LinearSolver`]: the
//! small dense LU, or faer's dense or sparse LU for large models, chosen from the size and
//! [`Mechanism::jacobian_pattern`]; J is evaluated by [`Mechanism::residual_jacobian_values`]
//! in the solver's layout, so a patterned model never forms its dense J) and takes
//! `q <- q + lambda dq`, where `lambda` comes from a backtracking (Armijo) line search on
//! `f(q) = |G(q)|^2`: since `dq` is the Newton direction, `f'(0) = -2 f`, and a step is accepted
//! when `f(q + lambda dq) <= (1 - 2 c lambda) f(q)` with `c = 1e-4`. Rejected steps shrink
//! `lambda` by a safeguarded quadratic interpolation (to between 0.1 and 0.5 of itself); a trial
//! point where the model is not finite (e.g. `sqrt` of a negative number past a dead centre)
//! counts as rejected.
//!
//! Convergence ([`NewtonReport::stop`] says which test passed): `max |G_i| <= tol_residual`, or
//! a full Newton step with `|dq_i| <= tol_step (1 + |q_i|)` for every i with the residual at the
//! rounding floor of G at q (`16 eps ||J||_inf (1 + max |q_i|)`: a tolerance that cannot be met
//! in floating point); a small step at a residual above both is not a solution (huge q make the
//! relative step test loose) and gives `NoConvergence`. The step is taken without line search,
//! since at the rounding floor `f` need not decrease. When the residual test passes, the
//! correction `-J^-1 G` at that point is nearly free (J is factored there anyway); if it is not
//! negligible, one *polishing* step is taken, provided it decreases `f` sufficiently, so a
//! residual just under the tolerance becomes one at rounding level (no correction follows a
//! polishing step or a small step). A negligible correction (below the step tolerance, relative
//! and absolute) is added without evaluating there (its effect on G is of rounding size); the
//! reported residual is the one measured just before it. The factorization of J at the final
//! point is kept ([`Newton::lu`]) for the velocity and acceleration solves of
//! [`crate::Kinematics`], and its condition estimate goes into the report (unless
//! [`NewtonOptions::condition`] is off: then [`Newton::condition_estimate`] gives it on demand).
//!
//! Angles listed in [`NewtonOptions::wrap`] are wrapped into `[lo, hi)` after every step.
//!
//! [`Newton::solve`] does not allocate with the small dense backend: every buffer lives in the
//! [`Newton`] workspace, built once per mechanism. (Building an error allocates; errors are off
//! the hot path. The faer backends allocate only when the sparse factors grow.)
//!
//! A one-coordinate example, `x^2 - t = 0`:
//!
//! ```
//! use dragline_core::{Describe, Dims, Mechanism, Newton, NewtonOptions};
//! /// x^2 - t = 0: one coordinate, one constraint.
//! struct Root;
//! impl Describe for Root {
//!     fn coord_name(&self, _: usize) -> &str { "x" }
//!     fn initial_guess(&self, q: &mut [f64]) { q[0] = 1.0 }
//! }
//! impl Mechanism for Root {
//!     fn dims(&self) -> Dims { Dims { n: 1, m: 1, ..Dims::default() } }
//!     fn residual(&self, q: &[f64], t: f64, _: &[[f64; 3]], g: &mut [f64]) { g[0] = q[0] * q[0] - t }
//!     fn jacobian(&self, q: &[f64], _: f64, _: &[[f64; 3]], j: &mut [f64]) { j[0] = 2.0 * q[0] }
//!     fn g_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) { out[0] = -1.0 }
//!     fn g_tt(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) { out[0] = 0.0 }
//!     fn j_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) { out[0] = 0.0 }
//!     fn gamma(&self, _: &[f64], qd: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
//!         out[0] = -2.0 * qd[0] * qd[0]
//!     }
//! }
//!
//! let mut newton = Newton::new(&Root).unwrap();
//! let mut q = [1.0];
//! let report = newton.solve(&Root, &mut q, 2.0, &[], &NewtonOptions::default()).unwrap();
//! assert!((q[0] - 2f64.sqrt()).abs() < 1e-11 && report.iterations <= 5);
//! ```

use crate::error::{Argument, SolveError, ValueKind};
use crate::linalg::{by_size, size, SingularPivot};
use crate::solver::{Backend, BackendChoice, LinearSolver};
use crate::{Dims, Mechanism};
use iteration::{decrease_limit, measure, Iteration, Memory, Path, Step, Verdict};

mod iteration;
mod predicted;
pub(crate) use predicted::TrackPoint;

/// Armijo sufficient-decrease constant.
const ARMIJO_C: f64 = 1e-4;
/// Smallest line-search step before Newton gives up as stalled.
const LAMBDA_MIN: f64 = 1e-10;

/// Tolerances and switches for [`Newton::solve`], built from the defaults with the `with_*`
/// methods:
///
/// ```
/// let opts = dragline_core::NewtonOptions::default().with_tol_residual(1e-12).with_max_iter(20);
/// assert_eq!((opts.tol_residual, opts.max_iter), (1e-12, 20));
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct NewtonOptions {
    /// Converged when `max |G_i| <= tol_residual`.
    pub tol_residual: f64,
    /// A Newton step with `|dq_i| <= tol_step (1 + |q_i|)` for all i is below the step
    /// tolerance: it converges when it leaves `max |G_i|` within `tol_residual` or at the
    /// rounding floor ([`NewtonStop::SmallStep`], [`NewtonStop::StepAtFloor`]); a polishing
    /// correction below it is negligible ([`NewtonStop::Residual`]).
    pub tol_step: f64,
    /// Iteration limit.
    pub max_iter: usize,
    /// Backtracking line search on `|G|^2` (off: always take the full step).
    pub line_search: bool,
    /// Wrap coordinate `index` into `[lo, hi)` after each step: `(index, lo, hi)`.
    pub wrap: Vec<(usize, f64, f64)>,
    /// A pivot below `singular_tol * ||J||_inf` counts as singular.
    pub singular_tol: f64,
    /// Compute J's condition estimate at the solution for [`NewtonReport::cond_estimate`]
    /// (default true). Off, the report's estimate is NaN and [`Newton::condition_estimate`]
    /// computes it when asked: a solve whose caller does not look at it saves the estimate's
    /// triangular solves. (Tracking computes it either way: it tests every point against
    /// [`TrackOptions::cond_limit`](crate::TrackOptions::cond_limit).)
    pub condition: bool,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tol_residual: 1e-10,
            tol_step: 1e-12,
            max_iter: 50,
            line_search: true,
            wrap: Vec::new(),
            singular_tol: 1e-13,
            condition: true,
        }
    }
}

impl NewtonOptions {
    /// These options with the residual tolerance `tol_residual`.
    pub fn with_tol_residual(mut self, tol_residual: f64) -> Self {
        self.tol_residual = tol_residual;
        self
    }

    /// These options with the step tolerance `tol_step`.
    pub fn with_tol_step(mut self, tol_step: f64) -> Self {
        self.tol_step = tol_step;
        self
    }

    /// These options with the iteration limit `max_iter`.
    pub fn with_max_iter(mut self, max_iter: usize) -> Self {
        self.max_iter = max_iter;
        self
    }

    /// These options with the line search on or off.
    pub fn with_line_search(mut self, line_search: bool) -> Self {
        self.line_search = line_search;
        self
    }

    /// These options with the wrapped coordinates `wrap`: `(index, lo, hi)` each.
    pub fn with_wrap(mut self, wrap: Vec<(usize, f64, f64)>) -> Self {
        self.wrap = wrap;
        self
    }

    /// These options with the singular pivot threshold `singular_tol` (relative to
    /// `||J||_inf`).
    pub fn with_singular_tol(mut self, singular_tol: f64) -> Self {
        self.singular_tol = singular_tol;
        self
    }

    /// These options with the condition estimate at the solution computed (`true`, the
    /// default) or left to [`Newton::condition_estimate`] (`false`).
    pub fn with_condition(mut self, condition: bool) -> Self {
        self.condition = condition;
        self
    }

    /// These options with [`NewtonOptions::wrap`] set to [`full_turn_wraps`] of `mech`: the
    /// coordinates whose declared range is one full turn are wrapped into it.
    pub fn with_full_turn_wraps<M: Mechanism + ?Sized>(mut self, mech: &M) -> Self {
        self.wrap = full_turn_wraps(mech);
        self
    }
}

/// The coordinates whose declared range (`coord q in LO .. HI`, [`Describe::coord_range`](crate::Describe::coord_range))
/// spans one full turn, `HI - LO = 2 pi` to rounding, as `(index, LO, HI)` for
/// [`NewtonOptions::wrap`]: angles, which may be wrapped into their range without changing a
/// configuration. A partial range (a rope angle in `-pi/2 .. pi/2`) is a limit, not a period,
/// and is left out.
pub fn full_turn_wraps<M: Mechanism + ?Sized>(mech: &M) -> Vec<(usize, f64, f64)> {
    let turn = std::f64::consts::TAU;
    (0..mech.dims().n)
        .filter_map(|i| {
            let (lo, hi) = mech.coord_range(i)?;
            ((hi - lo - turn).abs() <= 1e-12 * turn).then_some((i, lo, hi))
        })
        .collect()
}

/// Outcome of a converged [`Newton::solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct NewtonReport {
    /// Newton steps taken, a polishing step included (0 when the guess already satisfied the
    /// tolerance).
    pub iterations: usize,
    /// `max |G_i|` at the solution, as measured there (before a negligible correction added
    /// without evaluating G again).
    pub residual: f64,
    /// Cheap 1-norm condition estimate of J at the solution
    /// ([`LinearSolver::condition_estimate_1norm`]);
    /// infinite when J is singular there (a root was found but [`Newton::lu`] is `None`); NaN
    /// when [`NewtonOptions::condition`] is off and J is regular ([`Newton::condition_estimate`]
    /// then gives it).
    pub cond_estimate: f64,
    /// Which convergence test the solve stopped on.
    pub stop: NewtonStop,
}

/// How a converged [`Newton::solve`] stopped ([`NewtonReport::stop`]; the module docs give the
/// rules).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum NewtonStop {
    /// `max |G_i| <= tol_residual`, and the polishing correction there negligible: below the step
    /// tolerance relative to q, and added to q without evaluating G there when it is below
    /// `tol_step` in absolute terms too, else left out (as it is when it is not finite, and not
    /// computed when J is singular there).
    Residual,
    /// `max |G_i| <= tol_residual` after the solve's polishing step (a solve polishes once).
    Polished,
    /// `max |G_i| <= tol_residual`; the polishing correction there was not negligible, but did not
    /// decrease `|G|^2` sufficiently (near a singular J it may be noise), and was not taken.
    PolishRejected,
    /// `max |G_i| <= tol_residual` after a Newton step below the step tolerance (taken without
    /// line search; no polishing step follows it).
    SmallStep,
    /// A Newton step below the step tolerance left `max |G_i|` above `tol_residual` but at the
    /// rounding floor of G at q, `16 eps ||J||_inf (1 + max |q_i|)`: a tolerance that cannot be
    /// met in floating point.
    StepAtFloor,
}

/// Newton-Raphson workspace for one mechanism's sizes: residuals, Jacobians, step, LU.
#[derive(Clone, Debug)]
pub struct Newton {
    n: usize,
    /// The dimensions of the mechanism the workspace was built for.
    dims: Dims,
    g: Vec<f64>,
    /// J in the solver's layout (dense row-major, or the pattern's values).
    j: Vec<f64>,
    g_trial: Vec<f64>,
    j_trial: Vec<f64>,
    q_trial: Vec<f64>,
    /// The factorization of J at the iterate and the step from it.
    iteration: Iteration,
    /// `iteration.lu` holds the factorization of J at the last solution.
    at_solution: bool,
}

impl Newton {
    /// A workspace sized for `mech`, the linear solver chosen by size and pattern
    /// ([`BackendChoice::Auto`]). Fails with [`SolveError::NotSquare`] unless m = n.
    ///
    /// # Errors
    /// [`SolveError::NotSquare`] unless m = n; [`SolveError::Pattern`] for a Jacobian pattern
    /// that does not fit the dimensions.
    pub fn new<M: Mechanism + ?Sized>(mech: &M) -> Result<Self, SolveError> {
        Newton::with_backend(mech, BackendChoice::Auto)
    }

    /// As [`Newton::new`] with the linear solver's backend chosen (or forced) by `choice`.
    /// Fails with [`SolveError::NotSquare`] unless m = n, and with [`SolveError::Pattern`] for a
    /// Jacobian pattern that does not fit the dimensions.
    ///
    /// # Errors
    /// As [`Newton::new`]; [`SolveError::Pattern`] with
    /// [`PatternError::BackendUnavailable`](crate::PatternError::BackendUnavailable) for a
    /// faer backend forced without the `large` feature.
    pub fn with_backend<M: Mechanism + ?Sized>(mech: &M, choice: BackendChoice) -> Result<Self, SolveError> {
        let d = mech.dims();
        if d.m != d.n {
            return Err(SolveError::NotSquare { n: d.n, m: d.m });
        }
        let n = d.n;
        let lu = LinearSolver::for_mechanism(mech, choice)?;
        let len = lu.values_len();
        Ok(Newton {
            n,
            dims: d,
            g: vec![0.0; n],
            j: vec![0.0; len],
            g_trial: vec![0.0; n],
            j_trial: vec![0.0; len],
            q_trial: vec![0.0; n],
            iteration: Iteration::new(lu),
            at_solution: false,
        })
    }

    /// The linear solver's backend.
    pub fn backend(&self) -> Backend {
        self.iteration.lu.backend()
    }

    /// Solves `G(q, t) = 0` starting from `q` (overwritten with the solution; on error it
    /// holds the last iterate). `u` are the supplied inputs at `t`. Allocation-free on success.
    ///
    /// # Errors
    /// [`SolveError::OtherMechanism`] when `mech` is not of the dimensions the workspace was
    /// built for, [`SolveError::Length`] when `q` or `u` does not fit them;
    /// [`SolveError::NonFinite`] for NaN or infinity in q, G, J or a step;
    /// [`SolveError::Singular`] when J has no usable pivot at an iterate;
    /// [`SolveError::NoConvergence`] at the iteration limit or when the line search stalls.
    pub fn solve<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        q: &mut [f64],
        t: f64,
        u: &[[f64; 3]],
        opts: &NewtonOptions,
    ) -> Result<NewtonReport, SolveError> {
        self.at_solution = false;
        self.check(mech, q.len(), u.len())?;
        SolveError::check_finite(mech, t, ValueKind::Q, q)?;
        if !opts.wrap.is_empty() {
            wrap_coordinates(q, &opts.wrap);
        }
        mech.residual_jacobian_values(q, t, u, &mut self.g, &mut self.j);
        let (mut res, mut f) = measure(&self.g, &self.j);
        if !f.is_finite() {
            SolveError::check_finite(mech, t, ValueKind::Residual, &self.g)?;
            SolveError::check_finite_jacobian(mech, t, &self.j, self.iteration.lu.pattern())?;
        }
        let (mut iterations, mut path) = (0, Path::start(Memory::Solve));
        loop {
            let step = match self.iteration.decide(path, q, &self.g, &self.j, res, opts) {
                Verdict::Converged { stop, regular, correct } => {
                    if correct {
                        for (x, d) in q.iter_mut().zip(&self.iteration.dq) {
                            *x += d;
                        }
                        wrap_coordinates(q, &opts.wrap);
                    }
                    return Ok(self.report(iterations, res, regular, stop, opts.condition));
                }
                Verdict::Stalled => return Err(SolveError::NoConvergence { t, iterations, residual: res }),
                Verdict::Polish => {
                    // One polishing step (the path has polished then): taken only when it
                    // decreases |G|^2 sufficiently, since near a singular J the correction may be
                    // noise; else q is the solution as it is.
                    let (f_trial, res_trial) = self.trial_point(mech, q, 1.0, t, u, opts);
                    if f_trial > decrease_limit(f, 1.0) {
                        return Ok(self.report(
                            iterations,
                            res,
                            true,
                            NewtonStop::PolishRejected,
                            opts.condition,
                        ));
                    }
                    self.accept(q);
                    iterations += 1;
                    (res, f) = (res_trial, f_trial);
                    path = path.took(Step::Polish);
                    continue;
                }
                _ if iterations >= opts.max_iter => {
                    return Err(SolveError::NoConvergence { t, iterations, residual: res });
                }
                Verdict::Singular(p) => return Err(self.singular_error(mech, t, Some(p.col), None)),
                Verdict::NonFiniteStep => {
                    let named = SolveError::check_finite(mech, t, ValueKind::Step, &self.iteration.dq);
                    return Err(named.expect_err("a step that is not finite"));
                }
                Verdict::Step { small: true } => Step::Small,
                Verdict::Step { small: false } => Step::Full,
            };
            let tested = step.tested(opts);
            let mut lambda = 1.0;
            let trial = loop {
                let (f_trial, res_trial) = self.trial_point(mech, q, lambda, t, u, opts);
                if !tested {
                    if !f_trial.is_finite() {
                        self.check_trial(mech, t)?;
                    }
                    break (f_trial, res_trial);
                }
                if f_trial <= decrease_limit(f, lambda) {
                    break (f_trial, res_trial);
                }
                // Minimizer of the quadratic through f(0), f'(0) = -2 f and f(lambda),
                // kept within [0.1, 0.5] lambda.
                let next = if f_trial.is_finite() {
                    f * lambda * lambda / (f_trial - f + 2.0 * f * lambda)
                } else {
                    0.1 * lambda
                };
                lambda = next.clamp(0.1 * lambda, 0.5 * lambda);
                if lambda < LAMBDA_MIN {
                    if !f_trial.is_finite() {
                        self.check_trial(mech, t)?;
                    }
                    return Err(SolveError::NoConvergence { t, iterations, residual: res });
                }
            };
            self.accept(q);
            iterations += 1;
            (f, res) = trial;
            path = path.took(step);
        }
    }

    /// Whether `mech` and the lengths of `q` and `u` fit the workspace.
    #[inline]
    pub(crate) fn check<M: Mechanism + ?Sized>(
        &self,
        mech: &M,
        q: usize,
        u: usize,
    ) -> Result<(), SolveError> {
        SolveError::check_mechanism(self.dims, mech)?;
        Argument::Q.check(self.n, q)?;
        Argument::Inputs.check(self.dims.supplied, u)
    }

    /// Evaluates G and J at `q + lambda dq` (wrapped) into the trial buffers; returns
    /// `|G|^2` and `max |G_i|` there ([`measure`]: `|G|^2` is infinite when G or J is not).
    #[inline]
    fn trial_point<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        q: &[f64],
        lambda: f64,
        t: f64,
        u: &[[f64; 3]],
        opts: &NewtonOptions,
    ) -> (f64, f64) {
        let n = self.n;
        by_size!(n, axpy(n, &mut self.q_trial, q, lambda, &self.iteration.dq));
        if !opts.wrap.is_empty() {
            wrap_coordinates(&mut self.q_trial, &opts.wrap);
        }
        mech.residual_jacobian_values(&self.q_trial, t, u, &mut self.g_trial, &mut self.j_trial);
        let (res, f) = measure(&self.g_trial, &self.j_trial);
        (f, res)
    }

    /// The `NonFinite` error of a trial point.
    fn check_trial<M: Mechanism + ?Sized>(&self, mech: &M, t: f64) -> Result<(), SolveError> {
        SolveError::check_finite(mech, t, ValueKind::Residual, &self.g_trial)?;
        SolveError::check_finite_jacobian(mech, t, &self.j_trial, self.iteration.lu.pattern())
    }

    /// Moves to the trial point.
    #[inline]
    fn accept(&mut self, q: &mut [f64]) {
        std::mem::swap(&mut self.g, &mut self.g_trial);
        std::mem::swap(&mut self.j, &mut self.j_trial);
        by_size!(self.n, copy(self.n, q, &self.q_trial));
    }

    /// The report of a converged solve; `regular`: `lu` holds J at the solution; `condition`:
    /// the condition estimate is computed ([`NewtonOptions::condition`]).
    fn report(
        &mut self,
        iterations: usize,
        residual: f64,
        regular: bool,
        stop: NewtonStop,
        condition: bool,
    ) -> NewtonReport {
        self.at_solution = regular;
        let cond_estimate = match (regular, condition) {
            (false, _) => f64::INFINITY,
            (true, true) => self.iteration.lu.condition_estimate_1norm(),
            (true, false) => f64::NAN,
        };
        NewtonReport { iterations, residual, cond_estimate, stop }
    }

    /// J's 1-norm condition estimate at the last solution ([`NewtonReport::cond_estimate`]),
    /// computed now from the kept factorization: `None` unless the last solve succeeded with a
    /// regular J there.
    pub fn condition_estimate(&mut self) -> Option<f64> {
        self.at_solution.then(|| self.iteration.lu.condition_estimate_1norm())
    }

    /// The LU factorization of J at the last solution, when that solve succeeded and J was
    /// regular there.
    pub fn lu(&self) -> Option<&LinearSolver> {
        self.at_solution.then_some(&self.iteration.lu)
    }

    /// The linear solver, whatever state it is in (its layout, pattern and backend).
    pub fn solver(&self) -> &LinearSolver {
        &self.iteration.lu
    }

    /// J at the last evaluated iterate (the solution after a successful solve), in the
    /// solver's layout: row-major n x n, or the values of [`LinearSolver::pattern`]
    /// ([`LinearSolver::to_dense`] scatters them).
    pub fn jacobian(&self) -> &[f64] {
        &self.j
    }

    /// Where the last failed factorization of J stopped (valid when [`Newton::lu`] is `None`
    /// after a solve that reached a root with a singular J).
    pub fn singular_pivot(&self) -> Option<SingularPivot> {
        self.iteration.last_singular
    }

    /// The [`SolveError::Singular`] for J at the last iterate: column `col` (or, if `None`, the
    /// weakest one), the condition number from an SVD up to [`crate::solver::SVD_MAX_N`]
    /// unknowns, above it `cond` if given (an estimate), else infinite.
    pub fn singular_error<M: Mechanism + ?Sized>(
        &self,
        mech: &M,
        t: f64,
        col: Option<usize>,
        cond: Option<f64>,
    ) -> SolveError {
        let col = match col {
            None if self.n > crate::solver::SVD_MAX_N && !self.iteration.lu.is_factored() => {
                self.iteration.last_singular.map(|p| p.col)
            }
            col => col,
        };
        SolveError::singular_values(mech, t, &self.iteration.lu, &self.j, col, cond)
    }

    /// G at the last evaluated iterate.
    pub fn residual(&self) -> &[f64] {
        &self.g
    }

    /// The rounding level of G at `q`: `eps ||J||_inf (1 + max |q_i|)`, about one rounding
    /// error of G's largest terms (J evaluated at q into this workspace's trial buffers; the
    /// last solution's G, J and factorization are kept). A `tol_residual` below it cannot be met
    /// in floating point: points then converge only on the step test at the rounding floor, 16
    /// times this ([`NewtonStop::StepAtFloor`]).
    pub fn rounding_level<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        q: &[f64],
        t: f64,
        u: &[[f64; 3]],
    ) -> f64 {
        assert_eq!(q.len(), self.n, "Newton::rounding_level: q has the wrong length");
        mech.residual_jacobian_values(q, t, u, &mut self.g_trial, &mut self.j_trial);
        self.iteration.rounding_floor(q, &self.j_trial) / iteration::FLOOR_ULPS
    }

    /// The warning that `opts.tol_residual` is below the rounding level of G at (q, t)
    /// ([`Newton::rounding_level`]), if it is.
    pub fn floor_warning<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        q: &[f64],
        t: f64,
        u: &[[f64; 3]],
        opts: &NewtonOptions,
    ) -> Option<FloorWarning> {
        let rounding_level = self.rounding_level(mech, q, t, u);
        let tol_residual = opts.tol_residual;
        (tol_residual < rounding_level).then_some(FloorWarning { tol_residual, rounding_level, t })
    }
}

/// [`NewtonOptions::tol_residual`] is below the rounding level of G where it was checked
/// ([`Newton::floor_warning`]): the residual test cannot be met there, and points converge on
/// the step test at the rounding floor instead ([`NewtonStop::StepAtFloor`]), or not at all.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct FloorWarning {
    /// The tolerance.
    pub tol_residual: f64,
    /// The rounding level of G at the point checked ([`Newton::rounding_level`]).
    pub rounding_level: f64,
    /// The time of the point checked.
    pub t: f64,
}

impl std::fmt::Display for FloorWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "tol_residual = {:e} is below the rounding level {:.1e} of G at t = {}: the residual \
             test cannot be met there, points converge at the rounding floor instead",
            self.tol_residual, self.rounding_level, self.t
        )
    }
}

/// Wraps `x` into `[lo, hi)` by whole periods `hi - lo`.
pub fn wrap_angle(x: f64, lo: f64, hi: f64) -> f64 {
    if x >= lo && x < hi {
        return x;
    }
    let w = lo + (x - lo).rem_euclid(hi - lo);
    if w >= hi {
        lo
    } else {
        w
    }
}

/// `x` moved by whole periods to the representative nearest `reference` (an angle unwrapped
/// across a step from `reference`).
#[inline]
pub(crate) fn nearest_turn(x: f64, reference: f64, period: f64) -> f64 {
    x - period * ((x - reference) / period).round()
}

/// Applies [`wrap_angle`] to every `(index, lo, hi)` of `wrap`.
pub fn wrap_coordinates(q: &mut [f64], wrap: &[(usize, f64, f64)]) {
    for &(i, lo, hi) in wrap {
        q[i] = wrap_angle(q[i], lo, hi);
    }
}

/// `out = v` (inline: `copy_from_slice` calls `memcpy` for a run-time length).
#[inline(always)]
fn copy<const N: usize>(n: usize, out: &mut [f64], v: &[f64]) {
    let n = size::<N>(n);
    out[..n].copy_from_slice(&v[..n]);
}

/// `out = x + a d`.
#[inline(always)]
fn axpy<const N: usize>(n: usize, out: &mut [f64], x: &[f64], a: f64, d: &[f64]) {
    let n = size::<N>(n);
    for ((o, x), d) in out[..n].iter_mut().zip(&x[..n]).zip(&d[..n]) {
        *o = x + a * d;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wraps_into_half_open_ranges() {
        assert_eq!(wrap_angle(0.5, -PI, PI), 0.5);
        assert!((wrap_angle(3.0 * PI + 0.25, -PI, PI) - (-PI + 0.25)).abs() < 1e-12);
        assert!((wrap_angle(-7.0, 0.0, 2.0 * PI) - (-7.0 + 4.0 * PI)).abs() < 1e-12);
        assert_eq!(wrap_angle(PI, -PI, PI), -PI);
        let w = wrap_angle(-1e-18, 0.0, 2.0 * PI);
        assert!((0.0..2.0 * PI).contains(&w));
    }
}
