//! Robots at the edges of what the dynamics mean, from the command line: no
//! degrees of freedom (only the frames' constant poses), a singular mass matrix
//! (forward dynamics left out of the default build, a clear error when asked
//! for), and couplings lowered by the recursions (checked against the oracle).

use std::path::{Path, PathBuf};

use sdem_num::fixtures::SplitMix64;
use sdem_num::Oracle;

mod common;
use common::{sdem, text};

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-degenerate-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A body with a camera on a fixed mount: no joint moves.
const RIGID: &str = r#"<robot name="rigid">
  <link name="body">
    <inertial><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="camera">
    <inertial><mass value="0.1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="camera_mount" type="fixed">
    <origin xyz="0.1 0.2 -0.05" rpy="0 0 1.25"/>
    <parent link="body"/><child link="camera"/>
  </joint>
</robot>
"#;

/// An arm whose last joint moves only a massless link.
const MASSLESS_TIP: &str = r#"<robot name="tipped">
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0 0 0.2"/><mass value="2"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="pointer"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="pointer_joint" type="continuous">
    <origin xyz="0 0 0.4"/>
    <parent link="upper"/><child link="pointer"/><axis xyz="1 0 0"/>
  </joint>
</robot>
"#;

/// A two-finger gripper on a wrist: the second finger mimics the first.
const GRIPPER: &str = r#"<robot name="gripper">
  <link name="base"/>
  <link name="wrist">
    <inertial><origin xyz="0 0.01 0.1" rpy="0.3 0 0"/><mass value="1.2"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="left">
    <inertial><origin xyz="0.02 0 0.03"/><mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0.00001" iyy="0.0003" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="right">
    <inertial><origin xyz="-0.02 0 0.03"/><mass value="0.25"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0.00002" izz="0.0001"/></inertial>
  </link>
  <link name="slider">
    <inertial><origin xyz="0 0 0.01"/><mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <joint name="wrist_joint" type="revolute">
    <origin xyz="0 0 0.1" rpy="0.2 0 0"/>
    <parent link="base"/><child link="wrist"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="left_finger" type="revolute">
    <origin xyz="0.03 0 0.2" rpy="0 0.1 0"/>
    <parent link="wrist"/><child link="left"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="right_finger" type="revolute">
    <origin xyz="-0.03 0 0.2" rpy="0 -0.1 0"/>
    <parent link="wrist"/><child link="right"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
    <mimic joint="left_finger" multiplier="-0.8" offset="0.05"/>
  </joint>
  <joint name="slide" type="prismatic">
    <origin xyz="0 0 0.05"/>
    <parent link="left"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
"#;

/// The CSV of `states` for `joints`, with a first column numbering the states.
fn states_csv(name: &str, joints: &[&str], states: &[Vec<f64>]) -> PathBuf {
    let mut header = vec!["state".to_string()];
    for p in ["q", "qd", "qdd"] {
        header.extend(joints.iter().map(|j| format!("{p}_{j}")));
    }
    let mut csv = header.join(",") + "\n";
    for (i, s) in states.iter().enumerate() {
        let mut cells = vec![i.to_string()];
        cells.extend(s.iter().map(|x| x.to_string()));
        csv += &(cells.join(",") + "\n");
    }
    scratch(name, &csv)
}

