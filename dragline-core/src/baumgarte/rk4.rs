//! Classic fixed-step Runge-Kutta 4, one step per grid interval.

use super::system::System;
use crate::linalg::{by_size, size};
use crate::trajectory::TimeGrid;

/// Classic RK4 from the state `y` at the first point of `grid` (valid), one step per grid
/// interval, recording every grid point.
pub(crate) fn rk4<S: System>(rhs: &mut S, y: &mut [f64], grid: &TimeGrid) -> Result<(), S::Error> {
    let len = y.len();
    let n = rhs.n();
    let mut k1 = vec![0.0; len];
    let mut k2 = vec![0.0; len];
    let mut k3 = vec![0.0; len];
    let mut k4 = vec![0.0; len];
    let mut tmp = vec![0.0; len];
    let steps = grid.len() - 1;
    // Each grid point is recorded from the first stage of the step leaving it, which evaluates
    // G, J and G_t at exactly that state: one evaluation per step saved. The last point has no
    // step leaving it and is evaluated for its record alone.
    let mut t1 = grid.time(0);
    for k in 1..=steps {
        let t = t1;
        t1 = grid.time(k);
        let h = t1 - t;
        rhs.eval(t, y, &mut k1)?;
        rhs.record_evaluated(t, y)?;
        by_size!(n, stage_point(n, &mut tmp, y, 0.5 * h, &k1));
        rhs.eval(t + 0.5 * h, &tmp, &mut k2)?;
        by_size!(n, stage_point(n, &mut tmp, y, 0.5 * h, &k2));
        rhs.eval(t + 0.5 * h, &tmp, &mut k3)?;
        by_size!(n, stage_point(n, &mut tmp, y, h, &k3));
        rhs.eval(t1, &tmp, &mut k4)?;
        by_size!(n, rk4_update(n, y, h, [&k1, &k2, &k3, &k4]));
        rhs.stats().steps += 1;
    }
    rhs.record(grid.time(steps), y)
}

/// `out = y + a k` over the state (length 2 n).
#[inline(always)]
fn stage_point<const N: usize>(n: usize, out: &mut [f64], y: &[f64], a: f64, k: &[f64]) {
    let len = 2 * size::<N>(n);
    for ((o, y), k) in out[..len].iter_mut().zip(&y[..len]).zip(&k[..len]) {
        *o = y + a * k;
    }
}

/// RK4's update `y += h / 6 (k1 + 2 (k2 + k3) + k4)` over the state (length 2 n).
#[inline(always)]
fn rk4_update<const N: usize>(n: usize, y: &mut [f64], h: f64, k: [&[f64]; 4]) {
    let len = 2 * size::<N>(n);
    let [k1, k2, k3, k4] = k.map(|k| &k[..len]);
    for (i, y) in y[..len].iter_mut().enumerate() {
        *y += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
}
