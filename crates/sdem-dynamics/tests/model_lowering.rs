//! Lowering robot.toml descriptions to `Robot`, checked against hand-computed numbers.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix3, Matrix4, Vector3};
use sdem_dynamics::model;
use sdem_dynamics::{Base, JointKind, LoopKind, Robot, Transform};

fn load(text: &str) -> Robot {
    match model::from_toml_str("test.toml", text) {
        Ok(loaded) => loaded.robot,
        Err(d) => panic!("rejected:\n{d}"),
    }
}

/// The pose of body `b` at coordinates `q` (root frame), by chaining `Joint::transform`.
fn pose(robot: &Robot, b: usize, q: &[f64]) -> Matrix4<f64> {
    let mut t = Transform::identity();
    for j in robot.path_to(b) {
        t = t.compose(&robot.joints[j].transform(q[j]));
    }
    t.to_matrix()
}

fn frame_pose(robot: &Robot, name: &str, q: &[f64]) -> Matrix4<f64> {
    let f = &robot.frames[robot.frame(name).expect("frame")];
    pose(robot, f.body, q) * f.transform.to_matrix()
}

/// The classic standard-DH link matrix, written out element by element.
fn dh_matrix(theta: f64, d: f64, a: f64, alpha: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    Matrix4::new(
        ct,
        -st * ca,
        st * sa,
        a * ct, //
        st,
        ct * ca,
        -ct * sa,
        a * st, //
        0.0,
        sa,
        ca,
        d, //
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

/// A small deterministic generator of numbers in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

fn close(a: &Matrix4<f64>, b: &Matrix4<f64>, tol: f64) -> bool {
    (a - b).abs().max() < tol
}

#[test]
fn planar_dh_arm_matches_closed_form() {
    let robot = load(
        r#"
name = "rr"
[[link]]
name = "base"
[[link]]
name = "a"
[[link]]
name = "b"
[[joint]]
name = "j1"
type = "revolute"
parent = "base"
child = "a"
dh = { a = 0.7 }
[[joint]]
name = "j2"
type = "revolute"
parent = "a"
child = "b"
dh = { a = 0.4 }
"#,
    );
    assert_eq!(robot.joints.len(), 2);
    for (q1, q2) in [(0.0, 0.0), (0.3, -1.2), (2.5, 0.9)] {
        let (s1, c1) = f64::sin_cos(q1);
        let (s12, c12) = f64::sin_cos(q1 + q2);
        let expected = Matrix4::new(
            c12,
            -s12,
            0.0,
            0.7 * c1 + 0.4 * c12, //
            s12,
            c12,
            0.0,
            0.7 * s1 + 0.4 * s12, //
            0.0,
            0.0,
            1.0,
            0.0, //
            0.0,
            0.0,
            0.0,
            1.0,
        );
        assert!(close(&pose(&robot, 2, &[q1, q2]), &expected, 1e-12));
    }
}

#[test]
fn spatial_dh_arm_matches_the_dh_matrices() {
    let robot = load(
        r#"
name = "rpr"
[[link]]
name = "base"
[[link]]
name = "a"
[[link]]
name = "b"
[[link]]
name = "c"
[[joint]]
name = "j1"
type = "revolute"
parent = "base"
child = "a"
dh = { a = 0.1, alpha = 1.5707963267948966, d = 0.3, theta = 0.2 }
offset = 0.05
[[joint]]
name = "j2"
type = "prismatic"
parent = "a"
child = "b"
dh = { a = 0.2, alpha = -0.4, d = 0.1, theta = 0.7 }
offset = 0.02
[[joint]]
name = "j3"
type = "revolute"
parent = "b"
child = "c"
dh = { a = 0.25, alpha = 0.3, d = -0.05 }
"#,
    );
    let mut rng = Rng(7);
    for _ in 0..20 {
        let q = [rng.next() * 3.0, rng.next() * 0.5, rng.next() * 3.0];
        let expected = dh_matrix(q[0] + 0.2 + 0.05, 0.3, 0.1, FRAC_PI_2)
            * dh_matrix(0.7, q[1] + 0.1 + 0.02, 0.2, -0.4)
            * dh_matrix(q[2], -0.05, 0.25, 0.3);
        assert!(close(&pose(&robot, 3, &q), &expected, 1e-12));
    }
    assert_eq!(robot.joints[1].kind, JointKind::Prismatic);
}

#[test]
fn modified_and_standard_dh_give_the_same_end_effector() {
    // Standard DH rows (a, alpha, d, theta) of a 3-joint arm (R, P, R) ...
    let rows = [
        (0.1, 1.1, 0.3, 0.2),
        (0.2, -0.4, 0.1, 0.7),
        (0.25, 0.3, -0.05, -0.3),
    ];
    let kinds = ["revolute", "prismatic", "revolute"];
    let mut standard = String::from("name = \"s\"\n[[link]]\nname = \"l0\"\n");
    let mut modified = standard.clone();
    for (i, ((a, alpha, d, theta), kind)) in rows.iter().zip(kinds).enumerate() {
        let link = format!("[[link]]\nname = \"l{}\"\n", i + 1);
        standard.push_str(&link);
        modified.push_str(&link);
        let head = format!(
            "[[joint]]\nname = \"j{i}\"\ntype = \"{kind}\"\nparent = \"l{i}\"\nchild = \"l{}\"\n",
            i + 1
        );
        standard.push_str(&format!(
            "{head}dh = {{ a = {a}, alpha = {alpha}, d = {d}, theta = {theta} }}\n"
        ));
        // ... and the same arm in modified DH: joint i takes a and alpha of row i - 1.
        let (pa, palpha) = if i == 0 {
            (0.0, 0.0)
        } else {
            (rows[i - 1].0, rows[i - 1].1)
        };
        modified.push_str(&format!(
            "{head}mdh = {{ a = {pa}, alpha = {palpha}, d = {d}, theta = {theta} }}\n"
        ));
    }
    let (a3, alpha3) = (rows[2].0, rows[2].1);
    modified.push_str(&format!(
        "[[frame]]\nname = \"ee\"\nlink = \"l3\"\nxyz = [{a3}, 0, 0]\nrpy = [{alpha3}, 0, 0]\n"
    ));
    standard.push_str("[[frame]]\nname = \"ee\"\nlink = \"l3\"\n");
    let (s, m) = (load(&standard), load(&modified));
    let mut rng = Rng(99);
    for _ in 0..50 {
        let q = [rng.next() * 3.1, rng.next(), rng.next() * 3.1];
        let (ps, pm) = (frame_pose(&s, "ee", &q), frame_pose(&m, "ee", &q));
        assert!(close(&ps, &pm, 1e-12), "{ps} vs {pm}");
    }
}

#[test]
fn fixed_child_merges_by_the_parallel_axis_theorem() {
    let robot = load(
        r#"
name = "merge"
[[link]]
name = "base"
[[link]]
name = "arm"
mass = 2.0
inertia = { ixx = 0.1, iyy = 0.2, izz = 0.3 }
[[link]]
name = "tool"
mass = 1.0
com = [0.5, 0.0, 0.0]
inertia = { ixx = 0.01, iyy = 0.02, izz = 0.03 }
[[link]]
name = "finger"
[[joint]]
name = "j"
type = "revolute"
parent = "base"
child = "arm"
[[joint]]
name = "weld"
type = "fixed"
parent = "arm"
child = "tool"
xyz = [1.0, 0.0, 0.0]
rpy = [0.0, 0.0, 1.5707963267948966]
[[joint]]
name = "slide"
type = "prismatic"
parent = "tool"
child = "finger"
xyz = [0.0, 0.1, 0.0]
axis = [1, 0, 0]
"#,
    );
    assert_eq!(robot.bodies.len(), 3);
    let arm = &robot.bodies[1];
    assert_eq!(arm.name, "arm");
    // Tool COM in the arm frame: (1, 0, 0) + Rz(90°)(0.5, 0, 0) = (1, 0.5, 0);
    // combined COM (2·0 + 1·(1, 0.5, 0)) / 3.
    let i = arm.inertia;
    assert!((i.mass - 3.0).abs() < 1e-15);
    assert!((i.com - Vector3::new(1.0 / 3.0, 1.0 / 6.0, 0.0)).norm() < 1e-15);
    // Rotated tool inertia diag(0.02, 0.01, 0.03); offsets d_arm = (-1/3, -1/6, 0),
    // d_tool = (2/3, 1/3, 0); m(|d|²·1 − d dᵀ) added for each.
    let expected = Matrix3::new(
        0.1 + 0.02 + 2.0 / 36.0 + 1.0 / 9.0,
        -(2.0 / 18.0) - 2.0 / 9.0,
        0.0,
        -(2.0 / 18.0) - 2.0 / 9.0,
        0.2 + 0.01 + 2.0 / 9.0 + 4.0 / 9.0,
        0.0,
        0.0,
        0.0,
        0.3 + 0.03 + 10.0 / 36.0 + 5.0 / 9.0,
    );
    assert!(
        (i.inertia_com - expected).abs().max() < 1e-14,
        "{}",
        i.inertia_com
    );
    // The merged link is a frame; the joint on it is re-mounted on the arm.
    let tool = &robot.frames[robot.frame("tool").expect("tool frame")];
    assert_eq!(tool.body, 1);
    assert!((tool.transform.translation - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
    let slide = &robot.joints[1];
    assert_eq!((slide.parent, slide.child), (1, 2));
    // Joint frame: (1, 0, 0) + Rz(90°)(0, 0.1, 0) = (0.9, 0, 0); its x axis is the arm's y.
    let t = slide.transform(0.25);
    assert!((t.translation - Vector3::new(0.9, 0.25, 0.0)).norm() < 1e-14);
}

#[test]
fn composite_joints_decompose_into_chains() {
    let robot = load(
        r#"
name = "composite"
[[link]]
name = "base"
[[link]]
name = "ball"
mass = 1.0
[[link]]
name = "cross"
[[link]]
name = "sleeve"
[[link]]
name = "puck"
[[joint]]
name = "s"
type = "spherical"
parent = "base"
child = "ball"
xyz = [0.1, 0.2, 0.3]
rpy = [0.3, 0.2, 0.1]
[[joint]]
name = "u"
type = "universal"
parent = "ball"
child = "cross"
[[joint]]
name = "c"
type = "cylindrical"
parent = "base"
child = "sleeve"
axis = [0, 1, 0]
[[joint]]
name = "p"
type = "planar"
parent = "base"
child = "puck"
"#,
    );
    let names: Vec<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        ["s_x", "s_y", "s_z", "u_1", "u_2", "c_p", "c_r", "p_x", "p_y", "p_r"]
    );
    let kinds: Vec<JointKind> = robot.joints.iter().map(|j| j.kind).collect();
    use JointKind::{Prismatic as P, Revolute as R};
    assert_eq!(kinds, [R, R, R, R, R, P, R, P, P, R]);
    let axes: Vec<[f64; 3]> = robot.joints.iter().map(|j| j.axis.into()).collect();
    let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    assert_eq!(axes, [x, y, z, x, y, y, y, x, y, z]);
    // Intermediate bodies are massless and named after their joints.
    assert_eq!(robot.bodies[1].name, "s_x");
    assert_eq!(robot.bodies[1].inertia.mass, 0.0);
    assert_eq!(robot.bodies[3].name, "ball");
    assert_eq!(robot.bodies[3].inertia.mass, 1.0);
    // Spherical: T(xyz)·R(rpy)·Rx(a)·Ry(b)·Rz(c).
    let (a, b, c) = (0.4, -0.7, 1.1);
    let rot = |axis: Vector3<f64>, q: f64| Transform::rotation_about(&axis, q);
    let expected = Transform::from_xyz_rpy([0.1, 0.2, 0.3], [0.3, 0.2, 0.1])
        .compose(&rot(Vector3::x(), a))
        .compose(&rot(Vector3::y(), b))
        .compose(&rot(Vector3::z(), c));
    let q = [a, b, c, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    assert!(close(&pose(&robot, 3, &q), &expected.to_matrix(), 1e-14));
    // Planar: translation (x, y) in the joint frame, then rotation about z.
    let mut q = [0.0; 10];
    q[7] = 0.3;
    q[8] = -0.2;
    q[9] = 0.5;
    let puck = robot
        .bodies
        .iter()
        .position(|b| b.name == "puck")
        .expect("puck");
    let m = pose(&robot, puck, &q);
    let (s, co) = 0.5f64.sin_cos();
    let expected = Matrix4::new(
        co, -s, 0.0, 0.3, s, co, 0.0, -0.2, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    );
    assert!(close(&m, &expected, 1e-14));
    for j in &robot.joints {
        assert!(!j.actuated, "composite joints are unactuated by default");
    }
}

#[test]
fn free_joint_and_floating_base() {
    let robot = load(
        r#"
name = "float"
base = "floating"
[[link]]
name = "body"
mass = 3.0
[[link]]
name = "leg"
[[joint]]
name = "hip"
type = "revolute"
parent = "body"
child = "leg"
axis = [0, 1, 0]
"#,
    );
    assert_eq!(robot.base, Base::Floating);
    assert_eq!(robot.bodies[0].name, "world");
    let names: Vec<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        ["body_px", "body_py", "body_pz", "body_rx", "body_ry", "body_rz", "hip"]
    );
    assert_eq!(robot.bodies[6].name, "body");
    assert_eq!(robot.bodies[6].inertia.mass, 3.0);
    assert_eq!(robot.joints[6].parent, 6);
    let q = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.0];
    let rot = |axis: Vector3<f64>, a: f64| Transform::rotation_about(&axis, a);
    let expected = Transform::translation(0.1, 0.2, 0.3)
        .compose(&rot(Vector3::x(), 0.4))
        .compose(&rot(Vector3::y(), 0.5))
        .compose(&rot(Vector3::z(), 0.6));
    assert!(close(&pose(&robot, 6, &q), &expected.to_matrix(), 1e-14));
    assert_eq!(robot.dof(), 7);
}

#[test]
fn offsets_fold_into_the_origin() {
    let text = |offset: f64| {
        format!(
            "name = \"o\"\n[[link]]\nname = \"a\"\n[[link]]\nname = \"b\"\n[[joint]]\nname = \"j\"\ntype = \"revolute\"\nparent = \"a\"\nchild = \"b\"\nxyz = [0.1, 0, 0]\naxis = [0, 1, 0]\noffset = {offset}\n"
        )
    };
    let (with, without) = (load(&text(0.3)), load(&text(0.0)));
    for q in [-1.0, 0.0, 0.7] {
        let a = with.joints[0].transform(q).to_matrix();
        let b = without.joints[0].transform(q + 0.3).to_matrix();
        assert!(close(&a, &b, 1e-14));
    }
}

#[test]
fn declaration_order_is_kept_when_topological_and_repaired_otherwise() {
    let robot = load(
        r#"
name = "order"
[[link]]
name = "root"
[[link]]
name = "a"
[[link]]
name = "b"
[[link]]
name = "c"
[[joint]]
name = "jb"
type = "revolute"
parent = "a"
child = "b"
[[joint]]
name = "jc"
type = "revolute"
parent = "root"
child = "c"
[[joint]]
name = "ja"
type = "revolute"
parent = "root"
child = "a"
"#,
    );
    let names: Vec<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["jc", "ja", "jb"]);
    for (k, j) in robot.joints.iter().enumerate() {
        assert_eq!(j.child, k + 1);
        assert!(j.parent < j.child);
    }
}

#[test]
fn pseudo_inertia_input_round_trips() {
    let robot = load(
        r#"
name = "pseudo"
[[link]]
name = "a"
mass = 2.0
com = [0.1, -0.2, 0.3]
inertia = { ixx = 0.3, iyy = 0.2, izz = 0.25, ixy = 0.01, iyz = 0.02 }
"#,
    );
    let j = robot.bodies[0].inertia.pseudo_inertia();
    let rows: Vec<String> = (0..4)
        .map(|r| {
            format!(
                "[{}]",
                (0..4)
                    .map(|c| format!("{:e}", j[(r, c)]))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    let again = load(&format!(
        "name = \"p\"\n[[link]]\nname = \"a\"\npseudo_inertia = [{}]\n",
        rows.join(", ")
    ));
    let (x, y) = (robot.bodies[0].inertia, again.bodies[0].inertia);
    assert!((x.mass - y.mass).abs() < 1e-12);
    assert!((x.com - y.com).norm() < 1e-12);
    assert!((x.inertia_com - y.inertia_com).abs().max() < 1e-12);
}

#[test]
fn couplings_loops_and_normalised_axes() {
    let loaded = model::from_toml_str(
        "c.toml",
        r#"
name = "c"
[[link]]
name = "base"
[[link]]
name = "a"
mass = 1.0
[[link]]
name = "b"
mass = 1.0
[[joint]]
name = "ja"
type = "revolute"
parent = "base"
child = "a"
axis = [0, 0, 2]
[[joint]]
name = "jb"
type = "revolute"
parent = "base"
child = "b"
xyz = [1, 0, 0]
[[frame]]
name = "fa"
link = "a"
xyz = [0.5, 0, 0]
[[frame]]
name = "fb"
link = "b"
xyz = [-0.5, 0, 0]
[[coupling]]
follower = "jb"
leader = "ja"
multiplier = 2.0
offset = 0.1
[[loop]]
name = "l"
frame_a = "fa"
frame_b = "fb"
kind = "point"
"#,
    )
    .expect("valid");
    let robot = loaded.robot;
    assert_eq!(
        loaded.warnings.items.len(),
        1,
        "the [0, 0, 2] axis is normalised with a warning"
    );
    assert_eq!(robot.joints[0].axis, Vector3::z());
    assert_eq!(robot.couplings.len(), 1);
    let c = robot.couplings[0];
    assert_eq!(
        (c.follower, c.leader, c.multiplier, c.offset),
        (1, 0, 2.0, 0.1)
    );
    assert_eq!(robot.dof(), 1);
    let l = &robot.loops[0];
    assert_eq!(l.kind, LoopKind::Point);
    assert_eq!(
        (
            robot.frames[l.frame_a].name.as_str(),
            robot.frames[l.frame_b].name.as_str()
        ),
        ("fa", "fb")
    );
}

#[test]
fn chains_of_fixed_joints_merge_all_the_way_down() {
    let robot = load(
        r#"
name = "chain"
[[link]]
name = "base"
[[link]]
name = "a"
[[link]]
name = "b"
mass = 1.0
[[link]]
name = "c"
mass = 3.0
com = [0.0, 0.0, 0.1]
[[joint]]
name = "j"
type = "revolute"
parent = "base"
child = "a"
[[joint]]
name = "f1"
type = "fixed"
parent = "a"
child = "b"
dh = { a = 0.5, alpha = 1.5707963267948966, d = 0.2, theta = 0.3 }
[[joint]]
name = "f2"
type = "fixed"
parent = "b"
child = "c"
xyz = [0.0, 0.0, 0.4]
"#,
    );
    assert_eq!(robot.bodies.len(), 2);
    let a = robot.bodies[1].inertia;
    assert!((a.mass - 4.0).abs() < 1e-15);
    // b sits at Rz(0.3)·Tz(0.2)·Tx(0.5)·Rx(90°): origin (0.5 cos 0.3, 0.5 sin 0.3, 0.2),
    // its z axis is the a frame's (sin 0.3, −cos 0.3, 0). c is 0.4 along it, c's COM 0.5.
    let (s, c) = 0.3f64.sin_cos();
    let b_origin = Vector3::new(0.5 * c, 0.5 * s, 0.2);
    let b_z = Vector3::new(s, -c, 0.0);
    let frame = |name: &str| {
        robot.frames[robot.frame(name).expect("frame")]
            .transform
            .translation
    };
    assert!((frame("b") - b_origin).norm() < 1e-14);
    assert!((frame("c") - (b_origin + b_z * 0.4)).norm() < 1e-14);
    let expected_com = (b_origin + (b_origin + b_z * 0.5) * 3.0) / 4.0;
    assert!((a.com - expected_com).norm() < 1e-14);
}

const FRICTION_ARM: &str = r#"
name = "arm"
[[link]]
name = "base"
[[link]]
name = "upper"
mass = 1.0
[[link]]
name = "fore"
mass = 1.0
[[joint]]
name = "shoulder"
type = "revolute"
parent = "base"
child = "upper"
friction = { viscous = 0.5, coulomb = 1.2 }
[[joint]]
name = "elbow"
type = "revolute"
parent = "upper"
child = "fore"
xyz = [1, 0, 0]
"#;

#[test]
fn friction_reaches_the_joints() {
    let robot = load(FRICTION_ARM);
    let f = robot.joints[0].friction.expect("shoulder friction");
    assert_eq!((f.viscous, f.coulomb), (0.5, 1.2));
    assert_eq!(robot.joints[1].friction, None);
    assert_eq!(robot.friction_joints(), vec![0]);
    assert_eq!(f.torque(2.0), 0.5 * 2.0 + 1.2);
    assert_eq!(f.torque(-2.0), -0.5 * 2.0 - 1.2);
    assert_eq!(f.torque(0.0), 0.0);
}

#[test]
fn friction_survives_the_toml_writer() {
    let decoded = model::toml_format::decode(FRICTION_ARM);
    let text = model::toml_writer::write(&decoded.description.expect("description"), None);
    assert!(
        text.contains("friction = { viscous = 0.5, coulomb = 1.2 }"),
        "{text}"
    );
    assert_eq!(load(&text), load(FRICTION_ARM));
}

#[test]
fn urdf_dynamics_is_friction() {
    let text = r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper">
    <inertial><mass value="1.0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <link name="tool"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
    <dynamics damping="0.7" friction="0.25"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="upper"/><child link="tool"/>
    <dynamics damping="0" friction="0"/>
  </joint>
</robot>"#;
    let robot = match model::urdf::from_str("arm.urdf", text) {
        Ok(loaded) => loaded.robot,
        Err(d) => panic!("rejected:\n{d}"),
    };
    let f = robot.joints[0].friction.expect("friction from <dynamics>");
    assert_eq!((f.viscous, f.coulomb), (0.7, 0.25));
}
