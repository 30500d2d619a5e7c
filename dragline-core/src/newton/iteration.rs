//! One Newton iteration: the rules [`Newton::solve`] and the tracker's fast path
//! ([`Newton::track_point`]) share. A driver evaluates G and J at an iterate, measures them
//! ([`measure`]) and tests |G|^2 as the step that led there demands ([`Step::tested`],
//! [`decrease_limit`]); [`Iteration::decide`] then gives the [`Verdict`] on the iterate and
//! computes the step from it, and [`Path::took`] records the step the driver takes. What the
//! drivers do with a verdict differs: `Newton::solve` line-searches its Newton steps and turns
//! failures into errors; the fast path takes full steps only and leaves everything else to
//! `Newton::solve`.
//!
//! The rules at an iterate q, with J factored there:
//! - `max |G_i| <= tol_residual`: converged. The polishing correction `-J^-1 G` is computed
//!   unless the path has polished, or q was reached by a step below the step tolerance (or J is
//!   singular): then q is the solution as it is. A correction below the step tolerance
//!   (`|dq_i| <= tol_step (1 + |q_i|)`) is negligible: it is added to q without evaluating there
//!   when it is below `tol_step` in absolute terms too, and left out otherwise (relative to a
//!   huge q a negligible step can be large; a correction that is not finite is noise near a
//!   singular J). A correction that is not negligible is a polishing step, whose |G|^2 must
//!   decrease sufficiently.
//! - above the tolerance, after a step below the step tolerance: converged when the residual is
//!   at the rounding floor of G at q ([`Iteration::rounding_floor`]), else stalled (the step is
//!   below tolerance only relative to a huge q). Both drivers apply this rule, so at a
//!   tolerance below the floor the fast path stops where [`Newton::solve`] would, instead of
//!   stepping on at the floor and handing the point over.
//! - otherwise the Newton step `dq = -J^-1 G`, unless J is singular or the step is not finite.

use super::{NewtonOptions, NewtonStop, ARMIJO_C};
use crate::linalg::{by_size, size, SingularPivot};
use crate::solver::LinearSolver;

#[cfg(doc)]
use super::Newton;

/// The part of the [`Newton`] workspace the verdict on an iterate works in: the factorization of
/// J there and the step from it.
#[derive(Clone, Debug)]
pub(super) struct Iteration {
    /// J factored at the iterate last decided on.
    pub(super) lu: LinearSolver,
    /// The step from that iterate: Newton's step, or the polishing correction.
    pub(super) dq: Vec<f64>,
    /// The linear solver's scratch (and the rounding floor's row sums).
    pub(super) scratch: Vec<f64>,
    /// Where the last failed factorization stopped.
    pub(super) last_singular: Option<SingularPivot>,
}

/// The verdict on an iterate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Verdict {
    /// A solution, reached as `stop` says. `regular`: J is factored there (else J is singular
    /// at the root). `correct`: `dq` holds the negligible polishing correction, to be added to q
    /// without evaluating G there (else q stays as it is, and `dq` is unspecified).
    Converged { stop: NewtonStop, regular: bool, correct: bool },
    /// Within the residual tolerance, with a polishing correction in `dq` that is not
    /// negligible: a polishing step, taken if it decreases |G|^2 sufficiently.
    Polish,
    /// Above the residual tolerance: the Newton step in `dq`, `small` when it is below the step
    /// tolerance (relative to q).
    Step {
        /// Below the step tolerance.
        small: bool,
    },
    /// Above the residual tolerance with J singular: no step.
    Singular(SingularPivot),
    /// Above the residual tolerance, and the Newton step in `dq` is not finite.
    NonFiniteStep,
    /// A step below the step tolerance left the residual above both its tolerance and the
    /// rounding floor: not a solution.
    Stalled,
}

/// The step that led to the current iterate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Step {
    /// None that can be taken back: the start, or the iterate a polishing step was taken back to.
    None,
    /// A Newton step.
    Full,
    /// A Newton step below the step tolerance.
    Small,
    /// A polishing step.
    Polish,
}

impl Step {
    /// Whether |G|^2 at the iterate this step leads to must pass the Armijo test against the
    /// iterate it starts from ([`decrease_limit`]): a polishing step's must (near a singular J
    /// the correction may be noise), a Newton step's when the line search is on, a step below the
    /// step tolerance's need not (at the rounding floor |G|^2 need not decrease).
    #[inline]
    pub(super) fn tested(self, opts: &NewtonOptions) -> bool {
        match self {
            Step::Polish => true,
            Step::Full => opts.line_search,
            Step::Small | Step::None => false,
        }
    }
}

