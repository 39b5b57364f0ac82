//! The scene as SVG: front, side, top and isometric views side by side, at one scale,
//! and the kinematic tree as a graph beside them.
//!
//! The output is deterministic: elements follow the robot's body, joint, frame and
//! loop order, and every coordinate is written with two decimals (pixels). Elements
//! carry what they mean, so the drawing can be checked without looking at pixels:
//!
//! | element | class | attributes |
//! | --- | --- | --- |
//! | each view | `view` | `data-view` (`front`, `side`, `top`, `iso`), `data-scale` (px per metre), `data-origin` (where the world origin lands, `x y`) |
//! | link | `link` (polyline) | `data-body`, `data-to` (the joint or frame it leads to) |
//! | joint | `joint revolute` / `joint prismatic` (group) | `data-name`; inside, `joint-origin` (circle at the origin), `axis` and `arrowhead` (the axis arrow), `revolute-glyph` (a ring) or `prismatic-glyph` (a double bar) |
//! | frame | `frame` (group) | `data-name`; lines `frame-x`, `frame-y`, `frame-z` (red, green, blue) |
//! | centre of mass | `com` (circle) | `data-body`, `data-mass`; the area is proportional to the mass |
//! | loop closure | `loop` (dashed line) | `data-name`, `data-kind` |
//! | label | `label` | `data-name` |
//! | scale bar | `scale-bar` (group) | `data-metres` |
//! | kinematic tree | `tree` (group) | bodies `tree-body`, joints `tree-joint` (with the kind), loops `tree-loop` |
//!
//! In each view a world point `p` lands at
//! `(ox + s·(p·right), oy − s·(p·up))`, with `(ox, oy)` its `data-origin`, `s` its
//! `data-scale` and `right`, `up` the view's axes ([`View`]).

use std::fmt::Write;

use nalgebra::{Vector2, Vector3};
use sdem_dynamics::{JointKind, LoopKind, Robot};

use super::scene::{JointGlyph, Scene};

/// One view: the world directions that point right and up on the page, and the one
/// that points at the viewer.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// The short name (`data-view`).
    pub name: &'static str,
    /// The title drawn above it.
    pub title: &'static str,
    /// World direction to the right on the page.
    pub right: Vector3<f64>,
    /// World direction up on the page.
    pub up: Vector3<f64>,
    /// World direction towards the viewer (`right × up`).
    pub toward: Vector3<f64>,
}

/// The four views, in drawing order: front (x–z, looking along +y), side (y–z,
/// looking along −x), top (x–y, looking along −z) and isometric (looking along
/// (−1, 1, −1)/√3, so that the front, the side and the top are all visible).
pub fn views() -> [View; 4] {
    let iso_toward = Vector3::new(1.0, -1.0, 1.0).normalize();
    let iso_up = (Vector3::z() - iso_toward * iso_toward.z).normalize();
    [
        View {
            name: "front",
            title: "front (x–z, looking along +y)",
            right: Vector3::x(),
            up: Vector3::z(),
            toward: -Vector3::y(),
        },
        View {
            name: "side",
            title: "side (y–z, looking along −x)",
            right: Vector3::y(),
            up: Vector3::z(),
            toward: Vector3::x(),
        },
        View {
            name: "top",
            title: "top (x–y, looking along −z)",
            right: Vector3::x(),
            up: Vector3::y(),
            toward: Vector3::z(),
        },
        View {
            name: "iso",
            title: "isometric",
            right: iso_up.cross(&iso_toward),
            up: iso_up,
            toward: iso_toward,
        },
    ]
}

/// Side of the square panel of one view, pixels.
pub const PANEL: f64 = 360.0;
/// Height of the caption line above the panels, pixels.
const CAPTION: f64 = 28.0;
/// Space for a view's title at the top of its panel, pixels.
const TITLE: f64 = 22.0;
/// Space for the scale bar at the bottom of a panel, pixels.
const FOOT: f64 = 26.0;
/// Free margin around the drawing inside a panel, pixels.
const PAD: f64 = 16.0;
/// Height of the legend line below the panels, pixels.
const LEGEND: f64 = 24.0;
/// Axis arrows, as a fraction of the scene's size.
pub const AXIS_LENGTH: f64 = 0.08;
/// Frame triads, as a fraction of the scene's size.
pub const TRIAD_LENGTH: f64 = 0.06;
/// Radius of the heaviest body's centre-of-mass dot, pixels.
pub const COM_RADIUS: f64 = 7.0;

