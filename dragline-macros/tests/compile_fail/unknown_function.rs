dragline::mechanism!(source = r#"
mechanism m
coord x = 0
constraint c: sinh(x) = 1
"#);

fn main() {}
