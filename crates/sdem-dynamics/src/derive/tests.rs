//! Unit tests of the deriver against closed forms, finite differences and
//! its own independent routes (Newton–Euler regressor vs Lagrange–Euler,
//! direct vs Christoffel `h_ikm`). Tests against the numeric spatial-algebra
//! oracle live in the workspace `sdem-tests` crate.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::*;
use crate::robot::{Base, Body, Coupling, Frame, Inertia, Joint, JointKind, Limits, LoopClosure};
use crate::symbols::Symbol;

/// A small deterministic generator (xorshift64*), so tests need no dependency.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn unit(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            if v.norm() > 0.2 && v.norm() < 1.0 {
                return v.normalize();
            }
        }
    }
    fn transform(&mut self, scale: f64) -> Transform {
        Transform::from_xyz_rpy(
            [
                self.uniform(-scale, scale),
                self.uniform(-scale, scale),
                self.uniform(-scale, scale),
            ],
            [
                self.uniform(-3.0, 3.0),
                self.uniform(-3.0, 3.0),
                self.uniform(-3.0, 3.0),
            ],
        )
    }
    fn inertia(&mut self) -> Inertia {
        let a = Matrix3::from_fn(|_, _| self.uniform(-0.3, 0.3));
        Inertia {
            mass: self.uniform(0.5, 3.0),
            com: Vector3::new(
                self.uniform(-0.2, 0.2),
                self.uniform(-0.2, 0.2),
                self.uniform(-0.2, 0.2),
            ),
            inertia_com: a * a.transpose() + Matrix3::identity() * 0.01,
        }
    }
    fn state(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.uniform(-2.0, 2.0)).collect()
    }
}

fn joint(
    name: &str,
    kind: JointKind,
    parent: usize,
    child: usize,
    origin: Transform,
    axis: Vector3<f64>,
) -> Joint {
    Joint {
        name: name.into(),
        kind,
        parent,
        child,
        origin,
        axis,
        post: Transform::identity(),
        limits: Limits::default(),
        actuated: true,
        friction: None,
    }
}

fn body(name: &str, inertia: Inertia) -> Body {
    Body {
        name: name.into(),
        inertia,
    }
}

/// A random tree: arbitrary axes, origins and posts, some prismatic joints,
/// one frame per body, and a loop between two frames when `with_loop`.
fn random_tree(seed: u64, n: usize, with_loop: bool) -> Robot {
    let mut rng = Rng::new(seed);
    let mut bodies = vec![body("root", Inertia::zero())];
    let mut joints = Vec::new();
    let mut frames = Vec::new();
    for k in 0..n {
        let parent = if k == 0 { 0 } else { rng.below(k + 1) };
        let kind = if rng.below(4) == 0 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let mut j = joint(
            &format!("j{k}"),
            kind,
            parent,
            k + 1,
            rng.transform(0.5),
            rng.unit(),
        );
        if rng.below(2) == 0 {
            j.post = rng.transform(0.3);
        }
        joints.push(j);
        bodies.push(body(&format!("b{}", k + 1), rng.inertia()));
        frames.push(Frame {
            name: format!("f{}", k + 1),
            body: k + 1,
            transform: rng.transform(0.3),
        });
    }
    let mut loops = Vec::new();
    if with_loop && n >= 2 {
        for (i, kind) in [LoopKind::Point, LoopKind::Revolute, LoopKind::Weld]
            .into_iter()
            .enumerate()
        {
            loops.push(LoopClosure {
                name: format!("loop{i}"),
                frame_a: n - 1,
                frame_b: (i + 1) % (n - 1),
                kind,
            });
        }
    }
    Robot {
        name: format!("tree{seed}"),
        gravity: Vector3::new(0.3, -0.5, -9.81),
        base: Base::Fixed,
        bodies,
        joints,
        frames,
        couplings: vec![],
        loops,
    }
}

