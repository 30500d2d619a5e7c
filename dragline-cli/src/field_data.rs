//! `--input NAME=FILE.csv`: a supplied input from tabulated samples (columns `t` and `value`,
//! found by name in the header), through a C2 cubic spline. Every problem names the file and
//! its line.

use crate::Failure;
use dragline::{CubicSpline, SplineError};
use std::path::Path;

/// Reads `path` into a spline.
pub fn read(path: &Path) -> Result<CubicSpline, Failure> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::usage(format!("error: cannot read input data `{shown}`: {e}")))?;
    parse(&shown, &text)
}

/// Parses CSV text; `file` names it in messages.
pub fn parse(file: &str, text: &str) -> Result<CubicSpline, Failure> {
    let err = |line: usize, msg: String| Failure::usage(format!("{file}:{line}: error: {msg}"));
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((header_line, header)) = rows.next() else {
        return Err(err(1, "no data: expected a header `t,value` and samples".into()));
    };
    let names: Vec<String> = header.split(',').map(|c| c.trim().to_ascii_lowercase()).collect();
    let column = |name: &str| names.iter().position(|c| c == name);
    let (Some(ct), Some(cv)) = (column("t"), column("value")) else {
        return Err(err(
            header_line,
            format!("expected columns `t` and `value` in the header, found `{header}`"),
        ));
    };
    let (mut t, mut v, mut lines) = (Vec::new(), Vec::new(), Vec::new());
    for (line, text) in rows {
        let cells: Vec<&str> = text.split(',').map(str::trim).collect();
        let cell = |k: usize, what: &str| -> Result<f64, Failure> {
            let raw = cells.get(k).ok_or_else(|| err(line, format!("missing the `{what}` column")))?;
            let x: f64 = raw.parse().map_err(|_| err(line, format!("`{raw}` is not a number")))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(err(line, format!("`{raw}` is not a finite number")))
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
        let msg = match e {
            SplineError::TooFew { count } => format!("{count} samples: at least 2 are needed"),
            SplineError::NotIncreasing { t, previous, .. } if t == previous => {
                format!("t = {t} repeats the previous sample's time")
            }
            SplineError::NotIncreasing { t, previous, .. } => {
                format!("t = {t} comes before the previous sample's t = {previous}: times must increase")
            }
            SplineError::NonFinite { .. } => "not a finite number".to_string(),
        };
        err(line, msg)
    })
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
            .contains("q7.csv:4: error: t = 1 repeats the previous sample's time"));
        assert!(message("t,value\n0,1\n2,2\n1,3\n").contains("q7.csv:4: error: t = 1 comes before"));
        assert!(message("t,value\n0,1\n").contains("q7.csv:1: error: 1 samples: at least 2 are needed"));
    }
}
