//! Declared coordinate ranges: which are full turns (wrapped by `NewtonOptions::with_full_turn_wraps`)
//! and which are limits, on the shipped models.

use dragline::{full_turn_wraps, Describe, Mechanism, Model, Newton, NewtonOptions};
use std::f64::consts::PI;

fn wraps(file: &str) -> Vec<(usize, f64, f64)> {
    full_turn_wraps(&Model::load(file).unwrap())
}

#[test]
fn full_turns_are_wrapped_and_partial_ranges_are_not() {
    // q4, q5, q6 in -pi .. pi
    assert_eq!(wraps("models/dragline.loop"), vec![(0, -PI, PI), (1, -PI, PI), (2, -PI, PI)]);
    // the rope angle in -pi/2 .. pi/2 is a limit; the crane's other coordinates have no range
    let crane = Model::load("models/crane.loop").unwrap();
    let phi = (0..crane.dims().n).find(|&i| crane.coord_name(i) == "phi").unwrap();
    assert_eq!(crane.coord_range(phi), Some((-PI / 2.0, PI / 2.0)));
    assert!(full_turn_wraps(&crane).is_empty());
}

#[test]
fn a_wrapped_solve_lands_in_the_range() {
    // the four-bar from guesses a full turn away: the same configuration, inside -pi .. pi
    let m = Model::load("models/fourbar.loop").unwrap();
    let opts = NewtonOptions::default().with_full_turn_wraps(&m);
    assert_eq!(opts.wrap.len(), 2);
    let (mut plain, mut wrapped) = ([0.3, 1.2], [0.3 + 2.0 * PI, 1.2 - 4.0 * PI]);
    Newton::new(&m).unwrap().solve(&m, &mut plain, 0.1, &[], &NewtonOptions::default()).unwrap();
    Newton::new(&m).unwrap().solve(&m, &mut wrapped, 0.1, &[], &opts).unwrap();
    for (a, b) in plain.iter().zip(&wrapped) {
        assert!((-PI..PI).contains(b) && (a - b).abs() < 1e-12, "{plain:?} vs {wrapped:?}");
    }
}