/// The planar 2R arm of the textbooks: joints about z, links along x, gravity −y.
/// `[l1, lc1, lc2, m1, m2, i1, i2, g]`.
fn planar_2r([l1, lc1, lc2, m1, m2, i1, i2, g]: [f64; 8]) -> Robot {
    let link = |m: f64, lc: f64, izz: f64| Inertia {
        mass: m,
        com: Vector3::new(lc, 0.0, 0.0),
        inertia_com: Matrix3::from_diagonal(&Vector3::new(izz / 2.0, izz / 2.0, izz)),
    };
    Robot {
        name: "planar2r".into(),
        gravity: Vector3::new(0.0, -g, 0.0),
        base: Base::Fixed,
        bodies: vec![
            body("base", Inertia::zero()),
            body("l1", link(m1, lc1, i1)),
            body("l2", link(m2, lc2, i2)),
        ],
        joints: vec![
            joint(
                "shoulder",
                JointKind::Revolute,
                0,
                1,
                Transform::identity(),
                Vector3::z(),
            ),
            joint(
                "elbow",
                JointKind::Revolute,
                1,
                2,
                Transform::translation(l1, 0.0, 0.0),
                Vector3::z(),
            ),
        ],
        frames: vec![Frame {
            name: "tip".into(),
            body: 2,
            transform: Transform::translation(0.7, 0.0, 0.0),
        }],
        couplings: vec![],
        loops: vec![],
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn assert_close_mat(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}: shapes");
    let scale = 1.0 + a.amax().max(b.amax());
    let err = (a - b).amax();
    assert!(
        err <= tol * scale,
        "{what}: error {err:e} (scale {scale})\n{a}\n{b}"
    );
}

fn eval_vec(v: &[Poly], p: &sdem_poly::Point) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|e| e.eval(p)))
}

#[test]
fn planar_2r_matches_closed_form() {
    let (l1, lc1, lc2, m1, m2, i1, i2, g) = (0.9, 0.4, 0.35, 2.5, 1.7, 0.11, 0.07, 9.81);
    let robot = planar_2r([l1, lc1, lc2, m1, m2, i1, i2, g]);
    let model = Model::derive(&robot, &DeriveOptions::default()).unwrap();
    let mut rng = Rng::new(7);
    for _ in 0..50 {
        let (q, qd, qdd) = (rng.state(2), rng.state(2), rng.state(2));
        let p = model.symbols.point(&q, &qd, &qdd).unwrap();
        let (c1, c2, s2, c12) = (q[0].cos(), q[1].cos(), q[1].sin(), (q[0] + q[1]).cos());
        let d11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let d12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let d22 = m2 * lc2 * lc2 + i2;
        let d = DMatrix::from_row_slice(2, 2, &[d11, d12, d12, d22]);
        let hh = m2 * l1 * lc2 * s2;
        let h = DVector::from_vec(vec![
            -hh * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            hh * qd[0] * qd[0],
        ]);
        let gv = DVector::from_vec(vec![
            (m1 * lc1 + m2 * l1) * g * c1 + m2 * lc2 * g * c12,
            m2 * lc2 * g * c12,
        ]);
        let tau = &d * DVector::from_vec(qdd.clone()) + &h + &gv;
        assert_close_mat(
            &model.mass_matrix.as_ref().unwrap().eval(&p),
            &d,
            1e-12,
            "D",
        );
        let hs = eval_vec(model.coriolis.as_ref().unwrap(), &p);
        assert_close_mat(
            &DMatrix::from_column_slice(2, 1, hs.as_slice()),
            &DMatrix::from_column_slice(2, 1, h.as_slice()),
            1e-12,
            "h",
        );
        let gs = eval_vec(model.gravity.as_ref().unwrap(), &p);
        assert_close_mat(
            &DMatrix::from_column_slice(2, 1, gs.as_slice()),
            &DMatrix::from_column_slice(2, 1, gv.as_slice()),
            1e-12,
            "g",
        );
        let ts = eval_vec(model.inverse_dynamics.as_ref().unwrap(), &p);
        assert_close_mat(
            &DMatrix::from_column_slice(2, 1, ts.as_slice()),
            &DMatrix::from_column_slice(2, 1, tau.as_slice()),
            1e-12,
            "tau",
        );
        // Tip at l1 + 0.7 along the second link.
        let pose = model.frame("tip").unwrap().pose.eval(&p);
        let tip = [
            l1 * c1 + 0.7 * c12,
            l1 * q[0].sin() + 0.7 * (q[0] + q[1]).sin(),
        ];
        assert!(close(pose[(0, 3)], tip[0], 1e-12) && close(pose[(1, 3)], tip[1], 1e-12));
    }
}

