dragline::mechanism!(source = r#"
mechanism m
coord x = 0
constraint c: atan2(x) = 1
"#);

fn main() {}
