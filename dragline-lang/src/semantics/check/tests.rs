//! Located model errors of the checker: duplicate statement names, non-finite constants.

use crate::syntax::diag::Severity;

const BASE: &str = "mechanism m
coord x = 0.5
coord y = 0.5
point A = (x, y)
point B = (1, 2)
";

/// The errors of `BASE` with `extra` appended, as (line, col, message).
fn errors(extra: &str) -> Vec<(usize, usize, String)> {
    let src = format!("{BASE}{extra}\n");
    match crate::compile(&src) {
        Ok(_) => Vec::new(),
        Err(d) => d
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .map(|d| {
                let (l, c) = d.line_col(&src);
                (l, c, d.message.clone())
            })
            .collect(),
    }
}

#[test]
fn duplicate_statement_names_are_located_errors() {
    let cases: [(&str, (usize, usize, &str)); 5] = [
        (
            "constraint c: x = 1\nconstraint c: y = 1",
            (7, 12, "`c` is already a row name, first declared at line 6:12"),
        ),
        (
            "loop c: A == B\nconstraint c: y = 1",
            (7, 12, "`c` is already a row name, first declared at line 6:6"),
        ),
        (
            "constraint c: x = 1\nequilibrium c: minimize y",
            (7, 13, "`c` is already a row name, first declared at line 6:12"),
        ),
        (
            "constraint c: x = 1\nbound b: 0 <= x\nbound b: y <= 3",
            (8, 7, "`b` is already a bound name, first declared at line 7:7"),
        ),
        (
            "constraint c: x = 1\noutput o = x\noutput o = y",
            (8, 8, "`o` is already an output name, first declared at line 7:8"),
        ),
    ];
    for (extra, (line, col, message)) in cases {
        let got = errors(extra);
        assert_eq!(got.first(), Some(&(line, col, message.to_string())), "{extra}: {got:?}");
    }
}

#[test]
fn unlabeled_bounds_on_one_expression_are_not_duplicates() {
    assert_eq!(errors("constraint c: x = 1\nbound x >= 0\nbound x <= 3"), Vec::new());
}