/// A pixel coordinate: two decimals, no negative zero.
fn px(x: f64) -> String {
    let s = format!("{x:.2}");
    if s == "-0.00" {
        "0.00".to_string()
    } else {
        s
    }
}

/// A value in an attribute (metres, kilograms): up to six significant decimals.
fn value(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Text escaped for XML content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => out.push('?'),
            c => out.push(c),
        }
    }
    out
}

/// Where a view's world points land on the page.
struct Placement {
    view: View,
    scale: f64,
    /// Page position of the world origin.
    origin: Vector2<f64>,
}

impl Placement {
    fn at(&self, p: &Vector3<f64>) -> Vector2<f64> {
        Vector2::new(
            self.origin.x + self.scale * p.dot(&self.view.right),
            self.origin.y - self.scale * p.dot(&self.view.up),
        )
    }

    fn xy(&self, p: &Vector3<f64>) -> String {
        let a = self.at(p);
        format!("{},{}", px(a.x), px(a.y))
    }
}

/// The points that must fit in every panel: the scene and the tips of its glyphs.
fn extent_points(scene: &Scene) -> Vec<Vector3<f64>> {
    let size = scene.size();
    let mut points = scene.points();
    points.extend(
        scene
            .joints
            .iter()
            .map(|j| j.origin + j.axis * (AXIS_LENGTH * size)),
    );
    for f in &scene.frames {
        for c in 0..3 {
            points.push(f.origin + f.rotation.column(c) * (TRIAD_LENGTH * size));
        }
    }
    points
}

/// The common scale (px per metre) and each view's placement in its panel.
fn placements(scene: &Scene) -> Vec<Placement> {
    let points = extent_points(scene);
    let inner_w = PANEL - 2.0 * PAD;
    let inner_h = PANEL - TITLE - FOOT - 2.0 * PAD;
    let ranges: Vec<(View, [f64; 4])> = views()
        .into_iter()
        .map(|v| {
            let mut r = [
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ];
            for p in &points {
                let (x, y) = (p.dot(&v.right), p.dot(&v.up));
                r = [r[0].min(x), r[1].max(x), r[2].min(y), r[3].max(y)];
            }
            (v, r)
        })
        .collect();
    let floor = 1e-3 * scene.size();
    let scale = ranges
        .iter()
        .map(|(_, r)| (inner_w / (r[1] - r[0]).max(floor)).min(inner_h / (r[3] - r[2]).max(floor)))
        .fold(f64::INFINITY, f64::min);
    ranges
        .into_iter()
        .enumerate()
        .map(|(k, (view, r))| {
            let cx = k as f64 * PANEL + PANEL / 2.0;
            let cy = CAPTION + TITLE + PAD + inner_h / 2.0;
            let mid = Vector2::new((r[0] + r[1]) / 2.0, (r[2] + r[3]) / 2.0);
            Placement {
                view,
                scale,
                origin: Vector2::new(cx - scale * mid.x, cy + scale * mid.y),
            }
        })
        .collect()
}

/// A round length (1, 2 or 5 times a power of ten) of at most `metres`.
fn round_length(metres: f64) -> f64 {
    let p = 10f64.powf(metres.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|k| k * p)
        .find(|&l| l <= metres)
        .unwrap_or(p)
}

/// An arrow from `a` to `b` on the page (a line and a filled head), if it has length.
fn arrow(out: &mut String, a: Vector2<f64>, b: Vector2<f64>) {
    let d = b - a;
    let len = d.norm();
    if len < 1.0 {
        return;
    }
    let u = d / len;
    let n = Vector2::new(-u.y, u.x);
    let head = 6.0f64.min(len / 2.0);
    let base = b - u * head;
    let l = base + n * (head / 2.0);
    let r = base - n * (head / 2.0);
    let _ = writeln!(
        out,
        r#"<line class="axis" x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
        px(a.x),
        px(a.y),
        px(base.x),
        px(base.y)
    );
    let _ = writeln!(
        out,
        r#"<polygon class="arrowhead" points="{},{} {},{} {},{}"/>"#,
        px(b.x),
        px(b.y),
        px(l.x),
        px(l.y),
        px(r.x),
        px(r.y)
    );
}

