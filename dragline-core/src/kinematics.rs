//! Velocity and acceleration analysis at a solved configuration.
//!
//! Differentiating `G(q(t), t) = 0` once and twice in time (the paper's Eqs. (10), (11)):
//!
//! ```text
//! J qd  = -G_t
//! J qdd = gamma = -(d(J qd)/dq) qd - 2 J_t qd - G_tt
//! ```
//!
//! Both systems share the matrix J(q, t), so [`Kinematics::velocity_acceleration`] factors it
//! once; [`Kinematics::velocity_acceleration_with`] reuses a factorization already at hand
//! (the one [`crate::Newton`] leaves at its solution). J is evaluated by
//! [`Mechanism::jacobian_values`] in the layout of the [`LinearSolver`] (dense, or the pattern's
//! values for large patterned models). Everything is allocation-free after [`Kinematics::new`]
//! with the small dense backend; a singular J gives [`SolveError::Singular`] naming the column.

use crate::error::{Argument, SolveError, ValueKind};
use crate::solver::{BackendChoice, LinearSolver};
use crate::{Dims, Mechanism};

/// Workspace for velocity and acceleration solves of one mechanism.
#[derive(Clone, Debug)]
pub struct Kinematics {
    n: usize,
    /// The dimensions of the mechanism the workspace was built for.
    dims: Dims,
    /// J in the solver's layout.
    j: Vec<f64>,
    lu: LinearSolver,
    scratch: Vec<f64>,
    singular_tol: f64,
}

/// Result of a solve that factored J itself.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct KinematicsReport {
    /// Cheap 1-norm condition estimate of J ([`LinearSolver::condition_estimate_1norm`]).
    pub cond_estimate: f64,
    /// `det J`, whose sign tells the assembly branch (a product of n pivots: for large systems
    /// it may overflow or underflow, but keeps its sign).
    pub determinant: f64,
}

impl Kinematics {
    /// A workspace sized for `mech`.
    ///
    /// # Errors
    /// [`SolveError::NotSquare`] unless m = n; [`SolveError::Pattern`] for a Jacobian pattern
    /// that does not fit the dimensions.
    pub fn new<M: Mechanism + ?Sized>(mech: &M) -> Result<Self, SolveError> {
        Kinematics::with_backend(mech, BackendChoice::Auto)
    }

    /// As [`Kinematics::new`] with the linear solver's backend chosen by `choice`.
    ///
    /// # Errors
    /// As [`Kinematics::new`].
    pub fn with_backend<M: Mechanism + ?Sized>(mech: &M, choice: BackendChoice) -> Result<Self, SolveError> {
        let d = mech.dims();
        if d.m != d.n {
            return Err(SolveError::NotSquare { n: d.n, m: d.m });
        }
        let lu = LinearSolver::for_mechanism(mech, choice)?;
        Ok(Kinematics {
            n: d.n,
            dims: d,
            j: vec![0.0; lu.values_len()],
            lu,
            scratch: vec![0.0; d.n],
            singular_tol: 1e-13,
        })
    }

    /// Sets the pivot threshold (relative to `||J||_inf`) below which J counts as singular.
    pub fn with_singular_tol(mut self, tol: f64) -> Self {
        self.singular_tol = tol;
        self
    }

