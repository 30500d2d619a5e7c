//! The quasi-static closure of an under-actuated mechanism: `equilibrium minimize V` makes the
//! potential V stationary on the manifold G(q, t) = 0 and supplies the missing equations.
//!
//! - One free degree of freedom (n = m + 1): the gradient of V has no component along the one
//!   direction the constraints leave free, i.e. `det [ J ; grad V ] = 0`: one more row, no new
//!   unknowns. (Along the null vector v of J, `grad V . v` is proportional to that determinant.)
//! - Several (or a large system): Lagrange multipliers, `grad V + J^T lambda = 0`: n more rows
//!   and m new unknowns `lambda.<constraint>`, all still straight-line expressions.
//!
//! Everything is built in the graph, so the new rows are differentiated like any other.

use crate::symbolic::diff::{jacobian_rows, reverse_gradient, Differ, Wrt, REVERSE_MIN_WIDTH};
use crate::symbolic::graph::{Graph, Id};
use std::collections::HashMap;

/// Above this size the determinant form is not used (its expansion grows like n 2^n).
pub const MAX_DETERMINANT: usize = 6;

/// The equations an equilibrium adds.
#[derive(Clone, Debug)]
pub enum Closure {
    /// `det [J ; grad V] = 0`.
    Determinant(Id),
    /// `dV/dq_j + sum_i lambda_i dG_i/dq_j = 0` for every original coordinate j; the multiplier
    /// of constraint i is coordinate `n + i`.
    Lagrange(Vec<Id>),
}

/// Builds the closure for constraints `g` in `n` coordinates (`g.len() < n`).
///
/// Large models (more than [`REVERSE_MIN_WIDTH`] coordinates) take their Jacobian and the
/// potential's gradient by [`jacobian_rows`] and reverse accumulation: a potential summed over N
/// segments of a chain is one pass, not one walk down the chain per coordinate.
pub fn closure(graph: &mut Graph, g: &[Id], n: usize, potential: Id) -> Closure {
    let (jacobian, gradient) = if n > REVERSE_MIN_WIDTH {
        (jacobian_rows(graph, g, n), reverse_gradient(graph, potential, n))
    } else {
        let mut differs: Vec<Differ> = (0..n).map(|k| Differ::new(Wrt::Coord(k))).collect();
        let jacobian: Vec<Vec<Id>> =
            g.iter().map(|&r| differs.iter_mut().map(|d| d.diff(graph, r)).collect()).collect();
        let gradient: Vec<Id> = differs.iter_mut().map(|d| d.diff(graph, potential)).collect();
        (jacobian, gradient)
    };
    if g.len() + 1 == n && n <= MAX_DETERMINANT {
        let mut rows = jacobian;
        rows.push(gradient);
        let mut memo = HashMap::new();
        let all = (1u32 << n) - 1;
        return Closure::Determinant(minor(graph, &rows, 0, all, &mut memo));
    }
    let rows = (0..n)
        .map(|j| {
            let mut terms = vec![gradient[j]];
            for (i, row) in jacobian.iter().enumerate() {
                let lambda = graph.coord(n + i);
                terms.push(graph.mul(lambda, row[j]));
            }
            graph.sum(terms)
        })
        .collect();
    Closure::Lagrange(rows)
}

/// Determinant of rows `r..` restricted to the columns in `cols` (a bit set), by Laplace
/// expansion along row `r`, memoized on (r, cols).
fn minor(g: &mut Graph, rows: &[Vec<Id>], r: usize, cols: u32, memo: &mut HashMap<(usize, u32), Id>) -> Id {
    if r == rows.len() {
        return g.constant(1.0);
    }
    if let Some(&id) = memo.get(&(r, cols)) {
        return id;
    }
    let mut terms = Vec::new();
    let mut sign = 1.0;
    for c in 0..rows[r].len() {
        if cols & (1 << c) == 0 {
            continue;
        }
        let rest = minor(g, rows, r + 1, cols & !(1 << c), memo);
        let entry = g.mul(rows[r][c], rest);
        terms.push(if sign > 0.0 { entry } else { g.neg(entry) });
        sign = -sign;
    }
    let det = g.sum(terms);
    memo.insert((r, cols), det);
    det
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluator::tape::{Env, Tape};

    #[test]
    fn determinant_of_a_numeric_matrix() {
        let mut g = Graph::new();
        let values = [[2.0, -1.0, 0.5], [1.0, 3.0, -2.0], [0.0, 4.0, 1.0]];
        let rows: Vec<Vec<Id>> = values.iter().map(|r| r.iter().map(|&v| g.constant(v)).collect()).collect();
        let det = minor(&mut g, &rows, 0, 0b111, &mut HashMap::new());
        // 2 (3 + 8) + 1 (1 - 0) + 0.5 (4 - 0) = 25
        assert_eq!(g.as_const(det), Some(25.0));
    }

    #[test]
    fn pendulum_hangs_straight_down() {
        // a point (x, y) on the unit circle, V = y: the determinant form vanishes at the
        // bottom and top (x = 0) and nowhere else on the circle
        let mut g = Graph::new();
        let (x, y) = (g.coord(0), g.coord(1));
        let two = g.constant(2.0);
        let (x2, y2) = (g.pow(x, two), g.pow(y, two));
        let r2 = g.add(x2, y2);
        let one = g.constant(1.0);
        let circle = g.sub(r2, one);
        let Closure::Determinant(det) = closure(&mut g, &[circle], 2, y) else { panic!("determinant form") };
        let tape = Tape::compile(&g, &[det]).unwrap();
        let mut regs = Vec::new();
        let mut out = [0.0];
        for (q, expect_zero) in [([0.0, -1.0], true), ([0.6, -0.8], false), ([0.0, 1.0], true)] {
            let env = Env { q: &q, qd: &[], t: 0.0, params: &[], inputs: &[] };
            tape.eval(&env, &mut regs, &mut out);
            // det [2x 2y; 0 1] = 2x
            assert_eq!(out[0], 2.0 * q[0]);
            assert_eq!(out[0] == 0.0, expect_zero);
        }
    }

    #[test]
    fn lagrange_rows_for_several_free_directions() {
        // V = x + 2y + 3z on the plane x + y + z = 1: grad V + lambda (1, 1, 1) = 0 has no
        // solution (V is not stationary): rows are (1 + l, 2 + l, 3 + l)
        let mut g = Graph::new();
        let (x, y, z) = (g.coord(0), g.coord(1), g.coord(2));
        let s = g.sum([x, y, z]);
        let one = g.constant(1.0);
        let plane = g.sub(s, one);
        let (two, three) = (g.constant(2.0), g.constant(3.0));
        let (y2, z3) = (g.mul(two, y), g.mul(three, z));
        let v = g.sum([x, y2, z3]);
        let Closure::Lagrange(rows) = closure(&mut g, &[plane], 3, v) else { panic!("Lagrange form") };
        let tape = Tape::compile(&g, &rows).unwrap();
        let mut out = [0.0; 3];
        let q = [0.2, 0.3, 0.5, -2.0];
        tape.eval(&Env { q: &q, qd: &[], t: 0.0, params: &[], inputs: &[] }, &mut Vec::new(), &mut out);
        assert_eq!(out, [-1.0, 0.0, 1.0]);
    }
}
