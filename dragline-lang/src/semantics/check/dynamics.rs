//! Checks of the dynamic statements (`gravity`, `body`, `force`, `torque`, `rope`, reaction
//! bounds and force-driven inputs) into [`crate::symbolic::dynamics::Spec`].

use super::{Checker, Decl};
use crate::evaluator::tape::{Env, Tape};
use crate::semantics::values::Value;
use crate::symbolic::dynamics::{
    self as dynm, rope, Body, Hold, Load, LoadKind, Orientation, Reaction, ReactionBound, Rope,
};
use crate::symbolic::graph::{Id, Node};
use crate::syntax::ast::{self, CmpOp, Expr, ExprKind, ItemKind, RopeHold};
use crate::syntax::span::Span;

/// The functions that name a reaction in a bound.
const REACTIONS: [&str; 2] = ["tension", "force"];

/// True if the bound compares a reaction (`tension(R)`, `force(ROW)`): it is checked here.
pub(super) fn is_reaction_bound(operands: &[Expr]) -> bool {
    operands.iter().any(|e| matches!(&e.kind, ExprKind::Call(f, _) if REACTIONS.contains(&f.name.as_str())))
}

impl<'a> Checker<'a> {
    /// The dynamic statements, in file order, into `model.dynamics` (left `None` if the file
    /// has no body; a dynamic statement without one is an error).
    pub(super) fn build_dynamics(&mut self) {
        let mut spec = dynm::Spec::default();
        let mut first_dynamic: Option<Span> = None;
        let items = self.items;
        // bodies first: torques name them
        for item in items {
            if let ItemKind::Body { name, fields } = &item.kind {
                if spec.bodies.iter().any(|b| b.name == name.name) {
                    self.error(name.span, format!("body `{}` is declared twice", name.name));
                    continue;
                }
                if let Some(body) = self.body(item.span, name, fields) {
                    spec.bodies.push(body);
                }
            }
        }
        for item in items {
            let first = self.model.graph.len();
            match &item.kind {
                ItemKind::Gravity { value } => {
                    first_dynamic.get_or_insert(item.span);
                    if spec.gravity.is_some() {
                        self.error(item.span, "a model has one `gravity`; this is a second");
                    } else if let Some(v) = self.vector(value) {
                        spec.gravity = Some(self.in_world(&v));
                    }
                }
                ItemKind::Force { name, at, value } => {
                    first_dynamic.get_or_insert(item.span);
                    let point = self.point_at(at);
                    if let (Some(at), Some(v)) = (point, self.vector(value)) {
                        let force = self.in_world(&v);
                        let kind = LoadKind::Force { at, force };
                        spec.loads.push(Load { name: name.name.clone(), kind, span: item.span });
                    }
                }
                ItemKind::Torque { name, body, value } => {
                    first_dynamic.get_or_insert(item.span);
                    if let Some(load) = self.torque(&spec, item.span, name, body, value) {
                        spec.loads.push(load);
                    }
                }
                ItemKind::Rope { name, path, hold } => {
                    first_dynamic.get_or_insert(item.span);
                    if spec.ropes.iter().any(|r| r.name == name.name) {
                        self.error(name.span, format!("rope `{}` is declared twice", name.name));
                    } else if let Some(r) = self.rope(&spec, item.span, name, path, hold) {
                        spec.ropes.push(r);
                    }
                }
                ItemKind::Input { def: ast::InputDef::Force(e), .. } => {
                    first_dynamic.get_or_insert(item.span);
                    let i = self.model.inputs.iter().position(|i| i.span == item.span);
                    if let (Some(i), Some(f)) = (i, self.scalar(e)) {
                        spec.force_driven.push((i, f, item.span));
                    }
                }
                ItemKind::Bound { name, operands, ops } if is_reaction_bound(operands) => {
                    first_dynamic.get_or_insert(item.span);
                    if let Some(b) = self.reaction_bound(&spec, item.span, name.as_ref(), operands, ops) {
                        spec.reaction_bounds.push(b);
                    }
                }
                _ => {}
            }
            self.model.graph.mark_origin(first, item.span);
        }
        let any_body = items.iter().any(|i| matches!(i.kind, ItemKind::Body { .. }));
        if spec.bodies.is_empty() {
            if let (Some(span), false) = (first_dynamic, any_body) {
                self.error(span, "forces, ropes and reaction bounds act on bodies: the model has no `body`");
            }
            return;
        }
        self.model.dynamics = Some(spec);
    }

