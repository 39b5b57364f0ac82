//! Time integrators for second-order systems `q̈ = a(t, q, q̇)`.
//!
//! Every integrator works on a [`SecondOrderSystem`] (a robot with its torques and, for
//! closed chains, its constraint handling) and advances a [`State`]:
//!
//! | method | order | step | use it for |
//! | --- | --- | --- | --- |
//! | [`rk4`] (classical Runge–Kutta) | 4 | fixed | smooth, non-stiff motion at a fixed control rate |
//! | [`euler`] (semi-implicit, symplectic Euler) | 1 | fixed | cheap real-time loops; bounded energy error on conservative systems |
//! | [`dopri5`] (Dormand–Prince 5(4)) | 5 | adaptive, dense output | accurate reference trajectories; energy-conservation checks |
//! | [`implicit`] (backward Euler, Newton on faer LU) | 1 | fixed | stiff systems (stiff springs, high gains) where explicit methods blow up |

pub mod dopri5;
pub mod euler;
pub mod implicit;
pub mod rk4;

use crate::error::SolverResult;

/// A second-order system `q̈ = a(t, q, q̇)` with `dof` coordinates.
pub trait SecondOrderSystem {
    /// Number of coordinates.
    fn dof(&self) -> usize;
    /// The acceleration `a(t, q, q̇)` into `qdd`.
    fn acceleration(&mut self, t: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]) -> SolverResult<()>;
}

/// Time, positions and velocities.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
}

impl State {
    /// A state at time `t`.
    pub fn new(t: f64, q: Vec<f64>, qd: Vec<f64>) -> State {
        State { t, q, qd }
    }
}

/// A fixed-step integrator: advances a state by one step of size `h`.
pub trait FixedStep {
    /// The method's order of accuracy (global error `O(hᵖ)`).
    fn order(&self) -> u32;
    /// Advances `state` by `h`.
    fn step(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        state: &mut State,
        h: f64,
    ) -> SolverResult<()>;
}
