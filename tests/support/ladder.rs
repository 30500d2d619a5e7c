//! A ladder of parallelogram four-bars as `.loop` text, for tests of large models.
//!
//! Stage i (1-based) has ground pivots P_i = ((i - 1) d, 0) and P_i+1; its crank is the rocker
//! of stage i - 1 (angle `r{i-1}`, the input `theta` for i = 1) pivoting at P_i, its coupler
//! angle is `c{i}`, its rocker angle `r{i}` at P_i+1. With coupler length = ground length the
//! stages are parallelograms: the closed form is `c_i = 0`, `r_i = theta` for every i. Each
//! loop's two equations involve three coordinates, so J is banded.

#![allow(dead_code)]

/// Crank and rocker length.
pub const A: f64 = 0.4;
/// Coupler and ground length.
pub const D: f64 = 1.0;

/// The input angle at t.
pub fn theta(t: f64) -> f64 {
    0.7 + 0.2 * t.sin()
}

/// Its first and second derivatives.
pub fn theta_dot(t: f64) -> (f64, f64) {
    (0.2 * t.cos(), -0.2 * t.sin())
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
