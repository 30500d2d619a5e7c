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

#[test]
fn non_finite_constants_and_empty_limits_are_located_errors() {
    let cases: [(&str, (usize, usize, &str)); 7] = [
        (
            "constraint c: x = 1\nbound 0/0 <= x",
            (7, 7, "a bound limit `0/0` is not a finite number (it is NaN)"),
        ),
        (
            "constraint c: x = 1\nbound 1e308*10 <= x",
            (7, 7, "a bound limit `1e308*10` is not a finite number (it is inf)"),
        ),
        (
            "coord z = 1e308*10\nconstraint c: z = 1",
            (6, 11, "the initial guess `1e308*10` is not a finite number (it is inf)"),
        ),
        (
            "param a = 1e308\ncoord z = 0 in -a*10 .. a\nconstraint c: z = 1",
            (7, 16, "the range's lower end `-a*10` is not a finite number (it is -inf)"),
        ),
        (
            "param a = 1e308\nconstraint c: x = 1\nbound x <= a*10",
            (8, 12, "a bound limit `a*10` is not a finite number (it is inf)"),
        ),
        (
            "coord z = 0 in 5 .. -5\nconstraint c: z = 1",
            (6, 16, "the range 5 .. -5 is empty: its lower end 5 is above its upper end -5"),
        ),
        (
            "constraint c: x = 1\nbound 3 <= x <= 1",
            (7, 1, "the bound is empty: its lower limit 3 is above its upper limit 1"),
        ),
    ];
    for (extra, (line, col, message)) in cases {
        let got = errors(extra);
        assert_eq!(got.first(), Some(&(line, col, message.to_string())), "{extra}: {got:?}");
    }
}

#[test]
fn a_two_sided_bound_written_with_ge_is_not_reversed() {
    assert_eq!(
        errors("constraint c: x = 1\nbound 3 >= x >= 1\ncoord z = 0 in -5 .. 5\nconstraint d: z = 1"),
        Vec::new()
    );
}

#[test]
fn names_rust_cannot_spell_are_located_errors() {
    for n in ["self", "Self", "super", "crate"] {
        let got = errors(&format!("param {n} = 1\nconstraint c: x = 1"));
        let want = (6, 7, format!("`{n}` cannot be a name: generated Rust cannot spell it"));
        assert_eq!(got.first(), Some(&want), "{n}: {got:?}");
    }
    let src = "mechanism self_\ncoord x = 0\nconstraint c: x = 1\n";
    let d = crate::compile(src).expect_err("an error");
    let (l, c) = d[0].line_col(src);
    assert_eq!(
        (l, c, d[0].message.as_str()),
        (1, 11, "mechanism `self_` cannot be a name: its Rust type name would be `Self`")
    );
    // other keywords are spelled raw by the generator
    assert_eq!(errors("param type = 2\nconstraint c: x = type"), Vec::new());
}
