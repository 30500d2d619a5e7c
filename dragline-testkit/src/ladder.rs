//! A ladder of S four-bars sharing links (n = m = 2 S): a hand-written large sparse mechanism
//! ([`Ladder`]) and, with parallelogram stages, the same ladder as `.loop` text ([`source`]).
//!
//! Stage i (0-based) has ground pivots P_i = (i d, 0) and P_i+1. Its crank is the rocker of
//! stage i - 1 (angle `r_{i-1}`; the driven input `theta(t)` for i = 0), its coupler (length
//! `b_i`) has angle `c_i`, its rocker (length a) angle `r_i` at P_i+1:
//!
//! ```text
//! G_2i   = a cos(phi_i) + b_i cos(c_i) - d - a cos(r_i)
//! G_2i+1 = a sin(phi_i) + b_i sin(c_i)     - a sin(r_i),      phi_i = r_{i-1} or theta
//! ```
//!
//! With `b_i = d` every stage is a parallelogram: the closed form is `c_i = 0`, `r_i = theta`.
//! J is block lower bidiagonal (six entries per stage, four for the first), reported through
//! `jacobian_pattern`, in an order that is *not* row-major (columns of a stage first), to
//! exercise the pattern's value order. A stage with `b_i = 0` has a zero column `c_i`.

use dragline_core::{BoundInfo, Describe, Dims, Mechanism};

/// Crank and rocker length.
pub const A: f64 = 0.4;
/// Ground length.
pub const D: f64 = 1.0;

/// The driven crank angle and its derivatives.
pub fn theta(t: f64) -> [f64; 3] {
    [0.7 + 0.2 * t.sin(), 0.2 * t.cos(), -0.2 * t.sin()]
}

/// The ladder.
pub struct Ladder {
    /// Coupler lengths, one per stage.
    pub b: Vec<f64>,
    pattern: Vec<(u32, u32)>,
    names: Vec<String>,
    rows: Vec<String>,
}

impl Ladder {
    /// `stages` parallelograms.
    pub fn new(stages: usize) -> Self {
        Ladder::with_couplers(vec![D; stages])
    }

    /// Stages with these coupler lengths.
    pub fn with_couplers(b: Vec<f64>) -> Self {
        let s = b.len() as u32;
        let mut pattern = Vec::new();
        for i in 0..s {
            let (c, r) = (2 * i, 2 * i + 1);
            // coupler column, rocker column, then the crank (previous rocker) column
            pattern.extend([(2 * i, c), (2 * i + 1, c), (2 * i, r), (2 * i + 1, r)]);
            if i > 0 {
                pattern.extend([(2 * i, r - 2), (2 * i + 1, r - 2)]);
            }
        }
        let names = (0..b.len()).flat_map(|i| [format!("c{i}"), format!("r{i}")]).collect();
        let rows = (0..b.len()).flat_map(|i| [format!("stage{i}.x"), format!("stage{i}.y")]).collect();
        Ladder { b, pattern, names, rows }
    }

    /// Stages.
    pub fn stages(&self) -> usize {
        self.b.len()
    }

    /// The closed-form solution of the all-parallelogram ladder at t.
    pub fn closed_form(&self, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let [th, thd, thdd] = theta(t);
        let n = 2 * self.stages();
        let pick = |v: f64| (0..n).map(|k| if k % 2 == 1 { v } else { 0.0 }).collect::<Vec<f64>>();
        (pick(th), pick(thd), pick(thdd))
    }

    /// Crank angle of stage i and its (first, second) time derivative along (q, qd, t).
    fn crank(&self, i: usize, q: &[f64], t: f64) -> f64 {
        if i == 0 {
            theta(t)[0]
        } else {
            q[2 * i - 1]
        }
    }

    /// The six (four) entries of stage i in pattern order.
    fn stage_entries(&self, i: usize, q: &[f64], t: f64, out: &mut [f64]) -> usize {
        let (c, r, phi) = (q[2 * i], q[2 * i + 1], self.crank(i, q, t));
        let b = self.b[i];
        out[0] = -b * c.sin();
        out[1] = b * c.cos();
        out[2] = A * r.sin();
        out[3] = -A * r.cos();
        if i == 0 {
            return 4;
        }
        out[4] = -A * phi.sin();
        out[5] = A * phi.cos();
        6
    }
}

impl Describe for Ladder {
    fn name(&self) -> &str {
        "ladder"
    }
    fn coord_name(&self, i: usize) -> &str {
        &self.names[i]
    }
    fn constraint_name(&self, i: usize) -> &str {
        &self.rows[i]
    }
    fn input_name(&self, _: usize) -> &str {
        "theta"
    }
    fn point_name(&self, _: usize) -> &str {
        ""
    }
    fn output_name(&self, _: usize) -> &str {
        ""
    }
    fn bound_info(&self, _: usize) -> BoundInfo<'_> {
        BoundInfo { name: "", expr: "", lower: None, upper: None }
    }
    fn initial_guess(&self, q: &mut [f64]) {
        for (k, v) in q.iter_mut().enumerate() {
            *v = if k % 2 == 1 { 0.75 } else { 0.05 };
        }
    }
    fn coord_range(&self, _: usize) -> Option<(f64, f64)> {
        None
    }
}

