//! Ordinary least squares on the base parameters.
//!
//! The reduced regressors of all samples are stacked into `W` (one row per joint and
//! sample, joints in order within a sample) and the torques into `τ`; `π̂_b` minimises
//! `‖W π_b − τ‖²`, computed from faer's thin SVD `W = U Σ Vᵀ` as `V Σ⁻¹ Uᵀ τ`. With
//! `r` base parameters and `N` rows, the noise variance is estimated as
//! `σ̂² = ‖W π̂_b − τ‖² / (N − r)` and the standard deviations are the square roots of the
//! diagonal of `σ̂² (Wᵀ W)⁻¹ = σ̂² V Σ⁻² Vᵀ` (the classical estimate for independent
//! noise of equal variance on every torque). The condition number is `σ_max / σ_min` of
//! `W` as it stands, in SI units, without column scaling.
//!
//! # Weighted least squares
//!
//! Joints rarely share one noise level (a base joint's torque sensor sees more than a
//! wrist's). [`noise_weights`] estimates each joint's noise from an ordinary fit's
//! residual, `σ̂_j² = ‖ρ_j‖² / N_s · N / (N − r)` (`ρ_j` the residual rows of joint `j`,
//! `N_s` samples, the same degrees-of-freedom correction as above), and weighs joint `j`
//! by `w_j = 1 / σ̂_j` (a joint whose residual vanishes gets the largest other weight
//! times `10⁶`, or `1` when all vanish). [`weighted_least_squares`] multiplies each row
//! by its joint's weight and solves as above, so that the weighted noise has unit
//! variance and the standard deviations come from `(Wᵀ diag(w²) W)⁻¹` (Gautier and
//! Poignet's two-step estimate, Int. J. Adapt. Control Signal Process. 15, 2001); the
//! condition number is that of the weighted `W`, the residual RMS that of the torques as
//! measured.

use faer::Mat;
use nalgebra::{DMatrix, DVector};

use super::{check_len, BaseParameters, IdentifyError, Result};
use crate::reference::Oracle;

/// One measured sample: positions, velocities, accelerations and torques, each of
/// length `dof` in the robot's independent-coordinate order.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Accelerations.
    pub qdd: Vec<f64>,
    /// Joint torques (forces for prismatic joints).
    pub tau: Vec<f64>,
}

/// The stacked reduced regressor and torques of a set of samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// `W`: `dof · samples` rows, one column per base parameter, then (with friction)
    /// one viscous column `q̇_j` per coordinate of [`Observation::friction`], then one
    /// Coulomb column `sign(q̇_j)` per such coordinate.
    pub regressor: DMatrix<f64>,
    /// The coordinates whose friction is fitted, increasing (empty: none).
    pub friction: Vec<usize>,
    /// The stacked torques.
    pub torque: DVector<f64>,
    /// Joints per sample.
    pub dof: usize,
}

/// Stacks `Y_b` and `τ` over `samples` for the robot behind `oracle`, with the friction
/// columns of the joints whose friction the robot models (`Robot::friction_joints`), so
/// that the fit's parameters are the base parameters, then `fv`, then `fc` of those
/// joints.
pub fn observe(
    oracle: &mut Oracle,
    base: &BaseParameters,
    samples: &[Sample],
) -> Result<Observation> {
    let friction = oracle.friction_coordinates();
    stack(oracle, base, samples, friction)
}

/// [`observe`] with joint friction `τ_f,j = fv_j q̇_j + fc_j sign(q̇_j)` (viscous and
/// Coulomb, `sign(0) = 0`) on every joint, whether the robot models it or not: `2 · dof`
/// more columns, so the fit's parameters are the base parameters, then `fv` per joint,
/// then `fc` per joint.
pub fn observe_with_friction(
    oracle: &mut Oracle,
    base: &BaseParameters,
    samples: &[Sample],
) -> Result<Observation> {
    let friction = (0..oracle.dof()).collect();
    stack(oracle, base, samples, friction)
}

fn stack(
    oracle: &mut Oracle,
    base: &BaseParameters,
    samples: &[Sample],
    friction: Vec<usize>,
) -> Result<Observation> {
    if oracle.loop_equations() > 0 {
        return Err(IdentifyError::Loops(oracle.loop_equations()));
    }
    let dof = oracle.dof();
    let nb = base.count();
    let nf = friction.len();
    let mut y = DMatrix::zeros(dof, base.standard_count());
    let columns = nb + 2 * nf;
    let mut regressor = DMatrix::zeros(dof * samples.len(), columns);
    let mut torque = DVector::zeros(dof * samples.len());
    for (s, sample) in samples.iter().enumerate() {
        check_len("tau", &sample.tau, dof)?;
        oracle.regressor_into(&sample.q, &sample.qd, &sample.qdd, &mut y)?;
        for r in 0..dof {
            for (k, &c) in base.independent().iter().enumerate() {
                regressor[(s * dof + r, k)] = y[(r, c)];
            }
            torque[s * dof + r] = sample.tau[r];
        }
        for (k, &r) in friction.iter().enumerate() {
            let v = sample.qd[r];
            regressor[(s * dof + r, nb + k)] = v;
            regressor[(s * dof + r, nb + nf + k)] = sdem_dynamics::robot::sign(v);
        }
    }
    Ok(Observation {
        regressor,
        friction,
        torque,
        dof,
    })
}

