//! [`Model`]: any `.loop` file loaded at run time, evaluated by the tape interpreter of
//! `dragline-codegen`, behind the same [`Mechanism`] trait as generated code. This is what the
//! CLI runs; tests assert it agrees with the generated code to 1e-12.
//!
//! Large models (`n * m >` [`PATTERN_THRESHOLD`], the generated code's rule) also report J's
//! sparsity pattern ([`Mechanism::jacobian_pattern`]): the entries of J whose expression is not
//! the constant 0 after simplification, row by row. Their values come from tapes that compute
//! those entries only, so the solvers' sparse LU never sees (nor pays for) the dense J.

use dragline_core::{BoundInfo, Describe, Dims, Mechanism};
use dragline_lang::evaluator::tape::{Env, Tape};
use dragline_lang::quantity::{Quantity, Table};
use dragline_lang::semantics::model::InputKind;
use dragline_lang::symbolic::graph::Id;
use dragline_lang::syntax::diag::{render_all, Diagnostic, Severity};
use dragline_lang::Compiled;
use std::cell::RefCell;
use std::fmt;
use std::path::Path;

mod dynamics;

/// Why a model could not be loaded.
#[derive(Debug)]
pub enum LoadError {
    /// The file could not be read.
    Io {
        /// The path as given.
        path: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// A defect of dragline itself (please report it).
    Internal(String),
    /// The model has errors; `rendered` holds them as `FILE:LINE:COL: error: ...`.
    Model {
        /// Every error and warning.
        diagnostics: Vec<Diagnostic>,
        /// The rendered errors.
        rendered: String,
    },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Io { path, source } => write!(f, "cannot read `{path}`: {source}"),
            LoadError::Model { rendered, .. } => f.write_str(rendered),
            LoadError::Internal(why) => write!(f, "internal error: {why}"),
        }
    }
}

impl std::error::Error for LoadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LoadError::Io { source, .. } => Some(source),
            LoadError::Internal(_) | LoadError::Model { .. } => None,
        }
    }
}

/// The compiled programs of one model.
struct Tapes {
    /// One per quantity.
    each: Table<Tape>,
    residual_jacobian: Tape,
    inputs: Tape,
    guesses: Tape,
    limits: Tape,
    ranges: Tape,
}

/// Above this many entries of J (`n * m`), a model reports its sparsity pattern: the same
/// threshold as the code generator's for emitting J's nonzeros only.
pub const PATTERN_THRESHOLD: usize = 64 * 64;

/// J's structural nonzeros and the programs that compute their values.
struct SparseJacobian {
    pattern: Vec<(u32, u32)>,
    values: Tape,
    residual_values: Tape,
}

/// Scratch space of the interpreter, reused across calls. One per thread, shared by every
/// [`Model`] on it (each call sizes it for its tape), so a `Model` holds no interior
/// mutability and threads evaluate one model at the same time without a lock.
#[derive(Default)]
struct Scratch {
    regs: Vec<f64>,
    inputs: Vec<[f64; 3]>,
    out: Vec<f64>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// A `.loop` model loaded at run time. It is `Send + Sync`: threads may share one model
/// (`&Model`) and evaluate it at the same time.
pub struct Model {
    compiled: Compiled,
    file: String,
    source: String,
    params: Vec<f64>,
    tapes: Tapes,
    /// J's pattern and value tapes, for large models.
    sparse: Option<SparseJacobian>,
    /// Supplied slot -> input index.
    supplied: Vec<usize>,
    bound_names: Vec<String>,
    /// M, h, Q, the energies and the ropes' terms, for a model with a body.
    dyn_tapes: Option<dynamics::DynTapes>,
}

impl fmt::Debug for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Model").field("file", &self.file).field("name", &self.compiled.model.name).finish()
    }
}

/// A domain error found by [`Model::check_domain`]: which operation, with which argument, where
/// in the `.loop` file, and the state it was evaluated at.
#[derive(Clone, Debug, PartialEq)]
pub struct DomainFailure {
    /// The quantity being evaluated: `G`, `J`, `G_t`, `G_tt`, `gamma`, `points`, `outputs`.
    pub quantity: &'static str,
    /// The failing operation (`sqrt`, `ln`, `asin`, `acos`, `div`, `powf`, ...).
    pub op: &'static str,
    /// Its offending operand (for a division, the divisor).
    pub arg: f64,
    /// `FILE:LINE:COL` of the source expression the operation came from, and its text.
    pub location: Option<(String, String)>,
    /// Time.
    pub t: f64,
    /// Coordinates.
    pub q: Vec<f64>,
}

