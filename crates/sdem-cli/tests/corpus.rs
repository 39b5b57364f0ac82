//! The public corpus: every URDF of PyPI's `example-robot-data` that Pinocchio
//! loads is accepted by `sdem check`, builds with the defaults, and agrees with
//! Pinocchio on τ, M, g and one frame's pose (`tests/corpus/corpus.py`), except
//! the robots listed with their reasons in `tests/corpus/known-failures.txt`.
//!
//! The Python environment with `pin` and `example-robot-data` is made by
//! `.ci/run` (pinned versions) at `target/corpus-venv`; `SDEM_CORPUS_PYTHON`
//! names another interpreter. Without one the test skips with a printed
//! reason, except under `CI=true`, where it fails.

use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The interpreter to run the comparison with, or why there is none.
fn python() -> Result<PathBuf, String> {
    let candidate = match std::env::var_os("SDEM_CORPUS_PYTHON") {
        Some(p) => PathBuf::from(p),
        None => workspace().join("target/corpus-venv/bin/python"),
    };
    if !candidate.exists() {
        return Err(format!(
            "no Python environment at {} (set SDEM_CORPUS_PYTHON, or let .ci/run make it)",
            candidate.display()
        ));
    }
    let probe = Command::new(&candidate)
        .args([
            "-c",
            "import glob, sysconfig, pinocchio; p = sysconfig.get_paths()['purelib']; \
             assert glob.glob(p + '/cmeel.prefix/share/example-robot-data/robots')",
        ])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", candidate.display()))?;
    if !probe.status.success() {
        return Err(format!(
            "{} lacks pin or example-robot-data: {}",
            candidate.display(),
            String::from_utf8_lossy(&probe.stderr).trim()
        ));
    }
    Ok(candidate)
}

#[test]
fn every_corpus_urdf_that_pinocchio_loads_agrees_with_it() {
    let python = match python() {
        Ok(p) => p,
        Err(why) => {
            if std::env::var("CI").as_deref() == Ok("true") {
                panic!("the corpus test must run under CI: {why}");
            }
            eprintln!("skipping the corpus test: {why}");
            return;
        }
    };
    let script = workspace().join("tests/corpus/corpus.py");
    let output = Command::new(python)
        .arg(&script)
        .arg("--sdem")
        .arg(env!("CARGO_BIN_EXE_sdem"))
        .arg("--known-failures")
        .arg(workspace().join("tests/corpus/known-failures.txt"))
        .args(["--timeout", "30"])
        .output()
        .expect("run the corpus script");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let failures: Vec<&str> = stdout.lines().filter(|l| l.starts_with("FAIL")).collect();
    assert!(
        output.status.success(),
        "corpus comparison failed ({} robots):\n{}\n{stderr}",
        failures.len(),
        failures.join("\n")
    );
}
