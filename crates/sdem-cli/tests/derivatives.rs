//! The derivative functions (`inverse_dynamics_derivatives`,
//! `forward_dynamics_derivatives`, `jacobian_dot_FRAME`) against central finite
//! differences of the numeric reference
//! (step `h = 1e-6 · max(1, |x|)`, see `sdem_cli::verify::FD_STEP`), at 200 random
//! states per example robot, relative error at most 1e-6 (of `max(1, |reference|∞)`):
//! in process for every example of at most 7 coordinates (the 7-joint arm by the
//! recursive route), and as compiled generated C
//! for the PUMA 560 (the 7-joint arm's Lagrange–Euler derivatives make about 5 MB of
//! C, too slow to compile in the suite). `human15` (15 coordinates) is left out to
//! keep the suite fast.

mod common;
use common::{example, sdem, text};

const FUNCTIONS: &str = "inverse_dynamics_derivatives,forward_dynamics_derivatives,jacobian_dot";

fn verify(robot: &str, extra: &[&str]) -> String {
    let path = example(robot);
    let mut args = vec![
        "verify",
        path.to_str().unwrap(),
        "--functions",
        FUNCTIONS,
        "--states",
        "200",
        "--tol",
        "1e-6",
    ];
    args.extend_from_slice(extra);
    let out = sdem(&args);
    let t = text(&out);
    assert!(out.status.success(), "{robot}: {t}");
    assert!(t.contains("all functions agree with the reference"), "{t}");
    for f in [
        "inverse_dynamics_derivatives",
        "forward_dynamics_derivatives",
        "jacobian_dot_",
    ] {
        assert!(t.contains(f), "{f}: {t}");
    }
    t
}

#[test]
fn derivatives_match_finite_differences_of_the_reference() {
    // The 7-joint arm by the recursive route alone: its Lagrange–Euler derivatives
    // take minutes to optimise in a debug build (the routes are compared on
    // smaller arms in tests/tests/dynamics_derivatives.rs).
    verify("arm7.urdf", &["--method", "ne"]);
    for robot in [
        "puma560.toml",
        "scara.toml",
        "stanford.toml",
        "fourbar.toml",
        "slider_crank.toml",
        "delta.toml",
    ] {
        verify(robot, &[]);
    }
}

#[test]
fn generated_c_derivatives_match_finite_differences() {
    let robot = "puma560.toml";
    let dir = std::env::temp_dir().join(format!(
        "sdem-derivatives-test-{}-{robot}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = example(robot);
    let out = sdem(&[
        "build",
        path.to_str().unwrap(),
        "--functions",
        FUNCTIONS,
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let t = verify(robot, &["--generated", dir.to_str().unwrap()]);
    assert!(t.contains("generated C in"), "{t}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A frame `dot_x` beside a frame `x`: `jacobian_dot_x` would name two functions
/// (the Jacobian of `dot_x`, the Jacobian derivative of `x`). Selecting the name,
/// or both groups, is refused with a message naming both frames; the default
/// selection (no derivative functions) still builds.
#[test]
fn a_frame_named_dot_x_beside_x_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("sdem-dot-clash-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let robot = dir.join("clash.toml");
    std::fs::write(
        &robot,
        r#"name = "clash"
gravity = [0.0, -9.81, 0.0]

[[link]]
name = "base"

[[link]]
name = "arm"
mass = 1.0
com = [0.25, 0.0, 0.0]
inertia = { ixx = 0.001, iyy = 0.02, izz = 0.02 }

[[joint]]
name = "shoulder"
type = "revolute"
parent = "base"
child = "arm"
axis = [0, 0, 1]

[[frame]]
name = "x"
link = "arm"
xyz = [0.5, 0.0, 0.0]

[[frame]]
name = "dot_x"
link = "arm"
xyz = [0.2, 0.0, 0.0]
"#,
    )
    .unwrap();
    let path = robot.to_str().unwrap();
    let out_dir = dir.join("out");
    let out = out_dir.to_str().unwrap();
    for functions in ["jacobian_dot_x", "jacobian,jacobian_dot"] {
        let o = sdem(&["build", path, "--functions", functions, "-o", out]);
        let t = text(&o);
        assert!(!o.status.success(), "{functions}: {t}");
        assert!(
            t.contains(
                "two functions would be named \"jacobian_dot_x\": the Jacobian of frame \
                 \"dot_x\" and the Jacobian time derivative of frame \"x\"; rename one of \
                 the frames"
            ),
            "{functions}: {t}"
        );
    }
    let o = sdem(&["build", path, "-o", out]);
    assert!(o.status.success(), "{}", text(&o));
    let o = sdem(&[
        "build",
        path,
        "--functions",
        "jacobian_dot_dot_x",
        "-o",
        out,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let _ = std::fs::remove_dir_all(&dir);
}