    /// A parameter-only expression's value at the parameters' defaults.
    fn constant_value(&mut self, id: Id) -> Option<f64> {
        if !self.leaves(id).iter().all(|n| matches!(n, Node::Param(_))) {
            return None;
        }
        let params: Vec<f64> = self.model.params.iter().map(|p| p.default).collect();
        let tape = Tape::compile(&self.model.graph, &[id]).ok()?;
        let env = Env { q: &[], qd: &[], t: 0.0, params: &params, inputs: &[] };
        let mut out = [0.0];
        tape.eval(&env, &mut Vec::new(), &mut out);
        Some(out[0])
    }

    /// A positive constant: mass, inertia, sheave radius.
    fn positive(&mut self, e: &Expr, what: &str) -> Option<Id> {
        let id = self.scalar(e)?;
        match self.constant_value(id) {
            None => {
                self.error(e.span, format!("{what} must be a constant (numbers and parameters)"));
                None
            }
            Some(v) if !(v > 0.0 && v.is_finite()) => {
                self.error(e.span, format!("{what} must be positive; it is {v}"));
                None
            }
            Some(_) => Some(id),
        }
    }

    fn body(&mut self, span: Span, name: &ast::Ident, fields: &[(ast::Ident, Expr)]) -> Option<Body> {
        let get = |key: &str| fields.iter().find(|(k, _)| k.name == key).map(|(_, e)| e);
        for (i, (k, _)) in fields.iter().enumerate() {
            if !["mass", "centre", "inertia", "angle", "frame"].contains(&k.name.as_str()) {
                self.error(
                    k.span,
                    format!(
                        "unknown body field `{}` (expected `mass`, `centre`, `inertia`, `angle` or `frame`)",
                        k.name
                    ),
                );
            } else if fields[..i].iter().any(|(p, _)| p.name == k.name) {
                self.error(k.span, format!("`{}` is given twice", k.name));
            }
        }
        let (mass, centre, inertia) = (get("mass"), get("centre"), get("inertia"));
        let (angle, frame) = (get("angle"), get("frame"));
        let b = &name.name;
        let missing =
            [("mass", mass.is_none()), ("centre", centre.is_none()), ("inertia", inertia.is_none())];
        let mut ok = true;
        for (what, absent) in missing {
            if absent {
                self.error(span, format!("body `{b}` has no `{what}`"));
                ok = false;
            }
        }
        match (angle, frame) {
            (None, None) => {
                self.error(
                    span,
                    format!(
                        "body `{b}` needs its orientation: `angle = ...` (planar) or `frame = F` (spatial)"
                    ),
                );
                ok = false;
            }
            (Some(_), Some(f)) => {
                self.error(f.span, format!("body `{b}` has both an `angle` and a `frame`: planar bodies take an angle, spatial ones a frame"));
                ok = false;
            }
            _ => {}
        }
        let (Some(mass), Some(centre), Some(inertia), true) = (mass, centre, inertia, ok) else {
            return None;
        };
        let mass = self.positive(mass, &format!("the mass of body `{b}`"))?;
        let centre = self.vector(centre).map(|v| self.in_world(&v))?;
        let orientation = if let Some(angle) = angle {
            let angle = self.scalar(angle)?;
            let inertia = self.positive(inertia, &format!("the moment of inertia of body `{b}`"))?;
            Orientation::Planar { angle, inertia }
        } else {
            let f = frame?;
            let ExprKind::Name(fname) = &f.kind else {
                self.error(f.span, "expected a frame name after `frame =`");
                return None;
            };
            let i = self.frame_index(&ast::Ident { name: fname.clone(), span: f.span })?;
            let rotation = self.frame_transform(i)?.rotation;
            let inertia = self.inertia_tensor(inertia, b)?;
            Orientation::Spatial { rotation, inertia }
        };
        Some(Body { name: b.clone(), mass, centre, orientation, span })
    }

