//! How the cost of a model grows with its size, on the two scaling families of
//! `tools/family` (a ladder of N four-bars, a hoist rope of N segments in equilibrium):
//! expansion time (what the macro does: compile and emit, in-process; split into its
//! front end, derivatives and emission), generated lines, compile time of the generated code,
//! G+J evaluation (J in the model's layout: its nonzeros above 64 x 64) and one tracking step
//! with the run-time evaluator, on the linear solver `--backend` chooses.
//!
//! ```text
//! cargo bench --bench scaling -- [--n 4,16,64,256,1024] [--family ladder,rope]
//!     [--compile-max-n 64] [--reps 5] [--backend auto|small|dense|sparse] [--svg docs/figures/scaling.svg]
//! ```
//! Prints Markdown tables (medians). Compile time builds the expansion as a crate of its own
//! under `target/scaling/`, depending on this workspace's `dragline` by path, with its own
//! target directory: a first build of a trivial model warms the dependencies, then each
//! model's `cargo build --release` is timed and the trivial crate's rebuild time is reported
//! beside it (what is not attributable to the generated code).

use dragline::{Describe, Mechanism, Model, NoInputs, TrackOptions, Tracker};
use dragline_codegen::emit::{emit, EmitOptions};
use dragline_family::plot::{loglog, Series};
use dragline_family::Family;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The linear solver of the tracking step: dragline's automatic choice (the small dense LU
/// up to n = 24, faer's sparse LU for the patterns of these families above) or one forced.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Backend {
    Auto,
    Forced(dragline::Backend),
}

impl Backend {
    fn from_name(s: &str) -> Option<Backend> {
        match s {
            "auto" => Some(Backend::Auto),
            "small" => Some(Backend::Forced(dragline::Backend::SmallDense)),
            "dense" => Some(Backend::Forced(dragline::Backend::FaerDense)),
            "sparse" => Some(Backend::Forced(dragline::Backend::FaerSparse)),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Backend::Auto => "automatic backend",
            Backend::Forced(dragline::Backend::SmallDense) => "small dense LU",
            Backend::Forced(dragline::Backend::FaerDense) => "faer dense LU",
            Backend::Forced(dragline::Backend::FaerSparse) => "faer sparse LU",
        }
    }

    fn choice(self) -> dragline::BackendChoice {
        match self {
            Backend::Auto => dragline::BackendChoice::Auto,
            Backend::Forced(b) => dragline::BackendChoice::Force(b),
        }
    }
}

struct Options {
    sizes: Vec<usize>,
    families: Vec<Family>,
    compile_max_n: usize,
    /// Skip loading and solving (expansion phases only).
    expand_only: bool,
    reps: usize,
    backend: Backend,
    svg: Option<PathBuf>,
}

fn options() -> Result<Options, String> {
    let mut o = Options {
        sizes: vec![4, 16, 64, 256, 1024],
        families: Family::ALL.to_vec(),
        compile_max_n: 64,
        expand_only: false,
        reps: 5,
        backend: Backend::Auto,
        svg: None,
    };
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().ok_or(format!("`{a}` needs a value"));
        match a.as_str() {
            "--n" => {
                o.sizes = value()?
                    .split(',')
                    .map(|s| s.parse().map_err(|_| format!("bad N `{s}`")))
                    .collect::<Result<_, _>>()?
            }
            "--family" => {
                o.families = value()?
                    .split(',')
                    .map(|s| Family::from_name(s).ok_or(format!("unknown family `{s}`")))
                    .collect::<Result<_, _>>()?
            }
            "--compile-max-n" => o.compile_max_n = value()?.parse().map_err(|_| "bad --compile-max-n")?,
            "--expand-only" => o.expand_only = true,
            "--reps" => o.reps = value()?.parse::<usize>().map_err(|_| "bad --reps")?.max(1),
            "--backend" => {
                let v = value()?;
                o.backend = Backend::from_name(v)
                    .ok_or(format!("unknown backend `{v}` (auto, small, dense, sparse)"))?
            }
            "--svg" => o.svg = Some(PathBuf::from(value()?)),
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok(o)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median seconds per call of `f`, each sample at least ~20 ms of calls.
fn per_call(reps: usize, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    f();
    let once = start.elapsed().as_secs_f64().max(1e-9);
    let calls = ((0.02 / once) as usize).clamp(1, 100_000);
    let samples = (0..reps)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..calls {
                f();
            }
            start.elapsed().as_secs_f64() / calls as f64
        })
        .collect();
    median(samples)
}

