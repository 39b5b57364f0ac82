//! The interface every simulation routine is written against: "a dynamics model".
//!
//! A [`DynamicsModel`] evaluates, for one robot in its independent coordinates (length
//! [`DynamicsModel::dof`]):
//!
//! - the mass matrix `D(q)`, the bias `h(q, q̇) + g(q)` and the gravity `g(q)`, with
//!   `τ = D q̈ + h + g`;
//! - the kinetic and potential energy;
//! - for closed chains, the loop-closure residual `Φ(q)`, its Jacobian `Φ_q` and the
//!   acceleration term `γ = −(Φ_q q̇)_q q̇`, so that `Φ_q q̈ = γ` along motions that keep
//!   `Φ = 0` (CONTRACTS.md §4).
//!
//! Every method writes into a caller-provided buffer (matrices row-major, like the
//! generated code's API) and the trait is object safe, so the numeric reference
//! ([`OracleModel`]), the code generator's evaluator and generated Rust can all stand
//! behind a `&mut dyn DynamicsModel`.

use nalgebra::DMatrix;
use sdem_dynamics::Robot;

use crate::error::{SolverError, SolverResult};
use crate::reference::{Oracle, OracleError};

/// A robot's dynamics, evaluated into caller-provided buffers.
///
/// Lengths: `q`, `qd`, `tau` have [`dof`](DynamicsModel::dof) entries; loop vectors have
/// [`constraint_equations`](DynamicsModel::constraint_equations) entries; `D` is
/// `dof × dof` and `Φ_q` is `constraint_equations × dof`, both row-major.
pub trait DynamicsModel {
    /// Number of independent coordinates.
    fn dof(&self) -> usize;
    /// Number of loop-closure equations (0 for a tree).
    fn constraint_equations(&self) -> usize;
    /// The name of coordinate `i` (a joint name).
    fn coordinate_name(&self, i: usize) -> &str;
    /// The mass matrix `D(q)`, row-major into `out` (`dof²` entries).
    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()>;
    /// The bias `h(q, q̇) + g(q)` (Coriolis, centrifugal and gravity terms).
    fn bias(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> SolverResult<()>;
    /// The gravity torques `g(q)`.
    fn gravity(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()>;
    /// Kinetic energy `½ q̇ᵀ D q̇`.
    fn kinetic_energy(&mut self, q: &[f64], qd: &[f64]) -> SolverResult<f64>;
    /// Potential energy `−Σ m_b gᵀ c_b` of gravity (`c_b` the world centres of mass).
    fn potential_energy(&mut self, q: &[f64]) -> SolverResult<f64>;
    /// The loop-closure residual `Φ(q)`.
    fn constraint_residual(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()>;
    /// The loop-closure Jacobian `Φ_q`, row-major into `out`.
    fn constraint_jacobian(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()>;
    /// The acceleration term `γ = −(Φ_q q̇)_q q̇`.
    fn constraint_gamma(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> SolverResult<()>;
    /// A tree's forward dynamics `q̈ = D⁻¹ (τ − h − g)` in one evaluation, for models
    /// that have a program for it: `Ok(true)` when `qdd` was written, `Ok(false)` (the
    /// default) when the model has none, and [`ForwardDynamics`](crate::ForwardDynamics)
    /// then solves with the mass matrix and the bias.
    fn forward_dynamics(
        &mut self,
        _q: &[f64],
        _qd: &[f64],
        _tau: &[f64],
        _qdd: &mut [f64],
    ) -> SolverResult<bool> {
        Ok(false)
    }
}

/// The numeric reference ([`Oracle`]) as a [`DynamicsModel`].
///
/// ```
/// use sdem_num::{fixtures, DynamicsModel, OracleModel};
///
/// let pendulum = fixtures::Pendulum { mass: 2.0, com: 0.5, inertia: 0.1 };
/// let mut model = OracleModel::new(&pendulum.robot()).unwrap();
/// let mut d = [0.0];
/// model.mass_matrix(&[0.3], &mut d).unwrap();
/// assert!((d[0] - pendulum.mass_matrix()).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct OracleModel {
    oracle: Oracle,
    names: Vec<String>,
    zeros: Vec<f64>,
    matrix: DMatrix<f64>,
    loop_matrix: DMatrix<f64>,
}

impl OracleModel {
    /// Builds the reference for `robot` (rigid-body dynamics: the joint friction
    /// stays out, as in [`Oracle::new`]).
    pub fn new(robot: &Robot) -> SolverResult<OracleModel> {
        OracleModel::with_friction(robot, false)
    }

    /// Builds the reference for `robot`, with its joint friction in the dynamics
    /// when `friction` ([`Oracle::with_friction`]).
    pub fn with_friction(robot: &Robot, friction: bool) -> SolverResult<OracleModel> {
        let oracle = Oracle::new(robot)
            .map_err(oracle_error)?
            .with_friction(friction);
        let names = robot
            .independent_joints()
            .into_iter()
            .map(|j| robot.joints[j].name.clone())
            .collect();
        let n = oracle.dof();
        let m = oracle.loop_equations();
        Ok(OracleModel {
            oracle,
            names,
            zeros: vec![0.0; n],
            matrix: DMatrix::zeros(n, n),
            loop_matrix: DMatrix::zeros(m, n),
        })
    }

    /// The wrapped reference.
    pub fn oracle(&mut self) -> &mut Oracle {
        &mut self.oracle
    }
}

fn oracle_error(e: OracleError) -> SolverError {
    SolverError::Model(e.to_string())
}

/// Copies a column-major nalgebra matrix into a row-major slice.
fn to_row_major(m: &DMatrix<f64>, out: &mut [f64]) -> SolverResult<()> {
    let (rows, cols) = m.shape();
    if out.len() != rows * cols {
        return Err(SolverError::WrongLength {
            what: "matrix buffer",
            expected: rows * cols,
            got: out.len(),
        });
    }
    for i in 0..rows {
        for j in 0..cols {
            out[i * cols + j] = m[(i, j)];
        }
    }
    Ok(())
}

impl DynamicsModel for OracleModel {
    fn dof(&self) -> usize {
        self.oracle.dof()
    }

    fn constraint_equations(&self) -> usize {
        self.oracle.loop_equations()
    }

    fn coordinate_name(&self, i: usize) -> &str {
        &self.names[i]
    }

    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()> {
        self.oracle
            .mass_matrix_into(q, &mut self.matrix)
            .map_err(oracle_error)?;
        to_row_major(&self.matrix, out)
    }

    fn bias(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> SolverResult<()> {
        self.oracle
            .inverse_dynamics_into(q, qd, &self.zeros, out)
            .map_err(oracle_error)
    }

    fn gravity(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()> {
        self.oracle
            .inverse_dynamics_into(q, &self.zeros, &self.zeros, out)
            .map_err(oracle_error)
    }

    fn kinetic_energy(&mut self, q: &[f64], qd: &[f64]) -> SolverResult<f64> {
        self.oracle.kinetic_energy(q, qd).map_err(oracle_error)
    }

    fn potential_energy(&mut self, q: &[f64]) -> SolverResult<f64> {
        self.oracle.potential_energy(q).map_err(oracle_error)
    }

    fn constraint_residual(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()> {
        self.oracle.loop_residual_into(q, out).map_err(oracle_error)
    }

    fn constraint_jacobian(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()> {
        self.oracle
            .loop_jacobian_into(q, &mut self.loop_matrix)
            .map_err(oracle_error)?;
        to_row_major(&self.loop_matrix, out)
    }

    fn constraint_gamma(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> SolverResult<()> {
        self.oracle
            .loop_gamma_into(q, qd, out)
            .map_err(oracle_error)
    }
}
