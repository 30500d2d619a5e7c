//! Every quantity a model is compiled to, and a [`Table`] holding one value per quantity.
//!
//! The derivative stage, the trig expansion, the Rust emitter, the run-time evaluator and the
//! checked-mode code all iterate [`Quantity::ALL`] instead of keeping their own lists. Adding
//! a quantity is a variant here (with its row in each method below) plus its derivation in
//! [`crate::symbolic::derive`]; every back end then picks it up.

use crate::semantics::model::Model;
use std::ops::{Index, IndexMut};

/// A quantity computed from a model, as graph roots ([`crate::symbolic::derive::Derived`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Quantity {
    /// G(q, t), the constraint residuals.
    Residual,
    /// J = dG/dq.
    Jacobian,
    /// G_t = dG/dt at fixed q.
    GT,
    /// G_tt = d2G/dt2 at fixed q.
    GTt,
    /// J_t = dJ/dt at fixed q.
    JT,
    /// gamma, the acceleration right-hand side: J qdd = gamma.
    Gamma,
    /// World positions of the points.
    Points,
    /// World velocities of the points.
    PointVelocities,
    /// The named outputs.
    Outputs,
    /// The bounded expressions.
    Bounds,
}

/// How a quantity's roots are laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// One value per constraint row (m).
    Rows,
    /// One row per constraint, one column per coordinate (m x n, row-major).
    RowsByCoords,
    /// x, y and z of every point.
    Points,
    /// One value per output.
    Outputs,
    /// One value per bound.
    Bounds,
}

impl Layout {
    /// Number of rows for `model`.
    pub fn rows(self, model: &Model) -> usize {
        match self {
            Layout::Rows | Layout::RowsByCoords => model.m(),
            Layout::Points => model.points.len(),
            Layout::Outputs => model.outputs.len(),
            Layout::Bounds => model.bounds.len(),
        }
    }

    /// Values per row: 1 for a vector.
    pub fn cols(self, model: &Model) -> usize {
        match self {
            Layout::RowsByCoords => model.n(),
            Layout::Points => 3,
            Layout::Rows | Layout::Outputs | Layout::Bounds => 1,
        }
    }

    /// True for the quantities with one row per constraint (G and its derivatives).
    pub fn per_constraint(self) -> bool {
        matches!(self, Layout::Rows | Layout::RowsByCoords)
    }
}

impl Quantity {
    /// Number of quantities.
    pub const COUNT: usize = 10;

    /// Every quantity, in the order they are derived and emitted (a quantity's derivation may
    /// use those before it).
    pub const ALL: [Quantity; Quantity::COUNT] = [
        Quantity::Residual,
        Quantity::Jacobian,
        Quantity::GT,
        Quantity::GTt,
        Quantity::JT,
        Quantity::Gamma,
        Quantity::Points,
        Quantity::PointVelocities,
        Quantity::Outputs,
        Quantity::Bounds,
    ];

