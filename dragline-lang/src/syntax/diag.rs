//! Diagnostics: every error and warning carries a span; all are collected, then rendered as
//! `FILE:LINE:COL: error: message` with the source line and a caret.

use crate::syntax::span::{line_col, line_text, Span};
use std::fmt::Write as _;

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// The model cannot be built.
    Error,
    /// The model builds, but something looks wrong (unused names, more equations than unknowns).
    Warning,
}

/// One message about one place in the source.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// Where.
    pub span: Span,
    /// What is wrong (or what was expected), lower case, no trailing period.
    pub message: String,
}

impl Diagnostic {
    /// An error at `span`.
    pub fn error(span: Span, message: impl Into<String>) -> Self {
        Diagnostic { severity: Severity::Error, span, message: message.into() }
    }

    /// A warning at `span`.
    pub fn warning(span: Span, message: impl Into<String>) -> Self {
        Diagnostic { severity: Severity::Warning, span, message: message.into() }
    }

    /// 1-based (line, column) of the start of the span in `src`.
    pub fn line_col(&self, src: &str) -> (usize, usize) {
        line_col(src, self.span.start)
    }

    /// `FILE:LINE:COL: error: message`, the source line, and a caret under the span.
    pub fn render(&self, file: &str, src: &str) -> String {
        let (line, col) = self.line_col(src);
        let kind = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        let text = line_text(src, self.span.start);
        let gutter = line.to_string().len();
        let width = {
            let end = self.span.end.max(self.span.start + 1);
            let (end_line, end_col) = line_col(src, end);
            if end_line == line && end_col > col {
                end_col - col
            } else {
                1
            }
        };
        let mut out = String::new();
        let _ = writeln!(out, "{file}:{line}:{col}: {kind}: {}", self.message);
        let _ = writeln!(out, "{:gutter$} |", "");
        let _ = writeln!(out, "{line} | {text}");
        let pad: String = text.chars().take(col - 1).map(|c| if c == '\t' { '\t' } else { ' ' }).collect();
        let _ = write!(out, "{:gutter$} | {pad}{}", "", "^".repeat(width));
        out
    }
}

/// Renders every diagnostic, separated by blank lines.
pub fn render_all(diags: &[Diagnostic], file: &str, src: &str) -> String {
    diags.iter().map(|d| d.render(file, src)).collect::<Vec<_>>().join("\n\n")
}

/// True if any diagnostic is an error.
pub fn has_errors(diags: &[Diagnostic]) -> bool {
    diags.iter().any(|d| d.severity == Severity::Error)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_file_line_col_and_caret() {
        let src = "param a = 1\nparam b = zz + 1\n";
        let d = Diagnostic::error(Span::new(22, 24), "unknown name `zz`");
        let text = d.render("m.loop", src);
        assert_eq!(
            text,
            "m.loop:2:11: error: unknown name `zz`\n  |\n2 | param b = zz + 1\n  |           ^^"
        );
    }
}
