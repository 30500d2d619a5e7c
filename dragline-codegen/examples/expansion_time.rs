//! How long the macro's work takes per model: parse, check, differentiate, emit tokens.
//! `cargo run --release -p dragline-codegen --example expansion_time [FILES...]`
//! (default: every `models/*.loop`). Prints the median of 21 runs and the generated size.

use dragline_codegen::emit::{emit, EmitOptions};
use std::time::Instant;

fn main() {
    let mut files: Vec<String> = std::env::args().skip(1).collect();
    if files.is_empty() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");
        let mut found: Vec<String> = std::fs::read_dir(dir)
            .expect("models/ exists")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "loop"))
            .map(|p| p.display().to_string())
            .collect();
        found.sort();
        files = found;
    }
    println!("{:<28} {:>12} {:>14} {:>10}", "model", "median [ms]", "tokens [chars]", "graph");
    for file in files {
        let src = match std::fs::read_to_string(&file) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{file}: {e}");
                continue;
            }
        };
        let mut times = Vec::new();
        let mut size = (0, 0);
        for _ in 0..21 {
            let start = Instant::now();
            let Ok(c) = dragline_lang::compile(&src) else {
                eprintln!("{file}: does not compile");
                break;
            };
            let tokens = emit(&c.model, &c.derived, &EmitOptions::default()).to_string();
            times.push(start.elapsed().as_secs_f64() * 1e3);
            size = (tokens.len(), c.model.graph.len());
        }
        if times.is_empty() {
            continue;
        }
        times.sort_by(f64::total_cmp);
        let name =
            std::path::Path::new(&file).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or(file);
        println!("{name:<28} {:>12.3} {:>14} {:>10}", times[times.len() / 2], size.0, size.1);
    }
}
