dragline::mechanism!("models/no_such_model.loop");

fn main() {}
