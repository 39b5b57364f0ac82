//! The classical fourth-order Runge–Kutta method (order 4, fixed step).
//!
//! Four acceleration evaluations per step; global error `O(h⁴)`. The default for smooth,
//! non-stiff robot motion at a fixed rate (e.g. a 1 kHz control loop).

use super::{FixedStep, SecondOrderSystem, State};
use crate::error::SolverResult;

/// Workspace of the RK4 method.
#[derive(Clone, Debug)]
pub struct Rk4 {
    q: Vec<f64>,
    v: Vec<f64>,
    k: [Vec<f64>; 4],
    a: [Vec<f64>; 4],
}

impl Rk4 {
    /// A workspace for `dof` coordinates.
    pub fn new(dof: usize) -> Rk4 {
        let z = || vec![0.0; dof];
        Rk4 {
            q: z(),
            v: z(),
            k: [z(), z(), z(), z()],
            a: [z(), z(), z(), z()],
        }
    }
}

impl FixedStep for Rk4 {
    fn order(&self) -> u32 {
        4
    }

    fn step(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        state: &mut State,
        h: f64,
    ) -> SolverResult<()> {
        // Stages of y' = (v, a(t, q, v)): k holds the velocity slopes, a the accelerations.
        let (t, n) = (state.t, state.q.len());
        let nodes = [0.0, 0.5, 0.5, 1.0];
        for (s, &c) in nodes.iter().enumerate() {
            for i in 0..n {
                if s == 0 {
                    self.q[i] = state.q[i];
                    self.v[i] = state.qd[i];
                } else {
                    self.q[i] = state.q[i] + c * h * self.k[s - 1][i];
                    self.v[i] = state.qd[i] + c * h * self.a[s - 1][i];
                }
            }
            self.k[s].copy_from_slice(&self.v);
            system.acceleration(t + c * h, &self.q, &self.v, &mut self.a[s])?;
        }
        for i in 0..n {
            state.q[i] +=
                h / 6.0 * (self.k[0][i] + 2.0 * self.k[1][i] + 2.0 * self.k[2][i] + self.k[3][i]);
            state.qd[i] +=
                h / 6.0 * (self.a[0][i] + 2.0 * self.a[1][i] + 2.0 * self.a[2][i] + self.a[3][i]);
        }
        state.t = t + h;
        Ok(())
    }
}
