//! Forward dynamics of a closed chain by reduction to independent coordinates.
//!
//! The SVD `Φ_q = U Σ Vᵀ` (faer) gives the rank `r` of the loop equations, the singular
//! values, and a basis of the allowed velocities. Every admissible acceleration is
//!
//! ```text
//! q̈ = q̈ₚ + B ü,        Φ_q q̈ₚ = γ̂,        Φ_q B = 0,
//! ```
//!
//! and projecting the equations of motion onto the columns of `B` removes the unknown
//! constraint forces: `(Bᵀ D B) ü = Bᵀ (τ − h − g − D q̈ₚ)` (Cholesky). The basis is
//!
//! - [`Basis::NullSpace`]: the trailing right singular vectors `V[:, r..]` and
//!   `q̈ₚ = Φ_q⁺ γ̂`; `ü` are orthonormal null-space coordinates, defined wherever the rank
//!   stays `r`;
//! - [`Basis::Joints`]: coordinate partitioning: the named joints `u` are the independent
//!   coordinates and the others `v` follow from `Φ_v v̇ = −Φ_u u̇`, so `B = [I; −Φ_v⁺ Φ_u]`,
//!   `q̈ₚ = [0; Φ_v⁺ γ̂]` and `ü` are the independent joints' accelerations. This breaks down where `Φ_v` loses
//!   rank (e.g. a slider-crank driven from the slider at a dead centre).
//!
//! Both breakdowns are reported as [`SolverError::SingularConfiguration`] with the singular
//! values, once the smallest relevant singular value falls below
//! [`Reduction::singular_tolerance`] times the largest one of `Φ_q`.

use faer::Mat;

use super::{Baumgarte, Terms};
use crate::error::{check_len, SolverError, SolverResult};
use crate::linalg::{from_row_major, spd_solve, Decomposition};
use crate::model_trait::DynamicsModel;

/// How the reduction chooses its independent coordinates.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Basis {
    /// An orthonormal null-space basis of `Φ_q` (from its SVD).
    NullSpace,
    /// These coordinates (indices into `q`) are the independent ones.
    Joints(Vec<usize>),
}

/// What the SVD of `Φ_q` says about a configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintAnalysis {
    /// Numerical rank of `Φ_q`.
    pub rank: usize,
    /// Mobility `dof − rank`.
    pub mobility: usize,
    /// Singular values of `Φ_q`, largest first.
    pub singular_values: Vec<f64>,
}

/// Analyses `Φ_q` at `q`: rank, mobility and singular values.
pub fn analyse(model: &mut dyn DynamicsModel, q: &[f64]) -> SolverResult<ConstraintAnalysis> {
    let (n, m) = (model.dof(), model.constraint_equations());
    check_len("q", q, n)?;
    let mut phi_q = vec![0.0; m * n];
    model.constraint_jacobian(q, &mut phi_q)?;
    let svd = Decomposition::new(from_row_major(&phi_q, m, n).as_ref())?;
    Ok(ConstraintAnalysis {
        rank: svd.rank,
        mobility: n - svd.rank,
        singular_values: svd.s,
    })
}

/// Workspace for reduced closed-chain forward dynamics.
#[derive(Clone, Debug)]
pub struct Reduction {
    terms: Terms,
    /// Baumgarte gains.
    pub gains: Baumgarte,
    /// Relative singular-value threshold of the singular-configuration diagnostic
    /// (default `1e-6`).
    pub singular_tolerance: f64,
    basis: Basis,
    rank: usize,
    singular_values: Vec<f64>,
    independent_accelerations: Vec<f64>,
}

impl Reduction {
    /// A workspace for `model`, with the rank of its loop equations taken from the (regular)
    /// configuration `q`. With [`Basis::Joints`], their number must equal the mobility.
    pub fn new(
        model: &mut dyn DynamicsModel,
        q: &[f64],
        basis: Basis,
        gains: Baumgarte,
    ) -> SolverResult<Reduction> {
        let analysis = analyse(model, q)?;
        let n = model.dof();
        if let Basis::Joints(joints) = &basis {
            if joints.len() != analysis.mobility || joints.iter().any(|&j| j >= n) {
                return Err(SolverError::Invalid(format!(
                    "reduction: {} independent coordinates given, but the mechanism has mobility {} ({} coordinates, loop equations of rank {})",
                    joints.len(),
                    analysis.mobility,
                    n,
                    analysis.rank
                )));
            }
            let mut sorted = joints.clone();
            sorted.sort_unstable();
            sorted.dedup();
            if sorted.len() != joints.len() {
                return Err(SolverError::Invalid(
                    "reduction: an independent coordinate is named twice".into(),
                ));
            }
        }
        Ok(Reduction {
            terms: Terms::new(n, model.constraint_equations()),
            gains,
            singular_tolerance: 1e-6,
            basis,
            rank: analysis.rank,
            singular_values: analysis.singular_values,
            independent_accelerations: vec![0.0; analysis.mobility],
        })
    }

    /// The rank of the loop equations this reduction assumes.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// The singular values of `Φ_q` at the last solve (or at construction).
    pub fn singular_values(&self) -> &[f64] {
        &self.singular_values
    }

    /// The accelerations `ü` of the independent coordinates at the last solve.
    pub fn independent_accelerations(&self) -> &[f64] {
        &self.independent_accelerations
    }

