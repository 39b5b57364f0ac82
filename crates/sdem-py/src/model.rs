//! `sdem.Model` and `sdem.Function`: compiled functions, called on NumPy arrays.
//!
//! A model holds one [`Function`] per generated function, each an [`Engine`] and
//! the layout of its arrays. Named methods (`inverse_dynamics`, `mass_matrix`, …)
//! and attribute lookup (`model.fk_tool`, `model.jacobian_tool`) reach them; a
//! function with several outputs returns a tuple in output order. Batches are
//! evaluated with the GIL released. Every call takes `out=`: an array (a tuple
//! of them for several outputs) to write the results into instead of new ones,
//! as NumPy's functions do, for loops that evaluate the same shapes again and
//! again; the call returns it.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyAttributeError, PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyTuple, PyType};
use smallvec::SmallVec;

use crate::arrays::{self, Count, Layout};
use crate::engine::{Engine, Shared, Threads};
use crate::error::{Error, Result};
use crate::generate::Generated;
use sdem_codegen::robot::Kind;

/// Arrays per call kept on the stack (every generated function has fewer).
const INLINE: usize = 6;

/// One compiled function: its engine and the layout of its arrays.
pub struct FunctionData {
    name: String,
    summary: String,
    inputs: Vec<(String, usize)>,
    outputs: Vec<(String, Layout)>,
    engine: Shared,
}

impl FunctionData {
    /// Evaluates at the states of `args` (one per input, in order). One state goes
    /// straight to the engine with the GIL held (a strided 1-D input is copied, L
    /// numbers); a batch is read in place where its layout allows and evaluated
    /// with the GIL released. Nothing is allocated on the heap but the results.
    fn call<'py>(
        &self,
        py: Python<'py>,
        args: &[&Bound<'py, PyAny>],
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Some(result) = self.call_one_contiguous(py, args, out) {
            return result;
        }
        if args.len() != self.inputs.len() {
            let names: Vec<&str> = self.inputs.iter().map(|(n, _)| n.as_str()).collect();
            return Err(PyTypeError::new_err(format!(
                "{}() takes {} arrays ({}), got {}",
                self.name,
                names.len(),
                names.join(", "),
                args.len()
            )));
        }
        let arrays = args
            .iter()
            .zip(&self.inputs)
            .map(|(a, (name, _))| arrays::extract(name, a))
            .collect::<Result<SmallVec<[_; INLINE]>>>()?;
        let count = arrays::count(&self.inputs, arrays.iter().map(|a| a.shape()))?;
        let results: SmallVec<[Bound<'py, PyArrayDyn<f64>>; INLINE]> = match out {
            Some(out) => self.given_outputs(out, count, &arrays)?,
            None => self
                .outputs
                .iter()
                .map(|(_, layout)| arrays::output(py, layout, count))
                .collect(),
        };
        // Arrays of the caller's are borrowed for writing; fresh ones need no borrow.
        let mut writing = match out {
            Some(_) => results
                .iter()
                .map(|r| r.try_readwrite())
                .collect::<std::result::Result<SmallVec<[_; INLINE]>, _>>()
                .map_err(|e| Error::Array {
                    argument: "out".into(),
                    message: format!("cannot be written: {e}"),
                })?,
            None => SmallVec::new(),
        };
        let outs: std::result::Result<SmallVec<[&mut [f64]; INLINE]>, _> = match out {
            Some(_) => writing.iter_mut().map(|r| r.as_slice_mut()).collect(),
            // SAFETY: the result arrays were just made here and are not yet shared.
            None => results
                .iter()
                .map(|r| unsafe { r.as_slice_mut() })
                .collect(),
        };
        let mut outs = outs.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        match count {
            Count::Single => {
                let borrowed = self.read(&arrays)?;
                let copied: SmallVec<[Option<Vec<f64>>; INLINE]> = borrowed
                    .iter()
                    .map(|a| match a.as_slice() {
                        Ok(_) => None,
                        Err(_) => Some(a.as_array().iter().copied().collect()),
                    })
                    .collect();
                let ins: SmallVec<[&[f64]; INLINE]> = borrowed
                    .iter()
                    .zip(&copied)
                    .map(|(a, c)| match c {
                        Some(v) => Ok(v.as_slice()),
                        None => a.as_slice(),
                    })
                    .collect::<std::result::Result<_, _>>()
                    .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
                self.engine.eval(&ins, &mut outs)?;
            }
            Count::Batch(n) => {
                let borrowed = self.read(&arrays)?;
                let views = borrowed
                    .iter()
                    .map(|a| arrays::rows(a.as_array()))
                    .collect::<Result<SmallVec<[_; INLINE]>>>()?;
                let engine = &self.engine;
                let _in_flight = InFlight::start(out.is_some());
                py.detach(|| crate::batch::run(engine, n, &views, &mut outs))?;
            }
        }
        drop(outs);
        drop(writing);
        if let Some(out) = out {
            return Ok(out.clone());
        }
        if results.len() == 1 {
            let (_, layout) = &self.outputs[0];
            let one = results.into_iter().next().expect("one result");
            return arrays::finish(one, layout, count);
        }
        let values = results
            .into_iter()
            .zip(&self.outputs)
            .map(|(r, (_, layout))| arrays::finish(r, layout, count))
            .collect::<PyResult<SmallVec<[_; INLINE]>>>()?;
        Ok(PyTuple::new(py, values)?.into_any())
    }
}

