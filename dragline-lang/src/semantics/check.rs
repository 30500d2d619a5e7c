//! Name resolution and checks: syntax tree -> [`Model`].
//!
//! Names resolve in any order (a point may use one defined further down); each `let`, point and
//! frame is built once, on first use, with cycle detection. Every problem becomes a
//! [`Diagnostic`] and checking goes on, so one run reports all of them.

use crate::semantics::model::{self, Model};
use crate::semantics::values::{Frame, Place, Value, Vector, Weight};
use crate::symbolic::graph::{Func, Graph, Id, Node};
use crate::syntax::ast::{self, BinOp, CmpOp, Expr, ExprKind, Item, ItemKind};
use crate::syntax::diag::{has_errors, Diagnostic};
use crate::syntax::span::Span;
use std::collections::{HashMap, HashSet};

mod dynamics;
#[cfg(test)]
mod tests;

/// Names with a fixed meaning, which declarations may not reuse.
const BUILTIN_NAMES: [&str; 4] = ["t", "pi", "deg", "origin"];
/// Rust keywords that cannot be raw identifiers (`r#self` is not allowed), so generated code
/// cannot use them as names (other keywords become `r#type`).
const NOT_RAW: [&str; 5] = ["self", "Self", "super", "crate", "_"];
/// Coordinate-accessor functions whose names may also be declared (`coord x`): a call
/// `x(P)` and a name `x` never look alike.
const AXES: [&str; 3] = ["x", "y", "z"];
/// Functions other than the unary ones of [`Func`].
const OTHER_FUNCTIONS: [&str; 10] =
    ["atan2", "hypot", "polar", "x", "y", "z", "dist", "norm", "rotate", "shift"];

/// Checks a parsed file. Returns the model if there were no errors, and every diagnostic
/// (errors and warnings) in source order.
pub fn check(file: &ast::File, src: &str) -> (Option<Model>, Vec<Diagnostic>) {
    let mut checker = Checker::new(file, src);
    checker.run();
    let mut diags = std::mem::take(&mut checker.diags);
    diags.sort_by_key(|d| d.span.start);
    if has_errors(&diags) {
        (None, diags)
    } else {
        (Some(checker.model), diags)
    }
}

/// What a name refers to.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Decl {
    Param(usize),
    Coord(usize),
    Input(usize),
    Let(usize),
    Point(usize),
    Frame(usize),
}

/// Which lazily built definition.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Slot {
    Let(usize),
    Frame(usize),
    Point(usize),
}

/// Resolution state of a lazily built definition.
#[derive(Clone, Debug)]
enum State {
    Todo,
    InProgress,
    Done(Value),
    Failed,
}

struct Checker<'a> {
    src: &'a str,
    items: &'a [Item],
    model: Model,
    diags: Vec<Diagnostic>,
    names: HashMap<String, (Decl, Span)>,
    used: HashSet<String>,
    lets: Vec<(&'a Item, &'a Expr, State)>,
    points: Vec<(&'a Item, Option<&'a ast::Ident>, &'a Expr, State)>,
    frames: Vec<(&'a Item, &'a Expr, State)>,
    /// Inside an input definition: the name its `(t)` gives the time variable.
    time_alias: Option<String>,
    /// How many lazily built definitions are being built inside each other (bounded, so a long
    /// chain of names defined in reverse order cannot overflow the stack).
    depth: usize,
}

/// The deepest chain of definitions built inside each other.
const MAX_DEFINITION_DEPTH: usize = 256;

impl<'a> Checker<'a> {
    fn new(file: &'a ast::File, src: &'a str) -> Self {
        Checker {
            src,
            items: &file.items,
            model: Model::default(),
            diags: Vec::new(),
            names: HashMap::new(),
            used: HashSet::new(),
            lets: Vec::new(),
            points: Vec::new(),
            frames: Vec::new(),
            time_alias: None,
            depth: 0,
        }
    }

    fn g(&mut self) -> &mut Graph {
        &mut self.model.graph
    }

    fn error(&mut self, span: Span, message: impl Into<String>) {
        self.diags.push(Diagnostic::error(span, message));
    }

