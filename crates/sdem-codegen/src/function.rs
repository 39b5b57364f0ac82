//! The input interface of the code generator: named outputs made of [`Poly`]s,
//! plus a [`VarMap`] saying what each ring variable means.
//!
//! ```
//! use sdem_codegen::function::{Function, Input, Output, Source, VarMap};
//! use sdem_poly::{Poly, Var};
//!
//! // tau = 2·cos(q0)·qd0 for a one-joint "robot"
//! let mut vars = VarMap::new();
//! vars.insert(Var::Cos(0), Source::cos("q", 0));
//! vars.insert(Var::Sin(0), Source::sin("q", 0));
//! vars.insert(Var::Plain(1), Source::value("qd", 0));
//! let f = Function {
//!     name: "demo".into(),
//!     inputs: vec![Input::new("q", 1), Input::outer("qd", 1)],
//!     outputs: vec![Output::vector("tau", vec![Poly::cos(0) * Poly::plain(1) * 2.0])],
//!     solve: None,
//! };
//! let sop = f.to_sop(&vars).unwrap();
//! assert_eq!(sop.eval(&[&[0.0], &[3.0]]), vec![vec![6.0]]);
//! ```

use std::collections::BTreeMap;

use sdem_poly::{Poly, Var};

use crate::ir::InputArray;
pub use crate::sop::Solve;
use crate::sop::{Angle, Mono, SopFunction, SopOutput, SopPoly, Sym, Symbols, Term};
use crate::{Error, Result};

/// What is wrong with a [`Function`] description ([`Error::Description`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Problem {
    /// A variable stands for an input element the function does not have.
    #[error("a variable refers to missing input element {array}[{index}]")]
    MissingInput {
        /// The input array.
        array: String,
        /// The element.
        index: usize,
    },
    /// An output's shape and number of entries differ.
    #[error("output {0:?}: shape and element count differ")]
    Shape(String),
    /// A ring variable has no source in the variable map.
    #[error("variable {0} has no source")]
    Unbound(String),
}

/// One input array of a function.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Input {
    /// Its name (`q`, `qd`, …).
    pub name: String,
    /// Its length.
    pub len: usize,
    /// Whether its variables occur with low degree and are factored out first
    /// (velocities, accelerations, torques).
    pub outer: bool,
}

impl Input {
    /// An ordinary input (positions).
    pub fn new(name: impl Into<String>, len: usize) -> Self {
        Input {
            name: name.into(),
            len,
            outer: false,
        }
    }

    /// An outer input (velocities, accelerations).
    pub fn outer(name: impl Into<String>, len: usize) -> Self {
        Input {
            outer: true,
            ..Input::new(name, len)
        }
    }
}

/// One output: a vector or matrix of polynomials.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// Its name.
    pub name: String,
    /// Its shape, row-major.
    pub shape: Vec<usize>,
    /// One polynomial per element, row-major.
    pub polys: Vec<Poly>,
    /// Whether it is a symmetric square matrix.
    pub symmetric: bool,
}

impl Output {
    /// A vector output.
    pub fn vector(name: impl Into<String>, polys: Vec<Poly>) -> Self {
        Output {
            name: name.into(),
            shape: vec![polys.len()],
            polys,
            symmetric: false,
        }
    }

    /// A `rows × cols` matrix output from row-major polynomials.
    pub fn matrix(name: impl Into<String>, rows: usize, cols: usize, polys: Vec<Poly>) -> Self {
        Output {
            name: name.into(),
            shape: vec![rows, cols],
            polys,
            symmetric: false,
        }
    }

    /// Marks the output symmetric.
    pub fn symmetric(mut self) -> Self {
        self.symmetric = true;
        self
    }
}

/// What a ring variable stands for: the cosine or sine of an angle
/// `scale·x + offset`, or the value of an input element `x`. Input arrays are
/// named, so one map serves every function whatever its parameter list.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// `cos(scale · array[index] + offset)`.
    Cos {
        /// Input array name.
        array: String,
        /// Element.
        index: usize,
        /// Multiplier.
        scale: f64,
        /// Offset.
        offset: f64,
    },
    /// `sin(scale · array[index] + offset)`.
    Sin {
        /// Input array name.
        array: String,
        /// Element.
        index: usize,
        /// Multiplier.
        scale: f64,
        /// Offset.
        offset: f64,
    },
    /// `array[index]`.
    Value {
        /// Input array name.
        array: String,
        /// Element.
        index: usize,
    },
    /// `sign(array[index])`: `1`, `-1`, or `0` for zero (Coulomb friction).
    Sign {
        /// Input array name.
        array: String,
        /// Element.
        index: usize,
    },
}

impl Source {
    /// `cos(array[index])`.
    pub fn cos(array: &str, index: usize) -> Self {
        Source::Cos {
            array: array.into(),
            index,
            scale: 1.0,
            offset: 0.0,
        }
    }

    /// `sin(array[index])`.
    pub fn sin(array: &str, index: usize) -> Self {
        Source::Sin {
            array: array.into(),
            index,
            scale: 1.0,
            offset: 0.0,
        }
    }

    /// `array[index]`.
    pub fn value(array: &str, index: usize) -> Self {
        Source::Value {
            array: array.into(),
            index,
        }
    }