    /// `q̈` of the closed chain under joint torques `tau` into `qdd`.
    pub fn acceleration(
        &mut self,
        model: &mut dyn DynamicsModel,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> SolverResult<()> {
        let (n, m, r) = (self.terms.n, self.terms.m, self.rank);
        check_len("tau", tau, n)?;
        check_len("qdd", qdd, n)?;
        self.terms.evaluate(model, q, qd, self.gains)?;
        let t = &self.terms;
        let phi_q = from_row_major(&t.phi_q, m, n);
        let svd = Decomposition::new(phi_q.as_ref())?;
        self.singular_values.clone_from(&svd.s);
        let largest = svd.s.first().copied().unwrap_or(0.0);
        let floor = self.singular_tolerance * largest.max(f64::MIN_POSITIVE);
        if r > 0 && svd.s[r - 1] <= floor {
            return Err(SolverError::SingularConfiguration {
                reason: format!(
                    "the loop-closure Jacobian Φ_q is (nearly) rank deficient: its singular value {} is {:.3e}, below {:.1e} × the largest",
                    r, svd.s[r - 1], self.singular_tolerance
                ),
                singular_values: svd.s.clone(),
            });
        }
        // Particular acceleration: q̈ₚ = Φ_q⁺ γ̂ (nominal rank), or with a partition the
        // one that leaves the independent joints unaccelerated, [0; Φ_v⁺ γ̂].
        let d = n - r;
        let mut qdd_p = vec![0.0; n];
        let basis: Mat<f64> = match &self.basis {
            Basis::NullSpace => {
                let mut truncated = svd.clone();
                truncated.rank = r;
                truncated.pinv_solve(&t.gamma, &mut qdd_p);
                svd.v.subcols(r, d).to_owned()
            }
            Basis::Joints(u) => partition_basis(&phi_q, u, floor, model, &t.gamma, &mut qdd_p)?,
        };
        // (Bᵀ D B) ü = Bᵀ (τ − bias − D q̈ₚ).
        let dm = from_row_major(&t.d, n, n);
        let f: Vec<f64> = (0..n)
            .map(|i| tau[i] - t.bias[i] - (0..n).map(|j| dm[(i, j)] * qdd_p[j]).sum::<f64>())
            .collect();
        let db = &dm * &basis;
        let reduced_mass = basis.transpose() * &db;
        let reduced_force: Vec<f64> = (0..d)
            .map(|a| (0..n).map(|i| basis[(i, a)] * f[i]).sum())
            .collect();
        let names = |a: usize| match &self.basis {
            Basis::Joints(u) => model.coordinate_name(u[a]).to_string(),
            Basis::NullSpace => format!("null-space coordinate {a}"),
        };
        spd_solve(
            &reduced_mass,
            &reduced_force,
            &mut self.independent_accelerations,
            &names,
        )?;
        for i in 0..n {
            qdd[i] = qdd_p[i]
                + (0..d)
                    .map(|a| basis[(i, a)] * self.independent_accelerations[a])
                    .sum::<f64>();
        }
        Ok(())
    }
}

/// `B = [I; −Φ_v⁺ Φ_u]` (rows of `u` get the identity) and the particular acceleration
/// `[0; Φ_v⁺ γ̂]` into `particular`, or the dead-centre diagnostic.
fn partition_basis(
    phi_q: &Mat<f64>,
    u: &[usize],
    floor: f64,
    model: &dyn DynamicsModel,
    gamma: &[f64],
    particular: &mut [f64],
) -> SolverResult<Mat<f64>> {
    let (m, n) = (phi_q.nrows(), phi_q.ncols());
    let v: Vec<usize> = (0..n).filter(|j| !u.contains(j)).collect();
    let phi_v = Mat::from_fn(m, v.len(), |i, k| phi_q[(i, v[k])]);
    let svd_v = Decomposition::new(phi_v.as_ref())?;
    let smallest = svd_v
        .s
        .get(v.len().saturating_sub(1))
        .copied()
        .unwrap_or(0.0);
    if !v.is_empty() && (svd_v.s.len() < v.len() || smallest <= floor) {
        let names: Vec<&str> = u.iter().map(|&j| model.coordinate_name(j)).collect();
        return Err(SolverError::SingularConfiguration {
            reason: format!(
                "the independent coordinates [{}] do not determine the others here (a dead centre: the dependent columns of Φ_q have smallest singular value {:.3e})",
                names.join(", "),
                smallest
            ),
            singular_values: svd_v.s,
        });
    }
    let mut basis = Mat::<f64>::zeros(n, u.len());
    let mut col = vec![0.0; v.len()];
    svd_v.pinv_solve(gamma, &mut col);
    particular.iter_mut().for_each(|p| *p = 0.0);
    for (k, &vk) in v.iter().enumerate() {
        particular[vk] = col[k];
    }
    let mut rhs = vec![0.0; m];
    for (a, &ua) in u.iter().enumerate() {
        basis[(ua, a)] = 1.0;
        for (i, ri) in rhs.iter_mut().enumerate() {
            *ri = -phi_q[(i, ua)];
        }
        svd_v.pinv_solve(&rhs, &mut col);
        for (k, &vk) in v.iter().enumerate() {
            basis[(vk, a)] = col[k];
        }
    }
    Ok(basis)
}