fn kind_name(k: JointKind) -> &'static str {
    match k {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
    }
}

fn loop_kind_name(k: LoopKind) -> &'static str {
    match k {
        LoopKind::Point => "point",
        LoopKind::Revolute => "revolute",
        LoopKind::Weld => "weld",
    }
}

/// Labels at page positions, moved down a line while they would sit on an earlier one.
struct Labels {
    taken: Vec<Vector2<f64>>,
}

impl Labels {
    fn place(&mut self, at: Vector2<f64>) -> Vector2<f64> {
        let mut p = at + Vector2::new(7.0, -6.0);
        while self
            .taken
            .iter()
            .any(|t| (t.x - p.x).abs() < 24.0 && (t.y - p.y).abs() < 10.0)
        {
            p.y += 11.0;
        }
        self.taken.push(p);
        p
    }
}

/// One view's drawing.
fn draw_view(out: &mut String, scene: &Scene, place: &Placement, k: usize) {
    let size = scene.size();
    let x0 = k as f64 * PANEL;
    let _ = writeln!(
        out,
        r#"<g class="view" data-view="{}" data-scale="{}" data-origin="{} {}">"#,
        place.view.name,
        px(place.scale),
        px(place.origin.x),
        px(place.origin.y)
    );
    let _ = writeln!(
        out,
        r#"<rect class="panel" x="{}" y="{}" width="{}" height="{}"/>"#,
        px(x0 + 4.0),
        px(CAPTION),
        px(PANEL - 8.0),
        px(PANEL)
    );
    let _ = writeln!(
        out,
        r#"<text class="title" x="{}" y="{}">{}</text>"#,
        px(x0 + PANEL / 2.0),
        px(CAPTION + 16.0),
        escape(place.view.title)
    );
    // The base: a small triangle under the root's origin.
    let base = place.at(&scene.bodies[0].fixed_view::<3, 1>(0, 3).into_owned());
    let _ = writeln!(
        out,
        r#"<polygon class="base" points="{},{} {},{} {},{}"/>"#,
        px(base.x),
        px(base.y),
        px(base.x - 7.0),
        px(base.y + 10.0),
        px(base.x + 7.0),
        px(base.y + 10.0)
    );
    draw_bodies(out, scene, place);
    for j in &scene.joints {
        draw_joint(out, j, place, size);
    }
    for f in &scene.frames {
        let o = place.at(&f.origin);
        let _ = writeln!(out, r#"<g class="frame" data-name="{}">"#, escape(&f.name));
        for (c, axis) in ["x", "y", "z"].into_iter().enumerate() {
            let e = place.at(&(f.origin + f.rotation.column(c) * (TRIAD_LENGTH * size)));
            let _ = writeln!(
                out,
                r#"<line class="frame-{axis}" x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
                px(o.x),
                px(o.y),
                px(e.x),
                px(e.y)
            );
        }
        out.push_str("</g>\n");
    }
    let mut labels = Labels { taken: Vec::new() };
    for j in &scene.joints {
        let at = labels.place(place.at(&j.origin));
        let _ = writeln!(
            out,
            r#"<text class="label" data-name="{}" x="{}" y="{}">{}</text>"#,
            escape(&j.name),
            px(at.x),
            px(at.y),
            escape(&j.name)
        );
    }
    for f in &scene.frames {
        let at = labels.place(place.at(&f.origin));
        let _ = writeln!(
            out,
            r#"<text class="label frame-label" data-name="{}" x="{}" y="{}">{}</text>"#,
            escape(&f.name),
            px(at.x),
            px(at.y),
            escape(&f.name)
        );
    }
    // The scale bar: a round length of about a quarter of the panel.
    let metres = round_length(PANEL / 4.0 / place.scale);
    let (bx, by) = (x0 + PAD, CAPTION + PANEL - FOOT / 2.0);
    let _ = writeln!(
        out,
        r#"<g class="scale-bar" data-metres="{}"><line x1="{}" y1="{}" x2="{}" y2="{}"/><text x="{}" y="{}">{} m</text></g>"#,
        value(metres),
        px(bx),
        px(by),
        px(bx + metres * place.scale),
        px(by),
        px(bx + metres * place.scale + 6.0),
        px(by + 4.0),
        value(metres)
    );
    out.push_str("</g>\n");
}

/// The links, loop closures and centres of mass of one view.
fn draw_bodies(out: &mut String, scene: &Scene, place: &Placement) {
    for link in &scene.links {
        let points: Vec<String> = link.points.iter().map(|p| place.xy(p)).collect();
        let _ = writeln!(
            out,
            r#"<polyline class="link" data-body="{}" data-to="{}" points="{}"/>"#,
            escape(&link.body),
            escape(&link.to),
            points.join(" ")
        );
    }
    for l in &scene.loops {
        let (a, b) = (place.at(&l.a), place.at(&l.b));
        let _ = writeln!(
            out,
            r#"<line class="loop" data-name="{}" data-kind="{}" x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
            escape(&l.name),
            loop_kind_name(l.kind),
            px(a.x),
            px(a.y),
            px(b.x),
            px(b.y)
        );
    }
    let heaviest = scene.masses.iter().map(|m| m.mass).fold(0.0, f64::max);
    for m in &scene.masses {
        let c = place.at(&m.com);
        let _ = writeln!(
            out,
            r#"<circle class="com" data-body="{}" data-mass="{}" cx="{}" cy="{}" r="{}"/>"#,
            escape(&m.body),
            value(m.mass),
            px(c.x),
            px(c.y),
            px(COM_RADIUS * (m.mass / heaviest).sqrt())
        );
    }
}

/// One joint's glyph, axis arrow and origin.
fn draw_joint(out: &mut String, j: &JointGlyph, place: &Placement, size: f64) {
    let o = place.at(&j.origin);
    let tip = place.at(&(j.origin + j.axis * (AXIS_LENGTH * size)));
    let _ = writeln!(
        out,
        r#"<g class="joint {}" data-name="{}">"#,
        kind_name(j.kind),
        escape(&j.name)
    );
    let along = j.axis.dot(&place.view.toward);
    match j.kind {
        JointKind::Revolute => {
            let _ = writeln!(
                out,
                r#"<circle class="revolute-glyph" cx="{}" cy="{}" r="5.50"/>"#,
                px(o.x),
                px(o.y)
            );
        }
        JointKind::Prismatic => {
            let d = tip - o;
            let u = if d.norm() >= 1.0 {
                d / d.norm()
            } else {
                Vector2::new(1.0, 0.0)
            };
            let n = Vector2::new(-u.y, u.x);
            for s in [-2.5, 2.5] {
                let c = o + u * s;
                let (a, b) = (c + n * 6.0, c - n * 6.0);
                let _ = writeln!(
                    out,
                    r#"<line class="prismatic-glyph" x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
                    px(a.x),
                    px(a.y),
                    px(b.x),
                    px(b.y)
                );
            }
        }
    }
    // An axis along the line of sight: a dot if it points at the viewer, a cross
    // if away (the arrow would have no length).
    if (tip - o).norm() < 1.0 {
        if along > 0.0 {
            let _ = writeln!(
                out,
                r#"<circle class="axis-toward" cx="{}" cy="{}" r="1.50"/>"#,
                px(o.x),
                px(o.y)
            );
        } else {
            let _ = writeln!(
                out,
                r#"<path class="axis-away" d="M{},{}L{},{}M{},{}L{},{}"/>"#,
                px(o.x - 3.0),
                px(o.y - 3.0),
                px(o.x + 3.0),
                px(o.y + 3.0),
                px(o.x - 3.0),
                px(o.y + 3.0),
                px(o.x + 3.0),
                px(o.y - 3.0)
            );
        }
    }
    arrow(out, o, tip);
    let _ = writeln!(
        out,
        r#"<circle class="joint-origin" cx="{}" cy="{}" r="2.00"/>"#,
        px(o.x),
        px(o.y)
    );
    out.push_str("</g>\n");
}

/// Column and depth of each body in the tree graph: leaves get consecutive columns in
/// depth-first order, a parent sits midway over its first and last child.
fn tree_layout(robot: &Robot) -> Vec<(f64, usize)> {
    fn visit(robot: &Robot, b: usize, depth: usize, next: &mut f64, at: &mut [(f64, usize)]) {
        let children: Vec<usize> = robot
            .joints
            .iter()
            .filter(|j| j.parent == b)
            .map(|j| j.child)
            .collect();
        for &c in &children {
            visit(robot, c, depth + 1, next, at);
        }
        let column = match (children.first(), children.last()) {
            (Some(&f), Some(&l)) => (at[f].0 + at[l].0) / 2.0,
            _ => {
                *next += 1.0;
                *next - 1.0
            }
        };
        at[b] = (column, depth);
    }
    let mut at = vec![(0.0, 0); robot.bodies.len()];
    let mut next = 0.0;
    visit(robot, 0, 0, &mut next, &mut at);
    at
}

const TREE_COLUMN: f64 = 120.0;
const TREE_ROW: f64 = 52.0;

/// The kinematic tree's width and height, pixels.
fn tree_size(robot: &Robot) -> (f64, f64) {
    let at = tree_layout(robot);
    let columns = at.iter().map(|a| a.0).fold(0.0, f64::max) + 1.0;
    let rows = at.iter().map(|a| a.1).max().unwrap_or(0) as f64 + 1.0;
    (
        (columns * TREE_COLUMN + 20.0).max(220.0),
        rows * TREE_ROW + TITLE + 20.0,
    )
}

fn draw_tree(out: &mut String, robot: &Robot, x0: f64) {
    let at = tree_layout(robot);
    let pos = |b: usize| {
        Vector2::new(
            x0 + 10.0 + TREE_COLUMN * (at[b].0 + 0.5),
            CAPTION + TITLE + 16.0 + TREE_ROW * at[b].1 as f64,
        )
    };
    let (w, h) = tree_size(robot);
    out.push_str("<g class=\"tree\">\n");
    let _ = writeln!(
        out,
        r#"<rect class="panel" x="{}" y="{}" width="{}" height="{}"/>"#,
        px(x0 + 4.0),
        px(CAPTION),
        px(w - 8.0),
        px(h.max(PANEL))
    );
    let _ = writeln!(
        out,
        r#"<text class="title" x="{}" y="{}">kinematic tree</text>"#,
        px(x0 + w / 2.0),
        px(CAPTION + 16.0)
    );
    for j in &robot.joints {
        let (a, b) = (pos(j.parent), pos(j.child));
        // The label sits nearer the child, where edges fanning out of a body part.
        let mid = a + (b - a) * 0.62;
        let letter = match j.kind {
            JointKind::Revolute => "R",
            JointKind::Prismatic => "P",
        };
        let _ = writeln!(
            out,
            r#"<g class="tree-joint {}" data-name="{}"><line x1="{}" y1="{}" x2="{}" y2="{}"/><text x="{}" y="{}">{} ({letter})</text></g>"#,
            kind_name(j.kind),
            escape(&j.name),
            px(a.x),
            px(a.y),
            px(b.x),
            px(b.y),
            px(mid.x + 5.0),
            px(mid.y + 4.0),
            escape(&j.name)
        );
    }
    for l in &robot.loops {
        let a = pos(robot.frames[l.frame_a].body);
        let b = pos(robot.frames[l.frame_b].body);
        let _ = writeln!(
            out,
            r#"<line class="tree-loop" data-name="{}" x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
            escape(&l.name),
            px(a.x),
            px(a.y),
            px(b.x),
            px(b.y)
        );
    }
    for (b, body) in robot.bodies.iter().enumerate() {
        let p = pos(b);
        let _ = writeln!(
            out,
            r#"<g class="tree-body" data-name="{}"><rect x="{}" y="{}" width="96.00" height="18.00" rx="4.00"/><text x="{}" y="{}">{}</text></g>"#,
            escape(&body.name),
            px(p.x - 48.0),
            px(p.y - 9.0),
            px(p.x),
            px(p.y + 4.0),
            escape(&body.name)
        );
    }
    out.push_str("</g>\n");
}

const STYLE: &str = "\
svg { font-family: sans-serif; font-size: 11px; background: #fff; }
.panel { fill: #fafafa; stroke: #ddd; }
.title, .tree text, .caption { text-anchor: middle; }
.title { font-size: 13px; font-weight: bold; }
.caption { font-size: 14px; }
.tree-body rect { fill: #eef3fb; stroke: #5577aa; }
.tree-body text { text-anchor: middle; }
.tree-joint line { stroke: #555; stroke-width: 1.5; }
.tree-joint text { text-anchor: start; fill: #333; }
.tree-loop, .loop { stroke: #9467bd; stroke-width: 1.5; stroke-dasharray: 5 4; fill: none; }
.base { fill: #888; }
.link { fill: none; stroke: #333; stroke-width: 3; stroke-linejoin: round; stroke-linecap: round; }
.axis { stroke: #e07b00; stroke-width: 1.5; }
.arrowhead { fill: #e07b00; }
.revolute-glyph { fill: #fff; stroke: #e07b00; stroke-width: 1.5; }
.prismatic-glyph { stroke: #1f77b4; stroke-width: 2; }
.axis-toward { fill: #e07b00; }
.axis-away { stroke: #e07b00; stroke-width: 1.2; }
.joint-origin { fill: #222; }
.frame-x { stroke: #d62728; stroke-width: 1.5; }
.frame-y { stroke: #2ca02c; stroke-width: 1.5; }
.frame-z { stroke: #1f77b4; stroke-width: 1.5; }
.com { fill: #2b8a3e; fill-opacity: 0.8; }
.label { fill: #444; }
.frame-label { fill: #1f4e79; font-style: italic; }
.scale-bar line { stroke: #000; stroke-width: 2; }
.legend { fill: #555; }
";

/// The drawing of `scene` (of `robot`) as a standalone SVG document.
pub fn render(robot: &Robot, scene: &Scene) -> String {
    let places = placements(scene);
    let (tree_w, tree_h) = tree_size(robot);
    let width = 4.0 * PANEL + tree_w;
    let height = CAPTION + PANEL.max(tree_h) + LEGEND;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}" data-robot="{}">"#,
        px(width),
        px(height),
        px(width),
        px(height),
        escape(&robot.name)
    );
    let _ = writeln!(out, "<title>{}</title>", escape(&robot.name));
    let _ = writeln!(out, "<style>\n{STYLE}</style>");
    let coordinates = robot.independent_joints();
    let q: Vec<String> = coordinates
        .iter()
        .zip(&scene.q)
        .map(|(&j, v)| format!("{} = {}", robot.joints[j].name, value(*v)))
        .collect();
    let _ = writeln!(
        out,
        r#"<text class="caption" x="{}" y="18.00">{} at {}</text>"#,
        px(width / 2.0),
        escape(&robot.name),
        escape(&if q.is_empty() {
            "its only configuration".to_string()
        } else {
            q.join(", ")
        })
    );
    for (k, place) in places.iter().enumerate() {
        draw_view(&mut out, scene, place, k);
    }
    draw_tree(&mut out, robot, 4.0 * PANEL);
    let _ = writeln!(
        out,
        r#"<text class="legend" x="8.00" y="{}">links: black; joint axes: orange arrows (ring: revolute, double bar: prismatic); frames: x y z in red, green, blue; centres of mass: green dots, area proportional to mass; loop closures: dashed</text>"#,
        px(height - 8.0)
    );
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_are_right_handed_and_orthonormal() {
        for v in views() {
            assert!(
                (v.right.cross(&v.up) - v.toward).norm() < 1e-12,
                "{}",
                v.name
            );
            assert!((v.right.norm() - 1.0).abs() < 1e-12);
            assert!(v.right.dot(&v.up).abs() < 1e-12);
        }
    }

    #[test]
    fn round_lengths() {
        assert_eq!(round_length(0.3), 0.2);
        assert_eq!(round_length(0.07), 0.05);
        assert_eq!(round_length(1.0), 1.0);
        assert!((round_length(0.0123) - 0.01).abs() < 1e-15);
    }

    #[test]
    fn pixels_have_two_decimals_and_no_negative_zero() {
        assert_eq!(px(-0.001), "0.00");
        assert_eq!(px(12.3456), "12.35");
        assert_eq!(value(17.4), "17.4");
        assert_eq!(escape("a<b&\"c\""), "a&lt;b&amp;&quot;c&quot;");
    }
}