    /// `(Ixx, Iyy, Izz[, Ixy, Ixz, Iyz])`, constant and positive definite.
    fn inertia_tensor(&mut self, e: &Expr, body: &str) -> Option<[Id; 6]> {
        let ExprKind::Tuple(items) = &e.kind else {
            self.error(e.span, format!("the inertia of spatial body `{body}` is `(Ixx, Iyy, Izz)` or `(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)` in its frame's axes"));
            return None;
        };
        if items.len() != 3 && items.len() != 6 {
            self.error(
                e.span,
                format!("the inertia of body `{body}` has 3 or 6 entries, not {}", items.len()),
            );
            return None;
        }
        let zero = self.g().constant(0.0);
        let mut ids = [zero; 6];
        let mut vals = [0.0; 6];
        for (k, item) in items.iter().enumerate() {
            let id = self.scalar(item)?;
            let Some(v) = self.constant_value(id) else {
                self.error(item.span, "an inertia entry must be a constant (numbers and parameters)");
                return None;
            };
            ids[k] = id;
            vals[k] = v;
        }
        let [xx, yy, zz, xy, xz, yz] = vals;
        // Sylvester's criterion on [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
        let d2 = xx * yy - xy * xy;
        let d3 = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
        if !(xx > 0.0 && d2 > 0.0 && d3 > 0.0) {
            self.error(e.span, format!("the inertia tensor of body `{body}` is not positive definite"));
            return None;
        }
        Some(ids)
    }

    /// The world position of the point named `name`.
    fn point_at(&mut self, name: &ast::Ident) -> Option<[Id; 3]> {
        match self.names.get(&name.name) {
            Some((Decl::Point(_), _)) => match self.name(&name.name, name.span)? {
                Value::Vector(v) => Some(self.in_world(&v)),
                _ => None,
            },
            Some(_) => {
                self.error(name.span, format!("a force acts at a point; `{}` is not a point", name.name));
                None
            }
            None => {
                let hint =
                    self.suggest(&name.name).map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default();
                self.error(name.span, format!("a force at an undefined point `{}`{hint}", name.name));
                None
            }
        }
    }

    fn torque(
        &mut self,
        spec: &dynm::Spec,
        span: Span,
        name: &ast::Ident,
        body: &ast::Ident,
        value: &Expr,
    ) -> Option<Load> {
        let Some(b) = spec.bodies.iter().position(|x| x.name == body.name) else {
            self.error(body.span, format!("a torque acts on a body; `{}` is not a body", body.name));
            return None;
        };
        let planar = matches!(spec.bodies[b].orientation, Orientation::Planar { .. });
        let zero = self.g().constant(0.0);
        let torque = match self.value(value)? {
            Value::Scalar(s) if planar => [zero, zero, s],
            Value::Scalar(_) => {
                self.error(value.span, format!("body `{}` is spatial: its torque is a vector", body.name));
                return None;
            }
            Value::Vector(v) => {
                let w = self.in_world(&v);
                if planar && !(self.model.graph.is_const(w[0], 0.0) && self.model.graph.is_const(w[1], 0.0)) {
                    self.error(value.span, format!("body `{}` is planar: it turns about the plane's normal z only, so its torque is a scalar (or `(0, 0, tau)`), not a torque about another axis", body.name));
                    return None;
                }
                w
            }
            Value::Frame(_) => {
                self.error(value.span, "expected a torque, found a frame");
                return None;
            }
        };
        Some(Load { name: name.name.clone(), kind: LoadKind::Torque { body: b, torque }, span })
    }

