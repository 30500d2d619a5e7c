//! The Marion 7800 front end of section 7 of the model document, by hand: the digging
//! dynamics (both rope lengths driven, the bucket on the face, the cutting force) and the
//! released bucket (both winches locked). Coordinates (q4, q5, q6, q7, q8).

use super::chain::{ChainModel, Force, Rope, Row};
use super::planar::{Body, Term};
use crate::hand::Drive;
use dragline_core::dynamics::{Reaction, ReactionBoundInfo};
use std::f64::consts::{FRAC_PI_2, PI};

pub const L0: f64 = 7.0;
pub const L56: f64 = 91.4;
pub const Q2: f64 = 32.0 * PI / 180.0;
pub const L7: f64 = 1.715;
pub const RS: f64 = 1.715;
pub const L9: f64 = 5.25;
pub const L10: f64 = 5.25;
pub const L12: f64 = 7.14;
pub const L13: f64 = 7.14;
pub const X0: f64 = 84.96724032685644;
pub const Y0: f64 = -27.224777931281682;
pub const GAMMA: f64 = 30.0 * PI / 180.0;
pub const MASS: f64 = 60_000.0;
pub const INERTIA: f64 = 4.0e5;
pub const G: f64 = 9.81;
pub const F_CUT: f64 = 250e3;
/// The centre of mass in the bucket frame (origin F1, x along the dump rope).
pub const COM: [f64; 2] = [9.25, -3.0];
/// The digging start, q4_0, q5_0, q6_0 (rad).
pub const START: [f64; 3] = [0.011524578720238118, 0.3083286238299465, -0.3282839930445667];
/// The hoist rope's length less its free length and wrap: |B2 C1| + Rs (q2 + pi/2).
pub const HOIST_CONST: f64 = L56 + RS * (Q2 + FRAC_PI_2);

const Q4: usize = 0;
const Q5: usize = 1;
const Q6: usize = 2;
const Q7: usize = 3;
const Q8: usize = 4;

/// F1 = polar(q7, q6).
pub fn f1() -> Vec<Term> {
    vec![Term::ext(Q7, Q6, 0.0)]
}

/// A bucket-fixed point (local coordinates in the frame of F1 and q5).
pub fn bucket_point(local: [f64; 2]) -> Vec<Term> {
    let mut c = f1();
    c.push(Term::rot(local[0], Q5, 0.0));
    c.push(Term::rot(-local[1], Q5, -FRAC_PI_2));
    c
}

/// H1, the bucket point on the face.
pub fn h1() -> Vec<Term> {
    bucket_point([L10 + L12, -L13])
}

/// E1 + polar(L9 + L10, q5 + pi) - F1, E1 the hoist rope's end below the sheave.
fn closure() -> Vec<Term> {
    vec![
        Term::fixed(L0, FRAC_PI_2),
        Term::fixed(L56, Q2),
        Term::fixed(L7, Q2 - FRAC_PI_2),
        Term::rot(RS, Q4, 0.0),
        Term::ext(Q8, Q4, -FRAC_PI_2),
        Term::rot(L9 + L10, Q5, PI),
        Term::ext(Q7, Q6, PI),
    ]
}

/// The face normal n = (-sin gamma, cos gamma).
pub fn normal() -> [f64; 2] {
    [-GAMMA.sin(), GAMMA.cos()]
}

fn bucket() -> Body {
    Body { mass: MASS, inertia: INERTIA, com: bucket_point(COM), angle: Some(Q5) }
}

fn hoist(row: usize, shortcut: bool) -> Rope {
    let coefs = if shortcut { vec![(Q8, 1.0)] } else { vec![(Q8, 1.0), (Q4, -RS)] };
    Rope { name: "hoist", row, coefs, offset: if shortcut { 0.0 } else { HOIST_CONST } }
}

fn taut(name: &'static str, k: usize) -> ReactionBoundInfo<'static> {
    ReactionBoundInfo { name, reaction: Reaction::Tension(k), lower: Some(0.0), upper: None }
}

const COORDS: [&str; 5] = ["q4", "q5", "q6", "q7", "q8"];

/// The digging dynamics: q7(t) = 75 - 1.32 t, q8(t) = 75 + 2.54 t driven, H1 on the face,
/// ropes `drag` (row 3) and `hoist` (row 4), the cutting force at H1, and the bounds
/// `hoist_taut`, `drag_taut`, `face_contact`. With `shortcut`, the hoist rope's gradient is
/// its free length's (the driven-coordinate shortcut: the force through the sheave centre).
pub fn digging(shortcut: bool) -> ChainModel {
    let n = normal();
    let face_offset = n[0] * X0 + n[1] * Y0;
    let rows = vec![
        ("closure.x", Row::X(closure())),
        ("closure.y", Row::Y(closure())),
        ("face", Row::Along { normal: n, chain: h1(), offset: face_offset }),
        (
            "drag_length",
            Row::Linear { coefs: vec![(Q7, 1.0)], offset: 0.0, drive: Some(Drive::linear(75.0, -1.32)) },
        ),
        (
            "hoist_length",
            Row::Linear { coefs: vec![(Q8, 1.0)], offset: 0.0, drive: Some(Drive::linear(75.0, 2.54)) },
        ),
    ];
    let mut m = ChainModel::new("dragline_dynamics", COORDS.to_vec(), rows, &["q7", "q8"]);
    m.bodies = vec![bucket()];
    m.gravity = [0.0, -G];
    m.ropes = vec![Rope { name: "drag", row: 3, coefs: vec![(Q7, 1.0)], offset: 0.0 }, hoist(4, shortcut)];
    m.forces = vec![Force { name: "cutting", at: h1(), force: [F_CUT * GAMMA.cos(), F_CUT * GAMMA.sin()] }];
    m.reaction_bounds = vec![
        taut("hoist_taut", 1),
        taut("drag_taut", 0),
        ReactionBoundInfo { name: "face_contact", reaction: Reaction::Row(2), lower: Some(0.0), upper: None },
    ];
    m.guess = vec![START[0], START[1], START[2], 75.0, 75.0];
    m
}

/// The released bucket: drag rope locked at q7 = 75, the hoist rope's whole length locked at
/// its digging-start value (q8 = 75 + Rs (q4 - q4_0)), no face, no cutting force; bounds
/// `hoist_taut`, `drag_taut`.
pub fn released() -> ChainModel {
    let rows = vec![
        ("closure.x", Row::X(closure())),
        ("closure.y", Row::Y(closure())),
        ("drag_lock", Row::Linear { coefs: vec![(Q7, 1.0)], offset: -75.0, drive: None }),
        (
            "hoist_lock",
            Row::Linear { coefs: vec![(Q8, 1.0), (Q4, -RS)], offset: -(75.0 - RS * START[0]), drive: None },
        ),
    ];
    let mut m = ChainModel::new("dragline_release", COORDS.to_vec(), rows, &[]);
    m.bodies = vec![bucket()];
    m.gravity = [0.0, -G];
    m.ropes = vec![hoist(3, false), Rope { name: "drag", row: 2, coefs: vec![(Q7, 1.0)], offset: 0.0 }];
    m.reaction_bounds = vec![taut("hoist_taut", 0), taut("drag_taut", 1)];
    m.guess = vec![START[0], START[1], START[2], 75.0, 75.0];
    m
}

/// The released bucket's start: the digging-start configuration at rest.
pub fn release_start() -> [f64; 5] {
    [START[0], START[1], START[2], 75.0, 75.0]
}
