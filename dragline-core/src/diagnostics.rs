//! Configuration diagnostics: rank, conditioning, dependent constraints and undetermined
//! coordinates of J = dG/dq at one configuration (q, t, u).
//!
//! # What is reported
//!
//! With the singular values s_1 >= ... >= s_k of J (k = min(m, n)):
//! - **rank**: the number of s_i above `rank_tol * s_1`;
//! - **condition number** kappa_2 = s_1 / s_k (infinite when s_k = 0) and the smallest
//!   singular value s_k;
//! - **dependent constraints**. The rows of J are *equilibrated* first (each scaled to unit
//!   2-norm, e_i = r_i / |r_i|), so a constraint written in millimetres counts the same as one
//!   in metres. The constraints are then taken in file order, keeping a set S of independent
//!   ones: constraint i is dependent if stacking e_i under the e_k, k in S, adds no rank (same
//!   relative tolerance); otherwise it joins S. A dependent constraint is reported with the
//!   combination of earlier independent constraints it equals, r_i ~ sum_{k in S} c_k r_k, in
//!   the rows' *original* scaling, found by least squares, with the 2-norm of the misfit
//!   |r_i - sum c_k r_k|. A row that is (numerically) zero depends on nothing: it is reported
//!   dependent with an empty combination. So "which constraint is redundant" has a definite
//!   answer: the later one, in the order the file states them.
//! - **undetermined coordinates**: the right null space of J, spanned by the right singular
//!   vectors v_i of the singular values at or below the tolerance (all n - rank of them, also
//!   when m < n). Each basis vector is listed by coordinate name with its components above
//!   `null_threshold` (the vectors have unit 2-norm). A coordinate j is undetermined when the
//!   null space has a component along it, |P_null e_j| > `null_threshold`, a test that does not
//!   depend on the choice of basis.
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
use crate::Mechanism;

/// Settings of [`diagnose`] and [`diagnose_solved`], built from the defaults with the
/// `with_*` methods.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct DiagOptions {
    /// Relative rank tolerance: singular values at or below `rank_tol * sigma_max` count as
    /// zero (for J's rank and null space, and for each equilibrated rank test).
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
    /// The singular value it belongs to (0 for directions beyond the number of rows).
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
    /// Numerical rank of J.
    pub rank: usize,
    /// The relative tolerance used.
    pub rank_tol: f64,
    /// The min(m, n) singular values of J, descending.
    pub singular_values: Vec<f64>,
    /// 2-norm condition number s_max / s_min over those (infinite if s_min = 0 or there are
    /// none).
    pub condition: f64,
    /// The smallest of those singular values (0 if there are none).
    pub sigma_min: f64,
    /// Dependent constraints, in file order.
    pub dependent: Vec<Dependency>,
    /// A basis of the right null space (n - rank vectors), smallest singular value first.
    pub null_space: Vec<NullVector>,
    /// Indices of the undetermined coordinates, ascending.
    pub undetermined: Vec<usize>,
    /// The least-squares solve that reached `q` ([`diagnose_solved`] only).
    pub solve: Option<LsqReport>,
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
            "  rank {} of {} (tolerance {:e} * sigma_max); condition number {:.3e}; \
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
                    "\n    null vector {} (singular value {:.2e}): {}",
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
    /// nalgebra's SVD did not converge.
    #[error("the SVD did not converge")]
    Svd,
    /// [`diagnose_solved`] could not reach the constraint manifold.
    #[error("could not reach the constraint manifold: {0}")]
    Solve(#[from] LsqError),
}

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
    let mut jac = vec![0.0; m * n];
    mech.residual_jacobian(q, t, u, &mut g, &mut jac);
    if g.iter().chain(jac.iter()).any(|x| !x.is_finite()) {
        return Err(DiagError::NonFinite);
    }
    let coord_names: Vec<String> = (0..n).map(|j| mech.coord_name(j).to_string()).collect();
    let constraint_names: Vec<String> = (0..m).map(|i| mech.constraint_name(i).to_string()).collect();

    let svd = FullSvd::new(&jac, m, n).ok_or(DiagError::Svd)?;
    let rank = svd.rank(opts.rank_tol);
    let singular_values = svd.singular_values();
    let sigma_min = singular_values.last().copied().unwrap_or(0.0);
    let condition = match singular_values.first() {
        Some(&s_max) if sigma_min > 0.0 => s_max / sigma_min,
        _ => f64::INFINITY,
    };

    let dependent = dependencies(&jac, m, n, &constraint_names, opts)?;
    let (null_space, undetermined) = null_space(&svd, &coord_names, opts);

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
    })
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

