//! Snapshot tests of the robot.toml and URDF diagnostics.
//!
//! Every `tests/in/bad/<name>.toml` and `tests/in/bad/<name>.urdf` must be rejected, and its rendered diagnostics
//! (no colour, 100 columns) must equal `tests/out/diagnostics/<name>.txt`. Every
//! `tests/in/warn/<name>.{toml,urdf}` must be accepted with warnings (or notes),
//! rendered the same way into the same place. Every `tests/in/strict/<name>` must be
//! accepted by default and rejected when loaded strictly (snapshot
//! `strict_<name>.txt`), and every `tests/in/snap/<name>` loaded with
//! `snap_angles = 1e-4` must list its snapped angles (snapshot `snap_<name>.txt`).
//! `SDEM_BLESS=1 cargo test -p sdem-tests --test diagnostics` rewrites the snapshots.

use std::fs;
use std::path::{Path, PathBuf};

use sdem_dynamics::model::{self, urdf, LoadOptions, RenderOptions};

const OPTIONS: RenderOptions = RenderOptions {
    color: false,
    width: 100,
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn inputs(dir: &str, extension: &str) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = fs::read_dir(root().join(dir))
        .expect("input directory")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == extension))
        .collect();
    paths.sort();
    paths
}

/// The robot.toml and URDF inputs of a directory.
fn all_inputs(dir: &str) -> Vec<PathBuf> {
    let mut paths = inputs(dir, "toml");
    paths.extend(inputs(dir, "urdf"));
    paths
}

fn load_with(path: &Path, options: &LoadOptions) -> Result<model::Loaded, model::Diagnostics> {
    let text = fs::read_to_string(path).expect("readable input");
    let name = path.file_name().expect("file name").to_string_lossy();
    if path.extension().is_some_and(|e| e == "urdf") {
        urdf::from_str_with(&name, &text, options)
    } else {
        model::from_toml_str_with(&name, &text, options)
    }
}

fn load(path: &Path) -> Result<model::Loaded, model::Diagnostics> {
    load_with(path, &LoadOptions::default())
}

/// The rendered diagnostics of a rejected input (`Err` if it was accepted).
fn render_rejected(path: &Path) -> Result<String, String> {
    match load(path) {
        Ok(loaded) => Err(format!(
            "accepted, warnings:\n{}",
            loaded.warnings.render(OPTIONS)
        )),
        Err(diagnostics) => Ok(diagnostics.render(OPTIONS)),
    }
}

/// The rendered warnings of an accepted input (`Err` if rejected or without warnings).
fn render_accepted(path: &Path) -> Result<String, String> {
    match load(path) {
        Ok(loaded) if loaded.warnings.items.is_empty() => Err("accepted without warnings".into()),
        Ok(loaded) => Ok(loaded.warnings.render(OPTIONS)),
        Err(diagnostics) => Err(format!("rejected:\n{}", diagnostics.render(OPTIONS))),
    }
}

/// Rejected when strict, after being accepted with warnings by default.
fn render_strict(path: &Path) -> Result<String, String> {
    render_accepted(path)?;
    let strict = LoadOptions {
        strict: true,
        snap_angles: None,
    };
    match load_with(path, &strict) {
        Ok(_) => Err("accepted although strict".into()),
        Err(diagnostics) => Ok(diagnostics.render(OPTIONS)),
    }
}

/// The notes of a load that snaps angles within 1e-4 rad.
fn render_snapped(path: &Path) -> Result<String, String> {
    let snap = LoadOptions {
        strict: true,
        snap_angles: Some(1e-4),
    };
    match load_with(path, &snap) {
        Ok(loaded) if loaded.warnings.items.is_empty() => Err("nothing snapped".into()),
        Ok(loaded) => Ok(loaded.warnings.render(OPTIONS)),
        Err(diagnostics) => Err(format!("rejected:\n{}", diagnostics.render(OPTIONS))),
    }
}

fn compare_snapshots(paths: &[PathBuf], render: fn(&Path) -> Result<String, String>) {
    compare_named_snapshots(paths, "", render);
}

fn compare_named_snapshots(
    paths: &[PathBuf],
    prefix: &str,
    render: fn(&Path) -> Result<String, String>,
) {
    let bless = std::env::var("SDEM_BLESS").is_ok_and(|v| v == "1");
    let mut failures = Vec::new();
    for path in paths {
        let stem = path
            .file_stem()
            .expect("stem")
            .to_string_lossy()
            .to_string();
        let rendered = match render(path) {
            Ok(text) => text,
            Err(why) => {
                failures.push(format!("{stem}: {why}"));
                continue;
            }
        };
        let snapshot = root()
            .join("out/diagnostics")
            .join(format!("{prefix}{stem}.txt"));
        if bless {
            fs::write(&snapshot, &rendered).expect("writable snapshot");
            continue;
        }
        match fs::read_to_string(&snapshot) {
            Ok(expected) if expected == rendered => {}
            Ok(expected) => failures.push(format!(
                "{stem}: rendered diagnostics differ from {}\n--- expected\n{expected}\n--- got\n{rendered}",
                snapshot.display()
            )),
            Err(_) => failures.push(format!(
                "{stem}: no snapshot {} (run with SDEM_BLESS=1)",
                snapshot.display()
            )),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn bad_inputs_match_their_snapshots() {
    let bad = inputs("in/bad", "toml");
    assert!(
        bad.len() >= 25,
        "the corpus has only {} bad inputs",
        bad.len()
    );
    compare_snapshots(&bad, render_rejected);
}

#[test]
fn bad_urdf_inputs_match_their_snapshots() {
    let bad = inputs("in/bad", "urdf");
    assert!(bad.len() >= 6, "only {} bad URDF inputs", bad.len());
    compare_snapshots(&bad, render_rejected);
}

#[test]
fn warning_inputs_match_their_snapshots() {
    let warn = all_inputs("in/warn");
    assert!(warn.len() >= 10);
    compare_snapshots(&warn, render_accepted);
}

#[test]
fn strict_loading_rejects_what_has_warnings() {
    let strict = all_inputs("in/strict");
    assert!(strict.len() >= 2);
    compare_named_snapshots(&strict, "strict_", render_strict);
}

#[test]
fn snapped_angles_are_listed_with_their_change() {
    let snap = all_inputs("in/snap");
    assert!(snap.len() >= 2);
    compare_named_snapshots(&snap, "snap_", render_snapped);
}

#[test]
fn good_inputs_load() {
    for path in all_inputs("in/good") {
        if let Err(d) = model::load_with_warnings(&path) {
            panic!("{} was rejected:\n{d}", path.display());
        }
    }
}
