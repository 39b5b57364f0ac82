//! The velocity terms, eq. (3): `h_ikm` and `h_i(q, q̇) = Σ_k Σ_m h_ikm q̇_k q̇_m`.
//!
//! Two independent ways, selectable by [`crate::CoriolisMethod`]:
//!
//! - **Christoffel** (default): `h_ikm = ½(∂D_ik/∂q_m + ∂D_im/∂q_k − ∂D_km/∂q_i)`
//!   by exact polynomial differentiation of the mass matrix.
//! - **Direct**: `h_ikm = Σ_j tr(U_jkm J_j U_jiᵀ)`, with
//!   `U_jkm = ∂²T_j/∂q_k∂q_m = W_a W_b T_j` (`a` the shallower, `b` the deeper of
//!   `k, m`), summed as a composite over the subtree of the deepest of
//!   `i, k, m` and evaluated in that body's frame:
//!   `−ω_aᵀ Σ (ω_i × ω_b) + (ω_i × h)·(ω_a × v_b) + v_i·(ω_a × (ω_b × h)) +
//!   m v_i·(ω_a × v_b)`.
//!
//! Both are zero unless `i, k, m` lie on one path from the root.

use std::collections::HashMap;

use sdem_poly::{Poly, Var};

use super::mass::Composite;
use super::{parallel, sum_tree};
use crate::kinematics::{cross, dot, mac, msub, Kinematics, PolyVec3};
use crate::poly_matrix::PolyMatrix;
use crate::robot::{JointKind, Robot};
use crate::symbols::Symbols;

/// `h_ikm` for all `i, k, m`, dense, symmetric in `k, m`.
#[derive(Clone, Debug, PartialEq)]
pub struct Christoffel {
    n: usize,
    data: Vec<Poly>,
}

impl Christoffel {
    pub(crate) fn zeros(n: usize) -> Christoffel {
        Christoffel {
            n,
            data: vec![Poly::zero(); n * n * n],
        }
    }

    /// The number of coordinates.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// `h_ikm`; panics when an index is out of range.
    pub fn get(&self, i: usize, k: usize, m: usize) -> &Poly {
        assert!(i < self.n && k < self.n && m < self.n, "index out of range");
        &self.data[(i * self.n + k) * self.n + m]
    }

    pub(crate) fn set(&mut self, i: usize, k: usize, m: usize, p: Poly) {
        let n = self.n;
        if k != m {
            self.data[(i * n + m) * n + k] = p.clone();
        }
        self.data[(i * n + k) * n + m] = p;
    }

    /// Total terms over the entries with `k ≤ m`.
    pub fn term_count(&self) -> usize {
        let n = self.n;
        let mut t = 0;
        for i in 0..n {
            for k in 0..n {
                for m in k..n {
                    t += self.get(i, k, m).len();
                }
            }
        }
        t
    }

    /// The entries with `k ≤ m`, as `(i, k, m, h_ikm)`.
    pub fn upper(&self) -> impl Iterator<Item = (usize, usize, usize, &Poly)> + '_ {
        let n = self.n;
        (0..n).flat_map(move |i| {
            (0..n).flat_map(move |k| (k..n).map(move |m| (i, k, m, self.get(i, k, m))))
        })
    }
}

/// The joint whose coordinate variable `v` is, among the first `n` joints.
fn joint_of(v: Var, symbols: &Symbols) -> Option<usize> {
    let n = symbols.joint_count();
    match v {
        Var::Cos(i) | Var::Sin(i) => Some(i as usize).filter(|&j| j < n),
        Var::Plain(p) => {
            let j = p as usize;
            (j < n && symbols.kind(j) == JointKind::Prismatic).then_some(j)
        }
    }
}

