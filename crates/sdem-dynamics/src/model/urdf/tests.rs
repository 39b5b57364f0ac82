//! Unit tests of the URDF front end. Expected numbers are worked out by hand
//! (or by a direct formula in the test), never by the code under test.

use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2};

use nalgebra::{Matrix3, Vector3};

use super::{from_str, from_str_with, rpy_of};
use crate::model::LoadOptions;
use crate::robot::{Base, JointKind, Robot, Transform};

fn robot(body: &str) -> Robot {
    let text = format!("<robot name=\"test\">\n{body}\n</robot>\n");
    match from_str("test.urdf", &text) {
        Ok(loaded) => loaded.robot,
        Err(e) => panic!("{e}"),
    }
}

/// The first error's message and the line its label is on.
fn error_line(body: &str) -> (String, usize) {
    let text = format!("<robot name=\"test\">\n{body}\n</robot>\n");
    let e = from_str("test.urdf", &text).expect_err("should be rejected");
    let first = e.items.iter().find(|d| d.is_error()).expect("an error");
    let line = first
        .primary
        .as_ref()
        .map_or(0, |l| text[..l.span.start].matches('\n').count() + 1);
    (first.message.clone(), line)
}

/// The world pose of body `b` at coordinates `q`.
fn pose(r: &Robot, b: usize, q: &[f64]) -> Transform {
    r.path_to(b)
        .into_iter()
        .fold(Transform::identity(), |t, j| {
            t.compose(&r.joints[j].transform(q[j]))
        })
}

fn link(name: &str, mass: f64, xyz: &str, rpy: &str, diag: [f64; 3]) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>
<inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial></link>"#,
        diag[0], diag[1], diag[2]
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>"#
    )
}

fn close(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
    (a - b).norm() < 1e-12
}

fn close_v(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (a - b).norm() < 1e-12
}

#[test]
fn inertial_rpy_rotates_the_tensor_and_xyz_is_the_com() {
    // Rotation about z by θ of diag(a, b, c): Ixx = a c² + b s², Iyy = a s² + b c²,
    // Ixy = (a − b) s c, Izz = c.
    let th: f64 = 0.3;
    let (s, c) = th.sin_cos();
    let (a, b, cz) = (1.0, 2.0, 3.0);
    let r = robot(&format!(
        "<link name=\"base\"/>{}{}",
        link("l", 4.0, "0.1 0.2 0.3", &format!("0 0 {th}"), [a, b, cz]),
        joint("j", "continuous", "base", "l", "")
    ));
    let inertia = r.bodies[1].inertia;
    let expected = Matrix3::new(
        a * c * c + b * s * s,
        (a - b) * s * c,
        0.0,
        (a - b) * s * c,
        a * s * s + b * c * c,
        0.0,
        0.0,
        0.0,
        cz,
    );
    assert!(
        close(&inertia.inertia_com, &expected),
        "{}",
        inertia.inertia_com
    );
    assert!(close_v(&inertia.com, &Vector3::new(0.1, 0.2, 0.3)));
    assert_eq!(inertia.mass, 4.0);

    // Roll by 90°: the body y axis becomes z, so Iyy and Izz swap.
    let r = robot(&format!(
        "<link name=\"base\"/>{}{}",
        link(
            "l",
            1.0,
            "0 0 0",
            &format!("{FRAC_PI_2} 0 0"),
            [1.0, 2.0, 3.0]
        ),
        joint("j", "continuous", "base", "l", "")
    ));
    let expected = Matrix3::from_diagonal(&Vector3::new(1.0, 3.0, 2.0));
    assert!(close(&r.bodies[1].inertia.inertia_com, &expected));
}

