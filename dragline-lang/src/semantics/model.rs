//! The checked model: every name resolved, every expression a node of one [`Graph`].
//!
//! This is what the front end ([`crate::semantics::check`]) produces and what the derivative stage
//! ([`crate::symbolic::derive`]) and both back ends consume. Leaves are `Coord(i)`, `Param(i)`,
//! `Input{i, order}` and `Time`; nothing here refers back to the syntax tree except spans.

use crate::symbolic::graph::{Graph, Id};
use crate::syntax::span::Span;

/// A checked `.loop` model.
#[derive(Clone, Debug, Default)]
pub struct Model {
    /// `mechanism NAME`.
    pub name: String,
    /// Its optional description.
    pub description: Option<String>,
    /// Every expression of the model.
    pub graph: Graph,
    /// Parameters, file order.
    pub params: Vec<Param>,
    /// Unknown coordinates, file order.
    pub coords: Vec<Coord>,
    /// Inputs (symbolic and supplied), file order.
    pub inputs: Vec<Input>,
    /// Named points, file order, world coordinates.
    pub points: Vec<Point>,
    /// Scalar constraint rows G_i, file order (a loop contributes 2 or 3 consecutive rows).
    pub constraints: Vec<Constraint>,
    /// Operational bounds, file order.
    pub bounds: Vec<Bound>,
    /// Named outputs, file order.
    pub outputs: Vec<Output>,
    /// For each loop, the first points of its two sides (`loop l: E1 + v == F1` links E1 and
    /// F1): with the points' parents, the links of a drawing.
    pub loop_links: Vec<(usize, usize)>,
    /// The quasi-static closure, if the file has an `equilibrium` statement.
    pub equilibrium: Option<Equilibrium>,
    /// Bodies, forces and ropes, if the file has a `body`: the model is then in its dynamic
    /// view (inputs are coordinates, see [`crate::symbolic::dynamics::promote_inputs`]).
    pub dynamics: Option<crate::symbolic::dynamics::Spec>,
}

/// How an equilibrium closure was written into G.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClosureForm {
    /// One row `det [J ; grad V] = 0` (one free degree of freedom).
    Determinant,
    /// Rows `grad V + J^T lambda = 0` with multiplier coordinates `lambda.<constraint>`.
    Lagrange,
}

/// `equilibrium minimize V`: V is stationary on the constraint manifold.
#[derive(Clone, Debug)]
pub struct Equilibrium {
    /// The row name (`equilibrium` or the label).
    pub name: String,
    /// The potential V.
    pub potential: Id,
    /// `minimize` (true) or `maximize`.
    pub minimize: bool,
    /// The form of the added rows.
    pub form: ClosureForm,
    /// The statement.
    pub span: Span,
}

/// A parameter: a constant with a default, overridable at run time.
#[derive(Clone, Debug)]
pub struct Param {
    /// Name.
    pub name: String,
    /// Default value (finite).
    pub default: f64,
    /// Where it is declared.
    pub span: Span,
}

/// An unknown coordinate.
#[derive(Clone, Debug)]
pub struct Coord {
    /// Name.
    pub name: String,
    /// Initial guess: an expression of parameters only.
    pub guess: Id,
    /// Allowed range: expressions of parameters only.
    pub range: Option<(Id, Id)>,
    /// Where it is declared.
    pub span: Span,
}

/// How an input's value is known.
#[derive(Clone, Debug)]
pub enum InputKind {
    /// A function of time (and parameters): its value and first two time derivatives.
    Symbolic([Id; 3]),
    /// Value and derivatives passed at run time; `slot` is its index in the supplied array.
    Supplied {
        /// Position in the `u` slice.
        slot: usize,
    },
}

/// A time-driven input.
#[derive(Clone, Debug)]
pub struct Input {
    /// Name.
    pub name: String,
    /// Definition.
    pub kind: InputKind,
    /// Where it is declared.
    pub span: Span,
}

/// A named point in world coordinates.
#[derive(Clone, Debug)]
pub struct Point {
    /// Name.
    pub name: String,
    /// World x, y, z.
    pub world: [Id; 3],
    /// The point its definition starts from (`point B = A + ...` has parent A): the links of
    /// a drawing of the mechanism.
    pub parent: Option<usize>,
    /// Where it is declared.
    pub span: Span,
}

/// One scalar constraint row, `expr = 0`.
#[derive(Clone, Debug)]
pub struct Constraint {
    /// `N` for `constraint N:`, `N.x`/`N.y`/`N.z` for `loop N:`.
    pub name: String,
    /// The residual expression.
    pub expr: Id,
    /// The statement it comes from.
    pub span: Span,
}

/// An operational bound `lower <= expr <= upper`.
#[derive(Clone, Debug)]
pub struct Bound {
    /// Label, or the statement's source text.
    pub name: String,
    /// Source text of the bounded expression.
    pub expr_text: String,
    /// The bounded expression.
    pub expr: Id,
    /// Lower limit (an expression of parameters only).
    pub lower: Option<Id>,
    /// Upper limit (an expression of parameters only).
    pub upper: Option<Id>,
    /// The statement.
    pub span: Span,
}

/// A named scalar output.
#[derive(Clone, Debug)]
pub struct Output {
    /// Name.
    pub name: String,
    /// Value.
    pub expr: Id,
    /// Where it is declared.
    pub span: Span,
}

impl Model {
    /// Number of unknowns n.
    pub fn n(&self) -> usize {
        self.coords.len()
    }

    /// Number of constraint rows m.
    pub fn m(&self) -> usize {
        self.constraints.len()
    }

    /// Number of inputs supplied at run time.
    pub fn supplied(&self) -> usize {
        self.inputs.iter().filter(|i| matches!(i.kind, InputKind::Supplied { .. })).count()
    }

    /// The generated type's name: the mechanism name in CamelCase (`dragline_paper` ->
    /// `DraglinePaper`).
    pub fn type_name(&self) -> String {
        camel_case(&self.name)
    }
}

/// `snake_case` or `kebab-case` to `CamelCase`.
pub fn camel_case(name: &str) -> String {
    let mut out = String::new();
    for part in name.split(['_', '-']).filter(|p| !p.is_empty()) {
        let mut chars = part.chars();
        if let Some(c) = chars.next() {
            out.extend(c.to_uppercase());
            out.push_str(chars.as_str());
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, 'M');
    }
    out
}
