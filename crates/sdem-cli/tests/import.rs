//! `sdem import`: writes robot.toml that loads as the same robot, deterministically,
//! and writes nothing for an invalid URDF.

use std::path::{Path, PathBuf};

use sdem_dynamics::model;

mod common;
use common::sdem;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-import-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

#[test]
fn imports_the_arm_and_the_result_loads_as_the_same_robot() {
    let dir = scratch("arm7");
    let input = workspace().join("examples/arm7.urdf");
    let output = dir.join("arm7.toml");
    let run = sdem(&[
        "import".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        output.as_os_str(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let first = std::fs::read_to_string(&output).expect("written");
    let from_toml = model::load(&output).expect("the output loads");
    let from_urdf = model::load(&input).expect("the input loads");
    assert_eq!(from_toml.dof(), 7);
    assert_eq!(from_toml.joints.len(), from_urdf.joints.len());
    for (a, b) in from_toml.joints.iter().zip(&from_urdf.joints) {
        assert!((a.origin.translation - b.origin.translation).norm() < 1e-12);
        assert!((a.origin.rotation - b.origin.rotation).norm() < 1e-12);
    }
    for (a, b) in from_toml.bodies.iter().zip(&from_urdf.bodies) {
        assert!((a.inertia.mass - b.inertia.mass).abs() < 1e-12);
        assert!((a.inertia.inertia_com - b.inertia.inertia_com).norm() < 1e-12);
    }
    // A second run writes the same bytes, and leaves no temporary file behind.
    let run = sdem(&[
        "import".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        output.as_os_str(),
    ]);
    assert!(run.status.success());
    assert_eq!(first, std::fs::read_to_string(&output).unwrap());
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_invalid_urdf_is_reported_and_nothing_is_written() {
    let dir = scratch("bad");
    let input = workspace().join("tests/in/bad/urdf_unknown_link.urdf");
    let output = dir.join("out.toml");
    let run = sdem(&[
        "import".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        output.as_os_str(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("unknown child link `forearm`"), "{stderr}");
    assert!(stderr.contains("urdf_unknown_link.urdf:12:"), "{stderr}");
    assert!(!output.exists());
    let _ = std::fs::remove_dir_all(&dir);
}
