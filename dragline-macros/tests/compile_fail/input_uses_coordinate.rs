dragline::mechanism!(source = r#"
mechanism m
coord x = 0
input u(t) = x * t
constraint c: x = u
"#);

fn main() {}
