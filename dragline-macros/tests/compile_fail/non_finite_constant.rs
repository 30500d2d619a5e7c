dragline::mechanism!(source = r#"
mechanism m
param big = 1e999
coord x = 0
constraint c: x = big
"#);

fn main() {}
