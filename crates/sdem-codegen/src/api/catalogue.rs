//! The catalogue: which function kinds one robot has, and selecting them by name.
//!
//! The kinds and their table ([`TABLE`]: name, inputs, outputs, summary) are in
//! [`super::kinds`]; everything that lists, names, selects or documents
//! functions reads that table. A [`Catalogue`] says which kinds one robot has;
//! it is built from the robot alone ([`Catalogue::of_robot`]), so a selection
//! (`sdem build --functions`, `sdem eval --function`, the [`crate::Builder`]) is
//! checked before anything is derived.
//!
//! Names are accepted with `_` or `-` between words (`inverse_dynamics`,
//! `inverse-dynamics`), and `fk:FRAME` for `fk_FRAME` (the same for
//! `jacobian:` and `jacobian_dot:`); generated code always uses the `_` form.
//! Frame names are kept as written: `fk_tool-0` and `fk_tool_0` both find a
//! frame `tool-0`, and a name two frames would share is an error naming both.

use sdem_dynamics::Robot;

pub use super::kinds::{Entry, Kind, TABLE};
use crate::{Error, Result};

/// Which kinds one robot has.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Catalogue {
    /// The frames' names, in the robot's order (`fk_`, `jacobian_`, `jacobian_dot_`).
    pub frames: Vec<String>,
    /// Whether each frame has a Jacobian (and a Jacobian derivative).
    pub jacobians: Vec<bool>,
    /// Whether the regressor exists.
    pub regressor: bool,
    /// Whether the base regressor exists (a base map was given).
    pub base: bool,
    /// Whether the potential energy exists.
    pub potential_energy: bool,
    /// Whether the robot has loop closures.
    pub loops: bool,
    /// Whether a joint models friction.
    pub friction: bool,
    /// Whether the floating-base functions exist.
    pub floating: bool,
}

impl Catalogue {
    /// The kinds `robot` has, known before deriving anything: `base` says whether a
    /// base map is given, `constant` whether the parameters are constants (the
    /// floating functions and the potential energy need them).
    pub fn of_robot(robot: &Robot, base: bool, constant: bool) -> Catalogue {
        Catalogue {
            frames: robot.frames.iter().map(|f| f.name.clone()).collect(),
            jacobians: vec![true; robot.frames.len()],
            regressor: true,
            base,
            potential_energy: constant,
            loops: !robot.loops.is_empty(),
            friction: !robot.friction_joints().is_empty(),
            floating: constant && crate::floating::applies(robot),
        }
    }

    /// Every kind of the default selection, in API order.
    pub fn kinds(&self) -> Vec<Kind> {
        self.all()
            .into_iter()
            .filter(|k| k.entry().default)
            .collect()
    }

    /// The derivative functions (selectable by name, not in [`Catalogue::kinds`]).
    pub fn derivative_kinds(&self) -> Vec<Kind> {
        self.all()
            .into_iter()
            .filter(|k| !k.entry().default)
            .collect()
    }

    /// Every kind, in API order.
    pub fn all(&self) -> Vec<Kind> {
        let frames = 0..self.frames.len();
        let jacobians: Vec<usize> = frames
            .clone()
            .filter(|&f| self.jacobians.get(f) == Some(&true))
            .collect();
        let mut k = vec![
            Kind::InverseDynamics,
            Kind::MassMatrix,
            Kind::Coriolis,
            Kind::Gravity,
            Kind::ForwardDynamics,
        ];
        k.extend(frames.map(Kind::Fk));
        k.extend(jacobians.iter().copied().map(Kind::Jacobian));
        let flags = [
            (self.regressor, Kind::Regressor),
            (self.base, Kind::BaseRegressor),
            (self.potential_energy, Kind::PotentialEnergy),
            (self.loops, Kind::LoopResidual),
            (self.loops, Kind::LoopJacobian),
            (self.loops, Kind::LoopGamma),
            (self.friction, Kind::Friction),
        ];
        k.extend(flags.into_iter().filter(|(on, _)| *on).map(|(_, k)| k));
        if self.floating {
            k.extend(
                crate::floating::FUNCTIONS
                    .iter()
                    .copied()
                    .map(Kind::Floating),
            );
        }
        k.extend([
            Kind::InverseDynamicsDerivatives,
            Kind::ForwardDynamicsDerivatives,
        ]);
        k.extend(jacobians.into_iter().map(Kind::JacobianDot));
        k
    }