    /// `sign(array[index])`.
    pub fn sign(array: &str, index: usize) -> Self {
        Source::Sign {
            array: array.into(),
            index,
        }
    }
}

/// The meaning of every ring variable that occurs in a function's outputs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VarMap {
    map: BTreeMap<Var, Source>,
}

impl VarMap {
    /// An empty map.
    pub fn new() -> Self {
        Self::default()
    }

    /// Says what `v` stands for.
    pub fn insert(&mut self, v: Var, source: Source) {
        self.map.insert(v, source);
    }

    /// What `v` stands for.
    pub fn get(&self, v: Var) -> Option<&Source> {
        self.map.get(&v)
    }

    /// Every variable and its source, in `Var` order.
    pub fn iter(&self) -> impl Iterator<Item = (Var, &Source)> + '_ {
        self.map.iter().map(|(v, s)| (*v, s))
    }

    /// The first variable (in `Var` order) that stands for `source`.
    pub fn find(&self, source: &Source) -> Option<Var> {
        self.map.iter().find(|(_, s)| *s == source).map(|(v, _)| *v)
    }
}

/// A function to generate: inputs, outputs of polynomials, an optional solve.
#[derive(Clone, Debug, PartialEq)]
pub struct Function {
    /// Its name (`inverse_dynamics`, `fk_tool`, …).
    pub name: String,
    /// Input arrays in parameter order.
    pub inputs: Vec<Input>,
    /// Outputs in parameter order.
    pub outputs: Vec<Output>,
    /// Solve `matrix · x = forces − bias` and output `x` in their place (forward dynamics).
    pub solve: Option<Solve>,
}

impl Function {
    /// The error for a problem of this description.
    fn problem(&self, problem: Problem) -> Error {
        Error::Description {
            function: self.name.clone(),
            problem,
        }
    }

    /// The polynomial-stage form, with every variable resolved through `vars`.
    pub fn to_sop(&self, vars: &VarMap) -> Result<SopFunction> {
        let mut symbols = Symbols::new();
        let mut ids: BTreeMap<Var, u32> = BTreeMap::new();
        let check = |array: &str, index: usize| -> Result<(u32, u32)> {
            match self.inputs.iter().position(|i| i.name == array) {
                Some(k) if index < self.inputs[k].len => Ok((k as u32, index as u32)),
                _ => Err(self.problem(Problem::MissingInput {
                    array: array.into(),
                    index,
                })),
            }
        };
        let mut outputs = Vec::with_capacity(self.outputs.len());
        for out in &self.outputs {
            if out.shape.iter().product::<usize>() != out.polys.len() {
                return Err(self.problem(Problem::Shape(out.name.clone())));
            }
            let mut polys = Vec::with_capacity(out.polys.len());
            for p in &out.polys {
                let mut terms = Vec::with_capacity(p.len());
                for (coef, m) in p.terms() {
                    let mut mono: Mono = Vec::new();
                    for (v, e) in m.exponents() {
                        let id = match ids.get(&v) {
                            Some(&id) => id,
                            None => {
                                let source = vars.get(v).ok_or_else(|| {
                                    self.problem(Problem::Unbound(format!("{v:?}")))
                                })?;
                                let sym = match source {
                                    Source::Value { array, index } => {
                                        let (array, index) = check(array, *index)?;
                                        Sym::Value { array, index }
                                    }
                                    Source::Sign { array, index } => {
                                        let (array, index) = check(array, *index)?;
                                        Sym::Sign { array, index }
                                    }
                                    Source::Cos {
                                        array,
                                        index,
                                        scale,
                                        offset,
                                    }
                                    | Source::Sin {
                                        array,
                                        index,
                                        scale,
                                        offset,
                                    } => {
                                        let (array, index) = check(array, *index)?;
                                        let a = symbols.angle(Angle::Input {
                                            array,
                                            index,
                                            scale: *scale,
                                            offset: *offset,
                                        });
                                        if matches!(source, Source::Cos { .. }) {
                                            Sym::Cos(a)
                                        } else {
                                            Sym::Sin(a)
                                        }
                                    }
                                };
                                let id = symbols.intern(sym);
                                ids.insert(v, id);
                                id
                            }
                        };
                        mono.push((id, e));
                    }
                    mono.sort_unstable();
                    // Two ring variables may name the same symbol: add their exponents.
                    let mut merged: Mono = Vec::with_capacity(mono.len());
                    for (s, e) in mono {
                        match merged.last_mut() {
                            Some(last) if last.0 == s => last.1 += e,
                            _ => merged.push((s, e)),
                        }
                    }
                    terms.push(Term { coef, mono: merged });
                }
                let mut sp = SopPoly { terms };
                sp.normalize();
                polys.push(sp);
            }
            outputs.push(SopOutput {
                name: out.name.clone(),
                shape: out.shape.clone(),
                polys,
                symmetric: out.symmetric,
            });
        }
        Ok(SopFunction {
            name: self.name.clone(),
            inputs: self
                .inputs
                .iter()
                .map(|i| InputArray {
                    name: i.name.clone(),
                    len: i.len,
                })
                .collect(),
            outer: self.inputs.iter().map(|i| i.outer).collect(),
            symbols,
            outputs,
            solve: self.solve.clone(),
        })
    }
}
