//! The stabilized right-hand side `y' = f(t, y)`, `y = (q, qd)`, with its buffers and the
//! grid records, and [`acceleration`] at one state.

use super::system::{StepStop, System};
use super::{BaumgarteError, BaumgarteOptions, BaumgarteRun, Record, Stats};
use crate::error::{Argument, SolveError, ValueKind};
use crate::linalg::{by_size, size};
use crate::solver::LinearSolver;
use crate::track::InputSource;
use crate::Mechanism;

/// The stabilized right-hand side y' = f(t, y), y = (q, qd), with its buffers.
pub(super) struct Rhs<'a, M: ?Sized, I: ?Sized> {
    pub(super) mech: &'a M,
    inputs: &'a mut I,
    pub(super) n: usize,
    alpha: f64,
    beta: f64,
    singular_tol: f64,
    pub(super) u: Vec<[f64; 3]>,
    g: Vec<f64>,
    /// J in the solver's layout (dense row-major, or the pattern's values).
    pub(super) jac: Vec<f64>,
    pub(super) gt: Vec<f64>,
    b: Vec<f64>,
    pub(super) scratch: Vec<f64>,
    pub(super) lu: LinearSolver,
    pub(super) evaluations: usize,
}

impl<'a, M: Mechanism + ?Sized, I: InputSource + ?Sized> Rhs<'a, M, I> {
    /// Buffers for `mech` with the gains of `opts` (fails unless J is square and its pattern
    /// usable).
    pub(super) fn new(
        mech: &'a M,
        inputs: &'a mut I,
        opts: &BaumgarteOptions,
    ) -> Result<Self, BaumgarteError> {
        let dims = mech.dims();
        let n = square(mech)?;
        let lu = LinearSolver::for_mechanism(mech, opts.backend).map_err(SolveError::from)?;
        Ok(Rhs {
            mech,
            inputs,
            n,
            alpha: opts.alpha,
            beta: opts.beta,
            singular_tol: opts.singular_tol,
            u: vec![[0.0; 3]; dims.supplied],
            g: vec![0.0; n],
            jac: vec![0.0; lu.values_len()],
            gt: vec![0.0; n],
            b: vec![0.0; n],
            scratch: vec![0.0; n],
            lu,
            evaluations: 0,
        })
    }

    /// Evaluates the supplied inputs at `t` into `self.u`.
    pub(super) fn inputs_at(&mut self, t: f64) {
        self.inputs.inputs_at(t, &mut self.u);
    }

