//! A [`DynamicsModel`] that runs the code generator's optimised programs in
//! process: the robot is derived symbolically, lowered and optimised exactly as
//! for `sdem build` (by [`sdem_codegen::generate`]), and each function runs on an
//! [`Engine`] instead of being written out: by default compiled to native code by
//! the JIT, or through the IR interpreter ([`CompiledModel::with_engine`]).
//! Simulations then run on the same arithmetic the generated code performs,
//! without a C compiler.
//!
//! Evaluation allocates nothing: every buffer is made once by
//! [`CompiledModel::new`].
//!
//! ```
//! use sdem::compiled::CompiledModel;
//! use sdem_codegen::OptLevel;
//! use sdem_num::{fixtures, DynamicsModel};
//!
//! let pendulum = fixtures::Pendulum { mass: 2.0, com: 0.5, inertia: 0.1 };
//! let mut model = CompiledModel::new(&pendulum.robot(), OptLevel::O2).unwrap();
//! let mut d = [0.0];
//! model.mass_matrix(&[0.3], &mut d).unwrap();
//! assert!((d[0] - pendulum.mass_matrix()).abs() < 1e-12);
//! ```

use sdem_codegen::api::driver::massless_coordinates;
use sdem_codegen::api::{generate, Options};
use sdem_codegen::OptLevel;
use sdem_dynamics::Robot;
use sdem_num::{DynamicsModel, SolverError, SolverResult};

use crate::engine::{Engine, Executable};

/// The robot's dynamics as optimised programs, evaluated in process.
#[derive(Clone, Debug)]
pub struct CompiledModel {
    names: Vec<String>,
    dof: usize,
    equations: usize,
    mass_matrix: Executable,
    coriolis: Executable,
    gravity: Executable,
    potential: Executable,
    loops: Option<LoopPrograms>,
    /// Joint friction `τ_f(q̇)`, part of the bias, for robots that model it.
    friction: Option<Executable>,
    /// Forward dynamics `q̈(q, q̇, τ)` of a tree with a regular mass matrix.
    forward: Option<Executable>,
    /// Scratch: the mass matrix for the kinetic energy, the gravity terms for the bias.
    d: Vec<f64>,
    g: Vec<f64>,
}

#[derive(Clone, Debug)]
struct LoopPrograms {
    residual: Executable,
    jacobian: Executable,
    gamma: Executable,
}

impl CompiledModel {
    /// Derives `robot` (mass matrix, Coriolis and gravity terms, potential energy,
    /// loop closures, and a tree's forward dynamics), optimises each function at `level` and compiles it with the
    /// JIT: [`CompiledModel::with_options`] with the defaults (rigid-body dynamics).
    pub fn new(robot: &Robot, level: OptLevel) -> SolverResult<CompiledModel> {
        CompiledModel::with_options(
            robot,
            &Options {
                level,
                ..Options::default()
            },
        )
    }

    /// The model's functions made by [`sdem_codegen::generate`] with `options`
    /// (its function selection is replaced by the model's): `mass_matrix`,
    /// `coriolis`, `gravity`, `potential_energy`, the loop functions of a closed
    /// chain, `friction` when `options.friction` puts it into the bias, and
    /// `forward_dynamics` for a tree whose mass matrix is regular (joints that move
    /// only massless links leave it out); run by the default [`Engine`] (the JIT).
    pub fn with_options(robot: &Robot, options: &Options) -> SolverResult<CompiledModel> {
        CompiledModel::with_engine(robot, options, Engine::default())
    }

