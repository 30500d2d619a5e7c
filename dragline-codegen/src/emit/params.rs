//! The parameter struct, the parameter cache and the accessors that keep it current.
//!
//! Every parameter-only operation a hot function reaches (without passing through another) is
//! computed once into the generated type's private `cache: [f64; K]` by `compute_cache`, and
//! read as `c[k]`. The parameters are private too; `with_params`, `set_params` and the guard
//! `params_mut()` (recomputing on drop) are the only ways to change them, so the cache is
//! never stale.

use super::body::{reachable_until, Mode};
use super::{idx, literal, Emitter};
use dragline_lang::symbolic::graph::{Graph, Id, Node};
use proc_macro2::{Ident, TokenStream};
use quote::quote;

impl Emitter<'_> {
    pub(super) fn params_struct(&self, params_ty: &Ident) -> TokenStream {
        let fields: Vec<Ident> = self.model.params.iter().map(|p| super::name_ident(&p.name)).collect();
        let values: Vec<TokenStream> = self.model.params.iter().map(|p| literal(p.default)).collect();
        let docs: Vec<String> =
            self.model.params.iter().map(|p| format!(" `{}` (default {:?})", p.name, p.default)).collect();
        let names: Vec<&str> = self.model.params.iter().map(|p| p.name.as_str()).collect();
        quote! {
            /// Parameters of the mechanism, with the `.loop` file's values as defaults.
            // field names are the file's (`L5`, `Rs`), whatever their case
            #[allow(non_snake_case)]
            #[derive(Clone, Copy, Debug, PartialEq)]
            pub struct #params_ty {
                #( #[doc = #docs] pub #fields: f64, )*
            }

            impl Default for #params_ty {
                fn default() -> Self {
                    Self { #( #fields: #values, )* }
                }
            }

            impl #params_ty {
                /// A parameter by name, to read or change it.
                pub fn get_mut(&mut self, name: &str) -> Option<&mut f64> {
                    match name {
                        #( #names => Some(&mut self.#fields), )*
                        _ => None,
                    }
                }
            }
        }
    }

    /// The cache field, if anything is cached.
    pub(super) fn cache_field(&self) -> Option<TokenStream> {
        (!self.cached.is_empty()).then(|| {
            let k = idx(self.cached.len());
            quote! {
                /// Every parameter-only subexpression the evaluations use, computed from
                /// `params` whenever they are set.
                cache: [f64; #k],
            }
        })
    }

    /// Constructors, the parameter accessors, the cache computation and the guard type.
    pub(super) fn cache_items(&self, params_ty: &Ident, guard_ty: &Ident, ty: &Ident) -> TokenStream {
        let k = idx(self.cached.len());
        let (init, refresh, compute) = if self.cached.is_empty() {
            (quote!(Self { params }), quote!(), quote!())
        } else {
            let body = self.body_with(&self.cached, Mode::PLAIN);
            let lets = &body.lets;
            let exprs = &body.exprs;
            let p = if body.uses.p { quote!(p) } else { quote!(_p) };
            (
                quote!(Self { cache: Self::compute_cache(&params), params }),
                quote!(self.cache = Self::compute_cache(&self.params);),
                quote! {
                    /// Every cached parameter-only subexpression, from `p`.
                    fn compute_cache(#p: &#params_ty) -> [f64; #k] {
                        #(#lets)*
                        [#(#exprs),*]
                    }
                },
            )
        };
        let guard_doc = format!(
            " Write access to a [`{ty}`]'s parameters (from [`{ty}::params_mut`]): dereferences to \
             [`{params_ty}`] and recomputes the parameter cache when dropped."
        );
        quote! {
            impl Default for #ty {
                fn default() -> Self {
                    Self::with_params(#params_ty::default())
                }
            }

            impl #ty {
                /// The mechanism with the file's parameter values.
                pub fn new() -> Self {
                    Self::default()
                }

                /// The mechanism with the given parameters.
                pub fn with_params(params: #params_ty) -> Self {
                    #init
                }

                /// The parameters.
                #[inline]
                pub fn params(&self) -> &#params_ty {
                    &self.params
                }

                /// Replaces the parameters (and recomputes what depends on them alone).
                pub fn set_params(&mut self, params: #params_ty) {
                    self.params = params;
                    self.refresh();
                }

                /// The parameters, to change in place: `m.params_mut().a = 0.06;` or
                /// `*m.params_mut().get_mut("a").unwrap() = 0.06;`. The cache is recomputed
                /// when the returned guard is dropped (at the end of the statement for a
                /// temporary).
                pub fn params_mut(&mut self) -> #guard_ty<'_> {
                    #guard_ty { owner: self }
                }

                fn refresh(&mut self) {
                    #refresh
                }

                #compute
            }

            #[doc = #guard_doc]
            #[derive(Debug)]
            pub struct #guard_ty<'a> {
                owner: &'a mut #ty,
            }

            impl ::core::ops::Deref for #guard_ty<'_> {
                type Target = #params_ty;
                fn deref(&self) -> &#params_ty {
                    &self.owner.params
                }
            }

            impl ::core::ops::DerefMut for #guard_ty<'_> {
                fn deref_mut(&mut self) -> &mut #params_ty {
                    &mut self.owner.params
                }
            }

            impl Drop for #guard_ty<'_> {
                fn drop(&mut self) {
                    self.owner.refresh();
                }
            }
        }
    }
}

/// The parameter-only subexpressions worth caching: operations (not leaves) that depend on
/// parameters and constants only, and that `roots` reach without passing through another such
/// node. Every function's frontier is a subset of this, the frontier of all of them.
pub(super) fn cacheable(g: &Graph, roots: &[Id]) -> Vec<Id> {
    let mut param_only = vec![false; g.len()];
    for (i, node) in g.nodes().iter().enumerate() {
        param_only[i] = match node {
            Node::Const(_) | Node::Param(_) => true,
            n if n.is_leaf() => false,
            n => n.children().all(|c| param_only[c.index()]),
        };
    }
    let stop = |id: Id| param_only[id.index()] && !g.node(id).is_leaf();
    reachable_until(g, roots, stop).into_iter().filter(|&id| stop(id)).collect()
}