#[derive(Default, Clone)]
struct Row {
    n_coords: usize,
    front: f64,
    derive: f64,
    emit: f64,
    expand: f64,
    chars: usize,
    lines: Option<usize>,
    compile: Option<f64>,
    load: f64,
    gj: f64,
    step: f64,
    iters: f64,
}

/// Parse and check; differentiate; emit: seconds of each (medians).
fn expansion(src: &str, reps: usize) -> (f64, f64, f64, usize, usize) {
    let (mut front, mut der, mut em) = (Vec::new(), Vec::new(), Vec::new());
    let (mut chars, mut n) = (0, 0);
    for _ in 0..reps {
        let t0 = Instant::now();
        let (file, diags) = dragline_lang::syntax::parser::parse(src);
        assert!(!dragline_lang::syntax::diag::has_errors(&diags));
        let (model, _) = dragline_lang::semantics::check::check(&file, src);
        let mut model = model.expect("the family's models check");
        let t1 = Instant::now();
        let derived = dragline_lang::symbolic::derive::derive(&mut model);
        let t2 = Instant::now();
        let tokens = emit(&model, &derived, &EmitOptions::default());
        let t3 = Instant::now();
        chars = tokens.to_string().len();
        n = model.n();
        front.push((t1 - t0).as_secs_f64());
        der.push((t2 - t1).as_secs_f64());
        em.push((t3 - t2).as_secs_f64());
    }
    (median(front), median(der), median(em), chars, n)
}

/// The expansion, formatted (what `dragline expand` prints), without its test module.
fn formatted(src: &str) -> String {
    let c = dragline_lang::compile(src).expect("compiles");
    let opts = EmitOptions { test_module: false, ..EmitOptions::default() };
    let tokens = emit(&c.model, &c.derived, &opts);
    let file = syn::parse2::<syn::File>(tokens).expect("the expansion parses as Rust");
    prettyplease::unparse(&file)
}

fn scaling_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("target").join("scaling")
}

/// Writes the crate `name` with `code` as its library; returns its directory.
fn write_crate(name: &str, code: &str) -> std::io::Result<PathBuf> {
    let dir = scaling_dir().join(name);
    std::fs::create_dir_all(dir.join("src"))?;
    let manifest = format!(
        "[package]\nname = \"{name}\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
         [dependencies]\ndragline = {{ path = {:?}, default-features = false }}\n\n[workspace]\n",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::write(dir.join("Cargo.toml"), manifest)?;
    std::fs::write(dir.join("src/lib.rs"), format!("#![allow(clippy::all)]\n{code}"))?;
    Ok(dir)
}

/// Seconds of `cargo build --release` of the crate in `dir` (after touching its source).
fn build_time(dir: &Path) -> Result<f64, String> {
    let lib = dir.join("src/lib.rs");
    let code = std::fs::read(&lib).map_err(|e| e.to_string())?;
    std::fs::write(&lib, code).map_err(|e| e.to_string())?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let start = Instant::now();
    let out = Command::new(cargo)
        .args(["build", "--release", "--quiet", "--offline"])
        .env("CARGO_TARGET_DIR", scaling_dir().join("target"))
        .current_dir(dir)
        .output()
        .map_err(|e| e.to_string())?;
    let secs = start.elapsed().as_secs_f64();
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    Ok(secs)
}

fn measure(family: Family, n: usize, o: &Options, baseline: Option<f64>) -> Row {
    let src = family.source(n).expect("a valid size");
    let (front, derive, emit_t, chars, n_coords) = expansion(&src, o.reps);
    let expand = front + derive + emit_t;
    let mut row = Row { n_coords, front, derive, emit: emit_t, expand, chars, ..Row::default() };
    if o.expand_only {
        return row;
    }
    // formatting tens of megabytes of tokens takes minutes and gigabytes: not beyond this
    let code = (chars <= MAX_FORMATTED_CHARS).then(|| formatted(&src));
    row.lines = code.as_ref().map(|c| c.lines().count());
    if let (true, Some(code), Some(_)) = (n <= o.compile_max_n, &code, baseline) {
        let name = format!("scaling_{}_{n}", family.name());
        row.compile = write_crate(&name, code).map_err(|e| e.to_string()).and_then(|d| build_time(&d)).ok();
    }
    let t = Instant::now();
    let model = Model::from_source("family.loop", &src).expect("loads");
    row.load = t.elapsed().as_secs_f64();
    let d = model.dims();
    let mut q = vec![0.0; d.n];
    model.initial_guess(&mut q);
    if family == Family::Rope {
        dragline_family::rope_multipliers(n, &mut q, |q, g| model.residual(q, 0.0, &[], g));
    }
    // J in the model's own layout: its nonzeros when it reports a pattern (above 64 x 64)
    let nnz = model.jacobian_pattern().map_or(d.m * d.n, |p| p.len());
    let (mut g, mut j) = (vec![0.0; d.m], vec![0.0; nnz]);
    row.gj = per_call(o.reps, || {
        model.residual_jacobian_values(std::hint::black_box(&q), 0.0, &[], &mut g, &mut j)
    });
    // tracking steps of 1 ms of crank revolution (ladder) or 10 ms of pay-out (rope)
    let dt = match family {
        Family::Ladder => 1e-3,
        Family::Rope => 1e-2,
    };
    let opts = TrackOptions::default().with_check_bounds(false).with_backend(o.backend.choice());
    let mut tracker = Tracker::new(&model, &opts).expect("square model");
    tracker.start(&model, 0.0, &q, &mut NoInputs).expect("the start solves");
    let steps = if d.n > 500 { 3 } else { 10 };
    let (mut times, mut iters) = (Vec::new(), 0usize);
    for k in 1..=steps * o.reps {
        let start = Instant::now();
        let r = tracker.step(&model, k as f64 * dt, &mut NoInputs).expect("tracking goes on");
        times.push(start.elapsed().as_secs_f64());
        iters += r.iterations;
    }
    row.step = median(times);
    row.iters = iters as f64 / (steps * o.reps) as f64;
    row
}

/// The largest expansion (characters of tokens) formatted to count its lines.
const MAX_FORMATTED_CHARS: usize = 40_000_000;

fn ms(s: f64) -> String {
    let v = s * 1e3;
    if v >= 100.0 {
        format!("{v:.0}")
    } else if v >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    }
}