impl FunctionData {
    /// The common single-state call, with fewer checks and no intermediate
    /// collections: every argument a contiguous 1-D float64 array of its input's
    /// length, and one output. `None` for any other call, which [`Self::call`]
    /// then checks and evaluates in full (and whose errors it reports).
    fn call_one_contiguous<'py>(
        &self,
        py: Python<'py>,
        args: &[&Bound<'py, PyAny>],
        out: Option<&Bound<'py, PyAny>>,
    ) -> Option<PyResult<Bound<'py, PyAny>>> {
        if args.len() != self.inputs.len() || args.len() > INLINE || self.outputs.len() != 1 {
            return None;
        }
        if InFlight::writing() {
            return None;
        }
        let mut arrays: [Option<Bound<'py, PyArray1<f64>>>; INLINE] = Default::default();
        for ((slot, arg), (_, len)) in arrays.iter_mut().zip(args).zip(&self.inputs) {
            let array = arg.cast::<PyArray1<f64>>().ok()?;
            if array.len() != *len || !array.is_contiguous() {
                return None;
            }
            *slot = Some(array.clone());
        }
        let (_, layout) = &self.outputs[0];
        let result = match out {
            // SAFETY: the evaluation below writes every element of the result or
            // fails, and the result is then dropped unread.
            None => unsafe { arrays::output_unfilled(py, layout, Count::Single) },
            Some(out) => {
                let array = out.cast::<PyArrayDyn<f64>>().ok()?;
                let shape = arrays::result_shape(layout, Count::Single);
                let fits = *layout != Layout::Scalar
                    && array.shape() == shape.as_slice()
                    && array.is_c_contiguous()
                    && arrays::writeable(array)
                    && !InFlight::any();
                let span = arrays::span(array);
                if !fits
                    || arrays
                        .iter()
                        .flatten()
                        .any(|a| arrays::overlap(span, arrays::span(a)))
                {
                    return None;
                }
                array.clone()
            }
        };
        // SAFETY: the GIL is held throughout and no batch that writes the
        // caller's arrays runs (checked above), so nothing writes the inputs, which
        // are contiguous (checked above); a fresh result was just made here and is
        // not yet shared; a given one is writeable, shares no memory with an input,
        // and no batch that could read or write it runs (checked above).
        let outcome = unsafe {
            let mut inputs: [&[f64]; INLINE] = [&[]; INLINE];
            for (input, array) in inputs.iter_mut().zip(arrays.iter().flatten()) {
                *input = array.as_slice().ok()?;
            }
            let written = result.as_slice_mut().ok()?;
            self.engine.eval(&inputs[..args.len()], &mut [written])
        };
        Some(match (outcome, out) {
            (Ok(()), None) => arrays::finish(result, layout, Count::Single),
            (Ok(()), Some(out)) => Ok(out.clone()),
            (Err(e), _) => Err(e.into()),
        })
    }
}

/// Batches evaluating with the GIL released: every one reads the caller's input
/// arrays, those given `out=` also write arrays of the caller's ([`WRITING`]).
static BATCHES: AtomicUsize = AtomicUsize::new(0);

/// The batches of [`BATCHES`] that write arrays of the caller's.
static WRITING: AtomicUsize = AtomicUsize::new(0);

/// One batch counted in [`BATCHES`] (and [`WRITING`]) while it lives, started with
/// the GIL held. A single-state call holds the GIL throughout, so no batch starts
/// during it: it reads its inputs without a borrow while no batch writes the
/// caller's arrays, and writes an `out=` array without one while no batch runs.
struct InFlight {
    writes: bool,
}

