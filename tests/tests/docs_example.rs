//! The example in docs/robot-toml.md is a valid robot with the shape the text describes.

use sdem_dynamics::model;

#[test]
fn the_documented_example_loads() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/robot-toml.md");
    let doc = std::fs::read_to_string(path).expect("docs/robot-toml.md");
    let start = doc.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let end = start + doc[start..].find("```").expect("end of the block");
    let loaded = match model::from_toml_str("robot-toml.md", &doc[start..end]) {
        Ok(loaded) => loaded,
        Err(d) => panic!("the documented example is rejected:\n{d}"),
    };
    let robot = loaded.robot;
    assert!(loaded.warnings.items.is_empty(), "{}", loaded.warnings);
    assert_eq!(robot.name, "planar_2r");
    assert_eq!(robot.dof(), 2);
    // "tool" is merged into "fore" and survives as a frame next to "tcp".
    assert_eq!(robot.bodies.len(), 3);
    let tcp = &robot.frames[robot.frame("tcp").expect("tcp")];
    assert!((tcp.transform.translation.x - 0.45).abs() < 1e-15);
    assert!(robot.frame("tool").is_some());
}
