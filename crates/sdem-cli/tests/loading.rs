//! The loading policy from the command line: names as written through `sdem eval`'s
//! CSV, `--strict`, `--snap-angles`, and massless joints kept as coordinates.

use std::path::PathBuf;

use sdem_num::fixtures::SplitMix64;
use sdem_num::Oracle;

mod common;
use common::{sdem, text};

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-loading-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Two arms' worth of links; joints named `0` and `base_link-0`, a massless
/// `tip` moved by its own joint, and a tiny dummy link.
const ROBOT: &str = r#"<robot name="named">
  <link name="base_link"/>
  <link name="0">
    <inertial><origin xyz="0 0 0.2" rpy="0 0 1.5708"/><mass value="2"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="fore-arm">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="tip"/>
  <link name="dummy">
    <inertial><mass value="1e-6"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="base_link-0" type="continuous">
    <parent link="base_link"/><child link="0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="0" type="revolute">
    <origin xyz="0 0 0.3" rpy="0 1.570796325 0"/>
    <parent link="0"/><child link="fore-arm"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2"/>
  </joint>
  <joint name="tip joint" type="continuous">
    <origin xyz="0.4 0 0"/>
    <parent link="fore-arm"/><child link="tip"/>
  </joint>
  <joint name="dummy_mount" type="fixed">
    <parent link="fore-arm"/><child link="dummy"/>
  </joint>
</robot>
"#;

#[test]
fn eval_reads_and_writes_the_files_names() {
    let urdf = scratch("named.urdf", ROBOT);
    let names = ["base_link-0", "0", "tip joint"];
    let mut header = Vec::new();
    for p in ["q", "qd", "qdd"] {
        header.extend(names.iter().map(|j| format!("{p}_{j}")));
    }
    let mut rng = SplitMix64::new(17);
    let mut csv = header.join(",") + "\n";
    let mut states = Vec::new();
    for _ in 0..4 {
        let s = rng.vector(9, -1.5, 1.5);
        let cells: Vec<String> = s.iter().map(|x| x.to_string()).collect();
        csv += &(cells.join(",") + "\n");
        states.push(s);
    }
    let csv = scratch("named_states.csv", &csv);
    let out = sdem(&[
        "eval",
        urdf.to_str().unwrap(),
        "--function",
        "inverse-dynamics",
        "--states",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let mut lines = stdout.lines();
    assert_eq!(lines.next(), Some("tau_base_link-0,tau_0,tau_tip joint"));
    let robot = sdem_dynamics::model::load(&urdf).unwrap();
    let mut oracle = Oracle::new(&robot).unwrap();
    for s in &states {
        let tau = oracle
            .inverse_dynamics(&s[0..3], &s[3..6], &s[6..9])
            .unwrap();
        let row: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        for i in 0..3 {
            assert!(
                (row[i] - tau[i]).abs() <= 1e-9 * (1.0 + tau[i].abs()),
                "{row:?} vs {tau}"
            );
        }
    }
}

#[test]
fn check_keeps_massless_joints_and_warns_about_them() {
    let urdf = scratch("named_check.urdf", ROBOT);
    let out = sdem(&["check", urdf.to_str().unwrap()]);
    let all = text(&out);
    assert_eq!(out.status.code(), Some(0), "{all}");
    assert!(all.contains("3 DOF"), "{all}");
    assert!(
        all.contains("joint `tip joint` moves only massless links"),
        "{all}"
    );
    assert!(all.contains("link `dummy` has a tiny mass"), "{all}");
}

#[test]
fn strict_rejects_warnings_and_snapping_lists_its_changes() {
    let urdf = scratch("named_strict.urdf", ROBOT);
    let out = sdem(&["check", "--strict", urdf.to_str().unwrap()]);
    let all = text(&out);
    assert_eq!(out.status.code(), Some(1), "{all}");
    assert!(all.contains("rejected because loading is strict"), "{all}");

    let out = sdem(&["check", urdf.to_str().unwrap(), "--snap-angles", "1e-4"]);
    let all = text(&out);
    assert_eq!(out.status.code(), Some(0), "{all}");
    assert!(
        all.contains(
            "`rpy` of joint `0`: pitch 1.570796325 snapped to π/2, a change of 1.8e-9 rad"
        ),
        "{all}"
    );
    assert!(
        all.contains(
            "the inertial `rpy` of link `0`: yaw 1.5708 snapped to π/2, a change of 3.7e-6 rad"
        ),
        "{all}"
    );

    let out = sdem(&["check", urdf.to_str().unwrap(), "--snap-angles", "-1"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
}
