//! Property tests of the lexer and parser: no input makes them panic or overflow the stack, and
//! every error points inside the source.

use dragline_lang::syntax::ast::{BinOp, Expr, ExprKind};
use dragline_lang::syntax::diag::Diagnostic;
use dragline_lang::syntax::parser::{decode, parse, parse_expr, MAX_NESTING};
use proptest::prelude::*;

/// The language's vocabulary, with a few deliberately broken pieces.
const VOCAB: &[&str] = &[
    "mechanism",
    "param",
    "let",
    "coord",
    "input",
    "frame",
    "point",
    "loop",
    "constraint",
    "bound",
    "output",
    "equilibrium",
    "in",
    "supplied",
    "minimize",
    "maximize",
    "a",
    "q1",
    "t",
    "pi",
    "deg",
    "origin",
    "x",
    "sin",
    "polar",
    "_b",
    "0",
    "12",
    "1.5",
    ".5",
    "1e-3",
    "2.5E+4",
    "1e999",
    "+",
    "-",
    "*",
    "/",
    "^",
    "(",
    ")",
    ",",
    ":",
    "=",
    "==",
    "<=",
    ">=",
    "<",
    ">",
    "..",
    ".",
    "\n",
    "\r\n",
    "# note\n",
    "#",
    "\"text\"",
    "\"open",
    " ",
    "\t",
    "$",
    "é",
    "\u{0}",
];

/// Asserts every diagnostic lies inside `src` and can be rendered.
fn check_diags(src: &str, diags: &[Diagnostic]) {
    for d in diags {
        assert!(
            d.span.start <= d.span.end && d.span.end <= src.len(),
            "span {:?} outside a source of {} bytes: {src:?}",
            d.span,
            src.len()
        );
        let _ = d.line_col(src);
        let _ = d.render("p.loop", src);
    }
}

/// Runs `f` on a thread with a 2 MiB stack, the size test threads get by default, so a deep
/// recursion fails here whatever `RUST_MIN_STACK` says.
fn on_small_stack(f: impl FnOnce() + Send + 'static) {
    let handle = std::thread::Builder::new().stack_size(2 << 20).spawn(f).expect("spawn a test thread");
    assert!(handle.join().is_ok(), "the parser panicked");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        if let Ok(src) = decode(&bytes) {
            let (_, diags) = parse(src);
            check_diags(src, &diags);
        } else {
            let err = decode(&bytes).err();
            let span = err.map(|d| d.span).unwrap_or_default();
            prop_assert!(span.start < span.end && span.end <= bytes.len());
        }
    }

    #[test]
    fn random_text_never_panics(src in "\\PC{0,80}") {
        let (_, diags) = parse(&src);
        check_diags(&src, &diags);
        if let Err(diags) = parse_expr(&src) {
            check_diags(&src, &diags);
        }
    }

    #[test]
    fn random_token_sequences_never_panic(
        words in prop::collection::vec((prop::sample::select(VOCAB), any::<bool>()), 0..60)
    ) {
        // Tokens are sometimes glued together (`1` `.` -> `1.`), sometimes spaced.
        let src: String = words
            .iter()
            .map(|(w, spaced)| if *spaced { format!("{w} ") } else { (*w).to_string() })
            .collect();
        let (file, diags) = parse(&src);
        check_diags(&src, &diags);
        for item in &file.items {
            prop_assert!(item.span.start <= item.span.end && item.span.end <= src.len());
        }
        if let Err(diags) = parse_expr(&src) {
            prop_assert!(!diags.is_empty());
            check_diags(&src, &diags);
        }
    }

    #[test]
    fn fully_parenthesized_expressions_parse_back_to_the_same_tree(t in arb_tree()) {
        let full = t.full();
        let parsed = parse_expr(&full);
        prop_assert!(parsed.is_ok(), "{full:?}: {parsed:?}");
        if let Ok(parsed) = parsed {
            prop_assert_eq!(print(&parsed), full);
        }
    }

    #[test]
    fn minimally_parenthesized_expressions_keep_their_precedence(t in arb_tree()) {
        // Only the parentheses precedence and associativity require: if the parser gets
        // either wrong, the tree differs.
        let minimal = t.minimal();
        let parsed = parse_expr(&minimal);
        prop_assert!(parsed.is_ok(), "{minimal:?}: {parsed:?}");
        if let Ok(parsed) = parsed {
            prop_assert_eq!(print(&parsed), t.full(), "parsing {:?}", minimal);
        }
    }
}

