//! Physically consistent identification: a semidefinite program solved by clarabel.
//!
//! Least squares fits the base parameters only, and nothing stops the standard parameters
//! behind them from describing an impossible body (negative mass, an inertia that breaks
//! the triangle inequality). A body is physically consistent exactly when its 4×4
//! pseudo-inertia `J = ∫ r̄ r̄ᵀ dm` ([`pseudo_inertia`](super::pseudo_inertia)) is
//! positive semi-definite (Wensing, Kim and Slotine, IEEE RA-L 3(1), 2018). `J` is
//! linear in the standard parameters, so the problem
//!
//! ```text
//! minimise   (K π − π̂_b)ᵀ C⁻¹ (K π − π̂_b) + λ ‖π − π_prior‖²
//! subject to J_b(π) ⪰ 0 for every body b
//! ```
//!
//! is a convex quadratic program over positive semi-definite cones. `π̂_b` is the
//! least-squares [`Fit`] and `C = σ̂² (WᵀW)⁻¹` its covariance, so the first term is the
//! Mahalanobis distance to the least-squares estimate, in units of its own uncertainty
//! (equal, up to a constant, to `‖W K π − τ‖² / σ̂²`: the residual the fit adds, measured
//! in noise variances). It is solved over the standard parameters `π`, so the base
//! parameters are `K π` and every body is consistent at once. The regularisation
//! `λ = ε / max(‖π_prior‖², 1)` (`ε` = [`ConsistentOptions::regularization`]) chooses,
//! among the standard parameters that fit equally well, the ones closest to the prior
//! (usually the robot description's own values); moving all of `π_prior`'s length costs
//! only `ε` in those units.
//!
//! With friction columns ([`observe_with_friction`](super::observe_with_friction)) the
//! friction coefficients join the variables, constrained to be non-negative.
//!
//! Interior-point solutions lie on the cone's boundary only to the solver's tolerance:
//! the eigenvalues of each `J` are clipped at zero afterwards (a change of order `1e-9`),
//! so that the result passes the robot description's own positive semi-definiteness check.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, SolverStatus,
    SupportedConeT::{self, NonnegativeConeT, PSDTriangleConeT, ZeroConeT},
};
use faer::Mat;
use nalgebra::{DMatrix, DVector, Matrix4, SymmetricEigen};

use super::{check_len, pseudo_inertia, BaseParameters, Fit, IdentifyError, Observation, Result};
use crate::reference::PARAMETERS_PER_BODY;

/// Settings of [`consistent_fit`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConsistentOptions {
    /// `ε`, the weight of the pull towards the prior relative to the data term.
    pub regularization: f64,
}

impl Default for ConsistentOptions {
    fn default() -> Self {
        ConsistentOptions {
            regularization: 1e-6,
        }
    }
}

/// The result of [`consistent_fit`].
#[derive(Clone, Debug, PartialEq)]
pub struct ConsistentFit {
    /// The standard parameters (every body's pseudo-inertia positive semi-definite).
    pub standard: DVector<f64>,
    /// Their base parameters `K π`.
    pub base: DVector<f64>,
    /// Friction coefficients (`fv` per joint, then `fc`), not negative; empty when the
    /// observation has no friction columns.
    pub friction: DVector<f64>,
    /// RMS of the torque residual over all rows.
    pub residual_rms: f64,
    /// RMS of the torque residual per joint.
    pub joint_rms: Vec<f64>,
    /// The smallest eigenvalue of each body's pseudo-inertia (bodies 1, 2, …).
    pub min_eigenvalues: Vec<f64>,
    /// Interior-point iterations used.
    pub iterations: u32,
}

/// Row `e` of the map from a body's ten standard parameters to the entries of its
/// pseudo-inertia, in clarabel's order for a PSD triangle (upper triangle, column by
/// column, off-diagonal entries scaled by √2).
fn triangle_rows() -> [[f64; PARAMETERS_PER_BODY]; PARAMETERS_PER_BODY] {
    let entries = [
        (0, 0),
        (0, 1),
        (1, 1),
        (0, 2),
        (1, 2),
        (2, 2),
        (0, 3),
        (1, 3),
        (2, 3),
        (3, 3),
    ];
    let mut rows = [[0.0; PARAMETERS_PER_BODY]; PARAMETERS_PER_BODY];
    for (e, &(r, c)) in entries.iter().enumerate() {
        let scale = if r == c {
            1.0
        } else {
            std::f64::consts::SQRT_2
        };
        for k in 0..PARAMETERS_PER_BODY {
            let mut unit = [0.0; PARAMETERS_PER_BODY];
            unit[k] = 1.0;
            rows[e][k] = scale * pseudo_inertia(&unit)[(r, c)];
        }
    }
    rows
}

