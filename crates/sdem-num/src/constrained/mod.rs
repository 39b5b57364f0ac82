//! Closed kinematic chains: forward dynamics under loop-closure constraints, projection
//! onto the constraint manifold and inverse dynamics of the actuated joints.
//!
//! A closed chain is a tree (coordinates `q`, `dof = n`) plus `m` loop-closure equations
//! `Φ(q) = 0`. Its motion obeys
//!
//! ```text
//! D q̈ + h + g + Φ_qᵀ λ = τ,        Φ_q q̈ = γ      (γ = −(Φ_q q̇)_q q̇)
//! ```
//!
//! so `−Φ_qᵀ λ` is the constraint force. The equations of a loop may be redundant (a
//! planar loop closed by a revolute closure has 5 equations, 2 of them independent):
//! every solver works with the numerical rank `r` of `Φ_q` from its SVD (faer), and the
//! mobility is `n − r`.
//!
//! - [`augment`]: Lagrange multipliers, `[D Φ_qᵀ; Φ_q 0][q̈; λ] = [τ − h − g; γ̂]`;
//! - [`reduce`]: reduction to independent coordinates with an SVD null-space basis (or a
//!   partition into independent and dependent joints), with a singular-configuration
//!   diagnostic;
//! - [`project`]: Gauss–Newton projection of `q` and `q̇` back onto `Φ = 0`, `Φ_q q̇ = 0`;
//! - [`inverse`]: inverse dynamics of the actuated joints, and for redundantly actuated
//!   chains a minimum-norm torque distribution within torque limits (a QP, clarabel).
//!
//! # Baumgarte stabilisation
//!
//! Integrating `Φ_q q̈ = γ` lets the drift in `Φ` and `Φ̇` grow. Both solvers replace `γ` by
//!
//! ```text
//! γ̂ = γ − 2α Φ̇ − β² Φ,     Φ̇ = Φ_q q̇,
//! ```
//!
//! so that the residual obeys `Φ̈ + 2α Φ̇ + β² Φ = 0`. With `α = β` the drift decays
//! critically damped with time constant `1/α`. Large gains make the equations stiff (an
//! explicit method then needs `h ≲ 1/α`); zero gains give the unstabilised index-1 form.
//! The default, `α = β = 10 s⁻¹`, suits steps of 0.1–10 ms; combined with
//! [`project`]ion after each step it keeps `‖Φ‖` at round-off.

pub mod augment;
pub mod inverse;
pub mod project;
pub mod reduce;

use crate::error::SolverResult;
use crate::model_trait::DynamicsModel;

/// Baumgarte gains (s⁻¹): `γ̂ = γ − 2α Φ_q q̇ − β² Φ` (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Baumgarte {
    /// Velocity gain `α`.
    pub alpha: f64,
    /// Position gain `β`.
    pub beta: f64,
}

impl Baumgarte {
    /// No stabilisation (`α = β = 0`).
    pub const NONE: Baumgarte = Baumgarte {
        alpha: 0.0,
        beta: 0.0,
    };
}

impl Default for Baumgarte {
    fn default() -> Self {
        Baumgarte {
            alpha: 10.0,
            beta: 10.0,
        }
    }
}

/// Everything a constrained solve evaluates at one state, in reusable buffers.
#[derive(Clone, Debug)]
pub(crate) struct Terms {
    pub n: usize,
    pub m: usize,
    /// `D`, row-major.
    pub d: Vec<f64>,
    /// `h + g`.
    pub bias: Vec<f64>,
    /// `Φ`.
    pub phi: Vec<f64>,
    /// `Φ_q`, row-major.
    pub phi_q: Vec<f64>,
    /// `γ̂` (stabilised).
    pub gamma: Vec<f64>,
}

impl Terms {
    pub fn new(n: usize, m: usize) -> Terms {
        Terms {
            n,
            m,
            d: vec![0.0; n * n],
            bias: vec![0.0; n],
            phi: vec![0.0; m],
            phi_q: vec![0.0; m * n],
            gamma: vec![0.0; m],
        }
    }

    /// Evaluates `D`, `h + g`, `Φ`, `Φ_q` and the stabilised `γ̂`.
    pub fn evaluate(
        &mut self,
        model: &mut dyn DynamicsModel,
        q: &[f64],
        qd: &[f64],
        gains: Baumgarte,
    ) -> SolverResult<()> {
        model.mass_matrix(q, &mut self.d)?;
        model.bias(q, qd, &mut self.bias)?;
        self.evaluate_constraints(model, q, qd, gains)
    }

    /// Evaluates `Φ`, `Φ_q` and the stabilised `γ̂` only.
    pub fn evaluate_constraints(
        &mut self,
        model: &mut dyn DynamicsModel,
        q: &[f64],
        qd: &[f64],
        gains: Baumgarte,
    ) -> SolverResult<()> {
        model.constraint_residual(q, &mut self.phi)?;
        model.constraint_jacobian(q, &mut self.phi_q)?;
        model.constraint_gamma(q, qd, &mut self.gamma)?;
        let n = self.n;
        for i in 0..self.m {
            let phi_dot: f64 = (0..n).map(|j| self.phi_q[i * n + j] * qd[j]).sum();
            self.gamma[i] -= 2.0 * gains.alpha * phi_dot + gains.beta * gains.beta * self.phi[i];
        }
        Ok(())
    }
}
