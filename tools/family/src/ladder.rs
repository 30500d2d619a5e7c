//! The ladder: N four-bar loops in a row, each loop's output lever the next loop's input.
//!
//! Ground pivots `O0 .. ON` lie on the x axis, `d` apart. Lever k turns about `Ok` at the
//! angle `phi{k}` (a coordinate; lever 0 is the driven crank, `theta(t) = omega t`). Loop k joins
//! lever k-1 to lever k through a coupler of length `b` at the angle `psi{k}`:
//!
//! - odd k ("forward"): an arm `a` on lever k-1 at `phi{k-1}`, an arm `c` on lever k at `phi{k}`;
//! - even k ("reflected", loop k-1 turned by 180 degrees about `O{k-1}`): an arm `c` on lever
//!   k-1 pointing the other way (`phi{k-1} + pi`), an arm `a` on lever k at `phi{k}`.
//!
//! So an odd lever is a straight lever with two arms `c` (one per loop) and an even lever is a
//! single arm `a` shared by two loops: the rocker of loop k is the crank of loop k+1. Every
//! loop is a Grashof drag link (the ground `d` is the shortest link), so every lever turns a
//! full revolution with the crank and no loop meets a dead point. The forward loop maps
//! `phi{k-1}` to `phi{k} = F(phi{k-1})`; the reflected one undoes it up to a half turn,
//! `phi{k+1} = phi{k-1} + pi`, so the angles stay bounded and the Jacobian well conditioned for
//! any N (a chain of identical loops would compose F N times, whose derivative grows like
//! `F'^N`).

use crate::{check_size, guess, num, FamilyError};
use std::f64::consts::PI;
use std::fmt::Write as _;

/// Link lengths and drive of the ladder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LadderGeometry {
    /// Arm on the crank side of a forward loop (the shared even levers) \[m\].
    pub a: f64,
    /// Coupler \[m\].
    pub b: f64,
    /// Arm on the rocker side of a forward loop (the odd levers' arms) \[m\].
    pub c: f64,
    /// Ground pivot spacing, the shortest link \[m\].
    pub d: f64,
    /// Crank speed [rad/s]: one revolution per `2 pi / omega` seconds.
    pub omega: f64,
    /// Assembly branch: +1 puts each odd loop's far coupler joint to the left of the line from
    /// its driven joint to the next pivot (even loops, turned by 180 degrees, then have it on
    /// the right), -1 the other way.
    pub branch: f64,
}

/// The default ladder: a = 0.30, b = 0.34, c = 0.32, d = 0.10 m (s + l = 0.44 < p + q = 0.62,
/// Grashof with the ground shortest: a drag link), one crank revolution per second.
/// Transmission angles stay between 35 and 75 degrees in forward loops.
pub const LADDER: LadderGeometry =
    LadderGeometry { a: 0.30, b: 0.34, c: 0.32, d: 0.10, omega: 2.0 * PI, branch: 1.0 };

impl LadderGeometry {
    /// Checks that every loop assembles at every crank angle, on both sides of the ladder: the
    /// coupler and the driven arm reach any point at a distance from the driven joint between
    /// `|arm - d|` and `arm + d`, and the two circles never touch (no dead point).
    pub fn validate(&self) -> Result<(), FamilyError> {
        let LadderGeometry { a, b, c, d, omega, branch } = *self;
        let finite = [a, b, c, d, omega].iter().all(|x| x.is_finite() && *x > 0.0);
        if !finite || branch.abs() != 1.0 {
            return Err(FamilyError::Geometry(
                "ladder lengths and omega must be positive and finite, branch +1 or -1".into(),
            ));
        }
        for (input, output) in [(a, c), (c, a)] {
            let (near, far) = ((input - d).abs(), input + d);
            if !(far < b + output && (b - output).abs() < near) {
                return Err(FamilyError::Geometry(format!(
                    "a loop with arms {input} and {output}, coupler {b} and ground {d} does not assemble over a whole revolution"
                )));
            }
        }
        Ok(())
    }
}