fn us(s: f64) -> String {
    let v = s * 1e6;
    if v >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

fn main() {
    let o = match options() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let baseline = if !o.expand_only && o.sizes.iter().any(|&n| n <= o.compile_max_n) {
        let warm = formatted(&Family::Ladder.source(1).expect("N = 1"));
        match write_crate("scaling_baseline", &warm).map_err(|e| e.to_string()).and_then(|d| {
            build_time(&d)?; // builds dragline and its dependencies once
            build_time(&d)
        }) {
            Ok(t) => Some(t),
            Err(e) => {
                eprintln!("compile times skipped: {e}");
                None
            }
        }
    } else {
        None
    };
    let mut plot = Vec::new();
    for &family in &o.families {
        let rows: Vec<(usize, Row)> = o
            .sizes
            .iter()
            .filter(|&&n| n >= if family == Family::Rope { 2 } else { 1 })
            .map(|&n| {
                let r = measure(family, n, &o, baseline);
                eprintln!("{} {n}: expand {:.3} s", family.name(), r.expand);
                (n, r)
            })
            .collect();
        println!("\n### {} ({})\n", family.name(), o.backend.name());
        println!(
            "| N | coordinates | expansion [ms] | front end | derivatives | emission | tokens [MB] | generated lines | compile [s] | load [ms] | G+J [us] | step [us] | iterations/step |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
        for (n, r) in &rows {
            let compile = r.compile.map_or_else(|| "-".to_string(), |c| format!("{c:.1}"));
            let lines = r.lines.map_or_else(|| "-".to_string(), |l| l.to_string());
            println!(
                "| {n} | {} | {} | {} | {} | {} | {:.2} | {lines} | {compile} | {} | {} | {} | {:.2} |",
                r.n_coords,
                ms(r.expand),
                ms(r.front),
                ms(r.derive),
                ms(r.emit),
                r.chars as f64 * 1e-6,
                ms(r.load),
                us(r.gj),
                us(r.step),
                r.iters
            );
        }
        let series = |what: &str, f: &dyn Fn(&Row) -> f64| Series {
            label: format!("{} {what}", family.name()),
            points: rows.iter().map(|(n, r)| (*n as f64, f(r))).collect(),
        };
        plot.push(series("expansion [s]", &|r| r.expand));
        plot.push(series("G+J [s]", &|r| r.gj));
        plot.push(series("step [s]", &|r| r.step));
        plot.push(series("tokens [MB]", &|r| r.chars as f64 * 1e-6));
    }
    if let Some(t) = baseline {
        println!("\nrebuild of a one-loop model's crate (not attributable to N): {t:.1} s");
    }
    if let Some(path) = &o.svg {
        match loglog("dragline scaling families: cost against N", "N (loops or rope segments)", "cost", &plot)
        {
            Some(svg) => match std::fs::write(path, svg) {
                Ok(()) => eprintln!("wrote {}", path.display()),
                Err(e) => eprintln!("cannot write {}: {e}", path.display()),
            },
            None => eprintln!("nothing to plot"),
        }
    }
}
