//! `trig`: trigonometric simplification of the output polynomials.
//!
//! ```text
//! k·cos²a·M + k·sin²a·M          ==  k·M                    (Pythagoras)
//! k·cos a·cos b·M − k·sin a·sin b·M  ==  k·cos(a+b)·M
//! k·cos a·cos b·M + k·sin a·sin b·M  ==  k·cos(a−b)·M
//! k·sin a·cos b·M + k·cos a·sin b·M  ==  k·sin(a+b)·M
//! k·sin a·cos b·M − k·cos a·sin b·M  ==  k·sin(a−b)·M
//! ```
//!
//! `M` is any monomial, `k` any coefficient; the two coefficients must agree to
//! a relative 1e-12 (they are floating-point results of the same algebra). A
//! sum angle is computed once, from the cosines and sines of its parts (two
//! multiplications and one addition each for its cosine and its sine, no calls):
//! for parallel axes `c2·c3 − s2·s3` becomes `c23` everywhere. Rules repeat
//! until none applies, so `c23·c4 − s23·s4` becomes `c234`. Equal angles are
//! found through their expansion in the input angles (`(a+b)+c = a+(b+c)`, and
//! `b−a` is `−(a−b)`: same cosine, negated sine). New angles are capped at four
//! per input angle plus sixteen.

use std::collections::HashMap;

use super::{OptLevel, PassInfo};
use crate::sop::{Angle, AngleId, Mono, SopFunction, SopPoly, Sym, SymId, Symbols, Term};

/// The pass's table entry.
pub const INFO: PassInfo = PassInfo {
    name: "trig",
    purpose: "Pythagorean identity and angle sums (c2c3 - s2s3 -> c23, computed once)",
    level: OptLevel::O2,
};

