//! The syntax tree of a `.loop` file, as written (before name resolution).
//!
//! Every node carries the span of the source text it came from, so later stages can point at it.

use crate::syntax::span::Span;

/// A name as written, with its place.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    /// The name.
    pub name: String,
    /// Where it is written.
    pub span: Span,
}

/// A whole file: its statements in order.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct File {
    /// Statements in file order.
    pub items: Vec<Item>,
}

/// One statement (one logical line).
#[derive(Clone, Debug, PartialEq)]
pub struct Item {
    /// What it declares.
    pub kind: ItemKind,
    /// The whole statement.
    pub span: Span,
}

/// The statements of the language.
#[derive(Clone, Debug, PartialEq)]
pub enum ItemKind {
    /// `mechanism NAME ["description"]`
    Mechanism {
        /// The mechanism's name (becomes the generated type's name in CamelCase).
        name: Ident,
        /// Optional free text.
        description: Option<String>,
    },
    /// `param NAME = EXPR` (a constant expression: the default, overridable at run time)
    Param {
        /// Parameter name.
        name: Ident,
        /// Default value.
        value: Expr,
    },
    /// `let NAME = EXPR`: a named scalar or vector expression, substituted where used.
    Let {
        /// Name.
        name: Ident,
        /// Definition.
        value: Expr,
    },
    /// `coord NAME [= GUESS] [in LO .. HI]`
    Coord {
        /// Coordinate name.
        name: Ident,
        /// Initial guess (default 0).
        guess: Option<Expr>,
        /// Allowed range.
        range: Option<(Expr, Expr)>,
    },
    /// `input NAME(t) = EXPR` or `input NAME(t) supplied`
    Input {
        /// Input name.
        name: Ident,
        /// The name of the time variable as written (`t` in `NAME(t)`); `None` if omitted.
        time_var: Option<Ident>,
        /// How its value is known.
        def: InputDef,
    },
    /// `frame NAME = TRANSFORM`, where TRANSFORM is a product (`*`) of `rotate(AXIS, ANGLE)`,
    /// `shift(X, Y[, Z])` and names of other frames, applied right to left to local coordinates.
    Frame {
        /// Frame name.
        name: Ident,
        /// The transform expression.
        transform: Expr,
    },
    /// `point NAME [in FRAME] = VECTOR-EXPR`
    Point {
        /// Point name.
        name: Ident,
        /// The frame its coordinates are given in (default: that of the points it refers to,
        /// or the world).
        frame: Option<Ident>,
        /// Its position.
        value: Expr,
    },
    /// `loop NAME: P == Q` (point coincidence: N.x, N.y and in space N.z)
    Loop {
        /// Loop name.
        name: Ident,
        /// Left side (a vector expression).
        lhs: Expr,
        /// Right side.
        rhs: Expr,
    },
    /// `constraint NAME: LHS = RHS`
    Constraint {
        /// Constraint name.
        name: Ident,
        /// Left side.
        lhs: Expr,
        /// Right side.
        rhs: Expr,
    },
    /// `bound [NAME:] A <= B [<= C]` (also `>=`, `<`, `>`): a chain of comparisons.
    Bound {
        /// Optional label.
        name: Option<Ident>,
        /// The operands of the chain, 2 or 3 of them.
        operands: Vec<Expr>,
        /// The comparison operators between consecutive operands.
        ops: Vec<CmpOp>,
    },
    /// `output NAME = EXPR`
    Output {
        /// Output name.
        name: Ident,
        /// Its value.
        value: Expr,
    },
    /// `equilibrium minimize EXPR` / `equilibrium maximize EXPR`: the potential is stationary on
    /// the constraint manifold (the missing closure equations of an under-actuated mechanism).
    Equilibrium {
        /// Optional label (`equilibrium NAME: minimize ...`).
        name: Option<Ident>,
        /// True for `minimize`, false for `maximize`.
        minimize: bool,
        /// The potential.
        potential: Expr,
    },
    /// `gravity VECTOR`: the acceleration of gravity, world components.
    Gravity {
        /// The vector.
        value: Expr,
    },
    /// `body NAME: mass = E, centre = P, inertia = E, angle = E` (planar) or
    /// `body NAME: mass = E, centre = P, inertia = (Ixx, Iyy, Izz, Ixy, Ixz, Iyz), frame = F`.
    Body {
        /// The body's name.
        name: Ident,
        /// `key = value` pairs as written.
        fields: Vec<(Ident, Expr)>,
    },
    /// `force NAME: at POINT = VECTOR`
    Force {
        /// Its name (the column `<name>_power`).
        name: Ident,
        /// The point it acts at.
        at: Ident,
        /// The force, world components.
        value: Expr,
    },
    /// `torque NAME: on BODY = EXPR`
    Torque {
        /// Its name.
        name: Ident,
        /// The body it acts on.
        body: Ident,
        /// The torque (planar: a scalar about the normal; spatial: a world vector).
        value: Expr,
    },
    /// `rope NAME: P, sheave(C, R, cw|ccw), ..., P (driven by INPUT | locked)`
    Rope {
        /// Its name (the columns `<name>_tension`, `<name>_power`).
        name: Ident,
        /// End points and sheaves, in order.
        path: Vec<Expr>,
        /// How its length is held.
        hold: RopeHold,
    },
}

/// How a rope's length is held.
#[derive(Clone, Debug, PartialEq)]
pub enum RopeHold {
    /// `driven by INPUT`: the input's drive holds it (the input is its length, or its free length).
    Driven(Ident),
    /// `locked`: held at its length at the start guesses.
    Locked(Span),
}

/// How an input's value is known.
#[derive(Clone, Debug, PartialEq)]
pub enum InputDef {
    /// `= EXPR`: a function of time, differentiated symbolically.
    Expr(Expr),
    /// `supplied`: value and first two derivatives are passed at run time.
    Supplied,
    /// `force = EXPR`: a force-driven input; its generalized force is given and its motion is
    /// computed (dynamics only).
    Force(Expr),
}

/// A comparison operator in a `bound`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CmpOp {
    /// `<=` or `<`
    Le,
    /// `>=` or `>`
    Ge,
}

/// An expression with its span.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    /// The expression.
    pub kind: ExprKind,
    /// Its source text.
    pub span: Span,
}

/// Binary operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^` (right associative, binds tighter than unary minus)
    Pow,
}

/// Expression forms. Whether an expression is a scalar, a vector or a frame transform is
/// decided by the checker, not the parser.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number literal (may be non-finite if written too large: the checker rejects it).
    Number(f64),
    /// A name: parameter, coordinate, input, let, point, frame, `t`, `pi`, `deg`, `origin`, or
    /// an axis name inside `rotate`.
    Name(String),
    /// `-e`
    Neg(Box<Expr>),
    /// `a op b`
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// `f(args..)`
    Call(Ident, Vec<Expr>),
    /// `(a, b)` or `(a, b, c)`: a vector. (A parenthesized single expression is not a tuple.)
    Tuple(Vec<Expr>),
    /// `e deg`: degrees to radians (postfix unit).
    Deg(Box<Expr>),
}
