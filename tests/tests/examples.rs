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
            assert!(
                loaded.warnings.items.is_empty(),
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
