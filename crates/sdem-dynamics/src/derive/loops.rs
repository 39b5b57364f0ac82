//! Loop-closure equations (CONTRACTS §4): `Φ(q)`, `Φ_q = ∂Φ/∂q` and
//! `γ = −(Φ_q q̇)_q q̇`, all by exact polynomial arithmetic in the full
//! coordinates (projected onto the independent ones afterwards).

use sdem_poly::Poly;

use super::sum_tree;
use crate::kinematics::{dot, PolyTransform};
use crate::poly_matrix::PolyMatrix;
use crate::robot::LoopKind;
use crate::symbols::Symbols;

/// Column `c` of a rotation.
fn axis(t: &PolyTransform, c: usize) -> [Poly; 3] {
    [
        t.rotation[0][c].clone(),
        t.rotation[1][c].clone(),
        t.rotation[2][c].clone(),
    ]
}

/// `Φ` for frames with world poses `a`, `b`.
pub(crate) fn residual(kind: LoopKind, a: &PolyTransform, b: &PolyTransform) -> Vec<Poly> {
    let mut phi: Vec<Poly> = (0..3)
        .map(|i| &a.translation[i] - &b.translation[i])
        .collect();
    let (xa, ya, za) = (axis(a, 0), axis(a, 1), axis(a, 2));
    let (xb, yb, zb) = (axis(b, 0), axis(b, 1), axis(b, 2));
    match kind {
        LoopKind::Point => {}
        LoopKind::Revolute => {
            phi.push(dot(&xb, &za));
            phi.push(dot(&yb, &za));
        }
        LoopKind::Weld => {
            phi.push((dot(&za, &yb) - dot(&ya, &zb)).scale(0.5));
            phi.push((dot(&xa, &zb) - dot(&za, &xb)).scale(0.5));
            phi.push((dot(&ya, &xb) - dot(&xa, &yb)).scale(0.5));
        }
    }
    phi
}

/// `Φ_q` (rows = equations, columns = all N joints).
pub(crate) fn jacobian(symbols: &Symbols, phi: &[Poly]) -> PolyMatrix {
    let n = symbols.joint_count();
    let mut j = PolyMatrix::zeros(phi.len(), n);
    for (r, p) in phi.iter().enumerate() {
        for k in 0..n {
            *j.get_mut(r, k) = symbols.diff_joint(p, k);
        }
    }
    j
}

/// `γ = −Σ_k ∂(Φ_q q̇)/∂q_k · q̇_k`.
pub(crate) fn gamma(symbols: &Symbols, phi_q: &PolyMatrix) -> Vec<Poly> {
    let n = symbols.joint_count();
    let qd: Vec<Poly> = (0..n).map(|k| Poly::var(symbols.qd(k))).collect();
    (0..phi_q.rows())
        .map(|r| {
            let parts: Vec<Poly> = (0..n)
                .filter(|&k| !phi_q.get(r, k).is_zero())
                .map(|k| phi_q.get(r, k) * &qd[k])
                .collect();
            let w = sum_tree(parts);
            let parts: Vec<Poly> = (0..n)
                .map(|k| symbols.diff_joint(&w, k) * &qd[k])
                .filter(|p| !p.is_zero())
                .collect();
            -sum_tree(parts)
        })
        .collect()
}
