//! Checks a mechanism's analytic derivatives against finite differences of its own lower-order
//! quantities, at random configurations. Generated models call this from their `#[cfg(test)]`
//! module; it is public so hand-written or run-time models can be checked the same way.
//!
//! What is compared (central differences, step `h = step * max(1, |x|)`):
//! - `J` against `dG/dq_j`; `G_t` against `dG/dt`, `G_tt` against `dG_t/dt`, `J_t` against
//!   `dJ/dt` (supplied inputs advanced consistently with their derivatives);
//! - `gamma` against its definition `-(d(J qd)/dq) qd - 2 J_t qd - G_tt`, with the first term
//!   a directional difference of `J qd` along `qd`;
//! - point velocities against the total time difference of positions along `qd`.
//!
//! A value `a` (analytic) and `b` (numeric) agree when `|a - b| <= tol * max(1, |a|)`.

use crate::Mechanism;
use std::fmt;

/// How many points, how far from the initial guess, and how tight; built from the defaults
/// with the `with_*` methods.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct VerifyOptions {
    /// Number of random configurations.
    pub points: usize,
    /// Seed of the deterministic generator.
    pub seed: u64,
    /// Tolerance (relative above magnitude 1, absolute below).
    pub tol: f64,
    /// Relative finite-difference step.
    pub step: f64,
    /// Coordinates are drawn uniformly in `guess +- spread`.
    pub spread: f64,
    /// Times are drawn uniformly in this interval.
    pub time: (f64, f64),
}

impl Default for VerifyOptions {
    fn default() -> Self {
        VerifyOptions { points: 20, seed: 0x5eed, tol: 1e-6, step: 1e-5, spread: 0.3, time: (0.0, 1.0) }
    }
}

impl VerifyOptions {
    /// These options with `points` set (the number of random configurations).
    pub fn with_points(mut self, points: usize) -> Self {
        self.points = points;
        self
    }

    /// These options with `seed` set (the generator's seed).
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// These options with `tol` set (the agreement tolerance).
    pub fn with_tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self
    }

    /// These options with `step` set (the relative finite-difference step).
    pub fn with_step(mut self, step: f64) -> Self {
        self.step = step;
        self
    }

    /// These options with `spread` set (the spread about the initial guess).
    pub fn with_spread(mut self, spread: f64) -> Self {
        self.spread = spread;
        self
    }

    /// These options with `time` set (the interval times are drawn from).
    pub fn with_time(mut self, time: (f64, f64)) -> Self {
        self.time = time;
        self
    }
}

/// One disagreement.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Mismatch {
    /// `J`, `G_t`, `G_tt`, `J_t`, `gamma`, `point velocity`.
    pub quantity: &'static str,
    /// Row (constraint or point index).
    pub row: usize,
    /// Column (coordinate or component), 0 for vectors.
    pub col: usize,
    /// Analytic value.
    pub analytic: f64,
    /// Finite-difference value.
    pub numeric: f64,
    /// The configuration.
    pub q: Vec<f64>,
    /// The time.
    pub t: f64,
}

/// The outcome of a check that found disagreements (or could evaluate nowhere).
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct VerifyReport {
    /// The mechanism's name.
    pub name: String,
    /// Points evaluated (non-finite residuals are skipped).
    pub evaluated: usize,
    /// Comparisons made.
    pub compared: usize,
    /// Comparisons that disagreed.
    pub failed: usize,
    /// The first disagreements (at most 20 kept).
    pub mismatches: Vec<Mismatch>,
}

impl fmt::Display for VerifyReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.evaluated == 0 {
            return write!(f, "{}: no random configuration had a finite residual", self.name);
        }
        writeln!(
            f,
            "{}: {} of {} derivative comparisons at {} points disagree with finite differences:",
            self.name, self.failed, self.compared, self.evaluated
        )?;
        for m in &self.mismatches {
            writeln!(
                f,
                "  {}[{}][{}] = {:.12e}, finite differences give {:.12e} (q = {:?}, t = {} s)",
                m.quantity, m.row, m.col, m.analytic, m.numeric, m.q, m.t
            )?;
        }
        Ok(())
    }
}

impl std::error::Error for VerifyReport {}

/// A small deterministic generator (splitmix64): tests must not depend on a random crate.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [-1, 1).
    fn symmetric(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }
}

/// Supplied inputs advanced by `h`, consistent with their first two derivatives.
fn advance(u: &[[f64; 3]], h: f64) -> Vec<[f64; 3]> {
    u.iter().map(|&[v, d1, d2]| [v + d1 * h + 0.5 * d2 * h * h, d1 + d2 * h, d2]).collect()
}

struct Checker<'a, M: ?Sized> {
    m: &'a M,
    opts: &'a VerifyOptions,
    report: VerifyReport,
    /// The configuration being checked, for the report.
    at_q: Vec<f64>,
    at_t: f64,
}

