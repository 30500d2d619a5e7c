//! Straight-line code for a set of roots: one `let` per distinct graph node, in topological
//! order, `sin` and `cos` of one argument fused into one `sin_cos`, parameter-only
//! subexpressions read from the parameter cache (`c[k]`) instead of recomputed.

use super::{idx, literal, Emitter};
use dragline_lang::symbolic::graph::{Func, Graph, Id, Node};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::{HashMap, HashSet};

/// Which leaves a body uses (unused arguments get a leading underscore).
#[derive(Clone, Copy, Default)]
pub(super) struct Uses {
    pub q: bool,
    pub qd: bool,
    pub t: bool,
    pub u: bool,
    pub p: bool,
    /// The parameter cache `c`.
    pub c: bool,
}

/// How a body is generated.
#[derive(Clone, Copy, Default)]
pub(super) struct Mode {
    /// A domain check after each operation that can fail (the `_checked` twins).
    pub checked: bool,
    /// Parameter-only subexpressions come from the cache (`let c = &self.cache;`).
    pub cached: bool,
}

impl Mode {
    /// The hot path: cached, unchecked.
    pub const FAST: Mode = Mode { checked: false, cached: true };
    /// Everything computed from the parameters (the cache itself, param-only functions).
    pub const PLAIN: Mode = Mode { checked: false, cached: false };
    /// The checked twins: computed from the parameters so their domain errors are reported.
    pub const CHECKED: Mode = Mode { checked: true, cached: false };
}

/// The generated statements and the expression of each root.
pub(super) struct Body {
    pub lets: Vec<TokenStream>,
    pub exprs: Vec<TokenStream>,
    pub uses: Uses,
}

impl Body {
    /// `let p = &self.params;` and `let c = &self.cache;` as the body needs them.
    pub fn preamble(&self) -> TokenStream {
        let p = self.uses.p.then(|| quote!(let p = &self.params;));
        let c = self.uses.c.then(|| quote!(let c = &self.cache;));
        quote!(#p #c)
    }
}

impl Emitter<'_> {
    /// Straight-line code for `roots` (see [`Mode`]).
    pub(super) fn body_with(&self, roots: &[Id], mode: Mode) -> Body {
        self.body_after(roots, mode, &HashMap::new(), "v")
    }

