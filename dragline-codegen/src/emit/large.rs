//! The large-model layout ([`super::is_large`]): no matrix on the stack, J as its nonzeros.
//!
//! - `NNZ` and `JACOBIAN_PATTERN: [(u32, u32); NNZ]`, J's structural nonzeros (entries that are
//!   not the constant 0 in J or J_t), row-major; the trait's `jacobian_pattern` returns it.
//! - Inherent functions write into `&mut [f64; K]` outputs instead of returning arrays:
//!   `residual(q, t, u, out)`, `g_t`, `g_tt`, `gamma(q, qd, t, u, out)`, `points`,
//!   `point_velocities`, `outputs`, `bound_values`, and for the matrices only their values in
//!   pattern order: `jacobian_values(q, t, u, values)`, `j_t_values` (J_t at J's pattern,
//!   zeros included) and `residual_jacobian_values(q, t, u, g, values)`. No `_checked` twins
//!   (the run-time evaluator reports domain errors of any model).
//! - The trait's dense `jacobian`, `residual_jacobian` and `j_t` write the values at the front
//!   of the caller's m x n slice and spread them to their row-major places in place, zeros
//!   elsewhere: no scratch storage.
//! - Long functions are split into chunks of at most [`CHUNK`] operations, each its own
//!   function writing its share of the outputs (recomputing what chunks share), so rustc and
//!   LLVM see many small functions instead of one with tens of thousands of `let`s.

use super::body::{Mode, Uses};
use super::{buffer, idx, Args, Emitter};
use dragline_lang::quantity::{Layout, Quantity};
use dragline_lang::symbolic::graph::Id;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// Most operations per generated function before it is split.
pub const CHUNK: usize = 500;

/// J's structural nonzeros, row-major: where J or J_t is not the constant 0.
pub(super) fn pattern(e: &Emitter) -> Vec<(u32, u32)> {
    let n = e.model.n();
    let zero = |id: Id| e.g.is_const(id, 0.0);
    let (j, j_t) = (&e.d[Quantity::Jacobian], &e.d[Quantity::JT]);
    (0..j.len())
        .filter(|&k| !zero(j[k]) || !zero(j_t[k]))
        .map(|k| ((k / n.max(1)) as u32, (k % n.max(1)) as u32))
        .collect()
}

/// One output argument of a generated function.
struct Out {
    name: &'static str,
    ty: TokenStream,
}

/// One value to write: `root` into `place` of output `out`.
struct Target {
    root: Id,
    out: usize,
    place: TokenStream,
}

