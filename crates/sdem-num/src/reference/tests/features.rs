//! One small robot per modelling feature, each against a closed form or Newton–Euler written
//! out by hand: a prismatic joint, an off-axis revolute axis, DH-style `post` transforms, a
//! branching tree, a coupling, and a floating base.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use sdem_dynamics::{Base, Body, Coupling, Inertia, Joint, JointKind, Limits, Robot, Transform};

use super::{assert_close, assert_close_v, d5, d5m, poses, state, vee};
use crate::fixtures::{PlanarTwoLink, SplitMix64, G};
use crate::Oracle;

fn joint(kind: JointKind, parent: usize, origin: Transform, axis: Vector3<f64>) -> Joint {
    Joint {
        name: String::new(),
        kind,
        parent,
        child: 0,
        origin,
        axis,
        post: Transform::identity(),
        limits: Limits::default(),
        actuated: true,
        friction: None,
    }
}

fn robot(gravity: Vector3<f64>, base: Base, links: Vec<(Joint, Inertia)>) -> Robot {
    let mut r = Robot {
        name: "feature".to_string(),
        gravity,
        base,
        bodies: vec![Body {
            name: "base".to_string(),
            inertia: Inertia::zero(),
        }],
        joints: Vec::new(),
        frames: Vec::new(),
        couplings: Vec::new(),
        loops: Vec::new(),
    };
    for (k, (mut j, inertia)) in links.into_iter().enumerate() {
        j.name = format!("j{}", k + 1);
        j.child = k + 1;
        r.joints.push(j);
        r.bodies.push(Body {
            name: format!("b{}", k + 1),
            inertia,
        });
    }
    r
}

fn inertia(mass: f64, com: Vector3<f64>, diag: [f64; 3]) -> Inertia {
    Inertia {
        mass,
        com,
        inertia_com: Matrix3::from_diagonal(&Vector3::from(diag)),
    }
}

fn check_dynamics(
    oracle: &mut Oracle,
    q: &[f64],
    qd: &[f64],
    m: &DMatrix<f64>,
    h: &DVector<f64>,
    g: &DVector<f64>,
    what: &str,
) {
    assert_close(
        &oracle.mass_matrix(q).unwrap(),
        m,
        1e-12,
        &format!("{what}: M"),
    );
    assert_close_v(
        &oracle.coriolis(q, qd).unwrap(),
        h,
        1e-12,
        &format!("{what}: h"),
    );
    assert_close_v(&oracle.gravity(q).unwrap(), g, 1e-12, &format!("{what}: g"));
}

#[test]
fn cart_pole_with_a_prismatic_joint() {
    // Cart along x (mass mc), pole about z at angle θ from x, centre of mass at distance l,
    // gravity −y: T = ½(mc+mp)ẋ² − mp l sinθ ẋθ̇ + ½(mp l² + I)θ̇², V = mp g l sinθ.
    let (mc, mp, l, i) = (1.5, 0.4, 0.6, 0.02);
    let r = robot(
        Vector3::new(0.0, -G, 0.0),
        Base::Fixed,
        vec![
            (
                joint(JointKind::Prismatic, 0, Transform::identity(), Vector3::x()),
                inertia(mc, Vector3::new(0.05, 0.0, 0.1), [0.1, 0.2, 0.15]),
            ),
            (
                joint(JointKind::Revolute, 1, Transform::identity(), Vector3::z()),
                inertia(mp, Vector3::new(l, 0.0, 0.0), [0.001, i, i]),
            ),
        ],
    );
    let mut oracle = Oracle::new(&r).unwrap();
    let mut rng = SplitMix64::new(50);
    for _ in 0..10 {
        let (q, qd, _) = state(&mut rng, 2);
        let (s, c) = q[1].sin_cos();
        let m = DMatrix::from_row_slice(2, 2, &[mc + mp, -mp * l * s, -mp * l * s, mp * l * l + i]);
        let h = DVector::from_column_slice(&[-mp * l * c * qd[1] * qd[1], 0.0]);
        let g = DVector::from_column_slice(&[0.0, mp * G * l * c]);
        check_dynamics(&mut oracle, &q, &qd, &m, &h, &g, "cart-pole");
    }
}

