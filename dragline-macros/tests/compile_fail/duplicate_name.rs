dragline::mechanism!(source = r#"
mechanism m
param a = 1
coord a = 0
constraint c: a = 1
"#);

fn main() {}
