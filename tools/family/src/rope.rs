//! The finite-segment hoist rope: N rigid segments of equal length `l = L(t) / N`, pinned to
//! each other, from the sheave point `S` (the origin) to the bucket point `(span, -drop)`. The
//! segment angles `th1 .. thN` are the coordinates; the loop `PN == bucket` gives 2 rows; the
//! remaining N - 2 degrees of freedom are closed by quasi-static equilibrium: the potential of
//! the segments' weight (each segment's weight `mu l` at its midpoint) is least, written as
//! `equilibrium hang: minimize ...` (Lagrange form: multipliers `lambda.hoist.x`,
//! `lambda.hoist.y`, the rope tension's components at the bucket up to a sign). The rope is paid
//! out at a constant speed, `L(t) = L0 + v t`, so tracking follows a sagging rope.
//!
//! This is the paper's finite-segment rope (section 3.1, Fig. 3(b)) without the torsional
//! springs of Eqs. (4)-(7) (a wire rope's bending stiffness is negligible at these lengths);
//! as N grows its nodes converge to the catenary of the same length and span at O(1/N^2).

use crate::{blocked_sum, check_size, guess, num, FamilyError};
use std::fmt::Write as _;

/// Terms per `let` when the potential is split (the parser allows 500 operations deep).
const SUM_BLOCK: usize = 64;

/// The rope's geometry and pay-out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RopeGeometry {
    /// Horizontal distance from the sheave to the bucket \[m\].
    pub span: f64,
    /// Height of the sheave above the bucket \[m\].
    pub drop: f64,
    /// Rope length at t = 0 \[m\].
    pub length0: f64,
    /// Pay-out speed [m/s].
    pub speed: f64,
    /// Weight per metre [N/m] (scales the multipliers, not the shape).
    pub mu: f64,
}

/// The default rope: 30 m across and 20 m down (a chord of 36.06 m), 40 m paid out at t = 0,
/// 1 m/s, weight 1 N/m.
pub const ROPE: RopeGeometry = RopeGeometry { span: 30.0, drop: 20.0, length0: 40.0, speed: 1.0, mu: 1.0 };

impl RopeGeometry {
    /// The chord from the sheave to the bucket.
    pub fn chord(&self) -> f64 {
        self.span.hypot(self.drop)
    }

    fn validate(&self) -> Result<(), FamilyError> {
        let RopeGeometry { span, drop, length0, speed, mu } = *self;
        if ![span, drop, length0, speed, mu].iter().all(|x| x.is_finite()) || span <= 0.0 || mu <= 0.0 {
            return Err(FamilyError::Geometry(
                "rope span and weight must be positive; every value finite".into(),
            ));
        }
        if length0 <= self.chord() * (1.0 + 1e-6) {
            return Err(FamilyError::Geometry(format!(
                "a rope of length {length0} cannot sag between points {:.4} apart",
                self.chord()
            )));
        }
        Ok(())
    }
}

