//! Argument values shared by the subcommands: number lists, `NAME=VALUE` pairs, model loading.

use crate::Failure;
use dragline::{Describe, LoadError, Mechanism, Model};
use std::path::Path;

/// Loads a model, turning every failure into a usage error (exit 2) with `FILE:LINE:COL`.
pub fn load(path: &Path) -> Result<Model, Failure> {
    load_model(path).map_err(|e| match e {
        LoadFailure::File(f) => f,
        LoadFailure::Model { error, .. } => Failure::usage(error.to_string()),
    })
}

/// Why [`load_model`] failed.
#[derive(Debug)]
pub enum LoadFailure {
    /// The file's own problem (a directory, not a regular file, too large, unreadable).
    File(Failure),
    /// The model's errors, with the text they were found in (for their lines and columns).
    Model {
        /// The errors.
        error: LoadError,
        /// The text as compiled.
        source: String,
    },
}

/// Loads a model, keeping the model's errors apart from the file's (see [`LoadFailure`]).
pub fn load_model(path: &Path) -> Result<Model, LoadFailure> {
    if path.is_dir() {
        return Err(LoadFailure::File(Failure::usage(format!(
            "error: `{}` is a directory, not a .loop file",
            path.display()
        ))));
    }
    crate::output::check_input(path, "a .loop model file", MAX_MODEL_BYTES).map_err(LoadFailure::File)?;
    let bytes = std::fs::read(path).map_err(|e| {
        LoadFailure::File(Failure::usage(format!("error: cannot read `{}`: {e}", path.display())))
    })?;
    let (result, source) = match std::str::from_utf8(&bytes) {
        Ok(text) if text.contains('\r') => {
            let text = lone_cr_as_lf(text);
            (Model::from_source(&path.display().to_string(), &text), text)
        }
        Ok(text) => (Model::load(path), text.to_string()),
        Err(_) => (Model::load(path), String::from_utf8_lossy(&bytes).into_owned()),
    };
    result.map_err(|error| LoadFailure::Model { error, source })
}

/// Lone CR line ends (old Mac) read as LF: one byte for one, so columns stay.
pub fn lone_cr_as_lf(text: &str) -> String {
    let mut chars = text.chars().peekable();
    let mut out = String::with_capacity(text.len());
    while let Some(c) = chars.next() {
        out.push(if c == '\r' && chars.peek() != Some(&'\n') { '\n' } else { c });
    }
    out
}

/// The largest `.loop` file read (16 MiB; the shipped models have a few kB).
pub const MAX_MODEL_BYTES: u64 = 16 << 20;

/// A number as people read it: plain where that is short (`0.25`, `1500`), else in
/// exponent form (`1e300`, `5e-324`), never hundreds of digits.
pub fn show(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A finite number, or a usage error naming the flag.
pub fn number(text: &str, flag: &str) -> Result<f64, Failure> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| Failure::usage(format!("error: {flag}: `{}` is not a number", text.escape_debug())))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Failure::usage(format!("error: {flag}: `{}` is not a finite number", text.escape_debug())))
    }
}

/// `A,B,C` as exactly `len` finite numbers.
pub fn list(text: &str, len: usize, flag: &str, what: &str) -> Result<Vec<f64>, Failure> {
    let values: Vec<f64> = if len == 0 && text.trim().is_empty() {
        Vec::new()
    } else {
        text.split(',')
            .enumerate()
            .map(|(k, s)| {
                if s.trim().is_empty() {
                    Err(Failure::usage(format!("error: {flag}: value {} of `{text}` is empty", k + 1)))
                } else {
                    number(s, flag)
                }
            })
            .collect::<Result<_, _>>()?
    };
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