#[test]
fn pendulum_about_an_off_axis_axis() {
    // One revolute joint about a general unit axis a through a shifted pivot: M = aᵀ I_p a
    // (I_p the inertia about the pivot, unchanged by rotation about a), h = 0,
    // g = −m gᵀ (a × R(q) c) with c the centre of mass relative to the pivot.
    let a = Vector3::new(0.36, -0.48, 0.8);
    let origin = Transform::from_xyz_rpy([0.2, -0.1, 0.4], [0.3, -0.2, 0.5]);
    let com = Vector3::new(0.3, 0.1, -0.2);
    let body = Inertia {
        mass: 1.7,
        com,
        inertia_com: Matrix3::new(0.2, 0.01, 0.02, 0.01, 0.15, -0.01, 0.02, -0.01, 0.1),
    };
    let gravity = Vector3::new(0.0, 0.0, -G);
    let r = robot(
        gravity,
        Base::Fixed,
        vec![(joint(JointKind::Revolute, 0, origin, a), body)],
    );
    let mut oracle = Oracle::new(&r).unwrap();
    let aw = origin.rotation * a;
    let ip = body.inertia_origin();
    let m = DMatrix::from_element(1, 1, a.dot(&(ip * a)));
    for q in [-2.0, -0.4, 0.0, 0.9, 2.5] {
        let rot = Transform::rotation_about(&a, q).rotation;
        let cw = origin.rotation * rot * com;
        let g = DVector::from_element(1, -body.mass * gravity.dot(&aw.cross(&cw)));
        check_dynamics(
            &mut oracle,
            &[q],
            &[1.3],
            &m,
            &DVector::zeros(1),
            &g,
            "off-axis",
        );
    }
}

fn arm() -> PlanarTwoLink {
    PlanarTwoLink {
        l1: 0.8,
        lc1: 0.3,
        lc2: 0.25,
        m1: 1.2,
        m2: 0.9,
        i1: 0.05,
        i2: 0.03,
    }
}

fn planar(mass: f64, com: Vector3<f64>, izz: f64) -> Inertia {
    inertia(mass, com, [0.1 * izz, 0.95 * izz, izz])
}

#[test]
fn dh_style_post_transforms() {
    // Standard DH for the planar arm: each joint's post is Tx(a_i), so body frames sit at the
    // far end of each link; centres of mass at lc − a along x.
    let p = arm();
    let l2 = 0.7;
    let mut j1 = joint(JointKind::Revolute, 0, Transform::identity(), Vector3::z());
    j1.post = Transform::translation(p.l1, 0.0, 0.0);
    let mut j2 = joint(JointKind::Revolute, 1, Transform::identity(), Vector3::z());
    j2.post = Transform::translation(l2, 0.0, 0.0);
    let r = robot(
        Vector3::new(0.0, -G, 0.0),
        Base::Fixed,
        vec![
            (j1, planar(p.m1, Vector3::new(p.lc1 - p.l1, 0.0, 0.0), p.i1)),
            (j2, planar(p.m2, Vector3::new(p.lc2 - l2, 0.0, 0.0), p.i2)),
        ],
    );
    let mut oracle = Oracle::new(&r).unwrap();
    let mut rng = SplitMix64::new(51);
    for _ in 0..10 {
        let (q, qd, _) = state(&mut rng, 2);
        check_dynamics(
            &mut oracle,
            &q,
            &qd,
            &p.mass_matrix(&q),
            &p.coriolis(&q, &qd),
            &p.gravity(&q),
            "DH",
        );
        let tip = oracle.body_pose(&q, 2).unwrap();
        let x = p.l1 * q[0].cos() + l2 * (q[0] + q[1]).cos();
        assert!((tip[(0, 3)] - x).abs() < 1e-12);
    }
}

#[test]
fn branching_tree_is_two_arms_sharing_a_link() {
    // Body 1 carries two planar links (joints at x = l1 and x = lb): the dynamics are those
    // of two two-link arms sharing joint 1, the second with a massless first link.
    let a = arm();
    let b = PlanarTwoLink {
        l1: 0.5,
        lc1: 0.0,
        lc2: 0.4,
        m1: 0.0,
        m2: 0.6,
        i1: 0.0,
        i2: 0.02,
    };
    let r = robot(
        Vector3::new(0.0, -G, 0.0),
        Base::Fixed,
        vec![
            (
                joint(JointKind::Revolute, 0, Transform::identity(), Vector3::z()),
                planar(a.m1, Vector3::new(a.lc1, 0.0, 0.0), a.i1),
            ),
            (
                joint(
                    JointKind::Revolute,
                    1,
                    Transform::translation(a.l1, 0.0, 0.0),
                    Vector3::z(),
                ),
                planar(a.m2, Vector3::new(a.lc2, 0.0, 0.0), a.i2),
            ),
            (
                joint(
                    JointKind::Revolute,
                    1,
                    Transform::translation(b.l1, 0.0, 0.0),
                    Vector3::z(),
                ),
                planar(b.m2, Vector3::new(b.lc2, 0.0, 0.0), b.i2),
            ),
        ],
    );
    let mut oracle = Oracle::new(&r).unwrap();
    let mut rng = SplitMix64::new(52);
    for _ in 0..10 {
        let (q, qd, _) = state(&mut rng, 3);
        let (qa, qb) = ([q[0], q[1]], [q[0], q[2]]);
        let (va, vb) = ([qd[0], qd[1]], [qd[0], qd[2]]);
        let (ma, mb) = (a.mass_matrix(&qa), b.mass_matrix(&qb));
        let m = DMatrix::from_row_slice(
            3,
            3,
            &[
                ma[(0, 0)] + mb[(0, 0)],
                ma[(0, 1)],
                mb[(0, 1)],
                ma[(1, 0)],
                ma[(1, 1)],
                0.0,
                mb[(1, 0)],
                0.0,
                mb[(1, 1)],
            ],
        );
        let (ha, hb) = (a.coriolis(&qa, &va), b.coriolis(&qb, &vb));
        let h = DVector::from_column_slice(&[ha[0] + hb[0], ha[1], hb[1]]);
        let (ga, gb) = (a.gravity(&qa), b.gravity(&qb));
        let g = DVector::from_column_slice(&[ga[0] + gb[0], ga[1], gb[1]]);
        check_dynamics(&mut oracle, &q, &qd, &m, &h, &g, "branch");
    }
}

