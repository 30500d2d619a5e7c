//! Bounds along a step, with each crossing located again on solved points.

use super::corrector::{Corrector, State};
use super::{InputSource, Tracker};
use crate::bounds::BoundMonitor;
use crate::Mechanism;

impl Tracker {
    /// After a step failed and [`Tracker::locate`] found the last regular point `lo` past
    /// `cur`: the bounds between the two, so a limit crossed just before a singularity is
    /// reported with it. (`cur` stays the last accepted point.)
    pub(super) fn check_bounds_to_located<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
    ) {
        if self.corrector.opts.check_bounds && self.lo.t > self.cur.t {
            let (corrector, bounds) = (&mut self.corrector, &mut self.bounds);
            check_bounds_step(corrector, bounds, mech, inputs, &self.cur, &self.lo, &mut self.trial);
        }
    }
}

/// The bounds along the step from the solved point `a` to the solved point `b`
/// ([`BoundMonitor::check_step`]), each crossing (a bound leaving its limits or holding again)
/// located again on points solved from `a` into `scratch` ([`relocate_crossings`]). Returns
/// how many violations are new.
#[inline]
pub(super) fn check_bounds_step<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
    corrector: &mut Corrector,
    bounds: &mut BoundMonitor,
    mech: &M,
    inputs: &mut I,
    a: &State,
    b: &State,
    scratch: &mut State,
) -> usize {
    let (wrap, tol) = (&corrector.opts.newton.wrap, corrector.opts.locate_tol);
    let new = bounds.check_step(mech, inputs, &mut corrector.u, a.knot(), b.knot(), wrap, tol);
    if bounds.crossed() {
        relocate_crossings(corrector, bounds, mech, inputs, a, b.t, scratch);
    }
    new
}

/// [`BoundMonitor::relocate_on_solutions`] for the crossings of the last check, between the
/// solved point `a` and time `t_b`. (Out of line: a crossing is rare, a step is not.)
#[cold]
#[inline(never)]
fn relocate_crossings<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
    corrector: &mut Corrector,
    bounds: &mut BoundMonitor,
    mech: &M,
    inputs: &mut I,
    a: &State,
    t_b: f64,
    scratch: &mut State,
) {
    let tol = corrector.opts.locate_tol;
    bounds.relocate_on_solutions(a.t, t_b, tol, |t, out| {
        let solved = corrector.attempt(mech, inputs, a, None, scratch, t).is_ok();
        if solved {
            mech.bound_values(&scratch.q, t, &corrector.u, out);
        }
        solved
    });
}
