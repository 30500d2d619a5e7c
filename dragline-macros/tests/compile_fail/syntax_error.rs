dragline::mechanism!(source = r#"
mechanism m
param a 1
coord x = 0
constraint c: x = a
"#);

fn main() {}
