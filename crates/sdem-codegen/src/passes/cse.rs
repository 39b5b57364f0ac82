//! `cse`: common-subexpression elimination across all outputs, modulo the
//! associativity and commutativity of multiplication.
//!
//! Hash-consing already merges expressions that are written alike. This pass
//! finds products that are *not* written alike but share factors:
//!
//! ```text
//! (a·b)·c  and  (a·c)·d      ==  t·b and t·d with t = a·c computed once
//! ```
//!
//! Every maximal product chain (multiplications whose intermediate results are
//! used only inside the chain) is flattened into a coefficient and a list of
//! factors. Then, repeatedly, a pair of factors that occurs in at least two
//! chains becomes one new product, most frequent pairs first, and the chains
//! use it. Chains are rebuilt with their factors in a canonical order.

use std::collections::HashMap;

use super::{OptLevel, PassInfo};
use crate::ir::{Builder, Expr, Handle, OutputArray, Program};

/// The pass's table entry.
pub const INFO: PassInfo = PassInfo {
    name: "cse",
    purpose: "share common factors of products across all outputs (reassociating chains)",
    level: OptLevel::O2,
};

/// Rounds of pair extraction at most.
const MAX_ROUNDS: usize = 16;

struct Chain {
    coef: f64,
    factors: Vec<u32>,
}

/// Runs the pass.
pub fn run(p: &Program) -> Program {
    let n = p.exprs.len();
    let live = p.live();
    let mut uses = vec![0u32; n];
    let mut mul_uses = vec![0u32; n];
    for (h, e) in p.exprs.iter() {
        if !live[h.index()] {
            continue;
        }
        for op in e.operands() {
            uses[op.index()] += 1;
            if matches!(e, Expr::Mul(..)) {
                mul_uses[op.index()] += 1;
            }
        }
    }
    for out in &p.outputs {
        for v in &out.values {
            uses[v.index()] += 1;
        }
    }
    let is_mul = |i: usize| matches!(p.exprs[Handle::new(i)], Expr::Mul(..));
    let inner: Vec<bool> = (0..n)
        .map(|i| live[i] && is_mul(i) && uses[i] == 1 && mul_uses[i] == 1)
        .collect();

    let mut chains: Vec<Chain> = Vec::new();
    let mut chain_of: HashMap<usize, usize> = HashMap::new();
    for i in 0..n {
        if live[i] && is_mul(i) && !inner[i] {
            let mut chain = Chain {
                coef: 1.0,
                factors: Vec::new(),
            };
            flatten(p, &inner, i, &mut chain);
            chain.factors.sort_unstable();
            chain_of.insert(i, chains.len());
            chains.push(chain);
        }
    }

    let pairs = extract_pairs(&mut chains, n);

    // Rebuild.
    let mut b = Builder::new(p.name.clone(), p.inputs.clone());
    let mut map: Vec<Option<Handle<Expr>>> = vec![None; n];
    let mut pair_handles: Vec<Option<Handle<Expr>>> = vec![None; pairs.len()];
    for (h, e) in p.exprs.iter() {
        let i = h.index();
        if !live[i] || inner[i] {
            continue;
        }
        let new = match chain_of.get(&i) {
            Some(&k) => {
                let chain = &chains[k];
                let mut hs: Vec<Handle<Expr>> = chain
                    .factors
                    .iter()
                    .map(|&f| leaf(&mut b, &map, &pairs, &mut pair_handles, n, f))
                    .collect();
                hs.sort_unstable();
                let mut acc = hs.first().copied();
                for &x in hs.iter().skip(1) {
                    acc = acc.map(|a| b.product(a, x));
                }
                match acc {
                    None => b.constant(chain.coef),
                    Some(x) if chain.coef == 1.0 => x,
                    Some(x) if chain.coef == -1.0 => b.add(Expr::Neg(x)),
                    Some(x) => {
                        let k = b.constant(chain.coef);
                        b.product(k, x)
                    }
                }
            }
            None => b.add(e.map_operands(|op| map[op.index()].unwrap_or(op))),
        };
        map[i] = Some(new);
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

/// Replaces every pair of factors that two or more chains share by a new factor,
/// most shared first, for up to [`MAX_ROUNDS`] rounds; pair k gets id `n + k`.
/// Returns the pairs.
fn extract_pairs(chains: &mut [Chain], n: usize) -> Vec<(u32, u32)> {
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    for _ in 0..MAX_ROUNDS {
        let mut counts: HashMap<(u32, u32), u32> = HashMap::new();
        for c in chains.iter() {
            let f = &c.factors;
            let mut seen: Vec<(u32, u32)> = Vec::new();
            for x in 0..f.len() {
                for y in x + 1..f.len() {
                    seen.push((f[x], f[y]));
                }
            }
            seen.sort_unstable();
            seen.dedup();
            for key in seen {
                *counts.entry(key).or_insert(0) += 1;
            }
        }
        let mut candidates: Vec<((u32, u32), u32)> =
            counts.into_iter().filter(|&(_, c)| c >= 2).collect();
        if candidates.is_empty() {
            break;
        }
        candidates.sort_unstable_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let mut changed = false;
        for ((a, b), _) in candidates {
            let holders: Vec<usize> = (0..chains.len())
                .filter(|&k| contains_pair(&chains[k].factors, a, b))
                .collect();
            if holders.len() < 2 {
                continue;
            }
            let id = (n + pairs.len()) as u32;
            pairs.push((a, b));
            for k in holders {
                let f = &mut chains[k].factors;
                remove_one(f, a);
                remove_one(f, b);
                f.push(id);
                f.sort_unstable();
            }
            changed = true;
        }
        if !changed {
            break;
        }
    }
    pairs
}

/// Collects the factors of the chain rooted at `i` (constants into the coefficient).
fn flatten(p: &Program, inner: &[bool], i: usize, chain: &mut Chain) {
    let Expr::Mul(x, y) = p.exprs[Handle::new(i)] else {
        return;
    };
    for op in [x, y] {
        match p.exprs[op] {
            Expr::Const(c) => chain.coef *= c,
            Expr::Mul(..) if inner[op.index()] => flatten(p, inner, op.index(), chain),
            _ => chain.factors.push(op.index() as u32),
        }
    }
}

fn contains_pair(f: &[u32], a: u32, b: u32) -> bool {
    if a == b {
        f.iter().filter(|&&x| x == a).count() >= 2
    } else {
        f.contains(&a) && f.contains(&b)
    }
}

fn remove_one(f: &mut Vec<u32>, x: u32) {
    if let Some(pos) = f.iter().position(|&y| y == x) {
        f.remove(pos);
    }
}

/// The new handle of a factor: an old expression or an extracted pair.
fn leaf(
    b: &mut Builder,
    map: &[Option<Handle<Expr>>],
    pairs: &[(u32, u32)],
    pair_handles: &mut [Option<Handle<Expr>>],
    n: usize,
    f: u32,
) -> Handle<Expr> {
    let f = f as usize;
    if f < n {
        return map[f].unwrap_or(Handle::new(f));
    }
    let k = f - n;
    if let Some(h) = pair_handles[k] {
        return h;
    }
    let (x, y) = pairs[k];
    let hx = leaf(b, map, pairs, pair_handles, n, x);
    let hy = leaf(b, map, pairs, pair_handles, n, y);
    let h = b.product(hx, hy);
    pair_handles[k] = Some(h);
    h
}
