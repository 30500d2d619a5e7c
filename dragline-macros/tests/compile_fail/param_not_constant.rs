dragline::mechanism!(source = r#"
mechanism m
coord x = 0
param a = 2 * x
constraint c: x = a
"#);

fn main() {}
