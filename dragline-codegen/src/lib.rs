//! dragline-codegen: the `.loop` language and the symbolic engine behind dragline.
//!
//! Pipeline: [`lexer`] -> [`parser`] (syntax tree, [`ast`]) -> [`check`] (names resolved,
//! expressions built in the hash-consed [`graph`]) -> [`model`] (G and every derivative as graph
//! roots, via [`diff`]) -> back ends: [`emit`] (Rust tokens for the proc macro) and [`tape`]
//! (a run-time evaluator for files loaded by the CLI).
#![warn(missing_docs)]

pub mod ast;
pub mod check;
pub mod derive;
pub mod diag;
pub mod diff;
pub mod dynamics;
pub mod emit;
pub mod equilibrium;
pub mod expand;
pub mod graph;
pub mod lexer;
pub mod model;
pub mod order;
pub mod parser;
pub mod print;
pub mod span;
pub mod subst;
pub mod tape;
pub mod trig;
pub mod values;

/// A model compiled from source: checked, differentiated, ready for a back end.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// The checked model (its graph holds every derived root too).
    pub model: model::Model,
    /// G and every derivative, lowered.
    pub derived: derive::Derived,
    /// M, h, Q, the energies and the ropes' terms, for a model with bodies.
    pub dynamics: Option<dynamics::Derived>,
    /// Warnings (unused names, over-determined systems, ...).
    pub warnings: Vec<diag::Diagnostic>,
}

/// Parses, checks and differentiates a `.loop` source. All errors are returned, in source
/// order, with their spans.
pub fn compile(src: &str) -> Result<Compiled, Vec<diag::Diagnostic>> {
    let (file, mut diags) = parser::parse(src);
    if diag::has_errors(&diags) {
        return Err(diags);
    }
    let (model, check_diags) = check::check(&file, src);
    diags.extend(check_diags);
    match model {
        Some(mut model) if !diag::has_errors(&diags) => {
            let mut spec = model.dynamics.take();
            if let Some(spec) = &mut spec {
                dynamics::promote_inputs(&mut model, spec);
            }
            let derived = derive::derive(&mut model);
            let dynamics = spec.as_ref().map(|spec| dynamics::derive(&mut model, spec));
            model.dynamics = spec;
            Ok(Compiled { model, derived, dynamics, warnings: diags })
        }
        _ => Err(diags),
    }
}
