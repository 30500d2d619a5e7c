//! The paper's printed Eqs. (1)-(3) (`models/dragline_paper.loop`): their residual at the
//! paper's Table 2 angles is far from zero, exactly as computed by hand.

use dragline::{Mechanism, Model};

#[test]
fn table_2_is_not_a_solution_of_the_printed_equations() {
    let model = Model::load("models/dragline_paper.loop").unwrap();
    let q = [-0.0437, 0.2831, -0.4692];
    let mut g = [0.0; 3];
    model.residual(&q, 0.0, &[], &mut g);
    let expected = [6.43341552, 92.13756882, 4628.98467229];
    for k in 0..3 {
        assert!((g[k] - expected[k]).abs() < 5e-9 * expected[k].abs().max(1.0), "G[{k}] = {}", g[k]);
    }
}

#[test]
fn inputs_follow_the_paper_drivers() {
    let model = Model::load("models/dragline_paper.loop").unwrap();
    let mut u = [[0.0; 3]; 2];
    model.inputs(2.0, &[], &mut u);
    assert_eq!(u[0], [75.0 - 1.32 * 2.0, -1.32, 0.0]);
    assert_eq!(u[1], [75.0 + 2.54 * 2.0, 2.54, 0.0]);
}