/// Targets writing `roots` in order into output `out` (`out[k]`).
fn flat(roots: &[Id], out: usize) -> Vec<Target> {
    roots
        .iter()
        .enumerate()
        .map(|(k, &root)| Target {
            root,
            out,
            place: {
                let k = idx(k);
                quote!([#k])
            },
        })
        .collect()
}

/// Targets writing 3 values per point (`out[i][k]`).
fn triples(roots: &[Id], out: usize) -> Vec<Target> {
    roots
        .iter()
        .enumerate()
        .map(|(j, &root)| {
            let (i, k) = (idx(j / 3), idx(j % 3));
            Target { root, out, place: quote!([#i][#k]) }
        })
        .collect()
}

impl Emitter<'_> {
    /// Consecutive groups of targets, each reaching at most about `max_function_ops`
    /// operations, or more where that limit would make the chunks recompute much of each
    /// other's work: each chunk evaluates everything its targets reach, so targets that share
    /// long subexpressions (the rope's equilibrium rows share the running sums of its chain)
    /// would be recomputed once per chunk, quadratic in the model's size. The limit is doubled
    /// until the chunks together do at most twice the distinct operations.
    fn chunks(&self, targets: &[Target]) -> Vec<std::ops::Range<usize>> {
        let distinct = self.chunks_with(targets, usize::MAX, usize::MAX).map_or(0, |(_, total)| total);
        let mut limit = self.opts.max_function_ops;
        loop {
            // (one chunk, at the latest when the limit saturates, does exactly `distinct`)
            if let Some((chunks, _)) = self.chunks_with(targets, limit, distinct.saturating_mul(2)) {
                return chunks;
            }
            limit = limit.saturating_mul(2);
        }
    }

    /// [`Emitter::chunks`] for one limit, and the operations all its chunks evaluate; `None`
    /// as soon as they exceed `budget`. A limit too small for chains like the rope's makes
    /// chunks of one root each re-walking the shared part, quadratic in the model's size:
    /// giving up at the budget keeps every attempt linear.
    fn chunks_with(
        &self,
        targets: &[Target],
        limit: usize,
        budget: usize,
    ) -> Option<(Vec<std::ops::Range<usize>>, usize)> {
        let mut total = 0;
        let mut seen = vec![false; self.g.len()];
        let mut touched = Vec::new();
        let mut stack = Vec::new();
        let mut out = Vec::new();
        let (mut start, mut size) = (0, 0);
        for (i, t) in targets.iter().enumerate() {
            loop {
                // operations this root adds to the chunk
                let mut added = 0;
                stack.push(t.root);
                while let Some(id) = stack.pop() {
                    if std::mem::replace(&mut seen[id.index()], true) {
                        continue;
                    }
                    touched.push(id);
                    let node = self.g.node(id);
                    if node.is_leaf() || self.cache_slot.contains_key(&id) {
                        continue;
                    }
                    added += 1;
                    stack.extend(node.children());
                }
                if size + added <= limit || i == start {
                    size += added;
                    if total + size > budget {
                        return None;
                    }
                    break;
                }
                // close the chunk before this root; recount it in a fresh one
                for id in touched.drain(..) {
                    seen[id.index()] = false;
                }
                out.push(start..i);
                total += size;
                (start, size) = (i, 0);
            }
        }
        if start < targets.len() || out.is_empty() {
            out.push(start..targets.len());
        }
        Some((out, total + size))
    }

    /// A function writing `targets` into `outs`, split into chunks if long.
    fn writer(&self, name: &str, doc: &str, args: Args, outs: &[Out], targets: &[Target]) -> TokenStream {
        let fname = format_ident!("{}", name);
        let chunks = self.chunks(targets);
        let all = Uses { q: true, qd: true, t: true, u: true, p: false, c: false };
        if chunks.len() == 1 {
            let (sig, body) = self.chunk(args, outs, targets);
            return quote! {
                #[doc = #doc]
                pub fn #fname(&self, #sig) { #body }
            };
        }
        let mut parts = Vec::new();
        let mut calls = Vec::new();
        let names: Vec<TokenStream> = outs
            .iter()
            .map(|o| {
                let n = format_ident!("{}", o.name);
                quote!(#n)
            })
            .collect();
        let state = match args {
            Args::Q => quote!(q, t, u),
            Args::QQd => quote!(q, qd, t, u),
        };
        for (k, range) in chunks.into_iter().enumerate() {
            let part = format_ident!("{}_part{}", name, k);
            let (sig, body) = self.chunk(args, outs, &targets[range]);
            parts.push(quote! {
                #[inline(never)]
                fn #part(&self, #sig) { #body }
            });
            calls.push(quote!(self.#part(#state, #(#names),*);));
        }
        let sig = self.out_signature(&all, args, outs, &vec![true; outs.len()]);
        let doc = format!("{doc} Runs as {} parts, each a function of its own.", calls.len());
        quote! {
            #[doc = #doc]
            pub fn #fname(&self, #sig) { #(#calls)* }
            #(#parts)*
        }
    }

    /// Signature and body of one chunk.
    fn chunk(&self, args: Args, outs: &[Out], targets: &[Target]) -> (TokenStream, TokenStream) {
        let roots: Vec<Id> = targets.iter().map(|t| t.root).collect();
        let body = self.body_with(&roots, Mode::FAST);
        let mut written = vec![false; outs.len()];
        let stores: Vec<TokenStream> = targets
            .iter()
            .zip(&body.exprs)
            .map(|(t, e)| {
                written[t.out] = true;
                let name = format_ident!("{}", outs[t.out].name);
                let place = &t.place;
                quote!(#name #place = #e;)
            })
            .collect();
        let sig = self.out_signature(&body.uses, args, outs, &written);
        let pre = body.preamble();
        let lets = &body.lets;
        (sig, quote!(#pre #(#lets)* #(#stores)*))
    }

    fn out_signature(&self, uses: &Uses, args: Args, outs: &[Out], written: &[bool]) -> TokenStream {
        let state = self.signature(uses, args);
        let outs = outs.iter().zip(written).map(|(o, &w)| {
            let name = if w { format_ident!("{}", o.name) } else { format_ident!("_{}", o.name) };
            let ty = &o.ty;
            quote!(#name: &mut #ty)
        });
        quote!(#state, #(#outs),*)
    }
}

/// The inherent functions of a large model.
pub(super) fn inherent_fns(e: &Emitter) -> Vec<TokenStream> {
    let d = e.d;
    let n = e.model.n();
    let pat = pattern(e);
    let nnz = pat.len();
    let at =
        |list: &[Id]| -> Vec<Id> { pat.iter().map(|&(r, c)| list[r as usize * n + c as usize]).collect() };
    let vec_ty = |len: usize| {
        let len = idx(len);
        quote!([f64; #len])
    };
    let tri_ty = |len: usize| {
        let len = idx(len / 3);
        quote!([[f64; 3]; #len])
    };
    let out = |ty| [Out { name: "out", ty }];
    let rows: Vec<TokenStream> = pat.iter().map(|&(r, c)| quote!((#r, #c))).collect();
    let nnz_lit = idx(nnz);
    let consts = quote! {
        /// Number of structural nonzeros of J (entries of `JACOBIAN_PATTERN`).
        pub const NNZ: usize = #nnz_lit;
        /// J's structural nonzeros as `(row, column)`, row-major: the order of every `_values`
        /// function.
        pub const JACOBIAN_PATTERN: [(u32, u32); #nnz_lit] = [#(#rows),*];

        /// Spreads the `NNZ` values at the front of `j` to their row-major places, zeros
        /// elsewhere (in place: each value moves to an index at or after its own).
        fn scatter(j: &mut [f64]) {
            let mut end = j.len();
            for (k, &(r, c)) in Self::JACOBIAN_PATTERN.iter().enumerate().rev() {
                let at = r as usize * Self::N + c as usize;
                let v = j[k];
                j[at + 1..end].fill(0.0);
                j[at] = v;
                end = at;
            }
            j[..end].fill(0.0);
        }
    };
    let mut fns = vec![consts];
    for q in Quantity::ALL {
        let doc = format!(" {}", q.doc_into());
        let args = if q.reads_velocities() { Args::QQd } else { Args::Q };
        let roots = &d[q];
        let f = match q.layout() {
            Layout::RowsByCoords => {
                let name = format!("{}_values", q.method());
                e.writer(&name, &doc, args, &out(vec_ty(nnz)), &flat(&at(roots), 0))
            }
            Layout::Points => e.writer(q.method(), &doc, args, &out(tri_ty(roots.len())), &triples(roots, 0)),
            _ => e.writer(q.method(), &doc, args, &out(vec_ty(roots.len())), &flat(roots, 0)),
        };
        fns.push(f);
        if q == Quantity::Jacobian {
            let residual = &d[Quantity::Residual];
            fns.push(e.writer(
                "residual_jacobian_values",
                " G into `g` and J's pattern entries into `values`, sharing their common subexpressions.",
                Args::Q,
                &[Out { name: "g", ty: vec_ty(residual.len()) }, Out { name: "values", ty: vec_ty(nnz) }],
                &flat(residual, 0).into_iter().chain(flat(&at(roots), 1)).collect::<Vec<_>>(),
            ));
        }
    }
    fns
}

/// The trait's evaluation methods of a large model.
pub(super) fn trait_fns(e: &Emitter) -> TokenStream {
    let (n, m) = (e.model.n(), e.model.m());
    let [nm, m] = [n * m, m].map(idx);
    let qu = e.trait_state(Quantity::Residual).1;
    let mut fns = Vec::with_capacity(Quantity::COUNT + 1);
    for q in Quantity::ALL {
        let method = format_ident!("{}", q.method());
        let buf = format_ident!("{}", buffer(q));
        let (params, views, args) = e.trait_state(q);
        let layout = q.layout();
        fns.push(match layout {
            Layout::RowsByCoords => {
                let values = format_ident!("{}_values", q.method());
                quote! {
                    fn #method(&self, #params, #buf: &mut [f64]) {
                        #views
                        let #buf = Self::out::<f64, #nm>(#buf);
                        Self::#values(#args, Self::out::<f64, { Self::NNZ }>(#buf));
                        Self::scatter(#buf);
                    }
                }
            }
            _ => {
                let elem = if layout == Layout::Points { quote!([f64; 3]) } else { quote!(f64) };
                let count = idx(layout.rows(e.model));
                quote! {
                    fn #method(&self, #params, #buf: &mut [#elem]) {
                        #views
                        let #buf = Self::out::<#elem, #count>(#buf);
                        Self::#method(#args, #buf);
                    }
                }
            }
        });
        if q == Quantity::Jacobian {
            fns.push(quote! {
                fn residual_jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64], j: &mut [f64]) {
                    #qu
                    let g = Self::out::<f64, #m>(g);
                    let j = Self::out::<f64, #nm>(j);
                    Self::residual_jacobian_values(self, q, t, u, g, Self::out::<f64, { Self::NNZ }>(j));
                    Self::scatter(j);
                }
            });
        }
    }
    quote! {
        fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
            Some(&Self::JACOBIAN_PATTERN)
        }
        fn jacobian_values(&self, q: &[f64], t: f64, u: &[[f64; 3]], values: &mut [f64]) {
            #qu
            let values = Self::out::<f64, { Self::NNZ }>(values);
            Self::jacobian_values(self, q, t, u, values);
        }
        fn residual_jacobian_values(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64], values: &mut [f64]) {
            #qu
            let g = Self::out::<f64, #m>(g);
            let values = Self::out::<f64, { Self::NNZ }>(values);
            Self::residual_jacobian_values(self, q, t, u, g, values);
        }
        #(#fns)*
    }
}
