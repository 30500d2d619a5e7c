//! The symbolic engine: the hash-consed expression graph, differentiation, substitution,
//! simplification and printing.
pub mod derive;
pub mod diff;
pub mod dynamics;
pub mod graph;
pub mod order;
pub mod print;
pub mod subst;
pub mod trig;
