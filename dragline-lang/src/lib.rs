//! dragline-lang: the `.loop` language and the symbolic engine behind dragline.
//!
//! Pipeline: [`syntax`] (lexer, parser, syntax tree) -> [`semantics`] (names resolved,
//! expressions built in the hash-consed graph of [`symbolic`]) -> [`symbolic`] (G and every
//! derivative as graph roots) -> back ends: the Rust emitter of `dragline-codegen` (tokens for the
//! proc macro) and [`evaluator`] (a run-time evaluator for files loaded by the CLI).
#![warn(missing_docs)]

pub mod evaluator;
pub mod quantity;
pub mod semantics;
pub mod symbolic;
pub mod syntax;

/// A model compiled from source: checked, differentiated, ready for a back end.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// The checked model (its graph holds every derived root too).
    pub model: semantics::model::Model,
    /// G and every derivative, lowered.
    pub derived: symbolic::derive::Derived,
    /// M, h, Q, the energies and the ropes' terms, for a model with bodies.
    pub dynamics: Option<symbolic::dynamics::Derived>,
    /// Warnings (unused names, over-determined systems, ...).
    pub warnings: Vec<syntax::diag::Diagnostic>,
}

/// Parses, checks and differentiates a `.loop` source. All errors are returned, in source
/// order, with their spans.
pub fn compile(src: &str) -> Result<Compiled, Vec<syntax::diag::Diagnostic>> {
    let (file, mut diags) = syntax::parser::parse(src);
    if syntax::diag::has_errors(&diags) {
        return Err(diags);
    }
    let (model, check_diags) = semantics::check::check(&file, src);
    diags.extend(check_diags);
    match model {
        Some(mut model) if !syntax::diag::has_errors(&diags) => {
            // a model with a body is solved in its dynamic view: inputs become coordinates
            let mut spec = model.dynamics.take();
            if let Some(spec) = &mut spec {
                symbolic::dynamics::promote_inputs(&mut model, spec);
            }
            let derived = symbolic::derive::derive(&mut model);
            let dynamics = spec.as_ref().map(|spec| symbolic::dynamics::derive(&mut model, spec));
            model.dynamics = spec;
            Ok(Compiled { model, derived, dynamics, warnings: diags })
        }
        _ => Err(diags),
    }
}
