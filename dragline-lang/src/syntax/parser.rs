//! The parser: tokens to the syntax tree ([`ast::File`]), collecting every error.
//!
//! Statements are parsed by recursive descent, one function each. After an error the rest of the
//! line is skipped and parsing resumes at the next statement, so one run reports every mistake in
//! the file.
//!
//! Expressions use operator precedence with explicit stacks (shunting-yard), lowest first:
//! `+ -`, `* /`, unary `-` (`-x^2` is `-(x^2)`), `^` (right associative, its exponent may be
//! negated: `a^-2`), postfix `deg`, primaries (numbers, names, calls, parentheses, tuples).
//! Being iterative, the parser's stack use does not grow with the input. Two limits protect the
//! later passes that walk the tree recursively: expressions nest at most [`MAX_NESTING`] levels
//! (parentheses, unary minus, `^`, call arguments), and no syntax tree is more than
//! [`MAX_HEIGHT`] nodes deep (a long sum builds a deep left-leaning tree without nesting).

use crate::syntax::ast::{self, BinOp, CmpOp, Expr, ExprKind, Ident, InputDef, Item, ItemKind};
use crate::syntax::diag::Diagnostic;
use crate::syntax::lexer::{lex, Keyword, Token, TokenKind};
use crate::syntax::span::Span;

mod dynamics;

/// How deeply expressions may nest: parentheses, unary minus, `^` exponents and call arguments
/// each count one level.
pub const MAX_NESTING: usize = 200;

/// The greatest depth of an expression's syntax tree (a sum of 500 terms is 500 deep).
pub const MAX_HEIGHT: usize = 500;

/// Parses a whole file. Returns the statements that parsed and every error (lexical and
/// syntactic, in source order); a statement with an error is left out.
pub fn parse(src: &str) -> (ast::File, Vec<Diagnostic>) {
    let (tokens, mut diags) = lex(src);
    let mut parser = Parser::new(src, tokens);
    let file = parser.file();
    diags.append(&mut parser.diags);
    diags.sort_by_key(|d| d.span.start);
    (file, diags)
}

/// Checks that a file's bytes are UTF-8. The error's span is the first invalid byte (an offset
/// into `bytes`).
pub fn decode(bytes: &[u8]) -> Result<&str, Diagnostic> {
    std::str::from_utf8(bytes).map_err(|e| {
        let start = e.valid_up_to();
        let len = e.error_len().unwrap_or(bytes.len() - start);
        Diagnostic::error(Span::new(start, start + len), "file is not valid UTF-8")
    })
}

/// Parses one expression alone (line breaks around it are allowed).
pub fn parse_expr(src: &str) -> Result<Expr, Vec<Diagnostic>> {
    let (tokens, mut diags) = lex(src);
    let mut parser = Parser::new(src, tokens);
    parser.skip_newlines();
    let result = parser.expr();
    if result.is_ok() {
        parser.skip_newlines();
        if !parser.at(&TokenKind::Eof) {
            parser.fail("end of input after the expression");
        }
    }
    diags.append(&mut parser.diags);
    diags.sort_by_key(|d| d.span.start);
    match result {
        Ok(expr) if diags.is_empty() => Ok(expr),
        _ if diags.is_empty() => {
            Err(vec![Diagnostic::error(Span::new(0, src.len()), "expected an expression")])
        }
        _ => Err(diags),
    }
}

/// Marks a failure whose diagnostic has already been recorded.
struct Reported;

type PResult<T> = Result<T, Reported>;

/// An expression under construction, with the depth of its tree.
struct Parsed {
    expr: Expr,
    height: usize,
}

impl Parsed {
    fn leaf(kind: ExprKind, span: Span) -> Parsed {
        Parsed { expr: Expr { kind, span }, height: 1 }
    }
}

/// Precedence of the binary operators; unary minus sits between `* /` and `^`.
fn precedence(op: BinOp) -> u8 {
    match op {
        BinOp::Add | BinOp::Sub => 1,
        BinOp::Mul | BinOp::Div => 2,
        BinOp::Pow => 4,
    }
}

/// Unary minus: `-a*b` is `(-a)*b`, `-a^b` is `-(a^b)`.
const NEG_PRECEDENCE: u8 = 3;

/// A construct waiting for operands while an expression is parsed.
enum Pending {
    /// A unary `-`.
    Neg(Span),
    /// A binary operator; its left operand is on the operand stack.
    Binary(BinOp, Span),
    /// An open `(`: of a call (with the function's name) or of a group or tuple. `base` is
    /// the operand stack's length at the `(`: the items above it are inside.
    Open { call: Option<Ident>, open: Span, base: usize },
}

/// The state of one expression being parsed.
#[derive(Default)]
struct Stacks {
    operands: Vec<Parsed>,
    pending: Vec<Pending>,
    /// Nesting levels open now (unary minus, `^`, parentheses, calls).
    nesting: usize,
}

struct Parser<'a> {
    src: &'a str,
    tokens: Vec<Token>,
    /// Index of the current token.
    pos: usize,
    /// End of the last consumed token (where a statement's span ends).
    prev_end: usize,
    /// Returned when `pos` runs past the tokens, so peeking never fails.
    eof: Token,
    diags: Vec<Diagnostic>,
}

impl<'a> Parser<'a> {
    fn new(src: &'a str, tokens: Vec<Token>) -> Self {
        Parser {
            src,
            tokens,
            pos: 0,
            prev_end: 0,
            eof: Token { kind: TokenKind::Eof, span: Span::new(src.len(), src.len()) },
            diags: Vec::new(),
        }
    }

    // ---- statements ----

    fn file(&mut self) -> ast::File {
        let mut items = Vec::new();
        loop {
            self.skip_newlines();
            if self.at(&TokenKind::Eof) {
                break;
            }
            if let Ok(item) = self.statement() {
                items.push(item);
            }
            // After an error, or after extra tokens, resume at the next line.
            self.skip_line();
        }
        ast::File { items }
    }