/// How much of its path a driver remembers. The two drivers differed here before they shared
/// this core; the difference in polishing is kept. (A step below the step tolerance ends both:
/// converged, or stalled above the rounding floor.)
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Memory {
    /// [`Newton::solve`]: the whole solve. It polishes once.
    Solve,
    /// The tracker's fast path: the last step only. It forgets a polishing step once a Newton
    /// step follows (and may polish again).
    LastStep,
}

/// What the verdict on an iterate needs to know of the steps before it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Path {
    last: Step,
    /// A polishing step was taken or tried (and remembered): no polishing correction again.
    polished: bool,
    memory: Memory,
}

impl Path {
    /// The path of a solve's first iterate.
    #[inline]
    pub(super) fn start(memory: Memory) -> Path {
        Path { last: Step::None, polished: false, memory }
    }

    /// The step that led to the current iterate.
    #[inline]
    pub(super) fn last(self) -> Step {
        self.last
    }

    /// The path to the iterate that `step` leads to.
    #[inline]
    pub(super) fn took(self, step: Step) -> Path {
        let remembered = self.polished && self.memory == Memory::Solve;
        Path { last: step, polished: remembered || step == Step::Polish, memory: self.memory }
    }

    /// The path back to the iterate before a polishing step that was taken back: that iterate is
    /// the solution as it is.
    #[inline]
    pub(super) fn polish_undone(self) -> Path {
        debug_assert_eq!(self.last, Step::Polish);
        Path { last: Step::None, polished: true, memory: self.memory }
    }

    /// Within tolerance, the iterate is the solution without a polishing correction.
    #[inline]
    fn as_is(self) -> bool {
        self.polished || self.last == Step::Small
    }

    /// How a solve that stops at the iterate without computing a correction there stopped.
    #[inline]
    fn stop(self) -> NewtonStop {
        match self.last {
            Step::Small => NewtonStop::SmallStep,
            Step::None if self.polished => NewtonStop::PolishRejected,
            _ if self.polished => NewtonStop::Polished,
            _ => NewtonStop::Residual,
        }
    }
}

/// The most |G|^2 may be after a step `lambda dq` from an iterate where it is `f`: the Armijo
/// test with `c = ARMIJO_C`, since along the Newton direction `f'(0) = -2 f`.
#[inline]
pub(super) fn decrease_limit(f: f64, lambda: f64) -> f64 {
    (1.0 - 2.0 * ARMIJO_C * lambda) * f
}

impl Iteration {
    /// A workspace for `lu`'s size.
    pub(super) fn new(lu: LinearSolver) -> Iteration {
        let n = lu.n();
        Iteration { lu, dq: vec![0.0; n], scratch: vec![0.0; n], last_singular: None }
    }

    /// The verdict on the iterate `q`, reached by `path`, where G is `g` (with
    /// `max |g_i| = residual`) and J has the values `j`: factors J there, and computes the step
    /// the verdict names into `dq`. The driver has already tested |G|^2 (finite, and decreased as
    /// the step to q demands).
    #[inline(always)]
    pub(super) fn decide(
        &mut self,
        path: Path,
        q: &[f64],
        g: &[f64],
        j: &[f64],
        residual: f64,
        opts: &NewtonOptions,
    ) -> Verdict {
        // J at the iterate is needed both for a step and for what a solution hands out
        let factored = self.lu.factor(j, opts.singular_tol);
        if let Err(p) = factored {
            self.last_singular = Some(p);
        }
        let regular = factored.is_ok();
        if residual <= opts.tol_residual {
            if !regular || path.as_is() {
                return Verdict::Converged { stop: path.stop(), regular, correct: false };
            }
            // The polishing correction costs two triangular solves with the factorization
            // already made, and Newton's quadratic convergence turns a residual just under the
            // tolerance into one at rounding level.
            let step = self.newton_step(g, q, opts.tol_step);
            // A correction below the step tolerance in absolute terms too is added without
            // evaluating G there: its effect on G is the LU's rounding plus a second-order term
            // of size |dq|^2, so q lands at the root's rounding level rather than anywhere
            // within the tolerance, and two implementations of the same G agree on q.
            let stop = NewtonStop::Residual;
            return match step {
                StepSize { relative: true, absolute, .. } => {
                    Verdict::Converged { stop, regular, correct: absolute }
                }
                StepSize { finite: true, .. } => Verdict::Polish,
                // noise near a singular J (NaN and infinities fail the tolerance tests too)
                StepSize { finite: false, .. } => Verdict::Converged { stop, regular, correct: false },
            };
        }
        if path.last == Step::Small {
            return if residual > self.rounding_floor(q, j) {
                Verdict::Stalled
            } else {
                Verdict::Converged { stop: NewtonStop::StepAtFloor, regular, correct: false }
            };
        }
        if let Err(p) = factored {
            return Verdict::Singular(p);
        }
        let step = self.newton_step(g, q, opts.tol_step);
        if !step.finite {
            return Verdict::NonFiniteStep;
        }
        Verdict::Step { small: step.relative }
    }