impl InFlight {
    fn start(writes: bool) -> InFlight {
        BATCHES.fetch_add(1, Ordering::SeqCst);
        if writes {
            WRITING.fetch_add(1, Ordering::SeqCst);
        }
        InFlight { writes }
    }

    /// Whether a batch runs.
    fn any() -> bool {
        BATCHES.load(Ordering::SeqCst) > 0
    }

    /// Whether a batch that writes the caller's arrays runs.
    fn writing() -> bool {
        WRITING.load(Ordering::SeqCst) > 0
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        if self.writes {
            WRITING.fetch_sub(1, Ordering::SeqCst);
        }
        BATCHES.fetch_sub(1, Ordering::SeqCst);
    }
}

impl FunctionData {
    /// The input arrays borrowed for reading (which fails while a batch writes one).
    fn read<'py>(
        &self,
        arrays: &[Bound<'py, PyArrayDyn<f64>>],
    ) -> Result<SmallVec<[numpy::PyReadonlyArrayDyn<'py, f64>; INLINE]>> {
        arrays
            .iter()
            .zip(&self.inputs)
            .map(|(a, (name, _))| {
                a.try_readonly().map_err(|e| Error::Array {
                    argument: name.clone(),
                    message: format!("cannot be read: {e}"),
                })
            })
            .collect()
    }

    /// The arrays of `out=` for `count` states, checked: one float64 array (a
    /// tuple of them, in output order, for several outputs), each C-contiguous,
    /// of its result's shape and apart from every input.
    fn given_outputs<'py>(
        &self,
        out: &Bound<'py, PyAny>,
        count: Count,
        inputs: &[Bound<'py, PyArrayDyn<f64>>],
    ) -> Result<SmallVec<[Bound<'py, PyArrayDyn<f64>>; INLINE]>> {
        let fail = |message: String| Error::Array {
            argument: "out".into(),
            message,
        };
        let objects: SmallVec<[Bound<'py, PyAny>; INLINE]> = match self.outputs.len() {
            1 => smallvec::smallvec![out.clone()],
            n => {
                let tuple = out.cast::<PyTuple>().map_err(|_| {
                    fail(format!(
                        "{}() has {n} results: a tuple of {n} arrays",
                        self.name
                    ))
                })?;
                if tuple.len() != n {
                    return Err(fail(format!(
                        "{}() has {n} results, the tuple holds {} arrays",
                        self.name,
                        tuple.len()
                    )));
                }
                tuple.iter().collect()
            }
        };
        objects
            .iter()
            .zip(&self.outputs)
            .map(|(object, (name, layout))| {
                if *layout == Layout::Scalar && count == Count::Single {
                    return Err(fail(format!(
                        "`{name}` of one state is a float, which cannot be written in place"
                    )));
                }
                let array = object.cast::<PyArrayDyn<f64>>().map_err(|_| {
                    fail(format!(
                        "`{name}`: expected a float64 array, got {}",
                        type_text(object)
                    ))
                })?;
                let wanted = arrays::result_shape(layout, count);
                if array.shape() != wanted.as_slice() {
                    return Err(fail(format!(
                        "`{name}`: expected shape {}, got {}",
                        arrays::shape_text(&wanted),
                        arrays::shape_text(array.shape())
                    )));
                }
                if !array.is_c_contiguous() {
                    return Err(fail(format!("`{name}`: the array must be C-contiguous")));
                }
                let span = arrays::span(array);
                let overlaps = inputs
                    .iter()
                    .zip(&self.inputs)
                    .find(|(input, _)| arrays::overlap(span, arrays::span(input)));
                if let Some((_, (input, _))) = overlaps {
                    return Err(fail(format!(
                        "`{name}` shares memory with the input `{input}`"
                    )));
                }
                Ok(array.clone())
            })
            .collect()
    }
}

/// How an object that is not a float64 array reads in an error message.
fn type_text(object: &Bound<'_, PyAny>) -> String {
    match object.cast::<numpy::PyUntypedArray>() {
        Ok(untyped) => format!("dtype {}", untyped.dtype()),
        Err(_) => object
            .get_type()
            .name()
            .map_or_else(|_| "another type".into(), |n| n.to_string()),
    }
}

/// One generated function, callable on NumPy arrays.
#[pyclass(module = "sdem", frozen)]
pub struct Function {
    data: Arc<FunctionData>,
}