    /// `out = J x` for J in the solver's layout.
    fn jacobian_times(&self, x: &[f64], out: &mut [f64]) {
        let n = self.n;
        match self.lu.pattern() {
            None => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = (0..n).map(|j| self.jac[i * n + j] * x[j]).sum();
                }
            }
            Some(p) => {
                out.fill(0.0);
                for (&(i, j), v) in p.iter().zip(&self.jac) {
                    out[i as usize] += v * x[j as usize];
                }
            }
        }
    }

    /// ydot = (qd, qdd) with J qdd = gamma - alpha (J qd + G_t) - beta G.
    pub(super) fn eval(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), BaumgarteError> {
        let n = self.n;
        let (q, qd) = y.split_at(n);
        self.inputs.inputs_at(t, &mut self.u);
        // J comes in the solver's layout: dense, or a patterned model's nonzeros
        let (g, jac, gt, b) = (&mut self.g, &mut self.jac, &mut self.gt, &mut self.b);
        self.mech.acceleration_terms(q, qd, t, &self.u, g, jac, gt, b);
        let (alpha, beta) = (self.alpha, self.beta);
        let finite = if self.lu.pattern().is_none() {
            by_size!(n, stabilize(n, alpha, beta, &self.jac, qd, &self.gt, &self.g, &mut self.b))
        } else {
            let mut jqd = std::mem::take(&mut self.scratch);
            self.jacobian_times(qd, &mut jqd);
            for (((b, jqd), gt), g) in self.b.iter_mut().zip(&jqd).zip(&self.gt).zip(&self.g) {
                *b -= alpha * (jqd + gt) + beta * g;
            }
            self.scratch = jqd;
            self.b.iter().all(|x| x.is_finite())
        };
        self.evaluations += 1;
        if !finite {
            return Err(self.non_finite(t, y));
        }
        if let Err(e) =
            self.lu.factor_solve_in_place(&self.jac, self.singular_tol, &mut self.b, &mut self.scratch)
        {
            return Err(self.singular(t, e.col));
        }
        by_size!(n, copy_halves(n, ydot, qd, &self.b));
        Ok(())
    }

    /// The error of a state that is not finite.
    #[inline]
    fn check_state(&self, t: f64, y: &[f64]) -> Result<(), BaumgarteError> {
        if y.iter().any(|x| !x.is_finite()) {
            return Err(self.non_finite_state(t, y));
        }
        Ok(())
    }

    /// Appends the grid record for state y at time t.
    pub(super) fn record(&mut self, t: f64, y: &[f64], run: &mut BaumgarteRun) -> Result<(), BaumgarteError> {
        let q = &y[..self.n];
        self.inputs.inputs_at(t, &mut self.u);
        self.mech.residual_jacobian_values(q, t, &self.u, &mut self.g, &mut self.jac);
        self.mech.g_t(q, t, &self.u, &mut self.gt);
        self.record_evaluated(t, y, run)
    }

    /// Appends the grid record for state y at time t from G, J and G_t already evaluated there
    /// (by [`Rhs::eval`] at the same t and y: an RK4 step's first stage).
    pub(super) fn record_evaluated(
        &mut self,
        t: f64,
        y: &[f64],
        run: &mut BaumgarteRun,
    ) -> Result<(), BaumgarteError> {
        let n = self.n;
        let (q, qd) = y.split_at(n);
        self.check_state(t, y)?;
        let max_g = self.g.iter().fold(0.0, |a: f64, x| a.max(x.abs()));
        let max_gdot = if self.lu.pattern().is_none() {
            by_size!(n, max_velocity_error(n, &self.jac, qd, &self.gt))
        } else {
            let mut jqd = std::mem::take(&mut self.scratch);
            self.jacobian_times(qd, &mut jqd);
            let m = jqd.iter().zip(&self.gt).fold(0.0, |a: f64, (x, g)| a.max((x + g).abs()));
            self.scratch = jqd;
            m
        };
        run.t.push(t);
        run.q_flat.extend_from_slice(q);
        run.qd_flat.extend_from_slice(qd);
        run.max_g.push(max_g);
        run.max_gdot.push(max_gdot);
        Ok(())
    }

    /// The error for a J (as evaluated at time `t`) whose factorization found no pivot in
    /// column `col`: [`SolveError::Singular`] with J's condition number and the coordinate.
    #[cold]
    #[inline(never)]
    pub(super) fn singular(&self, t: f64, col: usize) -> BaumgarteError {
        SolveError::singular_values(self.mech, t, &self.lu, &self.jac, Some(col), None).into()
    }

    /// The error for a non-finite right-hand side at state `y` and time `t`: the first
    /// non-finite one of q, qd, the inputs, G, J, G_t and the stabilized gamma (which is all
    /// that is left when the others are finite).
    #[cold]
    #[inline(never)]
    fn non_finite(&self, t: f64, y: &[f64]) -> BaumgarteError {
        let mech = self.mech;
        let found = state_finite(mech, t, y)
            .and_then(|()| inputs_finite(mech, t, &self.u))
            .and_then(|()| SolveError::check_finite(mech, t, ValueKind::Residual, &self.g))
            .and_then(|()| SolveError::check_finite_jacobian(mech, t, &self.jac, self.lu.pattern()))
            .and_then(|()| SolveError::check_finite(mech, t, ValueKind::GT, &self.gt))
            .and_then(|()| SolveError::check_finite(mech, t, ValueKind::Gamma, &self.b));
        let e = found.err().unwrap_or_else(|| SolveError::NonFinite {
            t,
            what: ValueKind::Gamma,
            index: 0,
            name: mech.constraint_name(0).to_string(),
        });
        e.into()
    }

    /// The error for a non-finite local error norm of the step to `y_new` at time `t`: the
    /// first non-finite entry of `y_new`, else the first entry whose scaled error `scaled(i)` is
    /// not finite (a zero tolerance scale), else the largest one (the norm overflowed).
    #[cold]
    #[inline(never)]
    pub(super) fn non_finite_error(
        &self,
        t: f64,
        y_new: &[f64],
        scaled: impl Fn(usize) -> f64,
    ) -> BaumgarteError {
        if let Err(e) = state_finite(self.mech, t, y_new) {
            return e.into();
        }
        let (n, len) = (self.n, y_new.len());
        let i = (0..len).find(|&i| !scaled(i).is_finite()).unwrap_or_else(|| {
            (0..len).max_by(|&a, &b| scaled(a).abs().total_cmp(&scaled(b).abs())).unwrap_or(0)
        });
        let what = if i < n { ValueKind::LocalErrorQ } else { ValueKind::LocalErrorQd };
        let index = i % n.max(1);
        SolveError::NonFinite { t, what, index, name: self.mech.coord_name(index).to_string() }.into()
    }

    /// The error for a non-finite state `y` at time `t` (q or qd, by coordinate).
    #[cold]
    #[inline(never)]
    pub(super) fn non_finite_state(&self, t: f64, y: &[f64]) -> BaumgarteError {
        let e = state_finite(self.mech, t, y).err().unwrap_or_else(|| SolveError::NonFinite {
            t,
            what: ValueKind::Q,
            index: 0,
            name: self.mech.coord_name(0).to_string(),
        });
        e.into()
    }
}