    fn rope(
        &mut self,
        spec: &dynm::Spec,
        span: Span,
        name: &ast::Ident,
        path: &[Expr],
        hold: &RopeHold,
    ) -> Option<Rope> {
        let r = &name.name;
        if path.len() < 2 {
            self.error(span, format!("rope `{r}` needs at least its two end points"));
            return None;
        }
        let zero = self.g().constant(0.0);
        let mut elements = Vec::new();
        let mut sheaves = 0;
        for (k, e) in path.iter().enumerate() {
            let end = k == 0 || k + 1 == path.len();
            match &e.kind {
                ExprKind::Call(f, args) if f.name == "sheave" => {
                    if end {
                        self.error(e.span, format!("rope `{r}` starts and ends at points, not at a sheave"));
                        return None;
                    }
                    let [c, radius, side] = args.as_slice() else {
                        self.error(
                            e.span,
                            "a sheave is `sheave(CENTRE, RADIUS, cw)` or `sheave(CENTRE, RADIUS, ccw)`",
                        );
                        return None;
                    };
                    let side = match &side.kind {
                        ExprKind::Name(s) if s == "cw" => -1.0,
                        ExprKind::Name(s) if s == "ccw" => 1.0,
                        _ => {
                            self.error(side.span, "the rope's side of a sheave is `cw` (clockwise) or `ccw`");
                            return None;
                        }
                    };
                    let centre = self.vector(c).map(|v| self.in_world(&v))?;
                    let radius = self.positive(radius, "a sheave's radius")?;
                    elements.push(rope::Element { centre, radius, side });
                    sheaves += 1;
                }
                _ => {
                    let centre = self.vector(e).map(|v| self.in_world(&v))?;
                    elements.push(rope::Element { centre, radius: zero, side: 0.0 });
                }
            }
        }
        let planar = elements.iter().all(|e| self.model.graph.is_const(e.centre[2], 0.0));
        let geometry = if planar {
            rope::planar(self.g(), &elements)
        } else if sheaves == 0 && elements.len() == 2 {
            rope::straight(self.g(), elements[0].centre, elements[1].centre)
        } else {
            self.error(
                span,
                format!("rope `{r}` leaves the plane: sheaves and intermediate points are planar only"),
            );
            return None;
        };
        self.check_reach(r, path, &geometry)?;
        let hold = match hold {
            RopeHold::Locked(_) => Hold::Locked,
            RopeHold::Driven(input) => match self.names.get(&input.name) {
                Some((Decl::Input(i), _)) => {
                    let i = *i;
                    self.used.insert(input.name.clone());
                    if spec.ropes.iter().any(|o| o.hold == Hold::Input(i)) {
                        self.error(input.span, format!("input `{}` already drives another rope", input.name));
                        return None;
                    }
                    Hold::Input(i)
                }
                _ => {
                    self.error(
                        input.span,
                        format!("a rope is driven by an input; `{}` is not an input", input.name),
                    );
                    return None;
                }
            },
        };
        Some(Rope { name: r.clone(), geometry, hold, row: 0, span })
    }

    /// Every free segment must exist at the start guesses (t = 0): else the rope cannot reach
    /// the sheave it is said to run over.
    fn check_reach(&mut self, rope: &str, path: &[Expr], geo: &rope::Geometry) -> Option<()> {
        let g = &self.model.graph;
        let params: Vec<f64> = self.model.params.iter().map(|p| p.default).collect();
        let t0 = Env { q: &[], qd: &[], t: 0.0, params: &params, inputs: &[] };
        let mut regs = Vec::new();
        let eval = |roots: &[Id], env: &Env, regs: &mut Vec<f64>| -> Option<Vec<f64>> {
            let tape = Tape::compile(g, roots).ok()?;
            let mut out = vec![0.0; roots.len()];
            tape.eval(env, regs, &mut out);
            Some(out)
        };
        let guesses: Vec<Id> = self.model.coords.iter().map(|c| c.guess).collect();
        let q = eval(&guesses, &t0, &mut regs)?;
        let mut inputs = Vec::new();
        for input in &self.model.inputs {
            let v = match input.kind {
                crate::semantics::model::InputKind::Symbolic(d) => eval(&[d[0]], &t0, &mut regs)?[0],
                crate::semantics::model::InputKind::Supplied { .. } => 0.0,
            };
            inputs.push([v, 0.0, 0.0]);
        }
        let env = Env { q: &q, qd: &[], t: 0.0, params: &params, inputs: &inputs };
        let reach = eval(&geo.reach, &env, &mut regs)?;
        for (k, r) in reach.iter().enumerate() {
            if r.is_nan() || *r <= 0.0 {
                let (a, b) = (&path[k], &path[k + 1]);
                let span = if matches!(&b.kind, ExprKind::Call(..)) { b.span } else { a.span };
                self.error(span, format!("rope `{rope}` cannot reach this sheave at the start guesses: the segment between `{}` and `{}` would start inside a sheave", self.text(a.span), self.text(b.span)));
                return None;
            }
        }
        Some(())
    }

