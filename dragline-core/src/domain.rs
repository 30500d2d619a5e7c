//! A domain error in generated code's checked functions (`residual_checked`, ...): which
//! operation left its domain, with which argument, and where in the `.loop` file.

use std::fmt;

/// An operation produced a non-finite value from finite operands.
#[derive(Clone, Debug, PartialEq)]
pub struct DomainError {
    /// `sqrt`, `ln`, `asin`, `acos`, `exp`, `tan`, `div`, `powi`, `powf`.
    pub op: &'static str,
    /// The offending operand (the divisor of a division, the base of a power).
    pub arg: f64,
    /// `FILE:LINE:COL` of the source expression the operation came from.
    pub at: &'static str,
    /// That expression's text.
    pub expr: &'static str,
    /// The time of the evaluation.
    pub t: f64,
    /// The coordinates of the evaluation (allocated only on this error path).
    pub q: Vec<f64>,
}

impl fmt::Display for DomainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.op {
            "div" => format!("division by {}", self.arg),
            "powi" | "powf" => format!("power of {}", self.arg),
            op => format!("{op} of {}", self.arg),
        };
        write!(f, "{}: error: {what} in `{}` (t = {} s, q = {:?})", self.at, self.expr, self.t, self.q)
    }
}

impl std::error::Error for DomainError {}
