//! Runtime inertial parameters: the dynamics as polynomials in the state *and*
//! the standard parameters `π`, built from the regressor `Y` (`τ = Y·π`).
//!
//! `π` is a new input array `pi` (p = 10 per body except the root, in the
//! regressor's column order: per body `m, m·c_x, m·c_y, m·c_z, I_xx, I_xy, I_xz,
//! I_yy, I_yz, I_zz`, inertia about the body origin). Since `Y` is linear in
//! `q̈` and quadratic in `q̇`:
//!
//! - `g(q, π) = Y|_{q̇=0, q̈=0} · π`
//! - `c(q, q̇, π) = Y|_{q̈=0} · π − g`
//! - `M_ik(q, π) = Σ_j (∂Y_ij/∂q̈_k) π_j`

use sdem_poly::{Poly, Var, MAX_PLAIN};

use crate::function::{Source, VarMap};
use crate::{Error, Result};

/// The dynamics with `π` as ring variables.
#[derive(Clone, Debug, PartialEq)]
pub struct ParametricDynamics {
    /// `M(q, π)`, n×n row-major.
    pub mass_matrix: Vec<Poly>,
    /// `c(q, q̇, π)`, n.
    pub coriolis: Vec<Poly>,
    /// `g(q, π)`, n.
    pub gravity: Vec<Poly>,
}

/// Adds the ring variables of `pi[0..p]` to `vars` (fresh plain variables after
/// every plain variable in use) and returns them.
pub fn parameter_vars(vars: &mut VarMap, p: usize) -> Result<Vec<Var>> {
    let first = vars
        .iter()
        .filter_map(|(v, _)| match v {
            Var::Plain(i) => Some(i as usize + 1),
            _ => None,
        })
        .max()
        .unwrap_or(0);
    if first + p > MAX_PLAIN {
        return Err(Error::PlainVariables {
            what: format!("{p} runtime parameters"),
            max: MAX_PLAIN,
        });
    }
    Ok((0..p)
        .map(|j| {
            let v = Var::Plain((first + j) as u16);
            vars.insert(v, Source::value("pi", j));
            v
        })
        .collect())
}

/// `M`, `c` and `g` as polynomials in the state and `pi`, from the regressor `y`
/// (n×p row-major); `qd[k]`, `qdd[k]` are the ring variables of `q̇_k`, `q̈_k`
/// (`None` where the regressor has none) and `pi` those of the parameters.
pub fn parametric_dynamics(
    y: &[Poly],
    n: usize,
    qd: &[Option<Var>],
    qdd: &[Option<Var>],
    pi: &[Var],
) -> Result<ParametricDynamics> {
    let p = pi.len();
    if y.len() != n * p || qd.len() != n || qdd.len() != n {
        return Err(Error::Size {
            what: "the regressor".into(),
            found: y.len(),
            expected: format!("{n}×{p}"),
        });
    }
    let zero = Poly::zero();
    let set_zero = |poly: &Poly, vs: &[Option<Var>]| {
        vs.iter()
            .flatten()
            .fold(poly.clone(), |acc, &v| acc.subs(v, &zero))
    };
    let dot = |row: &mut dyn Iterator<Item = Poly>| {
        let mut acc = Poly::zero();
        for (yj, &v) in row.zip(pi) {
            acc.add_product(&yj, &Poly::var(v));
        }
        acc
    };
    let mut mass_matrix = Vec::with_capacity(n * n);
    let mut coriolis = Vec::with_capacity(n);
    let mut gravity = Vec::with_capacity(n);
    for i in 0..n {
        let row = &y[i * p..(i + 1) * p];
        let no_qdd: Vec<Poly> = row.iter().map(|e| set_zero(e, qdd)).collect();
        let g = dot(&mut no_qdd.iter().map(|e| set_zero(e, qd)));
        let c = &dot(&mut no_qdd.into_iter()) - &g;
        for v in qdd {
            mass_matrix.push(match *v {
                Some(v) => dot(&mut row.iter().map(|e| e.diff(v))),
                None => Poly::zero(),
            });
        }
        coriolis.push(c);
        gravity.push(g);
    }
    Ok(ParametricDynamics {
        mass_matrix,
        coriolis,
        gravity,
    })
}
