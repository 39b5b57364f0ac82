//! The Python side of errors and warnings: sdem's exception and warning classes,
//! and how each [`Error`] becomes one.
//!
//! | error | Python exception |
//! | --- | --- |
//! | [`Error::Description`] | `sdem.DescriptionError` (a `ValueError`) |
//! | [`Error::Option`], [`Error::Array`] | `ValueError` |
//! | [`Error::Derive`], [`Error::Codegen`], [`Error::Engine`], [`Error::Numeric`] | `sdem.GenerationError` (a `RuntimeError`) |

use std::ffi::CString;

use pyo3::exceptions::{PyRuntimeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::type_object::PyTypeInfo;

use crate::error::Error;

pyo3::create_exception!(
    sdem,
    DescriptionError,
    PyValueError,
    "A robot description that cannot be computed; the message is the rendered diagnostic."
);
pyo3::create_exception!(
    sdem,
    GenerationError,
    PyRuntimeError,
    "Deriving, optimising, evaluating or writing the generated functions failed."
);
pyo3::create_exception!(
    sdem,
    DescriptionWarning,
    PyUserWarning,
    "A description that looks wrong but computes; the message is the rendered diagnostic."
);

impl From<Error> for PyErr {
    fn from(e: Error) -> PyErr {
        let text = e.to_string();
        match e {
            Error::Description(_) => DescriptionError::new_err(text),
            Error::Option { .. } | Error::Array { .. } => PyValueError::new_err(text),
            Error::Derive(_) | Error::Codegen(_) | Error::Engine(_) | Error::Numeric(_) => {
                GenerationError::new_err(text)
            }
        }
    }
}

/// Issues a Python warning of category `W` with `message`.
pub fn warn<W: PyTypeInfo>(py: Python<'_>, message: &str) -> PyResult<()> {
    let text = CString::new(message.replace('\0', " "))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    PyErr::warn(py, W::type_object(py).as_any(), &text, 1)
}
