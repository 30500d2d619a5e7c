//! The small-model layout: fixed-size arrays in and out of every inherent function, J dense,
//! and the trait methods as views, one call and one copy.

use super::body::{reachable_until, Body, Mode, Uses};
use super::{buffer, idx, shaped_type, shaped_value, Args, Emitter, Shape};
use dragline_lang::quantity::{Layout, Quantity};
use dragline_lang::symbolic::graph::{Id, Node};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use std::collections::HashMap;

impl Emitter<'_> {
    /// The inherent evaluation functions of a small model: one per quantity, then G and J
    /// together.
    pub(super) fn small_inherent_fns(&self) -> Vec<TokenStream> {
        let d = self.d;
        let mut fns: Vec<TokenStream> = Quantity::ALL.into_iter().map(|q| self.function(q)).collect();
        fns.push(self.residual_jacobian(&d[Quantity::Residual], &d[Quantity::Jacobian]));
        fns
    }

    /// The trait's evaluation methods of a small model: the fixed-size views of every slice
    /// first (all length checks before any arithmetic, so LLVM keeps the evaluation in one
    /// basic block and fuses each sine-cosine pair into one `sincos`), then the inherent
    /// function, then one copy into the output.
    pub(super) fn small_trait_fns(&self) -> TokenStream {
        let rt = &self.opts.runtime;
        let (n, m) = (self.model.n(), self.model.m());
        let [nm, m_lit] = [n * m, m].map(idx);
        let fused = self.fused_trait_fns();
        let mut fns = Vec::with_capacity(Quantity::COUNT + 1);
        for q in Quantity::ALL {
            let method = format_ident!("{}", q.method());
            let buf = format_ident!("{}", buffer(q));
            let (params, views, args) = self.trait_state(q);
            let layout = q.layout();
            let (elem, count, store) = match layout {
                Layout::RowsByCoords => {
                    (quote!(f64), nm.clone(), quote!(#rt::__private::flatten(&Self::#method(#args), #buf);))
                }
                Layout::Points => {
                    (quote!([f64; 3]), idx(layout.rows(self.model)), quote!(*#buf = Self::#method(#args);))
                }
                _ => (quote!(f64), idx(layout.rows(self.model)), quote!(*#buf = Self::#method(#args);)),
            };
            fns.push(quote! {
                #[inline]
                fn #method(&self, #params, #buf: &mut [#elem]) {
                    #views
                    let #buf = Self::out::<#elem, #count>(#buf);
                    #store
                }
            });
            if q == Quantity::Jacobian {
                let qu = self.trait_state(Quantity::Residual).1;
                fns.push(quote! {
                    #[inline]
                    fn residual_jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64], j: &mut [f64]) {
                        #qu
                        let g = Self::out::<f64, #m_lit>(g);
                        let j = Self::out::<f64, #nm>(j);
                        let (gv, jv) = Self::residual_jacobian(self, q, t, u);
                        *g = gv;
                        #rt::__private::flatten(&jv, j);
                    }
                });
            }
        }
        quote! {
            #fused
            #(#fns)*
        }
    }

    /// The trait methods that evaluate several quantities as one block, so the sines and
    /// cosines they share are computed once: `acceleration_terms` (G, J, G_t and gamma: a
    /// Baumgarte stage) and `velocity_acceleration` (G_t, the velocity solve, then gamma at the
    /// solved velocity: a tracking step). Square models only; others keep the trait defaults.
    fn fused_trait_fns(&self) -> TokenStream {
        let (d, n, m) = (self.d, self.model.n(), self.model.m());
        if n != m {
            return TokenStream::new();
        }
        let rt = &self.opts.runtime;
        let [n_lit, nm] = [n, n * m].map(idx);

        // acceleration_terms: one body over all four
        let roots: Vec<Id> = [Quantity::Residual, Quantity::Jacobian, Quantity::GT, Quantity::Gamma]
            .into_iter()
            .flat_map(|k| &d[k])
            .copied()
            .collect();
        let all = self.body_with(&roots, Mode::FAST);
        let [q, qd, t, u] = arg_names(&all.uses);
        let ns = self.model.supplied();
        let all_views = views(rt, &all.uses, n, ns);
        let pre = all.preamble();
        let lets = &all.lets;
        let e = &all.exprs;
        let (g, rest) = e.split_at(m);
        let (j, rest) = rest.split_at(n * m);
        let (gt, gamma) = rest.split_at(m);

        // velocity_acceleration: G_t and every velocity-free part of gamma, the solve, then the
        // rest of gamma at the solved velocity
        let frontier = self.velocity_free_frontier(&d[Quantity::Gamma]);
        let va = self.around_velocity_solve(&d[Quantity::GT], &frontier);
        let ([vq, _, vt, vu], vviews, vpre, qd_read) = (&va.args, &va.views, &va.pre, &va.qd_read);
        let (lets1, lets2) = (&va.lets_before, &va.lets_after);
        let minus_gt = va.lead.iter().map(|e| quote!(-(#e)));
        let gamma2 = &va.gamma;

        // tracking_terms: G, J, G_t and the velocity-free part of gamma, the solver's verdict,
        // then the two solves around the rest of gamma
        let lead: Vec<Id> = [Quantity::Residual, Quantity::Jacobian, Quantity::GT]
            .into_iter()
            .flat_map(|k| &d[k])
            .copied()
            .collect();
        let tr = self.around_velocity_solve(&lead, &frontier);
        let ([tq, _, tt, tu], tviews, tpre, tqd_read) = (&tr.args, &tr.views, &tr.pre, &tr.qd_read);
        let (tlets1, tlets2) = (&tr.lets_before, &tr.lets_after);
        let (tg, rest) = tr.lead.split_at(m);
        let (tj, tgt) = rest.split_at(n * m);
        let tminus_gt = tgt.iter().map(|e| quote!(-(#e)));
        let tgamma = &tr.gamma;
        quote! {
            #[inline]
            fn acceleration_terms(
                &self,
                #q: &[f64],
                #qd: &[f64],
                #t: f64,
                #u: &[[f64; 3]],
                g_out: &mut [f64],
                j_out: &mut [f64],
                g_t_out: &mut [f64],
                gamma_out: &mut [f64],
            ) {
                #all_views
                let g_out = Self::out::<f64, #n_lit>(g_out);
                let j_out = Self::out::<f64, #nm>(j_out);
                let g_t_out = Self::out::<f64, #n_lit>(g_t_out);
                let gamma_out = Self::out::<f64, #n_lit>(gamma_out);
                #pre
                #(#lets)*
                *g_out = [#(#g),*];
                *j_out = [#(#j),*];
                *g_t_out = [#(#gt),*];
                *gamma_out = [#(#gamma),*];
            }
            #[inline]
            fn velocity_acceleration(
                &self,
                #vq: &[f64],
                #vt: f64,
                #vu: &[[f64; 3]],
                solve: &mut dyn FnMut(&mut [f64]),
                qd_out: &mut [f64],
                qdd_out: &mut [f64],
            ) {
                #vviews
                let qd_out = Self::out::<f64, #n_lit>(qd_out);
                let qdd_out = Self::out::<f64, #n_lit>(qdd_out);
                #vpre
                #(#lets1)*
                *qd_out = [#(#minus_gt),*];
                solve(&mut qd_out[..]);
                #qd_read
                #(#lets2)*
                *qdd_out = [#(#gamma2),*];
                solve(&mut qdd_out[..]);
            }
            #[inline]
            fn tracking_terms(
                &self,
                #tq: &[f64],
                #tt: f64,
                #tu: &[[f64; 3]],
                g_out: &mut [f64],
                j_out: &mut [f64],
                solver: &mut dyn #rt::PointSolver,
                qd_out: &mut [f64],
                qdd_out: &mut [f64],
            ) -> bool {
                #tviews
                let g_out = Self::out::<f64, #n_lit>(g_out);
                let j_out = Self::out::<f64, #nm>(j_out);
                let qd_out = Self::out::<f64, #n_lit>(qd_out);
                let qdd_out = Self::out::<f64, #n_lit>(qdd_out);
                #tpre
                #(#tlets1)*
                *g_out = [#(#tg),*];
                *j_out = [#(#tj),*];
                if !solver.accept(&g_out[..], &j_out[..]) {
                    return false;
                }
                *qd_out = [#(#tminus_gt),*];
                solver.solve(&mut qd_out[..]);
                #tqd_read
                #(#tlets2)*
                *qdd_out = [#(#tgamma),*];
                solver.solve(&mut qdd_out[..]);
                true
            }
        }
    }

    /// The two bodies of a function that solves for qd in between (`velocity_acceleration`,
    /// `tracking_terms`): before the solve `lead` (its expressions, in order) and the
    /// velocity-free `frontier` of gamma, after it the rest of gamma at the solved qd.
    fn around_velocity_solve(&self, lead: &[Id], frontier: &[Id]) -> AroundSolve {
        let first_roots: Vec<Id> = lead.iter().chain(frontier).copied().collect();
        let mut first = self.body_with(&first_roots, Mode::FAST);
        let known: HashMap<Id, TokenStream> =
            frontier.iter().zip(&first.exprs[lead.len()..]).map(|(&id, e)| (id, e.clone())).collect();
        let second = self.body_after(&self.d[Quantity::Gamma], Mode::FAST, &known, "w");
        let uses = union(&first.uses, &second.uses);
        let (n, ns) = (self.model.n(), self.model.supplied());
        let n_lit = idx(n);
        first.exprs.truncate(lead.len());
        AroundSolve {
            args: arg_names(&uses),
            views: views(&self.opts.runtime, &Uses { qd: false, ..uses }, n, ns),
            pre: Body { lets: Vec::new(), exprs: Vec::new(), uses }.preamble(),
            qd_read: uses.qd.then(|| quote!(let qd: &[f64; #n_lit] = qd_out;)),
            lead: first.exprs,
            lets_before: first.lets,
            lets_after: second.lets,
            gamma: second.exprs,
        }
    }

    /// The maximal velocity-free subexpressions of `roots` (which depend on the `Vel` leaves):
    /// the children without velocities of nodes with them, and the roots without any.
    fn velocity_free_frontier(&self, roots: &[Id]) -> Vec<Id> {
        let order = reachable_until(self.g, roots, |_| false);
        let mut has_vel: HashMap<Id, bool> = HashMap::with_capacity(order.len());
        // ascending ids: children before parents
        for &id in &order {
            let node = self.g.node(id);
            let v = matches!(node, Node::Vel(_)) || node.children().any(|c| has_vel[&c]);
            has_vel.insert(id, v);
        }
        let mut frontier = Vec::new();
        let push = |id: Id, frontier: &mut Vec<Id>| {
            if !self.g.node(id).is_leaf() && !frontier.contains(&id) {
                frontier.push(id);
            }
        };
        for &id in &order {
            if has_vel[&id] {
                for c in self.g.node(id).children() {
                    if !has_vel[&c] {
                        push(c, &mut frontier);
                    }
                }
            }
        }
        for &r in roots {
            if !has_vel[&r] {
                push(r, &mut frontier);
            }
        }
        frontier.sort_unstable();
        frontier
    }

    /// The generated function of `q`, returning its roots in their shape, and its checked twin
    /// `<name>_checked` ([`Quantity::checked_twin`]), which returns the first domain error
    /// with its place in the file.
    fn function(&self, q: Quantity) -> TokenStream {
        let (name, doc, roots, shape) = (q.method(), q.doc(), &self.d[q], self.shape(q));
        let args = if q.reads_velocities() { Args::QQd } else { Args::Q };
        let fast = self.function_body(name, doc, roots, shape, args, false);
        let checked = q.checked_twin().then(|| self.function_body(name, doc, roots, shape, args, true));
        quote!(#fast #checked)
    }

    fn function_body(
        &self,
        name: &str,
        doc: &str,
        roots: &[Id],
        shape: Shape,
        args: Args,
        checked: bool,
    ) -> TokenStream {
        if checked {
            let body = self.body_with(roots, Mode::CHECKED);
            let rt = &self.opts.runtime;
            let fname = format_ident!("{}_checked", name);
            let doc = format!(
                " As [`Self::{name}`], checking every operation that can leave its domain (sqrt, ln, asin, acos, exp, tan, division, powers): the first that gives a non-finite value from finite operands is returned with its place in the `.loop` file."
            );
            let ret = shaped_type(roots.len(), shape);
            let value = shaped_value(&body.exprs, shape);
            let sig = self.signature(&body.uses, args);
            let pre = body.preamble();
            let lets = &body.lets;
            return quote! {
                #[doc = #doc]
                pub fn #fname(&self, #sig) -> ::core::result::Result<#ret, #rt::DomainError> {
                    #pre
                    #(#lets)*
                    Ok(#value)
                }
            };
        }
        let body = self.body_with(roots, Mode::FAST);
        let fname = format_ident!("{}", name);
        let doc = format!(" {doc}");
        let ret = shaped_type(roots.len(), shape);
        let value = shaped_value(&body.exprs, shape);
        let sig = self.signature(&body.uses, args);
        let pre = body.preamble();
        let lets = &body.lets;
        quote! {
            #[doc = #doc]
            #[inline]
            pub fn #fname(&self, #sig) -> #ret {
                #pre
                #(#lets)*
                #value
            }
        }
    }

    fn residual_jacobian(&self, residual: &[Id], jacobian: &[Id]) -> TokenStream {
        let roots: Vec<Id> = residual.iter().chain(jacobian).copied().collect();
        let body = self.body_with(&roots, Mode::FAST);
        let (m, n) = (residual.len(), self.model.n());
        let g = shaped_value(&body.exprs[..m], Shape::Vector);
        let j = shaped_value(&body.exprs[m..], Shape::Matrix(n));
        let sig = self.signature(&body.uses, Args::Q);
        let pre = body.preamble();
        let lets = &body.lets;
        let (m, n) = (idx(m), idx(n));
        quote! {
            /// G and J together, sharing their common subexpressions (what Newton needs).
            #[inline]
            pub fn residual_jacobian(&self, #sig) -> ([f64; #m], [[f64; #n]; #m]) {
                #pre
                #(#lets)*
                (#g, #j)
            }
        }
    }
}

/// See [`Emitter::around_velocity_solve`]: the pieces of a function that solves for qd
/// between two bodies (`qd_out` holds the solved velocity, read as `qd` after the solve).
struct AroundSolve {
    /// The names of q, qd, t and u (`_`-prefixed when unused).
    args: [TokenStream; 4],
    /// The fixed-size views of the arguments used (qd is read from `qd_out` instead).
    views: TokenStream,
    /// The parameter and cache reads.
    pre: TokenStream,
    /// `let qd = qd_out;` when the second body reads qd.
    qd_read: Option<TokenStream>,
    /// The expressions of the lead roots, in order.
    lead: Vec<TokenStream>,
    lets_before: Vec<TokenStream>,
    lets_after: Vec<TokenStream>,
    /// gamma at the solved qd.
    gamma: Vec<TokenStream>,
}

/// The names of the trait arguments q, qd, t, u: `_`-prefixed when the body does not read them.
fn arg_names(uses: &Uses) -> [TokenStream; 4] {
    let name = |used: bool, n: &str| {
        let id = if used { format_ident!("{}", n) } else { format_ident!("_{}", n) };
        quote!(#id)
    };
    [name(uses.q, "q"), name(uses.qd, "qd"), name(uses.t, "t"), name(uses.u, "u")]
}

/// The fixed-size views (n coordinates, ns supplied inputs) of the slice arguments a body reads.
fn views(rt: &TokenStream, uses: &Uses, n: usize, ns: usize) -> TokenStream {
    let (n, ns) = (idx(n), idx(ns));
    let q = uses.q.then(|| quote!(let q = #rt::__private::fixed::<f64, #n>(q);));
    let qd = uses.qd.then(|| quote!(let qd = #rt::__private::fixed::<f64, #n>(qd);));
    let u = uses.u.then(|| quote!(let u = #rt::__private::fixed::<[f64; 3], #ns>(u);));
    quote!(#q #qd #u)
}

/// What either of two bodies reads.
fn union(a: &Uses, b: &Uses) -> Uses {
    Uses { q: a.q || b.q, qd: a.qd || b.qd, t: a.t || b.t, u: a.u || b.u, p: a.p || b.p, c: a.c || b.c }
}
