//! The lexer: `.loop` source text to [`Token`]s.
//!
//! The language is line oriented, so line breaks are tokens ([`TokenKind::Newline`]), but only
//! where a statement can end: a line break inside parentheses, or after a token that needs a
//! right-hand side (an operator, `,`, `=`, `:`, `(`, ...), continues the statement on the next
//! line. Repeated line breaks collapse into one token.
//!
//! One refinement keeps error recovery line by line: a line that starts with a statement keyword
//! (`param`, `point`, ...) always starts a new statement, even after an unclosed `(` or a trailing
//! operator. Keywords cannot occur inside an expression, so this never changes a valid file; it
//! only stops one unclosed parenthesis from swallowing the rest of the file.
//!
//! The lexer never fails: what it cannot read becomes a [`TokenKind::Error`] token (already
//! reported), so the parser can skip that statement without a second message.

use crate::syntax::diag::Diagnostic;
use crate::syntax::span::Span;

/// Reserved words: they start statements or separate their parts, and cannot be names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Keyword {
    /// `mechanism`
    Mechanism,
    /// `param`
    Param,
    /// `let`
    Let,
    /// `coord`
    Coord,
    /// `input`
    Input,
    /// `frame`
    Frame,
    /// `point`
    Point,
    /// `loop`
    Loop,
    /// `constraint`
    Constraint,
    /// `bound`
    Bound,
    /// `output`
    Output,
    /// `equilibrium`
    Equilibrium,
    /// `in` (a coordinate's range, a point's frame)
    In,
    /// `supplied` (an input given at run time)
    Supplied,
    /// `minimize`
    Minimize,
    /// `maximize`
    Maximize,
}

/// Every keyword with its spelling.
const KEYWORDS: [(&str, Keyword); 16] = [
    ("mechanism", Keyword::Mechanism),
    ("param", Keyword::Param),
    ("let", Keyword::Let),
    ("coord", Keyword::Coord),
    ("input", Keyword::Input),
    ("frame", Keyword::Frame),
    ("point", Keyword::Point),
    ("loop", Keyword::Loop),
    ("constraint", Keyword::Constraint),
    ("bound", Keyword::Bound),
    ("output", Keyword::Output),
    ("equilibrium", Keyword::Equilibrium),
    ("in", Keyword::In),
    ("supplied", Keyword::Supplied),
    ("minimize", Keyword::Minimize),
    ("maximize", Keyword::Maximize),
];

impl Keyword {
    /// The keyword spelled `word`, if it is one.
    pub fn lookup(word: &str) -> Option<Keyword> {
        KEYWORDS.iter().find(|(s, _)| *s == word).map(|&(_, k)| k)
    }

    /// How the keyword is spelled.
    pub fn as_str(self) -> &'static str {
        KEYWORDS.iter().find(|(_, k)| *k == self).map_or("", |&(s, _)| s)
    }

    /// True for the keywords that begin a statement (all but `in`, `supplied`, `minimize`,
    /// `maximize`).
    pub fn starts_statement(self) -> bool {
        !matches!(self, Keyword::In | Keyword::Supplied | Keyword::Minimize | Keyword::Maximize)
    }
}

/// What a token is.
#[derive(Clone, Debug, PartialEq)]
pub enum TokenKind {
    /// A name: `[A-Za-z_][A-Za-z0-9_]*`, not a keyword.
    Ident(String),
    /// A reserved word.
    Keyword(Keyword),
    /// A number literal; infinite if it overflows (the checker reports that).
    Number(f64),
    /// A string literal's contents, without the quotes.
    Str(String),
    /// `+`
    Plus,
    /// `-`
    Minus,
    /// `*`
    Star,
    /// `/`
    Slash,
    /// `^`
    Caret,
    /// `(`
    LParen,
    /// `)`
    RParen,
    /// `,`
    Comma,
    /// `:`
    Colon,
    /// `=`
    Eq,
    /// `==`
    EqEq,
    /// `<=`
    Le,
    /// `>=`
    Ge,
    /// `<`
    Lt,
    /// `>`
    Gt,
    /// `..`
    DotDot,
    /// The end of a statement's line.
    Newline,
    /// The end of the source; always the last token. Its span is empty: at the end of the text,
    /// or, if the text ends in the middle of a statement, at the end of that statement's line.
    Eof,
    /// Text the lexer could not read; it has already been reported.
    Error,
}