#[pymethods]
impl Function {
    /// Evaluates the function: one array per input, shape `(L,)` or `(N, L)`;
    /// `out`: arrays to write the results into (see the module's docs).
    #[pyo3(signature = (*args, out = None))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        args: &Bound<'py, PyTuple>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let args: SmallVec<[Bound<'py, PyAny>; INLINE]> = args.iter().collect();
        let refs: SmallVec<[&Bound<'py, PyAny>; INLINE]> = args.iter().collect();
        self.data.call(py, &refs, out)
    }

    /// The function's name (as in the generated code).
    #[getter]
    fn name(&self) -> &str {
        &self.data.name
    }

    /// What the function computes, in one line.
    #[getter]
    fn summary(&self) -> &str {
        &self.data.summary
    }

    /// The inputs: `(name, length)` in argument order.
    #[getter]
    fn inputs(&self) -> Vec<(String, usize)> {
        self.data.inputs.clone()
    }

    /// The outputs: `(name, shape of one state)` in result order (`()` for a scalar).
    #[getter]
    fn outputs(&self) -> Vec<(String, Vec<usize>)> {
        self.data
            .outputs
            .iter()
            .map(|(n, l)| match l {
                Layout::Array(s) => (n.clone(), s.clone()),
                Layout::Scalar => (n.clone(), Vec::new()),
            })
            .collect()
    }

    fn __repr__(&self) -> String {
        let inputs: Vec<&str> = self.data.inputs.iter().map(|(n, _)| n.as_str()).collect();
        format!("<sdem.Function {}({})>", self.data.name, inputs.join(", "))
    }
}

/// A robot's compiled functions.
#[pyclass(module = "sdem", frozen)]
pub struct Model {
    robot: String,
    joint_names: Vec<String>,
    engine: &'static str,
    order: Vec<String>,
    /// By name; a B-tree, whose lookup by a short name costs less than hashing it on
    /// every call.
    functions: BTreeMap<String, Arc<FunctionData>>,
    /// The functions of the named methods, by their place in [`NAMED`]: a method
    /// call reaches its function without a lookup.
    named: [Option<Arc<FunctionData>>; NAMED.len()],
}

/// The functions with a method of their own on [`Model`], in the order of the
/// `model_methods!` invocation.
const NAMED: [&str; 9] = [
    "inverse_dynamics",
    "mass_matrix",
    "coriolis",
    "gravity",
    "forward_dynamics",
    "regressor",
    "potential_energy",
    "inverse_dynamics_derivatives",
    "forward_dynamics_derivatives",
];

/// The place of `name` in [`NAMED`], at compile time (a name missing from it
/// fails the build).
const fn named_index(name: &str) -> usize {
    let mut i = 0;
    while i < NAMED.len() {
        let (a, b) = (NAMED[i].as_bytes(), name.as_bytes());
        if a.len() == b.len() {
            let mut k = 0;
            while k < a.len() && a[k] == b[k] {
                k += 1;
            }
            if k == a.len() {
                return i;
            }
        }
        i += 1;
    }
    panic!("a named method without its entry in NAMED")
}

impl Model {
    /// Prepares every program of `generated` for `engine` (batches use at most
    /// `threads` threads).
    pub fn new(generated: &Generated, engine: Engine, threads: Threads) -> Result<Model> {
        let programs: Vec<&sdem_codegen::Program> = generated
            .unit
            .functions
            .iter()
            .map(|f| &f.program)
            .collect();
        let engines = Shared::compile_all(engine, &programs, threads)?;
        let resolved = engines.first().map_or(engine.resolve(), Shared::engine);
        let mut order = Vec::new();
        let mut functions = BTreeMap::new();
        let made = generated.unit.functions.iter().zip(&generated.kinds);
        for ((f, k), engine) in made.zip(engines) {
            let p = &f.program;
            let outputs = p
                .outputs
                .iter()
                .map(|o| {
                    let layout = if *k == Kind::PotentialEnergy && o.len() == 1 {
                        Layout::Scalar
                    } else {
                        Layout::Array(o.shape.clone())
                    };
                    (o.name.clone(), layout)
                })
                .collect();
            let data = FunctionData {
                name: p.name.clone(),
                summary: f.summary.clone(),
                inputs: p.inputs.iter().map(|i| (i.name.clone(), i.len)).collect(),
                outputs,
                engine,
            };
            order.push(p.name.clone());
            functions.insert(p.name.clone(), Arc::new(data));
        }
        Ok(Model {
            robot: generated.unit.robot.clone(),
            joint_names: generated
                .unit
                .joints
                .iter()
                .map(|j| j.name.clone())
                .collect(),
            engine: resolved.name(),
            named: NAMED.map(|name| functions.get(name).cloned()),
            order,
            functions,
        })
    }

