//! Semi-implicit (symplectic) Euler: `q̇ₖ₊₁ = q̇ₖ + h a(tₖ, qₖ, q̇ₖ)`, `qₖ₊₁ = qₖ + h q̇ₖ₊₁`.
//!
//! Order 1, one acceleration evaluation per step. Symplectic for conservative systems with
//! velocity-independent forces, so the energy error stays bounded instead of drifting; use
//! it for cheap real-time loops and games, not for accurate trajectories.

use super::{FixedStep, SecondOrderSystem, State};
use crate::error::SolverResult;

/// Workspace of the semi-implicit Euler method.
#[derive(Clone, Debug)]
pub struct SemiImplicitEuler {
    a: Vec<f64>,
}

impl SemiImplicitEuler {
    /// A workspace for `dof` coordinates.
    pub fn new(dof: usize) -> SemiImplicitEuler {
        SemiImplicitEuler { a: vec![0.0; dof] }
    }
}

impl FixedStep for SemiImplicitEuler {
    fn order(&self) -> u32 {
        1
    }

    fn step(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        state: &mut State,
        h: f64,
    ) -> SolverResult<()> {
        system.acceleration(state.t, &state.q, &state.qd, &mut self.a)?;
        for i in 0..state.q.len() {
            state.qd[i] += h * self.a[i];
            state.q[i] += h * state.qd[i];
        }
        state.t += h;
        Ok(())
    }
}