    /// Position in [`Quantity::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name of the generated function and of the core trait's method.
    pub fn method(self) -> &'static str {
        match self {
            Quantity::Residual => "residual",
            Quantity::Jacobian => "jacobian",
            Quantity::GT => "g_t",
            Quantity::GTt => "g_tt",
            Quantity::JT => "j_t",
            Quantity::Gamma => "gamma",
            Quantity::Points => "points",
            Quantity::PointVelocities => "point_velocities",
            Quantity::Outputs => "outputs",
            Quantity::Bounds => "bound_values",
        }
    }

    /// The name in messages, printed equations and `check`'s graph sizes.
    pub fn symbol(self) -> &'static str {
        match self {
            Quantity::Residual => "G",
            Quantity::Jacobian => "J",
            Quantity::GT => "G_t",
            Quantity::GTt => "G_tt",
            Quantity::JT => "J_t",
            Quantity::Gamma => "gamma",
            Quantity::Points => "points",
            Quantity::PointVelocities => "point_velocities",
            Quantity::Outputs => "outputs",
            Quantity::Bounds => "bounds",
        }
    }

    /// How the roots are laid out.
    pub fn layout(self) -> Layout {
        match self {
            Quantity::Residual | Quantity::GT | Quantity::GTt | Quantity::Gamma => Layout::Rows,
            Quantity::Jacobian | Quantity::JT => Layout::RowsByCoords,
            Quantity::Points | Quantity::PointVelocities => Layout::Points,
            Quantity::Outputs => Layout::Outputs,
            Quantity::Bounds => Layout::Bounds,
        }
    }

    /// True if it depends on the velocities qd (the generated function takes `qd`).
    pub fn reads_velocities(self) -> bool {
        matches!(self, Quantity::Gamma | Quantity::PointVelocities)
    }

    /// True if the small layout also emits a `<method>_checked` twin that reports domain
    /// errors: the solvers' quantities (positions and outputs derive from them).
    pub fn checked_twin(self) -> bool {
        matches!(
            self,
            Quantity::Residual | Quantity::Jacobian | Quantity::GT | Quantity::GTt | Quantity::Gamma
        )
    }

    /// True if the run-time evaluator's domain check evaluates it.
    pub fn domain_checked(self) -> bool {
        self.checked_twin() || matches!(self, Quantity::Points | Quantity::Outputs)
    }

    /// The generated function's documentation (small layout: the value is returned).
    pub fn doc(self) -> &'static str {
        match self {
            Quantity::Residual => "G(q, t): the constraint residuals.",
            Quantity::Jacobian => "J = dG/dq, row-major.",
            Quantity::GT => "G_t = dG/dt at fixed q (through the inputs).",
            Quantity::GTt => "G_tt = d2G/dt2 at fixed q.",
            Quantity::JT => "J_t = dJ/dt at fixed q (the paper's h_tq).",
            Quantity::Gamma => {
                "gamma = -(J qd)_q qd - 2 J_t qd - G_tt: the acceleration right-hand side, J qdd = gamma."
            }
            Quantity::Points => "World positions of every point.",
            Quantity::PointVelocities => "World velocities of every point.",
            Quantity::Outputs => "Every named output.",
            Quantity::Bounds => "The value of every bounded expression.",
        }
    }

    /// The documentation of the large layout's function, which writes into `out` (for a
    /// matrix: its values at J's pattern).
    pub fn doc_into(self) -> &'static str {
        match self {
            Quantity::Residual => "G(q, t) into `out`.",
            Quantity::Jacobian => "J's entries at `JACOBIAN_PATTERN`, in its order.",
            Quantity::GT => "G_t = dG/dt at fixed q into `out`.",
            Quantity::GTt => "G_tt at fixed q into `out`.",
            Quantity::JT => {
                "J_t = dJ/dt at `JACOBIAN_PATTERN` (J_t is zero wherever J is structurally zero)."
            }
            Quantity::Gamma => "gamma = -(J qd)_q qd - 2 J_t qd - G_tt into `out` (J qdd = gamma).",
            Quantity::Points => "World positions of every point into `out`.",
            Quantity::PointVelocities => "World velocities of every point into `out`.",
            Quantity::Outputs => "Every named output into `out`.",
            Quantity::Bounds => "The value of every bounded expression into `out`.",
        }
    }
}

/// One `T` per [`Quantity`], indexed by it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Table<T>([T; Quantity::COUNT]);

impl<T> Table<T> {
    /// The table of `f(q)` for every quantity, computed in [`Quantity::ALL`] order.
    pub fn from_fn(mut f: impl FnMut(Quantity) -> T) -> Self {
        Table(Quantity::ALL.map(&mut f))
    }

    /// Every quantity with its value, in [`Quantity::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Quantity, &T)> {
        Quantity::ALL.into_iter().zip(&self.0)
    }

    /// The table of `f(q, value)`.
    pub fn map<U>(&self, mut f: impl FnMut(Quantity, &T) -> U) -> Table<U> {
        Table::from_fn(|q| f(q, &self[q]))
    }

    /// The table of `f(q, value)`, stopping at the first error.
    pub fn try_map<U, E>(&self, mut f: impl FnMut(Quantity, &T) -> Result<U, E>) -> Result<Table<U>, E> {
        let mut out = Vec::with_capacity(Quantity::COUNT);
        for (q, v) in self.iter() {
            out.push(f(q, v)?);
        }
        match out.try_into() {
            Ok(values) => Ok(Table(values)),
            Err(_) => unreachable!("one value per quantity"),
        }
    }
}

impl<T> Index<Quantity> for Table<T> {
    type Output = T;
    fn index(&self, q: Quantity) -> &T {
        &self.0[q.index()]
    }
}

impl<T> IndexMut<Quantity> for Table<T> {
    fn index_mut(&mut self, q: Quantity) -> &mut T {
        &mut self.0[q.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_lists_every_quantity_once_at_its_index() {
        for (k, q) in Quantity::ALL.into_iter().enumerate() {
            assert_eq!(q.index(), k, "{q:?}");
        }
        let mut methods: Vec<&str> = Quantity::ALL.iter().map(|q| q.method()).collect();
        methods.sort_unstable();
        methods.dedup();
        assert_eq!(methods.len(), Quantity::COUNT);
    }

    #[test]
    fn a_table_is_indexed_by_quantity() {
        let mut t = Table::from_fn(|q| q.symbol().len());
        t[Quantity::Gamma] = 0;
        assert_eq!(t[Quantity::Jacobian], 1);
        assert_eq!(t[Quantity::GTt], 4);
        assert_eq!(t.iter().filter(|(_, &v)| v == 0).map(|(q, _)| q).collect::<Vec<_>>(), [Quantity::Gamma]);
        let doubled = t.try_map(|_, &v| Ok::<_, ()>(2 * v)).unwrap();
        assert_eq!(doubled[Quantity::Points], 12);
    }
}
