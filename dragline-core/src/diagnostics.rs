//! Configuration diagnostics: rank, conditioning, dependent constraints and undetermined
//! coordinates of J = dG/dq at one configuration (q, t, u).
//!
//! # What is reported
//!
//! J's rows are *equilibrated* first (each scaled to unit 2-norm, e_i = r_i / |r_i|, the norm
//! computed without overflow), so a constraint written in millimetres counts the same as one in
//! metres and `1e160 * x = 1e160` is an ordinary row. One rank-revealing factorization of the
//! equilibrated rows, Gaussian elimination in file order with each row kept sparse (see
//! `row_echelon.rs`), gives everything but the singular values:
//! - **dependent constraints**: the constraints are taken in file order, keeping a set S of
//!   independent ones: constraint i is dependent when its row, reduced against the rows of S,
//!   leaves a remainder of 2-norm at or below `rank_tol`; otherwise it joins S. A dependent
//!   constraint is reported with the combination of the earlier independent constraints it
//!   equals, r_i ~ sum_{k in S} c_k r_k, in the rows' *original* scaling (every earlier member of
//!   S is listed, with coefficient 0 where it takes no part), with the 2-norm of the misfit
//!   |r_i - sum c_k r_k|. A row that is (numerically) zero depends on nothing: it is reported
//!   dependent with an empty combination. So "which constraint is redundant" has a definite
//!   answer: the later one, in the order the file states them.
//! - **rank**: the size of S;
//! - **undetermined coordinates**: the right null space of J (n - rank vectors: one per column
//!   that is not a pivot, by back substitution, then orthonormalized). Each basis vector is
//!   listed by coordinate name with its components above `null_threshold` (the vectors have
//!   unit 2-norm). A coordinate j is undetermined when the null space has a component along it,
//!   |P_null e_j| > `null_threshold`, a test that does not depend on the choice of basis.
//! - **singular values** s_1 >= ... >= s_k (k = min(m, n)) of J, by a dense SVD when m and n
//!   are at most [`SVD_LIMIT`]; the condition number kappa_2 = s_1 / s_k (infinite when
//!   s_k = 0) and the smallest singular value s_k. Above the limit (or where the SVD fails, as
//!   on rows of 1e160) no SVD is computed (it costs O(n^3) and dense memory):
//!   `singular_values` is empty, `sigma_min` 0 and `condition` the ratio of the largest to the
//!   smallest pivot of the equilibrated rows (infinite when rank-deficient), an estimate.
//!
//! The cost is the fill of the reduced rows: O(n band^2) for a banded J (a chain of loops),
//! O(m n min(m, n)) for a dense one; [`Diagnosis::operations`] counts it.
//!
//! # Where to diagnose
//!
//! A dependency can hold only on the constraint manifold: a loop closure plus the law of
//! cosines for a distance the loop implies (the paper's Eq. (3)) has a regular, if badly
//! conditioned, 3 x 3 Jacobian off the manifold and rank 2 on it. [`diagnose_solved`] first
//! converges onto the manifold with the rank-revealing least-squares Newton
//! ([`solve_lsq`]) and diagnoses there; [`diagnose`] takes the configuration as given.

use std::fmt;

use crate::error::Argument;
use crate::lsq::{solve_lsq, FullSvd, LsqError, LsqOptions, LsqReport};
use crate::row_echelon::{norm2, Echelon, SparseRow};
use crate::Mechanism;

/// Settings of [`diagnose`] and [`diagnose_solved`], built from the defaults with the
/// `with_*` methods.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct DiagOptions {
    /// Rank tolerance: an equilibrated (unit) row whose remainder, reduced against the
    /// independent rows before it, has 2-norm at or below `rank_tol` is dependent.
    pub rank_tol: f64,
    /// A row of J whose 2-norm is at or below `zero_row * (largest row norm)` is a zero row.
    pub zero_row: f64,
    /// Null-space components (of unit vectors) with magnitude above this are reported, and a
    /// coordinate is undetermined when its projection onto the null space exceeds it.
    pub null_threshold: f64,
    /// The least-squares Newton used by [`diagnose_solved`].
    pub lsq: LsqOptions,
}

impl Default for DiagOptions {
    fn default() -> Self {
        DiagOptions { rank_tol: 1e-8, zero_row: 1e-14, null_threshold: 1e-8, lsq: LsqOptions::default() }
    }
}

impl DiagOptions {
    /// These options with `rank_tol` set (the relative rank tolerance).
    pub fn with_rank_tol(mut self, rank_tol: f64) -> Self {
        self.rank_tol = rank_tol;
        self
    }