impl TokenKind {
    /// True if a line break after this token continues the statement: the token needs
    /// something after it.
    fn continues_line(&self) -> bool {
        use TokenKind::*;
        matches!(
            self,
            Plus | Minus
                | Star
                | Slash
                | Caret
                | Comma
                | Eq
                | EqEq
                | Le
                | Ge
                | Lt
                | Gt
                | DotDot
                | Colon
                | LParen
        )
    }

    /// The token as named in a message, e.g. "`+`", "keyword `in`", "end of line".
    pub fn describe(&self) -> String {
        use TokenKind::*;
        let punct = match self {
            Ident(name) => return format!("`{name}`"),
            Keyword(k) => return format!("keyword `{}`", k.as_str()),
            Number(v) => return format!("`{v}`"),
            Str(_) => return "a string".to_string(),
            Newline => return "end of line".to_string(),
            Eof => return "end of file".to_string(),
            Error => return "an invalid token".to_string(),
            Plus => "+",
            Minus => "-",
            Star => "*",
            Slash => "/",
            Caret => "^",
            LParen => "(",
            RParen => ")",
            Comma => ",",
            Colon => ":",
            Eq => "=",
            EqEq => "==",
            Le => "<=",
            Ge => ">=",
            Lt => "<",
            Gt => ">",
            DotDot => "..",
        };
        format!("`{punct}`")
    }
}

/// A token and where it is written.
#[derive(Clone, Debug, PartialEq)]
pub struct Token {
    /// What it is.
    pub kind: TokenKind,
    /// Its text in the source (for `Newline`, the line break; for `Eof`, empty).
    pub span: Span,
}

impl Token {
    /// The token as named in a message; names and numbers are quoted as written in `src`.
    pub fn describe(&self, src: &str) -> String {
        match &self.kind {
            TokenKind::Ident(_) | TokenKind::Number(_) => match src.get(self.span.start..self.span.end) {
                Some(text) => format!("`{text}`"),
                None => self.kind.describe(),
            },
            kind => kind.describe(),
        }
    }
}

/// Splits `src` into tokens, ending with [`TokenKind::Eof`]. Errors (unexpected characters,
/// unterminated strings, unmatched `)`) are returned alongside; the tokens are always complete.
pub fn lex(src: &str) -> (Vec<Token>, Vec<Diagnostic>) {
    let mut lexer =
        Lexer { src, pos: 0, tokens: Vec::new(), diags: Vec::new(), depth: 0, pending_newline: None };
    lexer.run();
    (lexer.tokens, lexer.diags)
}

struct Lexer<'a> {
    src: &'a str,
    /// Byte offset of the next character; always on a character boundary.
    pos: usize,
    tokens: Vec<Token>,
    diags: Vec<Diagnostic>,
    /// Open parentheses.
    depth: usize,
    /// The first line break since the last token: whether it ends a statement depends on the
    /// token that follows, so the decision waits for it.
    pending_newline: Option<Span>,
}