    /// One statement, including the check that nothing follows it on the line.
    fn statement(&mut self) -> PResult<Item> {
        const EXPECTED: &str = "a statement (`param`, `coord`, `input`, `point`, `loop`, `constraint`, ...)";
        let start = self.peek().span.start;
        if let Some(body) = self.dynamic_statement() {
            return self.finish_dynamic(start, body);
        }
        let TokenKind::Keyword(keyword) = self.peek().kind else {
            return Err(self.fail(EXPECTED));
        };
        let body: fn(&mut Self) -> PResult<ItemKind> = match keyword {
            Keyword::Mechanism => Self::mechanism,
            Keyword::Param => Self::param,
            Keyword::Let => Self::let_binding,
            Keyword::Coord => Self::coord,
            Keyword::Input => Self::input,
            Keyword::Frame => Self::frame,
            Keyword::Point => Self::point,
            Keyword::Loop => Self::loop_closure,
            Keyword::Constraint => Self::constraint,
            Keyword::Bound => Self::bound,
            Keyword::Output => Self::output,
            Keyword::Equilibrium => Self::equilibrium,
            Keyword::In | Keyword::Supplied | Keyword::Minimize | Keyword::Maximize => {
                return Err(self.fail(EXPECTED))
            }
        };
        self.bump();
        let kind = body(self)?;
        let span = Span::new(start, self.prev_end);
        if !self.at_line_end() {
            let expected = format!("end of line after the `{}` statement", keyword.as_str());
            return Err(self.fail(&expected));
        }
        Ok(Item { kind, span })
    }

    /// `mechanism NAME ["description"]`
    fn mechanism(&mut self) -> PResult<ItemKind> {
        let name = self.name("the mechanism name after `mechanism`")?;
        let description = match &self.peek().kind {
            TokenKind::Str(text) => {
                let text = text.clone();
                self.bump();
                Some(text)
            }
            _ => None,
        };
        Ok(ItemKind::Mechanism { name, description })
    }

    /// `param NAME = EXPR`
    fn param(&mut self) -> PResult<ItemKind> {
        let (name, value) = self.definition("a parameter name after `param`", "the parameter name")?;
        Ok(ItemKind::Param { name, value })
    }

    /// `let NAME = EXPR`
    fn let_binding(&mut self) -> PResult<ItemKind> {
        let (name, value) = self.definition("a name after `let`", "the name")?;
        Ok(ItemKind::Let { name, value })
    }

    /// `frame NAME = TRANSFORM`
    fn frame(&mut self) -> PResult<ItemKind> {
        let (name, transform) = self.definition("a frame name after `frame`", "the frame name")?;
        Ok(ItemKind::Frame { name, transform })
    }

    /// `output NAME = EXPR`
    fn output(&mut self) -> PResult<ItemKind> {
        let (name, value) = self.definition("an output name after `output`", "the output name")?;
        Ok(ItemKind::Output { name, value })
    }

    /// `NAME = EXPR`, the shape of `param`, `let`, `frame` and `output`.
    fn definition(&mut self, expected_name: &str, the_name: &str) -> PResult<(Ident, Expr)> {
        let name = self.name(expected_name)?;
        self.expect(&TokenKind::Eq, &format!("`=` after {the_name}"))?;
        Ok((name, self.expr()?))
    }

    /// `coord NAME [= GUESS] [in LO .. HI]`
    fn coord(&mut self) -> PResult<ItemKind> {
        let name = self.name("a coordinate name after `coord`")?;
        let guess = match self.eat(&TokenKind::Eq) {
            Some(_) => Some(self.expr()?),
            None => None,
        };
        let range = match self.eat_keyword(Keyword::In) {
            Some(_) => {
                let lo = self.expr()?;
                self.expect(&TokenKind::DotDot, "`..` between the ends of the range")?;
                Some((lo, self.expr()?))
            }
            None => None,
        };
        if range.is_none() && !self.at_line_end() {
            let after = match guess {
                Some(_) => "`in` or end of line after the initial guess",
                None => "`=`, `in` or end of line after the coordinate name",
            };
            return Err(self.fail(after));
        }
        Ok(ItemKind::Coord { name, guess, range })
    }

    /// `input NAME[(t)] = EXPR` or `input NAME[(t)] supplied`
    fn input(&mut self) -> PResult<ItemKind> {
        let name = self.name("an input name after `input`")?;
        let time_var = match self.eat(&TokenKind::LParen) {
            Some(_) => {
                let t = self.name("the time variable after `(`")?;
                self.expect(&TokenKind::RParen, "`)` after the time variable")?;
                Some(t)
            }
            None => None,
        };
        let def = if self.eat(&TokenKind::Eq).is_some() {
            InputDef::Expr(self.expr()?)
        } else if self.eat_keyword(Keyword::Supplied).is_some() {
            InputDef::Supplied
        } else if self.at_word("force") {
            self.bump();
            self.expect(&TokenKind::Eq, "`=` after `force`")?;
            InputDef::Force(self.expr()?)
        } else {
            return Err(self.fail("`=`, `supplied` or `force` after the input name"));
        };
        Ok(ItemKind::Input { name, time_var, def })
    }

    /// `point NAME [in FRAME] = EXPR`
    fn point(&mut self) -> PResult<ItemKind> {
        let name = self.name("a point name after `point`")?;
        let frame = match self.eat_keyword(Keyword::In) {
            Some(_) => Some(self.name("a frame name after `in`")?),
            None => None,
        };
        let expected = match frame {
            Some(_) => "`=` after the frame name",
            None => "`=` or `in` after the point name",
        };
        self.expect(&TokenKind::Eq, expected)?;
        let value = self.expr()?;
        Ok(ItemKind::Point { name, frame, value })
    }

    /// `loop NAME: P == Q`
    fn loop_closure(&mut self) -> PResult<ItemKind> {
        let (name, lhs, rhs) = self.equation("loop", "`==`")?;
        Ok(ItemKind::Loop { name, lhs, rhs })
    }

    /// `constraint NAME: LHS = RHS`
    fn constraint(&mut self) -> PResult<ItemKind> {
        let (name, lhs, rhs) = self.equation("constraint", "`=`")?;
        Ok(ItemKind::Constraint { name, lhs, rhs })
    }

    /// `loop NAME: LHS == RHS` and `constraint NAME: LHS = RHS`; either accepts `=` and `==`.
    fn equation(&mut self, what: &str, sign: &str) -> PResult<(Ident, Expr, Expr)> {
        let name = self.name(&format!("a {what} name after `{what}`"))?;
        self.expect(&TokenKind::Colon, &format!("`:` after the {what} name"))?;
        let lhs = self.expr()?;
        if self.eat(&TokenKind::EqEq).is_none() && self.eat(&TokenKind::Eq).is_none() {
            return Err(self.fail(&format!("{sign} between the two sides of the {what}")));
        }
        let rhs = self.expr()?;
        Ok((name, lhs, rhs))
    }