#[test]
fn fixed_joint_merges_mass_com_and_inertia() {
    // Parent: m = 2, COM z = 0.1, I = 0.1·1. Child fixed 0.5 above, m = 1, COM 0.2
    // above its frame (so z = 0.7), I = diag(0.01, 0.02, 0.03).
    // Merged: m = 3, COM z = (2·0.1 + 0.7)/3 = 0.3; distances 0.2 and 0.4:
    // Ixx = 0.1 + 2·0.04 + 0.01 + 0.16 = 0.35, Iyy = 0.36, Izz = 0.13.
    let r = robot(&format!(
        "<link name=\"world\"/>{}{}{}{}",
        link("p", 2.0, "0 0 0.1", "0 0 0", [0.1, 0.1, 0.1]),
        link("c", 1.0, "0 0 0.2", "0 0 0", [0.01, 0.02, 0.03]),
        joint(
            "j",
            "revolute",
            "world",
            "p",
            "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"
        ),
        joint("weld", "fixed", "p", "c", "<origin xyz=\"0 0 0.5\"/>"),
    ));
    assert_eq!(r.bodies.len(), 2);
    let i = r.bodies[1].inertia;
    assert!((i.mass - 3.0).abs() < 1e-12);
    assert!(close_v(&i.com, &Vector3::new(0.0, 0.0, 0.3)));
    let expected = Matrix3::from_diagonal(&Vector3::new(0.35, 0.36, 0.13));
    assert!(close(&i.inertia_com, &expected), "{}", i.inertia_com);
    let f = &r.frames[r.frame("c").unwrap()];
    assert_eq!(f.body, 1);
    assert!(close_v(
        &f.transform.translation,
        &Vector3::new(0.0, 0.0, 0.5)
    ));
}

#[test]
fn children_of_merged_links_are_reattached_with_composed_origins() {
    // base -(revolute)- a -(fixed: x 1, yaw 90°)- b -(fixed: y 0.25)- c -(revolute: x 0.5)- d.
    // In a's frame: b at (1, 0, 0) turned 90° about z, so b's x is a's y; c at
    // b + Rz·(0, 0.25, 0) = (1 − 0.25, 0, 0); d's joint at c + Rz·(0.5, 0, 0) = (0.75, 0.5, 0).
    // b's COM (1, 0, 0) in b lies at (1, 1, 0) in a; its diag(1, 2, 3) becomes diag(2, 1, 3).
    let limit = "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";
    let r = robot(&format!(
        "<link name=\"base\"/><link name=\"a\"/>{}<link name=\"c\"/>{}{}{}{}{}",
        link("b", 1.0, "1 0 0", "0 0 0", [1.0, 2.0, 3.0]),
        link("d", 1.0, "0 0 0", "0 0 0", [0.1, 0.1, 0.1]),
        joint("ja", "revolute", "base", "a", limit),
        joint(
            "jb",
            "fixed",
            "a",
            "b",
            &format!("<origin xyz=\"1 0 0\" rpy=\"0 0 {FRAC_PI_2}\"/>")
        ),
        joint("jc", "fixed", "b", "c", "<origin xyz=\"0 0.25 0\"/>"),
        joint(
            "jd",
            "revolute",
            "c",
            "d",
            &format!("<origin xyz=\"0.5 0 0\"/><axis xyz=\"1 0 0\"/>{limit}")
        ),
    ));
    assert_eq!(r.joints.len(), 2);
    let jd = &r.joints[1];
    assert_eq!(jd.parent, 1);
    assert!(close_v(
        &jd.origin.translation,
        &Vector3::new(0.75, 0.5, 0.0)
    ));
    let rz = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    assert!(close(&jd.origin.rotation, &rz));
    // The joint still turns about its own x axis, which is a's y axis.
    assert!(close_v(&(jd.origin.rotation * jd.axis), &Vector3::y()));
    let a = r.bodies[1].inertia;
    assert!(close_v(&a.com, &Vector3::new(1.0, 1.0, 0.0)));
    assert!(close(
        &a.inertia_com,
        &Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 3.0))
    ));
    let c = &r.frames[r.frame("c").unwrap()];
    assert!(close_v(
        &c.transform.translation,
        &Vector3::new(0.75, 0.0, 0.0)
    ));
}

