//! Every `.loop` file in `models/`, loaded at run time: it compiles without errors and its
//! derivatives agree with finite differences at 20 random configurations.

use dragline::verify::{check_derivatives, VerifyOptions};
use dragline::{Mechanism, Model};

fn shipped() -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir("models")
        .expect("models/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "loop"))
        .collect();
    files.sort();
    assert!(files.len() >= 3, "expected the shipped models, found {files:?}");
    files
}

#[test]
fn every_shipped_model_has_correct_derivatives() {
    for path in shipped() {
        let model = Model::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let opts = VerifyOptions::default().with_points(20);
        match check_derivatives(&model, &opts) {
            Ok(compared) => {
                assert!(compared >= 20 * model.dims().m, "{}: only {compared} comparisons", path.display())
            }
            Err(report) => panic!("{}: {report}", path.display()),
        }
    }
}

#[test]
fn every_shipped_model_checks_without_warnings() {
    for path in shipped() {
        let model = Model::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(model.warnings().is_empty(), "{}: {:?}", path.display(), model.warnings());
    }
}