    /// `bound [NAME:] A OP B [OP C]`, all operators pointing one way.
    fn bound(&mut self) -> PResult<ItemKind> {
        let name = self.label();
        let mut operands = vec![self.expr()?];
        let mut ops: Vec<CmpOp> = Vec::new();
        while let Some(op) = self.comparison() {
            if ops.len() == 2 {
                return Err(self.fail("end of line after the third operand (a bound compares at most three)"));
            }
            match ops.first() {
                Some(CmpOp::Le) if op == CmpOp::Ge => {
                    return Err(self.fail("`<=` or `<` to continue the bound (it goes one way)"))
                }
                Some(CmpOp::Ge) if op == CmpOp::Le => {
                    return Err(self.fail("`>=` or `>` to continue the bound (it goes one way)"))
                }
                _ => {}
            }
            self.bump();
            ops.push(op);
            operands.push(self.expr()?);
        }
        if ops.is_empty() {
            return Err(self.fail("a comparison (`<=`, `>=`, `<` or `>`) in the bound"));
        }
        Ok(ItemKind::Bound { name, operands, ops })
    }

    /// `equilibrium [NAME:] minimize EXPR` or `... maximize EXPR`
    fn equilibrium(&mut self) -> PResult<ItemKind> {
        let name = self.label();
        let minimize = if self.eat_keyword(Keyword::Minimize).is_some() {
            true
        } else if self.eat_keyword(Keyword::Maximize).is_some() {
            false
        } else {
            return Err(self.fail("`minimize` or `maximize` after `equilibrium`"));
        };
        let potential = self.expr()?;
        Ok(ItemKind::Equilibrium { name, minimize, potential })
    }

    /// An optional `NAME:` label: a name directly followed by `:`.
    fn label(&mut self) -> Option<Ident> {
        let is_label =
            matches!(self.peek().kind, TokenKind::Ident(_)) && self.peek_second().kind == TokenKind::Colon;
        if !is_label {
            return None;
        }
        let name = self.name("a label").ok();
        self.bump(); // the `:`
        name
    }

    /// The comparison operator of a bound at the current token, if any (not consumed); `<`
    /// reads as `<=`, `>` as `>=`.
    fn comparison(&self) -> Option<CmpOp> {
        match self.peek().kind {
            TokenKind::Le | TokenKind::Lt => Some(CmpOp::Le),
            TokenKind::Ge | TokenKind::Gt => Some(CmpOp::Ge),
            _ => None,
        }
    }

    // ---- expressions ----
    //
    // Operator precedence parsing with explicit stacks (shunting-yard) instead of recursion: the
    // nesting limits are counted, and the stack never grows with the input, even in debug
    // builds whose frames are large.

    /// One expression.
    fn expr(&mut self) -> PResult<Expr> {
        let mut st = Stacks::default();
        loop {
            self.operand(&mut st)?;
            // Operators, commas and closing parentheses, until another operand is due.
            loop {
                if let Some((op, at)) = self.binary_op() {
                    let p = precedence(op);
                    // `^` is right associative: an equal `^` on the stack waits.
                    self.reduce_while(&mut st, |top| match top {
                        Pending::Neg(_) => NEG_PRECEDENCE > p,
                        Pending::Binary(top, _) => {
                            precedence(*top) > p || (precedence(*top) == p && op != BinOp::Pow)
                        }
                        Pending::Open { .. } => false,
                    })?;
                    let nests = op == BinOp::Pow;
                    self.push_pending(&mut st, Pending::Binary(op, at), nests)?;
                    break;
                }
                let in_parens = self.reduce_to_open(&mut st)?;
                match self.peek().kind {
                    TokenKind::Comma if in_parens => {
                        self.bump();
                        break;
                    }
                    TokenKind::RParen if in_parens => {
                        let close = self.bump();
                        self.close(&mut st, close)?;
                    }
                    _ => return self.finish(st),
                }
            }
        }
    }

    /// One operand: any prefix signs and opening parentheses, then a number, a name or an
    /// empty call `f()`, with its postfix `deg`.
    fn operand(&mut self, st: &mut Stacks) -> PResult<()> {
        loop {
            let at = self.peek().span;
            match &self.peek().kind {
                TokenKind::Minus => {
                    self.bump();
                    self.push_pending(st, Pending::Neg(at), true)?;
                }
                TokenKind::Plus => {
                    self.bump(); // a unary `+` changes nothing
                }
                TokenKind::LParen => {
                    self.bump();
                    self.open(st, None, at)?;
                }
                TokenKind::Number(value) => {
                    let leaf = Parsed::leaf(ExprKind::Number(*value), at);
                    self.bump();
                    return self.primary_done(st, leaf);
                }
                TokenKind::Ident(name) => {
                    let name = name.clone();
                    self.bump();
                    if !self.at(&TokenKind::LParen) {
                        return self.primary_done(st, Parsed::leaf(ExprKind::Name(name), at));
                    }
                    // A call: its arguments are parsed like a parenthesized list.
                    let open = self.bump();
                    self.open(st, Some(Ident { name, span: at }), open)?;
                    if let Some(close) = self.eat(&TokenKind::RParen) {
                        return self.close(st, close);
                    }
                }
                _ => return Err(self.fail("an expression")),
            }
        }
    }

    /// Opens a `(` of a call (`call` is the function's name) or of a group or tuple.
    fn open(&mut self, st: &mut Stacks, call: Option<Ident>, open: Span) -> PResult<()> {
        let base = st.operands.len();
        self.push_pending(st, Pending::Open { call, open, base }, true)
    }

    /// Closes the innermost `(` at `close`: a call, a tuple, or a parenthesized expression
    /// (whose span widens to the parentheses).
    fn close(&mut self, st: &mut Stacks, close: Span) -> PResult<()> {
        let Some(Pending::Open { call, open, base }) = st.pending.pop() else {
            return Err(self.fail("an expression"));
        };
        st.nesting = st.nesting.saturating_sub(1);
        let mut items = st.operands.split_off(base.min(st.operands.len()));
        if call.is_none() && items.len() == 1 {
            if let Some(mut inner) = items.pop() {
                inner.expr.span = open.to(close);
                return self.primary_done(st, inner);
            }
        }
        let height = items.iter().map(|a| a.height).max().unwrap_or(0) + 1;
        let exprs: Vec<Expr> = items.into_iter().map(|a| a.expr).collect();
        let parsed = match call {
            Some(name) => {
                let span = name.span.to(close);
                self.node(ExprKind::Call(name, exprs), span, height, open)?
            }
            // Two or more items: `()` never gets here, as `)` cannot start an operand.
            None => self.node(ExprKind::Tuple(exprs), open.to(close), height, open)?,
        };
        self.primary_done(st, parsed)
    }