/// The rows of `sdem eval`'s CSV output (header dropped).
fn eval_rows(urdf: &Path, function: &str, csv: &Path, extra: &[&str]) -> Vec<Vec<f64>> {
    let mut args = vec![
        "eval",
        urdf.to_str().unwrap(),
        "--function",
        function,
        "--states",
        csv.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = sdem(&args);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// A default `sdem build --target c` of `urdf` into `dir`, which must succeed; its output.
fn build_c(urdf: &Path, dir: &Path) -> String {
    let out = sdem(&[
        "build",
        urdf.to_str().unwrap(),
        "--target",
        "c",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let all = text(&out);
    assert_eq!(out.status.code(), Some(0), "{all}");
    all
}

#[test]
fn a_robot_without_degrees_of_freedom_builds_its_constant_frames() {
    let urdf = scratch("rigid.urdf", RIGID);
    let out = sdem(&["check", urdf.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let dir = urdf.with_file_name("rigid_out");
    let all = build_c(&urdf, &dir);
    assert!(all.contains("no degrees of freedom"), "{all}");
    let header = std::fs::read_to_string(dir.join("rigid.h")).unwrap();
    assert!(header.contains("#define rigid_DOF 0"), "{header}");
    assert!(header.contains("rigid_fk_camera"), "{header}");
    assert!(!header.contains("rigid_gravity"), "{header}");

    let csv = states_csv("rigid.csv", &[], &[Vec::new(), Vec::new()]);
    let rows = eval_rows(&urdf, "fk:camera", &csv, &[]);
    assert_eq!(rows.len(), 2);
    let (c, s) = (1.25f64.cos(), 1.25f64.sin());
    let expected = [c, -s, 0.0, 0.1, s, c, 0.0, 0.2, 0.0, 0.0, 1.0, -0.05];
    for row in &rows {
        for (a, b) in row.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15, "{row:?}");
        }
    }
    let out = sdem(&[
        "eval",
        urdf.to_str().unwrap(),
        "--function",
        "gravity",
        "--states",
        csv.to_str().unwrap(),
    ]);
    let all = text(&out);
    assert_ne!(out.status.code(), Some(0), "{all}");
    assert!(
        all.contains("gravity: the robot has no degrees of freedom"),
        "{all}"
    );
}

#[test]
fn a_singular_mass_matrix_leaves_forward_dynamics_out_of_the_default_build() {
    let urdf = scratch("tipped.urdf", MASSLESS_TIP);
    let dir = urdf.with_file_name("tipped_out");
    let all = build_c(&urdf, &dir);
    assert!(
        all.contains("joint `pointer_joint` moves only massless links"),
        "{all}"
    );
    assert!(all.contains("leaving out forward_dynamics"), "{all}");
    let header = std::fs::read_to_string(dir.join("tipped.h")).unwrap();
    assert!(header.contains("tipped_mass_matrix"), "{header}");
    assert!(!header.contains("tipped_forward_dynamics"), "{header}");

    let out = sdem(&[
        "build",
        urdf.to_str().unwrap(),
        "--functions",
        "forward_dynamics",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let all = text(&out);
    assert_ne!(out.status.code(), Some(0), "{all}");
    assert!(
        all.contains("forward_dynamics: the mass matrix is singular: `pointer_joint`"),
        "{all}"
    );
}

#[test]
fn couplings_go_through_the_recursions_and_agree_with_the_oracle() {
    let urdf = scratch("gripper.urdf", GRIPPER);
    let joints = ["wrist_joint", "left_finger", "slide"];
    let mut rng = SplitMix64::new(23);
    let states: Vec<Vec<f64>> = (0..5).map(|_| rng.vector(9, -1.2, 1.2)).collect();
    let csv = states_csv("gripper.csv", &joints, &states);
    let robot = sdem_dynamics::model::load(&urdf).unwrap();
    assert_eq!(robot.couplings.len(), 1);
    let mut oracle = Oracle::new(&robot).unwrap();
    for method in ["ne", "le"] {
        let extra = ["--method", method];
        let tau = eval_rows(&urdf, "inverse-dynamics", &csv, &extra);
        let m = eval_rows(&urdf, "mass-matrix", &csv, &extra);
        let g = eval_rows(&urdf, "gravity", &csv, &extra);
        for (i, s) in states.iter().enumerate() {
            let want_tau = oracle
                .inverse_dynamics(&s[0..3], &s[3..6], &s[6..9])
                .unwrap();
            let want_m = oracle.mass_matrix(&s[0..3]).unwrap();
            let want_g = oracle.gravity(&s[0..3]).unwrap();
            for r in 0..3 {
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
                assert!(close(tau[i][r], want_tau[r]), "{method} τ {:?}", tau[i]);
                assert!(close(g[i][r], want_g[r]), "{method} g {:?}", g[i]);
                for c in 0..3 {
                    assert!(close(m[i][3 * r + c], want_m[(r, c)]), "{method} M");
                }
            }
        }
    }
    // The kinematics by the chain agree with the polynomials.
    for function in ["fk:slider", "jacobian:slider"] {
        let ne = eval_rows(&urdf, function, &csv, &["--method", "ne"]);
        let le = eval_rows(&urdf, function, &csv, &["--method", "le"]);
        for (a, b) in ne.iter().flatten().zip(le.iter().flatten()) {
            assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{function}");
        }
    }
}