#[test]
fn continuous_is_revolute_without_position_limits() {
    let r = robot(&format!(
        "<link name=\"base\"/><link name=\"l\"/>{}",
        joint(
            "j",
            "continuous",
            "base",
            "l",
            "<axis xyz=\"0 0 1\"/><limit effort=\"5\" velocity=\"2\"/>"
        )
    ));
    let j = &r.joints[0];
    assert_eq!(j.kind, JointKind::Revolute);
    assert_eq!((j.limits.lower, j.limits.upper), (None, None));
    assert_eq!((j.limits.velocity, j.limits.effort), (Some(2.0), Some(5.0)));
}

#[test]
fn revolute_and_prismatic_keep_their_limits() {
    let r = robot(&format!(
        "<link name=\"base\"/><link name=\"l\"/><link name=\"m\"/>{}{}",
        joint(
            "j",
            "revolute",
            "base",
            "l",
            "<limit lower=\"-1.5\" upper=\"2\" effort=\"3\" velocity=\"4\"/>"
        ),
        joint(
            "k",
            "prismatic",
            "l",
            "m",
            "<axis xyz=\"0 0 1\"/><limit lower=\"0\" upper=\"0.3\" velocity=\"1\"/>"
        ),
    ));
    assert_eq!(r.joints[0].limits.lower, Some(-1.5));
    assert_eq!(r.joints[0].limits.upper, Some(2.0));
    assert_eq!(r.joints[1].kind, JointKind::Prismatic);
    assert_eq!(r.joints[1].limits.upper, Some(0.3));
    assert_eq!(r.joints[1].limits.effort, None);
}

#[test]
fn floating_is_a_free_joint_of_six_coordinates() {
    // Below a link that is not a bare world link, floating is a free joint.
    let r = robot(&format!(
        "{}{}{}",
        link("world", 1.0, "0 0 0", "0 0 0", [1.0, 1.0, 1.0]),
        link("torso", 10.0, "0 0 0", "0 0 0", [1.0, 1.0, 1.0]),
        joint("free", "floating", "world", "torso", "")
    ));
    assert_eq!(r.base, Base::Fixed);
    assert_eq!(r.dof(), 6);
    let kinds: Vec<JointKind> = r.joints.iter().map(|j| j.kind).collect();
    use JointKind::{Prismatic as P, Revolute as R};
    assert_eq!(kinds, [P, P, P, R, R, R]);
    assert_eq!(r.bodies[6].name, "torso");
    assert_eq!(r.bodies[6].inertia.mass, 10.0);
    for b in &r.bodies[1..6] {
        assert_eq!(b.inertia.mass, 0.0);
    }
    // q = [x, y, z, a, b, c] places the torso at xyz, turned Rx(a)·Ry(b)·Rz(c).
    let q = [0.1, -0.2, 0.3, 0.4, -0.5, 0.6];
    let t = pose(&r, 6, &q);
    let (ca, sa) = (q[3].cos(), q[3].sin());
    let (cb, sb) = (q[4].cos(), q[4].sin());
    let (cc, sc) = (q[5].cos(), q[5].sin());
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca);
    let ry = Matrix3::new(cb, 0.0, sb, 0.0, 1.0, 0.0, -sb, 0.0, cb);
    let rz = Matrix3::new(cc, -sc, 0.0, sc, cc, 0.0, 0.0, 0.0, 1.0);
    assert!(close(&t.rotation, &(rx * ry * rz)));
    assert!(close_v(&t.translation, &Vector3::new(0.1, -0.2, 0.3)));

    // Below a bare world link, the robot has a floating base rooted at the torso.
    let r = robot(&format!(
        "<link name=\"world\"/>{}{}",
        link("torso", 10.0, "0 0 0", "0 0 0", [1.0, 1.0, 1.0]),
        joint("free", "floating", "world", "torso", "")
    ));
    assert_eq!(r.base, Base::Floating);
    assert_eq!(r.dof(), 6);
    assert_eq!(r.bodies[6].name, "torso");
    assert!(r.joints.iter().all(|j| !j.actuated));
}

