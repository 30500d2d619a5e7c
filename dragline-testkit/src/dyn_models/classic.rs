//! Classic mechanisms as chain models: a free four-bar under gravity and a crank-driven
//! slider-crank with a gas force on its piston.

use super::chain::{ChainModel, Force, Row};
use super::planar::{Body, Term};
use crate::hand::Drive;
use std::f64::consts::PI;

/// A uniform bar of mass `m` and length `l` from the chain `base` along angle coordinate `k`.
pub fn bar(base: &[Term], m: f64, l: f64, k: usize) -> Body {
    let mut com = base.to_vec();
    com.push(Term::rot(0.5 * l, k, 0.0));
    Body { mass: m, inertia: m * l * l / 12.0, com, angle: Some(k) }
}

/// The four-bar `a e^{i q0} + b e^{i q1} - c e^{i q2} - (d, 0) = 0` with uniform bars of
/// masses 1, 2, 1.5 kg, free under gravity 9.81 (one degree of freedom); coordinates
/// (th2, th3, th4), guess near the crank angle 1.0.
pub fn free_fourbar() -> ChainModel {
    let (a, b, c, d) = (0.3, 1.0, 0.8, 1.0);
    let loop_chain =
        vec![Term::rot(a, 0, 0.0), Term::rot(b, 1, 0.0), Term::rot(c, 2, PI), Term::fixed(d, PI)];
    let mut m = ChainModel::new(
        "free_fourbar",
        vec!["th2", "th3", "th4"],
        vec![("closure.x", Row::X(loop_chain.clone())), ("closure.y", Row::Y(loop_chain))],
        &[],
    );
    let crank_end = [Term::rot(a, 0, 0.0)];
    m.bodies = vec![bar(&[], 1.0, a, 0), bar(&crank_end, 2.0, b, 1), bar(&[Term::fixed(d, 0.0)], 1.5, c, 2)];
    m.gravity = [0.0, -9.81];
    m.guess = vec![1.0, 0.3, 1.4];
    m
}

/// Slider-crank dimensions and masses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SliderCrankData {
    pub r: f64,
    pub l: f64,
    pub m_crank: f64,
    pub m_rod: f64,
    pub m_piston: f64,
    pub omega: f64,
    pub gas: f64,
}

pub const SLIDER_CRANK: SliderCrankData =
    SliderCrankData { r: 0.1, l: 0.35, m_crank: 2.0, m_rod: 1.5, m_piston: 0.8, omega: 20.0, gas: 500.0 };

/// The slider-crank `r e^{i th} + l e^{i phi} - (x, 0) = 0`, the crank driven at
/// `th = omega t` (input `th`, row `drive`), uniform crank and rod, a piston of mass
/// `m_piston` at x pushed back by a constant gas force (reported as `gas`), gravity 9.81 along
/// -y. Coordinates (th, phi, x).
pub fn slider_crank(p: SliderCrankData) -> ChainModel {
    let loop_chain = vec![Term::rot(p.r, 0, 0.0), Term::rot(p.l, 1, 0.0), Term::slide(2, PI)];
    let drive = Row::Linear { coefs: vec![(0, 1.0)], offset: 0.0, drive: Some(Drive::linear(0.0, p.omega)) };
    let mut m = ChainModel::new(
        "slider_crank",
        vec!["th", "phi", "x"],
        vec![("closure.x", Row::X(loop_chain.clone())), ("closure.y", Row::Y(loop_chain)), ("drive", drive)],
        &["th"],
    );
    m.bodies = vec![
        bar(&[], p.m_crank, p.r, 0),
        bar(&[Term::rot(p.r, 0, 0.0)], p.m_rod, p.l, 1),
        Body { mass: p.m_piston, inertia: 0.0, com: vec![Term::slide(2, 0.0)], angle: None },
    ];
    m.gravity = [0.0, -9.81];
    m.forces = vec![Force { name: "gas", at: vec![Term::slide(2, 0.0)], force: [-p.gas, 0.0] }];
    m.guess = vec![0.0, 0.0, p.r + p.l];
    m
}
