//! Golden outputs of a small robot: a planar two-link arm written down by hand
//! (textbook closed form). Its IR (after -O2), its C and its WGSL are compared
//! with the files in `tests/out/ir/`, `tests/out/c/` and `tests/out/wgsl/` at the
//! workspace root; run with `SDEM_BLESS=1` to rewrite them. The C is also compiled and checked against
//! the closed-form formulas evaluated directly.

mod common;

use std::path::PathBuf;

use common::cc::{build, compilers, run, scratch};
use common::Rng;
use sdem_codegen::backend::c::{self, Options};
use sdem_codegen::backend::{JointKind, UnitJoint};
use sdem_codegen::function::{Source, VarMap};
use sdem_codegen::ir::text;
use sdem_codegen::passes::Pipeline;
use sdem_codegen::robot::{FrameOutputs, RobotOutputs};
use sdem_poly::{Poly, Var};

const M1: f64 = 1.2;
const M2: f64 = 0.8;
const L1: f64 = 0.5;
const L2: f64 = 0.4;
const LC1: f64 = 0.25;
const LC2: f64 = 0.2;
const I1: f64 = 0.03;
const I2: f64 = 0.02;
const G: f64 = 9.81;

/// The planar 2R arm (gravity along −y) in the ring: c_i, s_i trig pairs,
/// Plain(2 + i) = qd_i, Plain(4 + i) = qdd_i.
fn planar2() -> RobotOutputs {
    let mut vars = VarMap::new();
    for i in 0..2u16 {
        vars.insert(Var::Cos(i), Source::cos("q", i as usize));
        vars.insert(Var::Sin(i), Source::sin("q", i as usize));
        vars.insert(Var::Plain(2 + i), Source::value("qd", i as usize));
        vars.insert(Var::Plain(4 + i), Source::value("qdd", i as usize));
    }
    let (c1, s1, c2, s2) = (Poly::cos(0), Poly::sin(0), Poly::cos(1), Poly::sin(1));
    let (qd1, qd2) = (Poly::plain(2), Poly::plain(3));
    let c12 = &c1 * &c2 - &s1 * &s2;
    let s12 = &s1 * &c2 + &c1 * &s2;
    let k = M2 * L1 * LC2;
    let m11 =
        Poly::constant(M1 * LC1 * LC1 + I1 + M2 * (L1 * L1 + LC2 * LC2) + I2) + &c2 * (2.0 * k);
    let m12 = Poly::constant(M2 * LC2 * LC2 + I2) + &c2 * k;
    let m22 = Poly::constant(M2 * LC2 * LC2 + I2);
    let h1 = &s2 * (-k) * (&qd1 * &qd2 * 2.0 + &qd2 * &qd2);
    let h2 = &s2 * k * &qd1 * &qd1;
    let g1 = &c1 * ((M1 * LC1 + M2 * L1) * G) + &c12 * (M2 * LC2 * G);
    let g2 = &c12 * (M2 * LC2 * G);
    let zero = Poly::zero;
    let one = Poly::one;
    let transform = vec![
        c12.clone(),
        -&s12,
        zero(),
        &c1 * L1 + &c12 * L2,
        s12.clone(),
        c12.clone(),
        zero(),
        &s1 * L1 + &s12 * L2,
        zero(),
        zero(),
        one(),
        zero(),
        zero(),
        zero(),
        zero(),
        one(),
    ];
    let jacobian = vec![
        -(&s1 * L1 + &s12 * L2),
        -(&s12 * L2),
        &c1 * L1 + &c12 * L2,
        &c12 * L2,
        zero(),
        zero(),
        zero(),
        zero(),
        zero(),
        zero(),
        one(),
        one(),
    ];
    RobotOutputs {
        name: "planar2".into(),
        joints: ["shoulder", "elbow"]
            .iter()
            .map(|n| UnitJoint {
                name: (*n).into(),
                kind: JointKind::Revolute,
            })
            .collect(),
        vars,
        mass_matrix: vec![m11, m12.clone(), m12, m22],
        coriolis: vec![h1, h2],
        gravity: vec![g1, g2],
        frames: vec![FrameOutputs {
            name: "tip".into(),
            transform,
            jacobian: Some(jacobian),
        }],
        regressor: None,
        potential_energy: None,
        loops: None,
        tree: None,
        method: Default::default(),
        max_terms: None,
        runtime_parameters: None,
        friction: Default::default(),
        friction_in_dynamics: false,
        base: None,
        runtime_base: false,
    }
}

