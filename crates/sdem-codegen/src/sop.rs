//! Sums of products: the polynomial stage between the deriver's `Poly`s and the DAG.
//!
//! A [`SopFunction`] is a function whose outputs are polynomials ([`SopPoly`]) in
//! *symbols*: the cosine or sine of an angle, or the value of an input element.
//! Angles are input elements (`k·x + o` for a coupled joint) or sums/differences
//! of other angles, which the trigonometric pass introduces (`cos(q2 + q3)`).
//! Polynomial-level passes (merging, trigonometric rewriting, structure) work
//! here; lowering ([`crate::lower`]) turns a `SopFunction` into a
//! [`crate::ir::Program`].

use std::collections::HashMap;

use crate::ir::InputArray;

/// Index of a symbol in [`Symbols::syms`].
pub type SymId = u32;
/// Index of an angle in [`Symbols::angles`].
pub type AngleId = u32;

/// A variable of the polynomial stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sym {
    /// `cos` of an angle.
    Cos(AngleId),
    /// `sin` of an angle.
    Sin(AngleId),
    /// The value of element `index` of input array `array`.
    Value {
        /// Input array.
        array: u32,
        /// Element.
        index: u32,
    },
    /// `sign` of element `index` of input array `array` (Coulomb friction).
    Sign {
        /// Input array.
        array: u32,
        /// Element.
        index: u32,
    },
}

/// An angle whose cosine and sine symbols may occur.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Angle {
    /// `scale · x + offset` for the input element `x`.
    Input {
        /// Input array.
        array: u32,
        /// Element.
        index: u32,
        /// Multiplier (1 for an ordinary joint).
        scale: f64,
        /// Offset in radians (0 for an ordinary joint).
        offset: f64,
    },
    /// `a + b` (or `a − b` when `minus`), computed from the cosines and sines of `a`, `b`.
    Sum {
        /// First angle.
        a: AngleId,
        /// Second angle.
        b: AngleId,
        /// Whether the angle is `a − b`.
        minus: bool,
    },
}

/// The symbol and angle tables of one function.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Symbols {
    /// Symbols by id.
    pub syms: Vec<Sym>,
    /// Angles by id.
    pub angles: Vec<Angle>,
    index: HashMap<Sym, SymId>,
}

impl Symbols {
    /// Empty tables.
    pub fn new() -> Self {
        Self::default()
    }

    /// The id of `sym`, adding it if new.
    pub fn intern(&mut self, sym: Sym) -> SymId {
        if let Some(&id) = self.index.get(&sym) {
            return id;
        }
        let id = self.syms.len() as SymId;
        self.syms.push(sym);
        self.index.insert(sym, id);
        id
    }

    /// The id of `sym`, if it exists.
    pub fn lookup(&self, sym: Sym) -> Option<SymId> {
        self.index.get(&sym).copied()
    }

    /// Adds an angle and returns its id (equal angles are merged).
    pub fn angle(&mut self, angle: Angle) -> AngleId {
        if let Some(i) = self.angles.iter().position(|a| *a == angle) {
            return i as AngleId;
        }
        self.angles.push(angle);
        (self.angles.len() - 1) as AngleId
    }

    /// The angle as a combination of input angles: sorted `(input angle id, coefficient)`.
    pub fn expand_angle(&self, id: AngleId) -> Vec<(AngleId, i64)> {
        let mut acc: Vec<(AngleId, i64)> = Vec::new();
        self.expand_into(id, 1, &mut acc);
        acc.retain(|&(_, k)| k != 0);
        acc.sort_unstable();
        acc
    }

    fn expand_into(&self, id: AngleId, sign: i64, acc: &mut Vec<(AngleId, i64)>) {
        match self.angles[id as usize] {
            Angle::Input { .. } => match acc.iter_mut().find(|(a, _)| *a == id) {
                Some(e) => e.1 += sign,
                None => acc.push((id, sign)),
            },
            Angle::Sum { a, b, minus } => {
                self.expand_into(a, sign, acc);
                self.expand_into(b, if minus { -sign } else { sign }, acc);
            }
        }
    }
}

/// A monomial: sorted `(symbol, exponent)` pairs with exponents ≥ 1.
pub type Mono = Vec<(SymId, u32)>;

/// One term: a coefficient times a monomial.
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    /// The coefficient.
    pub coef: f64,
    /// The monomial.
    pub mono: Mono,
}

/// A polynomial: terms sorted by monomial, like terms merged, no zero coefficients
/// (after [`SopPoly::normalize`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SopPoly {
    /// The terms.
    pub terms: Vec<Term>,
}

impl SopPoly {
    /// The zero polynomial.
    pub fn zero() -> Self {
        Self::default()
    }

