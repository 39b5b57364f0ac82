//! Inverse dynamics of a closed chain: the torques of its actuated joints that produce a
//! given admissible motion `(q, q̇, q̈)`.
//!
//! With `b = D q̈ + h + g` (what a tree would need), `S` the selection of the actuated
//! coordinates and the convention `D q̈ + h + g + Φ_qᵀ λ = τ` of [the module](super), the
//! torques `τ_a` and multipliers solve
//!
//! ```text
//! S τ_a − Φ_qᵀ λ = b.
//! ```
//!
//! Projected on the null-space basis `N` of `Φ_q` (SVD) the multipliers drop out:
//! `(Nᵀ S) τ_a = Nᵀ b`. With as many actuators as the mobility this is square
//! ([`ClosedChainInverse::solve`]; singular where the actuators lose control of the
//! mechanism, reported as a singular configuration); with more (redundant actuation) the
//! torques are distributed with minimum norm `min ½‖τ_a‖²` subject to the dynamics and the
//! effort limits `|τ_a,i| ≤ τ_max,i`, a QP solved by clarabel
//! ([`ClosedChainInverse::distribute`]). [`multiplier_inverse_dynamics`] solves the same
//! equations in the unprojected, Lagrange-multiplier form, as a cross-check.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};
use faer::linalg::solvers::Solve;
use faer::Mat;

use super::{Baumgarte, Terms};
use crate::error::{check_len, SolverError, SolverResult};
use crate::linalg::{from_row_major, Decomposition};
use crate::model_trait::DynamicsModel;

/// The result of a closed-chain inverse dynamics solve.
#[derive(Clone, Debug, PartialEq)]
pub struct InverseSolution {
    /// Torques of the actuated coordinates, in the order given.
    pub actuated: Vec<f64>,
    /// The full torque vector `S τ_a` (zero on passive coordinates).
    pub tau: Vec<f64>,
    /// Minimum-norm multipliers, one per loop equation.
    pub multipliers: Vec<f64>,
    /// The residual `‖Nᵀ (S τ_a − b)‖₂` of the projected dynamics.
    pub residual: f64,
}

/// Inverse dynamics of a closed chain for a set of actuated coordinates.
#[derive(Clone, Debug)]
pub struct ClosedChainInverse {
    actuated: Vec<usize>,
    /// Relative singular-value threshold below which `Nᵀ S` counts as singular
    /// (default `1e-8`).
    pub singular_tolerance: f64,
    terms: Terms,
}

/// `b = D q̈ + h + g`, the null-space basis and the SVD of `Φ_q`.
struct Projected {
    b: Vec<f64>,
    svd: Decomposition,
    /// `Nᵀ S` (mobility × actuators).
    ns: Mat<f64>,
    /// `Nᵀ b`.
    nb: Vec<f64>,
}

impl ClosedChainInverse {
    /// Inverse dynamics for `model` with these actuated coordinates (indices into `q`).
    pub fn new(
        model: &dyn DynamicsModel,
        actuated: Vec<usize>,
    ) -> SolverResult<ClosedChainInverse> {
        let n = model.dof();
        if actuated.iter().any(|&a| a >= n) {
            return Err(SolverError::Invalid(format!(
                "an actuated coordinate index is out of range (the model has {n})"
            )));
        }
        Ok(ClosedChainInverse {
            actuated,
            singular_tolerance: 1e-8,
            terms: Terms::new(n, model.constraint_equations()),
        })
    }

    /// The actuated coordinates of `robot`'s independent coordinates (`Joint::actuated`).
    pub fn actuated_coordinates(robot: &sdem_dynamics::Robot) -> Vec<usize> {
        robot
            .independent_joints()
            .into_iter()
            .enumerate()
            .filter(|(_, j)| robot.joints[*j].actuated)
            .map(|(k, _)| k)
            .collect()
    }