/// The closed-form configuration of the ladder at crank angle `theta`: `[phi_k, psi_k]` for
/// k = 1..N, loop by loop (the intersection of the coupler's circle with the next arm's
/// circle, on the geometry's branch). Angles are in (-pi, pi].
pub fn ladder_closed_form(n: usize, geom: &LadderGeometry, theta: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(n);
    let mut phi = theta;
    for k in 1..=n {
        let o_prev = ((k - 1) as f64 * geom.d, 0.0);
        let o = (k as f64 * geom.d, 0.0);
        // the reflected loop's driven joint is the image of the forward loop's far joint, so
        // the same assembly has the other orientation of (driven joint, next pivot, far joint)
        let (arm_in, arm_out, angle_in, branch) = if k % 2 == 1 {
            (geom.a, geom.c, phi, geom.branch)
        } else {
            (geom.c, geom.a, phi + PI, -geom.branch)
        };
        let joint = (o_prev.0 + arm_in * angle_in.cos(), o_prev.1 + arm_in * angle_in.sin());
        let (dx, dy) = (o.0 - joint.0, o.1 - joint.1);
        let r = dx.hypot(dy);
        // distance along joint -> o of the circles' common chord, and half its length
        let along = (geom.b * geom.b - arm_out * arm_out + r * r) / (2.0 * r);
        let half = (geom.b * geom.b - along * along).max(0.0).sqrt();
        let (ux, uy) = (dx / r, dy / r);
        let bx = joint.0 + along * ux - branch * half * uy;
        let by = joint.1 + along * uy + branch * half * ux;
        let psi = (by - joint.1).atan2(bx - joint.0);
        phi = (by - o.1).atan2(bx - o.0);
        out.push([phi, psi]);
    }
    out
}

/// The `.loop` text of a ladder of `n` loops (2 n coordinates, 2 n rows).
pub fn ladder(n: usize, geom: &LadderGeometry) -> Result<String, FamilyError> {
    check_size("ladder", n, 1)?;
    geom.validate()?;
    let start = ladder_closed_form(n, geom, 0.0);
    let mut s = String::new();
    let w = &mut s;
    // writing to a String cannot fail
    let _ = writeln!(w, "# generated by `dragline-family ladder {n}`: {n} four-bar loops sharing levers");
    let _ =
        writeln!(w, "# (see docs/models.md, \"Scaling families\"); coordinates phi{{k}}, psi{{k}} per loop");
    let _ = writeln!(w, "mechanism ladder_{n} \"ladder of {n} Grashof drag-link four-bars, one crank\"\n");
    let _ =
        writeln!(w, "param a = {}      # arm of the even levers (crank side of odd loops) [m]", num(geom.a));
    let _ = writeln!(w, "param b = {}      # couplers [m]", num(geom.b));
    let _ = writeln!(w, "param c = {}      # arms of the odd levers [m]", num(geom.c));
    let _ = writeln!(w, "param d = {}      # ground pivot spacing, the shortest link [m]", num(geom.d));
    let _ = writeln!(w, "param omega = {}  # crank speed [rad/s]\n", num(geom.omega));
    let _ = writeln!(w, "input theta(t) = omega*t    # lever 0, the crank\n");
    for (k, [phi, psi]) in start.iter().enumerate() {
        let k = k + 1;
        let _ = writeln!(w, "coord phi{k} = {}", guess(*phi));
        let _ = writeln!(w, "coord psi{k} = {}", guess(*psi));
    }
    let _ = writeln!(w, "\npoint O0 = origin");
    for k in 1..=n {
        let _ = writeln!(w, "point O{k} = O{} + (d, 0)", k - 1);
    }
    for k in 1..=n {
        let prev = if k == 1 { "theta".to_string() } else { format!("phi{}", k - 1) };
        let (joint, arm_out) = if k % 2 == 1 {
            (format!("O{} + polar(a, {prev})", k - 1), "c")
        } else {
            (format!("O{} - polar(c, {prev})", k - 1), "a")
        };
        let _ = writeln!(w, "\npoint A{k} = {joint}");
        let _ = writeln!(w, "point B{k} = A{k} + polar(b, psi{k})");
        let _ = writeln!(w, "loop l{k}: B{k} == O{k} + polar({arm_out}, phi{k})");
    }
    let _ = writeln!(w, "\noutput last_lever = phi{n}");
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_geometry_assembles_and_a_bad_one_does_not() {
        LADDER.validate().unwrap();
        let long_ground = LadderGeometry { d: 0.5, ..LADDER };
        assert!(matches!(long_ground.validate(), Err(FamilyError::Geometry(_))));
        let nan = LadderGeometry { b: f64::NAN, ..LADDER };
        assert!(nan.validate().is_err());
    }

    #[test]
    fn two_loops_make_a_half_turn() {
        for theta in [0.0, 0.7, 2.0, -2.5] {
            let q = ladder_closed_form(4, &LADDER, theta);
            let turn = |x: f64, y: f64| (x - y - PI).rem_euclid(2.0 * PI);
            for (later, earlier) in [(q[1][0], theta), (q[3][0], q[1][0])] {
                let r = turn(later, earlier);
                assert!(r < 1e-12 || 2.0 * PI - r < 1e-12, "theta {theta}: {r}");
            }
        }
    }

    #[test]
    fn the_text_has_two_coordinates_and_one_loop_per_loop() {
        let src = ladder(3, &LADDER).unwrap();
        assert_eq!(src.matches("\ncoord ").count(), 6);
        assert_eq!(src.matches("\nloop ").count(), 3);
        assert!(src.contains("point A2 = O1 - polar(c, phi1)"));
        assert!(src.contains("loop l3: B3 == O3 + polar(c, phi3)"));
    }
}