/// The stabilized right-hand side recording into a run: what the steppers integrate. The
/// steppers record every grid point once, in order; the points `record` does not ask for are
/// only checked to be finite.
pub(super) struct Recording<'r, 'a, M: ?Sized, I: ?Sized> {
    pub(super) rhs: &'r mut Rhs<'a, M, I>,
    pub(super) run: &'r mut BaumgarteRun,
    /// Which of the grid's `points` are recorded.
    pub(super) record: Record,
    pub(super) points: usize,
    /// The index of the grid point the steppers record next.
    pub(super) next: usize,
}

impl<M: ?Sized, I: ?Sized> Recording<'_, '_, M, I> {
    /// Whether the grid point recorded now is asked for (and on to the next).
    #[inline]
    fn wanted(&mut self) -> bool {
        let k = self.next;
        self.next += 1;
        self.record.wants(k, self.points)
    }
}

impl<M: Mechanism + ?Sized, I: InputSource + ?Sized> System for Recording<'_, '_, M, I> {
    type Error = BaumgarteError;

    fn n(&self) -> usize {
        self.rhs.n
    }

    fn eval(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), BaumgarteError> {
        self.rhs.eval(t, y, ydot)
    }

    fn record(&mut self, t: f64, y: &[f64]) -> Result<(), BaumgarteError> {
        if self.wanted() {
            self.rhs.record(t, y, self.run)
        } else {
            self.rhs.check_state(t, y)
        }
    }

    fn record_evaluated(&mut self, t: f64, y: &[f64]) -> Result<(), BaumgarteError> {
        if self.wanted() {
            self.rhs.record_evaluated(t, y, self.run)
        } else {
            self.rhs.check_state(t, y)
        }
    }

    fn non_finite_error(&self, t: f64, y_new: &[f64], scaled: impl Fn(usize) -> f64) -> BaumgarteError {
        self.rhs.non_finite_error(t, y_new, scaled)
    }

    fn stopped(&self, stop: StepStop) -> BaumgarteError {
        match stop {
            StepStop::TooManySteps { t, steps } => BaumgarteError::TooManySteps { t, steps },
            StepStop::StepTooSmall { t, h } => BaumgarteError::StepTooSmall { t, h },
        }
    }

    fn stats(&mut self) -> &mut Stats {
        &mut self.run.stats
    }
}

/// The number of coordinates, which Baumgarte's form needs to equal the number of constraints.
pub(super) fn square<M: Mechanism + ?Sized>(mech: &M) -> Result<usize, SolveError> {
    let d = mech.dims();
    if d.m != d.n {
        return Err(SolveError::NotSquare { n: d.n, m: d.m });
    }
    Ok(d.n)
}

/// A [`SolveError::NonFinite`] for the first non-finite entry of the state `y = (q, qd)`.
fn state_finite<M: Mechanism + ?Sized>(mech: &M, t: f64, y: &[f64]) -> Result<(), SolveError> {
    let (q, qd) = y.split_at(mech.dims().n);
    SolveError::check_finite(mech, t, ValueKind::Q, q)?;
    SolveError::check_finite(mech, t, ValueKind::Qd, qd)
}

