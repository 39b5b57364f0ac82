//! Every example robot in `examples/` loads, validates and has the expected
//! size; the PUMA 560 matches its hand-computed pose at q = 0; each loop
//! example closes at the assembled configuration its header documents.

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};
use sdem_dynamics::model;
use sdem_dynamics::{LoopKind, Robot, Transform};

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("examples")
        .join(name)
}

fn load(name: &str) -> Robot {
    match model::load_with_warnings(example(name)) {
        Ok(loaded) => {
            // The PUMA 560's published table gives link 1 a rotational inertia and
            // no mass (its mass never enters the dynamics): the loading policy
            // warns, rightly, and nothing else may.
            let text = loaded.warnings.to_string();
            let expected = usize::from(name == "puma560.toml");
            assert!(
                loaded.warnings.items.len() == expected
                    && (expected == 0 || text.contains("has inertia but no mass")),
                "{name} loads with warnings:\n{}",
                loaded.warnings
            );
            loaded.robot
        }
        Err(diagnostics) => panic!("{name} does not load:\n{diagnostics}"),
    }
}

/// The world pose of body `b` at coordinates `q`.
fn body_pose(robot: &Robot, b: usize, q: &[f64]) -> Transform {
    robot
        .path_to(b)
        .into_iter()
        .fold(Transform::identity(), |t, j| {
            t.compose(&robot.joints[j].transform(q[j]))
        })
}

/// The world pose of the frame called `name`.
fn frame_pose(robot: &Robot, name: &str, q: &[f64]) -> Transform {
    let f = &robot.frames[robot
        .frame(name)
        .unwrap_or_else(|| panic!("no frame {name}"))];
    body_pose(robot, f.body, q).compose(&f.transform)
}

/// The largest violation of the robot's loop closures at `q`, computed directly
/// from the frames' world poses.
fn closure_error(robot: &Robot, q: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for l in &robot.loops {
        let a = body_pose(robot, robot.frames[l.frame_a].body, q)
            .compose(&robot.frames[l.frame_a].transform);
        let b = body_pose(robot, robot.frames[l.frame_b].body, q)
            .compose(&robot.frames[l.frame_b].transform);
        worst = worst.max((a.translation - b.translation).norm());
        match l.kind {
            LoopKind::Point => {}
            LoopKind::Revolute => {
                let za = a.rotation * Vector3::z();
                let zb = b.rotation * Vector3::z();
                worst = worst.max(za.cross(&zb).norm());
            }
            LoopKind::Weld => worst = worst.max((a.rotation - b.rotation).norm()),
        }
    }
    worst
}

/// The coordinates on the example's `# assembled: q = [...]` header line.
fn assembled(name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(example(name)).expect("example readable");
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("# assembled: q = ["))
        .unwrap_or_else(|| panic!("{name} documents no assembled configuration"));
    line.trim_end_matches(']')
        .split(',')
        .map(|x| x.trim().parse().expect("a number"))
        .collect()
}

#[test]
fn every_example_loads_with_its_size() {
    // (file, DOF, single-DOF joints, loop closures)
    let cases = [
        ("puma560.toml", 6, 6, 0),
        ("stanford.toml", 6, 6, 0),
        ("scara.toml", 4, 4, 0),
        ("arm7.urdf", 7, 7, 0),
        ("human15.toml", 15, 15, 0),
        ("fourbar.toml", 3, 3, 1),
        ("slider_crank.toml", 3, 3, 1),
        ("delta.toml", 12, 12, 3),
        ("quadruped.toml", 18, 18, 0),
        ("humanoid.toml", 39, 39, 0),
    ];
    for (name, dof, joints, loops) in cases {
        let robot = load(name);
        assert_eq!(robot.dof(), dof, "{name}: DOF");
        assert_eq!(robot.joints.len(), joints, "{name}: joints");
        assert_eq!(robot.loops.len(), loops, "{name}: loops");
    }
}

#[test]
fn puma560_flange_at_zero_matches_the_dh_table() {
    // By hand from the DH table at q = 0 (A_i = Tz(d_i)·Tx(a_i)·Rx(α_i)):
    // A1 = Rx(90°); A2 moves 0.4318 along x; A3 moves d3 = 0.15005 along the
    // current z (which is −y after A1) and a3 = 0.0203 along x, then Rx(−90°)
    // undoes A1's turn; A4 moves d4 = 0.4318 along z and turns Rx(90°), which
    // A5's Rx(−90°) undoes; A6 is the identity.
    let robot = load("puma560.toml");
    let flange = frame_pose(&robot, "flange", &[0.0; 6]);
    let expected = Vector3::new(0.4318 + 0.0203, -0.15005, 0.4318);
    assert!(
        (flange.translation - expected).norm() < 1e-12,
        "{}",
        flange.translation
    );
    assert!((flange.rotation - Matrix3::identity()).norm() < 1e-12);
    // And the link-2 COM, a value on the table: at q = 0 frame 2 has frame 1's
    // axes (x0, z0, −y0) moved 0.4318 along x0.
    let b2 = body_pose(&robot, 2, &[0.0; 6]);
    let com2 = b2.rotation * robot.bodies[2].inertia.com + b2.translation;
    let expected = Vector3::new(0.4318 - 0.3638, -0.2275, 0.006);
    assert!((com2 - expected).norm() < 1e-12, "{com2}");
}

