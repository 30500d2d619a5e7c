//! `dragline expand FILE [--emit rust|math]`: the code the macro generates, or the equations.

use crate::{args, Failure};
use dragline_codegen::emit::{emit, EmitOptions};
use dragline_lang::quantity::{Layout, Quantity};
use dragline_lang::symbolic::print::{to_math, Names};
use std::fmt::Write as _;
use std::path::PathBuf;

/// What to print.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Emit {
    /// The Rust source `dragline::mechanism!` expands to.
    Rust,
    /// G and its derivatives in plain math syntax.
    Math,
}

/// Arguments of `expand`.
#[derive(clap::Args, Debug)]
pub struct ExpandArgs {
    /// The `.loop` file.
    pub file: PathBuf,
    /// Rust code or equations.
    #[arg(long, value_enum, default_value = "rust")]
    pub emit: Emit,
}

/// Names coordinates, inputs and parameters as the file does.
struct FileNames<'a>(&'a dragline_lang::semantics::model::Model);

impl Names for FileNames<'_> {
    fn coord(&self, i: usize) -> String {
        self.0.coords[i].name.clone()
    }
    fn vel(&self, i: usize) -> String {
        format!("{}'", self.0.coords[i].name)
    }
    fn param(&self, i: usize) -> String {
        self.0.params[i].name.clone()
    }
    fn input(&self, i: usize, order: u8) -> String {
        format!("{}{}", self.0.inputs[i].name, "'".repeat(order.into()))
    }
}

/// Runs `expand`.
pub fn run(a: &ExpandArgs) -> Result<(), Failure> {
    let mut out = String::new();
    let model = args::load(&a.file)?;
    let c = model.compiled();
    match a.emit {
        Emit::Rust => {
            let source = Some((model.file().to_string(), model.source().to_string()));
            let tokens = emit(&c.model, &c.derived, &EmitOptions { source, ..EmitOptions::default() });
            let file = syn::parse2::<syn::File>(tokens).map_err(|e| {
                Failure::stopped(format!("internal error: generated code does not parse: {e}"))
            })?;
            out.push_str(&prettyplease::unparse(&file));
        }
        Emit::Math => math(&mut out, c),
    }
    args::print(&out)
}

/// G and its derivatives as equations, inputs by name (`q7'` is dq7/dt), then the inputs.
fn math(out: &mut String, c: &dragline_lang::Compiled) {
    let names = FileNames(&c.model);
    let g = &c.model.graph;
    let w = &c.derived.with_inputs;
    let (n, m) = (c.model.n(), c.model.m());
    let coord = |k: usize| c.model.coords[k].name.as_str();
    let row = |i: usize| c.model.constraints[i].name.as_str();
    let _ = writeln!(out, "# {}: {m} equations in {n} unknowns", c.model.name);
    // the output's order: G, J, the other vectors, then J_t
    let printed =
        [Quantity::Residual, Quantity::Jacobian, Quantity::GT, Quantity::GTt, Quantity::Gamma, Quantity::JT];
    for q in printed {
        let roots = &w[q];
        match q.layout() {
            Layout::RowsByCoords => {
                for i in 0..m {
                    for k in 0..n {
                        let e = to_math(g, roots[i * n + k], &names);
                        let _ = writeln!(out, "{}[{}][{}] = {e}", q.symbol(), row(i), coord(k));
                    }
                }
            }
            _ => {
                for (i, &root) in roots.iter().enumerate() {
                    let _ = writeln!(out, "{}[{}] = {}", q.symbol(), row(i), to_math(g, root, &names));
                }
            }
        }
    }
    for (i, input) in c.model.inputs.iter().enumerate() {
        if let dragline_lang::semantics::model::InputKind::Symbolic(d) = input.kind {
            for (k, id) in d.iter().enumerate() {
                let _ = writeln!(out, "{}{} = {}", input.name, "'".repeat(k), to_math(g, *id, &names));
            }
        } else {
            let _ = writeln!(out, "{} = supplied at run time (input {i})", input.name);
        }
    }
}