    /// These options with `zero_row` set (the zero-row threshold).
    pub fn with_zero_row(mut self, zero_row: f64) -> Self {
        self.zero_row = zero_row;
        self
    }

    /// These options with `null_threshold` set (the null-space component threshold).
    pub fn with_null_threshold(mut self, null_threshold: f64) -> Self {
        self.null_threshold = null_threshold;
        self
    }

    /// These options with `lsq` set (the least-squares Newton of [`diagnose_solved`]).
    pub fn with_lsq(mut self, lsq: LsqOptions) -> Self {
        self.lsq = lsq;
        self
    }
}

/// One term `coefficient * constraint` of a dependency.
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    /// Index of the (independent, earlier) constraint.
    pub index: usize,
    /// Its name.
    pub name: String,
    /// Coefficient in the original row scaling of J.
    pub coefficient: f64,
}

/// A constraint whose Jacobian row adds no rank to the independent ones before it.
#[derive(Clone, Debug, PartialEq)]
pub struct Dependency {
    /// Index of the dependent constraint.
    pub index: usize,
    /// Its name.
    pub name: String,
    /// The earlier independent constraints it equals, r_i ~ sum c_k r_k (empty for a zero row).
    pub combination: Vec<Term>,
    /// 2-norm of the least-squares misfit |r_i - sum c_k r_k| (the row's norm for a zero row).
    pub fit_residual: f64,
}

/// One component of a null-space vector.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    /// Coordinate index.
    pub index: usize,
    /// Coordinate name.
    pub name: String,
    /// The component (the vector has unit 2-norm; its largest component is positive).
    pub value: f64,
}

/// One basis vector of the right null space of J.
#[derive(Clone, Debug, PartialEq)]
pub struct NullVector {
    /// |J v| for this unit vector v: how far it is from an exact null direction (about the
    /// singular value it belongs to).
    pub singular_value: f64,
    /// Components above the reporting threshold, in coordinate order.
    pub components: Vec<Component>,
}

/// The diagnosis of J at one configuration. `Display` renders a readable report.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    /// The mechanism's name.
    pub mechanism: String,
    /// Time of the configuration.
    pub t: f64,
    /// The configuration diagnosed (the solved one for [`diagnose_solved`]).
    pub q: Vec<f64>,
    /// Coordinate names, in order.
    pub coord_names: Vec<String>,
    /// Constraint names, in order.
    pub constraint_names: Vec<String>,
    /// G(q, t) there.
    pub residual: Vec<f64>,
    /// max|G_i| there.
    pub max_residual: f64,
    /// Numerical rank of J (the number of independent rows).
    pub rank: usize,
    /// The tolerance used.
    pub rank_tol: f64,
    /// The min(m, n) singular values of J, descending (empty above [`SVD_LIMIT`] rows or
    /// columns, or where the SVD fails).
    pub singular_values: Vec<f64>,
    /// 2-norm condition number s_max / s_min of J (infinite if s_min = 0 or there are none);
    /// without singular values, the pivot ratio of the equilibrated factorization (an
    /// estimate; infinite when rank-deficient).
    pub condition: f64,
    /// The smallest of those singular values (0 if there are none).
    pub sigma_min: f64,
    /// Dependent constraints, in file order.
    pub dependent: Vec<Dependency>,
    /// An orthonormal basis of the right null space (n - rank vectors).
    pub null_space: Vec<NullVector>,
    /// Indices of the undetermined coordinates, ascending.
    pub undetermined: Vec<usize>,
    /// The least-squares solve that reached `q` ([`diagnose_solved`] only).
    pub solve: Option<LsqReport>,
    /// Multiply-adds of the rank-revealing factorization, the dependency combinations and the
    /// null space (not the optional SVD): a measure of the diagnosis's cost.
    pub operations: u64,
}

impl Diagnosis {
    /// Rows of J (m).
    pub fn m(&self) -> usize {
        self.constraint_names.len()
    }

    /// Columns of J (n).
    pub fn n(&self) -> usize {
        self.coord_names.len()
    }

    /// True if J has full rank min(m, n).
    pub fn full_rank(&self) -> bool {
        self.rank == self.m().min(self.n())
    }

    /// Names of the dependent constraints, in file order.
    pub fn dependent_names(&self) -> Vec<&str> {
        self.dependent.iter().map(|d| d.name.as_str()).collect()
    }

    /// Names of the undetermined coordinates, in order.
    pub fn undetermined_names(&self) -> Vec<&str> {
        self.undetermined.iter().map(|&j| self.coord_names[j].as_str()).collect()
    }
}