/// Segment angles of the discrete hanging rope of total length `length`: the equilibrium of
/// N equal pinned segments has `tan(th_k)` linear in k, so the shape is found by a damped
/// 2-D Newton on that line's two coefficients, closing the rope on the bucket.
pub fn rope_guess(n: usize, geom: &RopeGeometry, length: f64) -> Result<Vec<f64>, FamilyError> {
    check_size("rope", n, 2)?;
    let geom = RopeGeometry { length0: length, ..*geom };
    geom.validate()?;
    let l = length / n as f64;
    let s: Vec<f64> = (0..n).map(|k| (k as f64 + 0.5) / n as f64 - 0.5).collect();
    let angles = |c: [f64; 2]| -> Vec<f64> { s.iter().map(|sk| (c[0] + c[1] * sk).atan()).collect() };
    let miss = |c: [f64; 2]| -> [f64; 2] {
        let th = angles(c);
        let x: f64 = th.iter().map(|t| l * t.cos()).sum();
        let y: f64 = th.iter().map(|t| l * t.sin()).sum();
        [x - geom.span, y + geom.drop]
    };
    let norm = |f: [f64; 2]| f[0].hypot(f[1]);
    let mut c = [-geom.drop / geom.span, 1.0];
    let mut f = miss(c);
    for _ in 0..200 {
        if norm(f) < 1e-13 * length {
            return Ok(angles(c));
        }
        // d th_k / d c = cos^2(th_k) (1, s_k)
        let th = angles(c);
        let mut jac = [[0.0; 2]; 2];
        for (t, sk) in th.iter().zip(&s) {
            let c2 = t.cos().powi(2);
            let (dx, dy) = (-l * t.sin() * c2, l * t.cos() * c2);
            jac[0][0] += dx;
            jac[0][1] += dx * sk;
            jac[1][0] += dy;
            jac[1][1] += dy * sk;
        }
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        if det == 0.0 || !det.is_finite() {
            break;
        }
        let step = [(f[0] * jac[1][1] - f[1] * jac[0][1]) / det, (jac[0][0] * f[1] - jac[1][0] * f[0]) / det];
        let mut alpha = 1.0;
        loop {
            let trial = [c[0] - alpha * step[0], c[1] - alpha * step[1]];
            let ft = miss(trial);
            if norm(ft) < norm(f) || alpha < 1e-6 {
                c = trial;
                f = ft;
                break;
            }
            alpha *= 0.5;
        }
    }
    Err(FamilyError::Geometry(format!(
        "no hanging shape found for a rope of length {length} in {n} segments"
    )))
}

/// Starting values for the rope's multipliers: the file's guesses for them are 0, far from
/// the tension they stand for, and Newton from there may find another stationary shape (one
/// with a segment turned back). The stationarity rows are linear in the multipliers, so given
/// the angles in `q[..n]` the least-squares multipliers follow from three evaluations of the
/// residual: `q[n], q[n + 1]` are overwritten with them. `residual(q, g)` evaluates G (length
/// n + 2, the 2 loop rows first).
pub fn rope_multipliers(n: usize, q: &mut [f64], mut residual: impl FnMut(&[f64], &mut [f64])) {
    let mut g = [vec![0.0; n + 2], vec![0.0; n + 2], vec![0.0; n + 2]];
    for (k, gk) in g.iter_mut().enumerate() {
        q[n] = if k == 1 { 1.0 } else { 0.0 };
        q[n + 1] = if k == 2 { 1.0 } else { 0.0 };
        residual(q, gk);
    }
    // rows 2.. : r(lambda) = g0 + A lambda, A = [g1 - g0, g2 - g0]; normal equations
    let (mut ata, mut atb) = ([[0.0; 2]; 2], [0.0; 2]);
    let [g0, g1, g2] = &g;
    for ((r0, r1), r2) in g0.iter().zip(g1).zip(g2).skip(2) {
        let a = [r1 - r0, r2 - r0];
        for r in 0..2 {
            atb[r] -= a[r] * r0;
            for c in 0..2 {
                ata[r][c] += a[r] * a[c];
            }
        }
    }
    let det = ata[0][0] * ata[1][1] - ata[0][1] * ata[1][0];
    let (lx, ly) = if det.abs() > 0.0 && det.is_finite() {
        ((atb[0] * ata[1][1] - atb[1] * ata[0][1]) / det, (ata[0][0] * atb[1] - ata[1][0] * atb[0]) / det)
    } else {
        (0.0, 0.0)
    };
    q[n] = lx;
    q[n + 1] = ly;
}

