//! One evaluation of the constrained equations of motion: the augmented system
//!
//! ```text
//! [ M   -D^T ] [ qdd ]   [ Q - h                              ]
//! [ J    0   ] [ mu  ] = [ gamma - alpha (J qd + G_t) - beta G ]
//! ```
//!
//! factored once by LU. The multiplier columns and the constraint rows are scaled by
//! `c = max|M| / max|J|`, so that the two blocks are of one size for the pivoting and the
//! singular threshold (a bucket's M is of order 10^8, its J of order 1).

use super::error::DynamicsError;
use super::Dynamics;
use crate::linalg::Lu;
use crate::track::InputSource;

/// The buffers of one augmented evaluation, and its results (`qdd`, `mu`, the drifts).
pub(super) struct Augmented<'a, M: ?Sized, I: ?Sized> {
    pub(super) mech: &'a M,
    inputs: &'a mut I,
    pub(super) n: usize,
    m: usize,
    alpha: f64,
    beta: f64,
    singular_tol: f64,
    pub(super) u: Vec<[f64; 3]>,
    g: Vec<f64>,
    jac: Vec<f64>,
    gt: Vec<f64>,
    gamma: Vec<f64>,
    mass: Vec<f64>,
    h: Vec<f64>,
    f: Vec<f64>,
    rope_grad: Vec<f64>,
    rope_rows: Vec<usize>,
    a: Vec<f64>,
    b: Vec<f64>,
    scratch: Vec<f64>,
    lu: Lu,
    /// The accelerations of the last evaluation.
    pub(super) qdd: Vec<f64>,
    /// The multipliers of the last evaluation.
    pub(super) mu: Vec<f64>,
    /// max|G| and max|J qd + G_t| at the last evaluation.
    pub(super) drift: (f64, f64),
    pub(super) evaluations: usize,
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a: f64, x| a.max(x.abs()))
}

impl<'a, M: Dynamics + ?Sized, I: InputSource + ?Sized> Augmented<'a, M, I> {
    /// Buffers for `mech` with Baumgarte gains `alpha`, `beta`.
    pub(super) fn new(mech: &'a M, inputs: &'a mut I, alpha: f64, beta: f64, singular_tol: f64) -> Self {
        let d = mech.dims();
        let (n, m) = (d.n, d.m);
        let ropes = mech.dynamic_dims().ropes;
        let k = n + m;
        Augmented {
            mech,
            inputs,
            n,
            m,
            alpha,
            beta,
            singular_tol,
            u: vec![[0.0; 3]; d.supplied],
            g: vec![0.0; m],
            jac: vec![0.0; m * n],
            gt: vec![0.0; m],
            gamma: vec![0.0; m],
            mass: vec![0.0; n * n],
            h: vec![0.0; n],
            f: vec![0.0; n],
            rope_grad: vec![0.0; ropes * n],
            rope_rows: (0..ropes).map(|r| mech.rope(r).row).collect(),
            a: vec![0.0; k * k],
            b: vec![0.0; k],
            scratch: vec![0.0; k],
            lu: Lu::new(k),
            qdd: vec![0.0; n],
            mu: vec![0.0; m],
            drift: (0.0, 0.0),
            evaluations: 0,
        }
    }

    /// The supplied inputs at `t` into `self.u`.
    pub(super) fn inputs_at(&mut self, t: f64) {
        self.inputs.inputs_at(t, &mut self.u);
    }

