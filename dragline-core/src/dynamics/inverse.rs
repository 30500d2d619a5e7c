//! Inverse dynamics along a tracked run: at each point the multipliers of
//! `D^T mu = M qdd + h - Q`, by LU where D is square and regular, else by minimum-norm least
//! squares with its rank and force residual reported.

use super::error::DynamicsError;
use super::options::InverseOptions;
use super::point::{reaction_values, Reporter};
use super::reactions::ReactionMonitor;
use super::run::DynamicsRun;
use super::Dynamics;
use crate::kinematics::Kinematics;
use crate::linalg::Lu;
use crate::lsq::min_norm_solve;
use crate::newton::Newton;
use crate::track::InputSource;
use crate::trajectory::Trajectory;

/// The buffers of one point's multiplier solve.
struct Point<'a, M: ?Sized, I: ?Sized> {
    mech: &'a M,
    inputs: &'a mut I,
    n: usize,
    m: usize,
    u: Vec<[f64; 3]>,
    g: Vec<f64>,
    jac: Vec<f64>,
    d: Vec<f64>,
    gt: Vec<f64>,
    mass: Vec<f64>,
    h: Vec<f64>,
    f: Vec<f64>,
    rope_grad: Vec<f64>,
    rope_rows: Vec<usize>,
    lu: Option<Lu>,
    scratch: Vec<f64>,
    mu: Vec<f64>,
    drift: (f64, f64),
    singular_tol: f64,
    rcond: f64,
    /// The rank and force residual of the last point, when it went to least squares.
    lsq: Option<(usize, f64)>,
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a: f64, x| a.max(x.abs()))
}

impl<M: Dynamics + ?Sized, I: InputSource + ?Sized> Point<'_, M, I> {
    /// The multipliers at `(t, q, qd, qdd)` into `self.mu`.
    fn solve(&mut self, t: f64, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(), DynamicsError> {
        let (n, m, mech) = (self.n, self.m, self.mech);
        self.inputs.inputs_at(t, &mut self.u);
        let u = &self.u;
        mech.residual_jacobian(q, t, u, &mut self.g, &mut self.jac);
        mech.g_t(q, t, u, &mut self.gt);
        mech.dynamic_terms(q, qd, t, u, &mut self.mass, &mut self.h, &mut self.f);
        mech.rope_gradients(q, t, u, &mut self.rope_grad);
        self.d.copy_from_slice(&self.jac);
        for (p, &row) in self.rope_rows.iter().enumerate() {
            self.d[row * n..(row + 1) * n].copy_from_slice(&self.rope_grad[p * n..(p + 1) * n]);
        }
        let mut max_gdot = 0.0f64;
        for r in 0..m {
            let jqd: f64 = self.jac[r * n..(r + 1) * n].iter().zip(qd).map(|(j, v)| j * v).sum();
            max_gdot = max_gdot.max((jqd + self.gt[r]).abs());
        }
        self.drift = (max_abs(&self.g), max_gdot);
        // the force the constraints must supply: M qdd + h - Q (into `scratch`, n long)
        let mut r = std::mem::take(&mut self.scratch);
        for (i, ri) in r[..n].iter_mut().enumerate() {
            let mq: f64 = self.mass[i * n..(i + 1) * n].iter().zip(qdd).map(|(a, b)| a * b).sum();
            *ri = mq + self.h[i] - self.f[i];
        }
        let checks: [(&'static str, &[f64]); 6] = [
            ("Jacobian", &self.jac),
            ("mass matrix", &self.mass),
            ("velocity terms", &self.h),
            ("applied forces", &self.f),
            ("rope gradient", &self.rope_grad),
            ("qdd", qdd),
        ];
        for (what, v) in checks {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                self.scratch = r;
                let coord = mech.coord_name(index % n.max(1));
                let name = match what {
                    "Jacobian" => format!("{}/{coord}", mech.constraint_name(index / n.max(1))),
                    "mass matrix" => format!("{}/{coord}", mech.coord_name(index / n.max(1))),
                    "rope gradient" => format!("{}/{coord}", mech.rope(index / n.max(1)).name),
                    _ => coord.to_string(),
                };
                return Err(DynamicsError::NonFinite { t, what, index, name });
            }
        }
        self.lsq = None;
        let mut square = false;
        if let Some(lu) = &mut self.lu {
            if lu.factor(&self.d, self.singular_tol).is_ok() {
                self.mu.copy_from_slice(&r[..m]);
                // `g` (m long) is free once the drift is taken: the solve's scratch
                lu.solve_transpose_in_place(&mut self.mu, &mut self.g);
                square = true;
            }
        }
        if !square {
            // D^T (n x m) row-major
            let dt: Vec<f64> = (0..n * m).map(|k| self.d[(k % m) * n + k / m]).collect();
            let (mu, rank) =
                min_norm_solve(&dt, n, m, &r[..n], self.rcond).ok_or(DynamicsError::NonFinite {
                    t,
                    what: "multipliers",
                    index: 0,
                    name: mech.constraint_name(0).to_string(),
                })?;
            let res = (0..n)
                .map(|i| ((0..m).map(|j| dt[i * m + j] * mu[j]).sum::<f64>() - r[i]).abs())
                .fold(0.0, f64::max);
            self.mu.copy_from_slice(&mu);
            self.lsq = Some((rank, res));
        }
        self.scratch = r;
        if let Some(index) = self.mu.iter().position(|x| !x.is_finite()) {
            let name = mech.constraint_name(index).to_string();
            return Err(DynamicsError::NonFinite { t, what: "multipliers", index, name });
        }
        Ok(())
    }
}

