//! URDF → robot.toml → Robot gives the same robot as URDF → Robot.

use std::path::{Path, PathBuf};

use sdem_dynamics::model::{self, toml_writer, urdf};
use sdem_dynamics::{Robot, Transform};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12
}

fn same_transform(a: &Transform, b: &Transform) -> bool {
    (a.rotation - b.rotation).abs().max() <= 1e-12
        && (a.translation - b.translation).abs().max() <= 1e-12
}

/// Asserts that two robots agree, numbers within 1e-12.
fn assert_same(a: &Robot, b: &Robot, what: &str) {
    assert_eq!(a.name, b.name, "{what}: name");
    assert_eq!(a.base, b.base, "{what}: base");
    assert!(
        (a.gravity - b.gravity).abs().max() <= 1e-12,
        "{what}: gravity"
    );
    assert_eq!(a.bodies.len(), b.bodies.len(), "{what}: bodies");
    for (x, y) in a.bodies.iter().zip(&b.bodies) {
        assert_eq!(x.name, y.name, "{what}: body names");
        let (i, j) = (&x.inertia, &y.inertia);
        assert!(close(i.mass, j.mass), "{what}: mass of {}", x.name);
        assert!(
            (i.com - j.com).abs().max() <= 1e-12,
            "{what}: COM of {}",
            x.name
        );
        assert!(
            (i.inertia_com - j.inertia_com).abs().max() <= 1e-12,
            "{what}: inertia of {}",
            x.name
        );
    }
    assert_eq!(a.joints.len(), b.joints.len(), "{what}: joints");
    for (x, y) in a.joints.iter().zip(&b.joints) {
        assert_eq!(
            (&x.name, x.kind, x.parent, x.child, x.actuated),
            (&y.name, y.kind, y.parent, y.child, y.actuated),
            "{what}: joint"
        );
        assert!(
            same_transform(&x.origin, &y.origin),
            "{what}: origin of {}",
            x.name
        );
        assert!(
            same_transform(&x.post, &y.post),
            "{what}: post of {}",
            x.name
        );
        assert!(
            (x.axis - y.axis).abs().max() <= 1e-12,
            "{what}: axis of {}",
            x.name
        );
        assert_eq!(x.limits, y.limits, "{what}: limits of {}", x.name);
    }
    assert_eq!(a.frames.len(), b.frames.len(), "{what}: frames");
    for (x, y) in a.frames.iter().zip(&b.frames) {
        assert_eq!((&x.name, x.body), (&y.name, y.body), "{what}: frame");
        assert!(
            same_transform(&x.transform, &y.transform),
            "{what}: frame {}",
            x.name
        );
    }
    assert_eq!(a.couplings, b.couplings, "{what}: couplings");
    assert_eq!(a.loops, b.loops, "{what}: loops");
}

fn round_trip(path: &Path) {
    let text = std::fs::read_to_string(path).expect("readable");
    let what = path.display().to_string();
    let direct = match urdf::from_str(&what, &text) {
        Ok(loaded) => loaded.robot,
        Err(d) => panic!("{what} rejected:\n{d}"),
    };
    let description = urdf::read(&text).description.expect("a description");
    let toml = toml_writer::write(&description, Some("in.urdf"));
    let via_toml = match model::from_toml_str("out.toml", &toml) {
        Ok(loaded) => loaded.robot,
        Err(d) => panic!("the written robot.toml of {what} is rejected:\n{d}\n{toml}"),
    };
    assert_same(&direct, &via_toml, &what);
    // Deterministic: writing again gives the same text.
    assert_eq!(toml, toml_writer::write(&description, Some("in.urdf")));
}

#[test]
fn urdf_through_toml_is_the_same_robot() {
    round_trip(&root().join("in/good/urdf_features.urdf"));
    round_trip(&root().join("../examples/arm7.urdf"));
}

#[test]
fn the_feature_urdf_has_the_expected_shape() {
    let text = std::fs::read_to_string(root().join("in/good/urdf_features.urdf")).unwrap();
    let loaded = urdf::from_str("urdf_features.urdf", &text).expect("valid");
    let robot = loaded.robot;
    // shoulder 1 + elbow 1 + slide 1 + fingers 2 + planar 3 + floating 6 = 14 joints,
    // one of them a mimic follower.
    assert_eq!(robot.joints.len(), 14);
    assert_eq!(robot.dof(), 13);
    // `base-link` and `mount` merged into the root; their names survive as frames.
    assert!(robot.frame("base-link").is_some() && robot.frame("mount").is_some());
    assert_eq!(robot.bodies[0].name, "world");
    assert!(close(robot.bodies[0].inertia.mass, 6.0));
    // Names are kept as written (`base-link`): no renaming, so no name warning.
    let warnings = loaded.warnings.to_string();
    assert!(!warnings.contains("renamed"), "{warnings}");
}