    fn reaction_bound(
        &mut self,
        spec: &dynm::Spec,
        span: Span,
        label: Option<&ast::Ident>,
        operands: &[Expr],
        ops: &[CmpOp],
    ) -> Option<ReactionBound> {
        let at = operands
            .iter()
            .position(|e| matches!(&e.kind, ExprKind::Call(f, _) if REACTIONS.contains(&f.name.as_str())))?;
        let ExprKind::Call(f, args) = &operands[at].kind else { return None };
        let [ExprKind::Name(target)] = args.iter().map(|a| &a.kind).collect::<Vec<_>>()[..] else {
            self.error(operands[at].span, format!("`{}(NAME)` takes one name", f.name));
            return None;
        };
        let reaction = if f.name == "tension" {
            match spec.ropes.iter().position(|r| &r.name == target) {
                Some(k) => Reaction::Tension(k),
                None => {
                    self.error(args[0].span, format!("`tension` takes a rope; `{target}` is not a rope"));
                    return None;
                }
            }
        } else if let Some(i) = self.model.constraints.iter().position(|c| &c.name == target) {
            Reaction::Row(i)
        } else if let Some((Decl::Input(i), _)) = self.names.get(target) {
            Reaction::Drive(*i)
        } else {
            self.error(
                args[0].span,
                format!("`force` takes a constraint or a driven input; `{target}` is neither"),
            );
            return None;
        };
        // the other operands are the limits
        let mut limits = Vec::new();
        for (k, e) in operands.iter().enumerate() {
            if k == at {
                continue;
            }
            let id = self.scalar(e)?;
            if self.constant_value(id).is_none() {
                self.error(e.span, "a reaction bound's limits are constants (numbers and parameters)");
                return None;
            }
            limits.push((k < at, id));
        }
        let le = ops.first() == Some(&CmpOp::Le);
        let (mut lower, mut upper) = (None, None);
        for (before, id) in limits {
            // `A <= R` and `R >= A` make A a lower limit
            if before == le {
                lower = Some(id);
            } else {
                upper = Some(id);
            }
        }
        let name = label.map_or_else(
            || self.text(span).trim_start_matches("bound").trim().to_string(),
            |l| l.name.clone(),
        );
        Some(ReactionBound { name, reaction, lower, upper, span })
    }
}

#[cfg(test)]
mod tests {
    use crate::syntax::diag::Severity;

    const PENDULUM: &str = "mechanism pendulum
param L = 2
param m = 3
coord th = 0.3
point O = origin
point P = O + polar(L, th - pi/2)
gravity (0, -9.81)
";

    /// The errors of the pendulum with `extra` appended, as (line, col, message).
    fn errors(extra: &str) -> Vec<(usize, usize, String)> {
        let src = format!("{PENDULUM}{extra}\n");
        match crate::compile(&src) {
            Ok(_) => Vec::new(),
            Err(d) => d
                .iter()
                .filter(|d| d.severity == Severity::Error)
                .map(|d| {
                    let (l, c) = d.line_col(&src);
                    (l, c, d.message.clone())
                })
                .collect(),
        }
    }

