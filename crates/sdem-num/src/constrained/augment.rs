//! Forward dynamics of a closed chain by augmentation (Lagrange multipliers):
//!
//! ```text
//! [ D   Φ_qᵀ ] [ q̈ ]   [ τ − h − g ]
//! [ Φ_q  0   ] [ λ  ] = [ γ̂         ]
//! ```
//!
//! with `γ̂` Baumgarte-stabilised ([`Baumgarte`]). Redundant loop equations would make
//! this matrix singular, so the constraint rows are first compressed to their `r`
//! independent combinations `Φ̃ = U_rᵀ Φ_q`, `γ̃ = U_rᵀ γ̂` (the leading left singular
//! vectors of `Φ_q`); the `(n + r)`-square system is solved by faer's LU and the
//! multipliers of the original rows are the minimum-norm `λ = U_r λ̃`.

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::{Baumgarte, Terms};
use crate::error::{check_len, SolverError, SolverResult};
use crate::linalg::{from_row_major, Decomposition};
use crate::model_trait::DynamicsModel;

/// Workspace for augmented closed-chain forward dynamics.
#[derive(Clone, Debug)]
pub struct Augmentation {
    terms: Terms,
    /// Baumgarte gains.
    pub gains: Baumgarte,
    lambda: Vec<f64>,
    rank: usize,
}

impl Augmentation {
    /// A workspace for `model`.
    pub fn new(model: &dyn DynamicsModel, gains: Baumgarte) -> Augmentation {
        let (n, m) = (model.dof(), model.constraint_equations());
        Augmentation {
            terms: Terms::new(n, m),
            gains,
            lambda: vec![0.0; m],
            rank: 0,
        }
    }

    /// The multipliers `λ` (one per loop equation) of the last solve.
    pub fn multipliers(&self) -> &[f64] {
        &self.lambda
    }

    /// The numerical rank of `Φ_q` at the last solve.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// `q̈` of the closed chain under joint torques `tau` into `qdd`; the multipliers are
    /// kept ([`Augmentation::multipliers`]).
    pub fn acceleration(
        &mut self,
        model: &mut dyn DynamicsModel,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> SolverResult<()> {
        let (n, m) = (self.terms.n, self.terms.m);
        check_len("tau", tau, n)?;
        check_len("qdd", qdd, n)?;
        self.terms.evaluate(model, q, qd, self.gains)?;
        let t = &self.terms;
        let svd = Decomposition::new(from_row_major(&t.phi_q, m, n).as_ref())?;
        let r = svd.rank;
        self.rank = r;
        // Φ̃ = U_rᵀ Φ_q (r × n), γ̃ = U_rᵀ γ̂.
        let size = n + r;
        let mut k = Mat::<f64>::zeros(size, size);
        let mut rhs = Mat::<f64>::zeros(size, 1);
        for i in 0..n {
            for j in 0..n {
                k[(i, j)] = t.d[i * n + j];
            }
            rhs[(i, 0)] = tau[i] - t.bias[i];
        }
        for a in 0..r {
            for j in 0..n {
                let v: f64 = (0..m).map(|i| svd.u[(i, a)] * t.phi_q[i * n + j]).sum();
                k[(n + a, j)] = v;
                k[(j, n + a)] = v;
            }
            rhs[(n + a, 0)] = (0..m).map(|i| svd.u[(i, a)] * t.gamma[i]).sum();
        }
        let x = k.partial_piv_lu().solve(&rhs);
        if !(0..size).all(|i| x[(i, 0)].is_finite()) {
            return Err(SolverError::LinearAlgebra(
                "the augmented system [D Φ_qᵀ; Φ_q 0] is singular (the mass matrix is singular on the motions the loops allow)".into(),
            ));
        }
        for i in 0..n {
            qdd[i] = x[(i, 0)];
        }
        for (i, l) in self.lambda.iter_mut().enumerate() {
            *l = (0..r).map(|a| svd.u[(i, a)] * x[(n + a, 0)]).sum();
        }
        Ok(())
    }
}
