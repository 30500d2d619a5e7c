//! The dynamic statements: `gravity`, `body`, `force`, `torque`, `rope`.
//!
//! Their first words are not reserved (a model may still name a parameter `force`): a line
//! that starts with one of them followed by what the statement needs is that statement.

use super::{PResult, Parser};
use crate::syntax::ast::{Ident, Item};
use crate::syntax::ast::{ItemKind, RopeHold};
use crate::syntax::lexer::{Keyword, TokenKind};
use crate::syntax::span::Span;

type Body<'a> = fn(&mut Parser<'a>) -> PResult<ItemKind>;

impl<'a> Parser<'a> {
    /// True if the current token is the name `word`.
    pub(super) fn at_word(&self, word: &str) -> bool {
        matches!(&self.peek().kind, TokenKind::Ident(w) if w == word)
    }

    /// The statement a dynamic word at the current token begins, if any (nothing consumed).
    pub(super) fn dynamic_statement(&self) -> Option<Body<'a>> {
        let TokenKind::Ident(word) = &self.peek().kind else { return None };
        let body: Body<'a> = match word.as_str() {
            "gravity" => Self::gravity,
            "body" => Self::body,
            "force" => Self::force,
            "torque" => Self::torque,
            "rope" => Self::rope,
            _ => return None,
        };
        Some(body)
    }

    /// Parses the rest of a dynamic statement whose first word is the current token.
    pub(super) fn finish_dynamic(&mut self, start: usize, body: Body<'a>) -> PResult<Item> {
        let word = self.bump();
        let keyword = self.src.get(word.start..word.end).unwrap_or("").to_string();
        let kind = body(self)?;
        let span = Span::new(start, self.prev_end);
        if !self.at_line_end() {
            return Err(self.fail(&format!("end of line after the `{keyword}` statement")));
        }
        Ok(Item { kind, span })
    }

    /// `gravity VECTOR`
    fn gravity(&mut self) -> PResult<ItemKind> {
        Ok(ItemKind::Gravity { value: self.expr()? })
    }

    /// `body NAME: KEY = VALUE, ...`
    fn body(&mut self) -> PResult<ItemKind> {
        let name = self.name("a body name after `body`")?;
        self.expect(&TokenKind::Colon, "`:` after the body name")?;
        let mut fields = Vec::new();
        loop {
            // `frame` is a keyword elsewhere; here it is a field
            let key = match self.peek().kind {
                TokenKind::Keyword(Keyword::Frame) => Ident { name: "frame".into(), span: self.bump() },
                _ => self.name("`mass`, `centre`, `inertia`, `angle` or `frame`")?,
            };
            self.expect(&TokenKind::Eq, &format!("`=` after `{}`", key.name))?;
            fields.push((key, self.expr()?));
            if self.eat(&TokenKind::Comma).is_none() {
                break;
            }
        }
        Ok(ItemKind::Body { name, fields })
    }

    /// `NAME: WORD TARGET = VALUE`, the shape of `force` and `torque`.
    fn applied(&mut self, what: &str, word: &str) -> PResult<(Ident, Ident, crate::syntax::ast::Expr)> {
        let name = self.name(&format!("a {what} name after `{what}`"))?;
        self.expect(&TokenKind::Colon, &format!("`:` after the {what} name"))?;
        if !self.at_word(word) {
            return Err(self.fail(&format!("`{word}` after `{what} {}:`", name.name)));
        }
        self.bump();
        let target = self.name(&format!("a name after `{word}`"))?;
        self.expect(&TokenKind::Eq, &format!("`=` after `{word} {}`", target.name))?;
        Ok((name, target, self.expr()?))
    }

    /// `force NAME: at POINT = VECTOR`
    fn force(&mut self) -> PResult<ItemKind> {
        let (name, at, value) = self.applied("force", "at")?;
        Ok(ItemKind::Force { name, at, value })
    }

    /// `torque NAME: on BODY = EXPR`
    fn torque(&mut self) -> PResult<ItemKind> {
        let (name, body, value) = self.applied("torque", "on")?;
        Ok(ItemKind::Torque { name, body, value })
    }

    /// `rope NAME: ELEMENT, ELEMENT, ... (driven by INPUT | locked)`
    fn rope(&mut self) -> PResult<ItemKind> {
        let name = self.name("a rope name after `rope`")?;
        self.expect(&TokenKind::Colon, "`:` after the rope name")?;
        let mut path = vec![self.expr()?];
        while self.eat(&TokenKind::Comma).is_some() {
            path.push(self.expr()?);
        }
        let hold = if self.at_word("driven") {
            self.bump();
            if !self.at_word("by") {
                return Err(self.fail("`by` after `driven`"));
            }
            self.bump();
            RopeHold::Driven(self.name("the input that drives the rope")?)
        } else if self.at_word("locked") {
            RopeHold::Locked(self.bump())
        } else {
            return Err(self.fail("`driven by INPUT` or `locked` after the rope's path"));
        };
        Ok(ItemKind::Rope { name, path, hold })
    }
}
