dragline::mechanism!(source = r#"
mechanism m
coord x = 0
point P = (x, 0)
loop l: P == x
"#);

fn main() {}
