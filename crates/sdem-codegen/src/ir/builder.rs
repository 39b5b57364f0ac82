//! Hash-consing construction of a [`Program`].
//!
//! [`Builder::add`] returns the existing handle when an equal expression is
//! already in the arena, after putting the operands of commutative operations in
//! order. It performs no algebra: `x * 1` stays `x * 1` (the `fold` pass owns
//! simplification), so lowering at `-O0` is literal.

use std::collections::HashMap;

use super::{Arena, Expr, Handle, InputArray, OutputArray, Program};

/// The hash key of an expression: constants by bit pattern.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Key {
    Const(u64),
    Input(u32, u32),
    Unary(u8, u32),
    Binary(u8, u32, u32),
}

fn key(e: &Expr) -> Key {
    let i = |h: Handle<Expr>| h.index() as u32;
    match *e {
        Expr::Const(c) => Key::Const(c.to_bits()),
        Expr::Input { array, index } => Key::Input(array, index),
        Expr::Cos(x) => Key::Unary(0, i(x)),
        Expr::Sin(x) => Key::Unary(1, i(x)),
        Expr::Sqrt(x) => Key::Unary(2, i(x)),
        Expr::Neg(x) => Key::Unary(3, i(x)),
        Expr::Sign(x) => Key::Unary(4, i(x)),
        Expr::Add(a, b) => Key::Binary(0, i(a), i(b)),
        Expr::Sub(a, b) => Key::Binary(1, i(a), i(b)),
        Expr::Mul(a, b) => Key::Binary(2, i(a), i(b)),
        Expr::Div(a, b) => Key::Binary(3, i(a), i(b)),
    }
}

/// Puts the operands of a commutative operation in order.
pub fn canonical(e: Expr) -> Expr {
    match e {
        Expr::Add(a, b) if b < a => Expr::Add(b, a),
        Expr::Mul(a, b) if b < a => Expr::Mul(b, a),
        other => other,
    }
}

/// Builds a program, merging equal expressions.
#[derive(Default)]
pub struct Builder {
    program: Program,
    map: HashMap<Key, Handle<Expr>>,
}

impl Builder {
    /// A builder for a program with this name and these inputs.
    pub fn new(name: impl Into<String>, inputs: Vec<InputArray>) -> Self {
        Builder {
            program: Program {
                name: name.into(),
                inputs,
                exprs: Arena::new(),
                outputs: Vec::new(),
            },
            map: HashMap::new(),
        }
    }

    /// The input arrays.
    pub fn inputs(&self) -> &[InputArray] {
        &self.program.inputs
    }

    /// The expression arena built so far.
    pub fn exprs(&self) -> &Arena<Expr> {
        &self.program.exprs
    }

    /// The expression behind a handle.
    pub fn get(&self, h: Handle<Expr>) -> Expr {
        self.program.exprs[h]
    }

    /// The constant value of `h`, if it is a constant.
    pub fn constant_of(&self, h: Handle<Expr>) -> Option<f64> {
        match self.program.exprs[h] {
            Expr::Const(c) => Some(c),
            _ => None,
        }
    }

    /// Adds an expression (operands must already be in the arena) or finds its equal.
    pub fn add(&mut self, e: Expr) -> Handle<Expr> {
        let e = canonical(e);
        let k = key(&e);
        if let Some(&h) = self.map.get(&k) {
            return h;
        }
        let h = self.program.exprs.append(e);
        self.map.insert(k, h);
        h
    }

    /// A literal.
    pub fn constant(&mut self, c: f64) -> Handle<Expr> {
        self.add(Expr::Const(c))
    }

    /// Element `index` of input array `array`.
    pub fn input(&mut self, array: usize, index: usize) -> Handle<Expr> {
        self.add(Expr::Input {
            array: array as u32,
            index: index as u32,
        })
    }

    /// `a + b`.
    pub fn sum(&mut self, a: Handle<Expr>, b: Handle<Expr>) -> Handle<Expr> {
        self.add(Expr::Add(a, b))
    }

    /// `a - b`.
    pub fn difference(&mut self, a: Handle<Expr>, b: Handle<Expr>) -> Handle<Expr> {
        self.add(Expr::Sub(a, b))
    }

    /// `a * b`.
    pub fn product(&mut self, a: Handle<Expr>, b: Handle<Expr>) -> Handle<Expr> {
        self.add(Expr::Mul(a, b))
    }

    /// Copies the live expressions of `program` into this builder (equal ones merge),
    /// reading its input array `k` as this builder's array `arrays[k]`; returns the
    /// new handle of every output element, output by output. `program` must verify.
    pub fn import(&mut self, program: &Program, arrays: &[usize]) -> Vec<Vec<Handle<Expr>>> {
        let live = program.live();
        let mut map: Vec<Option<Handle<Expr>>> = vec![None; program.exprs.len()];
        for (h, e) in program.exprs.iter() {
            if !live[h.index()] {
                continue;
            }
            let e = match *e {
                Expr::Input { array, index } => Expr::Input {
                    array: arrays.get(array as usize).map_or(array, |&a| a as u32),
                    index,
                },
                other => other.map_operands(|op| map[op.index()].unwrap_or(op)),
            };
            map[h.index()] = Some(self.add(e));
        }
        program
            .outputs
            .iter()
            .map(|o| {
                o.values
                    .iter()
                    .map(|v| map[v.index()].unwrap_or(*v))
                    .collect()
            })
            .collect()
    }

    /// Appends an output array.
    pub fn output(&mut self, output: OutputArray) {
        self.program.outputs.push(output);
    }

    /// The finished program.
    pub fn finish(self) -> Program {
        self.program
    }

    /// Rebuilds `program` expression by expression through `rewrite`, which gets the
    /// builder and the old expression with operands already mapped to new handles, and
    /// returns the new handle. Outputs are mapped the same way; dead expressions are
    /// skipped.
    pub fn rebuild(
        program: &Program,
        mut rewrite: impl FnMut(&mut Builder, Expr) -> Handle<Expr>,
    ) -> Program {
        let live = program.live();
        let mut b = Builder::new(program.name.clone(), program.inputs.clone());
        let mut map: Vec<Option<Handle<Expr>>> = vec![None; program.exprs.len()];
        for (h, e) in program.exprs.iter() {
            if !live[h.index()] {
                continue;
            }
            let mapped = e.map_operands(|op| map[op.index()].expect("operands precede users"));
            map[h.index()] = Some(rewrite(&mut b, mapped));
        }
        for out in &program.outputs {
            let values = out
                .values
                .iter()
                .map(|v| map[v.index()].expect("outputs are live"))
                .collect();
            b.output(OutputArray {
                values,
                ..out.clone()
            });
        }
        b.finish()
    }
}