    /// Evaluates and factors J(q, t), and returns its condition estimate and determinant. The
    /// factorization is kept ([`Kinematics::lu`]) for the caller's own solves, or to pass to
    /// [`Kinematics::velocity_acceleration_with`] at the same q and t; [`Kinematics::velocity`],
    /// [`Kinematics::acceleration`] and [`Kinematics::velocity_acceleration`] call it first.
    ///
    /// # Errors
    /// [`SolveError::OtherMechanism`] when `mech` is not of the dimensions the workspace was
    /// built for; [`SolveError::Length`] when `q` or `u` does not fit them;
    /// [`SolveError::NonFinite`] for NaN or infinity in q or J; [`SolveError::Singular`] when J
    /// has no usable pivot.
    pub fn factor<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        q: &[f64],
        t: f64,
        u: &[[f64; 3]],
    ) -> Result<KinematicsReport, SolveError> {
        self.check(mech, q.len(), u.len())?;
        SolveError::check_finite(mech, t, ValueKind::Q, q)?;
        mech.jacobian_values(q, t, u, &mut self.j);
        SolveError::check_finite_jacobian(mech, t, &self.j, self.lu.pattern())?;
        if let Err(p) = self.lu.factor(&self.j, self.singular_tol) {
            return Err(SolveError::singular_values(mech, t, &self.lu, &self.j, Some(p.col), None));
        }
        Ok(KinematicsReport {
            cond_estimate: self.lu.condition_estimate_1norm(),
            determinant: self.lu.determinant(),
        })
    }

    /// Velocities `qd` from `J qd = -G_t` at (q, t): factors J, then solves.
    ///
    /// # Errors
    /// As [`Kinematics::factor`]; [`SolveError::Length`] for a `qd` of the wrong length;
    /// [`SolveError::NonFinite`] for NaN or infinity in G_t or qd.
    pub fn velocity<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        q: &[f64],
        t: f64,
        u: &[[f64; 3]],
        qd: &mut [f64],
    ) -> Result<KinematicsReport, SolveError> {
        Argument::Qd.check(self.n, qd.len())?;
        let report = self.factor(mech, q, t, u)?;
        velocity_with(&self.lu, &mut self.scratch, mech, q, t, u, qd)?;
        Ok(report)
    }

    /// Accelerations `qdd` from `J qdd = gamma(q, qd, t)`: factors J, then solves.
    ///
    /// # Errors
    /// As [`Kinematics::factor`]; [`SolveError::Length`] for a `qd` or `qdd` of the wrong
    /// length; [`SolveError::NonFinite`] for NaN or infinity in gamma or qdd.
    pub fn acceleration<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        q: &[f64],
        qd: &[f64],
        t: f64,
        u: &[[f64; 3]],
        qdd: &mut [f64],
    ) -> Result<KinematicsReport, SolveError> {
        Argument::Qd.check(self.n, qd.len())?;
        Argument::Qdd.check(self.n, qdd.len())?;
        let report = self.factor(mech, q, t, u)?;
        acceleration_with(&self.lu, &mut self.scratch, mech, q, qd, t, u, qdd)?;
        Ok(report)
    }

    /// Velocities and accelerations with one factorization of J.
    ///
    /// # Errors
    /// As [`Kinematics::velocity`] and [`Kinematics::acceleration`].
    pub fn velocity_acceleration<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        q: &[f64],
        t: f64,
        u: &[[f64; 3]],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> Result<KinematicsReport, SolveError> {
        Argument::Qd.check(self.n, qd.len())?;
        Argument::Qdd.check(self.n, qdd.len())?;
        let report = self.factor(mech, q, t, u)?;
        velocity_with(&self.lu, &mut self.scratch, mech, q, t, u, qd)?;
        acceleration_with(&self.lu, &mut self.scratch, mech, q, qd, t, u, qdd)?;
        Ok(report)
    }

    /// Velocities and accelerations using `lu`, a factorization of J(q, t) the caller already
    /// has (e.g. [`crate::Newton::lu`] after a position solve at the same q and t).
    ///
    /// # Errors
    /// [`SolveError::OtherMechanism`] when `mech` (or `lu`) is not of the dimensions the
    /// workspace was built for; [`SolveError::Length`] when a slice does not fit them;
    /// [`SolveError::NonFinite`] for NaN or infinity in G_t, qd, gamma or qdd.
    #[allow(clippy::too_many_arguments)]
    pub fn velocity_acceleration_with<M: Mechanism + ?Sized>(
        &mut self,
        lu: &LinearSolver,
        mech: &M,
        q: &[f64],
        t: f64,
        u: &[[f64; 3]],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> Result<(), SolveError> {
        self.check_with(lu, mech, q.len(), u.len())?;
        Argument::Qd.check(self.n, qd.len())?;
        Argument::Qdd.check(self.n, qdd.len())?;
        let scratch = &mut self.scratch;
        mech.velocity_acceleration(q, t, u, &mut |b| lu.solve_in_place(b, scratch), qd, qdd);
        if SolveError::check_finite(mech, t, ValueKind::Qd, qd)
            .and(SolveError::check_finite(mech, t, ValueKind::Qdd, qdd))
            .is_ok()
        {
            return Ok(());
        }
        // name the first non-finite term: G_t, the velocity, gamma or the acceleration
        velocity_with(lu, &mut self.scratch, mech, q, t, u, qd)?;
        acceleration_with(lu, &mut self.scratch, mech, q, qd, t, u, qdd)
    }

    /// Velocities alone, `J qd = -G_t`, using `lu`, a factorization of J(q, t) the caller
    /// already has (as [`Kinematics::velocity_acceleration_with`]).
    ///
    /// # Errors
    /// As [`Kinematics::velocity_acceleration_with`], for G_t and qd.
    #[allow(clippy::too_many_arguments)]
    pub fn velocity_with<M: Mechanism + ?Sized>(
        &mut self,
        lu: &LinearSolver,
        mech: &M,
        q: &[f64],
        t: f64,
        u: &[[f64; 3]],
        qd: &mut [f64],
    ) -> Result<(), SolveError> {
        self.check_with(lu, mech, q.len(), u.len())?;
        Argument::Qd.check(self.n, qd.len())?;
        velocity_with(lu, &mut self.scratch, mech, q, t, u, qd)
    }

    /// Whether `mech` and the lengths of `q` and `u` fit the workspace.
    #[inline]
    fn check<M: Mechanism + ?Sized>(&self, mech: &M, q: usize, u: usize) -> Result<(), SolveError> {
        SolveError::check_mechanism(self.dims, mech)?;
        Argument::Q.check(self.n, q)?;
        Argument::Inputs.check(self.dims.supplied, u)
    }

    /// [`Kinematics::check`], and that `lu` is of the workspace's size.
    #[inline]
    fn check_with<M: Mechanism + ?Sized>(
        &self,
        lu: &LinearSolver,
        mech: &M,
        q: usize,
        u: usize,
    ) -> Result<(), SolveError> {
        self.check(mech, q, u)?;
        if lu.n() != self.n {
            let given = Dims { n: lu.n(), m: lu.n(), ..self.dims };
            return Err(SolveError::OtherMechanism { built: self.dims, given });
        }
        Ok(())
    }

    /// The factorization from the last successful [`Kinematics::factor`].
    pub fn lu(&self) -> &LinearSolver {
        &self.lu
    }

    /// J from the last [`Kinematics::factor`], in the solver's layout (see
    /// [`crate::Newton::jacobian`]).
    pub fn jacobian(&self) -> &[f64] {
        &self.j
    }
}

fn velocity_with<M: Mechanism + ?Sized>(
    lu: &LinearSolver,
    scratch: &mut [f64],
    mech: &M,
    q: &[f64],
    t: f64,
    u: &[[f64; 3]],
    qd: &mut [f64],
) -> Result<(), SolveError> {
    mech.g_t(q, t, u, qd);
    SolveError::check_finite(mech, t, ValueKind::GT, qd)?;
    for v in qd.iter_mut() {
        *v = -*v;
    }
    lu.solve_in_place(qd, scratch);
    SolveError::check_finite(mech, t, ValueKind::Qd, qd)
}

#[allow(clippy::too_many_arguments)]
fn acceleration_with<M: Mechanism + ?Sized>(
    lu: &LinearSolver,
    scratch: &mut [f64],
    mech: &M,
    q: &[f64],
    qd: &[f64],
    t: f64,
    u: &[[f64; 3]],
    qdd: &mut [f64],
) -> Result<(), SolveError> {
    mech.gamma(q, qd, t, u, qdd);
    SolveError::check_finite(mech, t, ValueKind::Gamma, qdd)?;
    lu.solve_in_place(qdd, scratch);
    SolveError::check_finite(mech, t, ValueKind::Qdd, qdd)
}
