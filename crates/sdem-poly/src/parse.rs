//! Parser for the text form written by `Display`.
//!
//! Grammar (whitespace between tokens is ignored):
//! ```text
//! sum     := product (('+' | '-') product)*
//! product := unary ('*' unary)*
//! unary   := ('-' | '+') unary | power
//! power   := atom ('^' integer)?
//! atom    := number | name | '(' sum ')'
//! number  := digits ['.' digits] [('e' | 'E') ['+' | '-'] digits] | 'inf' | 'NaN'
//! ```

use std::str::FromStr;

use crate::names::Names;
use crate::poly::Poly;
use crate::var::MAX_EXPONENT;

/// Why a text did not parse; every variant carries the byte position.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    /// A name that is no variable.
    #[error("unknown variable `{name}` at byte {pos}")]
    UnknownVariable {
        /// The name as written.
        name: String,
        /// Byte offset of the name.
        pos: usize,
    },
    /// An exponent above [`MAX_EXPONENT`].
    #[error("exponent `{text}` at byte {pos} is out of range (at most {MAX_EXPONENT})")]
    ExponentOutOfRange {
        /// The exponent as written.
        text: String,
        /// Byte offset of the exponent.
        pos: usize,
    },
    /// A malformed number.
    #[error("malformed number `{text}` at byte {pos}")]
    BadNumber {
        /// The number as written.
        text: String,
        /// Byte offset of the number.
        pos: usize,
    },
    /// Something other than what the grammar allows here.
    #[error("expected {expected} at byte {pos}, found `{found}`")]
    Unexpected {
        /// What would have been accepted.
        expected: &'static str,
        /// The character found.
        found: char,
        /// Byte offset of the character.
        pos: usize,
    },
    /// The text ended too early.
    #[error("expected {expected} at the end of the text (byte {pos})")]
    UnexpectedEnd {
        /// What would have been accepted.
        expected: &'static str,
        /// Byte offset of the end.
        pos: usize,
    },
}

impl ParseError {
    /// The byte offset the error points at.
    pub fn pos(&self) -> usize {
        match self {
            ParseError::UnknownVariable { pos, .. }
            | ParseError::ExponentOutOfRange { pos, .. }
            | ParseError::BadNumber { pos, .. }
            | ParseError::Unexpected { pos, .. }
            | ParseError::UnexpectedEnd { pos, .. } => *pos,
        }
    }
}

/// Result alias of the parser.
pub type Result<T, E = ParseError> = std::result::Result<T, E>;

struct Parser<'a> {
    text: &'a str,
    pos: usize,
    names: &'a Names,
}

impl Parser<'_> {
    fn skip_ws(&mut self) {
        while let Some(b) = self.text.as_bytes().get(self.pos) {
            if b.is_ascii_whitespace() {
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_ws();
        self.text[self.pos..].chars().next()
    }

    fn unexpected(&mut self, expected: &'static str) -> ParseError {
        match self.peek() {
            Some(found) => ParseError::Unexpected {
                expected,
                found,
                pos: self.pos,
            },
            None => ParseError::UnexpectedEnd {
                expected,
                pos: self.pos,
            },
        }
    }

    fn sum(&mut self) -> Result<Poly> {
        let mut acc = self.product()?;
        loop {
            match self.peek() {
                Some('+') => {
                    self.pos += 1;
                    acc += &self.product()?;
                }
                Some('-') => {
                    self.pos += 1;
                    acc -= &self.product()?;
                }
                _ => return Ok(acc),
            }
        }
    }

    fn product(&mut self) -> Result<Poly> {
        let mut acc = self.unary()?;
        while self.peek() == Some('*') {
            self.pos += 1;
            acc = &acc * &self.unary()?;
        }
        Ok(acc)
    }

    fn unary(&mut self) -> Result<Poly> {
        match self.peek() {
            Some('-') => {
                self.pos += 1;
                Ok(-self.unary()?)
            }
            Some('+') => {
                self.pos += 1;
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Poly> {
        let base = self.atom()?;
        if self.peek() != Some('^') {
            return Ok(base);
        }
        self.pos += 1;
        self.skip_ws();
        let start = self.pos;
        let digits = self.text[start..]
            .bytes()
            .take_while(u8::is_ascii_digit)
            .count();
        if digits == 0 {
            return Err(self.unexpected("an integer exponent"));
        }
        self.pos += digits;
        let text = &self.text[start..self.pos];
        match text.parse::<u32>() {
            Ok(e) if e <= MAX_EXPONENT => Ok(base.pow(e)),
            _ => Err(ParseError::ExponentOutOfRange {
                text: text.to_string(),
                pos: start,
            }),
        }
    }

    fn atom(&mut self) -> Result<Poly> {
        match self.peek() {
            Some('(') => {
                self.pos += 1;
                let inner = self.sum()?;
                if self.peek() != Some(')') {
                    return Err(self.unexpected("`)`"));
                }
                self.pos += 1;
                Ok(inner)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            Some(c) if c.is_ascii_alphabetic() || c == '_' => self.name(),
            _ => Err(self.unexpected("a number, a variable or `(`")),
        }
    }

    fn number(&mut self) -> Result<Poly> {
        let bytes = self.text.as_bytes();
        let start = self.pos;
        let mut end = start;
        let digits = |mut k: usize| {
            while k < bytes.len() && bytes[k].is_ascii_digit() {
                k += 1;
            }
            k
        };
        end = digits(end);
        if end < bytes.len() && bytes[end] == b'.' {
            end = digits(end + 1);
        }
        if end < bytes.len() && (bytes[end] == b'e' || bytes[end] == b'E') {
            let mut k = end + 1;
            if k < bytes.len() && (bytes[k] == b'+' || bytes[k] == b'-') {
                k += 1;
            }
            let after = digits(k);
            if after == k {
                return Err(ParseError::BadNumber {
                    text: self.text[start..after.max(end + 1)].to_string(),
                    pos: start,
                });
            }
            end = after;
        }
        self.pos = end;
        let text = &self.text[start..end];
        text.parse::<f64>()
            .map(Poly::constant)
            .map_err(|_| ParseError::BadNumber {
                text: text.to_string(),
                pos: start,
            })
    }

    fn name(&mut self) -> Result<Poly> {
        let start = self.pos;
        let len = self.text[start..]
            .bytes()
            .take_while(|b| b.is_ascii_alphanumeric() || *b == b'_')
            .count();
        self.pos += len;
        let name = &self.text[start..self.pos];
        if let Some(v) = self.names.lookup(name) {
            return Ok(Poly::var(v));
        }
        match name {
            "inf" => Ok(Poly::constant(f64::INFINITY)),
            "NaN" => Ok(Poly::constant(f64::NAN)),
            _ => Err(ParseError::UnknownVariable {
                name: name.to_string(),
                pos: start,
            }),
        }
    }
}

impl Names {
    /// Parses the text form (as printed by [`Poly::display_with`] with these names).
    pub fn parse(&self, text: &str) -> Result<Poly> {
        let mut p = Parser {
            text,
            pos: 0,
            names: self,
        };
        let poly = p.sum()?;
        if p.peek().is_some() {
            return Err(p.unexpected("an operator or the end"));
        }
        Ok(poly)
    }
}

impl FromStr for Poly {
    type Err = ParseError;
    /// Parses with the default names (`c{i}`, `s{i}`, `x{i}`).
    fn from_str(text: &str) -> Result<Poly> {
        Names::new().parse(text)
    }
}