impl fmt::Display for DomainFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.op {
            "div" => format!("division by {}", self.arg),
            "powf" | "powi" => format!("power of {}", self.arg),
            op => format!("{op} of {}", self.arg),
        };
        match &self.location {
            Some((at, text)) => write!(f, "{at}: error: {what} in `{text}`")?,
            None => write!(f, "error: {what}")?,
        }
        write!(f, " (evaluating {} at t = {} s, q = {:?})", self.quantity, self.t, self.q)
    }
}

impl Model {
    /// Evaluates G, J, G_t, G_tt, gamma, points and outputs at one state with every operation
    /// checked, and reports the first that leaves its domain (square root of a negative,
    /// logarithm of a non-positive number, division by zero, overflow), located in the file.
    /// The fast path ([`Mechanism`] methods) does not check; callers run this when a result
    /// was not finite, to say why.
    pub fn check_domain(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]]) -> Option<DomainFailure> {
        let mut inputs = vec![[0.0; 3]; self.compiled.model.inputs.len()];
        for (slot, &i) in self.supplied.iter().enumerate() {
            if let Some(v) = u.get(slot) {
                inputs[i] = *v;
            }
        }
        let env = Env { q, qd, t, params: &self.params, inputs: &inputs };
        let mut regs = Vec::new();
        for (quantity, tape) in self.tapes.each.iter().filter(|(q, _)| q.domain_checked()) {
            let mut out = vec![0.0; tape.num_outputs()];
            if let Err(e) = tape.eval_checked(&env, &mut regs, &mut out) {
                let location = self.compiled.model.graph.origin(e.node).map(|span| {
                    let (line, col) = dragline_lang::syntax::span::line_col(&self.source, span.start);
                    let text = self.source.get(span.start..span.end).unwrap_or("").trim().to_string();
                    (format!("{}:{line}:{col}", self.file), text)
                });
                return Some(DomainFailure {
                    quantity: quantity.symbol(),
                    op: e.op,
                    arg: e.arg,
                    location,
                    t,
                    q: q.to_vec(),
                });
            }
        }
        None
    }

    /// Loads and compiles a `.loop` file.
    ///
    /// # Errors
    /// [`LoadError::Io`] when the file cannot be read, [`LoadError::Model`] with the located
    /// errors when it does not compile, [`LoadError::Internal`] for a defect of dragline.
    pub fn load(path: impl AsRef<Path>) -> Result<Model, LoadError> {
        let path = path.as_ref();
        let label = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| LoadError::Io { path: label.clone(), source })?;
        match dragline_lang::syntax::parser::decode(&bytes) {
            Ok(text) => Model::from_source(&label, text),
            Err(d) => {
                let shown = String::from_utf8_lossy(&bytes).into_owned();
                let rendered = d.render(&label, &shown);
                Err(LoadError::Model { diagnostics: vec![d], rendered })
            }
        }
    }

    /// Compiles a model from source text; `file` names it in messages.
    ///
    /// # Errors
    /// As [`Model::load`] (no I/O).
    pub fn from_source(file: &str, source: &str) -> Result<Model, LoadError> {
        let compiled = dragline_lang::compile(source).map_err(|diagnostics| {
            let errors: Vec<Diagnostic> =
                diagnostics.iter().filter(|d| d.severity == Severity::Error).cloned().collect();
            LoadError::Model { rendered: render_all(&errors, file, source), diagnostics }
        })?;
        let m = &compiled.model;
        let d = &compiled.derived;
        let g = &m.graph;
        let both: Vec<Id> = d[Quantity::Residual].iter().chain(&d[Quantity::Jacobian]).copied().collect();
        let inputs: Vec<Id> = d.inputs.iter().flatten().copied().collect();
        let guesses: Vec<Id> = m.coords.iter().map(|c| c.guess).collect();
        let limits: Vec<Id> = m.bounds.iter().flat_map(|b| b.lower.into_iter().chain(b.upper)).collect();
        let ranges: Vec<Id> = m.coords.iter().flat_map(|c| c.range.map(|(a, b)| [a, b])).flatten().collect();
        let tape = |g, roots: &[Id]| Tape::compile(g, roots).map_err(LoadError::Internal);
        let tapes = Tapes {
            each: d.roots.try_map(|_, roots| tape(g, roots))?,
            residual_jacobian: tape(g, &both)?,
            inputs: tape(g, &inputs)?,
            guesses: tape(g, &guesses)?,
            limits: tape(g, &limits)?,
            ranges: tape(g, &ranges)?,
        };
        let (n, rows) = (m.n(), m.m());
        let sparse = if n * rows > PATTERN_THRESHOLD {
            let mut pattern = Vec::new();
            let mut roots = Vec::new();
            for (k, &id) in d[Quantity::Jacobian].iter().enumerate() {
                if !g.is_const(id, 0.0) {
                    let (i, j) = (k / n, k % n);
                    let index =
                        |x: usize| u32::try_from(x).map_err(|_| LoadError::Internal("J too large".into()));
                    pattern.push((index(i)?, index(j)?));
                    roots.push(id);
                }
            }
            let with_g: Vec<Id> = d[Quantity::Residual].iter().chain(&roots).copied().collect();
            Some(SparseJacobian { pattern, values: tape(g, &roots)?, residual_values: tape(g, &with_g)? })
        } else {
            None
        };
        let supplied = m
            .inputs
            .iter()
            .enumerate()
            .filter(|(_, i)| matches!(i.kind, InputKind::Supplied { .. }))
            .map(|(k, _)| k)
            .collect();
        let params = m.params.iter().map(|p| p.default).collect();
        let bound_names = m.bounds.iter().map(|b| b.name.clone()).collect();
        let dyn_tapes = dynamics::DynTapes::compile(&compiled)?;
        Ok(Model {
            compiled,
            file: file.to_string(),
            source: source.to_string(),
            params,
            tapes,
            sparse,
            supplied,
            bound_names,
            dyn_tapes,
        })
    }

    /// The compiled model (its checked form, graph and derivative roots).
    pub fn compiled(&self) -> &Compiled {
        &self.compiled
    }

    /// The file name it was loaded from.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The source text.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Warnings found while checking, rendered.
    pub fn warnings(&self) -> Vec<String> {
        self.compiled.warnings.iter().map(|w| w.render(&self.file, &self.source)).collect()
    }

    /// Current parameter values, file order.
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// Changes a parameter by name.
    ///
    /// # Errors
    /// An unknown name; the message lists the known ones.
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), String> {
        match self.compiled.model.params.iter().position(|p| p.name == name) {
            Some(i) => {
                self.params[i] = value;
                Ok(())
            }
            None => {
                let known: Vec<&str> = self.compiled.model.params.iter().map(|p| p.name.as_str()).collect();
                Err(format!("unknown parameter `{name}` (parameters: {})", known.join(", ")))
            }
        }
    }

    /// Runs `tape` with the state given and writes its outputs to `out`.
    fn run(&self, tape: &Tape, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        SCRATCH.with_borrow_mut(|s| {
            let Scratch { regs, inputs, .. } = s;
            inputs.clear();
            inputs.resize(self.compiled.model.inputs.len(), [0.0; 3]);
            for (slot, &i) in self.supplied.iter().enumerate() {
                if let Some(v) = u.get(slot) {
                    inputs[i] = *v;
                }
            }
            let env = Env { q, qd, t, params: &self.params, inputs };
            tape.eval(&env, regs, out);
        })
    }

    /// Runs `tape` into the internal buffer and hands the values to `f`.
    fn run_with<R>(
        &self,
        tape: &Tape,
        q: &[f64],
        qd: &[f64],
        t: f64,
        u: &[[f64; 3]],
        f: impl FnOnce(&[f64]) -> R,
    ) -> R {
        // (taken out of the scratch, so `f` may evaluate the model again)
        let mut out = SCRATCH.with_borrow_mut(|s| std::mem::take(&mut s.out));
        out.clear();
        out.resize(tape.num_outputs(), 0.0);
        self.run(tape, q, qd, t, u, &mut out);
        let r = f(&out);
        SCRATCH.with_borrow_mut(|s| s.out = out);
        r
    }

    fn limits(&self) -> Vec<(Option<f64>, Option<f64>)> {
        self.run_with(&self.tapes.limits, &[], &[], 0.0, &[], |v| {
            let mut it = v.iter().copied();
            self.compiled
                .model
                .bounds
                .iter()
                .map(|b| (b.lower.and_then(|_| it.next()), b.upper.and_then(|_| it.next())))
                .collect()
        })
    }
}