#[test]
fn coupled_joint_projects_onto_its_leader() {
    // Joint 2 follows joint 1: q2 = k q1 + o. The one-coordinate dynamics are the two-link
    // closed form restricted to the line: with G = (1, k)ᵀ, M = GᵀMG, h = Gᵀh(q, Gq̇), g = Gᵀg.
    let p = arm();
    let (k, o) = (-1.5, 0.4);
    let mut r = p.robot();
    r.couplings.push(Coupling {
        follower: 1,
        leader: 0,
        multiplier: k,
        offset: o,
    });
    let mut oracle = Oracle::new(&r).unwrap();
    assert_eq!(oracle.dof(), 1);
    let gm = DMatrix::from_column_slice(2, 1, &[1.0, k]);
    for (q1, v1) in [(0.3, 1.2), (-1.7, -0.4), (2.2, 2.0)] {
        let q = [q1, k * q1 + o];
        let qd = [v1, k * v1];
        let m = gm.transpose() * p.mass_matrix(&q) * &gm;
        let h = gm.transpose() * p.coriolis(&q, &qd);
        let g = gm.transpose() * p.gravity(&q);
        check_dynamics(&mut oracle, &[q1], &[v1], &m, &h, &g, "coupled");
        let tip = oracle.frame_pose(&[q1], "tip").unwrap();
        assert!((tip[(0, 0)] - (q[0] + q[1]).cos()).abs() < 1e-12);
    }
}

#[test]
fn floating_body_obeys_newton_and_euler() {
    // A free body (3 prismatic + 3 revolute joints through the root origin): the prismatic
    // forces equal m (a_c − g) and the revolute torques are the moment about the body origin,
    // n_o = I_c α + ω × I_c ω + (c − o) × F, projected on each joint's world axis. Velocities
    // and accelerations come from differentiating placements along the trajectory.
    let body = Inertia {
        mass: 2.3,
        com: Vector3::new(0.1, -0.2, 0.15),
        inertia_com: Matrix3::new(0.3, 0.02, -0.01, 0.02, 0.25, 0.03, -0.01, 0.03, 0.2),
    };
    let mut links = Vec::new();
    for k in 0..6 {
        let kind = if k < 3 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let mut axis = Vector3::zeros();
        axis[k % 3] = 1.0;
        let mass = if k == 5 { body } else { Inertia::zero() };
        links.push((joint(kind, k, Transform::identity(), axis), mass));
    }
    let gravity = Vector3::new(0.3, -0.2, -G);
    let r = robot(gravity, Base::Floating, links);
    let mut oracle = Oracle::new(&r).unwrap();
    let mut rng = SplitMix64::new(53);
    for _ in 0..5 {
        let (q, qd, qdd) = state(&mut rng, 6);
        let traj = |t: f64| -> Vec<f64> {
            (0..6)
                .map(|i| q[i] + t * qd[i] + 0.5 * t * t * qdd[i])
                .collect()
        };
        let com_at = |t: f64| {
            let x = &poses(&r, &traj(t))[6];
            x.translation + x.rotation * body.com
        };
        let omega_at = |t: f64| {
            let rdot = d5m(|s| poses(&r, &traj(t + s))[6].rotation, 1e-3);
            let rot = poses(&r, &traj(t))[6].rotation;
            DVector::from_column_slice(vee(&(rdot * rot.transpose())).as_slice())
        };
        let h = 1e-3;
        let acc = (com_at(h) - com_at(0.0) * 2.0 + com_at(-h)) / (h * h);
        let w = omega_at(0.0);
        let alpha = d5(omega_at, h);
        let (w, alpha) = (
            Vector3::new(w[0], w[1], w[2]),
            Vector3::new(alpha[0], alpha[1], alpha[2]),
        );
        let now = &poses(&r, &q);
        let rot = now[6].rotation;
        let ic = rot * body.inertia_com * rot.transpose();
        let force = (acc - gravity) * body.mass;
        let moment =
            ic * alpha + w.cross(&(ic * w)) + (com_at(0.0) - now[6].translation).cross(&force);
        let mut expected = DVector::zeros(6);
        for k in 0..3 {
            expected[k] = force[k];
            let axis = now[k + 3].rotation * r.joints[k + 3].axis;
            expected[k + 3] = axis.dot(&moment);
        }
        let tau = oracle.inverse_dynamics(&q, &qd, &qdd).unwrap();
        assert_close_v(&tau, &expected, 1e-5, "floating body");
    }
}