/// The file-order dependency analysis on equilibrated rows.
fn dependencies(
    jac: &[f64],
    m: usize,
    n: usize,
    names: &[String],
    opts: &DiagOptions,
) -> Result<Vec<Dependency>, DiagError> {
    let row = |i: usize| &jac[i * n..(i + 1) * n];
    let norms: Vec<f64> = (0..m).map(|i| row(i).iter().map(|x| x * x).sum::<f64>().sqrt()).collect();
    let largest = norms.iter().copied().fold(0.0, f64::max);
    let mut independent: Vec<usize> = Vec::new();
    // equilibrated rows of the independent set, row-major, plus room for the candidate
    let mut stacked: Vec<f64> = Vec::with_capacity((m + 1) * n);
    let mut out = Vec::new();
    for i in 0..m {
        if norms[i] == 0.0 || norms[i] <= opts.zero_row * largest {
            out.push(Dependency {
                index: i,
                name: names[i].clone(),
                combination: Vec::new(),
                fit_residual: norms[i],
            });
            continue;
        }
        let k = independent.len();
        stacked.truncate(k * n);
        stacked.extend(row(i).iter().map(|x| x / norms[i]));
        let svd = FullSvd::new(&stacked, k + 1, n).ok_or(DiagError::Svd)?;
        if svd.rank(opts.rank_tol) > k {
            independent.push(i);
            continue;
        }
        // fit e_i = sum_k d_k e_k (E_S^T d = e_i, n x k), then c_k = |r_i| d_k / |r_k|
        let mut et = vec![0.0; n * k];
        for (col, _) in independent.iter().enumerate() {
            for j in 0..n {
                et[j * k + col] = stacked[col * n + j];
            }
        }
        let target = &stacked[k * n..(k + 1) * n];
        let (d, _) = crate::lsq::min_norm_solve(&et, n, k, target, 1e-14).ok_or(DiagError::Svd)?;
        let coefs: Vec<f64> = independent.iter().zip(&d).map(|(&r, &dk)| norms[i] * dk / norms[r]).collect();
        let fit_residual = (0..n)
            .map(|j| {
                let fit: f64 = independent.iter().zip(&coefs).map(|(&r, &c)| c * jac[r * n + j]).sum();
                (row(i)[j] - fit).powi(2)
            })
            .sum::<f64>()
            .sqrt();
        out.push(Dependency {
            index: i,
            name: names[i].clone(),
            combination: independent
                .iter()
                .zip(&coefs)
                .map(|(&r, &c)| Term { index: r, name: names[r].clone(), coefficient: c })
                .collect(),
            fit_residual,
        });
    }
    Ok(out)
}

/// Null-space basis by name, and the undetermined coordinates.
fn null_space(svd: &FullSvd, names: &[String], opts: &DiagOptions) -> (Vec<NullVector>, Vec<usize>) {
    let n = names.len();
    let thr = svd.threshold(opts.rank_tol);
    let mut sigmas: Vec<f64> = svd.sigma.iter().copied().filter(|&s| s <= thr).collect();
    sigmas.sort_by(|a, b| a.total_cmp(b));
    let basis = svd.null_space(opts.rank_tol);
    let mut proj = vec![0.0; n];
    let vectors = basis
        .into_iter()
        .zip(sigmas)
        .map(|(mut v, s)| {
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            // sign convention: the largest component is positive
            let big = v.iter().copied().fold(0.0, |a: f64, x| if x.abs() > a.abs() { x } else { a });
            let sign = if big < 0.0 { -1.0 } else { 1.0 };
            v.iter_mut().for_each(|x| *x *= sign / norm);
            for (p, x) in proj.iter_mut().zip(&v) {
                *p += x * x;
            }
            NullVector {
                singular_value: s,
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
