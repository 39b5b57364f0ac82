//! Tests of the reference, each against something independent of RNEA and CRBA: closed
//! forms, finite differences, and kinematics composed directly from `Joint::transform`.

mod closed_form;
mod consistency;
mod errors;
mod features;
mod floating;
mod jacobians;
mod lagrange;
mod loops;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use sdem_dynamics::{Robot, Transform};

use crate::fixtures::SplitMix64;

/// Full-tree coordinates for independent `q` (couplings whose leaders are independent).
pub(super) fn expand(robot: &Robot, q: &[f64]) -> Vec<f64> {
    let indep = robot.independent_joints();
    let mut full = vec![0.0; robot.joints.len()];
    for (col, &j) in indep.iter().enumerate() {
        full[j] = q[col];
    }
    for c in &robot.couplings {
        assert!(
            indep.contains(&c.leader),
            "test helper needs independent leaders"
        );
        full[c.follower] = c.multiplier * full[c.leader] + c.offset;
    }
    full
}

/// World placements of all bodies composed from `Joint::transform` (not the oracle's code).
pub(super) fn poses(robot: &Robot, q: &[f64]) -> Vec<Transform> {
    let full = expand(robot, q);
    let mut out = vec![Transform::identity(); robot.bodies.len()];
    for (k, j) in robot.joints.iter().enumerate() {
        out[k + 1] = out[j.parent].compose(&j.transform(full[k]));
    }
    out
}

/// World placement of frame `k`, from [`poses`].
pub(super) fn frame_placement(robot: &Robot, q: &[f64], k: usize) -> Transform {
    let f = &robot.frames[k];
    poses(robot, q)[f.body].compose(&f.transform)
}

/// `q + t·d`.
pub(super) fn along(q: &[f64], d: &[f64], t: f64) -> Vec<f64> {
    q.iter().zip(d).map(|(a, b)| a + t * b).collect()
}

/// The unit vector `e_i` of length `n`.
pub(super) fn unit(n: usize, i: usize) -> Vec<f64> {
    let mut e = vec![0.0; n];
    e[i] = 1.0;
    e
}

/// Fourth-order central difference `f'(0) ≈ (f(−2h) − 8f(−h) + 8f(h) − f(2h)) / 12h`.
pub(super) fn d5<F: FnMut(f64) -> DVector<f64>>(mut f: F, h: f64) -> DVector<f64> {
    (f(-2.0 * h) - f(-h) * 8.0 + f(h) * 8.0 - f(2.0 * h)) / (12.0 * h)
}

/// Scalar version of [`d5`].
pub(super) fn d5s<F: FnMut(f64) -> f64>(mut f: F, h: f64) -> f64 {
    (f(-2.0 * h) - 8.0 * f(-h) + 8.0 * f(h) - f(2.0 * h)) / (12.0 * h)
}

/// Fourth-order central difference of a matrix-valued function.
pub(super) fn d5m<F: FnMut(f64) -> Matrix3<f64>>(mut f: F, h: f64) -> Matrix3<f64> {
    (f(-2.0 * h) - f(-h) * 8.0 + f(h) * 8.0 - f(2.0 * h)) / (12.0 * h)
}

/// `vee` of the skew part of `m`.
pub(super) fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) * 0.5
}

/// A random state `(q, q̇, q̈)` of length `n`.
pub(super) fn state(rng: &mut SplitMix64, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        rng.vector(n, -3.0, 3.0),
        rng.vector(n, -2.0, 2.0),
        rng.vector(n, -3.0, 3.0),
    )
}

/// Asserts `|a − b|∞ ≤ tol · (1 + |b|∞)`.
pub(super) fn assert_close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}: shapes differ");
    let err = (a - b).amax();
    let scale = 1.0 + b.amax();
    assert!(
        err <= tol * scale,
        "{what}: error {err:e} > {tol:e}·{scale}\n got {a}\n expected {b}"
    );
}

/// [`assert_close`] for vectors.
pub(super) fn assert_close_v(a: &DVector<f64>, b: &DVector<f64>, tol: f64, what: &str) {
    assert_close(
        &DMatrix::from_column_slice(a.len(), 1, a.as_slice()),
        &DMatrix::from_column_slice(b.len(), 1, b.as_slice()),
        tol,
        what,
    );
}

/// The robots most tests run on: trees, chains, couplings and a floating base.
pub(super) fn sample_robots() -> Vec<Robot> {
    use crate::fixtures::*;
    vec![
        random_chain(1, 5),
        random_tree(2, 7),
        random_tree(3, 9),
        random_coupled_tree(4, 8),
        random_coupled_tree(11, 10),
        random_floating_tree(5, 3),
    ]
}