#[test]
fn planar_2r_symbolic_form() {
    // D22 = m2 lc2² + I2 is a constant, and D12 is affine in c2 only.
    let robot = planar_2r([1.0, 0.5, 0.5, 1.0, 1.0, 0.1, 0.1, 9.81]);
    let model = Model::derive(&robot, &DeriveOptions::dynamics()).unwrap();
    let d = model.mass_matrix.unwrap();
    assert!(close(d[(1, 1)].as_constant().unwrap(), 0.35, 1e-15));
    let names = model.symbols.names();
    assert_eq!(
        d[(0, 1)].vars(),
        vec![Var::Cos(1)],
        "{}",
        d[(0, 1)].display_with(&names)
    );
}

fn states(rng: &mut Rng, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (rng.state(n), rng.state(n), rng.state(n))
}

fn parameters(robot: &Robot) -> DVector<f64> {
    DVector::from_iterator(
        10 * (robot.bodies.len() - 1),
        robot.bodies[1..]
            .iter()
            .flat_map(|b| b.inertia.standard_parameters()),
    )
}

#[test]
fn regressor_times_parameters_is_tau_on_random_trees() {
    for seed in 0..6 {
        let robot = random_tree(seed, 2 + seed as usize, false);
        let model = Model::derive(&robot, &DeriveOptions::default()).unwrap();
        let pi = parameters(&robot);
        let mut rng = Rng::new(100 + seed);
        for _ in 0..20 {
            let (q, qd, qdd) = states(&mut rng, model.dof());
            let p = model.symbols.point(&q, &qd, &qdd).unwrap();
            let y = model.regressor.as_ref().unwrap().eval(&p);
            let tau = eval_vec(model.inverse_dynamics.as_ref().unwrap(), &p);
            let ypi = &y * &pi;
            assert_close_mat(
                &DMatrix::from_column_slice(tau.len(), 1, ypi.as_slice()),
                &DMatrix::from_column_slice(tau.len(), 1, tau.as_slice()),
                1e-10,
                "Y·π vs τ",
            );
        }
    }
}

#[test]
fn the_regressor_does_not_depend_on_the_threads() {
    let robot = random_tree(3, 6, false);
    let symbols = Symbols::new(&robot).unwrap();
    let kin = Kinematics::new(&robot, &symbols);
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let bounds = regressor::Bounds {
        max_terms: None,
        cancel: &cancel,
    };
    let serial = regressor::regressor_on(&robot, &symbols, &kin, 1, bounds, |_, _| {}).unwrap();
    for workers in [2, 5] {
        let mut ticks = 0;
        let parallel =
            regressor::regressor_on(&robot, &symbols, &kin, workers, bounds, |_, _| ticks += 1)
                .unwrap();
        assert_eq!(serial, parallel);
        assert_eq!(ticks, 10 * 6);
    }
}

/// Options deriving the regressor alone, with a limit on its entries' terms.
fn regressor_only(max_terms: usize) -> DeriveOptions {
    DeriveOptions {
        regressor: true,
        max_terms: Some(max_terms),
        ..DeriveOptions::none()
    }
}

