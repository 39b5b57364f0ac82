//! NumPy arguments in, NumPy results out.
//!
//! An argument is a float64 array of shape `(L,)` (one state) or `(N, L)` (N
//! states), in any memory layout; any other Python sequence is converted with
//! `numpy.asarray(x, dtype=float64)`, but an ndarray of another dtype is refused
//! (converting it silently would hide a caller's mistake). Results are fresh
//! C-ordered float64 arrays: an output of shape `S` becomes `S` or `(N, *S)`, a
//! scalar output (the potential energy) a float or `(N,)`.

use numpy::ndarray::{ArrayView2, ArrayViewD, Axis, Dimension, Ix1, Ix2, IxDyn};
use numpy::{PyArray, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyFloat;
use smallvec::SmallVec;

use crate::error::{Error, Result};

/// How many states a call evaluates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Count {
    /// One state, arrays of shape `(L,)`.
    Single,
    /// `N` states, arrays of shape `(N, L)`.
    Batch(usize),
}

impl Count {
    /// The number of states.
    pub fn states(self) -> usize {
        match self {
            Count::Single => 1,
            Count::Batch(n) => n,
        }
    }
}

fn array_error(argument: &str, message: String) -> Error {
    Error::Array {
        argument: argument.to_string(),
        message,
    }
}

/// `object` as a float64 array, or an error naming `argument`.
pub fn extract<'py>(
    argument: &str,
    object: &Bound<'py, PyAny>,
) -> Result<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(array) = object.cast::<PyArrayDyn<f64>>() {
        return Ok(array.clone());
    }
    if let Ok(untyped) = object.cast::<PyUntypedArray>() {
        return Err(array_error(
            argument,
            format!("expected a float64 array, got dtype {}", untyped.dtype()),
        ));
    }
    let converted = object
        .py()
        .import("numpy")
        .and_then(|np| np.call_method1("asarray", (object, "float64")))
        .map_err(|e| {
            array_error(
                argument,
                format!("expected a float64 array or a sequence of numbers ({e})"),
            )
        })?;
    converted
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| array_error(argument, "expected a float64 array".into()))
}

/// The state count of arrays of `shapes`, one per input `(name, length)`, checked
/// for agreement (every argument one state, or every one the same N states).
pub fn count<'a>(
    inputs: &[(String, usize)],
    shapes: impl Iterator<Item = &'a [usize]>,
) -> Result<Count> {
    let mut found: Option<(Count, &str)> = None;
    for ((name, len), shape) in inputs.iter().map(|(n, l)| (n, *l)).zip(shapes) {
        let here = match *shape {
            [l] if l == len => Count::Single,
            [n, l] if l == len => Count::Batch(n),
            _ => {
                return Err(array_error(
                    name,
                    format!(
                        "expected shape ({len},) or (N, {len}), got {}",
                        shape_text(shape)
                    ),
                ))
            }
        };
        match found {
            None => found = Some((here, name)),
            Some((first, first_name)) if first != here => {
                return Err(array_error(
                    name,
                    format!(
                        "holds {} but `{first_name}` holds {}",
                        states_text(here),
                        states_text(first)
                    ),
                ))
            }
            Some(_) => {}
        }
    }
    Ok(found.map_or(Count::Single, |(c, _)| c))
}

fn states_text(c: Count) -> String {
    match c {
        Count::Single => "one state".into(),
        Count::Batch(n) => format!("{n} states"),
    }
}

/// `shape` as Python writes it: `(7,)`, `(100, 7, 7)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// The states of `view` (shape `(L,)` or `(N, L)`) as a 2-D view, one row per state.
pub fn rows(view: ArrayViewD<'_, f64>) -> Result<ArrayView2<'_, f64>> {
    let fail = |e: numpy::ndarray::ShapeError| array_error("array", e.to_string());
    match view.ndim() {
        1 => Ok(view
            .into_dimensionality::<Ix1>()
            .map_err(fail)?
            .insert_axis(Axis(0))),
        _ => view.into_dimensionality::<Ix2>().map_err(fail),
    }
}

/// The layout of one result per state.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Layout {
    /// An array of this shape (row-major).
    Array(Vec<usize>),
    /// One number.
    Scalar,
}

/// The shape of `count` results of `layout`, as a result array has it: `(N, *S)`
/// or `S`; a scalar's `(N,)`, or `(1,)` for one state (which [`finish`] turns into
/// a float).
pub fn result_shape(layout: &Layout, count: Count) -> SmallVec<[usize; 4]> {
    let mut shape = SmallVec::new();
    if let Count::Batch(n) = count {
        shape.push(n);
    }
    match layout {
        Layout::Scalar if count == Count::Single => shape.push(1),
        Layout::Scalar => {}
        Layout::Array(s) => shape.extend_from_slice(s),
    }
    shape
}

/// A fresh C-ordered array of zeros for `count` results of `layout` (one entry
/// for a single scalar, which [`finish`] turns into a float).
pub fn output<'py>(py: Python<'py>, layout: &Layout, count: Count) -> Bound<'py, PyArrayDyn<f64>> {
    PyArrayDyn::zeros(py, IxDyn(&result_shape(layout, count)), false)
}

/// [`output`] without the zeros, for an evaluation that writes every element.
///
/// # Safety
///
/// Every element must be written before the array is read or reaches Python
/// (an engine's evaluation writes every output element, or fails, and the
/// array is then dropped unread).
pub unsafe fn output_unfilled<'py>(
    py: Python<'py>,
    layout: &Layout,
    count: Count,
) -> Bound<'py, PyArrayDyn<f64>> {
    // SAFETY: the caller writes every element before anything reads one.
    unsafe { PyArrayDyn::new(py, IxDyn(&result_shape(layout, count)), false) }
}

/// The Python result for an array made by [`output`].
pub fn finish<'py>(
    array: Bound<'py, PyArrayDyn<f64>>,
    layout: &Layout,
    count: Count,
) -> PyResult<Bound<'py, PyAny>> {
    if *layout == Layout::Scalar && count == Count::Single {
        let value: f64 = array.get_item(0)?.extract()?;
        return Ok(PyFloat::new(array.py(), value).into_any());
    }
    Ok(array.into_any())
}

/// The bytes an array's elements may occupy: from its lowest to one past its
/// highest element (every byte between them, whatever its strides).
pub fn span<D: Dimension>(array: &Bound<'_, PyArray<f64, D>>) -> (usize, usize) {
    let start = array.data() as usize;
    if array.shape().contains(&0) {
        return (start, start);
    }
    let (mut low, mut high) = (start, start);
    for (&len, &stride) in array.shape().iter().zip(array.strides()) {
        let reach = (len - 1) * stride.unsigned_abs();
        if stride < 0 {
            low -= reach;
        } else {
            high += reach;
        }
    }
    (low, high + std::mem::size_of::<f64>())
}

/// Whether two [`span`]s share a byte.
pub fn overlap(a: (usize, usize), b: (usize, usize)) -> bool {
    a.0 < b.1 && b.0 < a.1
}

/// Whether NumPy lets `array` be written (its `WRITEABLE` flag).
pub fn writeable<D: Dimension>(array: &Bound<'_, PyArray<f64, D>>) -> bool {
    // SAFETY: a live array's fields are read with the GIL held.
    let flags = unsafe { (*numpy::npyffi::_PyArray_GET_ITEM_DATA(array.as_array_ptr())).flags };
    flags & numpy::npyffi::NPY_ARRAY_WRITEABLE != 0
}
