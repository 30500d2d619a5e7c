//! Values of `.loop` expressions during checking: scalars, vectors (with the frame their
//! coordinates are given in) and frame transforms.

use crate::graph::{Func, Graph, Id};

/// A checked expression's value.
#[derive(Clone, Debug)]
pub enum Value {
    /// A scalar.
    Scalar(Id),
    /// A 3-vector (z = 0 in the plane), with the index of the frame its coordinates are in
    /// (`None`: the world, or a free vector that takes the frame of what it is added to).
    Vector([Id; 3], Option<usize>),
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

    /// Maps local coordinates to the world.
    pub fn apply(&self, g: &mut Graph, v: [Id; 3]) -> [Id; 3] {
        std::array::from_fn(|i| {
            let terms: Vec<Id> = (0..3).map(|k| g.mul(self.rotation[i][k], v[k])).collect();
            let rotated = g.sum(terms);
            g.add(rotated, self.origin[i])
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
