//! The proc macro's whole job, as a plain function that tests can call: read the macro input,
//! find and compile the `.loop` source, and return the generated tokens or errors that point
//! at `FILE:LINE:COL`.
//!
//! Forms: `mechanism!("models/fourbar.loop")` (relative to the calling crate's manifest
//! directory, or to `CARGO_MANIFEST_DIR_OVERRIDE` when set, for trybuild's copied crates) and
//! `mechanism!(source = r#"..."#)` (inline; positions are line:col inside the string). Either
//! may be followed by `, jacobian = "dense"` or `, jacobian = "sparse"` to force the layout
//! (default: by size, see [`crate::emit::SPARSE_THRESHOLD`]).

use crate::emit::{emit, EmitOptions, JacobianStorage};
use dragline_lang::syntax::diag::Diagnostic;
use proc_macro2::{Span, TokenStream};
use std::path::PathBuf;
use syn::parse::{Parse, ParseStream};
use syn::{Ident, LitStr, Token};

/// The parsed macro arguments.
enum MacroInput {
    Path(LitStr, JacobianStorage),
    Source(LitStr, JacobianStorage),
}

impl Parse for MacroInput {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        if input.peek(LitStr) {
            let path: LitStr = input.parse()?;
            return Ok(MacroInput::Path(path, storage(input)?));
        }
        let key: Ident = input.parse().map_err(|e| {
            syn::Error::new(
                e.span(),
                "expected a path string (`mechanism!(\"models/x.loop\")`) or `source = r#\"...\"#`",
            )
        })?;
        if key != "source" {
            return Err(syn::Error::new(key.span(), "expected `source = r#\"...\"#` or a path string"));
        }
        let _: Token![=] = input.parse()?;
        let src: LitStr = input.parse()?;
        Ok(MacroInput::Source(src, storage(input)?))
    }
}

/// The optional `, jacobian = "dense" | "sparse"` after the source (default: by size,
/// [`crate::emit::is_large`]), and an optional trailing comma.
fn storage(input: ParseStream) -> syn::Result<JacobianStorage> {
    let _: Option<Token![,]> = input.parse()?;
    if input.is_empty() {
        return Ok(JacobianStorage::Auto);
    }
    let key: Ident = input.parse()?;
    if key != "jacobian" {
        return Err(syn::Error::new(
            key.span(),
            "expected `jacobian = \"dense\"` or `jacobian = \"sparse\"`",
        ));
    }
    let _: Token![=] = input.parse()?;
    let value: LitStr = input.parse()?;
    let _: Option<Token![,]> = input.parse()?;
    match value.value().as_str() {
        "dense" => Ok(JacobianStorage::Dense),
        "sparse" => Ok(JacobianStorage::Sparse),
        _ => Err(syn::Error::new(value.span(), "expected \"dense\" or \"sparse\"")),
    }
}

/// Expands `mechanism!(...)`: the generated code, or `compile_error!`s.
pub fn expand(input: TokenStream) -> TokenStream {
    match try_expand(input) {
        Ok(tokens) => tokens,
        Err(e) => e.into_compile_error(),
    }
}

fn try_expand(input: TokenStream) -> syn::Result<TokenStream> {
    let input: MacroInput = syn::parse2(input)?;
    let (file_label, text, span, include, jacobian) = match &input {
        MacroInput::Path(lit, jacobian) => {
            let rel = lit.value();
            let base = std::env::var("CARGO_MANIFEST_DIR_OVERRIDE")
                .or_else(|_| std::env::var("CARGO_MANIFEST_DIR"))
                .map(PathBuf::from)
                .unwrap_or_default();
            let path = base.join(&rel);
            let bytes = std::fs::read(&path)
                .map_err(|e| syn::Error::new(lit.span(), format!("cannot read `{}`: {e}", path.display())))?;
            let text = match dragline_lang::syntax::parser::decode(&bytes) {
                Ok(t) => t.to_string(),
                Err(d) => {
                    let shown = String::from_utf8_lossy(&bytes).into_owned();
                    return Err(errors(&rel, &shown, &[d], lit.span()));
                }
            };
            (rel, text, lit.span(), Some(path.to_string_lossy().into_owned()), *jacobian)
        }
        MacroInput::Source(lit, jacobian) => {
            ("<inline>".to_string(), lit.value(), lit.span(), None, *jacobian)
        }
    };
    let compiled = dragline_lang::compile(&text).map_err(|diags| errors(&file_label, &text, &diags, span))?;
    let opts = EmitOptions {
        source_path: include,
        source: Some((file_label, text)),
        jacobian,
        ..EmitOptions::default()
    };
    Ok(emit(&compiled.model, &compiled.derived, &opts))
}

/// One `syn::Error` carrying every error diagnostic, rendered as `FILE:LINE:COL: error: ...`.
fn errors(file: &str, src: &str, diags: &[Diagnostic], span: Span) -> syn::Error {
    let mut combined: Option<syn::Error> = None;
    for d in diags.iter().filter(|d| d.severity == dragline_lang::syntax::diag::Severity::Error) {
        let e = syn::Error::new(span, d.render(file, src));
        match &mut combined {
            Some(c) => c.combine(e),
            None => combined = Some(e),
        }
    }
    combined.unwrap_or_else(|| syn::Error::new(span, format!("{file}: the model could not be compiled")))
}