    /// [`CompiledModel::with_options`] with the functions run by `engine`.
    pub fn with_engine(
        robot: &Robot,
        options: &Options,
        engine: Engine,
    ) -> SolverResult<CompiledModel> {
        let closed = !robot.loops.is_empty();
        let friction = options.friction && !robot.friction_joints().is_empty();
        // A tree whose mass matrix is regular gets its forward dynamics as one
        // program, the simulation's one call per stage.
        let forward = !closed && massless_coordinates(robot).is_empty();
        let mut names = vec!["mass_matrix", "coriolis", "gravity", "potential_energy"];
        if closed {
            names.extend(["loop_residual", "loop_jacobian", "loop_gamma"]);
        }
        if friction {
            names.push("friction");
        }
        if forward {
            names.push("forward_dynamics");
        }
        let options = Options {
            functions: names.iter().map(|n| n.to_string()).collect(),
            ..options.clone()
        };
        let (unit, _) = generate(robot, &options).map_err(model_error)?;
        let equations = unit
            .functions
            .iter()
            .find(|f| f.program.name == "loop_residual")
            .and_then(|f| f.program.outputs.first())
            .map_or(0, |o| o.values.len());
        let programs: Vec<_> = unit.functions.iter().map(|f| &f.program).collect();
        let mut compiled: Vec<(String, Executable)> = programs
            .iter()
            .map(|p| p.name.clone())
            .zip(engine.compile(&programs).map_err(model_error)?)
            .collect();
        let mut take = |name: &str| {
            compiled
                .iter()
                .position(|(n, _)| n == name)
                .map(|i| compiled.swap_remove(i).1)
                .ok_or_else(|| SolverError::Model(format!("the code generator left out `{name}`")))
        };
        let loops = match closed {
            true => Some(LoopPrograms {
                residual: take("loop_residual")?,
                jacobian: take("loop_jacobian")?,
                gamma: take("loop_gamma")?,
            }),
            false => None,
        };
        let dof = unit.joints.len();
        Ok(CompiledModel {
            names: unit.joints.iter().map(|j| j.name.clone()).collect(),
            dof,
            equations,
            mass_matrix: take("mass_matrix")?,
            coriolis: take("coriolis")?,
            gravity: take("gravity")?,
            potential: take("potential_energy")?,
            loops,
            friction: friction.then(|| take("friction")).transpose()?,
            forward: forward.then(|| take("forward_dynamics")).transpose()?,
            d: vec![0.0; dof * dof],
            g: vec![0.0; dof],
        })
    }

    /// The engine that runs the functions (the interpreter where the JIT has no
    /// backend for this machine).
    pub fn engine(&self) -> Engine {
        self.mass_matrix.engine()
    }

    /// Runs one loop function; a tree has no equations, so only empty outputs.
    fn run_loop(
        &mut self,
        pick: fn(&mut LoopPrograms) -> &mut Executable,
        inputs: &[&[f64]],
        out: &mut [f64],
    ) -> SolverResult<()> {
        match self.loops.as_mut() {
            Some(l) => run(pick(l), inputs, out),
            None if out.is_empty() => Ok(()),
            None => Err(SolverError::Model("the robot has no loop closures".into())),
        }
    }
}

fn model_error(e: impl std::fmt::Display) -> SolverError {
    SolverError::Model(e.to_string())
}

fn run(e: &mut Executable, inputs: &[&[f64]], out: &mut [f64]) -> SolverResult<()> {
    e.eval(inputs, &mut [out]).map_err(model_error)
}

impl DynamicsModel for CompiledModel {
    fn dof(&self) -> usize {
        self.dof
    }

    fn constraint_equations(&self) -> usize {
        self.equations
    }

    fn coordinate_name(&self, i: usize) -> &str {
        &self.names[i]
    }

    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()> {
        run(&mut self.mass_matrix, &[q], out)
    }

    fn bias(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> SolverResult<()> {
        run(&mut self.coriolis, &[q, qd], out)?;
        run(&mut self.gravity, &[q], &mut self.g)?;
        for (b, g) in out.iter_mut().zip(&self.g) {
            *b += g;
        }
        if let Some(friction) = self.friction.as_mut() {
            run(friction, &[qd], &mut self.g)?;
            for (b, f) in out.iter_mut().zip(&self.g) {
                *b += f;
            }
        }
        Ok(())
    }

    fn gravity(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()> {
        run(&mut self.gravity, &[q], out)
    }

    fn kinetic_energy(&mut self, q: &[f64], qd: &[f64]) -> SolverResult<f64> {
        run(&mut self.mass_matrix, &[q], &mut self.d)?;
        let mut e = 0.0;
        for (row, v) in self.d.chunks_exact(self.dof.max(1)).zip(qd) {
            let dv: f64 = row.iter().zip(qd).map(|(d, w)| d * w).sum();
            e += v * dv;
        }
        Ok(0.5 * e)
    }

    fn potential_energy(&mut self, q: &[f64]) -> SolverResult<f64> {
        let mut v = [0.0];
        run(&mut self.potential, &[q], &mut v)?;
        Ok(v[0])
    }

    fn constraint_residual(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()> {
        self.run_loop(|l| &mut l.residual, &[q], out)
    }

    fn constraint_jacobian(&mut self, q: &[f64], out: &mut [f64]) -> SolverResult<()> {
        self.run_loop(|l| &mut l.jacobian, &[q], out)
    }

    fn constraint_gamma(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> SolverResult<()> {
        self.run_loop(|l| &mut l.gamma, &[q, qd], out)
    }

    fn forward_dynamics(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> SolverResult<bool> {
        match self.forward.as_mut() {
            Some(f) => run(f, &[q, qd, tau], qdd).map(|()| true),
            None => Ok(false),
        }
    }
}