/// The standard parameters of a pseudo-inertia (inverse of `pseudo_inertia`).
fn parameters_of(j: &Matrix4<f64>) -> [f64; PARAMETERS_PER_BODY] {
    let sigma = j.fixed_view::<3, 3>(0, 0);
    let trace = sigma.trace();
    [
        j[(3, 3)],
        j[(0, 3)],
        j[(1, 3)],
        j[(2, 3)],
        trace - sigma[(0, 0)],
        -sigma[(0, 1)],
        -sigma[(0, 2)],
        trace - sigma[(1, 1)],
        -sigma[(1, 2)],
        trace - sigma[(2, 2)],
    ]
}

/// Fits standard parameters whose every body is physically consistent (see the module
/// docs) from the least-squares `fit` of the same `observation`; `prior` (standard
/// parameters) breaks ties among equally good fits.
pub fn consistent_fit(
    base: &BaseParameters,
    observation: &Observation,
    fit: &Fit,
    prior: &[f64],
    options: &ConsistentOptions,
) -> Result<ConsistentFit> {
    let p = base.standard_count();
    check_len("prior", prior, p)?;
    let nb = base.count();
    let columns = observation.regressor.ncols();
    let extra = columns.saturating_sub(nb);
    check_len("fit", fit.parameters.as_slice(), columns)?;
    let rows = observation.regressor.nrows().max(1) as f64;
    let k = base.combination();
    // σ̂², floored for noise-free data so that the scaling stays finite.
    let floor = 1e-24 * observation.torque.norm_squared() / rows + 1e-300;
    let variance =
        (fit.residual_rms * fit.residual_rms * rows / (rows - columns as f64).max(1.0)).max(floor);
    // Shifted variables x = π − π0, where π0 has the least-squares base parameters
    // (K π0 = π̂_b), and y = f − f̂ for friction, so that the optimal objective is the
    // small χ² increase itself and the solver's absolute tolerances apply to it.
    let pi0 = base.to_standard(&fit.parameters.as_slice()[..nb], prior)?;
    let f0 = &fit.parameters.as_slice()[nb..];
    // The data term as ‖u‖² with u = R [K x; y] / σ̂ (R the triangular factor of W's QR,
    // RᵀR = WᵀW), an auxiliary variable tied by equalities: better scaled for the
    // interior-point method than the Hessian itself.
    let w = &observation.regressor;
    let r_factor = Mat::from_fn(w.nrows(), columns, |i, j| w[(i, j)])
        .qr()
        .R()
        .to_owned();
    let sigma = variance.sqrt();
    let mut lift = DMatrix::zeros(columns, p + extra);
    lift.view_mut((0, 0), (nb, p)).copy_from(k);
    for e in 0..extra {
        lift[(nb + e, p + e)] = 1.0;
    }
    let rk = DMatrix::from_fn(columns, columns, |i, j| r_factor[(i, j)] / sigma) * lift;
    let prior_norm = prior.iter().map(|x| x * x).sum::<f64>().max(1.0);
    let lambda = options.regularization / prior_norm;
    let m = p + extra;
    let n = m + columns;
    // Variables [x, y, u]: ½ [x y u]ᵀ P [x y u] + qᵀ x with P = diag(2λ, 2λ, 2).
    let dense_p: Vec<Vec<f64>> = (0..n)
        .map(|r| {
            (0..n)
                .map(|c| match (r == c, r < m) {
                    (true, true) => 2.0 * lambda,
                    (true, false) => 2.0,
                    _ => 0.0,
                })
                .collect()
        })
        .collect();
    let pm = CscMatrix::from(&dense_p);
    let mut linear: Vec<f64> = (0..p).map(|i| 2.0 * lambda * (pi0[i] - prior[i])).collect();
    linear.resize(n, 0.0);
    let (am, rhs, cones) = constraints(&rk, pi0.as_slice(), f0, n);
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&pm, &linear, &am, &rhs, &cones, settings)
        .map_err(|e| IdentifyError::Solver(format!("clarabel rejected the problem: {e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        other => {
            return Err(IdentifyError::Solver(format!(
                "clarabel stopped with status {other:?}"
            )))
        }
    }
    let mut standard = DVector::from_column_slice(&solver.solution.x[..p]) + &pi0;
    let min_eigenvalues = clip_to_consistent(&mut standard);
    let base_values = base.to_base(standard.as_slice())?;
    let friction = DVector::from_fn(extra, |e, _| (f0[e] + solver.solution.x[p + e]).max(0.0));
    let mut all = base_values.as_slice().to_vec();
    all.extend(friction.iter());
    let (residual_rms, joint_rms) = observation.residual_rms(&DVector::from_vec(all));
    Ok(ConsistentFit {
        standard,
        base: base_values,
        friction,
        residual_rms,
        joint_rms,
        min_eigenvalues,
        iterations: solver.solution.iterations,
    })
}