    fn text(&self, span: Span) -> &'a str {
        self.src.get(span.start..span.end).unwrap_or("").trim()
    }

    fn run(&mut self) {
        self.declare_all();
        self.build_params();
        self.build_coords_and_inputs();
        // dependencies first; then, in file order, whatever is left (definitions on or above a
        // cycle, so the cycle is reported where the file order meets it)
        for slot in self.definition_order() {
            self.build_definition(slot);
        }
        let frames = (0..self.frames.len()).map(Slot::Frame);
        let points = (0..self.points.len()).map(Slot::Point);
        for slot in frames.chain(points).chain((0..self.lets.len()).map(Slot::Let)).collect::<Vec<_>>() {
            self.build_definition(slot);
        }
        self.check_statement_names();
        self.build_statements();
        self.build_dynamics();
        self.build_points();
        self.warn_unused();
    }

    /// Pass 1: register every declared name, so later passes resolve in any order.
    fn declare_all(&mut self) {
        let mut mechanism_seen = false;
        let (mut params, mut coords, mut inputs) = (0, 0, 0);
        let next = |n: &mut usize| {
            *n += 1;
            *n - 1
        };
        for item in self.items {
            let (name, decl) = match &item.kind {
                ItemKind::Mechanism { name, description } => {
                    if mechanism_seen {
                        self.error(name.span, "a file declares one `mechanism`; this is a second");
                    }
                    mechanism_seen = true;
                    let ty = model::camel_case(&name.name);
                    if NOT_RAW.contains(&ty.as_str()) || !ty.starts_with(|c: char| c.is_alphabetic()) {
                        let message = format!(
                            "mechanism `{}` cannot be a name: its Rust type name would be `{ty}`",
                            name.name
                        );
                        self.error(name.span, message);
                    }
                    self.model.name = name.name.clone();
                    self.model.description = description.clone();
                    continue;
                }
                ItemKind::Param { name, .. } => (name, Decl::Param(next(&mut params))),
                ItemKind::Coord { name, .. } => (name, Decl::Coord(next(&mut coords))),
                ItemKind::Input { name, .. } => (name, Decl::Input(next(&mut inputs))),
                ItemKind::Let { name, value } => {
                    self.lets.push((item, value, State::Todo));
                    (name, Decl::Let(self.lets.len() - 1))
                }
                ItemKind::Point { name, frame, value } => {
                    self.points.push((item, frame.as_ref(), value, State::Todo));
                    (name, Decl::Point(self.points.len() - 1))
                }
                ItemKind::Frame { name, transform } => {
                    self.frames.push((item, transform, State::Todo));
                    (name, Decl::Frame(self.frames.len() - 1))
                }
                ItemKind::Loop { .. }
                | ItemKind::Constraint { .. }
                | ItemKind::Bound { .. }
                | ItemKind::Output { .. }
                | ItemKind::Equilibrium { .. }
                | ItemKind::Gravity { .. }
                | ItemKind::Body { .. }
                | ItemKind::Force { .. }
                | ItemKind::Torque { .. }
                | ItemKind::Rope { .. } => continue,
            };
            self.declare(name, decl);
        }
        if !mechanism_seen {
            self.error(Span::new(0, 0), "expected a `mechanism NAME` statement naming the model");
        }
    }

    fn declare(&mut self, name: &ast::Ident, decl: Decl) {
        let n = name.name.as_str();
        if BUILTIN_NAMES.contains(&n) {
            self.error(name.span, format!("`{n}` is built in and cannot be declared"));
        } else if NOT_RAW.contains(&n) {
            self.error(name.span, format!("`{n}` cannot be a name: generated Rust cannot spell it"));
        } else if Func::from_name(n).is_some() || (OTHER_FUNCTIONS.contains(&n) && !AXES.contains(&n)) {
            self.error(name.span, format!("`{n}` is a built-in function and cannot be declared"));
        } else if let Some((_, first)) = self.names.get(n) {
            let (line, col) = crate::syntax::span::line_col(self.src, first.start);
            self.error(name.span, format!("`{n}` is already declared at line {line}:{col}"));
        } else {
            self.names.insert(n.to_string(), (decl, name.span));
        }
    }

    fn build_params(&mut self) {
        for item in self.items {
            if let ItemKind::Param { name, value } = &item.kind {
                let id = self.scalar(value);
                let default = match id.map(|id| self.model.graph.as_const(id)) {
                    Some(Some(v)) if v.is_finite() => v,
                    Some(Some(_)) => {
                        self.error(value.span, "parameter default is not a finite number");
                        0.0
                    }
                    Some(None) => {
                        let why = if self.leaves(id.unwrap_or(Id(0))).is_empty() {
                            "parameter default is not a finite number"
                        } else {
                            "parameter default must be a constant (use `let` for quantities derived from other names)"
                        };
                        self.error(value.span, why);
                        0.0
                    }
                    None => 0.0,
                };
                self.model.params.push(model::Param { name: name.name.clone(), default, span: item.span });
            }
        }
    }

    fn build_coords_and_inputs(&mut self) {
        for item in self.items {
            match &item.kind {
                ItemKind::Coord { name, guess, range } => {
                    let guess = match guess {
                        Some(e) => {
                            let id = self.param_only(e, "an initial guess");
                            self.finite_constant(id, e.span, "the initial guess");
                            id
                        }
                        None => self.g().constant(0.0),
                    };
                    let range = range.as_ref().map(|(lo, hi)| {
                        let (a, b) =
                            (self.param_only(lo, "a coordinate range"), self.param_only(hi, "a coordinate range"));
                        let ends = (
                            self.finite_constant(a, lo.span, "the range's lower end"),
                            self.finite_constant(b, hi.span, "the range's upper end"),
                        );
                        if let (Some(l), Some(h)) = ends {
                            if l > h {
                                let text = format!("{} .. {}", self.text(lo.span), self.text(hi.span));
                                self.error(lo.span, format!("the range {text} is empty: its lower end {l} is above its upper end {h}"));
                            }
                        }
                        (a, b)
                    });
                    let span = item.span;
                    self.model.coords.push(model::Coord { name: name.name.clone(), guess, range, span });
                }
                ItemKind::Input { name, time_var, def } => {
                    let kind = match def {
                        ast::InputDef::Supplied => {
                            let slot = self.model.supplied();
                            model::InputKind::Supplied { slot }
                        }
                        ast::InputDef::Expr(e) => {
                            self.time_alias = time_var.as_ref().map(|v| v.name.clone());
                            let value = self.scalar(e).unwrap_or(Id(0));
                            self.time_alias = None;
                            if self.leaves(value).iter().any(|n| !matches!(n, Node::Time | Node::Param(_))) {
                                self.error(e.span, "an input may depend only on time and parameters");
                            }
                            model::InputKind::Symbolic([value; 3])
                        }
                        // its motion is computed: no kinematic definition (dynamics only)
                        ast::InputDef::Force(_) => model::InputKind::Symbolic([self.g().constant(0.0); 3]),
                    };
                    let span = item.span;
                    self.model.inputs.push(model::Input { name: name.name.clone(), kind, span });
                }
                _ => {}
            }
        }
    }

    /// An expression that may use parameters but not coordinates, inputs or time.
    fn param_only(&mut self, e: &Expr, what: &str) -> Id {
        let id = self.scalar(e).unwrap_or(Id(0));
        if self.leaves(id).iter().any(|n| !matches!(n, Node::Param(_))) {
            self.error(e.span, format!("{what} may depend only on parameters and constants"));
        }
        id
    }

    /// The value of a parameter-only expression at the parameters' defaults, if finite; else a
    /// located error (`0/0`, `1e308*10`, or a limit that overflows through a parameter).
    fn finite_constant(&mut self, id: Id, span: Span, what: &str) -> Option<f64> {
        if self.leaves(id).iter().any(|n| !matches!(n, Node::Param(_))) {
            return None; // already reported as not constant
        }
        let params: Vec<f64> = self.model.params.iter().map(|p| p.default).collect();
        let tape = crate::evaluator::Tape::compile(&self.model.graph, &[id]).ok()?;
        let env = crate::evaluator::Env { q: &[], qd: &[], t: 0.0, params: &params, inputs: &[] };
        let mut out = [0.0];
        tape.eval(&env, &mut Vec::new(), &mut out);
        if out[0].is_finite() {
            Some(out[0])
        } else {
            self.error(
                span,
                format!("{what} `{}` is not a finite number (it is {})", self.text(span), out[0]),
            );
            None
        }
    }

    /// The distinct non-constant leaves reachable from `root`.
    fn leaves(&self, root: Id) -> Vec<Node> {
        let g = &self.model.graph;
        if root.index() >= g.len() {
            return Vec::new();
        }
        let mut seen = HashSet::new();
        let mut stack = vec![root];
        let mut out = Vec::new();
        while let Some(id) = stack.pop() {
            if !seen.insert(id) {
                continue;
            }
            let node = g.node(id);
            if node.is_leaf() {
                if !matches!(node, Node::Const(_)) {
                    out.push(node);
                }
            } else {
                stack.extend(node.children());
            }
        }
        out
    }

    /// Statement names are unique: constraints, loops and the equilibrium share one namespace
    /// (their rows are named after them), labeled bounds another, outputs a third.
    fn check_statement_names(&mut self) {
        let mut rows: HashMap<&str, Span> = HashMap::new();
        let mut bounds: HashMap<&str, Span> = HashMap::new();
        let mut outputs: HashMap<&str, Span> = HashMap::new();
        for item in self.items {
            let (seen, name, what) = match &item.kind {
                ItemKind::Constraint { name, .. } | ItemKind::Loop { name, .. } => {
                    (&mut rows, name, "a row name")
                }
                ItemKind::Equilibrium { name: Some(name), .. } => (&mut rows, name, "a row name"),
                ItemKind::Bound { name: Some(name), .. } => (&mut bounds, name, "a bound name"),
                ItemKind::Output { name, .. } => (&mut outputs, name, "an output name"),
                _ => continue,
            };
            if let Some(first) = seen.get(name.name.as_str()) {
                let (line, col) = crate::syntax::span::line_col(self.src, first.start);
                let message =
                    format!("`{}` is already {what}, first declared at line {line}:{col}", name.name);
                self.error(name.span, message);
            } else {
                seen.insert(name.name.as_str(), name.span);
            }
        }
    }

    fn build_statements(&mut self) {
        for item in self.items {
            let first = self.model.graph.len();
            match &item.kind {
                ItemKind::Constraint { name, lhs, rhs } => {
                    if let (Some(a), Some(b)) = (self.scalar(lhs), self.scalar(rhs)) {
                        let expr = self.g().sub(a, b);
                        self.push_constraint(name.name.clone(), expr, item.span);
                    }
                }
                ItemKind::Loop { name, lhs, rhs } => {
                    self.build_loop(item, name, lhs, rhs);
                    if let (Some(a), Some(b)) = (self.first_point(lhs), self.first_point(rhs)) {
                        self.model.loop_links.push((a, b));
                    }
                }
                ItemKind::Bound { operands, .. } if dynamics::is_reaction_bound(operands) => {}
                ItemKind::Bound { name, operands, ops } => {
                    self.build_bound(item, name.as_ref(), operands, ops)
                }
                ItemKind::Output { name, value } => {
                    if let Some(expr) = self.scalar(value) {
                        let span = item.span;
                        self.model.outputs.push(model::Output { name: name.name.clone(), expr, span });
                    }
                }
                _ => {}
            }
            self.model.graph.mark_origin(first, item.span);
        }
        // after every other constraint: the closure completes them
        let mut first: Option<Span> = None;
        for item in self.items {
            if let ItemKind::Equilibrium { name, minimize, potential } = &item.kind {
                if let Some(prev) = first {
                    let (line, col) = crate::syntax::span::line_col(self.src, prev.start);
                    self.error(
                        item.span,
                        format!("a model has one `equilibrium`; the first is at {line}:{col}"),
                    );
                    continue;
                }
                first = Some(item.span);
                let before = self.model.graph.len();
                self.build_equilibrium(item, name.as_ref(), *minimize, potential);
                self.model.graph.mark_origin(before, item.span);
            }
        }
        self.check_counts();
    }

    fn build_equilibrium(
        &mut self,
        item: &Item,
        label: Option<&ast::Ident>,
        minimize: bool,
        potential: &Expr,
    ) {
        let Some(v) = self.scalar(potential) else { return };
        let (n, m) = (self.model.n(), self.model.m());
        if m >= n {
            self.error(
                item.span,
                format!("an equilibrium closes free degrees of freedom, but the {m} constraints leave none of the {n} coordinates free"),
            );
            return;
        }
        let name = label.map_or("equilibrium".to_string(), |l| l.name.clone());
        let rows: Vec<Id> = self.model.constraints.iter().map(|c| c.expr).collect();
        let form = match crate::semantics::equilibrium::closure(&mut self.model.graph, &rows, n, v) {
            crate::semantics::equilibrium::Closure::Determinant(det) => {
                self.push_constraint(name.clone(), det, item.span);
                model::ClosureForm::Determinant
            }
            crate::semantics::equilibrium::Closure::Lagrange(eqs) => {
                for i in 0..rows.len() {
                    let cname = self.model.constraints[i].name.clone();
                    let guess = self.g().constant(0.0);
                    let span = item.span;
                    self.model.coords.push(model::Coord {
                        name: format!("lambda.{cname}"),
                        guess,
                        range: None,
                        span,
                    });
                }
                for (j, eq) in eqs.into_iter().enumerate() {
                    let cname = format!("{name}.{}", self.model.coords[j].name);
                    self.push_constraint(cname, eq, item.span);
                }
                model::ClosureForm::Lagrange
            }
        };
        self.model.equilibrium =
            Some(model::Equilibrium { name, potential: v, minimize, form, span: item.span });
    }

    fn push_constraint(&mut self, name: String, expr: Id, span: Span) {
        self.model.constraints.push(model::Constraint { name, expr, span });
    }

    fn build_loop(&mut self, item: &Item, name: &ast::Ident, lhs: &Expr, rhs: &Expr) {
        let (Some(a), Some(b)) = (self.vector(lhs), self.vector(rhs)) else { return };
        // the rows are in the two sides' frame if they share one, else in the world
        let (a, b) = self.common(a, b);
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let row = self.g().sub(a.c[k], b.c[k]);
            if k == 2 && self.model.graph.as_const(row) == Some(0.0) {
                continue; // planar loop: no z row
            }
            if self.model.graph.as_const(row) == Some(0.0) {
                self.diags.push(Diagnostic::warning(
                    item.span,
                    format!("loop row `{}.{axis}` is identically zero", name.name),
                ));
            }
            self.push_constraint(format!("{}.{axis}", name.name), row, item.span);
        }
    }

    fn build_bound(&mut self, item: &Item, label: Option<&ast::Ident>, operands: &[Expr], ops: &[CmpOp]) {
        let ids: Vec<Option<Id>> = operands.iter().map(|e| self.scalar(e)).collect();
        let Some(ids) = ids.into_iter().collect::<Option<Vec<Id>>>() else { return };
        let constant: Vec<bool> =
            ids.iter().map(|&id| self.leaves(id).iter().all(|n| matches!(n, Node::Param(_)))).collect();
        let mut values = Vec::with_capacity(ids.len());
        for (k, &id) in ids.iter().enumerate() {
            values.push(if constant[k] {
                self.finite_constant(id, operands[k].span, "a bound limit")
            } else {
                None
            });
            if constant[k] && values[k].is_none() {
                return;
            }
        }
        if let ([Some(a), None, Some(b)], true) = (values.as_slice(), constant.len() == 3 && !constant[1]) {
            let le = ops.first() == Some(&CmpOp::Le);
            let (lo, hi) = if le { (*a, *b) } else { (*b, *a) };
            if lo > hi {
                self.error(
                    item.span,
                    format!("the bound is empty: its lower limit {lo} is above its upper limit {hi}"),
                );
                return;
            }
        }
        let le = ops.first() == Some(&CmpOp::Le);
        let (expr, expr_text, lower, upper) = match (ids.as_slice(), constant.as_slice()) {
            ([lo, e, hi], [true, false, true]) => {
                let (lo, hi) = if le { (*lo, *hi) } else { (*hi, *lo) };
                (*e, self.text(operands[1].span).to_string(), Some(lo), Some(hi))
            }
            ([_, _, _], _) => {
                self.error(item.span, "a bound `A <= E <= B` needs constant limits A, B around a varying E");
                return;
            }
            ([e, c], [false, true]) => {
                let text = self.text(operands[0].span).to_string();
                if le {
                    (*e, text, None, Some(*c))
                } else {
                    (*e, text, Some(*c), None)
                }
            }
            ([c, e], [true, false]) => {
                let text = self.text(operands[1].span).to_string();
                if le {
                    (*e, text, Some(*c), None)
                } else {
                    (*e, text, None, Some(*c))
                }
            }
            ([a, b], [false, false]) => {
                let e = self.g().sub(*a, *b);
                let zero = self.g().constant(0.0);
                let text = format!("{} - ({})", self.text(operands[0].span), self.text(operands[1].span));
                if le {
                    (e, text, None, Some(zero))
                } else {
                    (e, text, Some(zero), None)
                }
            }
            _ => {
                self.error(item.span, "a bound must compare something that varies with a limit");
                return;
            }
        };
        // unlabeled: named by what it bounds, so messages read `bound q8 <= 100.18 violated ...`
        let name = label.map_or_else(|| expr_text.clone(), |l| l.name.clone());
        self.model.bounds.push(model::Bound { name, expr_text, expr, lower, upper, span: item.span });
    }

    fn check_counts(&mut self) {
        let (n, m) = (self.model.n(), self.model.m());
        if m > n {
            let span = self.model.constraints[n].span;
            self.diags.push(Diagnostic::warning(
                span,
                format!("{m} constraint equations for {n} coordinates: the system is over-determined"),
            ));
        }
        let mut used = HashSet::new();
        for c in &self.model.constraints {
            for leaf in self.leaves(c.expr) {
                if let Node::Coord(i) = leaf {
                    used.insert(i as usize);
                }
            }
        }
        for (i, c) in self.model.coords.iter().enumerate() {
            if !used.contains(&i) {
                self.diags.push(Diagnostic::warning(
                    c.span,
                    format!("coordinate `{}` appears in no constraint (its Jacobian column is zero)", c.name),
                ));
            }
        }
    }

    fn build_points(&mut self) {
        for i in 0..self.points.len() {
            let (item, _, expr, _) = self.points[i];
            let ItemKind::Point { name, .. } = &item.kind else { continue };
            if let Some(Value::Vector(v)) = self.point(i) {
                let first = self.model.graph.len();
                let world = self.in_world(&v);
                self.model.graph.mark_origin(first, item.span);
                let parent = self.first_point(expr);
                self.model.points.push(model::Point {
                    name: name.name.clone(),
                    world,
                    parent,
                    span: item.span,
                });
            }
        }
    }

    /// The first point named in `e` (left to right), as an index among the points.
    fn first_point(&self, e: &Expr) -> Option<usize> {
        let mut stack = vec![e];
        while let Some(e) = stack.pop() {
            match &e.kind {
                ExprKind::Name(n) => {
                    if let Some((Decl::Point(i), _)) = self.names.get(n) {
                        return Some(*i);
                    }
                }
                ExprKind::Neg(a) | ExprKind::Deg(a) => stack.push(a),
                ExprKind::Binary(_, a, b) => stack.extend([b.as_ref(), a.as_ref()]),
                ExprKind::Call(_, args) | ExprKind::Tuple(args) => stack.extend(args.iter().rev()),
                ExprKind::Number(_) => {}
            }
        }
        None
    }

    fn warn_unused(&mut self) {
        let mut unused: Vec<(Span, String)> = self
            .names
            .iter()
            .filter(|(name, (decl, _))| {
                !matches!(decl, Decl::Point(_) | Decl::Coord(_)) && !self.used.contains(*name)
            })
            .map(|(name, (decl, span))| {
                let what = match decl {
                    Decl::Param(_) => "parameter",
                    Decl::Input(_) => "input",
                    Decl::Let(_) => "`let` name",
                    Decl::Frame(_) => "frame",
                    Decl::Point(_) | Decl::Coord(_) => unreachable!("filtered above"),
                };
                (*span, format!("{what} `{name}` is never used"))
            })
            .collect();
        unused.sort();
        for (span, msg) in unused {
            self.diags.push(Diagnostic::warning(span, msg));
        }
    }

    // ---- lazily built definitions ----

    fn build_definition(&mut self, slot: Slot) {
        match slot {
            Slot::Frame(i) => self.frame(i),
            Slot::Point(i) => self.point(i),
            Slot::Let(i) => self.let_value(i),
        };
    }

    /// Every frame, point and `let` (in that order, each in file order), rearranged so that a
    /// definition comes after the definitions it names: a depth-first post-order over the
    /// names in each definition, with an explicit stack. Built in this order, each definition
    /// finds the ones it uses already built, so a chain of any length written in reverse order
    /// builds without nesting (the lazy build and [`MAX_DEFINITION_DEPTH`] stay as the safety
    /// net). Definitions that lie on a cycle or depend on one are left out: built afterwards in
    /// file order, they report the cycle where they always did.
    fn definition_order(&self) -> Vec<Slot> {
        let all: Vec<Slot> = (0..self.frames.len())
            .map(Slot::Frame)
            .chain((0..self.points.len()).map(Slot::Point))
            .chain((0..self.lets.len()).map(Slot::Let))
            .collect();
        let key = |s: Slot| match s {
            Slot::Frame(i) => i,
            Slot::Point(i) => self.frames.len() + i,
            Slot::Let(i) => self.frames.len() + self.points.len() + i,
        };
        // 0: not seen, 1: on the stack, 2: placed; `cyclic`: on or above a cycle
        let mut state = vec![0u8; all.len()];
        let mut cyclic = vec![false; all.len()];
        let mut order = Vec::with_capacity(all.len());
        let mut stack: Vec<(Slot, Vec<Slot>, usize)> = Vec::new();
        for &root in &all {
            if state[key(root)] != 0 {
                continue;
            }
            state[key(root)] = 1;
            stack.push((root, self.mentioned(root), 0));
            while let Some((slot, deps, next)) = stack.last_mut() {
                let (slot, k) = (*slot, key(*slot));
                if let Some(&d) = deps.get(*next) {
                    *next += 1;
                    match state[key(d)] {
                        0 => {
                            state[key(d)] = 1;
                            let deps = self.mentioned(d);
                            stack.push((d, deps, 0));
                        }
                        1 => cyclic[k] = true,
                        _ => cyclic[k] |= cyclic[key(d)],
                    }
                } else {
                    state[k] = 2;
                    if !cyclic[k] {
                        order.push(slot);
                    }
                    stack.pop();
                    if let Some((parent, _, _)) = stack.last() {
                        cyclic[key(*parent)] |= cyclic[k];
                    }
                }
            }
        }
        order
    }

    /// The frames, points and `let`s a definition names (its expression and a point's `in`
    /// frame), found without recursion.
    fn mentioned(&self, slot: Slot) -> Vec<Slot> {
        let (expr, frame) = match slot {
            Slot::Let(i) => (self.lets[i].1, None),
            Slot::Frame(i) => (self.frames[i].1, None),
            Slot::Point(i) => (self.points[i].2, self.points[i].1),
        };
        let mut out = Vec::new();
        let mut names: Vec<&str> = frame.map(|f| f.name.as_str()).into_iter().collect();
        let mut stack = vec![expr];
        while let Some(e) = stack.pop() {
            match &e.kind {
                ExprKind::Name(n) => names.push(n),
                ExprKind::Neg(a) | ExprKind::Deg(a) => stack.push(a),
                ExprKind::Binary(_, a, b) => stack.extend([a.as_ref(), b.as_ref()]),
                ExprKind::Call(_, args) | ExprKind::Tuple(args) => stack.extend(args.iter()),
                ExprKind::Number(_) => {}
            }
        }
        for n in names {
            match self.names.get(n) {
                Some((Decl::Let(i), _)) => out.push(Slot::Let(*i)),
                Some((Decl::Point(i), _)) => out.push(Slot::Point(*i)),
                Some((Decl::Frame(i), _)) => out.push(Slot::Frame(*i)),
                _ => {}
            }
        }
        out
    }

    /// The resolution state of a `let`, frame or point.
    fn state(&mut self, slot: Slot) -> &mut State {
        match slot {
            Slot::Let(i) => &mut self.lets[i].2,
            Slot::Frame(i) => &mut self.frames[i].2,
            Slot::Point(i) => &mut self.points[i].3,
        }
    }

    /// Builds a definition once: later uses get the value (or the failure) of the first, and a
    /// definition that needs itself is a cycle, reported at `span`.
    fn lazily(
        &mut self,
        slot: Slot,
        span: Span,
        build: impl FnOnce(&mut Self) -> Option<Value>,
    ) -> Option<Value> {
        match self.state(slot).clone() {
            State::Done(v) => return Some(v),
            State::Failed => return None,
            State::InProgress => {
                let what = match slot {
                    Slot::Let(_) => "definition",
                    Slot::Frame(_) => "frame",
                    Slot::Point(_) => "point",
                };
                self.error(span, format!("this {what} refers to itself (a cycle of definitions)"));
                *self.state(slot) = State::Failed;
                return None;
            }
            State::Todo => {}
        }
        *self.state(slot) = State::InProgress;
        let v = build(self);
        *self.state(slot) = v.clone().map_or(State::Failed, State::Done);
        v
    }

    fn let_value(&mut self, i: usize) -> Option<Value> {
        let (item, expr, _) = self.lets[i];
        self.lazily(Slot::Let(i), item.span, |c| c.value(expr))
    }

    fn frame(&mut self, i: usize) -> Option<Value> {
        let (item, expr, _) = self.frames[i];
        self.lazily(Slot::Frame(i), item.span, |c| match c.value(expr)? {
            Value::Frame(f) => Some(Value::Frame(f)),
            _ => c.type_error(
                expr.span,
                "expected a frame transform: `rotate(AXIS, ANGLE)`, `shift(X, Y, Z)` or a product of them",
            ),
        })
    }

    fn point(&mut self, i: usize) -> Option<Value> {
        let (item, frame_name, expr, _) = self.points[i];
        self.lazily(Slot::Point(i), item.span, |c| {
            let declared = frame_name.and_then(|f| c.frame_index(f));
            match c.value(expr)? {
                // a point is a position: its components are its coordinates in its frame
                Value::Vector(v) => {
                    let place = match (declared, v.place) {
                        (None, Place::Free) => Place::World,
                        (None, place) => place,
                        (Some(d), Place::Free) => Place::Frame(d),
                        (Some(d), Place::Frame(f)) if f == d => Place::Frame(d),
                        (Some(_), place) => {
                            let given = match place {
                                Place::Frame(f) => format!("frame `{}`", c.frame_name(f)),
                                _ => "the world".to_string(),
                            };
                            return c.type_error(
                                expr.span,
                                format!("this position is given in {given}, not in the point's `in` frame (drop the `in` to define the point by it)"),
                            );
                        }
                    };
                    Some(Value::Vector(Vector { c: v.c, place, weight: Weight::POSITION }))
                }
                _ => c.type_error(
                    expr.span,
                    "expected a position: `(x, y)`, `(x, y, z)`, `polar(r, angle)`, or a point plus a vector",
                ),
            }
        })
    }

    fn frame_index(&mut self, name: &ast::Ident) -> Option<usize> {
        match self.names.get(&name.name) {
            Some((Decl::Frame(i), _)) => {
                let i = *i;
                self.used.insert(name.name.clone());
                self.frame(i).map(|_| i)
            }
            Some(_) => {
                self.error(name.span, format!("`{}` is not a frame", name.name));
                None
            }
            None => {
                self.error(name.span, format!("unknown frame `{}`", name.name));
                None
            }
        }
    }

    fn frame_transform(&self, i: usize) -> Option<Frame> {
        match &self.frames[i].2 {
            State::Done(Value::Frame(f)) => Some(f.clone()),
            _ => None,
        }
    }

    /// The name of frame `i`.
    fn frame_name(&self, i: usize) -> &'a str {
        match &self.frames[i].0.kind {
            ItemKind::Frame { name, .. } => &name.name,
            _ => "?",
        }
    }

    /// `v`'s components in the world (a free vector's as they are).
    fn in_world(&mut self, v: &Vector) -> [Id; 3] {
        match v.place {
            Place::Frame(f) => match self.frame_transform(f) {
                Some(t) => t.apply_weighted(&mut self.model.graph, v.c, v.weight),
                None => v.c, // the frame failed to build: reported there
            },
            Place::World | Place::Free => v.c,
        }
    }

    /// `v` in world coordinates (a free vector stays free).
    fn carried_to_world(&mut self, v: Vector) -> Vector {
        match v.place {
            Place::Frame(_) => Vector { c: self.in_world(&v), place: Place::World, ..v },
            Place::World | Place::Free => v,
        }
    }

    /// `a` and `b` in common coordinates, which both then have: those of their frame if they
    /// share one (a free vector takes the other's), else the world.
    fn common(&mut self, a: Vector, b: Vector) -> (Vector, Vector) {
        match (a.place, b.place) {
            (p, q) if p == q => (a, b),
            (Place::Free, place) => (Vector { place, ..a }, b),
            (place, Place::Free) => (a, Vector { place, ..b }),
            _ => {
                let a = self.carried_to_world(a);
                (a, self.carried_to_world(b))
            }
        }
    }

    // ---- expressions ----

    fn scalar(&mut self, e: &Expr) -> Option<Id> {
        match self.value(e)? {
            Value::Scalar(id) => Some(id),
            other => {
                self.error(e.span, format!("expected a scalar, found {}", other.kind()));
                None
            }
        }
    }

    fn vector(&mut self, e: &Expr) -> Option<Vector> {
        match self.value(e)? {
            Value::Vector(v) => Some(v),
            other => {
                self.error(e.span, format!("expected a vector or point, found {}", other.kind()));
                None
            }
        }
    }

    /// The value of `e`; every node it creates remembers `e`'s span (inner expressions first,
    /// so a node points at the smallest expression that built it).
    fn value(&mut self, e: &Expr) -> Option<Value> {
        let first = self.model.graph.len();
        let v = self.value_inner(e);
        self.model.graph.mark_origin(first, e.span);
        v
    }

    fn value_inner(&mut self, e: &Expr) -> Option<Value> {
        match &e.kind {
            ExprKind::Number(x) => {
                if !x.is_finite() {
                    self.error(e.span, "number is too large to be a finite f64");
                    return None;
                }
                Some(Value::Scalar(self.g().constant(*x)))
            }
            ExprKind::Name(name) => self.name(name, e.span),
            ExprKind::Neg(a) => match self.value(a)? {
                Value::Scalar(x) => Some(Value::Scalar(self.g().neg(x))),
                Value::Vector(v) => {
                    let c = v.c.map(|c| self.g().neg(c));
                    Some(Value::Vector(Vector { c, place: v.place, weight: v.weight.neg(self.g()) }))
                }
                Value::Frame(_) => self.type_error(e.span, "cannot negate a frame"),
            },
            ExprKind::Deg(a) => {
                let x = self.scalar(a)?;
                let k = self.g().constant(std::f64::consts::PI / 180.0);
                Some(Value::Scalar(self.g().mul(x, k)))
            }
            ExprKind::Binary(op, a, b) => {
                let (va, vb) = (self.value(a), self.value(b));
                self.binary(*op, va?, vb?, e.span)
            }
            ExprKind::Tuple(items) => {
                if !(2..=3).contains(&items.len()) {
                    return self.type_error(
                        e.span,
                        format!("a vector has 2 or 3 components, found {}", items.len()),
                    );
                }
                let comps: Vec<Option<Id>> = items.iter().map(|c| self.scalar(c)).collect();
                let comps = comps.into_iter().collect::<Option<Vec<Id>>>()?;
                let z = comps.get(2).copied().unwrap_or_else(|| self.g().constant(0.0));
                Some(Value::Vector(Vector::free([comps[0], comps[1], z])))
            }
            ExprKind::Call(f, args) => self.call(f, args, e.span),
        }
    }

    fn type_error<T>(&mut self, span: Span, msg: impl Into<String>) -> Option<T> {
        self.error(span, msg);
        None
    }

    fn name(&mut self, name: &str, span: Span) -> Option<Value> {
        if name == "t" || self.time_alias.as_deref() == Some(name) {
            return Some(Value::Scalar(self.g().time()));
        }
        match name {
            "pi" => return Some(Value::Scalar(self.g().constant(std::f64::consts::PI))),
            "deg" => return Some(Value::Scalar(self.g().constant(std::f64::consts::PI / 180.0))),
            "origin" => {
                let z = self.g().constant(0.0);
                return Some(Value::Vector(Vector::free([z; 3])));
            }
            _ => {}
        }
        let Some(&(decl, _)) = self.names.get(name) else {
            let hint = self.suggest(name).map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default();
            let builtin = if Func::from_name(name).is_some()
                || OTHER_FUNCTIONS.contains(&name) && !AXES.contains(&name)
            {
                format!(" (`{name}` is a function: call it as `{name}(...)`)")
            } else {
                String::new()
            };
            return self.type_error(span, format!("unknown name `{name}`{hint}{builtin}"));
        };
        self.used.insert(name.to_string());
        match decl {
            Decl::Param(i) => Some(Value::Scalar(self.g().param(i))),
            Decl::Coord(i) => Some(Value::Scalar(self.g().coord(i))),
            Decl::Input(i) => Some(Value::Scalar(self.g().input(i, 0))),
            Decl::Let(_) | Decl::Point(_) | Decl::Frame(_) if self.depth >= MAX_DEFINITION_DEPTH => self.type_error(
                span,
                format!("definitions are nested more than {MAX_DEFINITION_DEPTH} deep here (define names before they are used)"),
            ),
            Decl::Let(i) | Decl::Point(i) | Decl::Frame(i) => {
                self.depth += 1;
                let v = match decl {
                    Decl::Let(_) => self.let_value(i),
                    Decl::Point(_) => self.point(i),
                    _ => self.frame(i),
                };
                self.depth -= 1;
                v
            }
        }
    }

    /// The declared name closest to `name` by edit distance, if it is close.
    fn suggest(&self, name: &str) -> Option<String> {
        let mut best: Option<(usize, &String)> = None;
        for candidate in self.names.keys() {
            let d = edit_distance(name, candidate);
            if d <= (name.len() / 3).max(1)
                && d < name.len()
                && best.is_none_or(|(bd, bc)| (d, candidate) < (bd, bc))
            {
                best = Some((d, candidate));
            }
        }
        best.map(|(_, c)| c.clone())
    }

    fn binary(&mut self, op: BinOp, a: Value, b: Value, span: Span) -> Option<Value> {
        use Value::{Frame as F, Scalar as S, Vector as V};
        if let (BinOp::Add | BinOp::Sub, V(v), V(w)) = (op, &a, &b) {
            // in their common frame, or in the world
            let (v, w) = self.common(*v, *w);
            let g = &mut self.model.graph;
            let subtract = op == BinOp::Sub;
            let c: [Id; 3] =
                std::array::from_fn(|k| if subtract { g.sub(v.c[k], w.c[k]) } else { g.add(v.c[k], w.c[k]) });
            return Some(V(Vector { c, place: v.place, weight: v.weight.add(g, w.weight, subtract) }));
        }
        let g = &mut self.model.graph;
        Some(match (op, a, b) {
            (BinOp::Add, S(x), S(y)) => S(g.add(x, y)),
            (BinOp::Sub, S(x), S(y)) => S(g.sub(x, y)),
            (BinOp::Mul, S(x), S(y)) => S(g.mul(x, y)),
            (BinOp::Div, S(x), S(y)) => S(g.div(x, y)),
            (BinOp::Pow, S(x), S(y)) => S(g.pow(x, y)),
            (BinOp::Mul, S(s), V(v)) | (BinOp::Mul, V(v), S(s)) => {
                let c = v.c.map(|c| g.mul(s, c));
                V(Vector { c, place: v.place, weight: v.weight.scale(g, s, false) })
            }
            (BinOp::Div, V(v), S(s)) => {
                let c = v.c.map(|c| g.div(c, s));
                V(Vector { c, place: v.place, weight: v.weight.scale(g, s, true) })
            }
            (BinOp::Mul, F(p), F(q)) => F(p.compose(g, &q)),
            (op, a, b) => {
                let sym = match op {
                    BinOp::Add => "+",
                    BinOp::Sub => "-",
                    BinOp::Mul => "*",
                    BinOp::Div => "/",
                    BinOp::Pow => "^",
                };
                return self
                    .type_error(span, format!("cannot apply `{sym}` to {} and {}", a.kind(), b.kind()));
            }
        })
    }

    fn call(&mut self, f: &ast::Ident, args: &[Expr], span: Span) -> Option<Value> {
        let name = f.name.as_str();
        let arity = match name {
            "atan2" | "hypot" | "polar" | "dist" | "rotate" => Some(2),
            "x" | "y" | "z" | "norm" => Some(1),
            "shift" => None,
            _ if Func::from_name(name).is_some() => Some(1),
            _ => {
                let hint = if self.names.contains_key(name) {
                    format!(" (`{name}` is not a function)")
                } else {
                    String::new()
                };
                return self.type_error(f.span, format!("unknown function `{name}`{hint}"));
            }
        };
        if let Some(n) = arity {
            if args.len() != n {
                let plural = if n == 1 { "" } else { "s" };
                return self
                    .type_error(span, format!("`{name}` takes {n} argument{plural}, found {}", args.len()));
            }
        }
        match name {
            "x" | "y" | "z" => {
                let k = match name {
                    "x" => 0,
                    "y" => 1,
                    _ => 2,
                };
                let v = self.vector(&args[0])?;
                Some(Value::Scalar(self.in_world(&v)[k]))
            }
            "dist" | "norm" => {
                let v = self.vector(&args[0])?;
                let v = self.in_world(&v);
                let d = if name == "dist" {
                    let w = self.vector(&args[1])?;
                    let w = self.in_world(&w);
                    std::array::from_fn::<Id, 3, _>(|k| self.model.graph.sub(v[k], w[k]))
                } else {
                    v
                };
                let g = self.g();
                let sq: Vec<Id> = d
                    .iter()
                    .map(|&c| {
                        let two = g.constant(2.0);
                        g.pow(c, two)
                    })
                    .collect();
                let s = g.sum(sq);
                Some(Value::Scalar(g.func(Func::Sqrt, s)))
            }
            "polar" => {
                let r = self.scalar(&args[0]);
                let a = self.scalar(&args[1]);
                let (r, a) = (r?, a?);
                let g = self.g();
                let (c, s) = (g.func(Func::Cos, a), g.func(Func::Sin, a));
                let z = g.constant(0.0);
                Some(Value::Vector(Vector::free([g.mul(r, c), g.mul(r, s), z])))
            }
            "rotate" => {
                let axis = match &args[0].kind {
                    ExprKind::Name(n) if n == "x" => 0,
                    ExprKind::Name(n) if n == "y" => 1,
                    ExprKind::Name(n) if n == "z" => 2,
                    _ => return self.type_error(args[0].span, "expected an axis `x`, `y` or `z`"),
                };
                let angle = self.scalar(&args[1])?;
                Some(Value::Frame(Frame::rotation(self.g(), axis, angle)))
            }
            "shift" => {
                if !(2..=3).contains(&args.len()) {
                    return self
                        .type_error(span, format!("`shift` takes 2 or 3 arguments, found {}", args.len()));
                }
                let comps: Vec<Option<Id>> = args.iter().map(|a| self.scalar(a)).collect();
                let comps = comps.into_iter().collect::<Option<Vec<Id>>>()?;
                let z = comps.get(2).copied().unwrap_or_else(|| self.g().constant(0.0));
                Some(Value::Frame(Frame::shift(self.g(), [comps[0], comps[1], z])))
            }
            "atan2" | "hypot" => {
                let a = self.scalar(&args[0]);
                let b = self.scalar(&args[1]);
                let (a, b) = (a?, b?);
                let g = self.g();
                Some(Value::Scalar(if name == "atan2" { g.atan2(a, b) } else { g.hypot(a, b) }))
            }
            _ => {
                let func = Func::from_name(name)?;
                let a = self.scalar(&args[0])?;
                Some(Value::Scalar(self.g().func(func, a)))
            }
        }
    }
}

/// Levenshtein distance, for "did you mean" hints.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let cost = usize::from(ca != *cb);
            cur.push((prev[j] + cost).min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}
