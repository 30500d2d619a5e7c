//! The initial state of the integration: as given, or consistent (the position by Newton, or
//! the least-squares Newton where that fails; the velocity from J qd = -G_t).

use super::rhs::Rhs;
use super::{BaumgarteError, BaumgarteOptions, Start};
use crate::error::Argument;
use crate::lsq::solve_lsq;
use crate::newton::Newton;
use crate::track::InputSource;
use crate::Mechanism;

/// Writes the state `y = (q, qd)` at `t0` that `start` asks for (a slice of `start` without
/// one entry per coordinate is a [`SolveError::Length`](crate::SolveError::Length)).
pub(super) fn initial_state<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
    rhs: &mut Rhs<'_, M, I>,
    start: Start<'_>,
    t0: f64,
    opts: &BaumgarteOptions,
    y: &mut [f64],
) -> Result<(), BaumgarteError> {
    let (mech, n) = (rhs.mech, rhs.n);
    let (q, qd) = y.split_at_mut(n);
    let guess = match start {
        Start::AsGiven { q0, qd0 } => {
            Argument::Q.check(n, q0.len())?;
            Argument::Qd.check(n, qd0.len())?;
            q.copy_from_slice(q0);
            qd.copy_from_slice(qd0);
            return Ok(());
        }
        Start::ConsistentFrom { guess } => {
            Argument::Guess.check(n, guess.len())?;
            q.copy_from_slice(guess);
            guess.to_vec()
        }
        Start::Consistent => {
            mech.initial_guess(q);
            q.to_vec()
        }
    };
    rhs.inputs_at(t0);
    // Newton reaches further from a poor guess; the least-squares Newton handles what it
    // cannot (rank-deficient sets)
    let newton_ok = Newton::with_backend(mech, opts.backend)
        .and_then(|mut newton| newton.solve(mech, q, t0, &rhs.u, &opts.newton))
        .is_ok();
    if !newton_ok {
        q.copy_from_slice(&guess);
        solve_lsq(mech, q, t0, &rhs.u, &opts.start_lsq)?;
    }
    mech.jacobian_values(q, t0, &rhs.u, &mut rhs.jac);
    mech.g_t(q, t0, &rhs.u, &mut rhs.gt);
    if let Err(e) = rhs.lu.factor(&rhs.jac, opts.singular_tol) {
        return Err(rhs.singular(t0, e.col));
    }
    for (v, g) in qd.iter_mut().zip(&rhs.gt) {
        *v = -g;
    }
    rhs.lu.solve_in_place(qd, &mut rhs.scratch);
    Ok(())
}
