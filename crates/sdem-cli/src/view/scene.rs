//! What `sdem view` draws, in world coordinates (metres), at one configuration.
//!
//! Every pose comes from the numeric reference's forward kinematics
//! ([`Oracle::body_pose`], [`Oracle::frame_pose`]); a joint sits where its parent
//! body's pose places the joint's fixed origin transform.
//!
//! - A **link** is drawn for each body and each thing it carries (a child joint or a
//!   named frame): a polyline from where the body is driven (its joint's origin; the
//!   world origin for the root) through the body frame's origin to that joint's origin
//!   or that frame's origin. Pieces shorter than [`COINCIDENT`] are dropped, and a
//!   link with no length left is not drawn.
//! - A **joint** is its origin and its world axis (a unit vector).
//! - A **frame** is its origin and its world rotation (the triad's columns).
//! - A **mass** is a body's centre of mass, for bodies with positive mass.
//! - A **loop** is the segment between the origins of a loop closure's two frames.

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use sdem_dynamics::{JointKind, LoopKind, Robot};
use sdem_num::Oracle;

use super::Result;

/// Points closer than this (metres) are the same point.
pub const COINCIDENT: f64 = 1e-9;

/// A joint: where it is and which way it moves.
#[derive(Clone, Debug, PartialEq)]
pub struct JointGlyph {
    /// The joint's name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The joint frame's origin in the world.
    pub origin: Vector3<f64>,
    /// The unit axis of motion in world axes.
    pub axis: Vector3<f64>,
    /// Whether the joint follows another through a coupling.
    pub follower: bool,
}

/// A link: a polyline through a body, from where it is driven to something it carries.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// The body's name.
    pub body: String,
    /// The joint or frame the link leads to.
    pub to: String,
    /// The polyline's points, at least two, consecutive ones distinct.
    pub points: Vec<Vector3<f64>>,
}

/// A named frame: a triad.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameGlyph {
    /// The frame's name.
    pub name: String,
    /// Its origin in the world.
    pub origin: Vector3<f64>,
    /// Its world rotation (columns: the x, y, z axes).
    pub rotation: Matrix3<f64>,
}

/// A centre of mass.
#[derive(Clone, Debug, PartialEq)]
pub struct MassDot {
    /// The body's name.
    pub body: String,
    /// Its mass (kg, positive).
    pub mass: f64,
    /// Its centre of mass in the world.
    pub com: Vector3<f64>,
}

/// A loop closure: the segment between its two frames.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopLine {
    /// The loop's name.
    pub name: String,
    /// The constraint kind.
    pub kind: LoopKind,
    /// The first frame's origin.
    pub a: Vector3<f64>,
    /// The second frame's origin.
    pub b: Vector3<f64>,
}

/// Everything drawn, in a stable order (the robot's body, joint, frame and loop order).
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The configuration (independent coordinates).
    pub q: Vec<f64>,
    /// The world pose of every body, the root first.
    pub bodies: Vec<Matrix4<f64>>,
    /// Every joint of the tree, coupling followers included.
    pub joints: Vec<JointGlyph>,
    /// The links.
    pub links: Vec<Link>,
    /// The named frames.
    pub frames: Vec<FrameGlyph>,
    /// The centres of mass of bodies with mass.
    pub masses: Vec<MassDot>,
    /// The loop closures.
    pub loops: Vec<LoopLine>,
}

fn point(t: &Matrix4<f64>, local: &Vector3<f64>) -> Vector3<f64> {
    (t * Vector4::new(local.x, local.y, local.z, 1.0)).xyz()
}

fn origin(t: &Matrix4<f64>) -> Vector3<f64> {
    t.fixed_view::<3, 1>(0, 3).into_owned()
}