impl Lexer<'_> {
    fn run(&mut self) {
        // A byte-order mark is not part of the text.
        if self.src.starts_with('\u{feff}') {
            self.pos = '\u{feff}'.len_utf8();
        }
        while let Some(c) = self.peek_char() {
            let start = self.pos;
            match c {
                ' ' | '\t' | '\r' => self.pos += 1,
                '\n' => {
                    self.pending_newline.get_or_insert(Span::new(start, start + 1));
                    self.pos += 1;
                }
                '#' => self.skip_comment(),
                _ => {
                    let kind = self.token(c);
                    self.push(kind, Span::new(start, self.pos));
                }
            }
        }
        // A file that ends inside a statement (after `+`, inside `(`) ends, for messages, where
        // that statement's line does, not after trailing blank lines.
        let end = match (self.pending_newline, self.tokens.last()) {
            (Some(newline), Some(last)) if self.depth > 0 || last.kind.continues_line() => newline.start,
            _ => self.src.len(),
        };
        self.push(TokenKind::Eof, Span::new(end, end));
    }

    /// Adds a token, preceded by a `Newline` if a line break before it ends the statement.
    fn push(&mut self, mut kind: TokenKind, span: Span) {
        if let Some(newline) = self.pending_newline.take() {
            if self.ends_statement(&kind) {
                self.depth = 0;
                self.tokens.push(Token { kind: TokenKind::Newline, span: newline });
            }
        }
        match kind {
            TokenKind::LParen => self.depth += 1,
            TokenKind::RParen if self.depth == 0 => {
                self.error(span, "unmatched `)`");
                kind = TokenKind::Error;
            }
            TokenKind::RParen => self.depth -= 1,
            _ => {}
        }
        self.tokens.push(Token { kind, span });
    }

    /// Whether a line break before `next` ends the statement.
    fn ends_statement(&self, next: &TokenKind) -> bool {
        let Some(prev) = self.tokens.last() else {
            return false; // nothing to end at the start of the file
        };
        if prev.kind == TokenKind::Newline {
            return false;
        }
        if matches!(next, TokenKind::Keyword(k) if k.starts_statement()) {
            return true;
        }
        self.depth == 0 && !prev.kind.continues_line()
    }

    /// Lexes one token starting with `c` (not whitespace, a line break or a comment).
    fn token(&mut self, c: char) -> TokenKind {
        use TokenKind::*;
        let next = self.byte_at(1);
        let (kind, len) = match c {
            '0'..='9' => return self.number(),
            '.' if next.is_some_and(|b| b.is_ascii_digit()) => return self.number(),
            'a'..='z' | 'A'..='Z' | '_' => return self.word(),
            '"' => return self.string(),
            '.' if next == Some(b'.') => (DotDot, 2),
            '=' if next == Some(b'=') => (EqEq, 2),
            '<' if next == Some(b'=') => (Le, 2),
            '>' if next == Some(b'=') => (Ge, 2),
            '=' => (Eq, 1),
            '<' => (Lt, 1),
            '>' => (Gt, 1),
            '+' => (Plus, 1),
            '-' => (Minus, 1),
            '*' => (Star, 1),
            '/' => (Slash, 1),
            '^' => (Caret, 1),
            '(' => (LParen, 1),
            ')' => (RParen, 1),
            ',' => (Comma, 1),
            ':' => (Colon, 1),
            _ => {
                let start = self.pos;
                self.pos += c.len_utf8();
                let shown = if c.is_control() || c.is_whitespace() {
                    format!("U+{:04X}", u32::from(c))
                } else {
                    format!("`{c}`")
                };
                self.error(Span::new(start, self.pos), format!("unexpected character {shown}"));
                return Error;
            }
        };
        self.pos += len;
        kind
    }

    /// `12`, `1.5`, `.5`, `1e-3`, `2.5E+4`. A `.` followed by `.` is a range, not a decimal
    /// point; an `e` not followed by digits is not an exponent.
    fn number(&mut self) -> TokenKind {
        let start = self.pos;
        self.skip_digits();
        if self.byte_at(0) == Some(b'.') && self.byte_at(1) != Some(b'.') {
            self.pos += 1;
            self.skip_digits();
        }
        if matches!(self.byte_at(0), Some(b'e' | b'E')) {
            let sign = usize::from(matches!(self.byte_at(1), Some(b'+' | b'-')));
            if self.byte_at(1 + sign).is_some_and(|b| b.is_ascii_digit()) {
                self.pos += 1 + sign;
                self.skip_digits();
            }
        }
        let text = self.src.get(start..self.pos).unwrap_or("");
        match text.parse::<f64>() {
            Ok(value) => TokenKind::Number(value),
            Err(_) => {
                // Unreachable for the shapes accepted above, but never worth a panic.
                self.error(Span::new(start, self.pos), "invalid number");
                TokenKind::Error
            }
        }
    }

    fn skip_digits(&mut self) {
        while self.byte_at(0).is_some_and(|b| b.is_ascii_digit()) {
            self.pos += 1;
        }
    }

    /// A name or a keyword.
    fn word(&mut self) -> TokenKind {
        let start = self.pos;
        while self.byte_at(0).is_some_and(|b| b.is_ascii_alphanumeric() || b == b'_') {
            self.pos += 1;
        }
        let word = self.src.get(start..self.pos).unwrap_or("");
        match Keyword::lookup(word) {
            Some(k) => TokenKind::Keyword(k),
            None => TokenKind::Ident(word.to_string()),
        }
    }

    /// `"..."` on one line. Unterminated, the string runs to the end of the line (reported).
    fn string(&mut self) -> TokenKind {
        let start = self.pos;
        let rest = self.src.get(start + 1..).unwrap_or("");
        let stop = rest.find(['"', '\n']).unwrap_or(rest.len());
        let contents = rest.get(..stop).unwrap_or("");
        if rest.as_bytes().get(stop) == Some(&b'"') {
            self.pos = start + 1 + stop + 1;
            return TokenKind::Str(contents.to_string());
        }
        let contents = contents.trim_end_matches('\r');
        self.pos = start + 1 + stop;
        self.error(
            Span::new(start, start + 1 + contents.len()),
            "unterminated string: expected `\"` before the end of the line",
        );
        TokenKind::Str(contents.to_string())
    }

    /// From `#` to the end of the line (the line break itself still counts).
    fn skip_comment(&mut self) {
        let rest = self.src.get(self.pos..).unwrap_or("");
        self.pos += rest.find('\n').unwrap_or(rest.len());
    }

    fn peek_char(&self) -> Option<char> {
        self.src.get(self.pos..)?.chars().next()
    }

    fn byte_at(&self, ahead: usize) -> Option<u8> {
        self.src.as_bytes().get(self.pos + ahead).copied()
    }

    fn error(&mut self, span: Span, message: impl Into<String>) {
        self.diags.push(Diagnostic::error(span, message));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use TokenKind::*;

    fn kinds(src: &str) -> Vec<TokenKind> {
        let (tokens, diags) = lex(src);
        assert!(diags.is_empty(), "{src:?}: {diags:?}");
        tokens.into_iter().map(|t| t.kind).collect()
    }

    fn ident(name: &str) -> TokenKind {
        Ident(name.to_string())
    }

    #[test]
    fn numbers_in_every_form() {
        assert_eq!(
            kinds("12 1.5 .5 1e-3 2.5E+4 7."),
            [Number(12.0), Number(1.5), Number(0.5), Number(1e-3), Number(2.5e4), Number(7.0), Eof]
        );
    }

    #[test]
    fn a_range_is_not_a_decimal_point() {
        assert_eq!(kinds("1..2"), [Number(1.0), DotDot, Number(2.0), Eof]);
        assert_eq!(kinds("-pi .. .5"), [Minus, ident("pi"), DotDot, Number(0.5), Eof]);
    }

    #[test]
    fn overflowing_numbers_are_infinite() {
        assert_eq!(kinds("1e400"), [Number(f64::INFINITY), Eof]);
    }

    #[test]
    fn an_e_without_digits_is_not_an_exponent() {
        assert_eq!(kinds("2e"), [Number(2.0), ident("e"), Eof]);
        assert_eq!(kinds("32deg"), [Number(32.0), ident("deg"), Eof]);
    }

    #[test]
    fn keywords_and_names() {
        assert_eq!(
            kinds("param t in deg _x9"),
            [
                Keyword(super::Keyword::Param),
                ident("t"),
                Keyword(super::Keyword::In),
                ident("deg"),
                ident("_x9"),
                Eof
            ]
        );
    }

    #[test]
    fn operators_and_comparisons() {
        assert_eq!(
            kinds("+-*/^(),:= == <= >= < > .."),
            [
                Plus, Minus, Star, Slash, Caret, LParen, RParen, Comma, Colon, Eq, EqEq, Le, Ge, Lt, Gt,
                DotDot, Eof
            ]
        );
    }

    #[test]
    fn strings_and_comments() {
        assert_eq!(
            kinds("mechanism m \"a # b\" # note\n"),
            [Keyword(super::Keyword::Mechanism), ident("m"), Str("a # b".to_string()), Newline, Eof]
        );
    }

    #[test]
    fn newlines_end_statements_and_collapse() {
        assert_eq!(kinds("\n\na\n\n# c\n\r\nb\n"), [ident("a"), Newline, ident("b"), Newline, Eof]);
    }

    #[test]
    fn lines_continue_after_operators_and_inside_parentheses() {
        assert_eq!(kinds("a +\n b"), [ident("a"), Plus, ident("b"), Eof]);
        assert_eq!(
            kinds("f(a\n, b\n)\nc"),
            [ident("f"), LParen, ident("a"), Comma, ident("b"), RParen, Newline, ident("c"), Eof]
        );
        assert_eq!(kinds("a = # why\n 1"), [ident("a"), Eq, Number(1.0), Eof]);
    }

    #[test]
    fn a_statement_keyword_always_starts_a_new_line() {
        assert_eq!(
            kinds("a = (1 +\nparam"),
            [ident("a"), Eq, LParen, Number(1.0), Plus, Newline, Keyword(super::Keyword::Param), Eof]
        );
        // `minimize` may follow a label on the next line.
        assert_eq!(kinds("e:\nminimize"), [ident("e"), Colon, Keyword(super::Keyword::Minimize), Eof]);
    }

    #[test]
    fn errors_are_reported_and_become_error_tokens() {
        let (tokens, diags) = lex("a $ é )\n\"open\r\n");
        let kinds: Vec<_> = tokens.iter().map(|t| t.kind.clone()).collect();
        assert_eq!(kinds, [ident("a"), Error, Error, Error, Newline, Str("open".to_string()), Newline, Eof]);
        let messages: Vec<_> = diags.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(
            messages,
            [
                "unexpected character `$`",
                "unexpected character `é`",
                "unmatched `)`",
                "unterminated string: expected `\"` before the end of the line"
            ]
        );
        assert_eq!(diags[1].span, Span::new(4, 6));
        assert_eq!(diags[3].span, Span::new(9, 14));
    }

    #[test]
    fn control_characters_are_shown_by_code() {
        let (_, diags) = lex("\u{0}");
        assert_eq!(diags[0].message, "unexpected character U+0000");
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        assert_eq!(kinds("\u{feff}a"), [ident("a"), Eof]);
    }

    #[test]
    fn spans_cover_the_token_text() {
        let (tokens, _) = lex("ab <= 1.5\n");
        let spans: Vec<_> = tokens.iter().map(|t| (t.span.start, t.span.end)).collect();
        assert_eq!(spans, [(0, 2), (3, 5), (6, 9), (9, 10), (10, 10)]);
        // A file ending inside a statement ends where that statement's line does.
        let (tokens, _) = lex("a +\n\n# c\n");
        assert_eq!(tokens.last().map(|t| t.span), Some(Span::new(3, 3)));
    }
}