/// `h_ikm` by Christoffel symbols of the (full-coordinate) mass matrix.
pub(crate) fn christoffel(
    symbols: &Symbols,
    d: &PolyMatrix,
    mut progress: impl FnMut(usize, usize),
) -> Christoffel {
    let n = d.rows();
    // ∂D_ab/∂q_m for a ≤ b, for the joints m whose variables occur in D_ab.
    let mut derivs: HashMap<(usize, usize, usize), Poly> = HashMap::new();
    for a in 0..n {
        for b in a..n {
            let e = d.get(a, b);
            let mut joints: Vec<usize> = e
                .vars()
                .into_iter()
                .filter_map(|v| joint_of(v, symbols))
                .collect();
            joints.sort_unstable();
            joints.dedup();
            for m in joints {
                derivs.insert((a, b, m), symbols.diff_joint(e, m));
            }
        }
    }
    let get = |a: usize, b: usize, m: usize| derivs.get(&(a.min(b), a.max(b), m));
    let mut out = Christoffel::zeros(n);
    for i in 0..n {
        for k in 0..n {
            for m in k..n {
                let mut h = Poly::zero();
                if let Some(p) = get(i, k, m) {
                    h.add_scaled(p, 0.5);
                }
                if let Some(p) = get(i, m, k) {
                    h.add_scaled(p, 0.5);
                }
                if let Some(p) = get(k, m, i) {
                    h.add_scaled(p, -0.5);
                }
                if !h.is_zero() {
                    out.set(i, k, m, h);
                }
            }
        }
        progress(i + 1, n);
    }
    out
}

/// `h_ikm` directly from the second derivatives of the body transforms.
pub(crate) fn direct(
    robot: &Robot,
    kin: &Kinematics,
    comps: &[Composite],
    mut progress: impl FnMut(usize, usize),
) -> Christoffel {
    let n = robot.joints.len();
    let mut out = Christoffel::zeros(n);
    for jd in 0..n {
        let b = robot.joints[jd].child;
        let path = &kin.paths[b];
        let tw = &kin.body_twists[b];
        let comp = &comps[b];
        let last = path.len() - 1;
        let w_cross_h: Vec<PolyVec3> = tw.iter().map(|t| cross(&t.angular, &comp.first)).collect();
        for pi in 0..path.len() {
            for pa in 0..path.len() {
                for pb in pa..path.len() {
                    if pi.max(pb) != last {
                        continue;
                    }
                    let (si, sa, sb) = (&tw[pi], &tw[pa], &tw[pb]);
                    // −ω_aᵀ Σ (ω_i × ω_b)
                    let x = cross(&si.angular, &sb.angular);
                    let mut sx: PolyVec3 = Default::default();
                    for (r, e) in sx.iter_mut().enumerate() {
                        for k in 0..3 {
                            mac(e, &comp.second[r][k], &x[k]);
                        }
                    }
                    let mut h = Poly::zero();
                    for k in 0..3 {
                        msub(&mut h, &sa.angular[k], &sx[k]);
                    }
                    // (ω_i × h)·(ω_a × v_b) + m v_i·(ω_a × v_b)
                    let y = cross(&sa.angular, &sb.linear);
                    h += &dot(&w_cross_h[pi], &y);
                    h.add_scaled(&dot(&si.linear, &y), comp.mass);
                    // v_i·(ω_a × (ω_b × h))
                    h += &dot(&si.linear, &cross(&sa.angular, &w_cross_h[pb]));
                    if !h.is_zero() {
                        out.set(path[pi], path[pa], path[pb], h);
                    }
                }
            }
        }
        progress(jd + 1, n);
    }
    out
}

/// `h_i = Σ_k h_ikk q̇_k² + 2 Σ_{k<m} h_ikm q̇_k q̇_m` in the full coordinates.
pub(crate) fn velocity_vector(symbols: &Symbols, t: &Christoffel) -> Vec<Poly> {
    let n = t.dim();
    let order: Vec<usize> = (0..n).collect();
    let row = |i: usize| {
        let mut parts = Vec::new();
        for k in 0..n {
            for m in k..n {
                let h = t.get(i, k, m);
                if h.is_zero() {
                    continue;
                }
                let factor = if k == m { 1.0 } else { 2.0 };
                let qq = Poly::var(symbols.qd(k)) * Poly::var(symbols.qd(m)).scale(factor);
                let mut p = Poly::zero();
                p.add_product(h, &qq);
                parts.push(p);
            }
        }
        sum_tree(parts)
    };
    parallel::map(n, &order, parallel::threads(), row, |_, _| {})
}
