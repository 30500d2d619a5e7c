//! A domain error in generated code's checked functions (`residual_checked`, ...): which
//! operation left its domain, with which argument, and where in the `.loop` file.

use std::fmt;

/// An operation produced a non-finite value from finite operands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DomainError {
    /// `sqrt`, `ln`, `asin`, `acos`, `exp`, `tan`, `div`, `powi`, `powf`.
    pub op: &'static str,
    /// The offending operand (the divisor of a division, the base of a power).
    pub arg: f64,
    /// `FILE:LINE:COL` of the source expression the operation came from.
    pub at: &'static str,
    /// That expression's text.
    pub expr: &'static str,
}

impl fmt::Display for DomainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.op {
            "div" => format!("division by {}", self.arg),
            "powi" | "powf" => format!("power of {}", self.arg),
            op => format!("{op} of {}", self.arg),
        };
        write!(f, "{}: error: {what} in `{}`", self.at, self.expr)
    }
}

impl std::error::Error for DomainError {}
