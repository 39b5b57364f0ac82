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
use crate::var::{Var, MAX_EXPONENT};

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
    /// Parentheses or signs nested deeper than [`MAX_NESTING`].
    #[error("nesting deeper than {MAX_NESTING} levels at byte {pos}")]
    TooDeep {
        /// Byte offset where the limit was passed.
        pos: usize,
    },
    /// A product or power whose exponents would exceed [`MAX_EXPONENT`].
    #[error("the product at byte {pos} has an exponent above {MAX_EXPONENT}")]
    ProductOutOfRange {
        /// Byte offset of the operator.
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
            | ParseError::TooDeep { pos }
            | ParseError::ProductOutOfRange { pos }
            | ParseError::UnexpectedEnd { pos, .. } => *pos,
        }
    }
}

/// Deepest nesting of parentheses and unary signs the parser accepts.
pub const MAX_NESTING: usize = 256;

/// Whether every exponent of `a · b` stays within [`MAX_EXPONENT`] (a
/// cosine may also gain 2 from `s^2 = 1 - c^2`).
fn product_in_range(a: &Poly, b: &Poly) -> bool {
    let (ma, mb) = (a.max_exponents(), b.max_exponents());
    let get = |m: &[(Var, u32)], v: Var| {
        m.iter()
            .find(|&&(w, _)| w == v)
            .map_or(0, |&(_, e)| e as u64)
    };
    ma.iter().chain(&mb).all(|&(v, _)| {
        let extra = match v {
            Var::Cos(i) => 2 * (get(&ma, Var::Sin(i)) + get(&mb, Var::Sin(i))),
            _ => 0,
        };
        get(&ma, v) + get(&mb, v) + extra <= MAX_EXPONENT as u64
    }) && ma.iter().chain(&mb).all(|&(v, _)| match v {
        // A pair that only has sines can gain a cosine.
        Var::Sin(i) => {
            2 * (get(&ma, v) + get(&mb, v)) + get(&ma, Var::Cos(i)) + get(&mb, Var::Cos(i))
                <= MAX_EXPONENT as u64
        }
        _ => true,
    })
}

/// Result alias of the parser.
pub type Result<T, E = ParseError> = std::result::Result<T, E>;

struct Parser<'a> {
    text: &'a str,
    pos: usize,
    names: &'a Names,
    depth: usize,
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
            let at = self.pos;
            self.pos += 1;
            let rhs = self.unary()?;
            if !product_in_range(&acc, &rhs) {
                return Err(ParseError::ProductOutOfRange { pos: at });
            }
            acc = &acc * &rhs;
        }
        Ok(acc)
    }

    fn unary(&mut self) -> Result<Poly> {
        self.depth += 1;
        let result = self.signed();
        self.depth -= 1;
        result
    }

    fn signed(&mut self) -> Result<Poly> {
        if self.depth > MAX_NESTING {
            self.skip_ws();
            return Err(ParseError::TooDeep { pos: self.pos });
        }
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
            Ok(e) if e <= MAX_EXPONENT => {
                // Each exponent grows e-fold; a cosine may also take its
                // pair's sine exponent through s^2 = 1 - c^2.
                let m = base.max_exponents();
                let get = |v: Var| {
                    m.iter()
                        .find(|&&(w, _)| w == v)
                        .map_or(0, |&(_, e)| e as u64)
                };
                let max = m
                    .iter()
                    .map(|&(v, x)| match v {
                        Var::Cos(i) | Var::Sin(i) => get(Var::Cos(i)) + get(Var::Sin(i)),
                        Var::Plain(_) => x as u64,
                    })
                    .max()
                    .unwrap_or(0);
                if e > 1 && max * e as u64 > MAX_EXPONENT as u64 {
                    return Err(ParseError::ExponentOutOfRange {
                        text: text.to_string(),
                        pos: start,
                    });
                }
                Ok(base.pow(e))
            }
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
            depth: 0,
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
