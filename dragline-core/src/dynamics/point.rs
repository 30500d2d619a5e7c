//! What a dynamics run records at one point, from the state and the multipliers: rope
//! tensions and powers, drive forces and powers, applied-force powers, energies, reactions.

use super::run::DynamicsRun;
use super::{Dynamics, Reaction};

/// Buffers to turn one point's state and multipliers into its records (allocation-free per
/// point).
#[derive(Clone, Debug)]
pub(super) struct Reporter {
    /// Every input's `[v, v', v'']`.
    inputs: Vec<[f64; 3]>,
    /// The drive row and du of each reported drive (parallel to `DynamicsRun::drives`).
    drive_rows: Vec<(usize, f64)>,
    rope_rows: Vec<usize>,
    rates: Vec<f64>,
    powers: Vec<f64>,
}

impl Reporter {
    /// The reporter of `mech`, and an empty run with room for `points` points.
    pub(super) fn new<M: Dynamics + ?Sized>(mech: &M, points: usize) -> (Self, DynamicsRun) {
        let d = mech.dims();
        let dd = mech.dynamic_dims();
        let rope_rows: Vec<usize> = (0..dd.ropes).map(|k| mech.rope(k).row).collect();
        let mut drives = Vec::new();
        let mut drive_rows = Vec::new();
        for i in 0..d.inputs {
            if let Some(r) = mech.drive_row(i) {
                if !rope_rows.contains(&r.row) {
                    drives.push(i);
                    drive_rows.push((r.row, r.du));
                }
            }
        }
        let nd = drives.len();
        let run = DynamicsRun {
            n: d.n,
            m: d.m,
            ropes: dd.ropes,
            forces: dd.forces,
            drives,
            t: Vec::with_capacity(points),
            q_flat: Vec::with_capacity(points * d.n),
            qd_flat: Vec::with_capacity(points * d.n),
            qdd_flat: Vec::with_capacity(points * d.n),
            mu_flat: Vec::with_capacity(points * d.m),
            tension_flat: Vec::with_capacity(points * dd.ropes),
            rope_power_flat: Vec::with_capacity(points * dd.ropes),
            drive_force_flat: Vec::with_capacity(points * nd),
            drive_power_flat: Vec::with_capacity(points * nd),
            force_power_flat: Vec::with_capacity(points * dd.forces),
            kinetic_energy: Vec::with_capacity(points),
            potential_energy: Vec::with_capacity(points),
            max_g: Vec::with_capacity(points),
            max_gdot: Vec::with_capacity(points),
            intervals: Vec::with_capacity(4 * dd.reaction_bounds),
            ..DynamicsRun::default()
        };
        let rep = Reporter {
            inputs: vec![[0.0; 3]; d.inputs],
            drive_rows,
            rope_rows,
            rates: vec![0.0; dd.ropes],
            powers: vec![0.0; dd.forces],
        };
        (rep, run)
    }

    /// Appends point `(t, q, qd, qdd)` with multipliers `mu` and drifts `max_g`, `max_gdot`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn push<M: Dynamics + ?Sized>(
        &mut self,
        mech: &M,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        mu: &[f64],
        u: &[[f64; 3]],
        drift: (f64, f64),
        run: &mut DynamicsRun,
    ) {
        run.t.push(t);
        run.q_flat.extend_from_slice(q);
        run.qd_flat.extend_from_slice(qd);
        run.qdd_flat.extend_from_slice(qdd);
        run.mu_flat.extend_from_slice(mu);
        mech.rope_rates(q, qd, t, u, &mut self.rates);
        for (&row, rate) in self.rope_rows.iter().zip(&self.rates) {
            let tension = -mu[row];
            run.tension_flat.push(tension);
            run.rope_power_flat.push(-tension * rate);
        }
        mech.inputs(t, u, &mut self.inputs);
        for (&i, &(row, du)) in run.drives.iter().zip(&self.drive_rows) {
            let force = -du * mu[row];
            run.drive_force_flat.push(force);
            run.drive_power_flat.push(force * self.inputs[i][1]);
        }
        mech.force_powers(q, qd, t, u, &mut self.powers);
        run.force_power_flat.extend_from_slice(&self.powers);
        run.kinetic_energy.push(mech.kinetic_energy(q, qd, t, u));
        run.potential_energy.push(mech.potential_energy(q, t, u));
        run.max_g.push(drift.0);
        run.max_gdot.push(drift.1);
    }
}

/// The value of `reaction` given the multipliers `mu`.
pub(super) fn reaction_value<M: Dynamics + ?Sized>(mech: &M, reaction: Reaction, mu: &[f64]) -> f64 {
    match reaction {
        Reaction::Tension(k) => -mu[mech.rope(k).row],
        Reaction::Row(i) => mu[i],
        Reaction::Drive(i) => match mech.drive_row(i) {
            Some(r) => -r.du * mu[r.row],
            None => f64::NAN,
        },
    }
}

/// Every reaction bound's value given the multipliers `mu`, into `out`.
pub(super) fn reaction_values<M: Dynamics + ?Sized>(mech: &M, mu: &[f64], out: &mut [f64]) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = reaction_value(mech, mech.reaction_bound(k).reaction, mu);
    }
}