/// The configuration, velocity and acceleration at a time inside a step: the trajectory's
/// Hermite interpolant, corrected onto G = 0 by Newton and differentiated by the kinematics
/// where they succeed.
struct Solved {
    newton: Option<Newton>,
    kin: Option<Kinematics>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

/// Inverse dynamics of `mech` along the tracked trajectory `traj` (supplied inputs from
/// `inputs`, as when it was tracked): per point the multipliers, tensions, drive forces,
/// powers and energies, with the reaction-bound intervals located on solved configurations.
///
/// # Errors
///
/// [`DynamicsError::Length`] if the trajectory does not have the model's coordinates,
/// [`DynamicsError::NonFinite`] for NaN or infinity in the model's values at a point.
pub fn inverse_dynamics<M, I>(
    mech: &M,
    traj: &Trajectory,
    inputs: &mut I,
    opts: &InverseOptions,
) -> Result<DynamicsRun, DynamicsError>
where
    M: Dynamics + ?Sized,
    I: InputSource + ?Sized,
{
    let d = mech.dims();
    let (n, m) = (d.n, d.m);
    if traj.n() != n {
        return Err(DynamicsError::Length { what: "trajectory coordinates", expected: n, got: traj.n() });
    }
    let ropes = mech.dynamic_dims().ropes;
    let mut pt = Point {
        mech,
        inputs,
        n,
        m,
        u: vec![[0.0; 3]; d.supplied],
        g: vec![0.0; m],
        jac: vec![0.0; m * n],
        d: vec![0.0; m * n],
        gt: vec![0.0; m],
        mass: vec![0.0; n * n],
        h: vec![0.0; n],
        f: vec![0.0; n],
        rope_grad: vec![0.0; ropes * n],
        rope_rows: (0..ropes).map(|k| mech.rope(k).row).collect(),
        lu: (m == n).then(|| Lu::new(n)),
        scratch: vec![0.0; n.max(m)],
        mu: vec![0.0; m],
        drift: (0.0, 0.0),
        singular_tol: opts.singular_tol,
        rcond: opts.rcond,
        lsq: None,
    };
    let (mut rep, mut run) = Reporter::new(mech, traj.len());
    let mut monitor = ReactionMonitor::new(mech, opts.bound_tol);
    let bounded = mech.dynamic_dims().reaction_bounds > 0;
    let mut solved = Solved {
        newton: if bounded && m == n { Newton::new(mech).ok() } else { None },
        kin: if bounded && m == n { Kinematics::new(mech).ok() } else { None },
        q: vec![0.0; n],
        qd: vec![0.0; n],
        qdd: vec![0.0; n],
    };
    for k in 0..traj.len() {
        let (t, q, qd, qdd) = (traj.time(k), traj.q(k), traj.qd(k), traj.qdd(k));
        pt.solve(t, q, qd, qdd)?;
        if let Some((rank, res)) = pt.lsq {
            let ls = &mut run.least_squares;
            ls.points += 1;
            ls.min_rank = Some(ls.min_rank.map_or(rank, |r| r.min(rank)));
            ls.max_force_residual = ls.max_force_residual.max(res);
        }
        rep.push(mech, t, q, qd, qdd, &pt.mu, &pt.u, pt.drift, &mut run);
        if k == 0 {
            monitor.start(mech, t, &pt.mu, &mut run.intervals);
        } else if bounded {
            monitor.load(mech, &pt.mu);
            let t_a = traj.time(k - 1);
            monitor.step(t_a, t, &mut run.intervals, |tm, out| {
                solved.at(mech, traj, k - 1, tm, &mut pt, opts)?;
                reaction_values(mech, &pt.mu, out);
                Ok::<(), DynamicsError>(())
            })?;
        }
    }
    Ok(run)
}

impl Solved {
    /// Solves the point at time `t` inside step `k` of `traj` and its multipliers into `pt`.
    fn at<M: Dynamics + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        traj: &Trajectory,
        k: usize,
        t: f64,
        pt: &mut Point<'_, M, I>,
        opts: &InverseOptions,
    ) -> Result<(), DynamicsError> {
        let _ = traj.sample(t, &mut self.q, &mut self.qd);
        // acceleration: linear between the two points unless the kinematics gives it
        let (t0, t1) = (traj.time(k), traj.time(k + 1));
        let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
        for (i, a) in self.qdd.iter_mut().enumerate() {
            *a = (1.0 - s) * traj.qdd(k)[i] + s * traj.qdd(k + 1)[i];
        }
        pt.inputs.inputs_at(t, &mut pt.u);
        if let (Some(newton), Some(kin)) = (&mut self.newton, &mut self.kin) {
            let guess_q = self.q.clone();
            if newton.solve(mech, &mut self.q, t, &pt.u, &opts.newton).is_ok() {
                let (qd0, qdd0) = (self.qd.clone(), self.qdd.clone());
                if kin.velocity_acceleration(mech, &self.q, t, &pt.u, &mut self.qd, &mut self.qdd).is_err() {
                    self.qd.copy_from_slice(&qd0);
                    self.qdd.copy_from_slice(&qdd0);
                }
            } else {
                self.q.copy_from_slice(&guess_q);
            }
        }
        pt.solve(t, &self.q, &self.qd, &self.qdd)
    }
}
