//! The text form of a program: printed by [`print`], read back by [`parse`].
//!
//! ```text
//! program "inverse_dynamics"
//! input "q" 2
//! v0 = load 0 1        ; element 1 of input array 0
//! v1 = cos v0
//! v2 = const 0.5
//! v3 = mul v1 v2
//! output "tau" [2] = v3 v3
//! output "M" [2 2] symmetric = v3 v1 v1 v3
//! ```
//!
//! One line per item; `;` starts a comment; expression `k` is written `vk` and
//! must be the `k`-th expression line. Constants are written in Rust's shortest
//! round-trip decimal form, so `print(parse(print(p))) == print(p)` and the parsed
//! program equals the original exactly. Names are double-quoted with `\"`, `\\`
//! and `\u{..}` escapes (anything outside printable ASCII is escaped). Parsing
//! does not verify: run [`super::verify::verify`] on the result.

use std::fmt::Write as _;

use super::{Arena, Expr, Handle, InputArray, OutputArray, Program};
use crate::{Error, Result};

/// Prints `program` in the text form.
pub fn print(program: &Program) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "program {}", quote(&program.name));
    for input in &program.inputs {
        let _ = writeln!(s, "input {} {}", quote(&input.name), input.len);
    }
    for (h, e) in program.exprs.iter() {
        let _ = write!(s, "{h} = {}", e.mnemonic());
        match *e {
            Expr::Const(c) => {
                let _ = write!(s, " {c:?}");
            }
            Expr::Input { array, index } => {
                let _ = write!(s, " {array} {index}");
            }
            _ => {
                for op in e.operands() {
                    let _ = write!(s, " {op}");
                }
            }
        }
        s.push('\n');
    }
    for out in &program.outputs {
        let shape: Vec<String> = out.shape.iter().map(|d| d.to_string()).collect();
        let _ = write!(s, "output {} [{}]", quote(&out.name), shape.join(" "));
        if out.symmetric {
            s.push_str(" symmetric");
        }
        s.push_str(" =");
        for v in &out.values {
            let _ = write!(s, " {v}");
        }
        s.push('\n');
    }
    s
}

/// A double-quoted, escaped name.
pub fn quote(name: &str) -> String {
    let mut s = String::from("\"");
    for ch in name.chars() {
        match ch {
            '"' => s.push_str("\\\""),
            '\\' => s.push_str("\\\\"),
            ' '..='~' => s.push(ch),
            other => {
                let _ = write!(s, "\\u{{{:x}}}", other as u32);
            }
        }
    }
    s.push('"');
    s
}

/// Parses the text form (see the module documentation).
pub fn parse(text: &str) -> Result<Program> {
    let mut program = Program {
        name: String::new(),
        inputs: Vec::new(),
        exprs: Arena::new(),
        outputs: Vec::new(),
    };
    let mut saw_header = false;
    for (n, raw) in text.lines().enumerate() {
        let line_no = n + 1;
        let err = |message: String| Error::Parse {
            line: line_no,
            message,
        };
        let line = strip_comment(raw).trim();
        if line.is_empty() {
            continue;
        }
        let mut lx = Lexer { rest: line };
        let word = lx.word().ok_or_else(|| err("expected a keyword".into()))?;
        match word {
            "program" => {
                program.name = lx.string().map_err(err)?;
                saw_header = true;
            }
            "input" => {
                let name = lx.string().map_err(err)?;
                let len = lx.number::<usize>().map_err(err)?;
                program.inputs.push(InputArray { name, len });
            }
            "output" => {
                let name = lx.string().map_err(err)?;
                lx.expect("[").map_err(err)?;
                let mut shape = Vec::new();
                while !lx.eat("]") {
                    shape.push(lx.number::<usize>().map_err(err)?);
                }
                let symmetric = lx.eat_word("symmetric");
                lx.expect("=").map_err(err)?;
                let mut values = Vec::new();
                while !lx.rest.trim().is_empty() {
                    values.push(lx.handle().map_err(err)?);
                }
                program.outputs.push(OutputArray {
                    name,
                    shape,
                    values,
                    symmetric,
                });
            }
            w if w.starts_with('v') => {
                let k: usize = w[1..]
                    .parse()
                    .map_err(|_| err(format!("bad expression name {w:?}")))?;
                if k != program.exprs.len() {
                    return Err(err(format!("expected v{}, found {w}", program.exprs.len())));
                }
                lx.expect("=").map_err(err)?;
                let op = lx
                    .word()
                    .ok_or_else(|| err("expected an operation".into()))?;
                let e = match op {
                    "const" => Expr::Const(lx.number::<f64>().map_err(err)?),
                    "load" => Expr::Input {
                        array: lx.number::<u32>().map_err(err)?,
                        index: lx.number::<u32>().map_err(err)?,
                    },
                    "cos" => Expr::Cos(lx.handle().map_err(err)?),
                    "sin" => Expr::Sin(lx.handle().map_err(err)?),
                    "sqrt" => Expr::Sqrt(lx.handle().map_err(err)?),
                    "sign" => Expr::Sign(lx.handle().map_err(err)?),
                    "neg" => Expr::Neg(lx.handle().map_err(err)?),
                    "add" | "sub" | "mul" | "div" => {
                        let a = lx.handle().map_err(err)?;
                        let b = lx.handle().map_err(err)?;
                        match op {
                            "add" => Expr::Add(a, b),
                            "sub" => Expr::Sub(a, b),
                            "mul" => Expr::Mul(a, b),
                            _ => Expr::Div(a, b),
                        }
                    }
                    other => return Err(err(format!("unknown operation {other:?}"))),
                };
                if !lx.rest.trim().is_empty() {
                    return Err(err(format!("unexpected {:?}", lx.rest.trim())));
                }
                program.exprs.append(e);
            }
            other => return Err(err(format!("unknown keyword {other:?}"))),
        }
    }
    if !saw_header {
        return Err(Error::Parse {
            line: 1,
            message: "missing `program` line".into(),
        });
    }
    Ok(program)
}

