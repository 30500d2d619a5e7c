//! The uniform time grid of tracking, and a solved time history: q, qd, qdd and solver
//! diagnostics per grid point, in flat preallocated arrays, with cubic Hermite interpolation
//! between points.
//!
//! On `[t_k, t_k+1]` with `h = t_k+1 - t_k` and `s = (t - t_k) / h`,
//!
//! ```text
//! q(t) = h00(s) q_k + h h10(s) qd_k + h01(s) q_k+1 + h h11(s) qd_k+1
//! h00 = 2s^3 - 3s^2 + 1   h10 = s^3 - 2s^2 + s   h01 = -2s^3 + 3s^2   h11 = s^3 - s^2
//! ```
//!
//! which matches q and qd at both ends (error O(h^4 q'''')), and its derivative gives qd(t).
//! Wrapped coordinates (angles kept in `[lo, hi)`) are unwrapped across the interval before
//! interpolating and wrapped again after.

use crate::error::{SampleError, TrackError};
use crate::linalg::{by_size, size};
use crate::Dims;

/// A uniform time grid `t0, t0 + dt, ..., t_end` (the last point within `1e-9 dt` of
/// `t_end` counts as `t_end`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeGrid {
    /// Start time.
    pub t0: f64,
    /// End time (inclusive).
    pub t_end: f64,
    /// Step.
    pub dt: f64,
}

impl TimeGrid {
    /// The grid from `t0` to `t_end` by `dt`.
    pub fn new(t0: f64, t_end: f64, dt: f64) -> Self {
        TimeGrid { t0, t_end, dt }
    }

    /// Checks that the times are finite, `t_end >= t0` and `dt > 0`.
    ///
    /// # Errors
    /// [`TrackError::Grid`] when they are not.
    pub fn validate(&self) -> Result<(), TrackError> {
        let ok = self.t0.is_finite()
            && self.t_end.is_finite()
            && self.dt.is_finite()
            && self.dt > 0.0
            && self.t_end >= self.t0;
        if ok {
            Ok(())
        } else {
            Err(TrackError::Grid { t0: self.t0, t_end: self.t_end, dt: self.dt })
        }
    }

    /// Number of grid points (0 for an invalid grid).
    pub fn len(&self) -> usize {
        if self.validate().is_err() {
            return 0;
        }
        ((self.t_end - self.t0) / self.dt + 1e-9).floor() as usize + 1
    }

    /// No grid points (an invalid grid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Time of point i: `t0 + i dt`.
    pub fn time(&self, i: usize) -> f64 {
        let t = self.t0 + i as f64 * self.dt;
        if (t - self.t_end).abs() <= 1e-9 * self.dt {
            self.t_end
        } else {
            t
        }
    }
}

/// One grid point to store (see [`Trajectory::push`]).
#[derive(Clone, Copy, Debug)]
pub struct StepRecord<'a> {
    /// Time.
    pub t: f64,
    /// Coordinates (length n).
    pub q: &'a [f64],
    /// Velocities.
    pub qd: &'a [f64],
    /// Accelerations.
    pub qdd: &'a [f64],
    /// `max |G|` at the solution.
    pub residual: f64,
    /// Newton iterations of the corrector.
    pub iterations: usize,
    /// Condition estimate of J.
    pub cond: f64,
}

/// An interpolation end point: time, coordinates and velocities.
#[derive(Clone, Copy, Debug)]
pub struct Knot<'a> {
    /// Time.
    pub t: f64,
    /// Coordinates.
    pub q: &'a [f64],
    /// Velocities.
    pub qd: &'a [f64],
}

/// Stored q, qd, qdd, residual, iterations and condition per time, in flat `Vec<f64>`s
/// (`q(i)` is `q[i n .. (i + 1) n]`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    n: usize,
    t: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    residual: Vec<f64>,
    iterations: Vec<u32>,
    cond: Vec<f64>,
    wrap: Vec<(usize, f64, f64)>,
}

impl Trajectory {
    /// An empty trajectory for `dims.n` coordinates with room for `steps` points: pushing up
    /// to that many does not allocate.
    pub fn with_capacity(dims: Dims, steps: usize) -> Self {
        let n = dims.n;
        Trajectory {
            n,
            t: Vec::with_capacity(steps),
            q: Vec::with_capacity(steps * n),
            qd: Vec::with_capacity(steps * n),
            qdd: Vec::with_capacity(steps * n),
            residual: Vec::with_capacity(steps),
            iterations: Vec::with_capacity(steps),
            cond: Vec::with_capacity(steps),
            wrap: Vec::new(),
        }
    }

    /// Number of coordinates per point.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of stored points.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// No points stored.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Points that fit without reallocating.
    pub fn capacity(&self) -> usize {
        self.t.capacity()
    }