fn rotation(t: &Matrix4<f64>) -> Matrix3<f64> {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

impl Scene {
    /// The scene of `robot` at `q` (one value per independent coordinate).
    pub fn at(robot: &Robot, q: &[f64]) -> Result<Scene> {
        let mut oracle = Oracle::new(robot)?;
        let bodies = (0..robot.bodies.len())
            .map(|b| oracle.body_pose(q, b))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let joints: Vec<JointGlyph> = robot
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| {
                let frame = bodies[j.parent] * j.origin.to_matrix();
                JointGlyph {
                    name: j.name.clone(),
                    kind: j.kind,
                    origin: origin(&frame),
                    axis: (rotation(&frame) * j.axis).normalize(),
                    follower: robot.couplings.iter().any(|c| c.follower == k),
                }
            })
            .collect();
        let frames = robot
            .frames
            .iter()
            .map(|f| {
                let t = oracle.frame_pose(q, &f.name)?;
                Ok(FrameGlyph {
                    name: f.name.clone(),
                    origin: origin(&t),
                    rotation: rotation(&t),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let mut links = Vec::new();
        for (b, body) in robot.bodies.iter().enumerate() {
            let start = match robot.parent_joint(b) {
                Some(j) => joints[j].origin,
                None => origin(&bodies[0]),
            };
            let via = origin(&bodies[b]);
            let children = robot
                .joints
                .iter()
                .zip(&joints)
                .filter(|(j, _)| j.parent == b)
                .map(|(_, g)| (g.name.clone(), g.origin));
            let carried = robot
                .frames
                .iter()
                .zip(&frames)
                .filter(|(f, _)| f.body == b)
                .map(|(_, g)| (g.name.clone(), g.origin));
            for (to, end) in children.chain(carried) {
                let mut points = vec![start];
                for p in [via, end] {
                    if (p - points[points.len() - 1]).norm() > COINCIDENT {
                        points.push(p);
                    }
                }
                if points.len() >= 2 {
                    links.push(Link {
                        body: body.name.clone(),
                        to,
                        points,
                    });
                }
            }
        }
        let masses = robot
            .bodies
            .iter()
            .zip(&bodies)
            .filter(|(b, _)| b.inertia.mass > 0.0)
            .map(|(b, t)| MassDot {
                body: b.name.clone(),
                mass: b.inertia.mass,
                com: point(t, &b.inertia.com),
            })
            .collect();
        let loops = robot
            .loops
            .iter()
            .map(|l| LoopLine {
                name: l.name.clone(),
                kind: l.kind,
                a: frames[l.frame_a].origin,
                b: frames[l.frame_b].origin,
            })
            .collect();
        Ok(Scene {
            q: q.to_vec(),
            bodies,
            joints,
            links,
            frames,
            masses,
            loops,
        })
    }

    /// Every point the scene places (joint origins, link points, frame origins, centres
    /// of mass, loop ends), for bounding boxes.
    pub fn points(&self) -> Vec<Vector3<f64>> {
        let mut p: Vec<Vector3<f64>> = vec![origin(&self.bodies[0])];
        p.extend(self.joints.iter().map(|j| j.origin));
        p.extend(self.links.iter().flat_map(|l| l.points.iter().copied()));
        p.extend(self.frames.iter().map(|f| f.origin));
        p.extend(self.masses.iter().map(|m| m.com));
        p.extend(self.loops.iter().flat_map(|l| [l.a, l.b]));
        p
    }

    /// The scene's size: the diagonal of the box around [`Scene::points`], at least
    /// 0.1 m (so a robot folded onto a point still gets glyphs of a sensible size).
    pub fn size(&self) -> f64 {
        let p = self.points();
        let mut lo = p[0];
        let mut hi = p[0];
        for x in &p {
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
        (hi - lo).norm().max(0.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sdem_num::fixtures;

    #[test]
    fn a_two_link_arm_is_where_its_lengths_put_it() {
        let robot = fixtures::planar_two_link(1.0, 0.8, 2.0, 1.5);
        let scene = Scene::at(&robot, &[0.0, std::f64::consts::FRAC_PI_2]).unwrap();
        // The elbow is 1 m out along the first link at q1 = 0.
        let elbow = &scene.joints[1];
        assert!(
            (elbow.origin.norm() - 1.0).abs() < 1e-12,
            "{:?}",
            elbow.origin
        );
        assert_eq!(scene.masses.len(), 2);
        assert!(scene.links.iter().all(|l| l.points.len() >= 2));
        // The second link is perpendicular to the first: the tip is sqrt(1 + 0.8²) away.
        let tip = scene.frames.iter().find(|f| f.name == "tip").unwrap();
        assert!((tip.origin - Vector3::new(1.0, 0.8, 0.0)).norm() < 1e-12);
        // Links: b1 from j1 to j2, b2 from j2 to the tip; the root carries j1 at its origin.
        let links: Vec<(&str, &str)> = scene
            .links
            .iter()
            .map(|l| (l.body.as_str(), l.to.as_str()))
            .collect();
        assert_eq!(links, [("b1", "j2"), ("b2", "tip")]);
        assert!(scene.size() >= 1.0);
    }
}