    fn project(
        &mut self,
        model: &mut dyn DynamicsModel,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> SolverResult<Projected> {
        let (n, m) = (self.terms.n, self.terms.m);
        check_len("qdd", qdd, n)?;
        self.terms.evaluate(model, q, qd, Baumgarte::NONE)?;
        let t = &self.terms;
        let b: Vec<f64> = (0..n)
            .map(|i| t.bias[i] + (0..n).map(|j| t.d[i * n + j] * qdd[j]).sum::<f64>())
            .collect();
        let svd = Decomposition::new(from_row_major(&t.phi_q, m, n).as_ref())?;
        let null = svd.null_space();
        let d = null.ncols();
        let ns = Mat::from_fn(d, self.actuated.len(), |a, k| null[(self.actuated[k], a)]);
        let nb = (0..d)
            .map(|a| (0..n).map(|i| null[(i, a)] * b[i]).sum())
            .collect();
        Ok(Projected { b, svd, ns, nb })
    }

    fn finish(&self, p: &Projected, actuated: Vec<f64>) -> InverseSolution {
        let n = self.terms.n;
        let mut tau = vec![0.0; n];
        for (k, &a) in self.actuated.iter().enumerate() {
            tau[a] = actuated[k];
        }
        // Φ_qᵀ λ = S τ − b, minimum norm: λ = U_r Σ_r⁻¹ V_rᵀ (S τ − b).
        let f: Vec<f64> = (0..n).map(|i| tau[i] - p.b[i]).collect();
        let svd = &p.svd;
        let mut multipliers = vec![0.0; svd.u.nrows()];
        for k in 0..svd.rank {
            let c: f64 = (0..n).map(|j| svd.v[(j, k)] * f[j]).sum::<f64>() / svd.s[k];
            for (i, l) in multipliers.iter_mut().enumerate() {
                *l += svd.u[(i, k)] * c;
            }
        }
        let residual = (0..p.ns.nrows())
            .map(|a| {
                let r: f64 = (0..actuated.len())
                    .map(|k| p.ns[(a, k)] * actuated[k])
                    .sum::<f64>()
                    - p.nb[a];
                r * r
            })
            .sum::<f64>()
            .sqrt();
        InverseSolution {
            actuated,
            tau,
            multipliers,
            residual,
        }
    }

    /// The actuator torques for the motion `(q, q̇, q̈)`, which must satisfy the loop
    /// equations. With exactly as many actuators as the mobility the solution is unique;
    /// with more, it is the minimum-norm one (no limits; see
    /// [`ClosedChainInverse::distribute`]). Fails with a singular-configuration error when
    /// the actuators cannot produce every admissible motion here, and with
    /// [`SolverError::Invalid`] for fewer actuators than the mobility.
    pub fn solve(
        &mut self,
        model: &mut dyn DynamicsModel,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> SolverResult<InverseSolution> {
        let p = self.project(model, q, qd, qdd)?;
        let d = p.ns.nrows();
        if self.actuated.len() < d {
            return Err(SolverError::Invalid(format!(
                "{} actuated joints cannot drive a mechanism of mobility {d}",
                self.actuated.len()
            )));
        }
        let svd = Decomposition::new(p.ns.as_ref())?;
        let smallest = svd.s.get(d.saturating_sub(1)).copied().unwrap_or(0.0);
        let largest = svd.s.first().copied().unwrap_or(0.0);
        if d > 0 && smallest <= self.singular_tolerance * largest.max(f64::MIN_POSITIVE) {
            let names: Vec<&str> = self
                .actuated
                .iter()
                .map(|&a| model.coordinate_name(a))
                .collect();
            return Err(SolverError::SingularConfiguration {
                reason: format!(
                    "the actuated joints [{}] cannot produce every admissible motion here (Nᵀ S is rank deficient)",
                    names.join(", ")
                ),
                singular_values: svd.s,
            });
        }
        let mut actuated = vec![0.0; self.actuated.len()];
        svd.pinv_solve(&p.nb, &mut actuated);
        Ok(self.finish(&p, actuated))
    }

    /// Redundant actuation: the minimum-norm torques `min ½‖τ_a‖²` that satisfy the
    /// dynamics and `lower_i ≤ τ_a,i ≤ upper_i` (infinite bounds are left out), by
    /// clarabel's interior-point QP. Fails with [`SolverError::TorqueDistribution`] when
    /// the limits cannot be met.
    pub fn distribute(
        &mut self,
        model: &mut dyn DynamicsModel,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        lower: &[f64],
        upper: &[f64],
    ) -> SolverResult<InverseSolution> {
        let k = self.actuated.len();
        check_len("lower", lower, k)?;
        check_len("upper", upper, k)?;
        let p = self.project(model, q, qd, qdd)?;
        let d = p.ns.nrows();
        // Rows: d equalities (Nᵀ S) τ = Nᵀ b, then τ_i ≤ upper_i, then −τ_i ≤ −lower_i.
        let mut rows: Vec<Vec<f64>> = (0..d)
            .map(|a| (0..k).map(|j| p.ns[(a, j)]).collect())
            .collect();
        let mut rhs = p.nb.clone();
        let mut inequalities = 0;
        for i in 0..k {
            if upper[i].is_finite() {
                rows.push((0..k).map(|j| if i == j { 1.0 } else { 0.0 }).collect());
                rhs.push(upper[i]);
                inequalities += 1;
            }
            if lower[i].is_finite() {
                rows.push((0..k).map(|j| if i == j { -1.0 } else { 0.0 }).collect());
                rhs.push(-lower[i]);
                inequalities += 1;
            }
        }
        let a = CscMatrix::from(&rows);
        let identity = CscMatrix::identity(k);
        let linear = vec![0.0; k];
        let cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(d), NonnegativeConeT(inequalities)];
        let settings = DefaultSettings {
            verbose: false,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&identity, &linear, &a, &rhs, &cones, settings)
            .map_err(|e| {
                SolverError::TorqueDistribution(format!("clarabel rejected the problem: {e:?}"))
            })?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(SolverError::TorqueDistribution(
                    "no torques within the effort limits produce this motion".into(),
                ))
            }
            other => {
                return Err(SolverError::TorqueDistribution(format!(
                    "clarabel stopped with status {other:?}"
                )))
            }
        }
        let actuated = solver.solution.x.clone();
        Ok(self.finish(&p, actuated))
    }
}