    /// Makes room for `steps` points in total (allocates only if the capacity is smaller).
    pub fn reserve_total(&mut self, steps: usize) {
        let extra = steps.saturating_sub(self.len());
        let n = self.n;
        self.t.reserve(extra);
        self.q.reserve(extra * n);
        self.qd.reserve(extra * n);
        self.qdd.reserve(extra * n);
        self.residual.reserve(extra);
        self.iterations.reserve(extra);
        self.cond.reserve(extra);
    }

    /// Removes every point, keeping the storage.
    pub fn clear(&mut self) {
        self.truncate(0);
    }

    /// Keeps the first `len` points.
    pub fn truncate(&mut self, len: usize) {
        let n = self.n;
        self.t.truncate(len);
        self.q.truncate(len * n);
        self.qd.truncate(len * n);
        self.qdd.truncate(len * n);
        self.residual.truncate(len);
        self.iterations.truncate(len);
        self.cond.truncate(len);
    }

    /// Appends a point. Times must increase; allocation-free within the capacity.
    pub fn push(&mut self, rec: &StepRecord<'_>) {
        let n = self.n;
        assert!(
            rec.q.len() == n && rec.qd.len() == n && rec.qdd.len() == n,
            "Trajectory::push: wrong vector lengths"
        );
        debug_assert!(self.t.last().is_none_or(|&last| rec.t > last));
        self.t.push(rec.t);
        by_size!(n, extend_each(n, [&mut self.q, &mut self.qd, &mut self.qdd], [rec.q, rec.qd, rec.qdd]));
        self.residual.push(rec.residual);
        self.iterations.push(u32::try_from(rec.iterations).unwrap_or(u32::MAX));
        self.cond.push(rec.cond);
    }

    /// Declares wrapped coordinates `(index, lo, hi)` so [`Trajectory::sample`] interpolates
    /// them across the wrap. (Copies into existing storage when it fits.)
    pub fn set_wrap(&mut self, wrap: &[(usize, f64, f64)]) {
        self.wrap.clear();
        self.wrap.extend_from_slice(wrap);
    }

    /// The wrapped coordinates.
    pub fn wrap(&self) -> &[(usize, f64, f64)] {
        &self.wrap
    }

    /// Time of point i.
    pub fn time(&self, i: usize) -> f64 {
        self.t[i]
    }

    /// All times.
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// Coordinates at point i.
    pub fn q(&self, i: usize) -> &[f64] {
        &self.q[i * self.n..(i + 1) * self.n]
    }

    /// Velocities at point i.
    pub fn qd(&self, i: usize) -> &[f64] {
        &self.qd[i * self.n..(i + 1) * self.n]
    }

    /// Accelerations at point i.
    pub fn qdd(&self, i: usize) -> &[f64] {
        &self.qdd[i * self.n..(i + 1) * self.n]
    }

    /// `max |G|` at point i.
    pub fn residual(&self, i: usize) -> f64 {
        self.residual[i]
    }

    /// Newton iterations at point i.
    pub fn iterations(&self, i: usize) -> usize {
        self.iterations[i] as usize
    }

    /// Condition estimate of J at point i.
    pub fn cond(&self, i: usize) -> f64 {
        self.cond[i]
    }

    /// The largest stored residual (0 when empty).
    pub fn max_residual(&self) -> f64 {
        self.residual.iter().fold(0.0, |m, &r| m.max(r))
    }

    /// The interpolation end point i.
    pub fn knot(&self, i: usize) -> Knot<'_> {
        Knot { t: self.t[i], q: self.q(i), qd: self.qd(i) }
    }

    /// q and qd at time `t` by cubic Hermite interpolation between the neighbouring points.
    ///
    /// # Errors
    /// [`SampleError`] for a `t` outside the stored span (or an empty trajectory).
    pub fn sample(&self, t: f64, q_out: &mut [f64], qd_out: &mut [f64]) -> Result<(), SampleError> {
        let len = self.len();
        let (start, end) = match (self.t.first(), self.t.last()) {
            (Some(&a), Some(&b)) => (a, b),
            _ => (f64::NAN, f64::NAN),
        };
        if len == 0 || t.is_nan() || t < start || t > end {
            return Err(SampleError { t, start, end });
        }
        if len == 1 {
            q_out.copy_from_slice(self.q(0));
            qd_out.copy_from_slice(self.qd(0));
            return Ok(());
        }
        // the interval [t_k, t_k+1] holding t
        let k = self.t.partition_point(|&x| x <= t).clamp(1, len - 1) - 1;
        hermite(self.knot(k), self.knot(k + 1), t, &self.wrap, q_out, qd_out);
        Ok(())
    }
}

