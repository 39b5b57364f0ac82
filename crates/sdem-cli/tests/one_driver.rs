//! One driver: every function `sdem eval` and `sdem verify` run is the program
//! `sdem build` writes (the same IR text), for a robot with joint friction,
//! couplings and loop closures, with `--friction` on every command.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod common;
use common::{sdem, text};

/// A fresh scratch directory for this test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-one-driver-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `tests/in/good/everything.toml` (couplings, two loops) with friction on `j1`.
fn robot_with_friction(dir: &Path) -> PathBuf {
    let source =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/in/good/everything.toml");
    let text = std::fs::read_to_string(source).unwrap();
    let at = text.find("child = \"l1\"\n").expect("joint j1") + "child = \"l1\"\n".len();
    let mut text = text;
    text.insert_str(at, "friction = { viscous = 0.4, coulomb = 0.2 }\n");
    let path = dir.join("everything.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The IR files in `dir`, by function name (`PREFIX.FUNCTION.ir` or `FUNCTION.ir`).
fn ir_files(dir: &Path) -> BTreeMap<String, String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let path = e.unwrap().path();
            let name = path.file_name()?.to_str()?.strip_suffix(".ir")?.to_string();
            let function = name.rsplit('.').next()?.to_string();
            Some((function, std::fs::read_to_string(&path).unwrap()))
        })
        .collect()
}

#[test]
fn eval_and_verify_run_the_programs_build_writes() {
    let dir = scratch("programs");
    let path = robot_with_friction(&dir);
    let robot = sdem_dynamics::model::load(&path).unwrap();
    assert!(!robot.couplings.is_empty() && !robot.loops.is_empty());
    assert!(!robot.friction_joints().is_empty());
    let p = path.to_str().unwrap();
    let built = dir.join("built");
    let derivatives = "inverse_dynamics_derivatives,forward_dynamics_derivatives,jacobian_dot";
    for functions in [None, Some(derivatives)] {
        let mut args = vec!["build", p, "--friction", "--emit", "ir", "-o"];
        args.push(built.to_str().unwrap());
        if let Some(f) = functions {
            args.extend(["--functions", f]);
        }
        let out = sdem(&args);
        assert!(out.status.success(), "{}", text(&out));
    }
    let build = ir_files(&built);
    assert!(build.contains_key("friction") && build.contains_key("loop_gamma"));
    assert!(build.contains_key("forward_dynamics_derivatives"));

    let checked = dir.join("verify");
    let out = sdem(&[
        "verify",
        p,
        "--friction",
        "--states",
        "5",
        "--emit-ir",
        checked.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let verify = ir_files(&checked);
    assert!(verify.len() > 10, "{verify:?}");
    for (function, ir) in &verify {
        assert_eq!(Some(ir), build.get(function), "verify's {function}");
    }

    let names: Vec<String> = robot
        .independent_joints()
        .iter()
        .map(|&j| robot.joints[j].name.clone())
        .collect();
    let header: Vec<String> = ["q", "qd", "qdd", "tau"]
        .iter()
        .flat_map(|a| names.iter().map(move |n| format!("{a}_{n}")))
        .collect();
    let row: Vec<String> = (0..header.len()).map(|k| format!("0.{}", k + 1)).collect();
    let states = dir.join("states.csv");
    std::fs::write(
        &states,
        format!("{}\n{}\n", header.join(","), row.join(",")),
    )
    .unwrap();
    for (function, ir) in &build {
        // Both spellings name the same function.
        let spelled = function.replace('_', "-");
        let evaluated = dir.join(format!("eval-{function}"));
        let out = sdem(&[
            "eval",
            p,
            "--function",
            if function.len() % 2 == 0 {
                function
            } else {
                &spelled
            },
            "--friction",
            "--states",
            states.to_str().unwrap(),
            "--emit-ir",
            evaluated.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{function}: {}", text(&out));
        let eval = ir_files(&evaluated);
        assert_eq!(eval.get(function), Some(ir), "eval's {function}");
    }
}

#[test]
fn a_misspelt_function_is_refused_before_deriving() {
    let dir = scratch("names");
    let path = robot_with_friction(&dir);
    let out = sdem(&[
        "build",
        path.to_str().unwrap(),
        "--functions",
        "inverse-dynamics,mass_matrix,inverse_dynamic",
        "-o",
        dir.join("out").to_str().unwrap(),
    ]);
    let t = text(&out);
    assert!(!out.status.success());
    assert!(t.contains("unknown function \"inverse_dynamic\""), "{t}");
    assert!(!t.contains("deriving"), "{t}");
}