impl Observation {
    /// The observation with joint `j`'s rows (regressor and torque) multiplied by
    /// `weights[j]` (positive and finite).
    pub fn weighted(&self, weights: &[f64]) -> Result<Observation> {
        check_len("weights", weights, self.dof)?;
        if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
            return Err(IdentifyError::LinearAlgebra(format!(
                "a joint weight is {w}; weights must be positive and finite"
            )));
        }
        let mut weighted = self.clone();
        for r in 0..weighted.regressor.nrows() {
            let w = weights[r % self.dof.max(1)];
            weighted.regressor.row_mut(r).scale_mut(w);
            weighted.torque[r] *= w;
        }
        Ok(weighted)
    }

    /// The torque residual RMS of base parameters `base`: overall, then per joint.
    pub fn residual_rms(&self, base: &DVector<f64>) -> (f64, Vec<f64>) {
        let residual = &self.regressor * base - &self.torque;
        let rows = residual.len().max(1);
        let overall = (residual.norm_squared() / rows as f64).sqrt();
        let samples = (residual.len() / self.dof.max(1)).max(1);
        let joints = (0..self.dof)
            .map(|j| {
                let sum: f64 = residual
                    .iter()
                    .skip(j)
                    .step_by(self.dof)
                    .map(|e| e * e)
                    .sum();
                (sum / samples as f64).sqrt()
            })
            .collect();
        (overall, joints)
    }
}

/// A least-squares estimate of the base parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// `π̂_b`, in the order of [`BaseParameters::independent`] (then the friction
    /// coefficients, when the observation has them).
    pub parameters: DVector<f64>,
    /// Standard deviation of each estimate (infinite for a direction the data do not
    /// excite).
    pub std_dev: DVector<f64>,
    /// `σ_max / σ_min` of the stacked regressor (infinite when it is rank deficient).
    pub condition_number: f64,
    /// RMS of the torque residual over all rows.
    pub residual_rms: f64,
    /// RMS of the torque residual per joint.
    pub joint_rms: Vec<f64>,
    /// Singular values of the stacked regressor, largest first.
    pub singular_values: Vec<f64>,
}

/// Ordinary least squares on an [`Observation`] (see the module docs).
///
/// Fails with [`IdentifyError::TooFewSamples`] when there are not more rows than
/// parameters. A rank-deficient `W` gives the minimum-norm solution (singular values below
/// `1e-12 ×` the largest are dropped), an infinite condition number and infinite standard
/// deviations along the unexcited directions.
pub fn least_squares(observation: &Observation) -> Result<Fit> {
    let w = &observation.regressor;
    let (rows, nb) = (w.nrows(), w.ncols());
    if rows <= nb {
        return Err(IdentifyError::TooFewSamples {
            rows,
            parameters: nb,
        });
    }
    let a = Mat::from_fn(rows, nb, |r, c| w[(r, c)]);
    let svd = a
        .thin_svd()
        .map_err(|e| IdentifyError::LinearAlgebra(format!("SVD did not converge: {e:?}")))?;
    let (u, v) = (svd.U(), svd.V());
    let s: Vec<f64> = (0..nb).map(|k| svd.S().column_vector()[k]).collect();
    let largest = s.first().copied().unwrap_or(0.0);
    let kept = |k: usize| s[k] > 1e-12 * largest && s[k] > 0.0;
    let tau = &observation.torque;
    let mut parameters = DVector::zeros(nb);
    for k in (0..nb).filter(|&k| kept(k)) {
        let mut c = 0.0;
        for r in 0..rows {
            c += u[(r, k)] * tau[r];
        }
        c /= s[k];
        for j in 0..nb {
            parameters[j] += v[(j, k)] * c;
        }
    }
    let (residual_rms, joint_rms) = observation.residual_rms(&parameters);
    let sigma2 = residual_rms * residual_rms * rows as f64 / (rows - nb) as f64;
    let std_dev = DVector::from_fn(nb, |j, _| {
        let mut var = 0.0;
        for k in 0..nb {
            if v[(j, k)] == 0.0 {
                continue;
            }
            var += if kept(k) {
                v[(j, k)] * v[(j, k)] / (s[k] * s[k])
            } else {
                f64::INFINITY
            };
        }
        (sigma2 * var).sqrt()
    });
    let smallest = s.last().copied().unwrap_or(0.0);
    let condition_number = if smallest > 0.0 {
        largest / smallest
    } else {
        f64::INFINITY
    };
    Ok(Fit {
        parameters,
        std_dev,
        condition_number,
        residual_rms,
        joint_rms,
        singular_values: s,
    })
}

/// Per-joint weights `1 / σ̂_j` from the residual of `fit` on `observation` (see the
/// module docs), and the noise estimates `σ̂_j`.
pub fn noise_weights(observation: &Observation, fit: &Fit) -> (Vec<f64>, Vec<f64>) {
    let rows = observation.regressor.nrows();
    let r = observation.regressor.ncols();
    let correction = if rows > r {
        rows as f64 / (rows - r) as f64
    } else {
        1.0
    };
    let sigma: Vec<f64> = fit
        .joint_rms
        .iter()
        .map(|rms| rms * correction.sqrt())
        .collect();
    let largest = sigma
        .iter()
        .filter(|s| **s > 0.0)
        .map(|s| 1.0 / s)
        .fold(0.0, f64::max);
    let weights = sigma
        .iter()
        .map(|&s| match (s > 0.0, largest > 0.0) {
            (true, _) => 1.0 / s,
            (false, true) => 1e6 * largest,
            (false, false) => 1.0,
        })
        .collect();
    (weights, sigma)
}

/// Least squares with joint `j`'s rows weighted by `weights[j]` (see the module docs).
pub fn weighted_least_squares(observation: &Observation, weights: &[f64]) -> Result<Fit> {
    let mut fit = least_squares(&observation.weighted(weights)?)?;
    let (rms, joints) = observation.residual_rms(&fit.parameters);
    fit.residual_rms = rms;
    fit.joint_rms = joints;
    Ok(fit)
}
