//! The `Namer`: turns any text into identifiers that are valid, not reserved and
//! unique within one scope.
//!
//! [`Namer::mangle`] keeps ASCII letters and digits, turns spaces, `-`, `.` and
//! `/` into `_`, writes every other character as `_u<hex>_`, collapses runs of
//! `_`, drops leading underscores and prefixes `n` to a leading digit. So a name
//! from the input never reaches generated code as written unless it already is
//! a plain identifier: no quote, `*/`, newline or non-ASCII character survives.
//! [`Namer::call`] then avoids the backend's reserved names (prefixing `r_`)
//! and earlier names of the scope (suffixing `_2`, `_3`, …), deterministically
//! in the order names are requested.

use std::collections::HashSet;

/// Hands out identifiers for one scope.
#[derive(Clone, Debug)]
pub struct Namer {
    used: HashSet<String>,
    reserved: fn(&str) -> bool,
}

impl Namer {
    /// A namer that avoids names for which `reserved` is true.
    pub fn new(reserved: fn(&str) -> bool) -> Self {
        Namer {
            used: HashSet::new(),
            reserved,
        }
    }

    /// A safe identifier spelling of `raw` (not yet checked against reserved names).
    pub fn mangle(raw: &str) -> String {
        let mut s = String::with_capacity(raw.len());
        for ch in raw.chars() {
            match ch {
                'a'..='z' | 'A'..='Z' | '0'..='9' => s.push(ch),
                '_' | ' ' | '-' | '.' | '/' => s.push('_'),
                other => s.push_str(&format!("_u{:x}_", other as u32)),
            }
        }
        let mut out = String::with_capacity(s.len());
        for ch in s.chars() {
            if !(ch == '_' && (out.is_empty() || out.ends_with('_'))) {
                out.push(ch);
            }
        }
        if out.ends_with('_') && out.len() > 1 {
            out.pop();
        }
        if out.is_empty() || out == "_" {
            return "unnamed".into();
        }
        if out.starts_with(|c: char| c.is_ascii_digit()) {
            out.insert(0, 'n');
        }
        out
    }

    /// Marks `name` as taken.
    pub fn reserve(&mut self, name: &str) {
        self.used.insert(name.to_string());
    }

    /// Whether `name` is taken or reserved.
    pub fn is_taken(&self, name: &str) -> bool {
        self.used.contains(name) || (self.reserved)(name)
    }

    /// A fresh identifier for `raw`.
    pub fn call(&mut self, raw: &str) -> String {
        let mut base = Self::mangle(raw);
        if (self.reserved)(&base) {
            base = format!("r_{base}");
        }
        let mut name = base.clone();
        let mut k = 2;
        while self.is_taken(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        self.reserve(&name);
        name
    }
}