#[test]
fn planar_moves_in_the_plane_normal_to_its_axis() {
    let r = robot(&format!(
        "<link name=\"base\"/><link name=\"puck\"/>{}",
        joint("slide", "planar", "base", "puck", "<axis xyz=\"0 0 1\"/>")
    ));
    assert_eq!(r.dof(), 3);
    assert!(close_v(&r.joints[0].axis, &Vector3::x()));
    assert!(close_v(&r.joints[1].axis, &Vector3::y()));
    assert_eq!(r.joints[2].kind, JointKind::Revolute);
    assert!(close_v(&r.joints[2].axis, &Vector3::z()));

    // About n = (1, 1, 0)/√2: both slides lie in the plane normal to n, the turn is
    // about n, and the puck's contents stay where URDF puts them: at q = 0 its COM
    // (0.1, 0, 0) and the joint below it (0, 0, 0.5) are at those points.
    let r = robot(&format!(
        "<link name=\"base\"/>{}<link name=\"tip\"/>{}{}",
        link("puck", 1.0, "0.1 0 0", "0 0 0", [0.1, 0.2, 0.3]),
        joint("slide", "planar", "base", "puck", "<axis xyz=\"1 1 0\"/>"),
        joint(
            "spin",
            "continuous",
            "puck",
            "tip",
            "<origin xyz=\"0 0 0.5\"/>"
        ),
    ));
    let n = Vector3::new(FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0);
    let frame = r.joints[0].origin.rotation;
    let (u, v, w) = (
        frame * r.joints[0].axis,
        frame * r.joints[1].axis,
        frame * r.joints[2].axis,
    );
    assert!(u.dot(&n).abs() < 1e-12 && v.dot(&n).abs() < 1e-12);
    assert!(close_v(&u.cross(&v), &n));
    assert!(close_v(&w, &n));
    let q = [0.0; 4];
    let puck = pose(&r, 3, &q);
    let com = puck.rotation * r.bodies[3].inertia.com + puck.translation;
    assert!(close_v(&com, &Vector3::new(0.1, 0.0, 0.0)));
    // The tensor diag(0.1, 0.2, 0.3) is back in URDF's axes when seen from the base.
    let seen = puck.rotation * r.bodies[3].inertia.inertia_com * puck.rotation.transpose();
    assert!(close(
        &seen,
        &Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.3))
    ));
    let tip = pose(&r, 4, &q);
    assert!(close_v(&tip.translation, &Vector3::new(0.0, 0.0, 0.5)));
    // Sliding by (a, b) moves the puck by a·u + b·v.
    let moved = pose(&r, 3, &[0.2, -0.1, 0.0, 0.0]);
    assert!(close_v(&moved.translation, &(u * 0.2 - v * 0.1)));
}

#[test]
fn rpy_round_trips() {
    for rpy in [
        [0.1, -0.2, 0.3],
        [2.0, 1.0, -2.5],
        [0.0, std::f64::consts::FRAC_PI_2, 0.7],
    ] {
        let t = Transform::from_xyz_rpy([0.0; 3], rpy);
        let back = Transform::from_xyz_rpy([0.0; 3], rpy_of(&t.rotation));
        assert!(close(&t.rotation, &back.rotation), "{rpy:?}");
    }
}

