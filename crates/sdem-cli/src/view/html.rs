//! The scene as one self-contained HTML page: no network access, no external
//! script; the model and the page's script are embedded.
//!
//! The page holds the model as JSON (`<script type="application/json"
//! id="sdem-model">`): for every joint its kind, parent and child body, fixed
//! origin and post transforms (4×4, row-major), axis, and how its coordinate follows
//! from the independent coordinates (`offset + gain·q[column]`, from sdem's coupling
//! resolution); the bodies' masses and centres of mass; the named frames; the loop
//! closures; the slider ranges (joint limits, else ±π rad or ±1 m, widened to hold
//! the exported configuration); the exported configuration; and the optimised
//! `gravity` and `mass_matrix` programs as data ([`super::dynamics::program_json`]).
//!
//! Its script (`page.js`, embedded verbatim) recomputes the forward kinematics from
//! that model whenever a slider moves, draws the robot on a canvas that rotates when
//! dragged, and evaluates sdem's gravity and mass-matrix programs at the sliders'
//! configuration: the gravity torques and cond M shown are always those of the
//! configuration drawn (cond M from the page's Jacobi eigenvalues). At load it
//! evaluates both at the exported configuration and prints how far they are from
//! sdem's own evaluation there.
//!
//! The script exposes `window.sdemView`: `joints()`, `frames()`,
//! `setJoint(name, value)` (moves the slider and dispatches an `input` event, the
//! path a user's drag takes), `configuration()`, `endEffector(frame)` (world
//! position as last drawn), `frameRotation(frame)` (row-major), `screenPosition(frame)`, `gravity()`,
//! `conditionNumber()`, `rotate(yaw, pitch)`, `camera()` (yaw, pitch) and
//! `drag(dx, dy)` (pointer events on the canvas, as a mouse drag sends them). A URL
//! fragment `#test=j1:0.3,j2:-0.7&frame=flange` makes the page move those sliders
//! through the hook and write the results, one `key values…` line each, into
//! `<pre id="sdem-test-result">` (`status`, `q`, `frame`, `position`, `screen`,
//! `gravity`, `cond`, and `at:FRAME x y z` and `rotation:FRAME` for every frame); with `&drag=dx,dy` it
//! then drags the drawing and adds `camera`, `dragged-position` and `dragged-screen`.

use std::fmt::Write;

use sdem_dynamics::{JointKind, LoopKind, Robot, Transform};
use sdem_num::Oracle;

use super::dynamics::{program_json, Dynamics};
use super::json;
use super::scene::Scene;
use super::svg::escape;
use super::Result;

/// The page's script.
const SCRIPT: &str = include_str!("page.js");

fn matrix(t: &Transform) -> String {
    let m = t.to_matrix();
    json::numbers((0..16).map(|k| m[(k / 4, k % 4)]))
}

/// The model the page's script reads, as JSON.
pub fn model_json(robot: &Robot, scene: &Scene, dynamics: &Dynamics) -> Result<String> {
    let oracle = Oracle::new(robot)?;
    let gains = oracle.coupling_matrix();
    let offsets = oracle.expand_positions(&vec![0.0; robot.dof()])?;
    let mut out = String::from("{");
    let _ = write!(
        out,
        "\"robot\":{},\"gravity\":{},",
        json::string(&robot.name),
        json::numbers(robot.gravity.iter().copied())
    );
    let bodies: Vec<String> = robot
        .bodies
        .iter()
        .map(|b| {
            format!(
                "{{\"name\":{},\"mass\":{},\"com\":{}}}",
                json::string(&b.name),
                json::number(b.inertia.mass),
                json::numbers(b.inertia.com.iter().copied())
            )
        })
        .collect();
    let _ = write!(out, "\"bodies\":[{}],", bodies.join(","));
    let joints: Vec<String> = robot
        .joints
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let column = (0..gains.ncols()).find(|&c| gains[(k, c)] != 0.0);
            format!(
                "{{\"name\":{},\"type\":\"{}\",\"parent\":{},\"child\":{},\"origin\":{},\"axis\":{},\"post\":{},\"column\":{},\"gain\":{},\"offset\":{}}}",
                json::string(&j.name),
                kind(j.kind),
                j.parent,
                j.child,
                matrix(&j.origin),
                json::numbers(j.axis.iter().copied()),
                matrix(&j.post),
                column.map_or(-1, |c| c as i64),
                json::number(column.map_or(0.0, |c| gains[(k, c)])),
                json::number(offsets[k])
            )
        })
        .collect();
    let _ = write!(out, "\"joints\":[{}],", joints.join(","));
    let coordinates: Vec<String> = robot
        .independent_joints()
        .iter()
        .zip(&scene.q)
        .map(|(&j, &x)| {
            let joint = &robot.joints[j];
            let span = match joint.kind {
                JointKind::Revolute => std::f64::consts::PI,
                JointKind::Prismatic => 1.0,
            };
            let lower = joint.limits.lower.unwrap_or(-span).min(x);
            let upper = joint.limits.upper.unwrap_or(span).max(x);
            format!(
                "{{\"name\":{},\"type\":\"{}\",\"lower\":{},\"upper\":{}}}",
                json::string(&joint.name),
                kind(joint.kind),
                json::number(lower),
                json::number(upper)
            )
        })
        .collect();
    let _ = write!(out, "\"coordinates\":[{}],", coordinates.join(","));
    let frames: Vec<String> = robot
        .frames
        .iter()
        .map(|f| {
            format!(
                "{{\"name\":{},\"body\":{},\"transform\":{}}}",
                json::string(&f.name),
                f.body,
                matrix(&f.transform)
            )
        })
        .collect();
    let _ = write!(out, "\"frames\":[{}],", frames.join(","));
    let loops: Vec<String> = robot
        .loops
        .iter()
        .map(|l| {
            let kind = match l.kind {
                LoopKind::Point => "point",
                LoopKind::Revolute => "revolute",
                LoopKind::Weld => "weld",
            };
            format!(
                "{{\"name\":{},\"kind\":\"{kind}\",\"a\":{},\"b\":{}}}",
                json::string(&l.name),
                l.frame_a,
                l.frame_b
            )
        })
        .collect();
    let _ = write!(out, "\"loops\":[{}],", loops.join(","));
    let _ = write!(
        out,
        "\"q\":{},\"programs\":{{\"gravity\":{},\"massMatrix\":{}}},\"exported\":{{\"gravity\":{},\"cond\":{}}}}}",
        json::numbers(scene.q.iter().copied()),
        program_json(&dynamics.gravity),
        program_json(&dynamics.mass_matrix),
        json::numbers(dynamics.gravity_at_q.iter().copied()),
        json::number(dynamics.condition_at_q)
    );
    Ok(out)
}