/// An expression tree to print and parse back.
#[derive(Clone, Debug)]
enum Tree {
    Leaf(String),
    Neg(Box<Tree>),
    Binary(&'static str, Box<Tree>, Box<Tree>),
    Deg(Box<Tree>),
    Call(Vec<Tree>),
    Tuple(Vec<Tree>),
}

impl Tree {
    /// Binding strength: `+ -` 1, `* /` 2, unary minus 3, `^` 4, `deg` 5, primaries 6.
    fn precedence(&self) -> u8 {
        match self {
            Tree::Binary("+" | "-", ..) => 1,
            Tree::Binary("*" | "/", ..) => 2,
            Tree::Neg(_) => 3,
            Tree::Binary(..) => 4,
            Tree::Deg(_) => 5,
            Tree::Leaf(_) | Tree::Call(_) | Tree::Tuple(_) => 6,
        }
    }

    /// Every compound expression in parentheses (the shape `print` writes).
    fn full(&self) -> String {
        match self {
            Tree::Leaf(s) => s.clone(),
            Tree::Neg(x) => format!("(-{})", x.full()),
            Tree::Binary(op, a, b) => format!("({} {op} {})", a.full(), b.full()),
            Tree::Deg(x) => format!("({} deg)", x.full()),
            Tree::Call(args) => format!("f({})", join(args, Tree::full)),
            Tree::Tuple(items) => format!("({})", join(items, Tree::full)),
        }
    }

    /// Parentheses only where needed.
    fn minimal(&self) -> String {
        match self {
            Tree::Leaf(s) => s.clone(),
            Tree::Neg(x) => format!("-{}", x.wrapped(x.precedence() < 3)),
            Tree::Binary("^", a, b) => {
                // Right associative; the exponent may be a unary minus.
                let base = a.wrapped(a.precedence() <= 4);
                format!("{base} ^ {}", b.wrapped(b.precedence() < 3))
            }
            Tree::Binary(op, a, b) => {
                let p = self.precedence();
                let lhs = a.wrapped(a.precedence() < p);
                format!("{lhs} {op} {}", b.wrapped(b.precedence() <= p))
            }
            Tree::Deg(x) => format!("{} deg", x.wrapped(x.precedence() < 6)),
            Tree::Call(args) => format!("f({})", join(args, Tree::minimal)),
            Tree::Tuple(items) => format!("({})", join(items, Tree::minimal)),
        }
    }

    fn wrapped(&self, parens: bool) -> String {
        if parens {
            format!("({})", self.minimal())
        } else {
            self.minimal()
        }
    }
}

fn join(items: &[Tree], show: fn(&Tree) -> String) -> String {
    items.iter().map(show).collect::<Vec<_>>().join(", ")
}

fn arb_tree() -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        (0u32..1000).prop_map(|n| n.to_string()),
        prop::sample::select(vec!["a", "q1", "pi", "t", "deg"]).prop_map(str::to_string),
    ]
    .prop_map(Tree::Leaf);
    leaf.prop_recursive(6, 64, 3, |inner| {
        prop_oneof![
            (prop::sample::select(vec!["+", "-", "*", "/", "^"]), inner.clone(), inner.clone())
                .prop_map(|(op, a, b)| Tree::Binary(op, Box::new(a), Box::new(b))),
            inner.clone().prop_map(|a| Tree::Neg(Box::new(a))),
            inner.clone().prop_map(|a| Tree::Deg(Box::new(a))),
            prop::collection::vec(inner.clone(), 0..3).prop_map(Tree::Call),
            prop::collection::vec(inner, 2..4).prop_map(Tree::Tuple),
        ]
    })
}