/// Inverse dynamics in the Lagrange-multiplier form: solves the square system
/// `[S  −Φ̃ᵀ] [τ_a; λ̃] = D q̈ + h + g` (with the `r` independent rows `Φ̃ = U_rᵀ Φ_q`) by
/// faer's LU, for exactly actuated chains (`actuators + rank = dof`). Returns the actuator
/// torques and the minimum-norm multipliers `λ = U_r λ̃`.
pub fn multiplier_inverse_dynamics(
    model: &mut dyn DynamicsModel,
    actuated: &[usize],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> SolverResult<(Vec<f64>, Vec<f64>)> {
    let (n, m) = (model.dof(), model.constraint_equations());
    check_len("qdd", qdd, n)?;
    let mut t = Terms::new(n, m);
    t.evaluate(model, q, qd, Baumgarte::NONE)?;
    let svd = Decomposition::new(from_row_major(&t.phi_q, m, n).as_ref())?;
    let (r, k) = (svd.rank, actuated.len());
    if r + k != n {
        return Err(SolverError::Invalid(format!(
            "the multiplier form needs actuators + rank = dof ({k} + {r} ≠ {n})"
        )));
    }
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, 1);
    for i in 0..n {
        b[(i, 0)] = t.bias[i] + (0..n).map(|j| t.d[i * n + j] * qdd[j]).sum::<f64>();
    }
    for (c, &j) in actuated.iter().enumerate() {
        a[(j, c)] = 1.0;
    }
    for c in 0..r {
        for i in 0..n {
            a[(i, k + c)] = -(0..m)
                .map(|e| svd.u[(e, c)] * t.phi_q[e * n + i])
                .sum::<f64>();
        }
    }
    let x = a.partial_piv_lu().solve(&b);
    let tau: Vec<f64> = (0..k).map(|c| x[(c, 0)]).collect();
    let lambda = (0..m)
        .map(|e| (0..r).map(|c| svd.u[(e, c)] * x[(k + c, 0)]).sum())
        .collect();
    if !tau.iter().all(|v| v.is_finite()) {
        return Err(SolverError::LinearAlgebra(
            "the multiplier system is singular".into(),
        ));
    }
    Ok((tau, lambda))
}
