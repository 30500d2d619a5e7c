//! Independent geometry of the Marion 7800 front end (`docs/dragline-model.md`,
//! sections 2-4) in plain `f64` arithmetic: the truth the `dragline_*` tests compare the
//! shipped models against. Nothing here calls dragline; the configurations come from circle
//! intersections and scalar root finding, not from the models' equations.

use std::f64::consts::{FRAC_PI_2, PI};

pub const DEG: f64 = PI / 180.0;
/// Machine house height [m].
pub const L0: f64 = 7.0;
/// Boom length L5 + L6 [m].
pub const BOOM: f64 = 45.7 + 45.7;
/// Boom angle.
pub const Q2: f64 = 32.0 * DEG;
/// Sheave centre offset below the boom axis [m].
pub const L7: f64 = 1.715;
/// Sheave radius [m].
pub const RS: f64 = 1.715;
/// Dump rope E1F1 = L9 + L10 [m].
pub const DUMP: f64 = 10.5;
/// Dump rope centre from F1 [m].
pub const L10: f64 = 5.25;
/// Bucket point offsets from the dump-rope centre [m].
pub const L12: f64 = 7.14;
pub const L13: f64 = 7.14;
/// The digging face: through (X0, Y0) at GAMMA.
pub const X0: f64 = 84.96724032685644;
pub const Y0: f64 = -27.224777931281682;
pub const GAMMA: f64 = 30.0 * DEG;
/// Eq. (9).
pub const Q7_MIN: f64 = 61.67;
pub const Q8_MAX: f64 = 100.18;
/// The digging start as `docs/dragline-model.md`, section 4.1, states it: hoist angle and
/// bucket pitch [rad].
pub const Q4_START: f64 = 0.011524578720238118;
pub const Q5_START: f64 = 0.3083286238299465;

pub type V2 = [f64; 2];

pub fn polar(r: f64, a: f64) -> V2 {
    [r * a.cos(), r * a.sin()]
}

pub fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}

pub fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}

pub fn norm(a: V2) -> f64 {
    a[0].hypot(a[1])
}

pub fn angle(a: V2) -> f64 {
    a[1].atan2(a[0])
}

/// Digging drivers: drag rope q7(t), hoist rope q8(t) [m].
pub fn drag_rope(t: f64) -> f64 {
    75.0 - 1.32 * t
}

pub fn hoist_rope(t: f64) -> f64 {
    75.0 + 2.54 * t
}

/// The sheave centre D* from the boom data.
pub fn sheave_centre() -> V2 {
    let c1 = add([0.0, L0], polar(BOOM, Q2));
    add(c1, polar(L7, Q2 - FRAC_PI_2))
}

/// The points of the front end at (q4, q5, q6, q7, q8).
#[derive(Clone, Copy, Debug)]
pub struct Points {
    pub d1: V2,
    pub e1: V2,
    pub f1: V2,
    pub h1: V2,
}

pub fn points(q4: f64, q5: f64, q6: f64, q7: f64, q8: f64) -> Points {
    let d1 = add(sheave_centre(), polar(RS, q4));
    let e1 = add(d1, polar(q8, q4 - FRAC_PI_2));
    let f1 = polar(q7, q6);
    Points { d1, e1, f1, h1: bucket_point(f1, q5) }
}

/// H1 = F1 + (L10 + L12) f1 - L13 f2.
pub fn bucket_point(f1: V2, q5: f64) -> V2 {
    add(add(f1, polar(L10 + L12, q5)), polar(L13, q5 - FRAC_PI_2))
}

/// Signed distance of `p` from the digging face (positive above it).
pub fn face_distance(p: V2) -> f64 {
    -(p[0] - X0) * GAMMA.sin() + (p[1] - Y0) * GAMMA.cos()
}