fn kind(k: JointKind) -> &'static str {
    match k {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
    }
}

const STYLE: &str = "\
body { font-family: sans-serif; margin: 12px; color: #222; }
h1 { font-size: 18px; margin: 0 0 8px 0; }
main { display: flex; gap: 16px; align-items: flex-start; }
canvas { border: 1px solid #ccc; cursor: grab; touch-action: none; }
aside { min-width: 340px; }
.slider { display: grid; grid-template-columns: 90px 1fr 90px; align-items: center; gap: 6px; }
table { border-collapse: collapse; margin-top: 6px; }
th, td { text-align: left; padding: 1px 10px 1px 0; font-variant-numeric: tabular-nums; }
.note { color: #555; font-size: 12px; max-width: 420px; }
#sdem-test-result { font-size: 11px; white-space: pre-wrap; word-break: break-all; max-width: 400px; }
";

/// The page for `scene` (of `robot`), with `dynamics` derived for the same robot at
/// the scene's configuration.
pub fn render(robot: &Robot, scene: &Scene, dynamics: &Dynamics) -> Result<String> {
    let model = model_json(robot, scene, dynamics)?;
    let name = escape(&robot.name);
    let loops_note = if robot.loops.is_empty() {
        ""
    } else {
        " The robot has loop closures: these are the open tree's gravity torques and mass \
         matrix (loops cut), drawn with the loops' frames joined by dashed lines; the \
         sliders do not keep the loops closed."
    };
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>
<html lang=\"en\">
<head>
<meta charset=\"utf-8\">
<title>{name} — sdem view</title>
<style>
{STYLE}</style>
</head>
<body>
<h1>{name}</h1>
<main>
<canvas id=\"sdem-canvas\" width=\"760\" height=\"600\"></canvas>
<aside>
<div id=\"sdem-sliders\"></div>
<h2 style=\"font-size:14px\">Gravity torques g(q)</h2>
<table id=\"sdem-gravity\"></table>
<p>cond M(q) = <span id=\"sdem-cond\"></span></p>
<p class=\"note\">For the configuration drawn: sdem's generated gravity and mass-matrix \
programs (the arithmetic of <code>sdem build</code> at -O2), evaluated in this page; \
cond M is the ratio of M's largest to smallest eigenvalue. Units: N·m (revolute), N \
(prismatic).{loops_note}</p>
<p class=\"note\" id=\"sdem-check\"></p>
<p class=\"note\">Drag the drawing to rotate it. Links black, joint axes orange (ring: \
revolute, double bar: prismatic), frames as red/green/blue triads, centres of mass green \
(area proportional to mass), loop closures dashed.</p>
<pre id=\"sdem-test-result\"></pre>
</aside>
</main>
<script type=\"application/json\" id=\"sdem-model\">{model}</script>
<script>
{SCRIPT}</script>
</body>
</html>
"
    );
    Ok(out)
}