    /// Straight-line code for `roots` that continues an earlier body: the nodes of `known`
    /// are already bound (to the given expressions) and are not recomputed, and new locals are
    /// named `<prefix>0, <prefix>1, ...` so they cannot shadow the earlier body's.
    pub(super) fn body_after(
        &self,
        roots: &[Id],
        mode: Mode,
        known: &HashMap<Id, TokenStream>,
        prefix: &str,
    ) -> Body {
        let cached = |id: Id| mode.cached && self.cache_slot.contains_key(&id);
        let order = reachable_until(self.g, roots, |id| cached(id) || known.contains_key(&id));
        let mut uses = Uses::default();
        let mut names: HashMap<Id, TokenStream> = HashMap::with_capacity(order.len());
        let mut lets = Vec::with_capacity(order.len());
        // the nodes (and locals) each statement of `lets` binds, and the nodes it reads
        let mut bound: Vec<Vec<(Id, Ident)>> = Vec::with_capacity(order.len());
        let mut reads: Vec<Vec<Id>> = Vec::with_capacity(order.len());
        // locals numbered in order of appearance, so a change in the graph renames little
        let mut next = 0usize;
        let mut fresh = || {
            next += 1;
            format_ident!("{}{}", prefix, next - 1)
        };
        // sin/cos pairs of one argument share a sin_cos call
        let mut sin_of = HashMap::new();
        let mut cos_of = HashMap::new();
        for &id in &order {
            if cached(id) || known.contains_key(&id) {
                continue;
            }
            match self.g.node(id) {
                Node::Func(Func::Sin, a) => {
                    sin_of.insert(a, id);
                }
                Node::Func(Func::Cos, a) => {
                    cos_of.insert(a, id);
                }
                _ => {}
            }
        }
        for &id in &order {
            let node = self.g.node(id);
            if let Some(name) = known.get(&id) {
                names.insert(id, name.clone());
                continue;
            }
            if cached(id) {
                uses.c = true;
                let k = idx(self.cache_slot[&id]);
                names.insert(id, quote!(c[#k]));
                continue;
            }
            if node.is_leaf() {
                let leaf = self.leaf(node, &mut uses);
                names.insert(id, leaf);
                continue;
            }
            if names.contains_key(&id) {
                continue; // the cosine half of an emitted sin_cos
            }
            if let Node::Func(Func::Sin | Func::Cos, a) = node {
                if let (Some(&s), Some(&c)) = (sin_of.get(&a), cos_of.get(&a)) {
                    let (sv, cv) = (fresh(), fresh());
                    // inlined, see dragline-core's `trig`
                    let arg = &names[&a];
                    lets.push(quote!(let (#sv, #cv) = ::dragline::__private::sin_cos(#arg);));
                    bound.push(vec![(s, sv.clone()), (c, cv.clone())]);
                    reads.push(vec![a]);
                    names.insert(s, quote!(#sv));
                    names.insert(c, quote!(#cv));
                    continue;
                }
            }
            let var = fresh();
            let expr = self.op(node, &names);
            lets.push(quote!(let #var: f64 = #expr;));
            bound.push(vec![(id, var.clone())]);
            reads.push(node.children().collect());
            if mode.checked {
                if let Some(check) = self.domain_check(node, id, &var, &names) {
                    lets.push(check);
                    bound.push(Vec::new());
                    reads.push(node.children().chain([id]).collect());
                    // the error reports the state it was evaluated at
                    uses.t = true;
                    uses.q = true;
                }
            }
            names.insert(id, quote!(#var));
        }
        let exprs = roots.iter().map(|r| names[r].clone()).collect();
        let lets = if lets.len() > FLAT_LETS_MAX { grouped(lets, &bound, &reads, roots) } else { lets };
        Body { lets, exprs, uses }
    }

    /// The check after a `let` of node `node` named `var`, if its operation can leave its domain.
    fn domain_check(
        &self,
        node: Node,
        id: Id,
        var: &Ident,
        names: &HashMap<Id, TokenStream>,
    ) -> Option<TokenStream> {
        let (op, arg, other) = match node {
            Node::Div(a, b) => ("div", b, Some(a)),
            Node::Pow(a, b) => {
                let op =
                    if self.g.as_const(b).and_then(integer_exponent).is_some() { "powi" } else { "powf" };
                (op, a, Some(b))
            }
            Node::Func(f @ (Func::Sqrt | Func::Ln | Func::Asin | Func::Acos | Func::Exp | Func::Tan), a) => {
                (f.name(), a, None)
            }
            _ => return None,
        };
        let rt = &self.opts.runtime;
        let arg_tokens = names[&arg].clone();
        // the operands that could themselves be non-finite (constants are finite)
        let finite: Vec<TokenStream> = [Some(arg), other]
            .into_iter()
            .flatten()
            .filter(|&o| self.g.as_const(o).is_none())
            .map(|o| {
                let r = receiver(&names[&o], self.g.node(o));
                quote!(&& #r.is_finite())
            })
            .collect();
        let (at, text) = self.place(id);
        Some(quote! {
            if !#var.is_finite() #(#finite)* {
                return Err(#rt::DomainError { op: #op, arg: #arg_tokens, at: #at, expr: #text, t, q: q.to_vec() });
            }
        })
    }

    /// `FILE:LINE:COL` and source text of the expression node `id` came from.
    fn place(&self, id: Id) -> (String, String) {
        match (&self.opts.source, self.g.origin(id)) {
            (Some((file, src)), Some(span)) => {
                let (line, col) = dragline_lang::syntax::span::line_col(src, span.start);
                let text = src.get(span.start..span.end).unwrap_or("").trim().to_string();
                (format!("{file}:{line}:{col}"), text)
            }
            _ => (format!("{}.loop", self.model.name), String::new()),
        }
    }

    fn leaf(&self, node: Node, uses: &mut Uses) -> TokenStream {
        match node {
            Node::Const(b) => literal(f64::from_bits(b)),
            Node::Time => {
                uses.t = true;
                quote!(t)
            }
            Node::Coord(i) => {
                uses.q = true;
                let i = idx(i as usize);
                quote!(q[#i])
            }
            Node::Vel(i) => {
                uses.qd = true;
                let i = idx(i as usize);
                quote!(qd[#i])
            }
            Node::Param(i) => {
                uses.p = true;
                let f = super::name_ident(&self.model.params[i as usize].name);
                quote!(p.#f)
            }
            Node::Input { index, order } => {
                uses.u = true;
                // lowering left only supplied inputs
                let slot = idx(self.slots.get(index as usize).copied().flatten().unwrap_or(0));
                let k = idx(usize::from(order.min(2)));
                quote!(u[#slot][#k])
            }
            _ => unreachable!("not a leaf"),
        }
    }

    /// One operation on already-named operands.
    fn op(&self, node: Node, names: &HashMap<Id, TokenStream>) -> TokenStream {
        let name = |id: Id| names[&id].clone();
        let recv = |id: Id| receiver(&names[&id], self.g.node(id));
        match node {
            Node::Add(a, b) => {
                let (a, b) = (name(a), name(b));
                quote!(#a + #b)
            }
            Node::Sub(a, b) => {
                let (a, b) = (name(a), name(b));
                quote!(#a - #b)
            }
            Node::Mul(a, b) => {
                let (a, b) = (name(a), name(b));
                quote!(#a * #b)
            }
            Node::Div(a, b) => {
                let (a, b) = (name(a), name(b));
                quote!(#a / #b)
            }
            Node::Neg(a) => {
                let a = name(a);
                quote!(-#a)
            }
            Node::Pow(a, b) => {
                let base = recv(a);
                match self.g.as_const(b).and_then(integer_exponent) {
                    Some(k) => {
                        let k = Literal::i32_unsuffixed(k);
                        quote!(#base.powi(#k))
                    }
                    None => {
                        let b = name(b);
                        quote!(#base.powf(#b))
                    }
                }
            }
            // one of sin, cos alone: the same function as the pairs (one result, one value
            // everywhere; the unused half is dead code once inlined)
            Node::Func(Func::Sin, a) => {
                let a = name(a);
                quote!(::dragline::__private::sin_cos(#a).0)
            }
            Node::Func(Func::Cos, a) => {
                let a = name(a);
                quote!(::dragline::__private::sin_cos(#a).1)
            }
            Node::Func(f, a) => {
                let a = recv(a);
                let m = Ident::new(f.name(), Span::call_site());
                quote!(#a.#m())
            }
            Node::Atan2(y, x) => {
                let (y, x) = (recv(y), name(x));
                quote!(#y.atan2(#x))
            }
            Node::Hypot(a, b) => {
                let (a, b) = (recv(a), name(b));
                quote!(#a.hypot(#b))
            }
            _ => unreachable!("leaves are named, not computed"),
        }
    }
}

/// Bodies with more statements than this are [`grouped`].
const FLAT_LETS_MAX: usize = 256;
/// Statements per group of a grouped body.
const GROUP: usize = 64;

/// The statements regrouped as `let (v3, v7, ...) = { let v0 = ...; ...; (v3, v7, ...) };`
/// blocks of [`GROUP`] statements, each handing on the locals read after it. Every `let`
/// opens a lexical scope nested in the previous one, and LLVM's debug-info writer recurses
/// once per level: a flat body of thousands of `let`s overflows rustc's stack in debug builds
/// (the 256-deep chain of `tests/it/scaling_family.rs`). Grouped, the nesting is the number of
/// groups plus one group's length; the values are the same.
fn grouped(
    lets: Vec<TokenStream>,
    bound: &[Vec<(Id, Ident)>],
    reads: &[Vec<Id>],
    roots: &[Id],
) -> Vec<TokenStream> {
    // the last statement reading each node (roots are read after all of them)
    let mut last_read: HashMap<Id, usize> = HashMap::new();
    for (k, ids) in reads.iter().enumerate() {
        for &id in ids {
            last_read.insert(id, k);
        }
    }
    for &r in roots {
        last_read.insert(r, usize::MAX);
    }
    let mut out = Vec::with_capacity(lets.len() / GROUP + 1);
    for (g, stmts) in lets.chunks(GROUP).enumerate() {
        let end = (g + 1) * GROUP; // first statement after the group
        let names: Vec<&Ident> = bound[g * GROUP..(g * GROUP + stmts.len())]
            .iter()
            .flatten()
            .filter(|(id, _)| last_read.get(id).is_some_and(|&k| k >= end))
            .map(|(_, name)| name)
            .collect();
        out.push(if names.is_empty() {
            quote!({ #(#stmts)* })
        } else {
            quote!(let (#(#names,)*) = { #(#stmts)* (#(#names,)*) };)
        });
    }
    out
}

/// The exponent as `i32` if it is an integer `powi` handles exactly.
pub fn integer_exponent(b: f64) -> Option<i32> {
    (b.fract() == 0.0 && b.abs() <= 64.0).then_some(b as i32)
}

/// Negative literals need parentheses as a method receiver (`(-2.0_f64).powf(x)`).
fn receiver(tokens: &TokenStream, node: Node) -> TokenStream {
    match node {
        Node::Const(b) if f64::from_bits(b).is_sign_negative() => quote!((#tokens)),
        _ => tokens.clone(),
    }
}

/// Every node reachable from `roots`, in topological (ascending id) order, not descending
/// below a node for which `stop` holds (it is listed, its children are not visited for it).
pub(super) fn reachable_until(g: &Graph, roots: &[Id], stop: impl Fn(Id) -> bool) -> Vec<Id> {
    // a set, not a flag per graph node: a large model's chunks each reach a small part
    let mut seen: HashSet<Id> = HashSet::with_capacity(4 * roots.len());
    let mut stack: Vec<Id> = roots.to_vec();
    let mut out = Vec::new();
    while let Some(id) = stack.pop() {
        if seen.insert(id) {
            out.push(id);
            if !stop(id) {
                stack.extend(g.node(id).children());
            }
        }
    }
    out.sort_unstable();
    out
}