impl Mechanism for Ladder {
    fn dims(&self) -> Dims {
        let n = 2 * self.stages();
        Dims { n, m: n, inputs: 1, ..Dims::default() }
    }
    fn supplied_input(&self, _: usize) -> usize {
        0
    }
    fn inputs(&self, t: f64, _: &[[f64; 3]], out: &mut [[f64; 3]]) {
        out[0] = theta(t);
    }
    fn residual(&self, q: &[f64], t: f64, _: &[[f64; 3]], g: &mut [f64]) {
        for i in 0..self.stages() {
            let (c, r, phi) = (q[2 * i], q[2 * i + 1], self.crank(i, q, t));
            g[2 * i] = A * phi.cos() + self.b[i] * c.cos() - D - A * r.cos();
            g[2 * i + 1] = A * phi.sin() + self.b[i] * c.sin() - A * r.sin();
        }
    }
    fn jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]], j: &mut [f64]) {
        let n = 2 * self.stages();
        let mut values = vec![0.0; self.pattern.len()];
        self.jacobian_values(q, t, u, &mut values);
        j[..n * n].fill(0.0);
        for (&(r, c), v) in self.pattern.iter().zip(&values) {
            j[r as usize * n + c as usize] += v;
        }
    }
    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        Some(&self.pattern)
    }
    fn jacobian_values(&self, q: &[f64], t: f64, _: &[[f64; 3]], values: &mut [f64]) {
        let mut k = 0;
        for i in 0..self.stages() {
            k += self.stage_entries(i, q, t, &mut values[k..]);
        }
    }
    fn residual_jacobian_values(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64], values: &mut [f64]) {
        self.residual(q, t, u, g);
        self.jacobian_values(q, t, u, values);
    }
    fn g_t(&self, q: &[f64], t: f64, _: &[[f64; 3]], out: &mut [f64]) {
        out.fill(0.0);
        if !q.is_empty() {
            let [th, thd, _] = theta(t);
            out[0] = -A * th.sin() * thd;
            out[1] = A * th.cos() * thd;
        }
    }
    fn g_tt(&self, q: &[f64], t: f64, _: &[[f64; 3]], out: &mut [f64]) {
        out.fill(0.0);
        if !q.is_empty() {
            let [th, thd, thdd] = theta(t);
            out[0] = -A * (th.cos() * thd * thd + th.sin() * thdd);
            out[1] = A * (-th.sin() * thd * thd + th.cos() * thdd);
        }
    }
    fn j_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn gamma(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        // gamma = -(d(J qd)/dq) qd - G_tt (J_t = 0)
        self.g_tt(q, t, u, out);
        for i in 0..self.stages() {
            let (c, r, cd, rd) = (q[2 * i], q[2 * i + 1], qd[2 * i], qd[2 * i + 1]);
            let b = self.b[i];
            let mut x = -b * c.cos() * cd * cd + A * r.cos() * rd * rd;
            let mut y = -b * c.sin() * cd * cd + A * r.sin() * rd * rd;
            if i > 0 {
                let (p, pd) = (q[2 * i - 1], qd[2 * i - 1]);
                x -= A * p.cos() * pd * pd;
                y -= A * p.sin() * pd * pd;
            }
            out[2 * i] = -x - out[2 * i];
            out[2 * i + 1] = -y - out[2 * i + 1];
        }
    }
    fn points(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
    fn point_velocities(&self, _: &[f64], _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
    fn outputs(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
    fn bound_values(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
}

/// The `.loop` text of a ladder with `stages` parallelograms (n = m = 2 stages).
pub fn source(stages: usize) -> String {
    let mut s = format!(
        "mechanism ladder \"{stages} parallelogram four-bars in a row\"\n\
         param a = {A}\nparam d = {D}\n\
         input theta(t) = 0.7 + 0.2*sin(t)\n\
         point P1 = origin\n"
    );
    for i in 1..=stages {
        s += &format!("coord c{i} = 0.05\ncoord r{i} = 0.75\n");
    }
    for i in 1..=stages {
        let crank = if i == 1 { "theta".to_string() } else { format!("r{}", i - 1) };
        s += &format!(
            "point P{next} = P{i} + (d, 0)\n\
             point A{i} = P{i} + polar(a, {crank})\n\
             point B{i} = A{i} + polar(d, c{i})\n\
             loop stage{i}: B{i} == P{next} + polar(a, r{i})\n",
            next = i + 1
        );
    }
    s
}
