//! The build.rs entry point: files land in the output directory with an
//! `@generated` first line, are not rewritten when unchanged, and a bad
//! description comes back as an error whose `Display` is the rendered diagnostic.

use std::path::PathBuf;

use sdem_codegen::backend::Target;
use sdem_codegen::{BuildError, Builder};
use sdem_dynamics::model::{self, RenderOptions};

const PENDULUM: &str = r#"
name = "pendulum"
[[link]]
name = "base"
[[link]]
name = "bob"
mass = 1.0
com = [0.0, 0.0, -0.5]
[[joint]]
name = "pivot"
type = "revolute"
parent = "base"
child = "bob"
axis = [1, 0, 0]
"#;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-builder-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn writes_generated_files_once() {
    let dir = scratch("ok");
    let path = dir.join("pendulum.toml");
    std::fs::write(&path, PENDULUM).unwrap();
    let out = dir.join("out");
    let mut builder = Builder::new();
    builder.out_dir(&out).cargo_metadata(false);
    let files = builder.compile(&path).unwrap();
    assert_eq!(files, vec![out.join("pendulum.rs")]);
    let text = std::fs::read_to_string(&files[0]).unwrap();
    assert!(text.starts_with("// @generated"));
    assert!(text.contains("pub const DOF: usize = 1;"));
    assert!(text.contains("pub fn gravity(q: &[f64; DOF], g: &mut [f64; DOF])"));
    let before = std::fs::metadata(&files[0]).unwrap().modified().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    builder.compile(&path).unwrap();
    let after = std::fs::metadata(&files[0]).unwrap().modified().unwrap();
    assert_eq!(before, after, "an unchanged file was rewritten");

    let c = builder
        .target(Target::C)
        .file_name("pend")
        .functions(["gravity"])
        .compile(&path)
        .unwrap();
    assert_eq!(c, vec![out.join("pend.h"), out.join("pend.c")]);
    let source = std::fs::read_to_string(&c[1]).unwrap();
    assert!(source.starts_with("/* @generated"));
    assert!(source.contains("pend_gravity") && !source.contains("pend_mass_matrix"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_description_displays_its_diagnostic() {
    let dir = scratch("bad");
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        PENDULUM.replace("parent = \"base\"", "parent = \"nowhere\""),
    )
    .unwrap();
    let err = Builder::new()
        .out_dir(dir.join("out"))
        .cargo_metadata(false)
        .compile(&path)
        .unwrap_err();
    assert!(matches!(err, BuildError::Description(_)));
    let want = model::load(&path)
        .unwrap_err()
        .render(RenderOptions::default());
    assert_eq!(err.to_string(), want);
    assert!(
        want.contains("nowhere") && want.contains("bad.toml"),
        "{want}"
    );
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `builder` on `path`, returning the result and the cargo directives it wrote.
fn directives(
    builder: &Builder,
    path: &std::path::Path,
) -> (Result<Vec<PathBuf>, BuildError>, String) {
    let mut metadata = Vec::new();
    let result = builder.compile_with_metadata(path, &mut metadata);
    (result, String::from_utf8(metadata).unwrap())
}

#[test]
fn declares_the_description_to_cargo_and_regenerates_when_it_changes() {
    let dir = scratch("rerun");
    let path = dir.join("pendulum.toml");
    std::fs::write(&path, PENDULUM).unwrap();
    let mut builder = Builder::new();
    builder.out_dir(dir.join("out"));
    let (files, printed) = directives(&builder, &path);
    let files = files.unwrap();
    // The only input is the description; no SDEM_* variable is read, so no
    // rerun-if-env-changed (OUT_DIR is cargo's own).
    assert_eq!(
        printed,
        format!("cargo:rerun-if-changed={}\n", path.display())
    );
    let first = std::fs::read_to_string(&files[0]).unwrap();
    let stamp = std::fs::metadata(&files[0]).unwrap().modified().unwrap();
    // An unchanged second run leaves the file (and its mtime) alone.
    std::thread::sleep(std::time::Duration::from_millis(20));
    let (again, printed_again) = directives(&builder, &path);
    assert_eq!(again.unwrap(), files);
    assert_eq!(printed_again, printed);
    assert_eq!(
        std::fs::metadata(&files[0]).unwrap().modified().unwrap(),
        stamp
    );
    // Touching the description (here: a heavier bob) regenerates.
    std::fs::write(&path, PENDULUM.replace("mass = 1.0", "mass = 2.0")).unwrap();
    directives(&builder, &path).0.unwrap();
    let second = std::fs::read_to_string(&files[0]).unwrap();
    assert_ne!(first, second, "a changed description gave the same code");
    assert_ne!(
        std::fs::metadata(&files[0]).unwrap().modified().unwrap(),
        stamp
    );
    // Quiet when asked.
    builder.cargo_metadata(false);
    assert_eq!(directives(&builder, &path).1, "");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_invalid_description_still_declares_itself_and_names_file_line_and_field() {
    let dir = scratch("invalid");
    let path = dir.join("robot.toml");
    std::fs::write(&path, PENDULUM.replace("mass = 1.0", "mass = -1.0")).unwrap();
    let mut builder = Builder::new();
    builder.out_dir(dir.join("out"));
    let (result, printed) = directives(&builder, &path);
    // Declared even though it failed, so fixing the file reruns the build script.
    assert_eq!(
        printed,
        format!("cargo:rerun-if-changed={}\n", path.display())
    );
    let shown = result.unwrap_err().to_string();
    let line = PENDULUM.lines().position(|l| l == "mass = 1.0").unwrap() + 1;
    assert!(shown.contains("robot.toml"), "{shown}");
    assert!(
        shown.contains(&format!(":{line}:")),
        "no line {line}: {shown}"
    );
    assert!(shown.contains("mass"), "{shown}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_model_impl_of_a_closed_chain_needs_its_loop_functions() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/fourbar.toml");
    let dir = scratch("loops");
    let err = Builder::new()
        .out_dir(&dir)
        .cargo_metadata(false)
        .model_impl(true)
        .functions(["mass_matrix"])
        .compile(&path)
        .unwrap_err();
    assert!(
        matches!(err, BuildError::ModelImplNeedsLoops { .. }),
        "{err}"
    );
    assert!(!dir.join("fourbar.rs").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A floating-base robot over the Lagrange–Euler budget gets its dynamics by the
/// recursions (the floating functions, the Euler-coordinate ones, the regressor)
/// by default; nothing is left out, so no cargo warning is printed.
#[test]
fn a_large_floating_robot_gets_its_recursive_functions_by_default() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/humanoid.toml");
    let out = scratch("humanoid");
    let mut builder = Builder::new();
    builder.out_dir(&out);
    let (result, metadata) = directives(&builder, &path);
    let files = result.unwrap();
    let text = std::fs::read_to_string(&files[0]).unwrap();
    for f in [
        "inverse_dynamics",
        "forward_dynamics",
        "floating_inverse_dynamics",
        "floating_mass_matrix",
        "floating_bias",
        "floating_forward_dynamics",
    ] {
        assert!(text.contains(&format!("pub fn {f}(")), "{f} missing");
    }
    assert!(text.contains("pub fn regressor("));
    assert!(!metadata.contains("cargo:warning="), "{metadata}");
}