/// Drops a `;` comment, ignoring `;` inside quoted names.
fn strip_comment(line: &str) -> &str {
    let mut in_string = false;
    let mut escaped = false;
    for (i, ch) in line.char_indices() {
        match ch {
            _ if escaped => escaped = false,
            '\\' if in_string => escaped = true,
            '"' => in_string = !in_string,
            ';' if !in_string => return &line[..i],
            _ => {}
        }
    }
    line
}

struct Lexer<'a> {
    rest: &'a str,
}

impl<'a> Lexer<'a> {
    fn skip_ws(&mut self) {
        self.rest = self.rest.trim_start();
    }

    fn word(&mut self) -> Option<&'a str> {
        self.skip_ws();
        let end = self
            .rest
            .find(|c: char| c.is_whitespace() || c == '[' || c == ']' || c == '=')
            .unwrap_or(self.rest.len());
        if end == 0 {
            return None;
        }
        let (w, r) = self.rest.split_at(end);
        self.rest = r;
        Some(w)
    }

    fn eat(&mut self, tok: &str) -> bool {
        self.skip_ws();
        if let Some(r) = self.rest.strip_prefix(tok) {
            self.rest = r;
            true
        } else {
            false
        }
    }

    fn eat_word(&mut self, w: &str) -> bool {
        let save = self.rest;
        if self.word() == Some(w) {
            true
        } else {
            self.rest = save;
            false
        }
    }

    fn expect(&mut self, tok: &str) -> std::result::Result<(), String> {
        if self.eat(tok) {
            Ok(())
        } else {
            Err(format!("expected {tok:?}"))
        }
    }

    fn number<T: std::str::FromStr>(&mut self) -> std::result::Result<T, String> {
        let w = self.word().ok_or("expected a number")?;
        w.parse().map_err(|_| format!("bad number {w:?}"))
    }

    fn handle(&mut self) -> std::result::Result<Handle<Expr>, String> {
        let w = self.word().ok_or("expected an expression")?;
        w.strip_prefix('v')
            .and_then(|d| d.parse::<usize>().ok())
            .map(Handle::new)
            .ok_or_else(|| format!("bad expression {w:?}"))
    }

    fn string(&mut self) -> std::result::Result<String, String> {
        self.skip_ws();
        let mut chars = self.rest.char_indices();
        if chars.next().map(|(_, c)| c) != Some('"') {
            return Err("expected a quoted name".into());
        }
        let mut out = String::new();
        while let Some((i, c)) = chars.next() {
            match c {
                '"' => {
                    self.rest = &self.rest[i + 1..];
                    return Ok(out);
                }
                '\\' => match chars.next().map(|(_, c)| c) {
                    Some('"') => out.push('"'),
                    Some('\\') => out.push('\\'),
                    Some('u') => {
                        if chars.next().map(|(_, c)| c) != Some('{') {
                            return Err("bad \\u escape".into());
                        }
                        let mut hex = String::new();
                        loop {
                            match chars.next().map(|(_, c)| c) {
                                Some('}') => break,
                                Some(d) => hex.push(d),
                                None => return Err("unterminated \\u escape".into()),
                            }
                        }
                        let ch = u32::from_str_radix(&hex, 16)
                            .ok()
                            .and_then(char::from_u32)
                            .ok_or("bad \\u escape")?;
                        out.push(ch);
                    }
                    _ => return Err("bad escape".into()),
                },
                c => out.push(c),
            }
        }
        Err("unterminated name".into())
    }
}
