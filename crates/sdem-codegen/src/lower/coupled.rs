//! The recursions for robots with couplings (URDF `mimic`), by composition.
//!
//! A coupling `q_f = m q_l + o` makes the follower's coordinate a linear
//! function of its leader's, so `q_full = G q + o`, `q̇_full = G q̇` and
//! `q̈_full = G q̈` with a constant `G` (one row per joint, one column per
//! independent coordinate: `1` where the joint is the coordinate, `m` where it
//! follows it). The rigid-body functions of the coordinates are then those of
//! the tree with every joint free, read at that state and projected by the
//! principle of virtual work:
//!
//! ```text
//! τ = Gᵀ τ_full      c = Gᵀ c_full      g = Gᵀ g_full      M = Gᵀ M_full G
//! J = J_full G       J̇ = J̇_full G       T, V unchanged
//! ```
//!
//! [`lower`] builds the recursion of the free tree (any of [`crate::rnea`],
//! [`crate::crba`], [`crate::lower::kinematics`], [`crate::lower::potential`])
//! and rewrites its program into the coordinates: each read of a follower's
//! input becomes `m·q_l + o` (velocities and accelerations `m·q̇_l`), each
//! joint-indexed output is summed onto its coordinates. Constants fold as the
//! program is rebuilt; the pipeline optimises the result as any other.

use sdem_dynamics::{JointId, Robot};

use crate::ir::{Builder, Expr, Handle, InputArray, OutputArray, Program};
use crate::passes::fold::simplify;

/// How a joint of the tree is read from the coordinates: `scale · x[coordinate] + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Reading {
    coordinate: usize,
    scale: f64,
    offset: f64,
}

/// For every joint of `robot`, how it is read from the independent coordinates
/// (couplings resolved to their leader, whose index is its coordinate's);
/// `None` if a leader is not an independent joint.
fn readings(robot: &Robot) -> Option<Vec<Reading>> {
    let independent = robot.independent_joints();
    let coordinate = |j: JointId| independent.iter().position(|&i| i == j);
    (0..robot.joints.len())
        .map(|j| match robot.couplings.iter().find(|c| c.follower == j) {
            Some(c) => Some(Reading {
                coordinate: coordinate(c.leader)?,
                scale: c.multiplier,
                offset: c.offset,
            }),
            None => Some(Reading {
                coordinate: coordinate(j)?,
                scale: 1.0,
                offset: 0.0,
            }),
        })
        .collect()
}

/// Which axes of an output are indexed by joint, by the output's name.
fn joint_axes(output: &OutputArray) -> Option<[bool; 2]> {
    match (output.name.as_str(), output.shape.len()) {
        ("tau" | "c" | "g" | "bias", 1) => Some([true, false]),
        ("M", 2) => Some([true, true]),
        ("J" | "Jdot", 2) => Some([false, true]),
        ("T", 2) | ("V", _) => Some([false, false]),
        _ => None,
    }
}

/// The program `make` builds for `robot`: directly for a robot without
/// couplings, otherwise for its tree with every joint free, rewritten into the
/// robot's independent coordinates (see the module header). `None` where
/// `make` gives none, or where the program has an input or output this
/// rewriting does not know (anything but `q`, `qd`, `qdd` and the outputs of
/// τ, c, g, the bias, M, J, J̇, T and V).
pub fn lower(robot: &Robot, make: impl FnOnce(&Robot) -> Option<Program>) -> Option<Program> {
    if robot.couplings.is_empty() {
        return make(robot);
    }
    let readings = readings(robot)?;
    let free = Robot {
        couplings: Vec::new(),
        ..robot.clone()
    };
    let program = make(&free)?;
    into_coordinates(&program, &readings, robot.dof())
}

/// `program` (over every joint) rewritten into `n` coordinates through `readings`.
fn into_coordinates(program: &Program, readings: &[Reading], n: usize) -> Option<Program> {
    let joints = readings.len();
    let mut positions = Vec::new();
    for input in &program.inputs {
        if input.len != joints {
            return None;
        }
        positions.push(match input.name.as_str() {
            "q" => true,
            "qd" | "qdd" => false,
            _ => return None,
        });
    }
    let axes: Vec<[bool; 2]> = program
        .outputs
        .iter()
        .map(joint_axes)
        .collect::<Option<_>>()?;
    let inputs = program
        .inputs
        .iter()
        .map(|i| InputArray {
            name: i.name.clone(),
            len: n,
        })
        .collect();
    let mut b = Builder::new(program.name.clone(), inputs);
    let live = program.live();
    let mut map: Vec<Option<Handle<Expr>>> = vec![None; program.exprs.len()];
    for (h, e) in program.exprs.iter() {
        if !live[h.index()] {
            continue;
        }
        let new = match *e {
            Expr::Input { array, index } => {
                let r = readings[index as usize];
                let x = b.input(array as usize, r.coordinate);
                let offset = if positions[array as usize] {
                    r.offset
                } else {
                    0.0
                };
                scaled(&mut b, x, r.scale, offset)
            }
            other => {
                let mapped = other.map_operands(|op| map[op.index()].expect("operands precede"));
                simplify(&mut b, mapped)
            }
        };
        map[h.index()] = Some(new);
    }
    for (o, axes) in program.outputs.iter().zip(axes) {
        let values: Vec<Handle<Expr>> = o
            .values
            .iter()
            .map(|v| map[v.index()].expect("outputs are live"))
            .collect();
        let (shape, values) = project(&mut b, o, &values, axes, readings, n);
        b.output(OutputArray {
            name: o.name.clone(),
            shape,
            values,
            symmetric: o.symmetric,
        });
    }
    Some(b.finish())
}

/// `scale · x + offset`, folded.
fn scaled(b: &mut Builder, x: Handle<Expr>, scale: f64, offset: f64) -> Handle<Expr> {
    let k = b.constant(scale);
    let y = simplify(b, Expr::Mul(k, x));
    let o = b.constant(offset);
    simplify(b, Expr::Add(y, o))
}

/// An output's values summed onto the coordinates along its joint axes (`Gᵀ`
/// on rows, `G` on columns); its new shape and values.
fn project(
    b: &mut Builder,
    o: &OutputArray,
    values: &[Handle<Expr>],
    axes: [bool; 2],
    readings: &[Reading],
    n: usize,
) -> (Vec<usize>, Vec<Handle<Expr>>) {
    let (rows, cols) = match o.shape.as_slice() {
        [r] => (*r, 1),
        [r, c] => (*r, *c),
        _ => (values.len(), 1),
    };
    let new_rows = if axes[0] { n } else { rows };
    let new_cols = if axes[1] { n } else { cols };
    let zero = b.constant(0.0);
    let mut out = vec![zero; new_rows * new_cols];
    for r in 0..rows {
        let (nr, kr) = if axes[0] {
            (readings[r].coordinate, readings[r].scale)
        } else {
            (r, 1.0)
        };
        for c in 0..cols {
            let (nc, kc) = if axes[1] {
                (readings[c].coordinate, readings[c].scale)
            } else {
                (c, 1.0)
            };
            let k = b.constant(kr * kc);
            let term = simplify(b, Expr::Mul(k, values[r * cols + c]));
            let at = nr * new_cols + nc;
            out[at] = simplify(b, Expr::Add(out[at], term));
        }
    }
    let shape = if o.shape.len() == 1 {
        vec![new_rows]
    } else {
        vec![new_rows, new_cols]
    };
    (shape, out)
}
