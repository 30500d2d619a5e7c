//! Forward dynamics: the augmented equations with Baumgarte's terms integrated by the
//! steppers Baumgarte's integration uses (RK4, Dormand-Prince), recorded on the grid.

use super::augmented::Augmented;
use super::error::DynamicsError;
use super::options::{SimStart, SimulateOptions};
use super::point::{reaction_values, Reporter};
use super::reactions::ReactionMonitor;
use super::run::DynamicsRun;
use super::Dynamics;
use crate::baumgarte::{dopri, rk4, Method, Stats, StepStop, System};
use crate::lsq::{min_norm_solve, solve_lsq};
use crate::track::InputSource;
use crate::trajectory::TimeGrid;

/// Sub-steps per grid interval of the RK4 runs that reach a trial time of a reaction-bound
/// crossing from the grid point before it.
const LOCATE_SUBSTEPS: f64 = 8.0;

/// The augmented system recording into a run.
struct Forward<'a, M: ?Sized, I: ?Sized> {
    aug: Augmented<'a, M, I>,
    rep: Reporter,
    monitor: ReactionMonitor,
    run: DynamicsRun,
    /// The last recorded point, from which a crossing's trial times are reached.
    t_prev: f64,
    y_prev: Vec<f64>,
    started: bool,
    h_sub: f64,
    /// RK4 buffers of the locating runs: state, stages, stage point.
    sub: [Vec<f64>; 6],
}

impl<M: Dynamics + ?Sized, I: InputSource + ?Sized> Augmented<'_, M, I> {
    /// `ydot = (qd, qdd)` at `(t, y)`.
    fn deriv(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), DynamicsError> {
        self.eval(t, y)?;
        let n = self.n;
        ydot[..n].copy_from_slice(&y[n..2 * n]);
        ydot[n..2 * n].copy_from_slice(&self.qdd);
        Ok(())
    }

    /// The reactions at `t` reached by RK4 from `(t0, y0)` in steps of at most `h_sub`.
    fn reactions_at(
        &mut self,
        t0: f64,
        y0: &[f64],
        t: f64,
        h_sub: f64,
        sub: &mut [Vec<f64>; 6],
        out: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let [y, k1, k2, k3, k4, tmp] = sub;
        y.copy_from_slice(y0);
        let steps = ((t - t0) / h_sub).ceil().max(1.0) as usize;
        let h = (t - t0) / steps as f64;
        for s in 0..steps {
            let ts = t0 + s as f64 * h;
            self.deriv(ts, y, k1)?;
            combo(tmp, y, 0.5 * h, k1);
            self.deriv(ts + 0.5 * h, tmp, k2)?;
            combo(tmp, y, 0.5 * h, k2);
            self.deriv(ts + 0.5 * h, tmp, k3)?;
            combo(tmp, y, h, k3);
            self.deriv(ts + h, tmp, k4)?;
            for i in 0..y.len() {
                y[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
            }
        }
        self.eval(t, y)?;
        reaction_values(self.mech, &self.mu, out);
        Ok(())
    }
}

fn combo(out: &mut [f64], y: &[f64], a: f64, k: &[f64]) {
    for ((o, y), k) in out.iter_mut().zip(y).zip(k) {
        *o = y + a * k;
    }
}

impl<M: Dynamics + ?Sized, I: InputSource + ?Sized> System for Forward<'_, M, I> {
    type Error = DynamicsError;

    fn n(&self) -> usize {
        self.aug.n
    }

    fn eval(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), DynamicsError> {
        self.aug.deriv(t, y, ydot)
    }

    fn record(&mut self, t: f64, y: &[f64]) -> Result<(), DynamicsError> {
        self.aug.eval(t, y)?;
        self.record_evaluated(t, y)
    }

    fn record_evaluated(&mut self, t: f64, y: &[f64]) -> Result<(), DynamicsError> {
        let n = self.aug.n;
        if let Some(i) = y.iter().position(|x| !x.is_finite()) {
            let what = if i < n { "q" } else { "qd" };
            let name = self.aug.mech.coord_name(i % n).to_string();
            return Err(DynamicsError::NonFinite { t, what, index: i % n, name });
        }
        let aug = &mut self.aug;
        let (q, qd) = y.split_at(n);
        self.rep.push(aug.mech, t, q, qd, &aug.qdd, &aug.mu, &aug.u, aug.drift, &mut self.run);
        if !self.started {
            self.monitor.start(aug.mech, t, &aug.mu, &mut self.run.intervals);
            self.started = true;
        } else {
            let (t0, y0, h_sub, sub) = (self.t_prev, &self.y_prev, self.h_sub, &mut self.sub);
            self.monitor.load(aug.mech, &aug.mu);
            self.monitor.step(t0, t, &mut self.run.intervals, |tm, out| {
                aug.reactions_at(t0, y0, tm, h_sub, sub, out)
            })?;
        }
        self.t_prev = t;
        self.y_prev.copy_from_slice(y);
        Ok(())
    }

    fn non_finite_error(&self, t: f64, y_new: &[f64], scaled: impl Fn(usize) -> f64) -> DynamicsError {
        let n = self.aug.n;
        let i = y_new
            .iter()
            .position(|x| !x.is_finite())
            .or_else(|| (0..y_new.len()).find(|&i| !scaled(i).is_finite()))
            .unwrap_or(0);
        let what = if i < n { "local error of q" } else { "local error of qd" };
        DynamicsError::NonFinite { t, what, index: i % n, name: self.aug.mech.coord_name(i % n).to_string() }
    }

    fn stopped(&self, stop: StepStop) -> DynamicsError {
        match stop {
            StepStop::TooManySteps { t, steps } => DynamicsError::TooManySteps { t, steps },
            StepStop::StepTooSmall { t, h } => DynamicsError::StepTooSmall { t, h },
        }
    }

    fn stats(&mut self) -> &mut Stats {
        &mut self.run.stats
    }
}

