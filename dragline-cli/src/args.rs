//! Argument values shared by the subcommands: number lists, `NAME=VALUE` pairs, model loading.

use crate::Failure;
use dragline::{Describe, Mechanism, Model};
use std::path::Path;

/// Loads a model, turning every failure into a usage error (exit 2) with `FILE:LINE:COL`.
pub fn load(path: &Path) -> Result<Model, Failure> {
    if path.is_dir() {
        return Err(Failure::usage(format!("error: `{}` is a directory, not a .loop file", path.display())));
    }
    Model::load(path).map_err(|e| Failure::usage(e.to_string()))
}

/// A finite number, or a usage error naming the flag.
pub fn number(text: &str, flag: &str) -> Result<f64, Failure> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| Failure::usage(format!("error: {flag}: `{text}` is not a number")))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Failure::usage(format!("error: {flag}: `{text}` is not a finite number")))
    }
}

/// `A,B,C` as exactly `len` finite numbers.
pub fn list(text: &str, len: usize, flag: &str, what: &str) -> Result<Vec<f64>, Failure> {
    let values: Vec<f64> = text
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| number(s, flag))
        .collect::<Result<_, _>>()?;
    if values.len() != len {
        return Err(Failure::usage(format!(
            "error: {flag} needs {len} values ({what}), found {}",
            values.len()
        )));
    }
    Ok(values)
}

/// Applies every `--set NAME=VALUE`.
pub fn apply_sets(model: &mut Model, sets: &[String]) -> Result<(), Failure> {
    for s in sets {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| Failure::usage(format!("error: --set expects NAME=VALUE, found `{s}`")))?;
        let value = number(value, "--set")?;
        model.set_param(name.trim(), value).map_err(|e| Failure::usage(format!("error: --set: {e}")))?;
    }
    Ok(())
}

/// The names of a model's coordinates, comma-separated (for messages).
pub fn coord_names(model: &Model) -> String {
    (0..model.dims().n).map(|i| model.coord_name(i)).collect::<Vec<_>>().join(", ")
}

/// Writes `text` to stdout. A closed pipe (`dragline expand f | head`) ends the output quietly;
/// any other write error is exit code 3.
pub fn print(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Failure { code: 3, message: format!("error: cannot write to stdout: {e}") }),
    }
}
