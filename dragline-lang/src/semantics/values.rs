//! Values of `.loop` expressions during checking: scalars, vectors (with the coordinates their
//! components are given in) and frame transforms.

use crate::symbolic::graph::{Func, Graph, Id};

/// A checked expression's value.
#[derive(Clone, Debug)]
pub enum Value {
    /// A scalar.
    Scalar(Id),
    /// A 3-vector (z = 0 in the plane).
    Vector(Vector),
    /// A rigid transform from a frame's local coordinates to the world.
    Frame(Frame),
}

impl Value {
    /// "a scalar", "a vector", "a frame": for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Scalar(_) => "a scalar",
            Value::Vector(..) => "a vector",
            Value::Frame(_) => "a frame",
        }
    }
}

/// The coordinates a vector's components are given in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// None yet: a literal `(x, y)`, `polar(r, a)`, `origin`, or a combination of such only.
    /// It takes the coordinates of what it is combined with (added to, compared with in a
    /// loop, or the point it defines); on its own it is in the world.
    Free,
    /// The world.
    World,
    /// The frame with this index (declaration order).
    Frame(usize),
}

/// A vector's homogeneous weight: how many times the frame origin is added when its
/// components are carried from a frame to the world. 1 for a position, 0 for a displacement
/// (a difference of positions, which a change of frame only rotates); sums, differences and
/// multiples follow (`(A + B) / 2` is a position). A free vector's weight is 0: it is the
/// displacement added to what it meets, and never changes frame itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weight {
    /// A known number.
    Num(f64),
    /// A position scaled by a varying factor (`s * P`): the weight is an expression.
    Expr(Id),
}

impl Weight {
    /// A position's weight.
    pub const POSITION: Weight = Weight::Num(1.0);
    /// A displacement's weight.
    pub const DISPLACEMENT: Weight = Weight::Num(0.0);

    fn id(self, g: &mut Graph) -> Id {
        match self {
            Weight::Num(x) => g.constant(x),
            Weight::Expr(e) => e,
        }
    }

    /// `self + other`, or `self - other` when `subtract`.
    pub fn add(self, g: &mut Graph, other: Weight, subtract: bool) -> Weight {
        match (self, other) {
            (Weight::Num(a), Weight::Num(b)) => Weight::Num(if subtract { a - b } else { a + b }),
            (a, b) => {
                let (a, b) = (a.id(g), b.id(g));
                Weight::Expr(if subtract { g.sub(a, b) } else { g.add(a, b) })
            }
        }
    }

    /// `-self`.
    pub fn neg(self, g: &mut Graph) -> Weight {
        match self {
            Weight::Num(a) => Weight::Num(-a),
            Weight::Expr(e) => Weight::Expr(g.neg(e)),
        }
    }

    /// `self * s`, or `self / s` when `divide`. Builds no node unless the weight varies
    /// (a nonzero weight scaled by a varying `s`).
    pub fn scale(self, g: &mut Graph, s: Id, divide: bool) -> Weight {
        match (self, g.as_const(s)) {
            (Weight::Num(0.0), _) => self,
            (Weight::Num(1.0), None) if !divide => Weight::Expr(s),
            (Weight::Num(a), Some(c)) if (if divide { a / c } else { a * c }).is_finite() => {
                Weight::Num(if divide { a / c } else { a * c })
            }
            (w, _) => {
                let w = w.id(g);
                Weight::Expr(if divide { g.div(w, s) } else { g.mul(s, w) })
            }
        }
    }
}

/// A vector value: its components, the coordinates they are in, and its weight.
#[derive(Clone, Copy, Debug)]
pub struct Vector {
    /// x, y, z.
    pub c: [Id; 3],
    /// The coordinates `c` is in.
    pub place: Place,
    /// Its homogeneous weight.
    pub weight: Weight,
}

impl Vector {
    /// A free vector (a literal, `polar`, `origin`).
    pub fn free(c: [Id; 3]) -> Vector {
        Vector { c, place: Place::Free, weight: Weight::DISPLACEMENT }
    }
}

/// `world = rotation * local + origin`.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Rotation matrix, row-major.
    pub rotation: [[Id; 3]; 3],
    /// The frame origin in world coordinates.
    pub origin: [Id; 3],
}

impl Frame {
    /// Rotation by `angle` about coordinate axis `axis` (0 = x, 1 = y, 2 = z), right-handed.
    pub fn rotation(g: &mut Graph, axis: usize, angle: Id) -> Frame {
        let (zero, one) = (g.constant(0.0), g.constant(1.0));
        let c = g.func(Func::Cos, angle);
        let s = g.func(Func::Sin, angle);
        let ns = g.neg(s);
        let rotation = match axis {
            0 => [[one, zero, zero], [zero, c, ns], [zero, s, c]],
            1 => [[c, zero, s], [zero, one, zero], [ns, zero, c]],
            _ => [[c, ns, zero], [s, c, zero], [zero, zero, one]],
        };
        Frame { rotation, origin: [zero; 3] }
    }

    /// Translation by `offset`.
    pub fn shift(g: &mut Graph, offset: [Id; 3]) -> Frame {
        let (zero, one) = (g.constant(0.0), g.constant(1.0));
        Frame { rotation: [[one, zero, zero], [zero, one, zero], [zero, zero, one]], origin: offset }
    }

    /// Maps a position's local coordinates to the world.
    pub fn apply(&self, g: &mut Graph, v: [Id; 3]) -> [Id; 3] {
        self.apply_weighted(g, v, Weight::POSITION)
    }

    /// Maps local coordinates of weight `w` to the world: `rotation * v + w * origin` (a
    /// displacement, weight 0, is only rotated).
    pub fn apply_weighted(&self, g: &mut Graph, v: [Id; 3], w: Weight) -> [Id; 3] {
        std::array::from_fn(|i| {
            let terms: Vec<Id> = (0..3).map(|k| g.mul(self.rotation[i][k], v[k])).collect();
            let rotated = g.sum(terms);
            match w {
                Weight::Num(0.0) => rotated,
                Weight::Num(1.0) => g.add(rotated, self.origin[i]),
                w => {
                    let w = w.id(g);
                    let shift = g.mul(w, self.origin[i]);
                    g.add(rotated, shift)
                }
            }
        })
    }

    /// `self * inner`: apply `inner` first, then `self`.
    pub fn compose(&self, g: &mut Graph, inner: &Frame) -> Frame {
        let rotation = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let terms: Vec<Id> =
                    (0..3).map(|k| g.mul(self.rotation[i][k], inner.rotation[k][j])).collect();
                g.sum(terms)
            })
        });
        let origin = self.apply(g, inner.origin);
        Frame { rotation, origin }
    }
}
