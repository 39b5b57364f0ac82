//! Differentiation and substitution.

use std::collections::BTreeMap;

use crate::monomial::Monomial;
use crate::poly::{push_reduced, Poly};
use crate::var::Var;

impl Poly {
    /// `d/dq_i` where `c_i = cos q_i`, `s_i = sin q_i`: `dc_i = -s_i dq_i`,
    /// `ds_i = c_i dq_i`, re-canonicalised.
    pub fn diff_trig(&self, i: u16) -> Poly {
        let (cv, sv) = (Var::Cos(i), Var::Sin(i));
        let mut raw = Vec::with_capacity(2 * self.len());
        for (c, m) in self.terms() {
            let (a, b) = (m.exponent(cv), m.exponent(sv));
            if a == 0 && b == 0 {
                continue;
            }
            let rest: Vec<(Var, u32)> =
                m.exponents().filter(|&(v, _)| v != cv && v != sv).collect();
            if a > 0 {
                // -a c^(a-1) s^(b+1)
                let f = rest.iter().copied().chain([(cv, a - 1), (sv, b + 1)]);
                push_reduced(&mut raw, -(a as f64) * c, Monomial::from_exponents(f));
            }
            if b > 0 {
                // b c^(a+1) s^(b-1)
                let f = rest.iter().copied().chain([(cv, a + 1), (sv, b - 1)]);
                push_reduced(&mut raw, b as f64 * c, Monomial::from_exponents(f));
            }
        }
        Poly::from_terms(raw.into_iter().map(|(m, c)| (c, m)))
    }

    /// `d/dx_i` of plain variable `i` (power rule).
    pub fn diff_plain(&self, i: u16) -> Poly {
        let v = Var::Plain(i);
        Poly::from_terms(self.terms().filter_map(|(c, m)| {
            let e = m.exponent(v);
            (e > 0).then(|| {
                let f = m
                    .exponents()
                    .map(|(w, we)| (w, if w == v { we - 1 } else { we }));
                (e as f64 * c, Monomial::from_exponents(f))
            })
        }))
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
