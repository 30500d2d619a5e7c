//! The small-model layout: fixed-size arrays in and out of every inherent function, J dense,
//! and the trait methods as views, one call and one copy.

use super::body::Mode;
use super::{idx, shaped_type, shaped_value, Args, Emitter, Shape, CHECKED};
use crate::graph::Id;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

impl Emitter<'_> {
    /// The inherent evaluation functions of a small model.
    pub(super) fn small_inherent_fns(&self) -> Vec<TokenStream> {
        let (d, n) = (self.d, self.model.n());
        vec![
            self.function(
                "residual",
                "G(q, t): the constraint residuals.",
                &d.residual,
                Shape::Vector,
                Args::Q,
            ),
            self.function("jacobian", "J = dG/dq, row-major.", &d.jacobian, Shape::Matrix(n), Args::Q),
            self.function(
                "g_t",
                "G_t = dG/dt at fixed q (through the inputs).",
                &d.g_t,
                Shape::Vector,
                Args::Q,
            ),
            self.function("g_tt", "G_tt = d2G/dt2 at fixed q.", &d.g_tt, Shape::Vector, Args::Q),
            self.function(
                "j_t",
                "J_t = dJ/dt at fixed q (the paper's h_tq).",
                &d.j_t,
                Shape::Matrix(n),
                Args::Q,
            ),
            self.function(
                "gamma",
                "gamma = -(J qd)_q qd - 2 J_t qd - G_tt: the acceleration right-hand side, J qdd = gamma.",
                &d.gamma,
                Shape::Vector,
                Args::QQd,
            ),
            self.function("points", "World positions of every point.", &d.points, Shape::Matrix(3), Args::Q),
            self.function(
                "point_velocities",
                "World velocities of every point.",
                &d.point_velocities,
                Shape::Matrix(3),
                Args::QQd,
            ),
            self.function("outputs", "Every named output.", &d.outputs, Shape::Vector, Args::Q),
            self.function(
                "bound_values",
                "The value of every bounded expression.",
                &d.bounds,
                Shape::Vector,
                Args::Q,
            ),
            self.residual_jacobian(&d.residual, &d.jacobian),
        ]
    }

    /// The trait's evaluation methods of a small model: the fixed-size views of every slice
    /// first (all length checks before any arithmetic, so LLVM keeps the evaluation in one
    /// basic block and fuses each sine-cosine pair into one `sincos`), then the inherent
    /// function, then one copy into the output.
    pub(super) fn small_trait_fns(&self) -> TokenStream {
        let rt = &self.opts.runtime;
        let (n, m) = (self.model.n(), self.model.m());
        let (np, no, nb) = (self.model.points.len(), self.model.outputs.len(), self.model.bounds.len());
        let [nm, m, np, no, nb] = [n * m, m, np, no, nb].map(idx);
        let qu = quote! {
            let q = #rt::__private::fixed(q);
            let u = #rt::__private::fixed(u);
        };
        let qqdu = quote! {
            let q = #rt::__private::fixed(q);
            let qd = #rt::__private::fixed(qd);
            let u = #rt::__private::fixed(u);
        };
        quote! {
            #[inline]
            fn residual(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64]) {
                #qu
                let g = Self::out::<f64, #m>(g);
                *g = Self::residual(self, q, t, u);
            }
            #[inline]
            fn jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]], j: &mut [f64]) {
                #qu
                let j = Self::out::<f64, #nm>(j);
                #rt::__private::flatten(&Self::jacobian(self, q, t, u), j);
            }
            #[inline]
            fn residual_jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64], j: &mut [f64]) {
                #qu
                let g = Self::out::<f64, #m>(g);
                let j = Self::out::<f64, #nm>(j);
                let (gv, jv) = Self::residual_jacobian(self, q, t, u);
                *g = gv;
                #rt::__private::flatten(&jv, j);
            }
            #[inline]
            fn g_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
                #qu
                let out = Self::out::<f64, #m>(out);
                *out = Self::g_t(self, q, t, u);
            }
            #[inline]
            fn g_tt(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
                #qu
                let out = Self::out::<f64, #m>(out);
                *out = Self::g_tt(self, q, t, u);
            }
            #[inline]
            fn j_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
                #qu
                let out = Self::out::<f64, #nm>(out);
                #rt::__private::flatten(&Self::j_t(self, q, t, u), out);
            }
            #[inline]
            fn gamma(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
                #qqdu
                let out = Self::out::<f64, #m>(out);
                *out = Self::gamma(self, q, qd, t, u);
            }
            #[inline]
            fn points(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
                #qu
                let out = Self::out::<[f64; 3], #np>(out);
                *out = Self::points(self, q, t, u);
            }
            #[inline]
            fn point_velocities(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
                #qqdu
                let out = Self::out::<[f64; 3], #np>(out);
                *out = Self::point_velocities(self, q, qd, t, u);
            }
            #[inline]
            fn outputs(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
                #qu
                let out = Self::out::<f64, #no>(out);
                *out = Self::outputs(self, q, t, u);
            }
            #[inline]
            fn bound_values(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
                #qu
                let out = Self::out::<f64, #nb>(out);
                *out = Self::bound_values(self, q, t, u);
            }
        }
    }

    /// One generated function returning `roots` in `shape`, and its checked twin
    /// `<name>_checked`, which returns the first domain error with its place in the file.
    fn function(&self, name: &str, doc: &str, roots: &[Id], shape: Shape, args: Args) -> TokenStream {
        let fast = self.function_body(name, doc, roots, shape, args, false);
        // the solvers' quantities get a checked twin; positions and outputs derive from them
        let checked =
            CHECKED.contains(&name).then(|| self.function_body(name, doc, roots, shape, args, true));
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
