//! Projection of a state back onto the constraint manifold.
//!
//! Positions: Gauss–Newton on `Φ(q) = 0`, `q ← q − Φ_q⁺ Φ(q)` with the SVD pseudo-inverse
//! (minimum-norm corrections, robust to redundant loop equations), until
//! `‖Φ‖∞ ≤ tolerance`. Velocities: the orthogonal projection onto `Φ_q q̇ = 0`,
//! `q̇ ← q̇ − Φ_q⁺ Φ_q q̇`. Applied after every integration step it removes the drift that
//! Baumgarte stabilisation only damps.

use super::Terms;
use crate::error::{check_len, SolverError, SolverResult};
use crate::linalg::{from_row_major, Decomposition};
use crate::model_trait::DynamicsModel;

/// Settings and workspace of the projection.
#[derive(Clone, Debug)]
pub struct Projection {
    /// Stop when `‖Φ‖∞ ≤ tolerance` (default `1e-12`).
    pub tolerance: f64,
    /// Most Gauss–Newton iterations (default 30).
    pub max_iterations: usize,
    terms: Terms,
    dq: Vec<f64>,
    phi_dot: Vec<f64>,
}

impl Projection {
    /// A projection for `model`.
    pub fn new(model: &dyn DynamicsModel) -> Projection {
        let (n, m) = (model.dof(), model.constraint_equations());
        Projection {
            tolerance: 1e-12,
            max_iterations: 30,
            terms: Terms::new(n, m),
            dq: vec![0.0; n],
            phi_dot: vec![0.0; m],
        }
    }

    /// Moves `q` onto `Φ(q) = 0`; returns the iterations used.
    pub fn positions(
        &mut self,
        model: &mut dyn DynamicsModel,
        q: &mut [f64],
    ) -> SolverResult<usize> {
        let (n, m) = (self.terms.n, self.terms.m);
        check_len("q", q, n)?;
        let mut residual = f64::INFINITY;
        for iteration in 0..=self.max_iterations {
            model.constraint_residual(q, &mut self.terms.phi)?;
            residual = self.terms.phi.iter().fold(0.0, |a: f64, b| a.max(b.abs()));
            if residual <= self.tolerance {
                return Ok(iteration);
            }
            if !residual.is_finite() || iteration == self.max_iterations {
                break;
            }
            model.constraint_jacobian(q, &mut self.terms.phi_q)?;
            let svd = Decomposition::new(from_row_major(&self.terms.phi_q, m, n).as_ref())?;
            svd.pinv_solve(&self.terms.phi, &mut self.dq);
            for (qi, di) in q.iter_mut().zip(&self.dq) {
                *qi -= di;
            }
        }
        Err(SolverError::ProjectionFailed {
            residual,
            iterations: self.max_iterations,
        })
    }

    /// Removes the part of `qd` that violates `Φ_q q̇ = 0` (at `q`).
    pub fn velocities(
        &mut self,
        model: &mut dyn DynamicsModel,
        q: &[f64],
        qd: &mut [f64],
    ) -> SolverResult<()> {
        let (n, m) = (self.terms.n, self.terms.m);
        check_len("qd", qd, n)?;
        model.constraint_jacobian(q, &mut self.terms.phi_q)?;
        for i in 0..m {
            self.phi_dot[i] = (0..n).map(|j| self.terms.phi_q[i * n + j] * qd[j]).sum();
        }
        let svd = Decomposition::new(from_row_major(&self.terms.phi_q, m, n).as_ref())?;
        svd.pinv_solve(&self.phi_dot, &mut self.dq);
        for (v, d) in qd.iter_mut().zip(&self.dq) {
            *v -= d;
        }
        Ok(())
    }
}
