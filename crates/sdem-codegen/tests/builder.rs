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
