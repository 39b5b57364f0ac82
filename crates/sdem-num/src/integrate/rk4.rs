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
        // Iterators over equal lengths (no index checks), the same arithmetic as indexing.
        let t = state.t;
        let nodes = [0.0, 0.5, 0.5, 1.0];
        let Rk4 { q, v, k, a } = self;
        for (s, &c) in nodes.iter().enumerate() {
            if s == 0 {
                q.copy_from_slice(&state.q);
                v.copy_from_slice(&state.qd);
            } else {
                let slopes = k[s - 1].iter().zip(&a[s - 1]);
                let starts = state.q.iter().zip(&state.qd);
                for (((q, v), (q0, v0)), (k, a)) in
                    q.iter_mut().zip(v.iter_mut()).zip(starts).zip(slopes)
                {
                    *q = q0 + c * h * k;
                    *v = v0 + c * h * a;
                }
            }
            k[s].copy_from_slice(v);
            system.acceleration(t + c * h, q, v, &mut a[s])?;
        }
        let [k0, k1, k2, k3] = &*k;
        let [a0, a1, a2, a3] = &*a;
        let slopes = k0.iter().zip(k1).zip(k2.iter().zip(k3));
        for (x, ((k0, k1), (k2, k3))) in state.q.iter_mut().zip(slopes) {
            *x += h / 6.0 * (k0 + 2.0 * k1 + 2.0 * k2 + k3);
        }
        let accelerations = a0.iter().zip(a1).zip(a2.iter().zip(a3));
        for (x, ((a0, a1), (a2, a3))) in state.qd.iter_mut().zip(accelerations) {
            *x += h / 6.0 * (a0 + 2.0 * a1 + 2.0 * a2 + a3);
        }
        state.t = t + h;
        Ok(())
    }
}