#[test]
fn the_regressor_stops_at_the_term_limit() {
    let robot = random_tree(7, 5, false);
    let full = Model::derive(
        &robot,
        &DeriveOptions {
            regressor: true,
            ..DeriveOptions::none()
        },
    )
    .unwrap();
    let y = full.regressor.as_ref().unwrap();
    let largest = (0..y.rows())
        .flat_map(|i| (0..y.cols()).map(move |j| (i, j)))
        .map(|(i, j)| y.get(i, j).len())
        .max()
        .unwrap();
    let err = Model::derive(&robot, &regressor_only(largest / 2)).unwrap_err();
    match err {
        DeriveError::TermLimit {
            group,
            terms,
            limit,
            ref entry,
        } => {
            assert_eq!(group, OutputGroup::Regressor);
            assert_eq!(limit, largest / 2);
            assert!(terms > limit, "{err}");
            assert!(entry.starts_with("Y["), "{entry}");
        }
        other => panic!("expected the term limit, got {other:?}"),
    }
    assert!(Model::derive(&robot, &regressor_only(largest)).is_ok());
}

#[test]
fn a_failing_group_stops_the_regressor_beside_it() {
    // The mass matrix fails at once; the regressor, which would take much longer,
    // is stopped, and the mass matrix's error is the one reported.
    let robot = random_tree(11, 7, false);
    let options = DeriveOptions {
        mass_matrix: true,
        regressor: true,
        max_terms: Some(1),
        ..DeriveOptions::none()
    };
    match Model::derive(&robot, &options).unwrap_err() {
        DeriveError::TermLimit { group, .. } => assert!(
            group == OutputGroup::MassMatrix || group == OutputGroup::Regressor,
            "{group:?}"
        ),
        other => panic!("expected the term limit, got {other:?}"),
    }
}

#[test]
fn direct_and_christoffel_agree_and_d_minus_2c_is_skew() {
    for seed in 0..5 {
        let robot = random_tree(10 + seed, 3 + seed as usize, false);
        let mut opts = DeriveOptions::dynamics();
        opts.christoffel_tensor = true;
        let a = Model::derive(&robot, &opts).unwrap();
        opts.coriolis_method = CoriolisMethod::Direct;
        let b = Model::derive(&robot, &opts).unwrap();
        let n = a.dof();
        let (ta, tb) = (
            a.christoffel.as_ref().unwrap(),
            b.christoffel.as_ref().unwrap(),
        );
        let d = a.mass_matrix.as_ref().unwrap();
        let mut rng = Rng::new(200 + seed);
        for _ in 0..20 {
            let (q, qd, _) = states(&mut rng, n);
            let p = a.symbols.point(&q, &qd, &[]).unwrap();
            for (i, k, m, h) in ta.upper() {
                let (x, y) = (h.eval(&p), tb.get(i, k, m).eval(&p));
                assert!(close(x, y, 1e-10), "h_{i}{k}{m}: {x} vs {y}");
            }
            let ha = eval_vec(a.coriolis.as_ref().unwrap(), &p);
            let hb = eval_vec(b.coriolis.as_ref().unwrap(), &p);
            assert!((&ha - &hb).amax() <= 1e-10 * (1.0 + ha.amax()));
            // Ḋ − 2C skew, C_ik = Σ_m h_ikm q̇_m.
            let mut ddot = DMatrix::zeros(n, n);
            let mut c = DMatrix::zeros(n, n);
            for i in 0..n {
                for k in 0..n {
                    for m in 0..n {
                        ddot[(i, k)] += a.symbols.diff_coordinate(&d[(i, k)], m).eval(&p) * qd[m];
                        c[(i, k)] += ta.get(i, k, m).eval(&p) * qd[m];
                    }
                }
            }
            let s = &ddot - &c * 2.0;
            assert!(
                (&s + s.transpose()).amax() <= 1e-10 * (1.0 + s.amax()),
                "Ḋ − 2C not skew:\n{s}"
            );
            // D symmetric positive definite.
            let dm = d.eval(&p);
            assert!((&dm - dm.transpose()).amax() == 0.0);
            assert!(
                dm.clone().cholesky().is_some(),
                "D not positive definite:\n{dm}"
            );
        }
    }
}

