//! `sdem verify` end to end: every example passes in process, generated C passes,
//! and a corrupted generated file fails, naming the function.

use std::path::PathBuf;

mod common;
use common::{example, examples, sdem, text};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-verify-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn every_example_verifies_in_process() {
    let paths = examples();
    assert!(paths.len() >= 5);
    for path in paths {
        let out = sdem(&["verify", path.to_str().unwrap(), "--states", "20"]);
        let t = text(&out);
        assert!(out.status.success(), "{}: {t}", path.display());
        assert!(t.contains("all functions agree with the reference"), "{t}");
        assert!(
            t.contains("inverse_dynamics") && t.contains("mass_matrix"),
            "{t}"
        );
    }
}

#[test]
fn generated_c_verifies_and_a_corrupted_file_fails_naming_the_function() {
    let robot = example("scara.toml");
    let dir = scratch("scara");
    let out = sdem(&[
        "build",
        robot.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let d = dir.to_str().unwrap();
    let out = sdem(&[
        "verify",
        robot.to_str().unwrap(),
        "--states",
        "50",
        "--generated",
        d,
    ]);
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    assert!(t.contains("generated C in"), "{t}");

    // Add 1 to M[0][0] inside the generated mass matrix.
    let source = dir.join("scara.c");
    let c = std::fs::read_to_string(&source).unwrap();
    let start = c
        .find("void scara_mass_matrix(")
        .expect("the mass matrix function");
    let at = start + c[start..].find("M[0] = ").expect("M[0] is assigned") + "M[0] = ".len();
    let corrupted = format!("{}1.0 + {}", &c[..at], &c[at..]);
    std::fs::write(&source, corrupted).unwrap();
    let out = sdem(&[
        "verify",
        robot.to_str().unwrap(),
        "--states",
        "50",
        "--generated",
        d,
    ]);
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    let failing: Vec<&str> = t.lines().filter(|l| l.ends_with("FAIL")).collect();
    assert!(
        failing
            .iter()
            .any(|l| l.trim_start().starts_with("mass_matrix ")),
        "{t}"
    );
    assert!(t.contains("FAILED"), "{t}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_generated_directory_is_a_clear_error() {
    let robot = example("scara.toml");
    let out = sdem(&[
        "verify",
        robot.to_str().unwrap(),
        "--states",
        "5",
        "--generated",
        "/nonexistent/sdem-out",
    ]);
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(t.contains("not found") && t.contains("sdem build"), "{t}");
}

#[test]
fn the_humanoid_builds_its_recursive_functions_and_their_c_verifies() {
    let robot = example("humanoid.toml");
    let dir = scratch("humanoid");
    let d = dir.to_str().unwrap();
    let out = sdem(&["build", robot.to_str().unwrap(), "--target", "c", "-o", d]);
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    let header = std::fs::read_to_string(dir.join("humanoid.h")).unwrap();
    for f in [
        "humanoid_floating_inverse_dynamics(const double *base_pose",
        "humanoid_floating_mass_matrix(const double *q, double *M)",
        "humanoid_floating_bias(",
        "humanoid_floating_forward_dynamics(const double *base_pose",
        "quaternion (w, x, y, z)",
    ] {
        assert!(header.contains(f), "{f} missing:\n{header}");
    }
    // The Euler-coordinate dynamics, the regressor and the potential energy come
    // from the recursions.
    assert!(header.contains("humanoid_inverse_dynamics("), "{header}");
    assert!(header.contains("humanoid_regressor("), "{header}");
    let out = sdem(&[
        "verify",
        robot.to_str().unwrap(),
        "--states",
        "20",
        "--generated",
        d,
    ]);
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    assert!(t.contains("generated C in"), "{t}");
    // The five dynamics functions, the four floating ones, the regressor, the
    // potential energy and the frames' kinematics, in process and as C.
    assert!(t.lines().filter(|l| l.ends_with(" ok")).count() > 18, "{t}");
    let _ = std::fs::remove_dir_all(&dir);
}