    /// Pushes a finished primary, applying a postfix `deg` if one follows.
    fn primary_done(&mut self, st: &mut Stacks, primary: Parsed) -> PResult<()> {
        let primary = if matches!(&self.peek().kind, TokenKind::Ident(n) if n == "deg") {
            let at = self.bump();
            let span = primary.expr.span.to(at);
            let height = primary.height + 1;
            self.node(ExprKind::Deg(Box::new(primary.expr)), span, height, at)?
        } else {
            primary
        };
        st.operands.push(primary);
        Ok(())
    }

    /// The end of the expression: everything pending is applied; an open `(` is an error.
    fn finish(&mut self, mut st: Stacks) -> PResult<Expr> {
        self.reduce_to_open(&mut st)?;
        match st.pending.last() {
            Some(Pending::Open { call: Some(name), .. }) => {
                let expected = format!("`,` or `)` in the arguments of `{}`", name.name);
                Err(self.fail(&expected))
            }
            Some(_) => Err(self.fail("`,` or `)` to close the parenthesis")),
            None => match st.operands.pop() {
                Some(result) => Ok(result.expr),
                None => Err(self.fail("an expression")),
            },
        }
    }

    /// Applies pending operators down to the innermost open `(`; true if there is one.
    fn reduce_to_open(&mut self, st: &mut Stacks) -> PResult<bool> {
        self.reduce_while(st, |top| !matches!(top, Pending::Open { .. }))?;
        Ok(!st.pending.is_empty())
    }

    /// Applies the pending operators on top of the stack while `applies` says so.
    fn reduce_while(&mut self, st: &mut Stacks, applies: impl Fn(&Pending) -> bool) -> PResult<()> {
        while st.pending.last().is_some_and(&applies) {
            match st.pending.pop() {
                Some(Pending::Neg(at)) => {
                    st.nesting = st.nesting.saturating_sub(1);
                    let x = self.pop_operand(st)?;
                    let span = at.to(x.expr.span);
                    let height = x.height + 1;
                    let neg = self.node(ExprKind::Neg(Box::new(x.expr)), span, height, at)?;
                    st.operands.push(neg);
                }
                Some(Pending::Binary(op, at)) => {
                    if op == BinOp::Pow {
                        st.nesting = st.nesting.saturating_sub(1);
                    }
                    let rhs = self.pop_operand(st)?;
                    let lhs = self.pop_operand(st)?;
                    let binary = self.binary(op, lhs, rhs, at)?;
                    st.operands.push(binary);
                }
                Some(open @ Pending::Open { .. }) => {
                    st.pending.push(open); // closed only by `close`
                    break;
                }
                None => break,
            }
        }
        Ok(())
    }

    /// Pushes a pending construct; `nests` if it opens a nesting level (all but `+ - * /`).
    fn push_pending(&mut self, st: &mut Stacks, pending: Pending, nests: bool) -> PResult<()> {
        if nests {
            let at = match &pending {
                Pending::Neg(at) | Pending::Binary(_, at) | Pending::Open { open: at, .. } => *at,
            };
            if st.nesting >= MAX_NESTING {
                return Err(self.error_at(at, "expression nested too deeply"));
            }
            st.nesting += 1;
        }
        st.pending.push(pending);
        Ok(())
    }

    fn pop_operand(&mut self, st: &mut Stacks) -> PResult<Parsed> {
        // Every pending operator has its operands below it; this is only a safety net.
        match st.operands.pop() {
            Some(x) => Ok(x),
            None => Err(self.fail("an expression")),
        }
    }

    /// Consumes a binary operator if one is next.
    fn binary_op(&mut self) -> Option<(BinOp, Span)> {
        let op = match self.peek().kind {
            TokenKind::Plus => BinOp::Add,
            TokenKind::Minus => BinOp::Sub,
            TokenKind::Star => BinOp::Mul,
            TokenKind::Slash => BinOp::Div,
            TokenKind::Caret => BinOp::Pow,
            _ => return None,
        };
        Some((op, self.bump()))
    }

    fn binary(&mut self, op: BinOp, lhs: Parsed, rhs: Parsed, at: Span) -> PResult<Parsed> {
        let span = lhs.expr.span.to(rhs.expr.span);
        let height = lhs.height.max(rhs.height) + 1;
        let kind = ExprKind::Binary(op, Box::new(lhs.expr), Box::new(rhs.expr));
        self.node(kind, span, height, at)
    }

    /// Builds a node unless its tree would be too deep.
    fn node(&mut self, kind: ExprKind, span: Span, height: usize, at: Span) -> PResult<Parsed> {
        if height > MAX_HEIGHT {
            let message =
                format!("expression too long: more than {MAX_HEIGHT} operations deep (split it with `let`)");
            return Err(self.error_at(at, message));
        }
        Ok(Parsed { expr: Expr { kind, span }, height })
    }

    // ---- tokens ----

    fn peek(&self) -> &Token {
        self.tokens.get(self.pos).unwrap_or(&self.eof)
    }

    fn peek_second(&self) -> &Token {
        self.tokens.get(self.pos + 1).unwrap_or(&self.eof)
    }

    /// Consumes the current token (never the final `Eof`) and returns its span.
    fn bump(&mut self) -> Span {
        let span = self.peek().span;
        if self.peek().kind != TokenKind::Eof {
            self.pos += 1;
            self.prev_end = span.end;
        }
        span
    }

    fn at(&self, kind: &TokenKind) -> bool {
        self.peek().kind == *kind
    }

    fn at_line_end(&self) -> bool {
        matches!(self.peek().kind, TokenKind::Newline | TokenKind::Eof)
    }

    fn eat(&mut self, kind: &TokenKind) -> Option<Span> {
        self.at(kind).then(|| self.bump())
    }

    fn eat_keyword(&mut self, keyword: Keyword) -> Option<Span> {
        self.eat(&TokenKind::Keyword(keyword))
    }

    fn expect(&mut self, kind: &TokenKind, expected: &str) -> PResult<Span> {
        self.eat(kind).ok_or_else(|| self.fail(expected))
    }

