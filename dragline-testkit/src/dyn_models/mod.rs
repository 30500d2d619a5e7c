//! Hand-written dynamic models: the planar-body helper ([`planar`]) and the chain models built
//! on it ([`chain`]: the free four-bar and the slider-crank in [`classic`], section 7's digging
//! and released bucket in [`dragline`]), and the point-mass pendulums ([`pendulum`]).

pub mod chain;
pub mod classic;
pub mod dragline;
pub mod pendulum;
pub mod planar;