/// The closed form, evaluated directly: (tau, M, c, g, qdd, T, J).
fn closed_form(q: &[f64], qd: &[f64], qdd: &[f64], tau_in: &[f64]) -> Vec<Vec<f64>> {
    let (c1, s1, c2, s2) = (q[0].cos(), q[0].sin(), q[1].cos(), q[1].sin());
    let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
    let k = M2 * L1 * LC2;
    let m11 = M1 * LC1 * LC1 + I1 + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * c2) + I2;
    let m12 = M2 * (LC2 * LC2 + L1 * LC2 * c2) + I2;
    let m22 = M2 * LC2 * LC2 + I2;
    let h = [
        -k * s2 * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
        k * s2 * qd[0] * qd[0],
    ];
    let g = [
        (M1 * LC1 + M2 * L1) * G * c1 + M2 * LC2 * G * c12,
        M2 * LC2 * G * c12,
    ];
    let tau = [
        m11 * qdd[0] + m12 * qdd[1] + h[0] + g[0],
        m12 * qdd[0] + m22 * qdd[1] + h[1] + g[1],
    ];
    let b = [tau_in[0] - h[0] - g[0], tau_in[1] - h[1] - g[1]];
    let det = m11 * m22 - m12 * m12;
    let acc = [
        (m22 * b[0] - m12 * b[1]) / det,
        (m11 * b[1] - m12 * b[0]) / det,
    ];
    let (x, y) = (L1 * c1 + L2 * c12, L1 * s1 + L2 * s12);
    vec![
        tau.to_vec(),
        vec![m11, m12, m12, m22],
        h.to_vec(),
        g.to_vec(),
        acc.to_vec(),
        vec![
            c12, -s12, 0.0, x, s12, c12, 0.0, y, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ],
        vec![
            -y,
            -L2 * s12,
            x,
            L2 * c12,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            1.0,
        ],
    ]
}

fn out_dir(target: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/out")
        .join(target)
}

fn check_golden(path: PathBuf, content: &str) {
    if std::env::var_os("SDEM_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, content).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path).unwrap_or_else(|_| {
        panic!(
            "missing golden file {} (run with SDEM_BLESS=1)",
            path.display()
        )
    });
    assert!(
        want == content,
        "{} differs from the generated output (run with SDEM_BLESS=1 to accept)",
        path.display()
    );
}

#[test]
fn planar2_golden_ir_and_c() {
    let robot = planar2();
    let (unit, _) = robot.compile(&robot.kinds(), &Pipeline::default()).unwrap();
    for f in &unit.functions {
        let ir = text::print(&f.program);
        assert_eq!(text::print(&text::parse(&ir).unwrap()), ir);
        check_golden(
            out_dir("ir").join(format!("planar2.{}.ir", f.program.name)),
            &ir,
        );
    }
    let files = c::write(&unit, &Options::default()).unwrap();
    for f in &files {
        check_golden(out_dir("c").join(&f.name), &f.content);
    }
}

#[test]
fn planar2_golden_wgsl() {
    use sdem_codegen::backend::wgsl;
    use sdem_codegen::passes::sum_order::{self, Ranges};
    let robot = planar2();
    let pipeline = Pipeline::default();
    let (mut unit, mut reports) = robot.compile(&robot.kinds(), &pipeline).unwrap();
    // What `sdem build --target wgsl` writes: the unit finished for f32.
    let ranges = Ranges::new(&unit.joints, &[]);
    sum_order::apply(&mut unit, &mut reports, &ranges, &pipeline);
    let files = wgsl::write(&unit, &wgsl::Options::default()).unwrap();
    assert_eq!(files.len(), 1);
    assert_eq!(files[0].name, "planar2.wgsl");
    let source = &files[0].content;
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
    check_golden(out_dir("wgsl").join(&files[0].name), source);
}

