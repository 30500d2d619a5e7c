//! A rope's geometry from its path: end points and the sheaves it runs over.
//!
//! Every element is a circle (an end point is a circle of radius 0) with a side: `+1` if the
//! rope goes round it counter-clockwise, `-1` clockwise. The free segment between two elements
//! is their common tangent; its direction `t` satisfies `perp(t) . d = k` with `d` the vector
//! between the centres and `k = s_b r_b - s_a r_a` (the signed radii), so
//!
//! ```text
//! L = sqrt(|d|^2 - k^2),   t = (L d - k perp(d)) / |d|^2,   perp(x, y) = (-y, x)
//! ```
//!
//! and it touches each circle at `c - s r perp(t)`. The rope is wrapped on a sheave through the
//! angle from its incoming to its outgoing direction, turned the sheave's way, in `[0, 2 pi)`.
//! The total length is the free segments plus `r` times the wraps. A segment whose
//! `|d|^2 - k^2` is not positive cannot be laid: the sheave is out of the rope's reach.

use crate::symbolic::graph::{Func, Graph, Id};

/// One element of a rope's path, in world coordinates of the plane.
#[derive(Clone, Copy, Debug)]
pub struct Element {
    /// The end point or the sheave's centre.
    pub centre: [Id; 3],
    /// The sheave's radius (the constant 0 for an end point).
    pub radius: Id,
    /// `+1` counter-clockwise, `-1` clockwise, `0` for an end point.
    pub side: f64,
}

/// What a path gives.
#[derive(Clone, Debug)]
pub struct Geometry {
    /// Total length: free segments plus wraps.
    pub length: Id,
    /// Length of each free segment, in path order.
    pub free: Vec<Id>,
    /// `|d|^2 - k^2` of each segment: it must be positive for the segment to exist.
    pub reach: Vec<Id>,
    /// Unit direction of the rope's pull on its first point (towards the path).
    pub start_pull: [Id; 3],
    /// Unit direction of the rope's pull on its last point (towards the path).
    pub end_pull: [Id; 3],
}

fn signed_radius(g: &mut Graph, e: &Element) -> Id {
    if e.side == 0.0 {
        g.constant(0.0)
    } else {
        let s = g.constant(e.side);
        g.mul(s, e.radius)
    }
}

/// The geometry of a planar path of at least two elements (first and last end points).
pub fn planar(g: &mut Graph, path: &[Element]) -> Geometry {
    let zero = g.constant(0.0);
    let mut free = Vec::new();
    let mut reach = Vec::new();
    let mut dirs: Vec<[Id; 2]> = Vec::new();
    for w in path.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let dx = g.sub(b.centre[0], a.centre[0]);
        let dy = g.sub(b.centre[1], a.centre[1]);
        let (ka, kb) = (signed_radius(g, a), signed_radius(g, b));
        let k = g.sub(kb, ka);
        let d2 = {
            let xx = g.mul(dx, dx);
            let yy = g.mul(dy, dy);
            g.add(xx, yy)
        };
        if g.is_const(k, 0.0) {
            // a straight segment between two points (or two equal signed radii)
            let len = g.hypot(dx, dy);
            let tx = g.div(dx, len);
            let ty = g.div(dy, len);
            free.push(len);
            reach.push(d2);
            dirs.push([tx, ty]);
            continue;
        }
        let kk = g.mul(k, k);
        let r = g.sub(d2, kk);
        let len = g.func(Func::Sqrt, r);
        // t = (L d - k perp(d)) / |d|^2, perp(d) = (-dy, dx)
        let ldx = g.mul(len, dx);
        let kdy = g.mul(k, dy);
        let nx = g.add(ldx, kdy);
        let ldy = g.mul(len, dy);
        let kdx = g.mul(k, dx);
        let ny = g.sub(ldy, kdx);
        let tx = g.div(nx, d2);
        let ty = g.div(ny, d2);
        free.push(len);
        reach.push(r);
        dirs.push([tx, ty]);
    }
    let mut terms = free.clone();
    for (i, e) in path.iter().enumerate().skip(1).take(path.len().saturating_sub(2)) {
        let (t_in, t_out) = (dirs[i - 1], dirs[i]);
        // the angle turned from t_in to t_out, the sheave's way round, in [0, 2 pi)
        let (a, b) = if e.side > 0.0 { (t_in, t_out) } else { (t_out, t_in) };
        let wrap = ccw_angle(g, a, b);
        terms.push(g.mul(e.radius, wrap));
    }
    let length = g.sum(terms);
    let first = dirs[0];
    let last = dirs[dirs.len() - 1];
    let end_pull = [g.neg(last[0]), g.neg(last[1]), zero];
    Geometry { length, free, reach, start_pull: [first[0], first[1], zero], end_pull }
}

/// The counter-clockwise angle from unit vector `a` to unit vector `b`, in `[0, 2 pi)`:
/// `pi + atan2(-(a x b), -(a . b))`.
fn ccw_angle(g: &mut Graph, a: [Id; 2], b: [Id; 2]) -> Id {
    let c1 = g.mul(a[0], b[1]);
    let c2 = g.mul(a[1], b[0]);
    let cross = g.sub(c1, c2);
    let d1 = g.mul(a[0], b[0]);
    let d2 = g.mul(a[1], b[1]);
    let dot = g.add(d1, d2);
    let ncross = g.neg(cross);
    let ndot = g.neg(dot);
    let at = g.atan2(ncross, ndot);
    let pi = g.constant(std::f64::consts::PI);
    g.add(pi, at)
}

/// The geometry of a straight spatial rope between two points (no sheaves).
pub fn straight(g: &mut Graph, a: [Id; 3], b: [Id; 3]) -> Geometry {
    let d: [Id; 3] = std::array::from_fn(|k| g.sub(b[k], a[k]));
    let sq: Vec<Id> = d.iter().map(|&x| g.mul(x, x)).collect();
    let d2 = g.sum(sq);
    let len = g.func(Func::Sqrt, d2);
    let t: [Id; 3] = std::array::from_fn(|k| g.div(d[k], len));
    let end_pull = std::array::from_fn(|k| g.neg(t[k]));
    Geometry { length: len, free: vec![len], reach: vec![d2], start_pull: t, end_pull }
}