    /// A name (not a keyword).
    fn name(&mut self, expected: &str) -> PResult<Ident> {
        let span = self.peek().span;
        match &self.peek().kind {
            TokenKind::Ident(name) => {
                let name = name.clone();
                self.bump();
                Ok(Ident { name, span })
            }
            _ => Err(self.fail(expected)),
        }
    }

    fn skip_newlines(&mut self) {
        while self.eat(&TokenKind::Newline).is_some() {}
    }

    fn skip_line(&mut self) {
        while !self.at_line_end() {
            self.bump();
        }
    }

    // ---- errors ----

    /// Reports "expected EXPECTED, found TOKEN" at the current token. An `Error` token was
    /// already reported by the lexer, so it gets no second message.
    fn fail(&mut self, expected: &str) -> Reported {
        let token = self.peek();
        if token.kind != TokenKind::Error {
            let message = format!("expected {expected}, found {}", token.describe(self.src));
            let span = token.span;
            self.diags.push(Diagnostic::error(span, message));
        }
        Reported
    }

    fn error_at(&mut self, span: Span, message: impl Into<String>) -> Reported {
        self.diags.push(Diagnostic::error(span, message));
        Reported
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::ast::File;

    /// The tree printed back fully parenthesized: `(a + (b * c))`, `(-x)`, `(x deg)`, `f(a, b)`,
    /// tuples as `[a, b]`.
    fn show(e: &Expr) -> String {
        match &e.kind {
            ExprKind::Number(v) => format!("{v}"),
            ExprKind::Name(n) => n.clone(),
            ExprKind::Neg(x) => format!("(-{})", show(x)),
            ExprKind::Binary(op, a, b) => {
                let op = match op {
                    BinOp::Add => "+",
                    BinOp::Sub => "-",
                    BinOp::Mul => "*",
                    BinOp::Div => "/",
                    BinOp::Pow => "^",
                };
                format!("({} {op} {})", show(a), show(b))
            }
            ExprKind::Call(f, args) => format!("{}({})", f.name, list(args)),
            ExprKind::Tuple(items) => format!("[{}]", list(items)),
            ExprKind::Deg(x) => format!("({} deg)", show(x)),
        }
    }

    fn list(items: &[Expr]) -> String {
        items.iter().map(show).collect::<Vec<_>>().join(", ")
    }

    fn expr(src: &str) -> String {
        match parse_expr(src) {
            Ok(e) => show(&e),
            Err(diags) => panic!("{src:?}: {diags:?}"),
        }
    }

    /// The file's items; fails the test on any error.
    fn items(src: &str) -> Vec<ItemKind> {
        let (file, diags) = parse(src);
        assert!(diags.is_empty(), "{src:?}: {diags:?}");
        file.items.into_iter().map(|i| i.kind).collect()
    }

    /// The single item of a one-statement file.
    fn item(src: &str) -> ItemKind {
        let mut all = items(src);
        assert_eq!(all.len(), 1, "{src:?}");
        all.remove(0)
    }

    /// Every error as (line, col, message).
    fn errors(src: &str) -> Vec<(usize, usize, String)> {
        let (_, diags) = parse(src);
        diags
            .iter()
            .map(|d| {
                let (line, col) = d.line_col(src);
                (line, col, d.message.clone())
            })
            .collect()
    }

    /// The one error of `src`.
    fn error(src: &str) -> (usize, usize, String) {
        let mut all = errors(src);
        assert_eq!(all.len(), 1, "{src:?}: {all:?}");
        all.remove(0)
    }

    fn at(line: usize, col: usize, message: &str) -> (usize, usize, String) {
        (line, col, message.to_string())
    }

    fn id(name: &str, start: usize) -> Ident {
        Ident { name: name.to_string(), span: Span::new(start, start + name.len()) }
    }

    // ---- expressions ----

    #[test]
    fn products_bind_tighter_than_sums() {
        assert_eq!(expr("1 + 2 * 3"), "(1 + (2 * 3))");
        assert_eq!(expr("1 * 2 + 3"), "((1 * 2) + 3)");
        assert_eq!(expr("(1 + 2) * 3"), "((1 + 2) * 3)");
    }

    #[test]
    fn sums_and_products_are_left_associative() {
        assert_eq!(expr("a - b - c"), "((a - b) - c)");
        assert_eq!(expr("a - b + c"), "((a - b) + c)");
        assert_eq!(expr("a / b * c"), "((a / b) * c)");
        assert_eq!(expr("a / b / c"), "((a / b) / c)");
    }

    #[test]
    fn powers_are_right_associative_and_bind_tighter_than_minus() {
        assert_eq!(expr("a ^ b ^ c"), "(a ^ (b ^ c))");
        assert_eq!(expr("-x^2"), "(-(x ^ 2))");
        assert_eq!(expr("a^-2"), "(a ^ (-2))");
        assert_eq!(expr("2^-3^2"), "(2 ^ (-(3 ^ 2)))");
        assert_eq!(expr("2 * x^2"), "(2 * (x ^ 2))");
        assert_eq!(expr("(-x)^2"), "((-x) ^ 2)");
    }

    #[test]
    fn unary_signs() {
        assert_eq!(expr("-a * b"), "((-a) * b)");
        assert_eq!(expr("2 * -3"), "(2 * (-3))");
        assert_eq!(expr("a - -b"), "(a - (-b))");
        assert_eq!(expr("--a"), "(-(-a))");
        assert_eq!(expr("+a"), "a");
        assert_eq!(expr("-+a"), "(-a)");
    }

    #[test]
    fn deg_is_postfix_after_a_primary_and_a_name_elsewhere() {
        assert_eq!(expr("32 deg"), "(32 deg)");
        assert_eq!(expr("(a + b) deg"), "((a + b) deg)");
        assert_eq!(expr("f(x) deg"), "(f(x) deg)");
        assert_eq!(expr("-32 deg"), "(-(32 deg))");
        assert_eq!(expr("2^3 deg"), "(2 ^ (3 deg))");
        assert_eq!(expr("20 deg + q"), "((20 deg) + q)");
        assert_eq!(expr("x / deg"), "(x / deg)");
        assert_eq!(expr("deg"), "deg");
        assert_eq!(expr("deg * 2"), "(deg * 2)");
    }

    #[test]
    fn calls_take_zero_or_more_arguments() {
        assert_eq!(expr("f()"), "f()");
        assert_eq!(expr("atan2(y, x)"), "atan2(y, x)");
        assert_eq!(expr("f(g(x), 1 + 2)"), "f(g(x), (1 + 2))");
        assert_eq!(expr("rotate(y, q1) * shift(L11, 0, 0)"), "(rotate(y, q1) * shift(L11, 0, 0))");
    }

    #[test]
    fn tuples_have_two_or_more_items() {
        assert_eq!(expr("(a, b)"), "[a, b]");
        assert_eq!(expr("(a, b, c)"), "[a, b, c]");
        assert_eq!(expr("(1, 2, 3, 4)"), "[1, 2, 3, 4]");
        assert_eq!(expr("(a)"), "a");
        assert_eq!(expr("((a, b))"), "[a, b]");
        assert_eq!(expr("O2 + (d, 0)"), "(O2 + [d, 0])");
    }

    #[test]
    fn numbers_and_names() {
        assert_eq!(expr("1.5e3"), "1500");
        assert_eq!(expr(".5"), "0.5");
        assert_eq!(expr("pi"), "pi");
        assert_eq!(expr("1e400"), "inf");
    }

    #[test]
    fn spans_cover_the_whole_expression() {
        let span = |src: &str| parse_expr(src).map(|e| (e.span.start, e.span.end)).ok();
        assert_eq!(span("(a + b) * c"), Some((0, 11)));
        assert_eq!(span("a + b"), Some((0, 5)));
        assert_eq!(span("atan2(y, x)"), Some((0, 11)));
        assert_eq!(span("-x"), Some((0, 2)));
        assert_eq!(span("32 deg"), Some((0, 6)));
        assert_eq!(span("(1, 2)"), Some((0, 6)));
        let e = parse_expr("f(a, b)").ok();
        let Some(Expr { kind: ExprKind::Call(name, args), .. }) = e else {
            panic!("not a call");
        };
        assert_eq!(name, id("f", 0));
        assert_eq!(args[1].span, Span::new(5, 6));
    }

    #[test]
    fn expressions_continue_on_the_next_line() {
        assert_eq!(expr("a +\n b"), "(a + b)");
        assert_eq!(expr("f(a,\n b\n)"), "f(a, b)");
        assert_eq!(expr("(a\n + b)"), "(a + b)");
        assert_eq!(expr("\n a * b \n"), "(a * b)");
    }

    #[test]
    fn parse_expr_rejects_leftovers() {
        let diags = parse_expr("a b").err().unwrap_or_default();
        assert_eq!(diags.len(), 1);
        assert_eq!(diags[0].message, "expected end of input after the expression, found `b`");
        assert_eq!(parse_expr("a\nb").err().map(|d| d.len()), Some(1));
        assert!(parse_expr("").is_err());
        assert!(parse_expr("(").is_err());
    }

    #[test]
    fn nesting_up_to_the_limit_is_fine() {
        let deep = format!("{}x{}", "(".repeat(MAX_NESTING), ")".repeat(MAX_NESTING));
        assert_eq!(expr(&deep), "x");
        let minus = format!("{}x", "-".repeat(MAX_NESTING));
        assert!(parse_expr(&minus).is_ok());
        let args = format!("{}x{}", "f(".repeat(MAX_NESTING), ")".repeat(MAX_NESTING));
        assert!(parse_expr(&args).is_ok());
    }

    #[test]
    fn nesting_past_the_limit_is_an_error_where_it_happens() {
        let check = |src: String, offset: usize| {
            let diags = parse_expr(&src).err().unwrap_or_default();
            assert_eq!(diags.len(), 1, "{diags:?}");
            assert_eq!(diags[0].message, "expression nested too deeply");
            assert_eq!(diags[0].span.start, offset);
        };
        let n = MAX_NESTING + 1;
        check(format!("{}x{}", "(".repeat(n), ")".repeat(n)), MAX_NESTING);
        check(format!("{}x", "-".repeat(n)), MAX_NESTING);
        check(format!("{}2", "2^".repeat(n)), 2 * MAX_NESTING + 1);
        check(format!("{}x{}", "f(".repeat(n), ")".repeat(n)), 2 * MAX_NESTING + 1);
        // Levels of different kinds add up.
        check(format!("{}x{}", "-(".repeat(n), ")".repeat(n)), MAX_NESTING);
    }

    #[test]
    fn long_chains_are_limited_by_tree_height() {
        let ok = format!("1{}", "+1".repeat(MAX_HEIGHT - 1));
        assert!(parse_expr(&ok).is_ok());
        let long = format!("1{}", "+1".repeat(MAX_HEIGHT));
        let diags = parse_expr(&long).err().unwrap_or_default();
        assert_eq!(diags.len(), 1);
        assert!(diags[0].message.starts_with("expression too long"), "{diags:?}");
        assert_eq!(diags[0].span.start, 2 * MAX_HEIGHT - 1);
    }

    // ---- statements ----

    #[test]
    fn mechanism_with_and_without_description() {
        assert_eq!(
            item("mechanism fourbar \"Grashof crank-rocker\""),
            ItemKind::Mechanism {
                name: id("fourbar", 10),
                description: Some("Grashof crank-rocker".to_string()),
            }
        );
        assert!(matches!(item("mechanism m"), ItemKind::Mechanism { description: None, .. }));
    }

    #[test]
    fn param_let_frame_output() {
        let ItemKind::Param { name, value } = item("param a = 0.05 # m") else {
            panic!("not a param");
        };
        assert_eq!(name, id("a", 6));
        assert_eq!(show(&value), "0.05");
        let ItemKind::Let { name, value } = item("let r = a + b") else {
            panic!("not a let");
        };
        assert_eq!((name.name.as_str(), show(&value)), ("r", "(a + b)".to_string()));
        let ItemKind::Frame { name, transform } = item("frame house = rotate(y, q1) * shift(L, 0, 0)") else {
            panic!("not a frame");
        };
        assert_eq!(name.name, "house");
        assert_eq!(show(&transform), "(rotate(y, q1) * shift(L, 0, 0))");
        let ItemKind::Output { name, value } = item("output deg_out = (a - b) / deg") else {
            panic!("not an output");
        };
        assert_eq!((name.name.as_str(), show(&value)), ("deg_out", "((a - b) / deg)".to_string()));
    }

    #[test]
    fn coord_forms() {
        let coord = |src: &str| match item(src) {
            ItemKind::Coord { name, guess, range } => {
                (name.name, guess.as_ref().map(show), range.as_ref().map(|(lo, hi)| (show(lo), show(hi))))
            }
            other => panic!("{other:?}"),
        };
        assert_eq!(coord("coord q"), ("q".into(), None, None));
        assert_eq!(coord("coord q = 0.3"), ("q".into(), Some("0.3".into()), None));
        assert_eq!(
            coord("coord q = 0.3 in -pi .. pi"),
            ("q".into(), Some("0.3".into()), Some(("(-pi)".into(), "pi".into())))
        );
        assert_eq!(coord("coord q in 0..2*pi"), ("q".into(), None, Some(("0".into(), "(2 * pi)".into()))));
    }

    #[test]
    fn input_forms() {
        assert_eq!(
            item("input theta2(t) = 2*pi*t"),
            ItemKind::Input {
                name: id("theta2", 6),
                time_var: Some(id("t", 13)),
                def: InputDef::Expr(Expr {
                    kind: ExprKind::Binary(
                        BinOp::Mul,
                        Box::new(Expr {
                            kind: ExprKind::Binary(
                                BinOp::Mul,
                                Box::new(Expr { kind: ExprKind::Number(2.0), span: Span::new(18, 19) }),
                                Box::new(Expr { kind: ExprKind::Name("pi".into()), span: Span::new(20, 22) }),
                            ),
                            span: Span::new(18, 22),
                        }),
                        Box::new(Expr { kind: ExprKind::Name("t".into()), span: Span::new(23, 24) }),
                    ),
                    span: Span::new(18, 24),
                }),
            }
        );
        assert!(matches!(
            item("input q7(t) supplied"),
            ItemKind::Input { time_var: Some(_), def: InputDef::Supplied, .. }
        ));
        assert!(matches!(
            item("input q = 1"),
            ItemKind::Input { time_var: None, def: InputDef::Expr(_), .. }
        ));
        assert!(matches!(
            item("input q supplied"),
            ItemKind::Input { time_var: None, def: InputDef::Supplied, .. }
        ));
    }

    #[test]
    fn point_forms() {
        let ItemKind::Point { name, frame, value } = item("point O4 = O2 + (d, 0)") else {
            panic!("not a point");
        };
        assert_eq!((name.name.as_str(), frame), ("O4", None));
        assert_eq!(show(&value), "(O2 + [d, 0])");
        let ItemKind::Point { frame, .. } = item("point A in house = (1, 2, 3)") else {
            panic!("not a point");
        };
        assert_eq!(frame, Some(id("house", 11)));
    }

    #[test]
    fn loops_and_constraints_accept_either_equals_sign() {
        for src in ["loop c: B == O4 + polar(c, q)", "loop c: B = O4 + polar(c, q)"] {
            let ItemKind::Loop { name, lhs, rhs } = item(src) else {
                panic!("not a loop");
            };
            assert_eq!((name.name.as_str(), show(&lhs)), ("c", "B".to_string()));
            assert_eq!(show(&rhs), "(O4 + polar(c, q))");
        }
        for src in ["constraint f: x(H) = 0", "constraint f: x(H) == 0"] {
            let ItemKind::Constraint { name, lhs, rhs } = item(src) else {
                panic!("not a constraint");
            };
            assert_eq!((name.name.as_str(), show(&lhs), show(&rhs)), ("f", "x(H)".into(), "0".into()));
        }
    }

    #[test]
    fn bound_chains_and_labels() {
        let bound = |src: &str| match item(src) {
            ItemKind::Bound { name, operands, ops } => {
                (name.map(|n| n.name), operands.iter().map(show).collect::<Vec<_>>(), ops)
            }
            other => panic!("{other:?}"),
        };
        assert_eq!(
            bound("bound 20 deg <= a - b <= 160 deg"),
            (None, vec!["(20 deg)".into(), "(a - b)".into(), "(160 deg)".into()], vec![CmpOp::Le, CmpOp::Le])
        );
        assert_eq!(
            bound("bound hoist: q8 < 100.18"),
            (Some("hoist".into()), vec!["q8".into(), "100.18".into()], vec![CmpOp::Le])
        );
        assert_eq!(
            bound("bound hi >= x > lo"),
            (None, vec!["hi".into(), "x".into(), "lo".into()], vec![CmpOp::Ge, CmpOp::Ge])
        );
        // A call is not a label: `x(P)` is followed by `<=`, not `:`.
        assert_eq!(bound("bound x(P) <= 1").0, None);
    }

    #[test]
    fn equilibrium_forms() {
        assert!(matches!(
            item("equilibrium minimize y(H1)"),
            ItemKind::Equilibrium { name: None, minimize: true, .. }
        ));
        let ItemKind::Equilibrium { name, minimize, potential } = item("equilibrium sag: maximize -y(H1)")
        else {
            panic!("not an equilibrium");
        };
        assert_eq!(name.map(|n| n.name), Some("sag".to_string()));
        assert!(!minimize);
        assert_eq!(show(&potential), "(-y(H1))");
    }

    #[test]
    fn item_spans_cover_the_statement() {
        let src = "param a = 1 + 2  # c\n  coord q = 0 in 0 .. 1\n";
        let (file, diags) = parse(src);
        assert!(diags.is_empty());
        let spans: Vec<_> = file.items.iter().map(|i| &src[i.span.start..i.span.end]).collect();
        assert_eq!(spans, ["param a = 1 + 2", "coord q = 0 in 0 .. 1"]);
    }

    #[test]
    fn statements_continue_across_lines() {
        let all = items("param a = 1 +\n  2\nconstraint c:\n  a =\n  0\nparam b = f(1,\n 2)\n");
        assert_eq!(all.len(), 3);
        let ItemKind::Param { value, .. } = &all[0] else {
            panic!("not a param");
        };
        assert_eq!(show(value), "(1 + 2)");
    }

    #[test]
    fn a_realistic_file_parses_cleanly() {
        let src = r#"
# planar four-bar
mechanism fourbar "Grashof crank-rocker"
param a = 0.05      # crank length [m]
param d = 0.18
input theta2(t) = 2*pi*t
input q7(t) supplied
coord theta3 = 0.3 in -pi .. pi
coord theta4 = 1.2
frame house = rotate(y, q1) * shift(L11, 0, 0)
point O2 = origin
point O4 = O2 + (d, 0)
point A in house = O2 + polar(a, theta2)
loop closure: B == O4 + polar(c, theta4)
constraint face: -(x(H1) - x0) * sin(g) + (y(H1) - y0) * cos(g) = 0
bound 20 deg <= theta4 - theta3 <= 160 deg
bound hoist: q8 <= 100.18
output transmission_deg = (theta4 - theta3) / deg
equilibrium minimize y(H1)
"#;
        let all = items(src);
        assert_eq!(all.len(), 17);
        let ItemKind::Constraint { lhs, .. } = &all[12] else {
            panic!("not a constraint: {:?}", all[12]);
        };
        assert_eq!(show(lhs), "(((-(x(H1) - x0)) * sin(g)) + ((y(H1) - y0) * cos(g)))");
    }

    // ---- errors ----

    #[test]
    fn error_messages_and_positions() {
        assert_eq!(error("param a + 1"), at(1, 9, "expected `=` after the parameter name, found `+`"));
        assert_eq!(
            error("param a = 1\nparam b =\nparam c = 2"),
            at(2, 10, "expected an expression, found end of line")
        );
        assert_eq!(
            error("param b = 1 +\n  # more\n\n"),
            at(1, 14, "expected an expression, found end of file")
        );
        assert_eq!(error("param b = "), at(1, 11, "expected an expression, found end of file"));
        assert_eq!(
            error("  frobnicate x"),
            at(
                1,
                3,
                "expected a statement (`param`, `coord`, `input`, `point`, `loop`, `constraint`, \
                 ...), found `frobnicate`"
            )
        );
        assert_eq!(
            error("param in = 2"),
            at(1, 7, "expected a parameter name after `param`, found keyword `in`")
        );
        assert_eq!(
            error("coord x in 0, 2"),
            at(1, 13, "expected `..` between the ends of the range, found `,`")
        );
        assert_eq!(
            error("coord x 0.5"),
            at(1, 9, "expected `=`, `in` or end of line after the coordinate name, found `0.5`")
        );
        assert_eq!(error("loop c B == A"), at(1, 8, "expected `:` after the loop name, found `B`"));
        assert_eq!(
            error("constraint c: a < b"),
            at(1, 17, "expected `=` between the two sides of the constraint, found `<`")
        );
        assert_eq!(
            error("bound a <= b >= c"),
            at(1, 14, "expected `<=` or `<` to continue the bound (it goes one way), found `>=`")
        );
        assert_eq!(
            error("bound a > b < c"),
            at(1, 13, "expected `>=` or `>` to continue the bound (it goes one way), found `<`")
        );
        assert_eq!(
            error("bound a <= b <= c <= d"),
            at(
                1,
                19,
                "expected end of line after the third operand (a bound compares at most three), \
                 found `<=`"
            )
        );
        assert_eq!(
            error("bound 0 = x"),
            at(1, 9, "expected a comparison (`<=`, `>=`, `<` or `>`) in the bound, found `=`")
        );
        assert_eq!(
            error("param a = 1 2"),
            at(1, 13, "expected end of line after the `param` statement, found `2`")
        );
        assert_eq!(
            error("param a = (1 + 2\n\n"),
            at(1, 17, "expected `,` or `)` to close the parenthesis, found end of file")
        );
        assert_eq!(
            error("output o = atan2(y x)"),
            at(1, 20, "expected `,` or `)` in the arguments of `atan2`, found `x`")
        );
        assert_eq!(
            error("input q(t)"),
            at(1, 11, "expected `=`, `supplied` or `force` after the input name, found end of file")
        );
        assert_eq!(error("input q(t u) = t"), at(1, 11, "expected `)` after the time variable, found `u`"));
        assert_eq!(error("point P in = (0, 0)"), at(1, 12, "expected a frame name after `in`, found `=`"));
        assert_eq!(
            error("equilibrium y(H1)"),
            at(1, 13, "expected `minimize` or `maximize` after `equilibrium`, found `y`")
        );
        assert_eq!(
            error("mechanism \"m\""),
            at(1, 11, "expected the mechanism name after `mechanism`, found a string")
        );
        assert_eq!(error("let x = ()"), at(1, 10, "expected an expression, found `)`"));
        assert_eq!(error("let x = (a, )"), at(1, 13, "expected an expression, found `)`"));
    }

    #[test]
    fn lexical_errors_are_reported_once() {
        assert_eq!(error("param a = 1 $"), at(1, 13, "unexpected character `$`"));
        assert_eq!(error("param a = $"), at(1, 11, "unexpected character `$`"));
        assert_eq!(error("param a = (1))"), at(1, 14, "unmatched `)`"));
        assert_eq!(
            error("mechanism m \"open"),
            at(1, 13, "unterminated string: expected `\"` before the end of the line")
        );
    }

    #[test]
    fn every_error_in_a_file_is_collected_and_later_lines_still_parse() {
        let src = "\
param a = 1 +
param b + 2
coord q = 0.3
point P = (a, b
output o = a $ b
frobnicate
bound lo: q <= 1
";
        let (file, _) = parse(src);
        assert_eq!(
            errors(src),
            [
                at(1, 14, "expected an expression, found end of line"),
                at(2, 9, "expected `=` after the parameter name, found `+`"),
                at(4, 16, "expected `,` or `)` to close the parenthesis, found end of line"),
                at(5, 14, "unexpected character `$`"),
                at(
                    6,
                    1,
                    "expected a statement (`param`, `coord`, `input`, `point`, `loop`, \
                     `constraint`, ...), found `frobnicate`"
                ),
            ]
        );
        let names: Vec<_> = file
            .items
            .iter()
            .map(|i| match &i.kind {
                ItemKind::Coord { name, .. } => name.name.as_str(),
                ItemKind::Bound { name: Some(name), .. } => name.name.as_str(),
                _ => "?",
            })
            .collect();
        assert_eq!(names, ["q", "lo"]);
    }

    #[test]
    fn decode_points_at_the_first_bad_byte() {
        assert_eq!(decode(b"param a = 1"), Ok("param a = 1"));
        let err = decode(b"ab\xffcd").err();
        assert_eq!(err.as_ref().map(|d| d.span), Some(Span::new(2, 3)));
        assert_eq!(err.map(|d| d.message), Some("file is not valid UTF-8".to_string()));
        // A truncated multi-byte character at the end.
        assert_eq!(decode(b"a\xc3").err().map(|d| d.span), Some(Span::new(1, 2)));
    }

    #[test]
    fn empty_and_comment_only_files_have_no_items() {
        assert_eq!(parse(""), (File::default(), vec![]));
        assert_eq!(parse("# nothing\n\n  # here\n"), (File::default(), vec![]));
    }
}
