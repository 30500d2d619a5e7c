//! [`Dynamics`] for a loaded model: M, h, Q, the energies, the ropes' lengths, gradients and
//! rates, and the loads' powers, each a tape of the roots `dragline_lang::symbolic::dynamics` derives.
//! A model without a `body` has none of these: its M, h and Q are zero (the CLI's `dynamics`
//! and `simulate` refuse it first).

use super::{LoadError, Model};
use dragline_core::dynamics::{DriveRow, Reaction, ReactionBoundInfo, RopeInfo};
use dragline_core::{DynDims, Dynamics};
use dragline_lang::evaluator::tape::Tape;
use dragline_lang::symbolic::dynamics::{self as dy, Reaction as SpecReaction};
use dragline_lang::symbolic::graph::Id;
use dragline_lang::Compiled;

/// The compiled programs of the dynamic quantities.
pub(super) struct DynTapes {
    mass: Tape,
    velocity_terms: Tape,
    applied_forces: Tape,
    /// M, h and Q in one program (shared subexpressions).
    terms: Tape,
    kinetic: Tape,
    potential: Tape,
    rope_lengths: Tape,
    rope_gradients: Tape,
    rope_rates: Tape,
    powers: Tape,
    /// The reaction bounds' limits that are given, in bound order, lower before upper.
    limits: Tape,
}

impl DynTapes {
    pub(super) fn compile(c: &Compiled) -> Result<Option<DynTapes>, LoadError> {
        let (Some(d), Some(spec)) = (&c.dynamics, &c.model.dynamics) else { return Ok(None) };
        let g = &c.model.graph;
        let tape = |roots: &[Id]| Tape::compile(g, roots).map_err(LoadError::Internal);
        let terms: Vec<Id> =
            d.mass_matrix.iter().chain(&d.velocity_terms).chain(&d.applied_forces).copied().collect();
        let limits: Vec<Id> =
            spec.reaction_bounds.iter().flat_map(|b| b.lower.into_iter().chain(b.upper)).collect();
        Ok(Some(DynTapes {
            mass: tape(&d.mass_matrix)?,
            velocity_terms: tape(&d.velocity_terms)?,
            applied_forces: tape(&d.applied_forces)?,
            terms: tape(&terms)?,
            kinetic: tape(&[d.kinetic_energy])?,
            potential: tape(&[d.potential_energy])?,
            rope_lengths: tape(&d.rope_lengths)?,
            rope_gradients: tape(&d.rope_gradients)?,
            rope_rates: tape(&d.rope_rates)?,
            powers: tape(&d.load_powers)?,
            limits: tape(&limits)?,
        }))
    }
}

impl Model {
    /// The model's bodies, forces and ropes, if it has a `body`.
    pub fn dynamic_spec(&self) -> Option<&dy::Spec> {
        self.compiled.model.dynamics.as_ref()
    }

    /// True if the file declares a body (the model is then in its dynamic view: its inputs are
    /// coordinates after its own, each held by a drive row named after it).
    pub fn is_dynamic(&self) -> bool {
        self.dyn_tapes.is_some()
    }

    fn spec(&self) -> Option<&dy::Spec> {
        self.compiled.model.dynamics.as_ref()
    }

    fn run_dyn(
        &self,
        pick: impl Fn(&DynTapes) -> &Tape,
        q: &[f64],
        qd: &[f64],
        t: f64,
        u: &[[f64; 3]],
        out: &mut [f64],
    ) {
        match &self.dyn_tapes {
            Some(d) => self.run(pick(d), q, qd, t, u, out),
            None => out.fill(0.0),
        }
    }

    fn scalar_dyn(
        &self,
        pick: impl Fn(&DynTapes) -> &Tape,
        q: &[f64],
        qd: &[f64],
        t: f64,
        u: &[[f64; 3]],
    ) -> f64 {
        let mut out = [0.0];
        self.run_dyn(pick, q, qd, t, u, &mut out);
        out[0]
    }
}

