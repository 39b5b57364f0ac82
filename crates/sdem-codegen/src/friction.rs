//! Joint friction in the generated code: `τ_f,j = F_v q̇_j + F_c sign(q̇_j)` on the
//! joints whose friction the robot models.
//!
//! The polynomial ring has no `sign`, so `sign(q̇_j)` is a ring variable of its own, a
//! fresh plain variable whose [`Source`] is [`Source::Sign`] of `qd[j]`; the IR computes
//! it with [`Expr::Sign`]. Then the friction is a polynomial like every other term:
//!
//! - `inverse_dynamics` returns `τ = M q̈ + c + g + τ_f` and `forward_dynamics` solves
//!   `M q̈ = τ − (c + g + τ_f)`; `coriolis` and `gravity` stay as they are, and the
//!   function `friction(qd, tau_f)` gives `τ_f` alone;
//! - the regressor gains two columns per joint with friction, all viscous columns `q̇_j`
//!   first, then all Coulomb columns `sign(q̇_j)`, so that `τ = Y π` with `π` the standard
//!   inertial parameters followed by `F_v` of those joints, then their `F_c`;
//! - with runtime parameters the coefficients are those last entries of `pi`;
//! - the Newton–Euler route adds the same terms to its program ([`add_to`]).
//!
//! Derivatives treat `sign(q̇)` as constant (its derivative is zero wherever it exists).

use sdem_dynamics::Robot;
use sdem_poly::{Poly, Var, MAX_PLAIN};

use crate::function::{Source, VarMap};
use crate::ir::{Builder, Expr, Handle};
use crate::{Error, Result};

/// The friction of one independent coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointFriction {
    /// The coordinate (index into `q`, `qd`).
    pub coordinate: usize,
    /// `F_v`.
    pub viscous: f64,
    /// `F_c`.
    pub coulomb: f64,
    /// The ring variable of `q̇`.
    pub qd: Var,
    /// The ring variable of `sign(q̇)`.
    pub sign: Var,
}

/// The joints with friction, in coordinate order, and their torque.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct FrictionOutputs {
    /// One entry per joint with friction.
    pub joints: Vec<JointFriction>,
    /// `τ_f`, n polynomials (empty when no joint has friction): the model's coefficients,
    /// or the runtime parameters' ([`FrictionOutputs::torque_with`]).
    pub torque: Vec<Poly>,
}

impl FrictionOutputs {
    /// The friction of `robot`'s joints, with a `sign` ring variable per joint added to
    /// `vars` (fresh plain variables after every one in use); `qd[k]` is the ring
    /// variable of `q̇_k`.
    pub fn of(robot: &Robot, vars: &mut VarMap, qd: &[Option<Var>]) -> Result<FrictionOutputs> {
        let independent = robot.independent_joints();
        let first = vars
            .iter()
            .filter_map(|(v, _)| match v {
                Var::Plain(i) => Some(i as usize + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0);
        let mut joints = Vec::new();
        for (k, j) in robot.friction_joints().into_iter().enumerate() {
            let f = robot.joints[j].friction.unwrap_or_default();
            let coordinate = independent.iter().position(|&i| i == j).ok_or_else(|| {
                Error::FrictionOnDependent {
                    joint: robot.joints[j].name.clone(),
                }
            })?;
            let qd =
                qd.get(coordinate)
                    .copied()
                    .flatten()
                    .ok_or_else(|| Error::NoRingVariable {
                        array: "qd".into(),
                        index: coordinate,
                    })?;
            let next = first + k;
            if next >= MAX_PLAIN {
                return Err(Error::PlainVariables {
                    what: format!("the friction of {} joints", robot.friction_joints().len()),
                    max: MAX_PLAIN,
                });
            }
            let sign = Var::Plain(next as u16);
            vars.insert(sign, Source::sign("qd", coordinate));
            joints.push(JointFriction {
                coordinate,
                viscous: f.viscous,
                coulomb: f.coulomb,
                qd,
                sign,
            });
        }
        let mut out = FrictionOutputs {
            joints,
            torque: Vec::new(),
        };
        if !out.is_empty() {
            out.torque = out.constant_torque(robot.dof());
        }
        Ok(out)
    }

    /// Whether no joint has friction.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// The number of friction parameters, `2 F`.
    pub fn parameters(&self) -> usize {
        2 * self.joints.len()
    }

    /// `τ_f` (n polynomials) with the model's own coefficients.
    pub fn constant_torque(&self, n: usize) -> Vec<Poly> {
        let mut tau = vec![Poly::zero(); n];
        for f in &self.joints {
            let t = &mut tau[f.coordinate];
            t.add_scaled(&Poly::var(f.qd), f.viscous);
            t.add_scaled(&Poly::var(f.sign), f.coulomb);
        }
        tau
    }

    /// `τ_f` (n polynomials) with the coefficients the ring variables `pi` (`2 F`: the
    /// viscous ones, then the Coulomb ones).
    pub fn torque_with(&self, n: usize, pi: &[Var]) -> Vec<Poly> {
        let nf = self.joints.len();
        let mut tau = vec![Poly::zero(); n];
        for (k, f) in self.joints.iter().enumerate() {
            let t = &mut tau[f.coordinate];
            t.add_product(&Poly::var(f.qd), &Poly::var(pi[k]));
            t.add_product(&Poly::var(f.sign), &Poly::var(pi[nf + k]));
        }
        tau
    }

    /// The regressor `y` (n × p, row-major) with the `2 F` friction columns appended;
    /// returns the new column count.
    pub fn extend_regressor(&self, y: &mut Vec<Poly>, n: usize, p: usize) -> usize {
        let nf = self.joints.len();
        let cols = p + 2 * nf;
        let mut out = Vec::with_capacity(n * cols);
        for i in 0..n {
            out.extend(y[i * p..(i + 1) * p].iter().cloned());
            for f in &self.joints {
                out.push(if f.coordinate == i {
                    Poly::var(f.qd)
                } else {
                    Poly::zero()
                });
            }
            for f in &self.joints {
                out.push(if f.coordinate == i {
                    Poly::var(f.sign)
                } else {
                    Poly::zero()
                });
            }
        }
        *y = out;
        cols
    }
}

/// Adds `τ_f` to `values` (one handle per coordinate) in a program being built, reading
/// `q̇` from input array `qd`.
pub fn add_to(b: &mut Builder, friction: &FrictionOutputs, qd: usize, values: &mut [Handle<Expr>]) {
    for f in &friction.joints {
        let v = b.input(qd, f.coordinate);
        let s = b.add(Expr::Sign(v));
        let fv = b.constant(f.viscous);
        let fc = b.constant(f.coulomb);
        let viscous = b.product(fv, v);
        let coulomb = b.product(fc, s);
        let term = b.sum(viscous, coulomb);
        let slot = &mut values[f.coordinate];
        *slot = b.sum(*slot, term);
    }
}
