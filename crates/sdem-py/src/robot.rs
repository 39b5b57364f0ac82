//! `sdem.load` and `sdem.Robot`: a validated description, and what is made from it.

use std::path::PathBuf;
use std::str::FromStr;

use pyo3::prelude::*;
use sdem_codegen::backend::Precision;
use sdem_codegen::robot::Method;
use sdem_dynamics::model::{self, Diagnostics, LoadOptions, RenderOptions};

use crate::engine::{self, Threads};
use crate::error::{Error, Result};
use crate::generate::{generate, Options};
use crate::model::Model;
use crate::python::{warn, DescriptionWarning};

/// A loaded robot description.
#[pyclass(module = "sdem", frozen)]
pub struct Robot {
    pub(crate) robot: sdem_dynamics::Robot,
    path: PathBuf,
}

/// Each diagnostic of `all` rendered on its own (the text a warning carries).
fn rendered_items(all: &Diagnostics) -> Vec<String> {
    all.items
        .iter()
        .map(|item| {
            let mut one = Diagnostics::new(all.source.clone());
            one.items.push(item.clone());
            one.render(RenderOptions::default())
        })
        .collect()
}

/// Parses a keyword argument's value with the type's `FromStr`.
pub(crate) fn parse<T: FromStr<Err = String>>(name: &str, value: &str) -> Result<T> {
    value.parse().map_err(|message| Error::Option {
        name: name.into(),
        message,
    })
}

/// Loads `path` (robot.toml or URDF); see `sdem.pyi` for the options.
#[pyfunction]
#[pyo3(signature = (path, *, strict = false, snap_angles = None, friction = false))]
pub fn load(
    py: Python<'_>,
    path: PathBuf,
    strict: bool,
    snap_angles: Option<f64>,
    friction: bool,
) -> PyResult<Robot> {
    if let Some(tol) = snap_angles {
        if !(tol.is_finite() && tol > 0.0) {
            return Err(Error::Option {
                name: "snap_angles".into(),
                message: format!("a tolerance in radians greater than zero, got {tol}"),
            }
            .into());
        }
    }
    let options = LoadOptions {
        strict,
        snap_angles,
    };
    let loaded = model::load_with(&path, &options)
        .map_err(|d| Error::Description(d.render(RenderOptions::default())))?;
    for text in rendered_items(&loaded.warnings) {
        warn::<DescriptionWarning>(py, &text)?;
    }
    let mut robot = loaded.robot;
    if !friction {
        for joint in &mut robot.joints {
            joint.friction = None;
        }
    }
    Ok(Robot { robot, path })
}

#[pymethods]
impl Robot {
    /// The robot's name.
    #[getter]
    fn name(&self) -> &str {
        &self.robot.name
    }

    /// The file it was loaded from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// Degrees of freedom (independent coordinates).
    #[getter]
    fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// The independent coordinates' joint names, in the order of every array.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.robot
            .independent_joints()
            .into_iter()
            .map(|j| self.robot.joints[j].name.clone())
            .collect()
    }

    /// The named frames (each has `fk_NAME` and `jacobian_NAME`).
    #[getter]
    fn frames(&self) -> Vec<String> {
        self.robot.frames.iter().map(|f| f.name.clone()).collect()
    }

    /// Generates the functions and prepares them for evaluation in process.
    #[pyo3(signature = (functions = None, method = "auto", precision = "f64", engine = "auto", level = 2, threads = None))]
    #[allow(clippy::too_many_arguments)]
    fn compile(
        &self,
        py: Python<'_>,
        functions: Option<Vec<String>>,
        method: &str,
        precision: &str,
        engine: &str,
        level: u8,
        threads: Option<usize>,
    ) -> PyResult<Model> {
        let precision: Precision = parse("precision", precision)?;
        if precision != Precision::F64 {
            return Err(Error::Option {
                name: "precision".into(),
                message: "the in-process engines evaluate in f64 only; f32 code is written by \
                          robot.build(out_dir, precision=\"f32\")"
                    .into(),
            }
            .into());
        }
        let engine = engine::parse(engine)?;
        let threads = match threads {
            None => Threads::Auto,
            Some(0) => {
                return Err(Error::Option {
                    name: "threads".into(),
                    message: "must be at least 1 (None: as many as pay off)".into(),
                }
                .into())
            }
            Some(n) => Threads::Fixed(n),
        };
        let options = Options {
            functions: functions.unwrap_or_default(),
            level: crate::build::level(level)?,
            method: parse::<Method>("method", method)?,
            precision,
            ..Options::default()
        };
        let robot = &self.robot;
        let generated = py.detach(|| generate(robot, &options))?;
        for note in &generated.notes {
            warn::<pyo3::exceptions::PyUserWarning>(py, note)?;
        }
        let model = py.detach(|| Model::new(&generated, engine, threads))?;
        Ok(model)
    }

    /// Writes what `sdem build` writes into `out_dir`; returns the paths written.
    #[pyo3(signature = (out_dir, target = "c", **options))]
    fn build(
        &self,
        py: Python<'_>,
        out_dir: PathBuf,
        target: &str,
        options: Option<&Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<Vec<PathBuf>> {
        let options = crate::build::BuildOptions::from_kwargs(target, options)?;
        let robot = &self.robot;
        let written = py.detach(|| crate::build::build(robot, &out_dir, &options))?;
        Ok(written)
    }

    /// Checks every function against the numeric reference at random states.
    #[pyo3(signature = (states = 200, seed = 1, functions = None, method = "auto", tol = 1e-9, engine = "auto"))]
    #[allow(clippy::too_many_arguments)]
    fn verify(
        &self,
        py: Python<'_>,
        states: usize,
        seed: u64,
        functions: Option<Vec<String>>,
        method: &str,
        tol: f64,
        engine: &str,
    ) -> PyResult<crate::verify::Verification> {
        let options = Options {
            functions: functions.unwrap_or_default(),
            method: parse::<Method>("method", method)?,
            ..Options::default()
        };
        let engine = engine::parse(engine)?;
        let robot = &self.robot;
        let v = py.detach(|| crate::verify::verify(robot, &options, engine, states, seed, tol))?;
        Ok(v)
    }

    fn __repr__(&self) -> String {
        format!(
            "<sdem.Robot {}: {} joints, {} frames>",
            self.robot.name,
            self.robot.dof(),
            self.robot.frames.len()
        )
    }
}
