//! sdem from Python: load a robot description, generate its functions, evaluate
//! them on NumPy arrays (one state or a batch), write the generated code.
//!
//! ```text
//! sdem.load(path) ──▶ Robot ──compile──▶ Model ──▶ Function(engine) ◀── NumPy arrays
//!                       │      (generate: the one place programs are made)
//!                       ├──build──▶ files, as `sdem build` writes them
//!                       └──verify─▶ every function against the numeric reference
//! ```
//!
//! - [`generate`]: robot → optimised programs (the seam the one-driver issue re-points).
//! - [`engine`]: sdem's in-process engine ([`sdem::engine`]) shared between threads.
//! - [`batch`]: many states through an engine, from arrays of any layout.
//! - [`arrays`]: NumPy arguments and results, their shape and dtype checks.
//! - [`robot`], [`model`], [`build`], [`verify`]: the Python classes and methods.
//! - [`python`]: exceptions, warnings, and how errors become exceptions.
//!
//! The Python API is documented in `python/sdem.pyi`; the package is built by
//! maturin from `python/pyproject.toml`.

#![deny(missing_docs)]

pub mod arrays;
pub mod batch;
pub mod build;
pub mod engine;
pub mod error;
pub mod generate;
pub mod model;
pub mod python;
pub mod robot;
pub mod verify;

use pyo3::prelude::*;

/// The `sdem` extension module.
#[pymodule]
fn sdem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(robot::load, m)?)?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<model::Model>()?;
    m.add_class::<model::Function>()?;
    m.add_class::<verify::Verification>()?;
    m.add(
        "DescriptionError",
        py.get_type::<python::DescriptionError>(),
    )?;
    m.add("GenerationError", py.get_type::<python::GenerationError>())?;
    m.add(
        "DescriptionWarning",
        py.get_type::<python::DescriptionWarning>(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
