//! Differentiation and substitution.

use std::collections::BTreeMap;

use std::sync::Arc;

use crate::kernel::{self, by_stride};
use crate::layout::{bit_len, Layout};
use crate::monomial::Monomial;
use crate::poly::Poly;
use crate::var::Var;

impl Poly {
    /// `d/dq_i` where `c_i = cos q_i`, `s_i = sin q_i`: `dc_i = -s_i dq_i`,
    /// `ds_i = c_i dq_i`, re-canonicalised.
    pub fn diff_trig(&self, i: u16) -> Poly {
        let l = &*self.layout;
        let (cv, sv) = (Var::Cos(i), Var::Sin(i));
        if l.index(cv).is_none() && l.index(sv).is_none() {
            return Poly::zero();
        }
        // Working layout: room for one more cosine; the sine stays <= 1
        // because s^2 is rewritten on the spot.
        let cap_c = l.index(cv).map_or(0, |k| l.capacity(k));
        let pair = Layout::new(vec![cv, sv], vec![bit_len(cap_c + 1), 1]);
        let w = l.merged(&pair, |x, y| x.max(y));
        let keys = l.repack(&self.keys, &w);
        let (kc, ks) = (w.index(cv).unwrap(), w.index(sv).unwrap());
        let n = w.stride;
        let mut out_keys = Vec::with_capacity(2 * keys.len());
        let mut out_coefs = Vec::with_capacity(2 * self.len());
        for (key, &c) in keys.chunks_exact(n).zip(&self.coefs) {
            let (a, b) = (w.get(key, kc), w.get(key, ks));
            if a == 0 && b == 0 {
                continue;
            }
            let mut base = key.to_vec();
            w.clear(&mut base, kc);
            w.clear(&mut base, ks);
            let mut emit = |cos: u64, sin: u64, coef: f64| {
                let start = out_keys.len();
                out_keys.extend_from_slice(&base);
                w.add(&mut out_keys[start..], kc, cos);
                w.add(&mut out_keys[start..], ks, sin);
                out_coefs.push(coef);
            };
            let af = a as f64;
            if a > 0 {
                // -a c^(a-1) s^(b+1), with s^2 = 1 - c^2 when b = 1
                if b == 0 {
                    emit(a - 1, 1, -af * c);
                } else {
                    emit(a - 1, 0, -af * c);
                    emit(a + 1, 0, af * c);
                }
            }
            if b == 1 {
                // c^(a+1)
                emit(a + 1, 0, c);
            }
        }
        let flat = by_stride!(n, kernel::collect(&out_keys, &out_coefs));
        Poly::from_flat(Arc::new(w), flat)
    }

    /// `d/dx_i` of plain variable `i` (power rule).
    pub fn diff_plain(&self, i: u16) -> Poly {
        let l = &self.layout;
        let Some(k) = l.index(Var::Plain(i)) else {
            return Poly::zero();
        };
        let n = l.stride;
        let mut out_keys = Vec::with_capacity(self.keys.len());
        let mut out_coefs = Vec::with_capacity(self.len());
        for (key, &c) in self.keys.chunks_exact(n).zip(&self.coefs) {
            let e = l.get(key, k);
            if e > 0 {
                let start = out_keys.len();
                out_keys.extend_from_slice(key);
                out_keys[start + l.word[k]] -= 1 << l.shift[k];
                out_coefs.push(e as f64 * c);
            }
        }
        // Lowering one exponent of every term by one keeps the lexicographic
        // order and keeps distinct keys distinct: the result is sorted.
        Poly::from_flat(l.clone(), (out_keys, out_coefs))
    }

    /// The derivative along `v`: `Cos(i)` or `Sin(i)` mean `d/dq_i`
    /// ([`Poly::diff_trig`]), `Plain(i)` means `d/dx_i` ([`Poly::diff_plain`]).
    pub fn diff(&self, v: Var) -> Poly {
        match v {
            Var::Cos(i) | Var::Sin(i) => self.diff_trig(i),
            Var::Plain(i) => self.diff_plain(i),
        }
    }

    /// Substitutes `by` for the variable `v` in the canonical form.
    ///
    /// For a trig variable this acts on the canonical representation (where
    /// `Sin(i)` occurs at most linearly); it is a ring map exactly when the
    /// substitute keeps `c_i² + s_i² = 1`, e.g. `Cos(i) -> Cos(j)` together
    /// with `Sin(i) -> Sin(j)`, or an angle sum `c_i -> c_j c_k - s_j s_k`.
    pub fn subs(&self, v: Var, by: &Poly) -> Poly {
        let mut groups: BTreeMap<u32, Vec<(f64, Monomial)>> = BTreeMap::new();
        for (c, m) in self.terms() {
            let e = m.exponent(v);
            let rest = if e == 0 {
                m
            } else {
                Monomial::from_exponents(m.exponents().filter(|&(w, _)| w != v))
            };
            groups.entry(e).or_default().push((c, rest));
        }
        let mut result = Poly::zero();
        let mut power = Poly::one();
        let mut power_e = 0;
        for (e, terms) in groups {
            while power_e < e {
                power = &power * by;
                power_e += 1;
            }
            result.add_product(&Poly::from_terms(terms), &power);
        }
        result
    }
}
