//! The crates' parameter tables (`ilqr::params::Fields`) as Python attributes: one read-only
//! property per field, added to the class at import, and the values as constructor arguments.

use ilqr::params::{Field, Fields, Value};
use nalgebra::SMatrix;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyCFunction, PyTuple};
use pyo3::{IntoPyObjectExt, PyClass};

use crate::convert::matrix_out;

/// A value as Python shows it: a float, a `(shoulder, elbow)` tuple, a numpy array.
fn value_out(py: Python<'_>, v: Value) -> PyResult<Bound<'_, PyAny>> {
    match v {
        Value::Scalar(x) => x.into_bound_py_any(py),
        Value::Pair([a, b]) => (a, b).into_bound_py_any(py),
        Value::Muscles(v) => Ok(PyArray1::from_slice(py, &v).into_any()),
        Value::MomentArms(m) => Ok(matrix_out(py, &SMatrix::<f64, 2, 6>::from_fn(|j, i| m[j][i]))?.into_any()),
    }
}

/// `prefix` then the table's values, as a class's constructor takes them (for `__reduce__`).
pub fn arguments<'py, P: Fields>(py: Python<'py>, prefix: Option<Bound<'py, PyAny>>, p: &P) -> PyResult<Bound<'py, PyTuple>> {
    let values = p.values().map(|v| value_out(py, v));
    PyTuple::new(py, prefix.into_iter().map(Ok).chain(values).collect::<PyResult<Vec<_>>>()?)
}

/// Add to the class `T` one read-only property per field of the table of `inner(T)`.
pub fn add_properties<T, P>(py: Python<'_>, inner: fn(&T) -> &P) -> PyResult<()>
where
    T: PyClass<Frozen = pyo3::pyclass::boolean_struct::True> + Sync,
    P: Fields,
{
    let cls = py.get_type::<T>();
    let property = py.import("builtins")?.getattr("property")?;
    for field in P::FIELDS {
        let field: &'static Field<P> = field;
        let get = PyCFunction::new_closure(py, None, None, move |args, _| -> PyResult<Py<PyAny>> {
            let slf = args.get_item(0)?;
            let obj = slf.cast::<T>()?;
            Ok(value_out(args.py(), (field.get)(inner(obj.get())))?.unbind())
        })?;
        cls.setattr(field.name, property.call1((get, py.None(), py.None(), field.doc))?)?;
    }
    Ok(())
}