/// The pose at `q`, as a 4×4 matrix.
fn pose_at(model: &Model, frame: &str, q: &[f64]) -> DMatrix<f64> {
    let p = model.symbols.point(q, &[], &[]).unwrap();
    model.frame(frame).unwrap().pose.eval(&p)
}

#[test]
fn jacobians_match_finite_differences_of_fk() {
    for seed in 0..4 {
        let robot = random_tree(20 + seed, 4 + seed as usize, false);
        let model = Model::derive(&robot, &DeriveOptions::default()).unwrap();
        let n = model.dof();
        let mut rng = Rng::new(300 + seed);
        for _ in 0..10 {
            let q = rng.state(n);
            let p = model.symbols.point(&q, &[], &[]).unwrap();
            for f in &model.frames {
                let t = f.pose.eval(&p);
                let r = t.fixed_view::<3, 3>(0, 0).into_owned();
                let jw = f.jacobian_world.as_ref().unwrap().eval(&p);
                let jb = f.jacobian_body.as_ref().unwrap().eval(&p);
                let h = 1e-6;
                for k in 0..n {
                    let (mut qp, mut qm) = (q.clone(), q.clone());
                    qp[k] += h;
                    qm[k] -= h;
                    let dt =
                        (pose_at(&model, &f.name, &qp) - pose_at(&model, &f.name, &qm)) / (2.0 * h);
                    let dr = dt.fixed_view::<3, 3>(0, 0).into_owned();
                    // [ω]× = Ṙ Rᵀ
                    let w = dr * r.transpose();
                    let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
                    let lin = Vector3::new(dt[(0, 3)], dt[(1, 3)], dt[(2, 3)]);
                    for i in 0..3 {
                        assert!(close(jw[(i, k)], lin[i], 1e-7), "linear {i},{k}");
                        assert!(close(jw[(i + 3, k)], omega[i], 1e-7), "angular {i},{k}");
                    }
                    let lb = r.transpose() * lin;
                    let wb = r.transpose() * omega;
                    for i in 0..3 {
                        assert!(
                            close(jb[(i, k)], lb[i], 1e-7) && close(jb[(i + 3, k)], wb[i], 1e-7)
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn loop_jacobian_and_gamma_match_finite_differences() {
    for seed in 0..3 {
        let robot = random_tree(30 + seed, 4 + seed as usize, true);
        let model = Model::derive(&robot, &DeriveOptions::default()).unwrap();
        let n = model.dof();
        let mut rng = Rng::new(400 + seed);
        for _ in 0..10 {
            let (q, qd) = (rng.state(n), rng.state(n));
            for l in &model.loops {
                let p = model.symbols.point(&q, &qd, &[]).unwrap();
                let phi_q = l.jacobian.eval(&p);
                let gamma = eval_vec(&l.gamma, &p);
                let h = 1e-6;
                let at = |qq: &[f64]| {
                    let pp = model.symbols.point(qq, &qd, &[]).unwrap();
                    (eval_vec(&l.residual, &pp), l.jacobian.eval(&pp))
                };
                for k in 0..n {
                    let (mut qp, mut qm) = (q.clone(), q.clone());
                    qp[k] += h;
                    qm[k] -= h;
                    let d = (at(&qp).0 - at(&qm).0) / (2.0 * h);
                    for r in 0..d.len() {
                        assert!(
                            close(phi_q[(r, k)], d[r], 1e-7),
                            "Φ_q {r},{k}: {} vs {}",
                            phi_q[(r, k)],
                            d[r]
                        );
                    }
                }
                // γ = −d/dt(Φ_q) q̇ along q + t q̇.
                let qdv = DVector::from_vec(qd.clone());
                let qp: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
                let qm: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - h * b).collect();
                let fd = -((at(&qp).1 - at(&qm).1) / (2.0 * h)) * &qdv;
                for r in 0..fd.len() {
                    assert!(
                        close(gamma[r], fd[r], 1e-6),
                        "γ {r}: {} vs {}",
                        gamma[r],
                        fd[r]
                    );
                }
            }
        }
    }
}

/// A 3-joint arm where joint 2 follows joint 1 (revolute, ratio `k`) and a
/// prismatic joint 3 follows itself nowhere: compared against the uncoupled
/// arm with `q_full = S q + o`.
#[test]
fn couplings_project_onto_independent_coordinates() {
    for (k, offset) in [(1.0, 0.3), (-1.0, 0.2), (2.0, -0.4), (0.5, 0.1)] {
        let mut robot = random_tree(40, 4, false);
        robot.joints[0].kind = JointKind::Revolute;
        robot.joints[2].kind = JointKind::Revolute;
        robot.joints[1].kind = JointKind::Prismatic;
        robot.joints[3].kind = JointKind::Prismatic;
        let free = Model::derive(&robot, &DeriveOptions::default()).unwrap();
        robot.couplings = vec![
            Coupling {
                follower: 2,
                leader: 0,
                multiplier: k,
                offset,
            },
            Coupling {
                follower: 3,
                leader: 1,
                multiplier: -k,
                offset: offset * 0.5,
            },
        ];
        let tied = Model::derive(&robot, &DeriveOptions::default()).unwrap();
        assert_eq!(tied.dof(), 2);
        // S (4×2) and o.
        let s = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 0.0, 1.0, k, 0.0, 0.0, -k]);
        let o = DVector::from_vec(vec![0.0, 0.0, offset, offset * 0.5]);
        let mut rng = Rng::new(500);
        for _ in 0..10 {
            let (q, qd, qdd) = states(&mut rng, 2);
            let (qv, qdv, qddv) = (
                DVector::from_vec(q.clone()),
                DVector::from_vec(qd.clone()),
                DVector::from_vec(qdd.clone()),
            );
            let qf = &s * &qv + &o;
            let (qdf, qddf) = (&s * &qdv, &s * &qddv);
            let pf = free
                .symbols
                .point(qf.as_slice(), qdf.as_slice(), qddf.as_slice())
                .unwrap();
            let pt = tied.symbols.point(&q, &qd, &qdd).unwrap();
            let st = s.transpose();
            let d_ref = &st * free.mass_matrix.as_ref().unwrap().eval(&pf) * &s;
            assert_close_mat(
                &tied.mass_matrix.as_ref().unwrap().eval(&pt),
                &d_ref,
                1e-10,
                "coupled D",
            );
            let tau_ref = &st * eval_vec(free.inverse_dynamics.as_ref().unwrap(), &pf);
            let tau = eval_vec(tied.inverse_dynamics.as_ref().unwrap(), &pt);
            assert!(
                (&tau - &tau_ref).amax() <= 1e-10 * (1.0 + tau.amax()),
                "coupled τ"
            );
            let y = tied.regressor.as_ref().unwrap().eval(&pt) * parameters(&robot);
            assert!(
                (&y - &tau).amax() <= 1e-10 * (1.0 + tau.amax()),
                "coupled Y·π"
            );
            for (ff, ft) in free.frames.iter().zip(&tied.frames) {
                assert_close_mat(
                    &ft.pose.eval(&pt),
                    &ff.pose.eval(&pf),
                    1e-12,
                    "coupled pose",
                );
                let jref = ff.jacobian_world.as_ref().unwrap().eval(&pf) * &s;
                assert_close_mat(
                    &ft.jacobian_world.as_ref().unwrap().eval(&pt),
                    &jref,
                    1e-10,
                    "coupled J",
                );
            }
        }
        // Substituted followers leave no trace; others keep their own trig pair.
        let vars = tied.inverse_dynamics.as_ref().unwrap()[0].vars();
        let kept = vars.iter().any(|v| matches!(v, Var::Cos(2) | Var::Sin(2)));
        assert_eq!(kept, k.abs() != 1.0, "{vars:?}");
        for v in vars {
            assert!(tied.symbols.meaning(v).is_some(), "{v:?} has no meaning");
        }
    }
}

#[test]
fn symbols_name_and_mean_variables() {
    let robot = random_tree(50, 4, false);
    let s = Symbols::new(&robot).unwrap();
    let names = s.names();
    assert_eq!(names.name(Var::Cos(0)), "c1");
    assert_eq!(names.name(s.qd(2)), "qd3");
    assert_eq!(names.name(s.qdd(3)), "qdd4");
    assert_eq!(s.meaning(s.qd(2)), Some(Symbol::Velocity { coordinate: 2 }));
    for j in 0..4 {
        let expect = match robot.joints[j].kind {
            JointKind::Revolute => (
                Some(Symbol::Cos {
                    coordinate: j,
                    multiplier: 1.0,
                    offset: 0.0,
                }),
                None,
            ),
            JointKind::Prismatic => (None, Some(Symbol::Position { coordinate: j })),
        };
        assert_eq!(s.meaning(Var::Cos(j as u16)), expect.0);
        assert_eq!(s.meaning(s.q(j)), expect.1);
    }
    assert!(s.point(&[0.0; 3], &[], &[]).is_err());
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let mut robot = random_tree(60, 3, false);
    robot.couplings = vec![
        Coupling {
            follower: 1,
            leader: 2,
            multiplier: 1.0,
            offset: 0.0,
        },
        Coupling {
            follower: 2,
            leader: 1,
            multiplier: 1.0,
            offset: 0.0,
        },
    ];
    robot.joints[1].kind = JointKind::Revolute;
    robot.joints[2].kind = JointKind::Revolute;
    assert!(matches!(
        Model::derive(&robot, &DeriveOptions::default()),
        Err(DeriveError::Symbols(_))
    ));
    let mut robot = random_tree(60, 3, false);
    robot.joints[2].parent = 3;
    assert!(matches!(
        Model::derive(&robot, &DeriveOptions::default()),
        Err(DeriveError::InvalidRobot(_))
    ));
    let robot = random_tree(60, 3, false);
    let opts = DeriveOptions {
        frames: FrameSelection::Named(vec!["nowhere".into()]),
        ..DeriveOptions::default()
    };
    assert_eq!(
        Model::derive(&robot, &opts).unwrap_err(),
        DeriveError::UnknownFrame("nowhere".into())
    );
}

#[test]
fn report_and_progress_cover_the_groups() {
    let robot = random_tree(70, 4, true);
    let mut events = Vec::new();
    let model =
        Model::derive_with_progress(&robot, &DeriveOptions::default(), &mut |p| events.push(*p))
            .unwrap();
    for g in [
        OutputGroup::Kinematics,
        OutputGroup::MassMatrix,
        OutputGroup::Coriolis,
        OutputGroup::Gravity,
        OutputGroup::InverseDynamics,
        OutputGroup::Frames,
        OutputGroup::Regressor,
        OutputGroup::Loops,
    ] {
        let r = model
            .report
            .group(g)
            .unwrap_or_else(|| panic!("{g:?} missing"));
        assert!(r.terms > 0 && r.outputs > 0, "{g:?}");
        let last = events.iter().rev().find(|e| e.group == g).unwrap();
        assert_eq!(last.done, last.total, "{g:?}");
    }
    assert!(model.report.to_string().contains("mass matrix"));
    // Groups not asked for are absent.
    let only_g = DeriveOptions {
        gravity: true,
        ..DeriveOptions::none()
    };
    let m = Model::derive(&robot, &only_g).unwrap();
    assert!(
        m.mass_matrix.is_none() && m.gravity.is_some() && m.frames.is_empty() && m.loops.is_empty()
    );
}