/// The `.loop` text of a rope of `n` segments (n + 2 coordinates and rows, with the
/// multipliers). The initial guesses are the hanging shape at t = 0 rounded to 3 decimals.
pub fn rope(n: usize, geom: &RopeGeometry) -> Result<String, FamilyError> {
    let start = rope_guess(n, geom, geom.length0)?;
    let mut s = String::new();
    let w = &mut s;
    // writing to a String cannot fail
    let _ = writeln!(w, "# generated by `dragline-family rope {n}`: a hoist rope as {n} rigid segments");
    let _ = writeln!(w, "# (see docs/models.md, \"Scaling families\"); coordinates th{{k}}, segment angles");
    let _ = writeln!(w, "mechanism rope_{n} \"hoist rope in {n} segments, hanging in equilibrium\"\n");
    let _ = writeln!(w, "param span = {}   # sheave to bucket, horizontally [m]", num(geom.span));
    let _ = writeln!(w, "param drop = {}   # sheave above the bucket [m]", num(geom.drop));
    let _ = writeln!(w, "param L0 = {}     # rope paid out at t = 0 [m]", num(geom.length0));
    let _ = writeln!(w, "param v = {}      # pay-out speed [m/s]", num(geom.speed));
    let _ = writeln!(w, "param mu = {}     # weight per metre [N/m]\n", num(geom.mu));
    let _ = writeln!(w, "input L(t) = L0 + v*t");
    let _ = writeln!(w, "let l = L / {n}    # segment length\n");
    for (k, th) in start.iter().enumerate() {
        let _ = writeln!(w, "coord th{} = {}", k + 1, guess((th * 1e3).round() / 1e3));
    }
    let _ = writeln!(w, "\npoint P0 = origin    # the sheave");
    for k in 1..=n {
        let _ = writeln!(w, "point P{k} = P{} + polar(l, th{k})", k - 1);
    }
    let _ = writeln!(w, "point bucket = (span, -drop)");
    let _ = writeln!(w, "loop hoist: P{n} == bucket\n");
    // each segment's weight at its midpoint: y((P{k-1} + P{k}) / 2)
    let terms: Vec<String> = (1..=n).map(|k| format!("y(P{} + P{k})", k - 1)).collect();
    let (lets, top) = blocked_sum("heights", &terms, SUM_BLOCK);
    for l in &lets {
        let _ = writeln!(w, "{l}");
    }
    let _ = writeln!(w, "equilibrium hang: minimize mu*l/2*({top})");
    let _ = writeln!(w, "\noutput middle_height = y(P{})    # the middle node [m]", n / 2);
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_guess_closes_the_rope() {
        for n in [2, 3, 16, 200] {
            let th = rope_guess(n, &ROPE, 40.0).unwrap();
            let l = 40.0 / n as f64;
            let x: f64 = th.iter().map(|t| l * t.cos()).sum();
            let y: f64 = th.iter().map(|t| l * t.sin()).sum();
            assert!((x - 30.0).abs() < 1e-9 && (y + 20.0).abs() < 1e-9, "n {n}: ({x}, {y})");
            // it sags: steeper down at the sheave than at the bucket
            assert!(th[0] < th[n - 1], "{th:?}");
        }
    }

    #[test]
    fn a_taut_rope_is_an_error() {
        let e = rope(8, &RopeGeometry { length0: 36.0, ..ROPE }).unwrap_err();
        assert!(e.to_string().contains("cannot sag"), "{e}");
        assert!(rope(8, &RopeGeometry { span: -1.0, ..ROPE }).is_err());
    }

    #[test]
    fn the_potential_is_split_into_short_sums() {
        let src = rope(300, &ROPE).unwrap();
        assert_eq!(src.matches("\nlet heights0_").count(), 5);
        assert!(src.contains("equilibrium hang: minimize mu*l/2*(heights0_0 + heights0_1"));
        assert!(src.contains("point P300 = P299 + polar(l, th300)"));
        let small = rope(4, &ROPE).unwrap();
        assert!(small.contains("minimize mu*l/2*(y(P0 + P1) + y(P1 + P2) + y(P2 + P3) + y(P3 + P4))"));
    }
}