#[test]
fn axes_off_the_coordinate_axes_are_normalised() {
    let r = robot(&format!(
        "<link name=\"base\"/><link name=\"l\"/>{}",
        joint("j", "continuous", "base", "l", "<axis xyz=\"3 0 -4\"/>")
    ));
    assert!(close_v(&r.joints[0].axis, &Vector3::new(0.6, 0.0, -0.8)));
    // Rotation by π about (0.6, 0, −0.8): x ↦ 2(a·x)a − x = (2·0.36 − 1, 0, −2·0.48).
    let t = r.joints[0].transform(std::f64::consts::PI);
    assert!(close_v(
        &(t.rotation * Vector3::x()),
        &Vector3::new(-0.28, 0.0, -0.96)
    ));
}

#[test]
fn mimic_becomes_a_coupling_and_chains_resolve() {
    let limit = "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";
    let r = robot(&format!(
        "<link name=\"base\"/><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>{}{}{}",
        joint("lead", "revolute", "base", "a", limit),
        joint(
            "f1",
            "revolute",
            "a",
            "b",
            &format!("{limit}<mimic joint=\"lead\" multiplier=\"2\" offset=\"0.5\"/>")
        ),
        joint(
            "f2",
            "revolute",
            "b",
            "c",
            &format!("{limit}<mimic joint=\"f1\"/>")
        ),
    ));
    assert_eq!(r.dof(), 1);
    assert_eq!(r.couplings.len(), 2);
    let c1 = r.couplings.iter().find(|c| c.follower == 1).unwrap();
    assert_eq!((c1.leader, c1.multiplier, c1.offset), (0, 2.0, 0.5));
    // q_f2 = 1·q_f1 + 0 = 2 q_lead + 0.5.
    let c2 = r.couplings.iter().find(|c| c.follower == 2).unwrap();
    assert_eq!((c2.leader, c2.multiplier, c2.offset), (0, 2.0, 0.5));
    assert!(!r.joints[1].actuated && r.joints[0].actuated);
}

#[test]
fn zero_mass_links_are_massless_bodies() {
    // `a` has no inertial; its fixed child `b` carries the mass, so the merged
    // body's COM is b's, and its inertia b's.
    let r = robot(&format!(
        "<link name=\"base\"/><link name=\"a\"/>{}{}{}",
        link("b", 2.0, "0 0 0.5", "0 0 0", [0.1, 0.2, 0.3]),
        joint("j", "continuous", "base", "a", ""),
        joint("w", "fixed", "a", "b", "<origin xyz=\"1 0 0\"/>"),
    ));
    let i = r.bodies[1].inertia;
    assert_eq!(i.mass, 2.0);
    assert!(close_v(&i.com, &Vector3::new(1.0, 0.0, 0.5)));
    assert!(close(
        &i.inertia_com,
        &Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.3))
    ));
    let r = robot(&format!(
        "<link name=\"base\"/><link name=\"a\"/>{}",
        joint("j", "continuous", "base", "a", "")
    ));
    assert_eq!(r.bodies[1].inertia.mass, 0.0);
    assert_eq!(r.bodies[1].inertia.inertia_com, Matrix3::zeros());
}

#[test]
fn joints_are_ordered_depth_first_with_children_in_file_order() {
    // root has children a (ja) and b (jb); a has child c (jc), written first.
    // Depth first: ja, jc, jb (breadth first would be ja, jb, jc).
    let links = "<link name=\"root\"/><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>";
    let r = robot(&format!(
        "{links}{}{}{}",
        joint("jc", "continuous", "a", "c", ""),
        joint("ja", "continuous", "root", "a", ""),
        joint("jb", "continuous", "root", "b", ""),
    ));
    let names: Vec<&str> = r.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["ja", "jc", "jb"]);
    let bodies: Vec<&str> = r.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(bodies, ["root", "a", "c", "b"]);
    for (k, j) in r.joints.iter().enumerate() {
        assert_eq!(j.child, k + 1);
        assert!(j.parent < j.child);
    }
}