impl fmt::Display for Diagnosis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "mechanism {} at t = {} s: {} constraints, {} coordinates, max|G| = {:.3e}",
            self.mechanism,
            self.t,
            self.m(),
            self.n(),
            self.max_residual
        )?;
        if let Some(s) = &self.solve {
            writeln!(f, "  configuration reached by least-squares Newton in {} iterations", s.iterations)?;
        }
        let q: Vec<String> =
            self.coord_names.iter().zip(&self.q).map(|(n, v)| format!("{n} = {v:.10}")).collect();
        writeln!(f, "  q: {}", q.join(", "))?;
        let sv: Vec<String> = self.singular_values.iter().map(|s| format!("{s:.3e}")).collect();
        writeln!(
            f,
            "  rank {} of {} (row tolerance {:e}); condition number {:.3e}; \
             smallest singular value {:.3e}",
            self.rank,
            self.m().min(self.n()),
            self.rank_tol,
            self.condition,
            self.sigma_min
        )?;
        writeln!(f, "  singular values: {}", sv.join(", "))?;
        if self.dependent.is_empty() {
            writeln!(f, "  dependent constraints: none")?;
        } else {
            writeln!(f, "  dependent constraints:")?;
            for d in &self.dependent {
                if d.combination.is_empty() {
                    writeln!(f, "    {}: zero row (depends on nothing)", d.name)?;
                    continue;
                }
                let terms: Vec<String> =
                    d.combination.iter().map(|t| format!("{:+.6} * {}", t.coefficient, t.name)).collect();
                writeln!(f, "    {} = {}   (fit residual {:.2e})", d.name, terms.join(" "), d.fit_residual)?;
            }
        }
        if self.undetermined.is_empty() {
            write!(f, "  undetermined coordinates: none")?;
        } else {
            write!(f, "  undetermined coordinates: {}", self.undetermined_names().join(", "))?;
            for (k, v) in self.null_space.iter().enumerate() {
                let comps: Vec<String> =
                    v.components.iter().map(|c| format!("{} {:+.6}", c.name, c.value)).collect();
                write!(
                    f,
                    "\n    null vector {} (|J v| = {:.2e}): {}",
                    k + 1,
                    v.singular_value,
                    comps.join(", ")
                )?;
            }
        }
        Ok(())
    }
}

