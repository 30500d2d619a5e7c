//! `dragline-family ladder|rope|curl N [-o FILE] [--force]`: writes a member of a scaling family as
//! `.loop` text, to standard output or to FILE (an existing FILE is kept unless `--force`).

use dragline_family::Family;
use std::io::Write as _;
use std::process::ExitCode;

const USAGE: &str = "usage: dragline-family ladder|rope|curl N [-o FILE] [--force]";

struct Args {
    /// `None`: the curl.
    family: Option<Family>,
    n: usize,
    out: Option<String>,
    force: bool,
}

fn parse(args: &[String]) -> Result<Args, String> {
    let mut positional = Vec::new();
    let (mut out, mut force) = (None, false);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "-o" | "--output" => out = Some(it.next().ok_or("`-o` needs a file name")?.clone()),
            "--force" | "-f" => force = true,
            "-h" | "--help" => return Err(String::new()),
            s if s.starts_with('-') && s.parse::<i64>().is_err() => {
                return Err(format!("unknown option `{s}`"))
            }
            _ => positional.push(a.clone()),
        }
    }
    let [family, n] = positional.as_slice() else {
        return Err(format!("expected a family and N, found {} arguments", positional.len()));
    };
    let family = match family.as_str() {
        "curl" => None,
        name => {
            Some(Family::from_name(name).ok_or(format!("unknown family `{name}` (ladder, rope or curl)"))?)
        }
    };
    let n = n.parse::<usize>().map_err(|_| format!("N must be a positive integer, found `{n}`"))?;
    Ok(Args { family, n, out, force })
}

fn run(args: &Args) -> Result<(), String> {
    let text = match args.family {
        Some(f) => f.source(args.n),
        None => dragline_family::curl(args.n, (0.5, 0.5)),
    }
    .map_err(|e| e.to_string())?;
    match &args.out {
        None => std::io::stdout().write_all(text.as_bytes()).map_err(|e| format!("cannot write: {e}")),
        Some(path) => {
            let mut open = std::fs::OpenOptions::new();
            open.write(true);
            if args.force {
                open.create(true).truncate(true);
            } else {
                open.create_new(true);
            }
            let mut file = open.open(path).map_err(|e| match e.kind() {
                std::io::ErrorKind::AlreadyExists => format!("`{path}` exists (use --force to overwrite it)"),
                _ => format!("cannot create `{path}`: {e}"),
            })?;
            file.write_all(text.as_bytes()).map_err(|e| format!("cannot write `{path}`: {e}"))
        }
    }
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let args = match parse(&argv) {
        Ok(a) => a,
        Err(why) if why.is_empty() => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(why) => {
            eprintln!("error: {why}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(why) => {
            eprintln!("error: {why}");
            ExitCode::FAILURE
        }
    }
}
