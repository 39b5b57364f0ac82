//! The floating-base RNEA and CRBA (free root body, base velocity in the root
//! frame) against things outside them: the Euler-coordinate model of the same
//! robot (the oracle's RNEA and CRBA on the free joint's six coordinates, mapped
//! through the velocity map `G`), statics, and the fixed-base oracle of the tree
//! with gravity turned into the root frame.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use sdem_dynamics::{Base, Robot};

use crate::fixtures::{random_floating_tree, SplitMix64};
use crate::reference::{quaternion_rotation, Oracle};

fn rot(axis: usize, a: f64) -> Matrix3<f64> {
    let mut v = Vector3::zeros();
    v[axis] = 1.0;
    nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(v), a).into_inner()
}

/// `a ⊗ b` for quaternions `(w, x, y, z)`.
fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// The base pose of Euler coordinates `x[0..6]` (position, then XYZ intrinsic angles).
fn pose_of(x: &[f64]) -> Vec<f64> {
    let half = |i: usize| (0.5 * x[3 + i]).sin_cos();
    let ((sx, cx), (sy, cy), (sz, cz)) = (half(0), half(1), half(2));
    let q = qmul(
        qmul([cx, sx, 0.0, 0.0], [cy, 0.0, sy, 0.0]),
        [cz, 0.0, 0.0, sz],
    );
    vec![x[0], x[1], x[2], q[0], q[1], q[2], q[3]]
}

/// The velocity map `G(x)` with `(base_vel, qd) = G ẋ`: `v = Rᵀ ṗ`, `ω` from the
/// Euler rates, the identity on the tree joints.
fn velocity_map(x: &[f64]) -> DMatrix<f64> {
    let n = x.len();
    let (rx, ry, rz) = (rot(0, x[3]), rot(1, x[4]), rot(2, x[5]));
    let r = rx * ry * rz;
    let mut g = DMatrix::identity(n, n);
    g.view_mut((0, 0), (3, 3)).copy_from(&r.transpose());
    let e = [
        rz.transpose() * ry.transpose() * Vector3::x(),
        rz.transpose() * Vector3::y(),
        Vector3::z(),
    ];
    for (c, col) in e.iter().enumerate() {
        for i in 0..3 {
            g[(3 + i, 3 + c)] = col[i];
        }
    }
    g
}

fn robots() -> Vec<Robot> {
    vec![
        random_floating_tree(3, 0),
        random_floating_tree(5, 3),
        random_floating_tree(8, 7),
    ]
}

fn close(a: &DVector<f64>, b: &DVector<f64>, tol: f64, what: &str) {
    let scale = 1.0 + b.amax();
    assert!((a - b).amax() <= tol * scale, "{what}:\n{a}\n{b}");
}

#[test]
fn quaternion_rotation_matches_the_euler_angles_and_normalises() {
    let x = [0.0, 0.0, 0.0, 0.7, -1.2, 2.5];
    let p = pose_of(&x);
    let r = rot(0, x[3]) * rot(1, x[4]) * rot(2, x[5]);
    assert!((quaternion_rotation(&p[3..]).unwrap() - r).norm() < 1e-12);
    let scaled: Vec<f64> = p[3..].iter().map(|v| 3.0 * v).collect();
    assert!((quaternion_rotation(&scaled).unwrap() - r).norm() < 1e-12);
    assert!(quaternion_rotation(&[0.0; 4]).is_err());
}

#[test]
fn mass_matrix_maps_to_the_euler_coordinates() {
    let mut rng = SplitMix64::new(41);
    for robot in robots() {
        let mut o = Oracle::new(&robot).unwrap();
        let n = o.floating_dof().unwrap();
        for _ in 0..10 {
            let x = rng.vector(6 + n, -3.0, 3.0);
            let m = o.floating_mass_matrix(&x[6..]).unwrap();
            assert!((&m - m.transpose()).amax() < 1e-12);
            assert!(m.clone().cholesky().is_some(), "not positive definite");
            let g = velocity_map(&x);
            let euler = o.mass_matrix(&x).unwrap();
            let mapped = g.transpose() * &m * &g;
            assert!(
                (&euler - &mapped).amax() < 1e-10 * (1.0 + euler.amax()),
                "{}",
                robot.name
            );
        }
    }
}