#[test]
fn planar2_c_matches_the_closed_form() {
    let robot = planar2();
    let (unit, reports) = robot.compile(&robot.kinds(), &Pipeline::default()).unwrap();
    let names: Vec<&str> = unit
        .functions
        .iter()
        .map(|f| f.program.name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "inverse_dynamics",
            "mass_matrix",
            "coriolis",
            "gravity",
            "forward_dynamics",
            "fk_tip",
            "jacobian_tip"
        ]
    );
    // The angle sum q1 + q2 is formed once: no sin/cos beyond the two joints'.
    for f in &unit.functions {
        assert!(f.program.op_counts().trig <= 4, "{}", f.program.name);
    }
    assert!(reports.iter().all(|r| r.result.ops.cost() > 0));
    let mut rng = Rng(2);
    let mut calls = Vec::new();
    let mut wants = Vec::new();
    for _ in 0..40 {
        let v = |rng: &mut Rng, k: f64| vec![rng.unit() * k, rng.unit() * k];
        let (q, qd, qdd, tau) = (
            v(&mut rng, 3.0),
            v(&mut rng, 2.0),
            v(&mut rng, 4.0),
            v(&mut rng, 5.0),
        );
        let want = closed_form(&q, &qd, &qdd, &tau);
        let inputs = [
            vec![q.clone(), qd.clone(), qdd.clone()],
            vec![q.clone()],
            vec![q.clone(), qd.clone()],
            vec![q.clone()],
            vec![q.clone(), qd.clone(), tau.clone()],
            vec![q.clone()],
            vec![q.clone()],
        ];
        for (k, input) in inputs.into_iter().enumerate() {
            calls.push((k, input));
            wants.push(want[k].clone());
        }
    }
    for compiler in compilers() {
        let dir = scratch(&format!("planar2-{compiler}"));
        let exe = build(&dir, &unit, &Options::default(), compiler);
        let got = run(&exe, &calls);
        for (k, (g, w)) in got.iter().zip(&wants).enumerate() {
            for (a, b) in g.iter().zip(w) {
                assert!(
                    (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                    "call {k}: {a} vs {b}"
                );
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// The planar arm as a `Robot`: the Newton–Euler lowering of τ must give the
/// closed form too.
fn planar2_robot() -> sdem_dynamics::Robot {
    use nalgebra::{Matrix3, Vector3};
    use sdem_dynamics::{Base, Body, Inertia, Joint, Limits, Robot, Transform};
    let body = |name: &str, m: f64, lc: f64, i: f64| Body {
        name: name.into(),
        inertia: Inertia {
            mass: m,
            com: Vector3::new(lc, 0.0, 0.0),
            inertia_com: Matrix3::from_diagonal(&Vector3::new(0.5 * i, 0.5 * i, i)),
        },
    };
    let joint = |name: &str, parent: usize, x: f64| Joint {
        name: name.into(),
        kind: sdem_dynamics::JointKind::Revolute,
        parent,
        child: parent + 1,
        origin: Transform::translation(x, 0.0, 0.0),
        axis: Vector3::z(),
        post: Transform::identity(),
        limits: Limits::default(),
        actuated: true,
        friction: None,
    };
    Robot {
        name: "planar2".into(),
        gravity: Vector3::new(0.0, -G, 0.0),
        base: Base::Fixed,
        bodies: vec![
            Body {
                name: "base".into(),
                inertia: Inertia::zero(),
            },
            body("upper", M1, LC1, I1),
            body("fore", M2, LC2, I2),
        ],
        joints: vec![joint("shoulder", 0, 0.0), joint("elbow", 1, L1)],
        frames: vec![],
        couplings: vec![],
        loops: vec![],
    }
}

#[test]
fn recursive_inverse_dynamics_matches_the_closed_form() {
    use sdem_codegen::ir::eval::Evaluator;
    let p = sdem_codegen::rnea::inverse_dynamics(&planar2_robot()).unwrap();
    let (p, _) = Pipeline::default().run_program(p).unwrap();
    let mut ev = Evaluator::new(&p).unwrap();
    let mut rng = Rng(9);
    for _ in 0..50 {
        let v = |rng: &mut Rng, k: f64| vec![rng.unit() * k, rng.unit() * k];
        let (q, qd, qdd) = (v(&mut rng, 3.0), v(&mut rng, 2.0), v(&mut rng, 4.0));
        let got = ev.eval_to_vecs(&[&q, &qd, &qdd]).unwrap();
        let want = &closed_form(&q, &qd, &qdd, &[0.0, 0.0])[0];
        for (a, b) in got[0].iter().zip(want) {
            assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }
    // A robot with couplings has other coordinates: no recursive form.
    let mut coupled = planar2_robot();
    coupled.couplings.push(sdem_dynamics::Coupling {
        follower: 1,
        leader: 0,
        multiplier: 1.0,
        offset: 0.0,
    });
    assert!(sdem_codegen::rnea::inverse_dynamics(&coupled).is_none());
}
