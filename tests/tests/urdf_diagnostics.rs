//! Snapshot tests of the URDF diagnostics, with the conventions of the robot.toml
//! corpus: every `tests/in/bad/<name>.urdf` must be rejected, and its rendered
//! diagnostics (no colour, 100 columns) must equal `tests/out/diagnostics/<name>.txt`.
//! `SDEM_BLESS=1 cargo test -p sdem-tests --test urdf_diagnostics` rewrites them.

use std::fs;
use std::path::{Path, PathBuf};

use sdem_dynamics::model::{urdf, RenderOptions};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn bad_inputs() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = fs::read_dir(root().join("in/bad"))
        .expect("input directory")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
        .collect();
    paths.sort();
    paths
}

fn render(path: &Path) -> Result<String, String> {
    let text = fs::read_to_string(path).expect("readable input");
    let name = path.file_name().expect("file name").to_string_lossy();
    let options = RenderOptions {
        color: false,
        width: 100,
    };
    match urdf::from_str(&name, &text) {
        Ok(loaded) => Err(format!(
            "accepted, warnings:\n{}",
            loaded.warnings.render(options)
        )),
        Err(diagnostics) => Ok(diagnostics.render(options)),
    }
}

#[test]
fn bad_urdf_inputs_match_their_snapshots() {
    let bless = std::env::var("SDEM_BLESS").is_ok_and(|v| v == "1");
    let bad = bad_inputs();
    assert!(bad.len() >= 6, "only {} bad URDF inputs", bad.len());
    let mut failures = Vec::new();
    for path in &bad {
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
        let snapshot = root().join("out/diagnostics").join(format!("{stem}.txt"));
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
