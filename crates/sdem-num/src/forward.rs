//! Forward dynamics of a tree: `q̈ = D⁻¹ (τ − h − g)` by Cholesky (faer).
//!
//! ```
//! use sdem_num::{fixtures, ForwardDynamics, OracleModel};
//!
//! let pendulum = fixtures::Pendulum { mass: 1.0, com: 0.5, inertia: 0.02 };
//! let mut model = OracleModel::new(&pendulum.robot()).unwrap();
//! let mut forward = ForwardDynamics::new(1);
//! let mut qdd = [0.0];
//! forward.acceleration(&mut model, &[0.0], &[0.0], &[0.0], &mut qdd).unwrap();
//! // Horizontal arm, released: q̈ = −m g l / (I + m l²).
//! let expected = -pendulum.gravity(0.0) / pendulum.mass_matrix();
//! assert!((qdd[0] - expected).abs() < 1e-12);
//! ```

use crate::error::{check_len, SolverResult};
use crate::linalg::Cholesky;
use crate::model_trait::DynamicsModel;

/// Workspace for [`ForwardDynamics::acceleration`]; build once per model size.
#[derive(Clone, Debug)]
pub struct ForwardDynamics {
    n: usize,
    d: Vec<f64>,
    bias: Vec<f64>,
    rhs: Vec<f64>,
    cholesky: Cholesky,
}

impl ForwardDynamics {
    /// A workspace for models with `dof` coordinates.
    pub fn new(dof: usize) -> ForwardDynamics {
        ForwardDynamics {
            n: dof,
            d: vec![0.0; dof * dof],
            bias: vec![0.0; dof],
            rhs: vec![0.0; dof],
            cholesky: Cholesky::new(dof),
        }
    }

    /// `q̈ = D(q)⁻¹ (τ − h(q, q̇) − g(q))` into `qdd`: the model's own
    /// [`forward_dynamics`](DynamicsModel::forward_dynamics) where it has one and its
    /// result is finite, otherwise a Cholesky solve with its mass matrix and bias.
    ///
    /// Fails with [`SolverError::SingularMassMatrix`](crate::SolverError::SingularMassMatrix),
    /// naming the joints involved, when `D` is singular (joints that move only massless
    /// links), instead of returning NaN.
    pub fn acceleration(
        &mut self,
        model: &mut dyn DynamicsModel,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> SolverResult<()> {
        let n = self.n;
        check_len("q", q, n)?;
        check_len("qd", qd, n)?;
        check_len("tau", tau, n)?;
        check_len("qdd", qdd, n)?;
        if model.forward_dynamics(q, qd, tau, qdd)? && qdd.iter().all(|a| a.is_finite()) {
            return Ok(());
        }
        model.mass_matrix(q, &mut self.d)?;
        model.bias(q, qd, &mut self.bias)?;
        for (i, r) in self.rhs.iter_mut().enumerate() {
            *r = tau[i] - self.bias[i];
        }
        let names = |i: usize| model.coordinate_name(i).to_string();
        self.cholesky.solve(&self.d, &self.rhs, qdd, &names)
    }
}