    /// Whether there are no terms.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Sorts terms, merges like terms and drops zero coefficients.
    pub fn normalize(&mut self) {
        self.terms.sort_by(|a, b| a.mono.cmp(&b.mono));
        let mut out: Vec<Term> = Vec::with_capacity(self.terms.len());
        for t in self.terms.drain(..) {
            match out.last_mut() {
                Some(last) if last.mono == t.mono => last.coef += t.coef,
                _ => out.push(t),
            }
        }
        out.retain(|t| t.coef != 0.0);
        self.terms = out;
    }

    /// Evaluates with `value(sym)` giving each symbol's value.
    pub fn eval(&self, value: &impl Fn(SymId) -> f64) -> f64 {
        self.terms
            .iter()
            .map(|t| {
                t.mono
                    .iter()
                    .fold(t.coef, |acc, &(s, e)| acc * value(s).powi(e as i32))
            })
            .sum()
    }
}

/// One output of a [`SopFunction`].
#[derive(Clone, Debug, PartialEq)]
pub struct SopOutput {
    /// Its name.
    pub name: String,
    /// Its shape (row-major).
    pub shape: Vec<usize>,
    /// One polynomial per element.
    pub polys: Vec<SopPoly>,
    /// Whether it is a symmetric square matrix.
    pub symmetric: bool,
}

/// Solve `matrix · x = forces − bias` after lowering (forward dynamics): the
/// outputs named `matrix` (symmetric positive definite, n×n) and `bias` (n) are
/// replaced by the output `result` (n); `forces` is an input array (n).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Solve {
    /// Name of the matrix output.
    pub matrix: String,
    /// Name of the bias output (`h + g` for forward dynamics).
    pub bias: String,
    /// Name of the input array of generalised forces (`tau`).
    pub forces: String,
    /// Name of the solution output.
    pub result: String,
}

/// A function at the polynomial stage.
#[derive(Clone, Debug, PartialEq)]
pub struct SopFunction {
    /// Its name.
    pub name: String,
    /// Input arrays in parameter order.
    pub inputs: Vec<InputArray>,
    /// Input arrays whose symbols are factored out first by Horner lowering
    /// (velocities and accelerations, which occur with low degree).
    pub outer: Vec<bool>,
    /// Symbols and angles.
    pub symbols: Symbols,
    /// Outputs.
    pub outputs: Vec<SopOutput>,
    /// An optional linear solve that consumes two outputs.
    pub solve: Option<Solve>,
}

impl SopFunction {
    /// Whether symbol `s` belongs to an outer input array.
    pub fn is_outer(&self, s: SymId) -> bool {
        match self.symbols.syms[s as usize] {
            Sym::Value { array, .. } | Sym::Sign { array, .. } => {
                self.outer.get(array as usize).copied().unwrap_or(false)
            }
            _ => false,
        }
    }

    /// The value of every symbol at the given input values.
    pub fn symbol_values(&self, inputs: &[&[f64]]) -> Vec<f64> {
        let mut angle_cs: Vec<(f64, f64)> = Vec::with_capacity(self.symbols.angles.len());
        for a in &self.symbols.angles {
            let cs = match *a {
                Angle::Input {
                    array,
                    index,
                    scale,
                    offset,
                } => {
                    let x = scale * inputs[array as usize][index as usize] + offset;
                    (x.cos(), x.sin())
                }
                Angle::Sum { a, b, minus } => {
                    let (ca, sa) = angle_cs[a as usize];
                    let (cb, sb) = angle_cs[b as usize];
                    if minus {
                        (ca * cb + sa * sb, sa * cb - ca * sb)
                    } else {
                        (ca * cb - sa * sb, sa * cb + ca * sb)
                    }
                }
            };
            angle_cs.push(cs);
        }
        self.symbols
            .syms
            .iter()
            .map(|s| match *s {
                Sym::Cos(a) => angle_cs[a as usize].0,
                Sym::Sin(a) => angle_cs[a as usize].1,
                Sym::Value { array, index } => inputs[array as usize][index as usize],
                Sym::Sign { array, index } => {
                    sdem_dynamics::robot::sign(inputs[array as usize][index as usize])
                }
            })
            .collect()
    }

    /// Evaluates every output polynomial directly (the reference for tests).
    pub fn eval(&self, inputs: &[&[f64]]) -> Vec<Vec<f64>> {
        let values = self.symbol_values(inputs);
        self.outputs
            .iter()
            .map(|o| {
                o.polys
                    .iter()
                    .map(|p| p.eval(&|s| values[s as usize]))
                    .collect()
            })
            .collect()
    }
}
