//! `schedule`: order the expressions so few temporaries are live at once.
//!
//! The arena is re-laid out in depth-first post-order from the outputs, output
//! element by output element, visiting the operand that needs more registers
//! first (Sethi–Ullman numbering): each value is computed shortly before its
//! use, and each output element is complete, and stored, as early as possible.
//! The set of expressions and their values do not change, only their order.

use super::{OptLevel, PassInfo};
use crate::ir::{Builder, Expr, Handle, OutputArray, Program};

/// The pass's table entry.
pub const INFO: PassInfo = PassInfo {
    name: "schedule",
    purpose: "reorder expressions depth-first from the outputs to keep few temporaries live",
    level: OptLevel::O2,
};

/// Runs the pass.
pub fn run(p: &Program) -> Program {
    let n = p.exprs.len();
    let mut need = vec![0u32; n];
    for (h, e) in p.exprs.iter() {
        let ops: Vec<u32> = e.operands().map(|o| need[o.index()]).collect();
        need[h.index()] = match ops.as_slice() {
            [] => 1,
            [a] => *a,
            [a, b] if a == b => a + 1,
            [a, b] => *a.max(b),
            _ => 1,
        };
    }
    let mut order: Vec<usize> = Vec::with_capacity(n);
    let mut visited = vec![false; n];
    let mut stack: Vec<(usize, bool)> = Vec::new();
    for out in &p.outputs {
        for v in &out.values {
            stack.push((v.index(), false));
            while let Some((i, expanded)) = stack.pop() {
                if visited[i] {
                    continue;
                }
                if expanded {
                    visited[i] = true;
                    order.push(i);
                    continue;
                }
                stack.push((i, true));
                let mut ops: Vec<usize> = p.exprs[Handle::new(i)]
                    .operands()
                    .map(|o| o.index())
                    .collect();
                // Visit the needier operand first: it is pushed last.
                ops.sort_by_key(|&o| need[o]);
                for o in ops {
                    if !visited[o] {
                        stack.push((o, false));
                    }
                }
            }
        }
    }
    let mut b = Builder::new(p.name.clone(), p.inputs.clone());
    let mut map: Vec<Option<Handle<Expr>>> = vec![None; n];
    for i in order {
        let e = p.exprs[Handle::new(i)].map_operands(|o| map[o.index()].unwrap_or(o));
        map[i] = Some(b.add(e));
    }
    for out in &p.outputs {
        b.output(OutputArray {
            values: out
                .values
                .iter()
                .map(|v| map[v.index()].unwrap_or(*v))
                .collect(),
            ..out.clone()
        });
    }
    b.finish()
}

/// The most values (everything but constants) live at once when the program runs
/// in arena order, each output element stored as soon as it is computed.
pub fn max_live(p: &Program) -> usize {
    let n = p.exprs.len();
    let live = p.live();
    let mut last = vec![None::<usize>; n];
    for (h, e) in p.exprs.iter() {
        if live[h.index()] {
            for o in e.operands() {
                last[o.index()] = Some(h.index());
            }
        }
    }
    let mut delta = vec![0i64; n + 1];
    for (h, e) in p.exprs.iter() {
        let i = h.index();
        if !live[i] || matches!(e, Expr::Const(_)) {
            continue;
        }
        delta[i] += 1;
        delta[last[i].unwrap_or(i) + 1] -= 1;
    }
    let (mut cur, mut best) = (0i64, 0i64);
    for d in delta {
        cur += d;
        best = best.max(cur);
    }
    best as usize
}
