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
    /// Whether a Cholesky solve has succeeded once: until then every evaluation
    /// takes it, so a singular mass matrix is diagnosed even where the model's
    /// own forward dynamics would return finite values.
    factored: bool,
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
            factored: false,
        }
    }

    /// `q̈ = D(q)⁻¹ (τ − h(q, q̇) − g(q))` into `qdd`: the model's own
    /// [`forward_dynamics`](DynamicsModel::forward_dynamics) where it has one and its
    /// result is finite, otherwise a Cholesky solve with its mass matrix and bias. The
    /// first evaluation always solves (so it checks `D`), later ones use the model's.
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
        if self.factored
            && model.forward_dynamics(q, qd, tau, qdd)?
            && qdd.iter().all(|a| a.is_finite())
        {
            return Ok(());
        }
        model.mass_matrix(q, &mut self.d)?;
        model.bias(q, qd, &mut self.bias)?;
        for (i, r) in self.rhs.iter_mut().enumerate() {
            *r = tau[i] - self.bias[i];
        }
        let names = |i: usize| model.coordinate_name(i).to_string();
        self.cholesky.solve(&self.d, &self.rhs, qdd, &names)?;
        self.factored = true;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SolverError;

    /// One coordinate with mass matrix `[d]` and no bias, whose own forward
    /// dynamics answers `direct`, finite whatever `d` is.
    struct OneJoint {
        d: f64,
        direct: f64,
    }

    impl DynamicsModel for OneJoint {
        fn dof(&self) -> usize {
            1
        }
        fn constraint_equations(&self) -> usize {
            0
        }
        fn coordinate_name(&self, _: usize) -> &str {
            "j"
        }
        fn mass_matrix(&mut self, _: &[f64], out: &mut [f64]) -> SolverResult<()> {
            out[0] = self.d;
            Ok(())
        }
        fn bias(&mut self, _: &[f64], _: &[f64], out: &mut [f64]) -> SolverResult<()> {
            out[0] = 0.0;
            Ok(())
        }
        fn gravity(&mut self, _: &[f64], out: &mut [f64]) -> SolverResult<()> {
            out[0] = 0.0;
            Ok(())
        }
        fn kinetic_energy(&mut self, _: &[f64], _: &[f64]) -> SolverResult<f64> {
            Ok(0.0)
        }
        fn potential_energy(&mut self, _: &[f64]) -> SolverResult<f64> {
            Ok(0.0)
        }
        fn constraint_residual(&mut self, _: &[f64], _: &mut [f64]) -> SolverResult<()> {
            Ok(())
        }
        fn constraint_jacobian(&mut self, _: &[f64], _: &mut [f64]) -> SolverResult<()> {
            Ok(())
        }
        fn constraint_gamma(&mut self, _: &[f64], _: &[f64], _: &mut [f64]) -> SolverResult<()> {
            Ok(())
        }
        fn forward_dynamics(
            &mut self,
            _: &[f64],
            _: &[f64],
            _: &[f64],
            qdd: &mut [f64],
        ) -> SolverResult<bool> {
            qdd[0] = self.direct;
            Ok(true)
        }
    }

    #[test]
    fn a_singular_mass_matrix_is_diagnosed_though_the_model_answers() {
        let mut model = OneJoint {
            d: 0.0,
            direct: 1.0,
        };
        let mut qdd = [0.0];
        let e = ForwardDynamics::new(1).acceleration(&mut model, &[0.0], &[0.0], &[1.0], &mut qdd);
        assert!(
            matches!(e, Err(SolverError::SingularMassMatrix { .. })),
            "{e:?}"
        );
    }

    #[test]
    fn the_first_evaluation_solves_and_later_ones_use_the_model() {
        // τ / d = 0.5 by the solve; the model's own answer is told apart by its value.
        let mut model = OneJoint {
            d: 4.0,
            direct: 7.0,
        };
        let mut forward = ForwardDynamics::new(1);
        let mut qdd = [0.0];
        forward
            .acceleration(&mut model, &[0.0], &[0.0], &[2.0], &mut qdd)
            .unwrap();
        assert_eq!(qdd[0], 0.5);
        forward
            .acceleration(&mut model, &[0.0], &[0.0], &[2.0], &mut qdd)
            .unwrap();
        assert_eq!(qdd[0], 7.0);
        model.direct = f64::NAN;
        forward
            .acceleration(&mut model, &[0.0], &[0.0], &[2.0], &mut qdd)
            .unwrap();
        assert_eq!(qdd[0], 0.5, "a non-finite answer falls back to the solve");
    }
}