    /// The Newton step `dq = -J^-1 G` from the factorization of J at q, and its size.
    #[inline(always)]
    fn newton_step(&mut self, g: &[f64], q: &[f64], tol_step: f64) -> StepSize {
        let n = g.len();
        by_size!(n, negate(n, g, &mut self.dq));
        self.lu.solve_in_place(&mut self.dq, &mut self.scratch);
        by_size!(n, step_size(n, &self.dq, q, tol_step))
    }

    /// The residual below which G cannot be resolved at `q` in floating point: a few ulps of
    /// the terms, whose size is about ||J||_inf (1 + max |q_i|), with J's values `j`.
    pub(super) fn rounding_floor(&mut self, q: &[f64], j: &[f64]) -> f64 {
        let n = q.len().max(1);
        let j_inf = match self.lu.pattern() {
            None => j.chunks(n).map(|row| row.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max),
            Some(p) => {
                let rows = &mut self.scratch[..q.len()];
                rows.fill(0.0);
                for (&(i, _), v) in p.iter().zip(j) {
                    rows[i as usize] += v.abs();
                }
                rows.iter().copied().fold(0.0, f64::max)
            }
        };
        let q_inf = max_abs(q);
        FLOOR_ULPS * f64::EPSILON * j_inf * (1.0 + q_inf)
    }
}

/// The rounding floor in rounding errors of G's terms ([`Iteration::rounding_floor`]).
pub(super) const FLOOR_ULPS: f64 = 16.0;

/// How large a step is: below `tol_step (1 + |q_i|)` in every entry (`relative`), below
/// `tol_step` (`absolute`), finite.
#[derive(Clone, Copy, Debug)]
struct StepSize {
    relative: bool,
    absolute: bool,
    finite: bool,
}

/// `max |v_i|` (0 for an empty slice).
fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// `(max |g_i|, |g|^2)` in one pass, with `|g|^2` infinite when g or j has a NaN or
/// infinite entry (checked with one branch: the `&` of the entries' tests reassociates into a
/// short tree, where a sum of `0 * x` would be a chain of dependent additions).
#[inline]
pub(super) fn measure(g: &[f64], j: &[f64]) -> (f64, f64) {
    let n = g.len();
    if j.len() == n * n {
        by_size!(n, measure_sized(n, g, j))
    } else {
        measure_sized::<0>(n, g, j)
    }
}

// The per-iteration vector work at a compile-time size for n <= 6 (see `linalg::by_size`):
// unrolled, without the loop set-up that dominates at n = 3.

/// [`measure`] with J dense n x n when `N > 0`.
#[inline(always)]
fn measure_sized<const N: usize>(n: usize, g: &[f64], j: &[f64]) -> (f64, f64) {
    let n = size::<N>(n);
    let j = if N == 0 { j } else { &j[..N * N] };
    let (mut res, mut f, mut finite) = (0.0f64, 0.0, true);
    for &x in &g[..n] {
        res = res.max(x.abs());
        f += x * x;
        finite &= x.is_finite();
    }
    for &x in j {
        finite &= x.is_finite();
    }
    if finite {
        (res, f)
    } else {
        (res, f64::INFINITY)
    }
}

/// `out = -v`.
#[inline(always)]
fn negate<const N: usize>(n: usize, v: &[f64], out: &mut [f64]) {
    let n = size::<N>(n);
    for (o, x) in out[..n].iter_mut().zip(&v[..n]) {
        *o = -x;
    }
}

/// The [`StepSize`] of `dq` at `q` (one branch, not one per entry).
#[inline(always)]
fn step_size<const N: usize>(n: usize, dq: &[f64], q: &[f64], tol: f64) -> StepSize {
    let n = size::<N>(n);
    let (mut relative, mut absolute, mut finite) = (true, true, true);
    for (d, x) in dq[..n].iter().zip(&q[..n]) {
        relative &= d.abs() <= tol * (1.0 + x.abs());
        absolute &= d.abs() <= tol;
        finite &= d.is_finite();
    }
    StepSize { relative, absolute, finite }
}
