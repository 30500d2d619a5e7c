//! `diagnose` at scale (issue 12, item 12): one rank-revealing pass over the sparse rows. On the
//! ladder (J banded, three nonzeros a row) the work counted in multiply-adds grows linearly with
//! the number of coordinates; a rank test per row (the old search) grew like n^4, a dense
//! factorization like n^3.

use dragline::{diagnose, Describe, DiagOptions, Mechanism, Model};
use dragline_family::Family;

fn ladder(loops: usize) -> Model {
    let src = Family::Ladder.source(loops).unwrap();
    Model::from_source(&format!("ladder_{loops}.loop"), &src).unwrap()
}

#[test]
fn the_ladders_diagnosis_costs_linear_work() {
    let mut work = Vec::new();
    for loops in [100, 200, 400] {
        let model = ladder(loops);
        let n = model.dims().n;
        let mut q = vec![0.0; n];
        model.initial_guess(&mut q);
        let d = diagnose(&model, &q, 0.0, &[], &DiagOptions::default()).unwrap();
        assert_eq!(d.rank, n, "the ladder is regular");
        assert!(d.dependent.is_empty() && d.undetermined.is_empty());
        work.push((n, d.operations));
    }
    eprintln!("ladder (coordinates, multiply-adds): {work:?}");
    for pair in work.windows(2) {
        let ratio = pair[1].1 as f64 / pair[0].1 as f64;
        // doubling n: linear work doubles; n^3 would be 8 times
        assert!(ratio < 2.6, "work grew by {ratio} from {:?} to {:?}", pair[0], pair[1]);
    }
    assert!(work[2].1 < 200 * work[2].0 as u64, "{work:?}");
}
