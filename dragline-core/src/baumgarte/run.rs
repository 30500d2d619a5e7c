//! The result of [`integrate`](super::integrate): one record per recorded grid point.

use super::Warning;

/// Integrator work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive method only).
    pub rejected: usize,
    /// Evaluations of the right-hand side (each one LU solve).
    pub evaluations: usize,
}

/// The result of [`integrate`](super::integrate): one record per recorded grid point (every
/// one by default, see [`BaumgarteOptions::record`](super::BaumgarteOptions::record)).
/// [`integrate_into`](super::integrate_into) reuses a run's buffers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BaumgarteRun {
    /// Number of coordinates.
    pub n: usize,
    /// The recorded grid points' times ([`crate::TimeGrid::time`]).
    pub t: Vec<f64>,
    /// Coordinates, n per grid point (use [`BaumgarteRun::q`]).
    pub q_flat: Vec<f64>,
    /// Velocities, n per grid point (use [`BaumgarteRun::qd`]).
    pub qd_flat: Vec<f64>,
    /// max|G_i| at each grid point.
    pub max_g: Vec<f64>,
    /// max|(J qd + G_t)_i| at each grid point: the velocity-level drift.
    pub max_gdot: Vec<f64>,
    /// Warnings about the settings.
    pub warnings: Vec<Warning>,
    /// Work done.
    pub stats: Stats,
}

impl BaumgarteRun {
    /// Empties the run for `n` coordinates, keeping its buffers, with room for `points` records.
    pub(super) fn reset(&mut self, n: usize, points: usize) {
        self.n = n;
        for v in [&mut self.t, &mut self.max_g, &mut self.max_gdot] {
            v.clear();
            v.reserve(points);
        }
        for v in [&mut self.q_flat, &mut self.qd_flat] {
            v.clear();
            v.reserve(points * n);
        }
        self.warnings.clear();
        self.stats = Stats::default();
    }

    /// Number of recorded grid points.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if there are no grid points.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// q at grid point k.
    ///
    /// # Panics
    ///
    /// If `k >= self.len()`.
    pub fn q(&self, k: usize) -> &[f64] {
        &self.q_flat[k * self.n..(k + 1) * self.n]
    }

    /// qd at grid point k.
    ///
    /// # Panics
    ///
    /// If `k >= self.len()`.
    pub fn qd(&self, k: usize) -> &[f64] {
        &self.qd_flat[k * self.n..(k + 1) * self.n]
    }

    /// Wraps coordinate `i` of every grid point into `[lo, hi)` for each `(i, lo, hi)` of `wrap`
    /// (angles: e.g. [`crate::full_turn_wraps`]). The integration itself runs on the unwrapped
    /// state, where a crank's angle grows continuously; this only changes how q is reported,
    /// as tracking reports it.
    pub fn wrap_coordinates(&mut self, wrap: &[(usize, f64, f64)]) {
        if self.n == 0 || wrap.is_empty() {
            return;
        }
        for q in self.q_flat.chunks_exact_mut(self.n) {
            crate::newton::wrap_coordinates(q, wrap);
        }
    }

    /// The largest max|G| over the run (position drift).
    pub fn max_drift(&self) -> f64 {
        self.max_g.iter().copied().fold(0.0, f64::max)
    }

    /// The largest max|J qd + G_t| over the run (velocity drift).
    pub fn max_velocity_drift(&self) -> f64 {
        self.max_gdot.iter().copied().fold(0.0, f64::max)
    }
}
