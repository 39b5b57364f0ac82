//! Backward (implicit) Euler with Newton iterations: order 1, fixed step, L-stable.
//!
//! One step solves `q̇₁ = q̇₀ + h a(t₁, q₀ + h q̇₁, q̇₁)` for the new velocity `q̇₁` (then
//! `q₁ = q₀ + h q̇₁`) by Newton's method on
//! `G(v) = v − q̇₀ − h a(t₁, q₀ + h v, v)`, with the Jacobian `I − h (h ∂a/∂q + ∂a/∂q̇)`
//! formed by forward differences (`dof` evaluations) at the start of each step and
//! factored once by faer's partial-pivoting LU (a simplified Newton method). Use it for
//! stiff systems (stiff joint springs, high-gain feedback) where explicit methods need
//! impractically small steps; it damps high frequencies, so it does not conserve energy.

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::{FixedStep, SecondOrderSystem, State};
use crate::error::{SolverError, SolverResult};

/// Workspace of backward Euler.
#[derive(Clone, Debug)]
pub struct BackwardEuler {
    /// Newton stops when the update's max norm is below `tolerance · (1 + ‖v‖∞)`.
    pub tolerance: f64,
    /// Most Newton iterations per step.
    pub max_iterations: usize,
    v: Vec<f64>,
    q: Vec<f64>,
    a: Vec<f64>,
    a_pert: Vec<f64>,
    jac: Mat<f64>,
    res: Mat<f64>,
}

impl BackwardEuler {
    /// A workspace for `dof` coordinates (tolerance `1e-12`, at most 25 iterations).
    pub fn new(dof: usize) -> BackwardEuler {
        BackwardEuler {
            tolerance: 1e-12,
            max_iterations: 25,
            v: vec![0.0; dof],
            q: vec![0.0; dof],
            a: vec![0.0; dof],
            a_pert: vec![0.0; dof],
            jac: Mat::zeros(dof, dof),
            res: Mat::zeros(dof, 1),
        }
    }

    /// `a(t, q₀ + h v, v)` into `out` (with `self.q` as scratch).
    fn eval(
        system: &mut dyn SecondOrderSystem,
        t: f64,
        h: f64,
        q0: &[f64],
        v: &[f64],
        q: &mut [f64],
        out: &mut [f64],
    ) -> SolverResult<()> {
        for i in 0..q0.len() {
            q[i] = q0[i] + h * v[i];
        }
        system.acceleration(t, q, v, out)
    }
}

impl FixedStep for BackwardEuler {
    fn order(&self) -> u32 {
        1
    }

    fn step(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        state: &mut State,
        h: f64,
    ) -> SolverResult<()> {
        let n = state.q.len();
        let t1 = state.t + h;
        // Predictor: explicit Euler velocity.
        system.acceleration(state.t, &state.q, &state.qd, &mut self.a)?;
        for i in 0..n {
            self.v[i] = state.qd[i] + h * self.a[i];
        }
        // Jacobian of G at the predictor, by forward differences.
        Self::eval(system, t1, h, &state.q, &self.v, &mut self.q, &mut self.a)?;
        for j in 0..n {
            let eps = 1e-7 * (1.0 + self.v[j].abs());
            let saved = self.v[j];
            self.v[j] += eps;
            Self::eval(
                system,
                t1,
                h,
                &state.q,
                &self.v,
                &mut self.q,
                &mut self.a_pert,
            )?;
            self.v[j] = saved;
            for i in 0..n {
                let d = (self.a_pert[i] - self.a[i]) / eps;
                self.jac[(i, j)] = if i == j { 1.0 } else { 0.0 } - h * d;
            }
        }
        let lu = self.jac.partial_piv_lu();
        let mut converged = false;
        for iteration in 0..self.max_iterations {
            if iteration > 0 {
                Self::eval(system, t1, h, &state.q, &self.v, &mut self.q, &mut self.a)?;
            }
            for i in 0..n {
                self.res[(i, 0)] = -(self.v[i] - state.qd[i] - h * self.a[i]);
            }
            let dv = lu.solve(&self.res);
            let mut step = 0.0f64;
            let mut size = 0.0f64;
            for i in 0..n {
                self.v[i] += dv[(i, 0)];
                step = step.max(dv[(i, 0)].abs());
                size = size.max(self.v[i].abs());
            }
            if !step.is_finite() {
                break;
            }
            if step <= self.tolerance * (1.0 + size) {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(SolverError::NewtonFailed { t: state.t, h });
        }
        for i in 0..n {
            state.q[i] += h * self.v[i];
            state.qd[i] = self.v[i];
        }
        state.t = t1;
        Ok(())
    }
}