#[test]
fn serial_arms_match_their_tables_by_hand() {
    // Stanford arm, q = 0: d1 = 0.412 up; A1's Rx(−90°) turns z1 to +y, so d2 = 0.154
    // lies along +y; A2's Rx(90°) restores the base axes; θ3 = −90° turns about z;
    // A4 and A5 cancel; d6 = 0.263 lies along z. Frame 6 is Rz(−90°).
    let robot = load("stanford.toml");
    let rz = Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let flange = frame_pose(&robot, "flange", &[0.0; 6]);
    assert!((flange.translation - Vector3::new(0.0, 0.154, 0.675)).norm() < 1e-12);
    assert!((flange.rotation - rz).norm() < 1e-12);
    // The boom slides along z2 = z0: extending it by 0.5 lifts the flange by 0.5.
    let out = frame_pose(&robot, "flange", &[0.0, 0.0, 0.5, 0.0, 0.0, 0.0]);
    assert!((out.translation - Vector3::new(0.0, 0.154, 1.175)).norm() < 1e-12);

    // SCARA, q = 0: d1 = 0.387 up, a1 + a2 = 0.6 along x, α2 = 180° turns the tool
    // upside down; the quill then moves down.
    let robot = load("scara.toml");
    let flip = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
    let tool = frame_pose(&robot, "tool", &[0.0; 4]);
    assert!((tool.translation - Vector3::new(0.6, 0.0, 0.387)).norm() < 1e-12);
    assert!((tool.rotation - flip).norm() < 1e-12);
    let down = frame_pose(&robot, "tool", &[0.0, 0.0, 0.1, 0.0]);
    assert!((down.translation - Vector3::new(0.6, 0.0, 0.287)).norm() < 1e-12);

    // Panda, q = 0: the a4 = 0.0825 and a5 = −0.0825 offsets cancel, a7 = 0.088 remains
    // along x; d1 + d3 + d5 = 1.033 up, and the flange's d = 0.107 points down (the
    // tool axis is −z): the well-known zero pose at (0.088, 0, 0.926).
    let robot = load("arm7.urdf");
    let flange = frame_pose(&robot, "panda_link8", &[0.0; 7]);
    assert!((flange.translation - Vector3::new(0.088, 0.0, 0.926)).norm() < 1e-12);
    assert!((flange.rotation - flip).norm() < 1e-12);
}

#[test]
fn human15_has_the_body_mass_and_the_standing_pose() {
    let robot = load("human15.toml");
    // de Leva's segment percentages sum to 100 % of the 75 kg body.
    let mass: f64 = robot.bodies.iter().map(|b| b.inertia.mass).sum();
    assert!((mass - 75.0).abs() < 1e-9, "{mass}");
    // Standing (q = 0): the left hand hangs below the shoulder by the upper arm and
    // forearm lengths; the right ankle below the hip by thigh and shank.
    let q = vec![0.0; 15];
    let hand = frame_pose(&robot, "hand_l", &q);
    let z = 0.15 + 0.33465 - 0.283156 - 0.27029;
    assert!((hand.translation - Vector3::new(0.0, 0.18, z)).norm() < 1e-12);
    let ankle = frame_pose(&robot, "ankle_r", &q);
    let z = -0.424383 - 0.436244;
    assert!((ankle.translation - Vector3::new(0.0, -0.085, z)).norm() < 1e-12);
}

#[test]
fn loop_examples_close_at_their_assembled_configurations() {
    for name in ["fourbar.toml", "slider_crank.toml", "delta.toml"] {
        let robot = load(name);
        let q = assembled(name);
        assert_eq!(q.len(), robot.joints.len(), "{name}");
        let error = closure_error(&robot, &q);
        assert!(error < 1e-12, "{name}: closure error {error:e}");
        // The check can fail: at q = 0 none of these mechanisms is assembled.
        let open = closure_error(&robot, &vec![0.0; q.len()]);
        assert!(open > 1e-3, "{name}: closed at q = 0 ({open:e})");
    }
}
