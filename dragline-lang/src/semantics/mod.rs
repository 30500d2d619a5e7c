//! Semantics: names resolved and checked, the syntax tree lowered to a [`model::Model`].
pub mod check;
pub(crate) mod equilibrium;
pub mod model;
pub(crate) mod values;