    fn get(&self, name: &str) -> PyResult<&Arc<FunctionData>> {
        self.functions.get(name).ok_or_else(|| {
            PyAttributeError::new_err(format!(
                "this model has no function `{name}`; it has {} (robot.compile(functions=[...]) \
                 selects others)",
                self.order.join(", ")
            ))
        })
    }

    fn call<'py>(
        &self,
        py: Python<'py>,
        name: &str,
        args: &[&Bound<'py, PyAny>],
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.get(name)?.call(py, args, out)
    }
}

/// The `#[pymethods]` block of [`Model`]: one method per fixed function name (each
/// calls the function of that name with its arrays), then the methods given as `rest`.
macro_rules! model_methods {
    ($($(#[doc = $doc:literal])* fn $name:ident($($arg:ident),+);)+ rest: { $($rest:tt)* }) => {
        #[pymethods]
        impl Model {
            $(
                $(#[doc = $doc])*
                #[pyo3(signature = ($($arg),+, *, out = None))]
                fn $name<'py>(
                    &self,
                    py: Python<'py>,
                    $($arg: &Bound<'py, PyAny>,)+
                    out: Option<&Bound<'py, PyAny>>,
                ) -> PyResult<Bound<'py, PyAny>> {
                    const AT: usize = named_index(stringify!($name));
                    match &self.named[AT] {
                        Some(f) => f.call(py, &[$($arg),+], out),
                        None => self.call(py, stringify!($name), &[$($arg),+], out),
                    }
                }
            )+
            $($rest)*
        }
    };
}

model_methods! {
    /// τ = M(q) q̈ + c(q, q̇) + g(q).
    fn inverse_dynamics(q, qd, qdd);
    /// M(q), shape (n, n) or (N, n, n).
    fn mass_matrix(q);
    /// c(q, q̇), the Coriolis and centrifugal terms.
    fn coriolis(q, qd);
    /// g(q).
    fn gravity(q);
    /// q̈ = M(q)⁻¹ (τ − c − g).
    fn forward_dynamics(q, qd, tau);
    /// Y(q, q̇, q̈) with τ = Y π.
    fn regressor(q, qd, qdd);
    /// V(q), the potential energy of gravity.
    fn potential_energy(q);
    /// (τ, ∂τ/∂q, ∂τ/∂q̇).
    fn inverse_dynamics_derivatives(q, qd, qdd);
    /// (q̈, ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ).
    fn forward_dynamics_derivatives(q, qd, tau);
    rest: {
        /// The function `name` (also reachable as `model.NAME`).
        fn function(&self, name: &str) -> PyResult<Function> {
            Ok(Function {
                data: self.get(name)?.clone(),
            })
        }

        fn __getattr__(&self, name: &str) -> PyResult<Function> {
            self.function(name)
        }

        /// The compiled functions' names, in the generated code's order.
        #[getter]
        fn functions(&self) -> Vec<String> {
            self.order.clone()
        }

        /// The coordinates, in the order of every array's entries.
        #[getter]
        fn joint_names(&self) -> Vec<String> {
            self.joint_names.clone()
        }

        /// Degrees of freedom.
        #[getter]
        fn dof(&self) -> usize {
            self.joint_names.len()
        }

        /// The engine that evaluates the functions: `"jit"` (native code compiled in
        /// process) or `"interp"` (the IR interpreter).
        #[getter]
        fn engine(&self) -> &'static str {
            self.engine
        }

        fn __dir__<'py>(slf: &Bound<'py, Self>) -> PyResult<Vec<String>> {
            let py = slf.py();
            let mut names: Vec<String> = PyType::new::<Model>(py)
                .dir()?
                .iter()
                .map(|n| n.extract::<String>())
                .collect::<PyResult<_>>()?;
            names.extend(slf.get().order.iter().cloned());
            names.sort();
            names.dedup();
            Ok(names)
        }

        fn __repr__(&self) -> String {
            format!(
                "<sdem.Model {}: {} functions, engine {}>",
                self.robot,
                self.order.len(),
                self.engine
            )
        }
    }
}