#[test]
fn errors_point_at_the_offending_line() {
    let (m, line) = error_line("<link name=\"a\"/>\n<joint name=\"j\" type=\"fixed\">\n<parent link=\"a\"/>\n<child link=\"ghost\"/>\n</joint>");
    assert!(m.contains("ghost"), "{m}");
    assert_eq!(line, 5);
    let (m, line) = error_line("<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\">\n<parent link=\"a\"/><child link=\"b\"/>\n</joint>");
    assert!(m.contains("no <limit>"), "{m}");
    assert_eq!(line, 4);
    let (m, line) =
        error_line("<link name=\"a\">\n<inertial><mass value=\"1\"/>\n<origin xyz=\"0 0\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>\n</link>");
    assert!(m.contains("needs 3 numbers"), "{m}");
    assert_eq!(line, 4);
    let (m, line) = error_line("<link name=\"a\">\n<link name=\"b\"/>");
    assert!(m.contains("malformed XML"), "{m}");
    assert!(line >= 3, "{line}");
}

fn loaded_with(body: &str, options: &LoadOptions) -> crate::model::Loaded {
    let text = format!("<robot name=\"test\">\n{body}\n</robot>\n");
    match from_str_with("test.urdf", &text, options) {
        Ok(loaded) => loaded,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn optional_parts_do_not_fail_the_load() {
    // <limit> without effort and velocity, <mimic> without multiplier and offset,
    // <inertial> and <joint> without <origin>, and elements sdem does not read.
    let body = r#"<link name="base"/>
<link name="arm"><inertial><mass value="2"/>
  <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
<link name="finger"/>
<joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
  <limit lower="-1" upper="1"/>
  <safety_controller soft_lower_limit="-0.9" k_velocity="1"/><calibration rising="0"/></joint>
<joint name="knuckle" type="prismatic"><parent link="arm"/><child link="finger"/>
  <limit upper="0.1"/><mimic joint="shoulder"/></joint>
<transmission name="t"><joint name="shoulder"/></transmission>
<gazebo reference="arm"><mu1>0.5</mu1></gazebo>"#;
    let r = robot(body);
    assert_eq!(r.joints.len(), 2);
    assert_eq!(r.dof(), 1);
    assert_eq!(r.joints[0].limits.lower, Some(-1.0));
    assert_eq!(r.joints[0].limits.effort, None);
    assert_eq!(r.joints[0].axis, Vector3::x(), "URDF's default axis");
    assert_eq!(r.bodies[1].inertia.com, Vector3::zeros());
    let c = &r.couplings[0];
    assert_eq!(
        (c.follower, c.leader, c.multiplier, c.offset),
        (1, 0, 1.0, 0.0)
    );
}

#[test]
fn names_are_kept_as_written() {
    let body = format!(
        "<link name=\"base_link\"/>{}{}{}{}",
        link("0", 1.0, "0 0 0.1", "0 0 0", [0.01, 0.01, 0.01]),
        link("fore-arm", 1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
        joint("base_link-0", "continuous", "base_link", "0", ""),
        joint("0", "continuous", "0", "fore-arm", ""),
    );
    let loaded = loaded_with(&body, &LoadOptions::default());
    let r = &loaded.robot;
    let joints: Vec<&str> = r.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(joints, ["base_link-0", "0"]);
    let bodies: Vec<&str> = r.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(bodies, ["base_link", "0", "fore-arm"]);
    assert!(loaded.warnings.items.is_empty(), "{}", loaded.warnings);
}

#[test]
// 1.570796325, as URDF files write π/2, is what is tested.
#[allow(clippy::approx_constant)]
fn written_angles_are_used_exactly() {
    // cos(1.570796325) = 1.7949e-9; π/2 would give 6.1e-17.
    let a: f64 = 1.570796325;
    let body = format!(
        "<link name=\"base\"/>{}{}",
        link("arm", 1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
        joint(
            "j",
            "continuous",
            "base",
            "arm",
            &format!("<origin rpy=\"0 {a} 0\"/>")
        ),
    );
    let r = robot(&body);
    let m = r.joints[0].origin.rotation;
    // Ry(a) = [[c, 0, s], [0, 1, 0], [−s, 0, c]].
    assert!((m[(0, 0)] - a.cos()).abs() <= 1e-24, "{}", m[(0, 0)]);
    assert!((m[(2, 0)] + a.sin()).abs() <= 1e-16);
    // Snapped on request: exactly the rotation of π/2, with a note.
    let snap = LoadOptions {
        strict: true,
        snap_angles: Some(1e-6),
    };
    let loaded = loaded_with(&body, &snap);
    let exact = Transform::from_xyz_rpy([0.0; 3], [0.0, FRAC_PI_2, 0.0]).rotation;
    assert_eq!(loaded.robot.joints[0].origin.rotation, exact);
    let notes: Vec<&str> = loaded
        .warnings
        .items
        .iter()
        .map(|d| d.message.as_str())
        .collect();
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].contains("pitch 1.570796325 snapped to π/2"),
        "{notes:?}"
    );
    // A tolerance below the distance changes nothing.
    let tight = LoadOptions {
        strict: false,
        snap_angles: Some(1e-10),
    };
    let loaded = loaded_with(&body, &tight);
    assert_eq!(loaded.robot.joints[0].origin.rotation, m);
    assert!(loaded.warnings.items.is_empty());
}

#[test]
fn mimics_that_cannot_apply_are_ignored_with_a_warning() {
    let limit = "<limit lower=\"-1\" upper=\"1\"/>";
    let body = format!(
        "<link name=\"base\"/>{}{}{}{}{}{}",
        link("a", 1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
        link("b", 1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
        link("c", 1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
        joint("lead", "revolute", "base", "a", limit),
        joint("welded", "fixed", "a", "b", "<mimic joint=\"lead\"/>"),
        joint(
            "free",
            "revolute",
            "b",
            "c",
            &format!("{limit}<mimic joint=\"welded\" multiplier=\"3\"/>")
        ),
    );
    let loaded = loaded_with(&body, &LoadOptions::default());
    let r = &loaded.robot;
    assert!(r.couplings.is_empty());
    assert_eq!(r.dof(), 2, "`free` is a coordinate of its own");
    assert!(r.joints.iter().all(|j| j.actuated));
    let warnings: Vec<&str> = loaded
        .warnings
        .items
        .iter()
        .map(|d| d.message.as_str())
        .collect();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(
        warnings.iter().all(|w| w.contains("is ignored")),
        "{warnings:?}"
    );
}

#[test]
fn a_followers_dynamics_is_carried_onto_its_leader() {
    // q_f = −2·q_l: viscous 0.5 + 4·0.25 = 1.5, Coulomb 1 + 2·0.5 = 2.
    let body = format!(
        "<link name=\"base\"/>{}{}{}{}",
        link("l", 0.1, "0 0 0", "0 0 0", [1e-4, 1e-4, 1e-4]),
        link("r", 0.1, "0 0 0", "0 0 0", [1e-4, 1e-4, 1e-4]),
        joint(
            "left",
            "prismatic",
            "base",
            "l",
            "<limit lower=\"0\" upper=\"1\"/><dynamics damping=\"0.5\" friction=\"1\"/>"
        ),
        joint(
            "right",
            "prismatic",
            "base",
            "r",
            "<limit lower=\"-1\" upper=\"0\"/><mimic joint=\"left\" multiplier=\"-2\"/><dynamics damping=\"0.25\" friction=\"0.5\"/>"
        ),
    );
    let loaded = loaded_with(&body, &LoadOptions::default());
    let r = &loaded.robot;
    let f = r.joints[0].friction.expect("leader friction");
    assert_eq!((f.viscous, f.coulomb), (1.5, 2.0));
    assert_eq!(r.joints[1].friction, None);
    assert!(loaded
        .warnings
        .items
        .iter()
        .all(|d| d.severity == crate::model::Severity::Note));
}