    /// Evaluates the model at `(t, y)`, `y = (q, qd)`, and solves for `qdd` and `mu`.
    pub(super) fn eval(&mut self, t: f64, y: &[f64]) -> Result<(), DynamicsError> {
        let (n, m) = (self.n, self.m);
        let (q, qd) = y.split_at(n);
        self.inputs.inputs_at(t, &mut self.u);
        let mech = self.mech;
        let u = &self.u;
        mech.acceleration_terms(q, qd, t, u, &mut self.g, &mut self.jac, &mut self.gt, &mut self.gamma);
        mech.dynamic_terms(q, qd, t, u, &mut self.mass, &mut self.h, &mut self.f);
        mech.rope_gradients(q, t, u, &mut self.rope_grad);
        self.evaluations += 1;
        let c = {
            let (mm, jm) = (max_abs(&self.mass), max_abs(&self.jac));
            if mm > 0.0 && jm > 0.0 && (mm / jm).is_finite() {
                mm / jm
            } else {
                1.0
            }
        };
        let k = n + m;
        let mut max_gdot = 0.0f64;
        for i in 0..n {
            self.a[i * k..i * k + n].copy_from_slice(&self.mass[i * n..(i + 1) * n]);
            self.b[i] = self.f[i] - self.h[i];
        }
        for r in 0..m {
            let jr = &self.jac[r * n..(r + 1) * n];
            // D's row r: the rope's gradient where the row holds a rope's length
            let dr = match self.rope_rows.iter().position(|&row| row == r) {
                Some(p) => &self.rope_grad[p * n..(p + 1) * n],
                None => jr,
            };
            for (i, d) in dr.iter().enumerate() {
                self.a[i * k + n + r] = -c * d;
            }
            let row = &mut self.a[(n + r) * k..(n + r + 1) * k];
            for (a, j) in row[..n].iter_mut().zip(jr) {
                *a = c * j;
            }
            row[n..].fill(0.0);
            let jqd: f64 = jr.iter().zip(qd).map(|(j, v)| j * v).sum();
            max_gdot = max_gdot.max((jqd + self.gt[r]).abs());
            self.b[n + r] = c * (self.gamma[r] - self.alpha * (jqd + self.gt[r]) - self.beta * self.g[r]);
        }
        self.drift = (max_abs(&self.g), max_gdot);
        if !self.b.iter().chain(&self.a).all(|x| x.is_finite()) {
            return Err(self.non_finite(t, y));
        }
        if let Err(e) =
            self.lu.factor_solve_in_place(&self.a, self.singular_tol, &mut self.b, &mut self.scratch)
        {
            let unknown = if e.col < n {
                format!("{}''", mech.coord_name(e.col))
            } else {
                format!("mu({})", mech.constraint_name(e.col - n))
            };
            return Err(DynamicsError::Singular { t, unknown });
        }
        self.qdd.copy_from_slice(&self.b[..n]);
        for (mu, x) in self.mu.iter_mut().zip(&self.b[n..]) {
            *mu = c * x;
        }
        Ok(())
    }

    /// The first non-finite one of the state, the inputs and the model's values at `(t, y)`.
    #[cold]
    #[inline(never)]
    fn non_finite(&self, t: f64, y: &[f64]) -> DynamicsError {
        let mech = self.mech;
        let (n, m) = (self.n, self.m);
        let coord = |i: usize| mech.coord_name(i % n.max(1)).to_string();
        let row = |i: usize| mech.constraint_name(i).to_string();
        let cell = |i: usize, w: usize| format!("{}/{}", i / w.max(1), mech.coord_name(i % w.max(1)));
        let inputs: Vec<f64> = self.u.iter().flatten().copied().collect();
        type Named<'a> = &'a dyn Fn(usize) -> String;
        let checks: [(&'static str, &[f64], Named<'_>); 11] = [
            ("q", &y[..n], &coord),
            ("qd", &y[n..], &coord),
            ("input", &inputs, &|i| mech.input_name(mech.supplied_input(i / 3)).to_string()),
            ("residual", &self.g, &row),
            ("Jacobian", &self.jac, &|i| format!("{}/{}", row(i / n.max(1)), coord(i))),
            ("G_t", &self.gt, &row),
            ("gamma", &self.gamma, &row),
            ("mass matrix", &self.mass, &|i| cell(i, n)),
            ("velocity terms", &self.h, &coord),
            ("applied forces", &self.f, &coord),
            ("rope gradient", &self.rope_grad, &|i| format!("{}/{}", mech.rope(i / n.max(1)).name, coord(i))),
        ];
        let _ = m;
        for (what, v, name) in checks {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return DynamicsError::NonFinite { t, what, index, name: name(index) };
            }
        }
        DynamicsError::NonFinite { t, what: "augmented matrix", index: 0, name: coord(0) }
    }
}