fn write_triples(values: &[f64], out: &mut [[f64; 3]]) {
    for (o, v) in out.iter_mut().zip(values.chunks_exact(3)) {
        *o = [v[0], v[1], v[2]];
    }
}

impl Describe for Model {
    fn name(&self) -> &str {
        &self.compiled.model.name
    }
    fn coord_name(&self, i: usize) -> &str {
        &self.compiled.model.coords[i].name
    }
    fn constraint_name(&self, i: usize) -> &str {
        &self.compiled.model.constraints[i].name
    }
    fn input_name(&self, i: usize) -> &str {
        &self.compiled.model.inputs[i].name
    }
    fn point_name(&self, i: usize) -> &str {
        &self.compiled.model.points[i].name
    }
    fn output_name(&self, i: usize) -> &str {
        &self.compiled.model.outputs[i].name
    }
    fn bound_info(&self, i: usize) -> BoundInfo<'_> {
        let (lower, upper) = self.limits()[i];
        BoundInfo { name: &self.bound_names[i], expr: &self.compiled.model.bounds[i].expr_text, lower, upper }
    }
    fn initial_guess(&self, q: &mut [f64]) {
        self.run(&self.tapes.guesses, &[], &[], 0.0, &[], q);
    }
    fn coord_range(&self, i: usize) -> Option<(f64, f64)> {
        let coords = &self.compiled.model.coords;
        coords[i].range?;
        let slot = coords[..i].iter().filter(|c| c.range.is_some()).count();
        self.run_with(&self.tapes.ranges, &[], &[], 0.0, &[], |v| Some((v[2 * slot], v[2 * slot + 1])))
    }
}

