//! The result of a dynamics run: one record per grid point.

use crate::baumgarte::Stats;
use crate::bounds::BoundInterval;

/// How the least-squares points of an inverse-dynamics run went (points where D is not square
/// or not regular).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct LeastSquares {
    /// Points solved by minimum-norm least squares.
    pub points: usize,
    /// The smallest numerical rank of D^T among them (`None` when there are none).
    pub min_rank: Option<usize>,
    /// The largest force residual max|D^T mu - (M qdd + h - Q)| among them (N or N m): the
    /// part of the motion the constraints cannot produce.
    pub max_force_residual: f64,
}

/// The result of [`simulate`](super::simulate) or [`inverse_dynamics`](super::inverse_dynamics):
/// per grid point the state, the multipliers and what they mean (rope tensions, drive forces),
/// powers and energies, with the reaction-bound intervals. Flat vectors, read through the
/// accessors.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct DynamicsRun {
    /// Coordinates.
    pub n: usize,
    /// Constraint rows (multipliers per point).
    pub m: usize,
    /// Ropes.
    pub ropes: usize,
    /// Reported applied forces.
    pub forces: usize,
    /// The inputs reported as drives (a drive row that is not a rope's row), in file order.
    pub drives: Vec<usize>,
    /// Grid times.
    pub t: Vec<f64>,
    /// q, n per point.
    pub q_flat: Vec<f64>,
    /// qd, n per point.
    pub qd_flat: Vec<f64>,
    /// qdd, n per point.
    pub qdd_flat: Vec<f64>,
    /// The multipliers mu of `M qdd + h = Q + D^T mu` (the row forces), m per point.
    pub mu_flat: Vec<f64>,
    /// Rope tensions T = -mu_row, `ropes` per point.
    pub tension_flat: Vec<f64>,
    /// Rope powers -T dl/dt delivered to the mechanism, `ropes` per point.
    pub rope_power_flat: Vec<f64>,
    /// Drive forces along the increasing input, one per entry of `drives` per point.
    pub drive_force_flat: Vec<f64>,
    /// Drive powers (force times the input's rate), as `drive_force_flat`.
    pub drive_power_flat: Vec<f64>,
    /// Powers F . v of the reported applied forces, `forces` per point.
    pub force_power_flat: Vec<f64>,
    /// Kinetic energy per point.
    pub kinetic_energy: Vec<f64>,
    /// Potential energy per point.
    pub potential_energy: Vec<f64>,
    /// max|G| per point.
    pub max_g: Vec<f64>,
    /// max|J qd + G_t| per point.
    pub max_gdot: Vec<f64>,
    /// Every excursion of a reaction past its bound, located in time.
    pub intervals: Vec<BoundInterval>,
    /// The least-squares points of an inverse run.
    pub least_squares: LeastSquares,
    /// Integrator work of a forward run.
    pub stats: Stats,
}

fn row(v: &[f64], w: usize, k: usize) -> &[f64] {
    &v[k * w..(k + 1) * w]
}

impl DynamicsRun {
    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if there are no grid points.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// q at point k.
    pub fn q(&self, k: usize) -> &[f64] {
        row(&self.q_flat, self.n, k)
    }

    /// qd at point k.
    pub fn qd(&self, k: usize) -> &[f64] {
        row(&self.qd_flat, self.n, k)
    }

    /// qdd at point k.
    pub fn qdd(&self, k: usize) -> &[f64] {
        row(&self.qdd_flat, self.n, k)
    }

    /// The multipliers at point k.
    pub fn mu(&self, k: usize) -> &[f64] {
        row(&self.mu_flat, self.m, k)
    }

    /// Rope tensions at point k.
    pub fn tensions(&self, k: usize) -> &[f64] {
        row(&self.tension_flat, self.ropes, k)
    }

    /// Rope powers at point k.
    pub fn rope_powers(&self, k: usize) -> &[f64] {
        row(&self.rope_power_flat, self.ropes, k)
    }

    /// Drive forces at point k (one per entry of `drives`).
    pub fn drive_forces(&self, k: usize) -> &[f64] {
        row(&self.drive_force_flat, self.drives.len(), k)
    }

    /// Drive powers at point k.
    pub fn drive_powers(&self, k: usize) -> &[f64] {
        row(&self.drive_power_flat, self.drives.len(), k)
    }

    /// Applied-force powers at point k.
    pub fn force_powers(&self, k: usize) -> &[f64] {
        row(&self.force_power_flat, self.forces, k)
    }

    /// Total energy T + V at point k.
    pub fn energy(&self, k: usize) -> f64 {
        self.kinetic_energy[k] + self.potential_energy[k]
    }

    /// Total power delivered at point k: ropes, drives and reported applied forces.
    pub fn power(&self, k: usize) -> f64 {
        self.rope_powers(k).iter().chain(self.drive_powers(k)).chain(self.force_powers(k)).sum()
    }

    /// The largest max|G| over the run.
    pub fn max_drift(&self) -> f64 {
        self.max_g.iter().copied().fold(0.0, f64::max)
    }
}