impl Dynamics for Model {
    fn dynamic_dims(&self) -> DynDims {
        match self.spec() {
            Some(s) => DynDims::new()
                .with_ropes(s.ropes.len())
                .with_forces(s.loads.len())
                .with_reaction_bounds(s.reaction_bounds.len()),
            None => DynDims::new(),
        }
    }

    fn mass_matrix(&self, q: &[f64], t: f64, u: &[[f64; 3]], m: &mut [f64]) {
        self.run_dyn(|d| &d.mass, q, &[], t, u, m);
    }

    fn velocity_terms(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], h: &mut [f64]) {
        self.run_dyn(|d| &d.velocity_terms, q, qd, t, u, h);
    }

    fn applied_forces(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], f: &mut [f64]) {
        self.run_dyn(|d| &d.applied_forces, q, qd, t, u, f);
    }

    fn kinetic_energy(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]]) -> f64 {
        self.scalar_dyn(|d| &d.kinetic, q, qd, t, u)
    }

    fn potential_energy(&self, q: &[f64], t: f64, u: &[[f64; 3]]) -> f64 {
        self.scalar_dyn(|d| &d.potential, q, &[], t, u)
    }

    fn dynamic_terms(
        &self,
        q: &[f64],
        qd: &[f64],
        t: f64,
        u: &[[f64; 3]],
        m: &mut [f64],
        h: &mut [f64],
        f: &mut [f64],
    ) {
        let Some(d) = &self.dyn_tapes else {
            m.fill(0.0);
            h.fill(0.0);
            f.fill(0.0);
            return;
        };
        let (nm, nh) = (m.len(), h.len());
        self.run_with(&d.terms, q, qd, t, u, |v| {
            m.copy_from_slice(&v[..nm]);
            h.copy_from_slice(&v[nm..nm + nh]);
            f.copy_from_slice(&v[nm + nh..]);
        });
    }

    fn rope(&self, k: usize) -> RopeInfo<'_> {
        match self.spec().and_then(|s| s.ropes.get(k)) {
            Some(r) => RopeInfo { name: &r.name, row: r.row },
            None => RopeInfo { name: "rope", row: 0 },
        }
    }

    fn rope_lengths(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.run_dyn(|d| &d.rope_lengths, q, &[], t, u, out);
    }

    fn rope_gradients(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.run_dyn(|d| &d.rope_gradients, q, &[], t, u, out);
    }

    fn rope_rates(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.run_dyn(|d| &d.rope_rates, q, qd, t, u, out);
    }

    fn drive_row(&self, i: usize) -> Option<DriveRow> {
        let row = (*self.spec()?.drive_rows.get(i)?)?;
        Some(DriveRow { row, du: -1.0 })
    }

    fn force_name(&self, k: usize) -> &str {
        self.spec().and_then(|s| s.loads.get(k)).map_or("force", |l| &l.name)
    }

    fn force_powers(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.run_dyn(|d| &d.powers, q, qd, t, u, out);
    }

    fn reaction_bound(&self, k: usize) -> ReactionBoundInfo<'_> {
        let fallback =
            ReactionBoundInfo { name: "reaction", reaction: Reaction::Row(k), lower: None, upper: None };
        let (Some(spec), Some(d)) = (self.spec(), &self.dyn_tapes) else { return fallback };
        let Some(b) = spec.reaction_bounds.get(k) else { return fallback };
        // this bound's limits' place among the given ones
        let slot: usize = spec.reaction_bounds[..k]
            .iter()
            .map(|b| b.lower.is_some() as usize + b.upper.is_some() as usize)
            .sum();
        let (lower, upper) = self.run_with(&d.limits, &[], &[], 0.0, &[], |v| {
            let lower = b.lower.map(|_| v[slot]);
            let upper = b.upper.map(|_| v[slot + b.lower.is_some() as usize]);
            (lower, upper)
        });
        let reaction = match b.reaction {
            SpecReaction::Tension(r) => Reaction::Tension(r),
            SpecReaction::Row(i) => Reaction::Row(i),
            SpecReaction::Drive(i) => Reaction::Drive(i),
        };
        ReactionBoundInfo { name: &b.name, reaction, lower, upper }
    }
}