impl Mechanism for Model {
    fn dims(&self) -> Dims {
        let m = &self.compiled.model;
        Dims {
            n: m.n(),
            m: m.m(),
            inputs: m.inputs.len(),
            supplied: m.supplied(),
            points: m.points.len(),
            outputs: m.outputs.len(),
            bounds: m.bounds.len(),
        }
    }
    fn supplied_input(&self, k: usize) -> usize {
        self.supplied[k]
    }
    fn inputs(&self, t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        self.run_with(&self.tapes.inputs, &[], &[], t, u, |v| write_triples(v, out));
    }
    fn residual(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64]) {
        self.run(&self.tapes.each[Quantity::Residual], q, &[], t, u, g);
    }
    fn jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]], j: &mut [f64]) {
        self.run(&self.tapes.each[Quantity::Jacobian], q, &[], t, u, j);
    }
    fn residual_jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64], j: &mut [f64]) {
        let m = g.len();
        self.run_with(&self.tapes.residual_jacobian, q, &[], t, u, |v| {
            g.copy_from_slice(&v[..m]);
            j.copy_from_slice(&v[m..]);
        });
    }
    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        self.sparse.as_ref().map(|s| &s.pattern[..])
    }
    fn jacobian_values(&self, q: &[f64], t: f64, u: &[[f64; 3]], values: &mut [f64]) {
        match &self.sparse {
            Some(s) => self.run(&s.values, q, &[], t, u, values),
            None => self.jacobian(q, t, u, values),
        }
    }
    fn residual_jacobian_values(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64], values: &mut [f64]) {
        match &self.sparse {
            Some(s) => {
                let m = g.len();
                self.run_with(&s.residual_values, q, &[], t, u, |v| {
                    g.copy_from_slice(&v[..m]);
                    values.copy_from_slice(&v[m..]);
                });
            }
            None => self.residual_jacobian(q, t, u, g, values),
        }
    }
    fn g_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.run(&self.tapes.each[Quantity::GT], q, &[], t, u, out);
    }
    fn g_tt(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.run(&self.tapes.each[Quantity::GTt], q, &[], t, u, out);
    }
    fn j_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.run(&self.tapes.each[Quantity::JT], q, &[], t, u, out);
    }
    fn gamma(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.run(&self.tapes.each[Quantity::Gamma], q, qd, t, u, out);
    }
    fn points(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        self.run_with(&self.tapes.each[Quantity::Points], q, &[], t, u, |v| write_triples(v, out));
    }
    fn point_velocities(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        self.run_with(&self.tapes.each[Quantity::PointVelocities], q, qd, t, u, |v| write_triples(v, out));
    }
    fn outputs(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.run(&self.tapes.each[Quantity::Outputs], q, &[], t, u, out);
    }
    fn bound_values(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.run(&self.tapes.each[Quantity::Bounds], q, &[], t, u, out);
    }
}