/// Runs the pass.
pub fn run(f: &SopFunction) -> SopFunction {
    let mut g = f.clone();
    let inputs = g
        .symbols
        .angles
        .iter()
        .filter(|a| matches!(a, Angle::Input { .. }))
        .count();
    let max_angles = g.symbols.angles.len().max(inputs * 5 + 16);
    let mut outputs = std::mem::take(&mut g.outputs);
    for out in &mut outputs {
        for p in &mut out.polys {
            loop {
                p.normalize();
                if !step(&mut g.symbols, p, max_angles) {
                    break;
                }
            }
        }
    }
    g.outputs = outputs;
    g
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// `mono · Π sym^delta` (exponents stay ≥ 0; zero exponents dropped).
fn adjust(mono: &Mono, delta: &[(SymId, i32)]) -> Mono {
    let mut m: Vec<(SymId, i64)> = mono.iter().map(|&(s, e)| (s, e as i64)).collect();
    for &(s, d) in delta {
        match m.iter_mut().find(|(x, _)| *x == s) {
            Some(e) => e.1 += d as i64,
            None => m.push((s, d as i64)),
        }
    }
    m.sort_unstable();
    m.into_iter()
        .filter(|&(_, e)| e > 0)
        .map(|(s, e)| (s, e as u32))
        .collect()
}

/// The angle `a ± b`, as `(angle, negated)`: `negated` when the angle found is `−(a ± b)`.
fn sum_angle(
    symbols: &mut Symbols,
    a: AngleId,
    b: AngleId,
    minus: bool,
    max_angles: usize,
) -> Option<(AngleId, bool)> {
    let mut exp = symbols.expand_angle(a);
    for (x, k) in symbols.expand_angle(b) {
        let k = if minus { -k } else { k };
        match exp.iter_mut().find(|(y, _)| *y == x) {
            Some(e) => e.1 += k,
            None => exp.push((x, k)),
        }
    }
    exp.retain(|&(_, k)| k != 0);
    exp.sort_unstable();
    if exp.is_empty() {
        return None;
    }
    let negated: Vec<(AngleId, i64)> = exp.iter().map(|&(x, k)| (x, -k)).collect();
    for id in 0..symbols.angles.len() as AngleId {
        let e = symbols.expand_angle(id);
        if e == exp {
            return Some((id, false));
        }
        if e == negated {
            return Some((id, true));
        }
    }
    if symbols.angles.len() >= max_angles {
        return None;
    }
    Some((symbols.angle(Angle::Sum { a, b, minus }), false))
}

/// One round of rewriting; whether anything changed.
fn step(symbols: &mut Symbols, p: &mut SopPoly, max_angles: usize) -> bool {
    let index: HashMap<Mono, usize> = p
        .terms
        .iter()
        .enumerate()
        .map(|(i, t)| (t.mono.clone(), i))
        .collect();
    let n = p.terms.len();
    let mut dead = vec![false; n];
    let mut born: Vec<Term> = Vec::new();
    let partner = |mono: &Mono, dead: &[bool], i: usize| -> Option<usize> {
        index.get(mono).copied().filter(|&j| j != i && !dead[j])
    };
    'terms: for i in 0..n {
        if dead[i] {
            continue;
        }
        let t = p.terms[i].clone();
        let k = t.coef;
        // Pythagoras: k·c²·M + k·s²·M → k·M.
        for &(s, e) in &t.mono {
            let Sym::Cos(a) = symbols.syms[s as usize] else {
                continue;
            };
            let Some(sin) = symbols.lookup(Sym::Sin(a)) else {
                continue;
            };
            if e < 2 {
                continue;
            }
            let m = adjust(&t.mono, &[(s, -2)]);
            let other = adjust(&m, &[(sin, 2)]);
            if let Some(j) = partner(&other, &dead, i) {
                if close(p.terms[j].coef, k) {
                    dead[i] = true;
                    dead[j] = true;
                    born.push(Term { coef: k, mono: m });
                    continue 'terms;
                }
            }
        }
        // Angle sums, over ordered pairs of trig factors of distinct angles.
        for &(s1, _) in &t.mono {
            for &(s2, _) in &t.mono {
                let (f1, f2) = (symbols.syms[s1 as usize], symbols.syms[s2 as usize]);
                let (cos_cos, a, b) = match (f1, f2) {
                    (Sym::Cos(a), Sym::Cos(b)) if a < b => (true, a, b),
                    (Sym::Sin(a), Sym::Cos(b)) if a != b => (false, a, b),
                    _ => continue,
                };
                let (Some(ca), Some(sa), Some(sb)) = (
                    symbols.lookup(Sym::Cos(a)),
                    symbols.lookup(Sym::Sin(a)),
                    symbols.lookup(Sym::Sin(b)),
                ) else {
                    continue;
                };
                let m = adjust(&t.mono, &[(s1, -1), (s2, -1)]);
                let other = if cos_cos {
                    adjust(&m, &[(sa, 1), (sb, 1)])
                } else {
                    adjust(&m, &[(ca, 1), (sb, 1)])
                };
                let Some(j) = partner(&other, &dead, i) else {
                    continue;
                };
                let pc = p.terms[j].coef;
                // cos·cos − sin·sin = cos(a+b); sin·cos + cos·sin = sin(a+b).
                let minus = if close(pc, if cos_cos { -k } else { k }) {
                    false
                } else if close(pc, if cos_cos { k } else { -k }) {
                    true
                } else {
                    continue;
                };
                let Some((angle, negated)) = sum_angle(symbols, a, b, minus, max_angles) else {
                    continue;
                };
                let (sym, coef) = if cos_cos {
                    (Sym::Cos(angle), k)
                } else {
                    (Sym::Sin(angle), if negated { -k } else { k })
                };
                // Both functions of the angle get symbols, so later rounds can pair them.
                symbols.intern(Sym::Cos(angle));
                symbols.intern(Sym::Sin(angle));
                let id = symbols.intern(sym);
                dead[i] = true;
                dead[j] = true;
                born.push(Term {
                    coef,
                    mono: adjust(&m, &[(id, 1)]),
                });
                continue 'terms;
            }
        }
    }
    if born.is_empty() {
        return false;
    }
    let mut terms: Vec<Term> = p
        .terms
        .drain(..)
        .zip(dead)
        .filter(|(_, d)| !d)
        .map(|(t, _)| t)
        .collect();
    terms.extend(born);
    p.terms = terms;
    true
}