/// The intersection of the circles (c0, r0) and (c1, r1) on the right of the line c0 -> c1.
pub fn circles_right(c0: V2, r0: f64, c1: V2, r1: f64) -> Option<V2> {
    let d = norm(sub(c1, c0));
    let a = (r0 * r0 - r1 * r1 + d * d) / (2.0 * d);
    let h2 = r0 * r0 - a * a;
    if h2 < 0.0 {
        return None;
    }
    let u = [(c1[0] - c0[0]) / d, (c1[1] - c0[1]) / d];
    let h = h2.sqrt();
    Some([c0[0] + a * u[0] + h * u[1], c0[1] + a * u[1] - h * u[0]])
}

/// Hoist angle q4 of the hoist rope end E1 for a free length q8: E1 - D* = Rs polar(q4) +
/// q8 polar(q4 - pi/2) = |E1 - D*| polar(q4 - atan2(q8, Rs)).
pub fn hoist_angle(e1: V2, q8: f64) -> f64 {
    angle(sub(e1, sheave_centre())) + q8.atan2(RS)
}

/// The four-bar B1-F1-E1-D* closed from the drag angle q6: E1 is where the dump rope from F1
/// meets the hoist rope's reach sqrt(q8^2 + Rs^2) from D*, outward of the line F1 -> D* (the
/// digging branch). Returns (q4, q5).
pub fn close_from_drag_angle(q6: f64, q7: f64, q8: f64) -> Option<(f64, f64)> {
    let f1 = polar(q7, q6);
    let e1 = circles_right(f1, DUMP, sheave_centre(), q8.hypot(RS))?;
    Some((hoist_angle(e1, q8), angle(sub(e1, f1))))
}

/// Solves the digging configuration (loop + face) at time t independently: the face distance
/// of H1 as a function of the drag angle alone, zeroed by the secant method from `q6_guess`.
/// Returns [q4, q5, q6].
pub fn digging_configuration(t: f64, q6_guess: f64) -> [f64; 3] {
    let (q7, q8) = (drag_rope(t), hoist_rope(t));
    let f = |q6: f64| {
        let (_, q5) = close_from_drag_angle(q6, q7, q8).expect("the loop closes");
        face_distance(bucket_point(polar(q7, q6), q5))
    };
    let q6 = secant(f, q6_guess, q6_guess + 1e-4);
    let (q4, q5) = close_from_drag_angle(q6, q7, q8).expect("the loop closes");
    [q4, q5, q6]
}

/// A root of `f` by the secant method from x0, x1 (to rounding level).
pub fn secant(f: impl Fn(f64) -> f64, mut x0: f64, mut x1: f64) -> f64 {
    let (mut f0, mut f1) = (f(x0), f(x1));
    for _ in 0..100 {
        if f1 == 0.0 || f1 == f0 {
            break;
        }
        let x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
        (x0, f0) = (x1, f1);
        x1 = x2;
        f1 = f(x1);
        if (x1 - x0).abs() <= 1e-15 * (1.0 + x1.abs()) {
            break;
        }
    }
    x1
}

/// A root of `f` in [lo, hi] by bisection (f(lo) and f(hi) of opposite signs).
pub fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let f_lo = f(lo);
    assert!(f_lo * f(hi) <= 0.0, "no sign change in [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if (f(mid) < 0.0) == (f_lo < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The prescribed bucket path of the inverse problem: down the face at 3 m/s.
pub fn ik_bucket_path(t: f64) -> V2 {
    [X0 - 3.0 * t * GAMMA.cos(), Y0 - 3.0 * t * GAMMA.sin()]
}

/// Inverse kinematics in closed form, for the bucket point `h1` with pitch q5:
/// F1 = H1 - (L10 + L12) f1 + L13 f2, E1 = F1 + 10.5 f1. Returns [q4, q6, q7, q8].
pub fn inverse_kinematics(h1: V2, q5: f64) -> [f64; 4] {
    let f1 = sub(sub(h1, polar(L10 + L12, q5)), polar(L13, q5 - FRAC_PI_2));
    let e1 = add(f1, polar(DUMP, q5));
    let reach = norm(sub(e1, sheave_centre()));
    let q8 = (reach * reach - RS * RS).sqrt();
    [hoist_angle(e1, q8), angle(f1), norm(f1), q8]
}