    /// The function name of a kind (`fk_` and `jacobian_` followed by the raw frame name).
    pub fn function_name(&self, kind: &Kind) -> String {
        let name = kind.entry().name;
        match kind.frame() {
            Some(f) => name.replace("FRAME", &self.frames[f]),
            None => name.to_string(),
        }
    }

    /// Selects functions by name: every function's own name, `fk` / `jacobian` /
    /// `jacobian_dot` (every frame), each with `_` or `-` and `fk:FRAME` for
    /// `fk_FRAME`. Unknown names and names two functions share are errors.
    pub fn select(&self, names: &[String]) -> Result<Vec<Kind>> {
        let all = self.all();
        let mut out: Vec<Kind> = Vec::new();
        for name in names {
            let key = normalise(name);
            let group = |k: &Kind| match key.as_str() {
                "fk" => matches!(k, Kind::Fk(_)),
                "jacobian" => matches!(k, Kind::Jacobian(_)),
                "jacobian_dot" => matches!(k, Kind::JacobianDot(_)),
                _ => false,
            };
            let exact: Vec<&Kind> = all
                .iter()
                .filter(|k| self.function_name(k) == *name)
                .collect();
            let hits: Vec<&Kind> = if exact.is_empty() {
                all.iter()
                    .filter(|k| group(k) || normalise(&self.function_name(k)) == key)
                    .collect()
            } else {
                exact
            };
            let named: Vec<&&Kind> = hits.iter().filter(|k| !group(k)).collect();
            if let [a, b, ..] = named.as_slice() {
                return Err(self.clash(a, b));
            }
            if hits.is_empty() && crate::floating::FUNCTIONS.contains(&key.as_str()) {
                return Err(Error::NeedsFloatingBase { name: name.clone() });
            }
            if hits.is_empty() {
                return Err(Error::UnknownFunction {
                    name: name.clone(),
                    known: all.iter().map(|k| self.function_name(k)).collect(),
                });
            }
            for h in hits {
                if !out.contains(h) {
                    out.push(h.clone());
                }
            }
        }
        out.sort_by_key(|k| all.iter().position(|a| a == k));
        Ok(out)
    }

    /// The error for two kinds with one function name (`jacobian_dot_x` is both
    /// the Jacobian of a frame `dot_x` and the Jacobian derivative of `x`).
    pub fn clash(&self, a: &Kind, b: &Kind) -> Error {
        let what = |k: &Kind| match k {
            Kind::Fk(f) => format!("the transform of frame {:?}", self.frames[*f]),
            Kind::Jacobian(f) => format!("the Jacobian of frame {:?}", self.frames[*f]),
            Kind::JacobianDot(f) => {
                format!(
                    "the Jacobian time derivative of frame {:?}",
                    self.frames[*f]
                )
            }
            other => format!("the function {}", self.function_name(other)),
        };
        Error::NameClash {
            name: self.function_name(a),
            first: what(a),
            second: what(b),
        }
    }

    /// Fails with [`Catalogue::clash`] when two of `kinds` share a function name.
    pub fn check_names(&self, kinds: &[Kind]) -> Result<()> {
        let mut seen: std::collections::HashMap<String, &Kind> = Default::default();
        for k in kinds {
            if let Some(other) = seen.insert(self.function_name(k), k) {
                return Err(self.clash(other, k));
            }
        }
        Ok(())
    }
}

/// A function name in its comparison form: `-` as `_`, `fk:X` as `fk_X`.
pub fn normalise(name: &str) -> String {
    let name = match name.split_once(':') {
        Some((head, tail)) => format!("{head}_{tail}"),
        None => name.to_string(),
    };
    name.replace('-', "_")
}
