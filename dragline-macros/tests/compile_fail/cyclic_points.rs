dragline::mechanism!(source = r#"
mechanism m
coord x = 0
point A = B + (1, 0)
point B = A + (x, 0)
loop l: A == (0, 0)
"#);

fn main() {}