/// Why a diagnosis failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DiagError {
    /// A slice had the wrong length for the mechanism.
    #[error("`{what}` has length {got}, the mechanism needs {expected}")]
    Length {
        /// Which argument ([`Argument::Q`] or [`Argument::Inputs`]).
        what: Argument,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// G or J contained NaN or infinity at the configuration.
    #[error("non-finite residual or Jacobian at the configuration")]
    NonFinite,
    /// nalgebra's SVD did not converge (no longer returned by [`diagnose`], which then
    /// estimates the condition from its factorization).
    #[error("the SVD did not converge")]
    Svd,
    /// [`diagnose_solved`] could not reach the constraint manifold.
    #[error("could not reach the constraint manifold: {0}")]
    Solve(#[from] LsqError),
}

/// Above this many rows or columns, [`diagnose`] computes no SVD: `singular_values` is empty
/// and `condition` is estimated from the factorization's pivots.
pub const SVD_LIMIT: usize = 300;

/// Diagnoses J at the configuration (q, t, u) as given (see the [module docs](self)).
///
/// # Errors
/// [`DiagError::Length`] when `q` or `u` does not fit the mechanism; [`DiagError::NonFinite`]
/// for NaN or infinity in G or J; [`DiagError::Svd`] when the SVD does not converge.
pub fn diagnose<M: Mechanism + ?Sized>(
    mech: &M,
    q: &[f64],
    t: f64,
    u: &[[f64; 3]],
    opts: &DiagOptions,
) -> Result<Diagnosis, DiagError> {
    let dims = mech.dims();
    let (m, n) = (dims.m, dims.n);
    if q.len() != n {
        return Err(DiagError::Length { what: Argument::Q, expected: n, got: q.len() });
    }
    if u.len() != dims.supplied {
        return Err(DiagError::Length { what: Argument::Inputs, expected: dims.supplied, got: u.len() });
    }
    let mut g = vec![0.0; m];
    let rows = sparse_rows(mech, q, t, u, &mut g);
    if g.iter().any(|x| !x.is_finite()) || rows.iter().flatten().any(|e| !e.1.is_finite()) {
        return Err(DiagError::NonFinite);
    }
    let coord_names: Vec<String> = (0..n).map(|j| mech.coord_name(j).to_string()).collect();
    let constraint_names: Vec<String> = (0..m).map(|i| mech.constraint_name(i).to_string()).collect();

    // equilibrate: each row to unit 2-norm (norms without overflow: 1e160 * x is a unit row)
    let norms: Vec<f64> = rows.iter().map(|r| norm2(r.iter().map(|e| e.1))).collect();
    let largest = norms.iter().copied().fold(0.0, f64::max);
    let is_zero: Vec<bool> = norms.iter().map(|&nr| nr == 0.0 || nr <= opts.zero_row * largest).collect();
    let unit: Vec<SparseRow> = rows
        .iter()
        .zip(&norms)
        .zip(&is_zero)
        .map(|((r, &nr), &z)| if z { Vec::new() } else { r.iter().map(|&(c, x)| (c, x / nr)).collect() })
        .collect();
    let mut echelon = Echelon::new(&unit, &is_zero, n, opts.rank_tol);
    let rank = echelon.basis.len();

    let dependent = dependencies(&mut echelon, &rows, &norms, &constraint_names);
    let (null_space, undetermined) = null_space(&mut echelon, &rows, &coord_names, opts);

    // singular values of J by a dense SVD where that is cheap (and converges: a row of 1e160
    // may overflow it), else the factorization's pivot ratio
    let svd = (m.max(n) <= SVD_LIMIT)
        .then(|| {
            let mut dense = vec![0.0; m * n];
            for (i, r) in rows.iter().enumerate() {
                for &(c, x) in r {
                    dense[i * n + c] = x;
                }
            }
            FullSvd::new(&dense, m, n).map(|svd| svd.singular_values())
        })
        .flatten()
        .filter(|sv| sv.iter().all(|s| s.is_finite()));
    let (singular_values, condition) = match svd {
        Some(sv) => {
            let smin = sv.last().copied().unwrap_or(0.0);
            let cond = match sv.first() {
                Some(&smax) if smin > 0.0 => smax / smin,
                _ => f64::INFINITY,
            };
            (sv, cond)
        }
        None => {
            let (lo, hi) = echelon.pivot_range();
            let full = rank == m.min(n) && lo > 0.0;
            (Vec::new(), if full { hi / lo } else { f64::INFINITY })
        }
    };
    let sigma_min = singular_values.last().copied().unwrap_or(0.0);

    Ok(Diagnosis {
        mechanism: mech.name().to_string(),
        t,
        q: q.to_vec(),
        coord_names,
        constraint_names,
        max_residual: g.iter().fold(0.0, |a, x| a.max(x.abs())),
        residual: g,
        rank,
        rank_tol: opts.rank_tol,
        singular_values,
        condition,
        sigma_min,
        dependent,
        null_space,
        undetermined,
        solve: None,
        operations: echelon.operations,
    })
}

/// G into `g` and J's rows, sparse (from the pattern where the mechanism has one).
fn sparse_rows<M: Mechanism + ?Sized>(
    mech: &M,
    q: &[f64],
    t: f64,
    u: &[[f64; 3]],
    g: &mut [f64],
) -> Vec<SparseRow> {
    let (m, n) = (g.len(), q.len());
    let mut rows: Vec<SparseRow> = vec![Vec::new(); m];
    match mech.jacobian_pattern() {
        Some(pattern) => {
            let mut values = vec![0.0; pattern.len()];
            mech.residual_jacobian_values(q, t, u, g, &mut values);
            for (&(r, c), &v) in pattern.iter().zip(&values) {
                if v != 0.0 {
                    rows[r as usize].push((c as usize, v));
                }
            }
            for r in &mut rows {
                r.sort_unstable_by_key(|e| e.0);
                // a pattern may list an entry twice: its values add
                r.dedup_by(|b, a| {
                    if a.0 == b.0 {
                        a.1 += b.1;
                        true
                    } else {
                        false
                    }
                });
            }
        }
        None => {
            let mut jac = vec![0.0; m * n];
            mech.residual_jacobian(q, t, u, g, &mut jac);
            for (i, r) in rows.iter_mut().enumerate() {
                *r = jac[i * n..(i + 1) * n]
                    .iter()
                    .enumerate()
                    .filter(|e| *e.1 != 0.0)
                    .map(|(c, &x)| (c, x))
                    .collect();
            }
        }
    }
    rows
}
/// Converges onto the constraint manifold from `q_guess` with [`solve_lsq`] (options
/// `opts.lsq`), then diagnoses there. The returned [`Diagnosis`] holds the configuration used
/// (`q`) and the solve's report (`solve`).
///
/// # Errors
/// [`DiagError::Solve`] when the least-squares Newton fails, and those of [`diagnose`].
pub fn diagnose_solved<M: Mechanism + ?Sized>(
    mech: &M,
    q_guess: &[f64],
    t: f64,
    u: &[[f64; 3]],
    opts: &DiagOptions,
) -> Result<Diagnosis, DiagError> {
    let mut q = q_guess.to_vec();
    let report = solve_lsq(mech, &mut q, t, u, &opts.lsq)?;
    let mut d = diagnose(mech, &q, t, u, opts)?;
    d.solve = Some(report);
    Ok(d)
}

/// The dependent rows with their combinations of the earlier independent rows, in the rows'
/// original scaling, and the misfit of each.
fn dependencies(
    echelon: &mut Echelon,
    rows: &[SparseRow],
    norms: &[f64],
    names: &[String],
) -> Vec<Dependency> {
    let deps = std::mem::take(&mut echelon.dependent);
    let mut out = Vec::with_capacity(deps.len());
    for (i, alphas) in &deps {
        let i = *i;
        if alphas.is_empty() {
            // a zero row (a unit row is never within the tolerance of 0): depends on nothing
            out.push(Dependency {
                index: i,
                name: names[i].clone(),
                combination: Vec::new(),
                fit_residual: norms[i],
            });
            continue;
        }
        // e_i = sum_k d_k e_k over the earlier independent rows; c_k = |r_i| d_k / |r_k|
        let d = echelon.expand(alphas);
        let earlier: Vec<(usize, f64)> = echelon
            .basis
            .iter()
            .zip(&d)
            .filter(|(b, _)| b.source < i)
            .map(|(b, &dk)| (b.source, norms[i] * dk / norms[b.source]))
            .collect();
        // misfit |r_i - sum c_k r_k|, over the columns the rows touch
        let mut diff: std::collections::BTreeMap<usize, f64> = rows[i].iter().copied().collect();
        for &(r, c) in &earlier {
            if c != 0.0 {
                for &(col, x) in &rows[r] {
                    *diff.entry(col).or_insert(0.0) -= c * x;
                }
            }
        }
        let fit_residual = norm2(diff.values().copied());
        out.push(Dependency {
            index: i,
            name: names[i].clone(),
            combination: earlier
                .iter()
                .map(|&(r, c)| Term { index: r, name: names[r].clone(), coefficient: c })
                .collect(),
            fit_residual,
        });
    }
    echelon.dependent = deps;
    out
}

/// Null-space basis by name (orthonormalized), and the undetermined coordinates.
fn null_space(
    echelon: &mut Echelon,
    rows: &[SparseRow],
    names: &[String],
    opts: &DiagOptions,
) -> (Vec<NullVector>, Vec<usize>) {
    let n = names.len();
    let mut basis = echelon.null_basis();
    // modified Gram-Schmidt, twice (the back-substituted vectors are not orthogonal)
    let mut kept: Vec<Vec<f64>> = Vec::with_capacity(basis.len());
    for v in basis.iter_mut() {
        for _ in 0..2 {
            for w in &kept {
                let dot: f64 = v.iter().zip(w).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(w).for_each(|(a, b)| *a -= dot * b);
            }
        }
        let norm = norm2(v.iter().copied());
        if norm > 0.0 && norm.is_finite() {
            v.iter_mut().for_each(|x| *x /= norm);
            kept.push(std::mem::take(v));
        }
    }
    echelon.operations += (kept.len() * kept.len() * n) as u64 * 2;
    let mut proj = vec![0.0; n];
    let vectors = kept
        .into_iter()
        .map(|mut v| {
            // sign convention: the largest component is positive
            let big = v.iter().copied().fold(0.0, |a: f64, x| if x.abs() > a.abs() { x } else { a });
            if big < 0.0 {
                v.iter_mut().for_each(|x| *x = -*x);
            }
            for (p, x) in proj.iter_mut().zip(&v) {
                *p += x * x;
            }
            // |J v| (v a unit vector): how far from an exact null direction
            let jv = norm2(rows.iter().map(|r| r.iter().map(|&(c, x)| x * v[c]).sum::<f64>()));
            NullVector {
                singular_value: jv,
                components: v
                    .iter()
                    .enumerate()
                    .filter(|(_, x)| x.abs() > opts.null_threshold)
                    .map(|(j, &x)| Component { index: j, name: names[j].clone(), value: x })
                    .collect(),
            }
        })
        .collect();
    let undetermined = (0..n).filter(|&j| proj[j].sqrt() > opts.null_threshold).collect();
    (vectors, undetermined)
}
