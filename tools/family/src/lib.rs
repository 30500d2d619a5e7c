//! The scaling families of dragline: `.loop` models of N coordinates, generated as text, to
//! measure how expansion time, generated code size, compile time and solve time grow with N.
//!
//! - [`ladder`]: N four-bar loops in a row sharing their levers, driven by one crank angle
//!   `theta(t) = omega t`. Two coordinates and two constraint rows per loop; J is banded.
//! - [`rope`]: a hoist rope as N rigid segments between a fixed sheave point and the bucket,
//!   paid out at a constant speed, its shape closed by quasi-static equilibrium
//!   (`equilibrium ... minimize V`, Lagrange form: N angles and 2 multipliers). The paper's
//!   finite-segment rope (section 3.1) with pin joints, whose limit is the catenary.
//!
//! - [`curl`]: a chain of N links with two coordinates, N points deep: a depth test for the
//!   front end and the proc macro.
//!
//! The generated text stays within the parser's limits for any N: long sums are split into
//! `let` blocks (a two-level tree) and every point is defined from the previous one, in file
//! order. `docs/models.md` describes both families.
#![warn(missing_docs)]

mod curl;
mod ladder;
pub mod plot;
mod rope;

pub use curl::curl;
pub use ladder::{ladder, ladder_closed_form, LadderGeometry, LADDER};
pub use rope::{rope, rope_guess, rope_multipliers, RopeGeometry, ROPE};

use std::fmt;

/// The largest N the generators accept (the models are meant for N up to a few thousand).
pub const MAX_N: usize = 100_000;

/// Why a model could not be generated.
#[derive(Clone, Debug, PartialEq)]
pub enum FamilyError {
    /// N is 0 or larger than [`MAX_N`] (the rope needs N >= 2).
    BadSize {
        /// The family.
        family: &'static str,
        /// The N asked for.
        n: usize,
        /// The smallest N the family has.
        min: usize,
    },
    /// The geometry cannot be assembled (e.g. a rope shorter than the distance it spans).
    Geometry(String),
}

impl fmt::Display for FamilyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FamilyError::BadSize { family, n, min } => {
                write!(f, "the {family} family needs {min} <= N <= {MAX_N}, got N = {n}")
            }
            FamilyError::Geometry(why) => f.write_str(why),
        }
    }
}

impl std::error::Error for FamilyError {}

/// A family of models, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// [`ladder`].
    Ladder,
    /// [`rope`].
    Rope,
}

impl Family {
    /// Both families.
    pub const ALL: [Family; 2] = [Family::Ladder, Family::Rope];

    /// `ladder` or `rope`.
    pub fn name(self) -> &'static str {
        match self {
            Family::Ladder => "ladder",
            Family::Rope => "rope",
        }
    }

    /// Looks a family up by name.
    pub fn from_name(name: &str) -> Option<Family> {
        Family::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The `.loop` text of the family's member with N segments (loops or rope segments), with
    /// the default geometry.
    pub fn source(self, n: usize) -> Result<String, FamilyError> {
        match self {
            Family::Ladder => ladder(n, &LADDER),
            Family::Rope => rope(n, &ROPE),
        }
    }
}

fn check_size(family: &'static str, n: usize, min: usize) -> Result<(), FamilyError> {
    if n < min || n > MAX_N {
        return Err(FamilyError::BadSize { family, n, min });
    }
    Ok(())
}

/// A number for `.loop` text: shortest round-trip form (`0.3`, `-1.25`, `1e-7`).
fn num(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// `x` rounded to 4 decimals, for initial guesses (a guess only starts the solve).
fn guess(x: f64) -> String {
    let r = (x * 1e4).round() / 1e4;
    num(if r == 0.0 { 0.0 } else { r })
}

/// Splits `terms` into a sum that no expression makes deeper than `block` operations: one
/// `let` per block and the blocks' sum (a two-level tree; blocks of `block` terms keep both
/// levels short for N up to `block^2`, and a third level is added beyond). Returns the `let`
/// lines and the final expression.
fn blocked_sum(prefix: &str, terms: &[String], block: usize) -> (Vec<String>, String) {
    let mut lets = Vec::new();
    let mut level: Vec<String> = terms.to_vec();
    let mut depth = 0;
    while level.len() > block {
        let mut next = Vec::new();
        for (k, chunk) in level.chunks(block).enumerate() {
            let name = format!("{prefix}{depth}_{k}");
            lets.push(format!("let {name} = {}", chunk.join(" + ")));
            next.push(name);
        }
        level = next;
        depth += 1;
    }
    (lets, level.join(" + "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        assert_eq!(num(0.3), "0.3");
        assert_eq!(num(30.0), "30");
        assert_eq!(num(-1.25), "-1.25");
        assert_eq!(guess(-0.000_01), "0");
        assert_eq!(guess(1.234_56), "1.2346");
    }

    #[test]
    fn long_sums_become_a_tree_of_short_ones() {
        let terms: Vec<String> = (0..1000).map(|k| format!("x{k}")).collect();
        let (lets, top) = blocked_sum("s", &terms, 32);
        // 32 blocks of at most 32, then 1 of 32 blocks: the top expression sums the 32 blocks
        assert_eq!(lets.len(), 32);
        assert_eq!(top.split(" + ").count(), 32);
        assert!(lets.iter().all(|l| l.split(" + ").count() <= 32));
        let (lets, top) = blocked_sum("s", &terms[..5], 32);
        assert!(lets.is_empty());
        assert_eq!(top, "x0 + x1 + x2 + x3 + x4");
        // beyond block^2 a third level appears
        let many: Vec<String> = (0..2000).map(|k| format!("x{k}")).collect();
        let (lets, top) = blocked_sum("s", &many, 32);
        assert_eq!(lets.len(), 63 + 2);
        assert_eq!(top, "s1_0 + s1_1");
    }

    #[test]
    fn bad_sizes_are_errors() {
        assert!(matches!(Family::Ladder.source(0), Err(FamilyError::BadSize { n: 0, .. })));
        assert!(matches!(Family::Rope.source(1), Err(FamilyError::BadSize { n: 1, min: 2, .. })));
        let e = Family::Ladder.source(MAX_N + 1).unwrap_err();
        assert!(e.to_string().contains("1 <= N <= 100000"), "{e}");
        assert_eq!(Family::from_name("rope"), Some(Family::Rope));
        assert_eq!(Family::from_name("chain"), None);
    }
}
