//! `Robot.verify`: every compiled function against the numeric reference, as
//! `sdem verify` checks it, but through the engine the model evaluates with.

use std::fmt::Write as _;

use pyo3::prelude::*;
use sdem::verify::{compare, inputs, random_states, Row};
use sdem_dynamics::Robot;
use sdem_num::Oracle;

use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::generate::{generate, Options};

/// The outcome of `Robot.verify`: the worst error of each function.
#[pyclass(module = "sdem", frozen)]
pub struct Verification {
    rows: Vec<Row>,
    tol: f64,
    states: usize,
    seed: u64,
}

/// Generates as `options` say, evaluates every function with `engine`
/// at `count` random states from `seed`, and compares with the reference.
pub fn verify(
    robot: &Robot,
    options: &Options,
    engine: Engine,
    count: usize,
    seed: u64,
    tol: f64,
) -> Result<Verification> {
    if count == 0 {
        return Err(Error::Option {
            name: "states".into(),
            message: "must be at least 1".into(),
        });
    }
    let generated = generate(robot, options)?;
    let unit = &generated.unit;
    let programs: Vec<&sdem_codegen::Program> = unit.functions.iter().map(|f| &f.program).collect();
    let mut executables = engine.compile(&programs)?;
    let mut oracle = Oracle::new(robot).map_err(|e| Error::Numeric(e.to_string()))?;
    let states = random_states(robot.dof(), count, seed);
    let rows = compare(&mut oracle, &generated.driver, unit, &states, |si, k| {
        let ins = inputs(unit, k, &states[si])?;
        let values = executables[k]
            .eval_to_vecs(&ins)
            .map_err(sdem::error::Error::engine)?;
        Ok(values.concat())
    })
    .map_err(|e| Error::Numeric(e.to_string()))?;
    Ok(Verification {
        rows,
        tol,
        states: count,
        seed,
    })
}

#[pymethods]
impl Verification {
    /// Whether every function is within the tolerance.
    #[getter]
    fn ok(&self) -> bool {
        self.rows.iter().all(|r| r.max_rel <= self.tol)
    }

    /// The tolerance (largest relative error accepted).
    #[getter]
    fn tol(&self) -> f64 {
        self.tol
    }

    /// One dict per function: `function`, `max_abs`, `max_rel`, `worst_state`, `ok`.
    #[getter]
    fn rows<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, pyo3::types::PyDict>>> {
        self.rows
            .iter()
            .map(|r| {
                let d = pyo3::types::PyDict::new(py);
                d.set_item("function", &r.function)?;
                d.set_item("max_abs", r.max_abs)?;
                d.set_item("max_rel", r.max_rel)?;
                d.set_item("worst_state", r.worst_state)?;
                d.set_item("ok", r.max_rel <= self.tol)?;
                Ok(d)
            })
            .collect()
    }

    /// The table `sdem verify` prints.
    fn __str__(&self) -> String {
        let mut s = format!(
            "{} functions at {} random states (seed {}), tolerance {:.0e} relative:\n",
            self.rows.len(),
            self.states,
            self.seed,
            self.tol
        );
        let _ = writeln!(
            s,
            "  {:<28} {:>11} {:>11} {:>7}",
            "function", "max abs", "max rel", "worst"
        );
        for r in &self.rows {
            let _ = writeln!(
                s,
                "  {:<28} {:>11.2e} {:>11.2e} {:>7}  {}",
                r.function,
                r.max_abs,
                r.max_rel,
                format!("#{}", r.worst_state),
                if r.max_rel <= self.tol { "ok" } else { "FAIL" }
            );
        }
        s
    }

    fn __repr__(&self) -> String {
        format!(
            "<sdem.Verification {} functions, {}>",
            self.rows.len(),
            if self.ok() { "ok" } else { "FAILED" }
        )
    }
}