/// Simulates the motion of `mech` under its forces over `grid` from `start`: the constrained
/// equations with Baumgarte's terms (G'' + alpha G' + beta G = 0), one LU of the augmented
/// matrix per evaluation, integrated by RK4 or Dormand-Prince (`opts.method`), recorded on
/// the grid with the multipliers, tensions, powers, energies and reaction-bound intervals.
///
/// `inputs` gives the supplied inputs over time ([`crate::NoInputs`] when there are none).
///
/// # Errors
///
/// Invalid settings ([`DynamicsError::Grid`], [`DynamicsError::Gains`],
/// [`DynamicsError::Tolerances`], [`DynamicsError::StepControl`]), a start of the wrong length
/// ([`DynamicsError::Length`]), a patterned model ([`DynamicsError::Pattern`]), no consistent
/// start ([`DynamicsError::Start`]), and while integrating a singular augmented matrix, a
/// non-finite value or the step control giving up, each with its time.
pub fn simulate<M, I>(
    mech: &M,
    grid: &TimeGrid,
    start: SimStart<'_>,
    inputs: &mut I,
    opts: &SimulateOptions,
) -> Result<DynamicsRun, DynamicsError>
where
    M: Dynamics + ?Sized,
    I: InputSource + ?Sized,
{
    let d = mech.dims();
    let n = d.n;
    if mech.jacobian_pattern().is_some() {
        return Err(DynamicsError::Pattern);
    }
    if grid.validate().is_err() {
        return Err(DynamicsError::Grid { t0: grid.t0, t_end: grid.t_end, dt: grid.dt });
    }
    if !(opts.alpha.is_finite() && opts.beta.is_finite()) {
        return Err(DynamicsError::Gains { alpha: opts.alpha, beta: opts.beta });
    }
    if let Method::DormandPrince(p) = &opts.method {
        if !(p.rtol >= 0.0 && p.atol >= 0.0 && p.rtol + p.atol > 0.0) {
            return Err(DynamicsError::Tolerances { rtol: p.rtol, atol: p.atol });
        }
        if !(p.safety > 0.0 && p.fac_min > 0.0 && p.fac_min <= 1.0 && p.fac_max >= 1.0) {
            return Err(DynamicsError::StepControl);
        }
    }
    let (q0, qd0, consistent) = match start {
        SimStart::Consistent { q0, qd0 } => (q0, qd0, true),
        SimStart::AsGiven { q0, qd0 } => (q0, qd0, false),
    };
    for (what, v) in [("q0", q0), ("qd0", qd0)] {
        if v.len() != n {
            return Err(DynamicsError::Length { what, expected: n, got: v.len() });
        }
    }
    let mut aug = Augmented::new(mech, inputs, opts.alpha, opts.beta, opts.singular_tol);
    let mut y = [q0, qd0].concat();
    if consistent {
        aug.inputs_at(grid.t0);
        consistent_start(mech, grid.t0, &aug.u, &opts.start_lsq, &mut y)?;
    }
    let (rep, run) = Reporter::new(mech, grid.len());
    let mut sys = Forward {
        aug,
        rep,
        monitor: ReactionMonitor::new(mech, opts.bound_tol),
        run,
        t_prev: grid.t0,
        y_prev: y.clone(),
        started: false,
        h_sub: grid.dt / LOCATE_SUBSTEPS,
        sub: std::array::from_fn(|_| vec![0.0; 2 * n]),
    };
    match &opts.method {
        Method::Rk4 => rk4(&mut sys, &mut y, grid)?,
        Method::DormandPrince(p) => {
            sys.record(grid.t0, &y)?;
            dopri(&mut sys, &mut y, grid, p)?
        }
    }
    sys.run.stats.evaluations = sys.aug.evaluations;
    Ok(sys.run)
}

/// Makes `y = (q, qd)` consistent at `t`: q by the minimum-norm least-squares Newton, then
/// qd projected onto `J qd + G_t = 0` by its minimum-norm correction.
fn consistent_start<M: Dynamics + ?Sized>(
    mech: &M,
    t: f64,
    u: &[[f64; 3]],
    lsq: &crate::lsq::LsqOptions,
    y: &mut [f64],
) -> Result<(), DynamicsError> {
    let d = mech.dims();
    let (n, m) = (d.n, d.m);
    let (q, qd) = y.split_at_mut(n);
    if m == 0 {
        return Ok(());
    }
    solve_lsq(mech, q, t, u, lsq)?;
    let mut jac = vec![0.0; m * n];
    let mut gt = vec![0.0; m];
    mech.jacobian(q, t, u, &mut jac);
    mech.g_t(q, t, u, &mut gt);
    let r: Vec<f64> = (0..m)
        .map(|i| jac[i * n..(i + 1) * n].iter().zip(&*qd).map(|(j, v)| j * v).sum::<f64>() + gt[i])
        .collect();
    let (dq, _) = min_norm_solve(&jac, m, n, &r, 1e-12).ok_or_else(|| DynamicsError::NonFinite {
        t,
        what: "Jacobian",
        index: 0,
        name: mech.constraint_name(0).to_string(),
    })?;
    for (v, c) in qd.iter_mut().zip(dq) {
        *v -= c;
    }
    Ok(())
}
