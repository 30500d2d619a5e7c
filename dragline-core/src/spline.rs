//! Tabulated inputs (field-recorded rope lengths): a natural cubic spline through the samples,
//! C2, so its value, first and second derivatives are continuous and consistent with each
//! other, as the velocity and acceleration solves need.
//!
//! Natural end conditions (zero second derivative at both ends) reproduce linear data exactly.
//! Outside the sampled interval the spline is not extrapolated: values are NaN, which the
//! solvers report as a non-finite input at that time.

use crate::track::InputSource;
use std::fmt;

/// Why samples cannot make a spline. `row` is the 0-based sample index.
#[derive(Clone, Debug, PartialEq)]
pub enum SplineError {
    /// Fewer than two samples.
    TooFew {
        /// How many there are.
        count: usize,
    },
    /// A time or value is NaN or infinite.
    NonFinite {
        /// The sample.
        row: usize,
    },
    /// Times must increase strictly.
    NotIncreasing {
        /// The sample whose time is not after the previous one.
        row: usize,
        /// Its time.
        t: f64,
        /// The previous time.
        previous: f64,
    },
}

impl fmt::Display for SplineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SplineError::TooFew { count } => write!(f, "a spline needs at least 2 samples, found {count}"),
            SplineError::NonFinite { row } => write!(f, "sample {row} is not a finite number"),
            SplineError::NotIncreasing { row, t, previous } if t == previous => {
                write!(f, "sample {row} repeats the time t = {t} s")
            }
            SplineError::NotIncreasing { row, t, previous } => {
                write!(
                    f,
                    "sample {row} at t = {t} s comes before the previous t = {previous} s: times must increase"
                )
            }
        }
    }
}

impl std::error::Error for SplineError {}

/// A natural cubic spline.
#[derive(Clone, Debug)]
pub struct CubicSpline {
    t: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl CubicSpline {
    /// Interpolates `(t[i], y[i])`; times strictly increasing.
    ///
    /// # Errors
    /// [`SplineError`] for fewer than 2 samples, a non-finite sample, or times that do not
    /// increase.
    pub fn new(t: Vec<f64>, y: Vec<f64>) -> Result<CubicSpline, SplineError> {
        let n = t.len().min(y.len());
        if n < 2 {
            return Err(SplineError::TooFew { count: n });
        }
        for i in 0..n {
            if !t[i].is_finite() || !y[i].is_finite() {
                return Err(SplineError::NonFinite { row: i });
            }
            if i > 0 && t[i] <= t[i - 1] {
                return Err(SplineError::NotIncreasing { row: i, t: t[i], previous: t[i - 1] });
            }
        }
        // tridiagonal system for the interior second derivatives (Thomas algorithm)
        let mut m = vec![0.0; n];
        if n > 2 {
            let h: Vec<f64> = (0..n - 1).map(|i| t[i + 1] - t[i]).collect();
            let k = n - 2;
            let (mut diag, mut rhs) = (vec![0.0; k], vec![0.0; k]);
            for i in 0..k {
                diag[i] = 2.0 * (h[i] + h[i + 1]);
                rhs[i] = 6.0 * ((y[i + 2] - y[i + 1]) / h[i + 1] - (y[i + 1] - y[i]) / h[i]);
            }
            for i in 1..k {
                let w = h[i] / diag[i - 1];
                diag[i] -= w * h[i];
                rhs[i] -= w * rhs[i - 1];
            }
            m[k] = rhs[k - 1] / diag[k - 1];
            for i in (0..k - 1).rev() {
                m[i + 1] = (rhs[i] - h[i + 1] * m[i + 2]) / diag[i];
            }
        }
        Ok(CubicSpline { t: t[..n].to_vec(), y: y[..n].to_vec(), m })
    }

    /// The sampled interval.
    pub fn range(&self) -> (f64, f64) {
        (self.t[0], self.t[self.t.len() - 1])
    }

    /// `[value, first derivative, second derivative]` at `t`; NaN outside the range.
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let (lo, hi) = self.range();
        if !(lo..=hi).contains(&t) {
            return [f64::NAN; 3];
        }
        let i = self.t.partition_point(|&k| k <= t).clamp(1, self.t.len() - 1) - 1;
        let h = self.t[i + 1] - self.t[i];
        let (a, b) = ((self.t[i + 1] - t) / h, (t - self.t[i]) / h);
        let (m0, m1, y0, y1) = (self.m[i], self.m[i + 1], self.y[i], self.y[i + 1]);
        let value = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let slope = (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
        let curvature = a * m0 + b * m1;
        [value, slope, curvature]
    }
}

/// One spline per supplied input, as an [`InputSource`].
#[derive(Clone, Debug, Default)]
pub struct SplineInputs {
    /// The splines, in supplied-input order.
    pub splines: Vec<CubicSpline>,
}

impl InputSource for SplineInputs {
    fn inputs_at(&mut self, t: f64, u: &mut [[f64; 3]]) {
        for (slot, s) in u.iter_mut().zip(&self.splines) {
            *slot = s.eval(t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_linear_data_exactly() {
        let t: Vec<f64> = (0..=10).map(|k| k as f64).collect();
        let y: Vec<f64> = t.iter().map(|t| 75.0 - 1.32 * t).collect();
        let s = CubicSpline::new(t, y).unwrap();
        for k in 0..=100 {
            let t = k as f64 * 0.1;
            let [v, d1, d2] = s.eval(t);
            assert!((v - (75.0 - 1.32 * t)).abs() < 1e-12 && (d1 + 1.32).abs() < 1e-12 && d2.abs() < 1e-12);
        }
    }

    #[test]
    fn derivatives_are_consistent_and_continuous() {
        let t: Vec<f64> = (0..=20).map(|k| 0.1 * k as f64 + 0.01 * (k % 3) as f64).collect();
        let y: Vec<f64> = t.iter().map(|t| (2.0 * t).sin()).collect();
        let s = CubicSpline::new(t, y).unwrap();
        let h = 1e-6;
        for k in 1..199 {
            let x = 0.01 * k as f64;
            let (p, c, m) = (s.eval(x + h), s.eval(x), s.eval(x - h));
            assert!(((p[0] - m[0]) / (2.0 * h) - c[1]).abs() < 1e-6, "slope at {x}");
            // at a knot the third derivative jumps: O(h) error there
            assert!(((p[1] - m[1]) / (2.0 * h) - c[2]).abs() < 1e-4, "curvature at {x}");
            assert!((c[0] - (2.0 * x).sin()).abs() < 2e-3, "interpolates sin at {x}");
        }
        assert!(s.eval(-0.1)[0].is_nan() && s.eval(2.1)[0].is_nan());
    }

    #[test]
    fn bad_samples_are_rejected_by_row() {
        assert_eq!(CubicSpline::new(vec![0.0], vec![1.0]).unwrap_err(), SplineError::TooFew { count: 1 });
        assert_eq!(
            CubicSpline::new(vec![0.0, f64::NAN], vec![1.0, 2.0]).unwrap_err(),
            SplineError::NonFinite { row: 1 }
        );
        let e = CubicSpline::new(vec![0.0, 1.0, 1.0], vec![1.0, 2.0, 3.0]).unwrap_err();
        assert_eq!(e.to_string(), "sample 2 repeats the time t = 1 s");
        let e = CubicSpline::new(vec![0.0, 2.0, 1.0], vec![1.0, 2.0, 3.0]).unwrap_err();
        assert!(matches!(e, SplineError::NotIncreasing { row: 2, .. }));
    }
}