/// The equalities and cones over the variables `[x, y, u]` (`n` of them): `u` tied to
/// `rk` (`R K / σ̂` lifted over the friction), each body's pseudo-inertia
/// `J(π0 + x)` positive semidefinite, and the friction `f̂ + y` not negative.
fn constraints(
    rk: &DMatrix<f64>,
    pi0: &[f64],
    f0: &[f64],
    n: usize,
) -> (CscMatrix<f64>, Vec<f64>, Vec<SupportedConeT<f64>>) {
    let (columns, m) = (rk.nrows(), rk.ncols());
    let p = pi0.len();
    let extra = f0.len();
    let bodies = p / PARAMETERS_PER_BODY;
    let map = triangle_rows();
    let mut a_rows = Vec::with_capacity(columns + p + extra);
    let mut rhs = Vec::with_capacity(columns + p + extra);
    // Equalities: u − (R / σ̂) [K x; y] = 0.
    for i in 0..columns {
        let mut full: Vec<f64> = (0..m).map(|c| -rk[(i, c)]).collect();
        full.resize(n, 0.0);
        full[m + i] = 1.0;
        a_rows.push(full);
        rhs.push(0.0);
    }
    // Cones: s = vec J(π0 + x) = M π0 + M x = b − A x with A = −M, b = M π0.
    for b in 0..bodies {
        for row in &map {
            let mut full = vec![0.0; n];
            let mut offset = 0.0;
            for (kk, &x) in row.iter().enumerate() {
                full[PARAMETERS_PER_BODY * b + kk] = -x;
                offset += x * pi0[PARAMETERS_PER_BODY * b + kk];
            }
            a_rows.push(full);
            rhs.push(offset);
        }
    }
    // Friction coefficients are not negative: s = f̂ + y ≥ 0.
    for (e, &f) in f0.iter().enumerate() {
        let mut full = vec![0.0; n];
        full[p + e] = -1.0;
        a_rows.push(full);
        rhs.push(f);
    }
    let mut cones = vec![ZeroConeT(columns)];
    cones.extend((0..bodies).map(|_| PSDTriangleConeT(4)));
    if extra > 0 {
        cones.push(NonnegativeConeT(extra));
    }
    (CscMatrix::from(&a_rows), rhs, cones)
}

/// Clips each body's pseudo-inertia in `standard` to its positive semidefinite part
/// (the solver's tolerance can leave eigenvalues a little below zero) and returns
/// the smallest eigenvalue of each.
fn clip_to_consistent(standard: &mut DVector<f64>) -> Vec<f64> {
    let bodies = standard.len() / PARAMETERS_PER_BODY;
    let mut min_eigenvalues = Vec::with_capacity(bodies);
    for b in 0..bodies {
        let block = &standard.as_slice()[PARAMETERS_PER_BODY * b..PARAMETERS_PER_BODY * (b + 1)];
        let eig = SymmetricEigen::new(pseudo_inertia(block));
        let clipped = eig.eigenvalues.map(|x| x.max(0.0));
        let j = eig.eigenvectors * Matrix4::from_diagonal(&clipped) * eig.eigenvectors.transpose();
        let params = parameters_of(&j);
        standard.as_mut_slice()[PARAMETERS_PER_BODY * b..PARAMETERS_PER_BODY * (b + 1)]
            .copy_from_slice(&params);
        min_eigenvalues.push(SymmetricEigen::new(j).eigenvalues.min());
    }
    min_eigenvalues
}