/// Prints a parsed tree fully parenthesized, as [`Tree::full`] does.
fn print(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number(v) => format!("{v}"),
        ExprKind::Name(n) => n.clone(),
        ExprKind::Neg(x) => format!("(-{})", print(x)),
        ExprKind::Binary(op, a, b) => {
            let op = match op {
                BinOp::Add => "+",
                BinOp::Sub => "-",
                BinOp::Mul => "*",
                BinOp::Div => "/",
                BinOp::Pow => "^",
            };
            format!("({} {op} {})", print(a), print(b))
        }
        ExprKind::Call(f, args) => {
            let args: Vec<_> = args.iter().map(print).collect();
            format!("{}({})", f.name, args.join(", "))
        }
        ExprKind::Tuple(items) => {
            let items: Vec<_> = items.iter().map(print).collect();
            format!("({})", items.join(", "))
        }
        ExprKind::Deg(x) => format!("({} deg)", print(x)),
    }
}

/// The one error of `src` parsed as a file, as (message, byte offset).
fn only_error(src: &str) -> (String, usize) {
    let (_, diags) = parse(src);
    check_diags(src, &diags);
    assert_eq!(diags.len(), 1, "{:?}", diags.first());
    diags.first().map(|d| (d.message.clone(), d.span.start)).unwrap_or_default()
}

const N: usize = 100_000;
const NESTED: &str = "expression nested too deeply";

#[test]
fn a_hundred_thousand_open_parentheses() {
    on_small_stack(|| {
        let prefix = "param a = ";
        let src = format!("{prefix}{}", "(".repeat(N));
        assert_eq!(only_error(&src), (NESTED.to_string(), prefix.len() + MAX_NESTING));
        let src = format!("{}1{}", "(".repeat(N), ")".repeat(N));
        let diags = parse_expr(&src).err().unwrap_or_default();
        assert_eq!(diags.len(), 1);
        assert_eq!((diags[0].message.as_str(), diags[0].span.start), (NESTED, MAX_NESTING));
    });
}

#[test]
fn a_hundred_thousand_minus_signs() {
    on_small_stack(|| {
        let src = format!("output o = {}x", "-".repeat(N));
        assert_eq!(only_error(&src), (NESTED.to_string(), 11 + MAX_NESTING));
    });
}

#[test]
fn a_hundred_thousand_powers() {
    on_small_stack(|| {
        let src = format!("let p = {}2", "2^".repeat(N));
        assert_eq!(only_error(&src), (NESTED.to_string(), 8 + 2 * MAX_NESTING + 1));
    });
}

#[test]
fn a_hundred_thousand_nested_calls() {
    on_small_stack(|| {
        let src = format!("let p = {}x{}", "f(".repeat(N), ")".repeat(N));
        assert_eq!(only_error(&src), (NESTED.to_string(), 8 + 2 * MAX_NESTING + 1));
    });
}

#[test]
fn a_hundred_thousand_term_sum() {
    on_small_stack(|| {
        let src = format!("let s = 1{}", "+1".repeat(N));
        let (message, offset) = only_error(&src);
        assert!(message.starts_with("expression too long"), "{message}");
        assert!(offset > 8 && offset < src.len());
    });
}

#[test]
fn the_deepest_allowed_nesting_fits_a_small_stack() {
    on_small_stack(|| {
        // Parenthesized calls are the costliest level; every kind of level is used.
        let level = "-f((";
        let levels = MAX_NESTING / 3;
        let src = format!("{}x^2 deg{}", level.repeat(levels), "))".repeat(levels));
        let parsed = parse_expr(&src);
        assert!(parsed.is_ok(), "{:?}", parsed.err());
    });
}

#[test]
fn the_error_after_deep_nesting_does_not_hide_later_lines() {
    on_small_stack(|| {
        let src = format!("param a = {}\nparam b = 1 +\n", "(".repeat(N));
        let (file, diags) = parse(&src);
        assert!(file.items.is_empty());
        let messages: Vec<_> = diags.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(messages, [NESTED, "expected an expression, found end of file"]);
    });
}
