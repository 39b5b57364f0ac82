//! Variable names for display and parsing.

use std::collections::{BTreeMap, HashMap};

use crate::var::Var;

/// Variable names for display and parsing.
///
/// By default `Cos(i)` is `c{i}`, `Sin(i)` is `s{i}` and `Plain(i)` is `x{i}`.
/// Custom names take precedence; a default name stays readable for variables
/// that have no custom name. Names should be identifiers (`[A-Za-z_][A-Za-z0-9_]*`)
/// distinct from each other and from the default names still in use, otherwise
/// printed text does not parse back to the same polynomial.
#[derive(Clone, Debug, Default)]
pub struct Names {
    trig: BTreeMap<u16, String>,
    plain: BTreeMap<u16, String>,
    lookup: HashMap<String, Var>,
}

impl Names {
    /// The default names `c{i}`, `s{i}`, `x{i}`.
    pub fn new() -> Names {
        Names::default()
    }

    /// Names trig pair `i` `c<suffix>` and `s<suffix>`.
    pub fn set_trig(&mut self, i: u16, suffix: &str) {
        if let Some(old) = self.trig.insert(i, suffix.to_string()) {
            self.lookup.remove(&format!("c{old}"));
            self.lookup.remove(&format!("s{old}"));
        }
        self.lookup.insert(format!("c{suffix}"), Var::Cos(i));
        self.lookup.insert(format!("s{suffix}"), Var::Sin(i));
    }

    /// Names plain variable `i`.
    pub fn set_plain(&mut self, i: u16, name: &str) {
        if let Some(old) = self.plain.insert(i, name.to_string()) {
            self.lookup.remove(&old);
        }
        self.lookup.insert(name.to_string(), Var::Plain(i));
    }

    /// The name `v` is printed with.
    pub fn name(&self, v: Var) -> String {
        match v {
            Var::Cos(i) => match self.trig.get(&i) {
                Some(s) => format!("c{s}"),
                None => format!("c{i}"),
            },
            Var::Sin(i) => match self.trig.get(&i) {
                Some(s) => format!("s{s}"),
                None => format!("s{i}"),
            },
            Var::Plain(i) => match self.plain.get(&i) {
                Some(s) => s.clone(),
                None => format!("x{i}"),
            },
        }
    }

    /// The variable called `name`, if any.
    pub fn lookup(&self, name: &str) -> Option<Var> {
        if let Some(&v) = self.lookup.get(name) {
            return Some(v);
        }
        let (kind, digits) = name.split_at(name.char_indices().nth(1)?.0);
        if digits.is_empty()
            || !digits.bytes().all(|b| b.is_ascii_digit())
            || (digits.len() > 1 && digits.starts_with('0'))
        {
            return None;
        }
        let i: u16 = digits.parse().ok()?;
        let v = match kind {
            "c" => Var::Cos(i),
            "s" => Var::Sin(i),
            "x" => Var::Plain(i),
            _ => return None,
        };
        let renamed = match v {
            Var::Cos(i) | Var::Sin(i) => self.trig.contains_key(&i),
            Var::Plain(i) => self.plain.contains_key(&i),
        };
        (!renamed).then_some(v)
    }
}
