//! The [`Dynamics`] trait: what a mechanism adds to its kinematics to be solved dynamically.

use crate::Mechanism;

/// How many ropes, reported applied forces and reaction bounds a dynamic model has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub struct DynDims {
    /// Ropes ([`Dynamics::rope`]).
    pub ropes: usize,
    /// Applied forces reported with their power ([`Dynamics::force_name`]).
    pub forces: usize,
    /// Bounds on reactions ([`Dynamics::reaction_bound`]).
    pub reaction_bounds: usize,
}

impl DynDims {
    /// No ropes, forces or reaction bounds.
    pub fn new() -> Self {
        Self::default()
    }

    /// These dimensions with `ropes` ropes.
    pub fn with_ropes(mut self, ropes: usize) -> Self {
        self.ropes = ropes;
        self
    }

    /// These dimensions with `forces` reported applied forces.
    pub fn with_forces(mut self, forces: usize) -> Self {
        self.forces = forces;
        self
    }

    /// These dimensions with `reaction_bounds` reaction bounds.
    pub fn with_reaction_bounds(mut self, reaction_bounds: usize) -> Self {
        self.reaction_bounds = reaction_bounds;
        self
    }
}

/// A rope: its name and the constraint row that holds its length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RopeInfo<'a> {
    /// The rope's name (`hoist`): the columns `<name>_tension` and `<name>_power`.
    pub name: &'a str,
    /// The constraint row that holds its length (a driven or locked length, `l(q) - l(t) = 0`,
    /// or a free length that determines it, such as `q8 - q8(t) = 0` for a rope over a
    /// sheave). In the dynamic equations this row acts along the rope's gradient dl/dq, not
    /// along the row's own gradient: the rope pulls along its free segment.
    pub row: usize,
}

/// The constraint row that drives an input, and how the row depends on the input's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveRow {
    /// The row (`q_i - u(t) = 0` for a driven coordinate).
    pub row: usize,
    /// dG_row/du, the row's derivative with respect to the input's value: -1 for
    /// `q_i - u(t) = 0`. The drive's force along the increasing input is `-du mu_row`.
    pub du: f64,
}

/// The reaction a [`ReactionBoundInfo`] bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Reaction {
    /// The tension of rope `k` (a rope cannot push: `tension >= 0`).
    Tension(usize),
    /// The multiplier of constraint row `i` (the face: the bank cannot pull).
    Row(usize),
    /// The force of the drive of input `i`, along the increasing input.
    Drive(usize),
}

/// One bound `lower <= reaction <= upper` (either side may be absent).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReactionBoundInfo<'a> {
    /// The bound's name (`hoist_taut`).
    pub name: &'a str,
    /// What it bounds.
    pub reaction: Reaction,
    /// Lower limit, if any.
    pub lower: Option<f64>,
    /// Upper limit, if any.
    pub upper: Option<f64>,
}

/// A mechanism with masses and forces: the constrained equations of motion
///
/// ```text
/// M(q, t) qdd + h(q, qd, t) = Q(q, qd, t) + D(q, t)^T mu,     G(q, t) = 0,
/// ```
///
/// D being J with the row of every rope replaced by its gradient dl/dq (see [`RopeInfo`]).
/// A rope's tension is `T = -mu_row` (its generalized force is `-T dl/dq`), a constraint
/// row's force is `mu_row`, an input's drive force is `-du mu_row` ([`DriveRow`]).
///
/// A model implements the mass matrix, the velocity-product terms, the applied forces and the
/// two energies; ropes, drives, reported forces and reaction bounds default to none. A model
/// with ropes implements [`Dynamics::rope`], [`Dynamics::rope_lengths`],
/// [`Dynamics::rope_gradients`] and [`Dynamics::rope_rates`]; with reported forces,
/// [`Dynamics::force_name`] and [`Dynamics::force_powers`]. Matrices are row-major, as in
/// [`Mechanism`]. No method allocates.
pub trait Dynamics: Mechanism {
    /// Numbers of ropes, reported forces and reaction bounds (default: none of each).
    fn dynamic_dims(&self) -> DynDims {
        DynDims::default()
    }

    /// The generalized mass matrix M(q, t), n x n, symmetric positive semi-definite (massless
    /// coordinates, such as a rope's free length, make it singular).
    fn mass_matrix(&self, q: &[f64], t: f64, u: &[[f64; 3]], m: &mut [f64]);
    /// The velocity-product terms h(q, qd, t) = (dM/dt) qd - dT/dq (Coriolis and centrifugal
    /// forces, and what a time-dependent M adds), length n.
    fn velocity_terms(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], h: &mut [f64]);
    /// The generalized applied forces Q(q, qd, t) (gravity, applied forces and torques, force
    /// driven inputs; not the ropes, whose tensions are reactions), length n.
    fn applied_forces(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], f: &mut [f64]);
    /// Kinetic energy T(q, qd, t) = qd^T M qd / 2 (J).
    fn kinetic_energy(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]]) -> f64;
    /// Potential energy V(q, t) of gravity (J; its datum is the model's).
    fn potential_energy(&self, q: &[f64], t: f64, u: &[[f64; 3]]) -> f64;

    /// M, h and Q together (what each evaluation of the solvers needs; the default calls the
    /// separate methods, generated code shares their subexpressions).
    #[allow(clippy::too_many_arguments)]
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
        self.mass_matrix(q, t, u, m);
        self.velocity_terms(q, qd, t, u, h);
        self.applied_forces(q, qd, t, u, f);
    }

    /// Rope `k`: its name and the row that holds its length (default: `rope`, row 0; models
    /// with ropes override it).
    fn rope(&self, k: usize) -> RopeInfo<'_> {
        let _ = k;
        RopeInfo { name: "rope", row: 0 }
    }
    /// Every rope's total length l(q, t) (free segments and wraps), length `ropes`.
    fn rope_lengths(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], _out: &mut [f64]) {}
    /// Every rope's gradient dl/dq, `ropes` x n row-major.
    fn rope_gradients(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], _out: &mut [f64]) {}
    /// Every rope's length rate dl/dt = (dl/dq) qd + dl/dt at fixed q, length `ropes`.
    fn rope_rates(&self, _q: &[f64], _qd: &[f64], _t: f64, _u: &[[f64; 3]], _out: &mut [f64]) {}

    /// The row that drives input `i` (all inputs, file order), if any (default: none; a
    /// force-driven input has none, its force is in Q).
    fn drive_row(&self, i: usize) -> Option<DriveRow> {
        let _ = i;
        None
    }

    /// Name of reported applied force `k` (its power is the column `<name>_power`).
    fn force_name(&self, k: usize) -> &str {
        let _ = k;
        "force"
    }
    /// The power F . v (or torque times angular velocity) of every reported applied force,
    /// from the force and its point's velocity (W), length `forces`.
    fn force_powers(&self, _q: &[f64], _qd: &[f64], _t: f64, _u: &[[f64; 3]], _out: &mut [f64]) {}

    /// Reaction bound `k` (default: named `reaction{k}`, no limits).
    fn reaction_bound(&self, k: usize) -> ReactionBoundInfo<'_> {
        ReactionBoundInfo { name: "reaction", reaction: Reaction::Row(k), lower: None, upper: None }
    }
}
