//! `sdem check` end to end: the binary's output and exit codes.

use std::path::PathBuf;
use std::process::Output;

mod common;
use common::sdem;

fn input(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/in")
        .join(path)
}

fn check(path: &str) -> Output {
    let p = input(path);
    sdem(&["check".as_ref(), p.as_os_str()])
}

#[test]
fn valid_model_prints_tree_and_exits_zero() {
    let out = check("good/planar_2r.toml");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(
        stdout.contains("robot `planar_2r`: 2 DOF (2 joints), fixed base"),
        "{stdout}"
    );
    let tree = "base\n└─ shoulder (revolute) → upper\n   └─ elbow (revolute) → fore\n";
    assert!(stdout.contains(tree), "{stdout}");
    assert!(
        stdout.contains("shoulder  revolute  base → upper"),
        "{stdout}"
    );
    assert!(stdout.contains("[-3.14, 3.14] v≤2 f≤40"), "{stdout}");
    assert!(stdout.contains("tcp   fore  [0.45, 0, 0]"), "{stdout}");
    // The [0, 0, 2] axis is normalised with a warning, which does not fail the check.
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("is not a unit vector; normalised"),
        "{stderr}"
    );
}

#[test]
fn everything_example_lists_couplings_and_loops() {
    let out = check("good/everything.toml");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("20 DOF (21 joints)"), "{stdout}");
    assert!(stdout.contains("grip_b = -1 · grip_a + 0"), "{stdout}");
    assert!(
        stdout.contains("rod: revolute site_a ↔ site_b (5 equations)"),
        "{stdout}"
    );
    assert!(stdout.contains("follows grip_a"), "{stdout}");
}

#[test]
fn invalid_model_renders_diagnostics_and_exits_one() {
    let out = check("bad/many_errors.toml");
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("many_errors.toml:9:8"), "{stderr}");
    assert!(
        stderr.contains("is not a valid robot: 4 errors, 2 warnings"),
        "{stderr}"
    );
    assert!(stderr.contains("help: did you mean `upper`?"), "{stderr}");
}

#[test]
fn missing_file_exits_one() {
    let out = check("good/no_such_robot.toml");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read"));
}

#[test]
fn usage_errors_exit_two() {
    assert_eq!(sdem(&["check"]).status.code(), Some(2));
    assert_eq!(sdem(&["frobnicate"]).status.code(), Some(2));
}