#[test]
fn inverse_dynamics_maps_to_the_euler_coordinates() {
    let mut rng = SplitMix64::new(42);
    for robot in robots() {
        let mut o = Oracle::new(&robot).unwrap();
        let n = o.floating_dof().unwrap();
        for _ in 0..10 {
            let x = rng.vector(6 + n, -3.0, 3.0);
            let xd = rng.vector(6 + n, -2.0, 2.0);
            let xdd = rng.vector(6 + n, -3.0, 3.0);
            let g = velocity_map(&x);
            let (xd_v, xdd_v) = (
                DVector::from_column_slice(&xd),
                DVector::from_column_slice(&xdd),
            );
            // ν = G ẋ, ν̇ = G ẍ + Ġ ẋ (Ġ by a central difference along the motion).
            let h = 1e-6;
            let shifted =
                |t: f64| -> Vec<f64> { x.iter().zip(&xd).map(|(a, b)| a + t * b).collect() };
            let gdot = (velocity_map(&shifted(h)) - velocity_map(&shifted(-h))) / (2.0 * h);
            let nu = &g * &xd_v;
            let nu_dot = &g * &xdd_v + gdot * &xd_v;
            let pose = pose_of(&x);
            let out = o
                .floating_inverse_dynamics(
                    &pose,
                    &nu.as_slice()[..6],
                    &nu_dot.as_slice()[..6],
                    &x[6..],
                    &xd[6..],
                    &xdd[6..],
                )
                .unwrap();
            let euler = o.inverse_dynamics(&x, &xd, &xdd).unwrap();
            close(&(g.transpose() * &out), &euler, 1e-7, &robot.name);
            // And the split into M and the bias.
            let m = o.floating_mass_matrix(&x[6..]).unwrap();
            let bias = o
                .floating_bias(&pose, &nu.as_slice()[..6], &x[6..], &xd[6..])
                .unwrap();
            close(&(m * nu_dot + bias), &out, 1e-10, &robot.name);
        }
    }
}

/// The tree below the root as a fixed-base robot with gravity `g`.
fn fixed_tree(robot: &Robot, g: Vector3<f64>) -> Robot {
    let mut t = robot.clone();
    t.base = Base::Fixed;
    t.gravity = g;
    t.bodies = robot.bodies[6..].to_vec();
    t.joints = robot.joints[6..]
        .iter()
        .map(|j| sdem_dynamics::Joint {
            parent: j.parent - 6,
            child: j.child - 6,
            ..j.clone()
        })
        .collect();
    t.frames.clear();
    t.loops.clear();
    t
}

#[test]
fn at_rest_the_base_holds_the_weight_and_the_joints_the_fixed_tree_gravity() {
    let mut rng = SplitMix64::new(43);
    for robot in robots() {
        let mut o = Oracle::new(&robot).unwrap();
        let n = o.floating_dof().unwrap();
        for _ in 0..5 {
            let x = rng.vector(6 + n, -3.0, 3.0);
            let pose = pose_of(&x);
            let r = quaternion_rotation(&pose[3..]).unwrap();
            let zero = vec![0.0; n];
            let out = o
                .floating_inverse_dynamics(&pose, &[0.0; 6], &[0.0; 6], &x[6..], &zero, &zero)
                .unwrap();
            // Mass and centre of mass of the whole robot in the root frame, from the
            // world poses of the Euler-coordinate model.
            let poses = super::poses(&robot, &x);
            let root = poses[6];
            let (mut mass, mut moment) = (0.0, Vector3::zeros());
            for (b, body) in robot.bodies.iter().enumerate() {
                let i = &body.inertia;
                let c = poses[b].rotation * i.com + poses[b].translation;
                mass += i.mass;
                moment += root.rotation.transpose() * (c - root.translation) * i.mass;
            }
            let g_root = r.transpose() * robot.gravity;
            let force = -g_root * mass;
            let torque = -moment.cross(&g_root);
            let want = DVector::from_iterator(6, force.iter().chain(torque.iter()).copied());
            close(&out.rows(0, 6).into_owned(), &want, 1e-10, "base wrench");
            if n > 0 {
                let mut fixed = Oracle::new(&fixed_tree(&robot, g_root)).unwrap();
                let g = fixed.gravity(&x[6..]).unwrap();
                close(&out.rows(6, n).into_owned(), &g, 1e-10, "joint gravity");
            }
        }
    }
}

#[test]
fn robots_without_a_free_base_are_refused() {
    let robot = crate::fixtures::random_tree(4, 8);
    let mut o = Oracle::new(&robot).unwrap();
    assert!(!o.has_free_base());
    assert!(o.floating_mass_matrix(&[0.0; 2]).is_err());
    let robot = random_floating_tree(6, 2);
    let mut o = Oracle::new(&robot).unwrap();
    assert!(o.has_free_base());
    assert!(o.floating_mass_matrix(&[0.0; 3]).is_err(), "wrong length");
    let pose = [0.0; 7];
    assert!(
        o.floating_bias(&pose, &[0.0; 6], &[0.0; 2], &[0.0; 2])
            .is_err(),
        "zero quaternion"
    );
}