impl<M: Mechanism + ?Sized> Checker<'_, M> {
    fn compare(&mut self, quantity: &'static str, row: usize, col: usize, a: f64, b: f64) {
        self.report.compared += 1;
        let ok = (a - b).abs() <= self.opts.tol * a.abs().max(1.0);
        if !ok {
            self.report.failed += 1;
            if self.report.mismatches.len() < 20 {
                self.report.mismatches.push(Mismatch {
                    quantity,
                    row,
                    col,
                    analytic: a,
                    numeric: b,
                    q: self.at_q.clone(),
                    t: self.at_t,
                });
            }
        }
    }

    fn residual(&self, q: &[f64], t: f64, u: &[[f64; 3]]) -> Vec<f64> {
        let mut g = vec![0.0; self.m.dims().m];
        self.m.residual(q, t, u, &mut g);
        g
    }

    fn jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]]) -> Vec<f64> {
        let d = self.m.dims();
        let mut j = vec![0.0; d.m * d.n];
        self.m.jacobian(q, t, u, &mut j);
        j
    }

    fn g_t(&self, q: &[f64], t: f64, u: &[[f64; 3]]) -> Vec<f64> {
        let mut g = vec![0.0; self.m.dims().m];
        self.m.g_t(q, t, u, &mut g);
        g
    }

    fn points(&self, q: &[f64], t: f64, u: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut p = vec![[0.0; 3]; self.m.dims().points];
        self.m.points(q, t, u, &mut p);
        p
    }

    /// Every comparison at one configuration.
    fn at(&mut self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]]) {
        self.at_q = q.to_vec();
        self.at_t = t;
        let d = self.m.dims();
        let (n, m) = (d.n, d.m);
        let ht = self.opts.step * t.abs().max(1.0);
        let (u_plus, u_minus) = (advance(u, ht), advance(u, -ht));

        let j = self.jacobian(q, t, u);
        for c in 0..n {
            let h = self.opts.step * q[c].abs().max(1.0);
            let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
            qp[c] += h;
            qm[c] -= h;
            let (gp, gm) = (self.residual(&qp, t, u), self.residual(&qm, t, u));
            for r in 0..m {
                self.compare("J", r, c, j[r * n + c], (gp[r] - gm[r]) / (2.0 * h));
            }
        }

        let gt = self.g_t(q, t, u);
        let (gp, gm) = (self.residual(q, t + ht, &u_plus), self.residual(q, t - ht, &u_minus));
        for r in 0..m {
            self.compare("G_t", r, 0, gt[r], (gp[r] - gm[r]) / (2.0 * ht));
        }

        let mut gtt = vec![0.0; m];
        self.m.g_tt(q, t, u, &mut gtt);
        let (gtp, gtm) = (self.g_t(q, t + ht, &u_plus), self.g_t(q, t - ht, &u_minus));
        for r in 0..m {
            self.compare("G_tt", r, 0, gtt[r], (gtp[r] - gtm[r]) / (2.0 * ht));
        }

        let mut jt = vec![0.0; m * n];
        self.m.j_t(q, t, u, &mut jt);
        let (jp, jm) = (self.jacobian(q, t + ht, &u_plus), self.jacobian(q, t - ht, &u_minus));
        for k in 0..m * n {
            self.compare("J_t", k / n.max(1), k % n.max(1), jt[k], (jp[k] - jm[k]) / (2.0 * ht));
        }

        // gamma = -(d(J qd)/dq) qd - 2 J_t qd - G_tt, the first term along qd
        let hq = self.opts.step * q.iter().chain(qd).fold(1.0f64, |a, x| a.max(x.abs()));
        let qp: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + hq * b).collect();
        let qm: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a - hq * b).collect();
        let (jqp, jqm) = (self.jacobian(&qp, t, u), self.jacobian(&qm, t, u));
        let mut gamma = vec![0.0; m];
        self.m.gamma(q, qd, t, u, &mut gamma);
        for r in 0..m {
            let mut expected = -gtt[r];
            for c in 0..n {
                expected -=
                    (jqp[r * n + c] - jqm[r * n + c]) / (2.0 * hq) * qd[c] + 2.0 * jt[r * n + c] * qd[c];
            }
            self.compare("gamma", r, 0, gamma[r], expected);
        }

        // point velocities: total difference along (qd, 1)
        let h = hq.min(ht);
        let qp: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + h * b).collect();
        let qm: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a - h * b).collect();
        let (pp, pm) = (self.points(&qp, t + h, &advance(u, h)), self.points(&qm, t - h, &advance(u, -h)));
        let mut vel = vec![[0.0; 3]; d.points];
        self.m.point_velocities(q, qd, t, u, &mut vel);
        for (i, v) in vel.iter().enumerate() {
            for k in 0..3 {
                self.compare("point velocity", i, k, v[k], (pp[i][k] - pm[i][k]) / (2.0 * h));
            }
        }
    }
}

/// Compares every analytic derivative of `m` with finite differences at
/// `opts.points` random configurations. `Ok` carries the number of comparisons made.
///
/// # Errors
/// The [`VerifyReport`] of the disagreements, or one with `evaluated == 0` when no random
/// configuration had a finite residual.
pub fn check_derivatives<M: Mechanism + ?Sized>(m: &M, opts: &VerifyOptions) -> Result<usize, VerifyReport> {
    let d = m.dims();
    let mut rng = Rng(opts.seed);
    let mut guess = vec![0.0; d.n];
    m.initial_guess(&mut guess);
    let mut checker = Checker {
        m,
        opts,
        report: VerifyReport { name: m.name().to_string(), ..Default::default() },
        at_q: Vec::new(),
        at_t: 0.0,
    };
    for _ in 0..opts.points * 4 {
        if checker.report.evaluated == opts.points {
            break;
        }
        let q: Vec<f64> = guess.iter().map(|g| g + opts.spread * rng.symmetric()).collect();
        let qd: Vec<f64> = (0..d.n).map(|_| rng.symmetric()).collect();
        let t = opts.time.0 + (opts.time.1 - opts.time.0) * rng.next_f64();
        let u: Vec<[f64; 3]> =
            (0..d.supplied).map(|_| [1.0 + rng.next_f64(), rng.symmetric(), rng.symmetric()]).collect();
        if checker.residual(&q, t, &u).iter().any(|g| !g.is_finite()) {
            continue;
        }
        checker.report.evaluated += 1;
        checker.at(&q, &qd, t, &u);
    }
    let report = checker.report;
    if report.evaluated == 0 || !report.mismatches.is_empty() {
        Err(report)
    } else {
        Ok(report.compared)
    }
}
