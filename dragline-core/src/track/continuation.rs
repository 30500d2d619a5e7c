//! Whether a step continues the motion, and the substeps that follow a fast one.

use super::corrector::State;
use super::{InputSource, Tracker};
use crate::error::SolveError;
use crate::linalg::{by_size, size};
use crate::newton::nearest_turn;
use crate::Mechanism;

/// Displacements below `JUMP_FLOOR (1 + |q_i|)` never count as a jump (Newton's solution
/// noise, a coordinate at rest).
const JUMP_FLOOR: f64 = 1e-6;

/// Substep attempts within one grid step before the step counts as failed.
const MAX_SUBSTEP_ATTEMPTS: usize = 400;

/// Whether the solved point `b` continues the motion from the solved point `a`: for every
/// coordinate, the displacement `d` agrees with the trapezoid rule `e = h (qd_a + qd_b) / 2` to
/// half the motion's scale, `|d - e| <= max(|d|, h max(|qd_a|, |qd_b|)) / 2` (or within
/// [`JUMP_FLOOR`]). A smooth motion passes at any step up to about 2 radians of phase per
/// step (for q = sin(w t): `1 - x / tan x` with `x = w h / 2`), and so does a power-law start
/// from rest, `q = t^k`, at every step size (`1/2 - 1/k`); Newton landing on another branch
/// (`d` far from `e`) or a velocity spike between the points does not. Wrapped angles are
/// compared the shorter way round by [`jump_error`], which confirms a failure here.
#[inline]
pub(super) fn continues(a: &State, b: &State) -> bool {
    by_size!(a.q.len(), continues_sized(a, b))
}

/// [`continues`] at a compile-time size (`N = 0`: the run-time one), with plain comparisons
/// for the maxima (`f64::max`'s NaN handling costs a branch each; a NaN fails the test anyway).
#[inline(always)]
fn continues_sized<const N: usize>(a: &State, b: &State) -> bool {
    let n = size::<N>(a.q.len());
    let (h, (qa, qda, qb, qdb)) = (b.t - a.t, (&a.q[..n], &a.qd[..n], &b.q[..n], &b.qd[..n]));
    let mut ok = true;
    for i in 0..n {
        let (mismatch, allowed) = trapezoid_test(qb[i] - qa[i], qda[i], qdb[i], qb[i], h);
        ok &= mismatch <= allowed;
    }
    ok
}

/// One coordinate's test of [`continues`] over a step of length `h`: how far its displacement
/// `d` is from the trapezoid rule on the end velocities `qd_a`, `qd_b`, and how far it may be
/// (`q_b` is its value at the end, for the floor).
#[inline(always)]
fn trapezoid_test(d: f64, qd_a: f64, qd_b: f64, q_b: f64, h: f64) -> (f64, f64) {
    let mismatch = (d - 0.5 * h * (qd_a + qd_b)).abs();
    let (va, vb, moved) = (qd_a.abs(), qd_b.abs(), d.abs());
    let swept = h.abs() * if va > vb { va } else { vb };
    let scale = if moved > swept { moved } else { swept };
    (mismatch, 0.5 * scale + JUMP_FLOOR * (1.0 + q_b.abs()))
}

/// The [`SolveError::Jump`] for a step that [`continues`] rejected, naming the coordinate
/// that disagrees most; `None` when the step only crossed the wrap of an angle (taken the
/// shorter way round, its displacement continues the motion).
#[cold]
#[inline(never)]
pub(super) fn jump_error<M: Mechanism + ?Sized>(
    mech: &M,
    a: &State,
    b: &State,
    wrap: &[(usize, f64, f64)],
) -> Option<SolveError> {
    let h = b.t - a.t;
    let mut worst: Option<(f64, usize, f64)> = None;
    for i in 0..a.q.len() {
        let q_b = match wrap.iter().find(|w| w.0 == i) {
            Some(&(_, lo, hi)) => nearest_turn(b.q[i], a.q[i], hi - lo),
            None => b.q[i],
        };
        let d = q_b - a.q[i];
        let (mismatch, allowed) = trapezoid_test(d, a.qd[i], b.qd[i], b.q[i], h);
        // a NaN disagrees most
        let excess = if mismatch.is_nan() { f64::INFINITY } else { mismatch - allowed };
        if excess > 0.0 && worst.is_none_or(|w| excess > w.0) {
            worst = Some((excess, i, d));
        }
    }
    worst.map(|(_, col, moved)| SolveError::Jump {
        t_from: a.t,
        t: b.t,
        col,
        coord: mech.coord_name(col).to_string(),
        moved,
        expected: 0.5 * h * (a.qd[col] + b.qd[col]),
    })
}

impl Tracker {
    /// When the step from `cur` to `t` failed with `first`: the same interval in substeps
    /// (halved on each failure, doubled after each success, from half the step), the result
    /// in `trial`. A fast motion between two grid points (near a dead centre, where the
    /// velocity grows like `1/sqrt(t* - t)`) is then followed instead of jumped over. Fails with
    /// the last substep's error when a substep below `locate_tol` or more than
    /// [`MAX_SUBSTEP_ATTEMPTS`] would be needed.
    #[cold]
    #[inline(never)]
    pub(super) fn substeps<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
        t: f64,
        first: SolveError,
    ) -> Result<(), SolveError> {
        let h_min = self.corrector.opts.locate_tol;
        let (mut h, mut last, mut iterations) = (0.5 * (t - self.cur.t), first, 0);
        self.lo.copy_from(&self.cur);
        for _ in 0..MAX_SUBSTEP_ATTEMPTS {
            if h < h_min {
                break;
            }
            // the last substep ends on t exactly
            let t_sub = if t - self.lo.t <= h + 0.5 * h_min { t } else { self.lo.t + h };
            match self.corrector.attempt(mech, inputs, &self.lo, None, &mut self.trial, t_sub) {
                Ok(()) if t_sub == t => {
                    // the point reports the Newton iterations of all its substeps
                    self.trial.iterations += iterations;
                    return Ok(());
                }
                Ok(()) => {
                    iterations += self.trial.iterations;
                    std::mem::swap(&mut self.lo, &mut self.trial);
                    h *= 2.0;
                }
                Err(e) => {
                    last = e;
                    h *= 0.5;
                }
            }
        }
        Err(last)
    }
}