    fn first(extra: &str) -> (usize, usize, String) {
        errors(extra).into_iter().next().expect("an error")
    }

    const BOB: &str = "body bob: mass = m, centre = P, inertia = 0.01, angle = th";

    #[test]
    fn a_planar_pendulum_checks() {
        assert!(errors(BOB).is_empty(), "{:?}", errors(BOB));
        let c = crate::compile(&format!("{PENDULUM}{BOB}\n")).unwrap();
        let spec = c.model.dynamics.as_ref().unwrap();
        assert_eq!(spec.bodies.len(), 1);
        assert!(c.dynamics.is_some());
    }

    #[test]
    fn misuses_are_located_errors() {
        let cases: [(&str, (usize, usize, &str)); 12] = [
            ("body bob: centre = P, inertia = 1, angle = th", (8, 1, "body `bob` has no `mass`")),
            ("body bob: mass = -m, centre = P, inertia = 1, angle = th", (8, 18, "the mass of body `bob` must be positive; it is -3")),
            ("body bob: mass = m*th, centre = P, inertia = 1, angle = th", (8, 18, "the mass of body `bob` must be a constant (numbers and parameters)")),
            ("body bob: mass = m, centre = P, inertia = 0, angle = th", (8, 43, "the moment of inertia of body `bob` must be positive; it is 0")),
            ("body bob: mass = m, centre = P, inertia = 1", (8, 1, "body `bob` needs its orientation: `angle = ...` (planar) or `frame = F` (spatial)")),
            ("frame f = rotate(z, th)\nbody bob: mass = m, centre = P, inertia = (1, 1, 1, 2, 0, 0), frame = f", (9, 43, "the inertia tensor of body `bob` is not positive definite")),
            (&format!("{BOB}\nforce push: at Q = (1, 0)"), (9, 16, "a force at an undefined point `Q`")),
            (&format!("{BOB}\nforce push: at L = (1, 0)"), (9, 16, "a force acts at a point; `L` is not a point")),
            (&format!("{BOB}\ntorque twist: on bob = (1, 0, 0)"), (9, 24, "body `bob` is planar: it turns about the plane's normal z only, so its torque is a scalar (or `(0, 0, tau)`), not a torque about another axis")),
            (&format!("{BOB}\nrope r: O, sheave(P, 5, cw), (10, 0) locked"), (9, 12, "rope `r` cannot reach this sheave at the start guesses: the segment between `O` and `sheave(P, 5, cw)` would start inside a sheave")),
            ("force push: at P = (1, 0)", (7, 1, "forces, ropes and reaction bounds act on bodies: the model has no `body`")),
            (&format!("{BOB}\nbound taut: tension(r) >= 0"), (9, 21, "`tension` takes a rope; `r` is not a rope")),
        ];
        for (extra, (line, col, message)) in cases {
            assert_eq!(first(extra), (line, col, message.to_string()), "{extra}");
        }
    }

    #[test]
    fn rope_syntax_errors() {
        let (l, c, m) = first(&format!("{BOB}\nrope r: O, P"));
        assert_eq!(
            (l, c, m.as_str()),
            (9, 13, "expected `driven by INPUT` or `locked` after the rope's path, found end of line")
        );
        let (l, c, m) = first(&format!("{BOB}\nrope r: O, sheave(P, 1, up), (3, 3) locked"));
        assert_eq!((l, c, m.as_str()), (9, 25, "the rope's side of a sheave is `cw` (clockwise) or `ccw`"));
        let (l, c, m) = first(&format!("{BOB}\nrope r: O, (3, 3) driven by th"));
        assert_eq!((l, c, m.as_str()), (9, 29, "a rope is driven by an input; `th` is not an input"));
    }

    #[test]
    fn dynamic_words_stay_usable_as_names() {
        let src = "mechanism m\nparam force = 2\ncoord body = 1\nconstraint rope: body = force\n";
        assert!(crate::compile(src).is_ok());
    }
}
