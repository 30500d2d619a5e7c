//! `--input NAME=FILE.csv`: a supplied input from tabulated samples (columns `t` and `value`,
//! found by name in the header), through a C2 cubic spline. Every problem names the file and
//! its line.

use crate::Failure;
use dragline::{CubicSpline, SplineError};
use std::path::Path;

/// Reads `path` into a spline.
pub fn read(path: &Path) -> Result<CubicSpline, Failure> {
    let shown = path.display().to_string();
    crate::output::check_input(path, "input data", MAX_DATA_BYTES)?;
    let bytes = std::fs::read(path)
        .map_err(|e| Failure::usage(format!("error: cannot read input data `{shown}`: {e}")))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        Failure::usage(format!("{shown}:{line}: error: the file is not valid UTF-8"))
    })?;
    parse(&shown, text)
}

/// The largest field-data file read (256 MiB: about 10 million samples).
pub const MAX_DATA_BYTES: u64 = 256 << 20;

/// Lines ended by LF, CR LF or a lone CR, numbered from 1.
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut rest = text;
    let mut number = 0;
    std::iter::from_fn(move || {
        if rest.is_empty() {
            return None;
        }
        number += 1;
        let end = rest.find(['\n', '\r']).unwrap_or(rest.len());
        let line = &rest[..end];
        let skip = if rest[end..].starts_with("\r\n") { 2 } else { usize::from(end < rest.len()) };
        rest = &rest[end + skip..];
        Some((number, line))
    })
}

/// Parses CSV text; `file` names it in messages.
pub fn parse(file: &str, text: &str) -> Result<CubicSpline, Failure> {
    let err = |line: usize, msg: String| Failure::usage(format!("{file}:{line}: error: {msg}"));
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut rows =
        lines(text).map(|(i, l)| (i, l.trim())).filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((header_line, header)) = rows.next() else {
        return Err(err(1, "no data: expected a header `t,value` and samples".into()));
    };
    let names: Vec<String> = header.split(',').map(|c| c.trim().to_ascii_lowercase()).collect();
    let column = |name: &str| names.iter().position(|c| c == name);
    let (Some(ct), Some(cv)) = (column("t"), column("value")) else {
        return Err(err(
            header_line,
            format!("expected columns `t` and `value` in the header, found `{}`", header.escape_debug()),
        ));
    };
    let (mut t, mut v, mut lines) = (Vec::new(), Vec::new(), Vec::new());
    for (line, text) in rows {
        let cells: Vec<&str> = text.split(',').map(str::trim).collect();
        let cell = |k: usize, what: &str| -> Result<f64, Failure> {
            let raw = cells.get(k).ok_or_else(|| err(line, format!("missing the `{what}` column")))?;
            let shown = raw.escape_debug();
            let x: f64 = raw.parse().map_err(|_| err(line, format!("`{shown}` is not a number")))?;
            if x.is_finite() {
                Ok(x)
            } else if raw.to_ascii_lowercase().contains("inf") || raw.to_ascii_lowercase().contains("nan") {
                Err(err(line, format!("`{shown}` is not a finite number")))
            } else {
                Err(err(line, format!("`{shown}` is not a finite number (it overflows to infinity)")))
            }
        };
        t.push(cell(ct, "t")?);
        v.push(cell(cv, "value")?);
        lines.push(line);
    }
    CubicSpline::new(t, v).map_err(|e| {
        let line = match e {
            SplineError::NonFinite { row } | SplineError::NotIncreasing { row, .. } => lines[row],
            SplineError::TooFew { .. } => header_line,
        };
        err(line, spline_message(&e))
    })
}

/// A spline from samples given as arrays (a binding's `inputs`); `what` names them in messages,
/// which number the samples from 0.
pub fn from_samples(what: &str, t: Vec<f64>, v: Vec<f64>) -> Result<CubicSpline, Failure> {
    if t.len() != v.len() {
        return Err(Failure::usage(format!(
            "error: {what}: {} times and {} values: one value per time is needed",
            t.len(),
            v.len()
        )));
    }
    CubicSpline::new(t, v).map_err(|e| {
        let at = match e {
            SplineError::NonFinite { row } | SplineError::NotIncreasing { row, .. } => {
                format!(" sample {row}:")
            }
            SplineError::TooFew { .. } => String::new(),
        };
        Failure::usage(format!("error: {what}:{at} {}", spline_message(&e)))
    })
}

/// What is wrong with the samples, without where.
fn spline_message(e: &SplineError) -> String {
    match *e {
        SplineError::TooFew { count } => format!("{count} samples: at least 2 are needed"),
        SplineError::NotIncreasing { t, previous, .. } if t == previous => {
            format!("t = {} s repeats the previous sample's time", crate::args::show(t))
        }
        SplineError::NotIncreasing { t, previous, .. } => {
            format!(
                "t = {} s comes before the previous sample's t = {} s: times must increase",
                crate::args::show(t),
                crate::args::show(previous)
            )
        }
        SplineError::NonFinite { .. } => "not a finite number".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(text: &str) -> String {
        parse("q7.csv", text).unwrap_err().message
    }

    #[test]
    fn reads_samples_by_column_name() {
        let s = parse("q7.csv", "# drag rope\nvalue,t\n75,0\n73.68,1\n72.36,2\n").unwrap();
        let [v, d1, _] = s.eval(0.5);
        assert!((v - 74.34).abs() < 1e-12 && (d1 + 1.32).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_data_with_its_line() {
        assert!(message("").contains("q7.csv:1: error: no data"));
        assert!(message("time,value\n0,1\n").contains("q7.csv:1: error: expected columns `t` and `value`"));
        assert!(message("t,value\n0,1\n1,x\n").contains("q7.csv:3: error: `x` is not a number"));
        assert!(message("t,value\n0,1\n1,NaN\n").contains("q7.csv:3: error: `NaN` is not a finite number"));
        assert!(message("t,value\n0,1\n1\n").contains("q7.csv:3: error: missing the `value` column"));
        assert!(message("t,value\n0,1\n1,2\n1,3\n")
            .contains("q7.csv:4: error: t = 1 s repeats the previous sample's time"));
        assert!(message("t,value\n0,1\n2,2\n1,3\n").contains("q7.csv:4: error: t = 1 s comes before"));
        assert!(message("t,value\n0,1\n").contains("q7.csv:1: error: 1 samples: at least 2 are needed"));
    }
}
