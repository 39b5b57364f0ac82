//! Shared helpers: loading the example robots and their assembled configurations.

use std::path::PathBuf;

use sdem_dynamics::Robot;

/// The path of `examples/<name>`.
pub fn example_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// Loads `examples/<name>`.
pub fn example(name: &str) -> Robot {
    sdem_dynamics::model::load(example_path(name))
        .unwrap_or_else(|d| panic!("{name} loads: {}", d.items.len()))
}

/// The configuration in the example's `# assembled: q = [...]` comment.
#[allow(dead_code)]
pub fn assembled(name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(example_path(name)).unwrap();
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("# assembled: q = "))
        .unwrap_or_else(|| panic!("{name} has an assembled configuration"));
    line.trim()
        .trim_start_matches('[')
        .trim_end_matches(']')
        .split(',')
        .map(|v| v.trim().parse().unwrap())
        .collect()
}