/// Cubic Hermite interpolation of q and qd between knots `a` and `b` at time `t`, unwrapping
/// the coordinates listed in `wrap` across the interval.
pub fn hermite(
    a: Knot<'_>,
    b: Knot<'_>,
    t: f64,
    wrap: &[(usize, f64, f64)],
    q_out: &mut [f64],
    qd_out: &mut [f64],
) {
    let h = b.t - a.t;
    let s = (t - a.t) / h;
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    let d00 = 6.0 * s2 - 6.0 * s;
    let d10 = 3.0 * s2 - 4.0 * s + 1.0;
    let d11 = 3.0 * s2 - 2.0 * s;
    for i in 0..q_out.len() {
        let (q0, q1) = (a.q[i], b.q[i]);
        let (v0, v1) = (a.qd[i], b.qd[i]);
        q_out[i] = h00 * q0 + h * h10 * v0 + h01 * q1 + h * h11 * v1;
        qd_out[i] = (d00 * (q0 - q1)) / h + d10 * v0 + d11 * v1;
    }
    for &(i, lo, hi) in wrap {
        let (q0, v0, v1) = (a.q[i], a.qd[i], b.qd[i]);
        let q1 = crate::newton::nearest_turn(b.q[i], q0, hi - lo);
        let q = h00 * q0 + h * h10 * v0 + h01 * q1 + h * h11 * v1;
        q_out[i] = crate::newton::wrap_angle(q, lo, hi);
        qd_out[i] = (d00 * (q0 - q1)) / h + d10 * v0 + d11 * v1;
    }
}

/// `to[k].extend_from_slice(from[k])` for vectors of length n: with n known (at most 6) the
/// copies are a few moves, not a `memcpy` call each (see `linalg::by_size`).
#[inline(always)]
fn extend_each<const N: usize>(n: usize, to: [&mut Vec<f64>; 3], from: [&[f64]; 3]) {
    let n = size::<N>(n);
    for (to, from) in to.into_iter().zip(from) {
        to.extend_from_slice(&from[..n]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dims(n: usize) -> Dims {
        Dims { n, m: n, ..Dims::default() }
    }

    #[test]
    fn hermite_reproduces_cubics_exactly() {
        // q(t) = t^3 - 2 t^2 + 0.5 t + 1 on a coarse grid
        let f = |t: f64| t * t * t - 2.0 * t * t + 0.5 * t + 1.0;
        let df = |t: f64| 3.0 * t * t - 4.0 * t + 0.5;
        let ddf = |t: f64| 6.0 * t - 4.0;
        let mut tr = Trajectory::with_capacity(dims(1), 4);
        for i in 0..4 {
            let t = 0.7 * i as f64;
            tr.push(&StepRecord {
                t,
                q: &[f(t)],
                qd: &[df(t)],
                qdd: &[ddf(t)],
                residual: 0.0,
                iterations: 1,
                cond: 1.0,
            });
        }
        let (mut q, mut qd) = ([0.0], [0.0]);
        for t in [0.0, 0.1, 0.69, 0.7, 1.5, tr.time(3)] {
            tr.sample(t, &mut q, &mut qd).unwrap();
            assert!((q[0] - f(t)).abs() < 1e-13, "{t}");
            assert!((qd[0] - df(t)).abs() < 1e-12, "{t}");
        }
        assert!(tr.sample(2.2, &mut q, &mut qd).is_err());
        assert!(tr.sample(-0.1, &mut q, &mut qd).is_err());
        assert_eq!(tr.iterations(2), 1);
        assert_eq!(tr.qdd(3), &[ddf(tr.time(3))]);
    }

    #[test]
    fn hermite_unwraps_angles() {
        use std::f64::consts::PI;
        // an angle turning at 1 rad/s through the wrap at pi
        let mut tr = Trajectory::with_capacity(dims(1), 2);
        tr.set_wrap(&[(0, -PI, PI)]);
        for (t, q) in [(0.0, PI - 0.1), (0.2, -PI + 0.1)] {
            tr.push(&StepRecord {
                t,
                q: &[q],
                qd: &[1.0],
                qdd: &[0.0],
                residual: 0.0,
                iterations: 0,
                cond: 1.0,
            });
        }
        let (mut q, mut qd) = ([0.0], [0.0]);
        tr.sample(0.05, &mut q, &mut qd).unwrap();
        assert!((q[0] - (PI - 0.05)).abs() < 1e-12 && (qd[0] - 1.0).abs() < 1e-12);
        tr.sample(0.15, &mut q, &mut qd).unwrap();
        assert!((q[0] - (-PI + 0.05)).abs() < 1e-12, "{q:?}");
    }
}