/// A [`SolveError::NonFinite`] for the first supplied input with a non-finite value or
/// derivative (as tracking reports it).
fn inputs_finite<M: Mechanism + ?Sized>(mech: &M, t: f64, u: &[[f64; 3]]) -> Result<(), SolveError> {
    match u.iter().position(|v| v.iter().any(|x| !x.is_finite())) {
        None => Ok(()),
        Some(k) => Err(SolveError::NonFinite {
            t,
            what: ValueKind::Input,
            index: k,
            name: mech.input_name(mech.supplied_input(k)).to_string(),
        }),
    }
}

// Rhs's dense vector work at a compile-time size for n <= 6 (see `linalg::by_size`).

/// `b -= alpha (J qd + G_t) + beta G` for a dense row-major J; returns whether every `b_i` is
/// finite (a NaN or infinity in G, J, G_t or gamma shows there).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn stabilize<const N: usize>(
    n: usize,
    alpha: f64,
    beta: f64,
    jac: &[f64],
    qd: &[f64],
    gt: &[f64],
    g: &[f64],
    b: &mut [f64],
) -> bool {
    let n = size::<N>(n);
    let (jac, qd, gt, g, b) = (&jac[..n * n], &qd[..n], &gt[..n], &g[..n], &mut b[..n]);
    let mut finite = true;
    for i in 0..n {
        let jqd: f64 = (0..n).map(|j| jac[i * n + j] * qd[j]).sum();
        b[i] -= alpha * (jqd + gt[i]) + beta * g[i];
        finite &= b[i].is_finite();
    }
    finite
}

/// `max |J qd + G_t|` for a dense row-major J.
#[inline(always)]
fn max_velocity_error<const N: usize>(n: usize, jac: &[f64], qd: &[f64], gt: &[f64]) -> f64 {
    let n = size::<N>(n);
    let (jac, qd, gt) = (&jac[..n * n], &qd[..n], &gt[..n]);
    let mut m = 0.0f64;
    for i in 0..n {
        let jqd: f64 = (0..n).map(|j| jac[i * n + j] * qd[j]).sum();
        m = m.max((jqd + gt[i]).abs());
    }
    m
}

/// `ydot = (qd, qdd)`.
#[inline(always)]
fn copy_halves<const N: usize>(n: usize, ydot: &mut [f64], qd: &[f64], qdd: &[f64]) {
    let n = size::<N>(n);
    let (a, b) = ydot[..2 * n].split_at_mut(n);
    a.copy_from_slice(&qd[..n]);
    b.copy_from_slice(&qdd[..n]);
}

/// The stabilized acceleration at one state: `qdd` from
/// `J qdd = gamma - alpha (J qd + G_t) - beta G` at `(q, qd, t)` with the supplied inputs `u`,
/// the gains, singular threshold and linear solver from `opts`. Allocates its buffers: for
/// tables and checks, not for stepping (that is [`integrate`](super::integrate)).
///
/// # Errors
///
/// [`BaumgarteError::Solve`] with [`SolveError::NotSquare`] or [`SolveError::Pattern`] for a
/// mechanism Baumgarte's form cannot take, [`SolveError::NonFinite`] for NaN or infinity in
/// the state, the inputs or the mechanism's values, and [`SolveError::Singular`] for a
/// singular J; [`SolveError::Length`] if `q`, `qd` or `qdd` does not have one entry per
/// coordinate, or `u` one per supplied input.
pub fn acceleration<M: Mechanism + ?Sized>(
    mech: &M,
    q: &[f64],
    qd: &[f64],
    t: f64,
    u: &[[f64; 3]],
    opts: &BaumgarteOptions,
    qdd: &mut [f64],
) -> Result<(), BaumgarteError> {
    let d = mech.dims();
    let n = d.n;
    Argument::Q.check(n, q.len())?;
    Argument::Qd.check(n, qd.len())?;
    Argument::Qdd.check(n, qdd.len())?;
    Argument::Inputs.check(d.supplied, u.len())?;
    let mut given = |_: f64, slot: &mut [[f64; 3]]| slot.copy_from_slice(u);
    let mut rhs = Rhs::new(mech, &mut given, opts)?;
    let (mut y, mut ydot) = (q.to_vec(), vec![0.0; 2 * n]);
    y.extend_from_slice(qd);
    rhs.eval(t, &y, &mut ydot)?;
    qdd.copy_from_slice(&ydot[n..]);
    Ok(())
}
