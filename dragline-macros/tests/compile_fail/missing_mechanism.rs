dragline::mechanism!(source = r#"coord x = 0
constraint c: x = 1
"#);

fn main() {}
